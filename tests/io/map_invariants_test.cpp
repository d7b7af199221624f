// The map reader checks the format's invariants even when the payload's CRC is consistent (a
// buggy writer, a hand edit): issue 17, items 6 and 7.
#include <cmath>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"

namespace ite::io {
namespace {

using testing::AllOf;
using testing::HasSubstr;
using testing::ThrowsMessage;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path()
                   / ("ite_map_invariants_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::filesystem::path& p, const std::string& content) {
  std::ofstream(p, std::ios::binary) << content;
}

/// a small valid grid map: three elites of 4 genes on a 2-D 5 x 5 grid, 100 evaluations
MapFile small_map() {
  qd::GridConfig g;
  g.cells_per_dim = {5, 5};
  g.lower = {0.0, 0.0};
  g.upper = {1.0, 1.0};
  g.binning = qd::BinningMode::kRound;
  qd::Archive archive{qd::Grid(g), qd::ArchiveConfig{}};
  using V = std::vector<double>;
  (void)archive.add(V{0.0, 0.5, 1.0, 0.25}, 0.5, V{0.0, 0.0}, 3);
  (void)archive.add(V{0.1, 0.2, 0.3, 0.4}, 0.7, V{0.5, 0.5}, 40);
  (void)archive.add(V{0.9, 0.8, 0.7, 0.6}, 0.9, V{1.0, 1.0}, 99);
  MapInfo info;
  info.robot = "arm";
  info.num_evaluations = 100;
  info.num_generations = 1;
  return map_from_archive(archive, info);
}

/// writes `map` as it is (write_map does not judge its elites): a consistent CRC
std::filesystem::path written(const std::string& name, const MapFile& map) {
  const auto dir = fresh_dir(name);
  write_map(dir, map);
  return dir;
}

std::string payload_name(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".bin") {
      return e.path().filename().string();
    }
  }
  return {};
}

TEST(MapInvariantsTest, TheValidMapReads) {
  const auto dir = written("valid", small_map());
  EXPECT_EQ(read_map(dir).elites.size(), 3u);
}

TEST(MapInvariantsTest, AGeneOutsideZeroOneIsRefusedNamingFileRecordAndField) {
  MapFile map = small_map();
  map.elites[1].genome[2] = 1.5;
  const auto dir = written("gene", map);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(AllOf(HasSubstr(payload_name(dir)), HasSubstr("record 1"),
                                           HasSubstr("genome[2] = 1.5"),
                                           HasSubstr("expected a gene in [0, 1]"))));
  map.elites[1].genome[2] = -0.25;
  const auto dir2 = written("gene_negative", map);
  EXPECT_THAT([&] { (void)read_map(dir2); },
              ThrowsMessage<IoError>(HasSubstr("genome[2] = -0.25")));
}

TEST(MapInvariantsTest, ANanGeneIsRefused) {
  MapFile map = small_map();
  map.elites[0].genome[0] = std::numeric_limits<double>::quiet_NaN();
  const auto dir = written("nan_gene", map);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("record 0"), HasSubstr("genome[0] = nan"))));
}

TEST(MapInvariantsTest, ANonFiniteDescriptorOrFitnessIsRefused) {
  MapFile map = small_map();
  map.elites[2].descriptor[1] = std::numeric_limits<double>::infinity();
  const auto dir = written("inf_descriptor", map);
  EXPECT_THAT(
      [&] { (void)read_map(dir); },
      ThrowsMessage<IoError>(AllOf(HasSubstr("record 2"), HasSubstr("descriptor[1] = inf"))));
  map = small_map();
  map.elites[2].fitness = std::numeric_limits<double>::quiet_NaN();
  const auto dir2 = written("nan_fitness", map);
  EXPECT_THAT([&] { (void)read_map(dir2); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("record 2"), HasSubstr("fitness nan"))));
}

TEST(MapInvariantsTest, TwoElitesInOneCellAreRefused) {
  MapFile map = small_map();
  map.elites.push_back(map.elites[1]);
  const auto dir = written("duplicate", map);
  EXPECT_THAT(
      [&] { (void)read_map(dir); },
      ThrowsMessage<IoError>(AllOf(HasSubstr("record 3"), HasSubstr("holds a second elite"))));
}

TEST(MapInvariantsTest, AnEvaluationIndexBeyondTheMapsEvaluationsIsRefused) {
  MapFile map = small_map();
  map.elites[2].evaluation_index = 100;  // evaluations are numbered 0..99
  const auto dir = written("evaluation", map);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("record 2"), HasSubstr("evaluation index 100"),
                                           HasSubstr("100 evaluations"))));
  // a map that does not know its evaluations (an imported 2015 archive) is not judged
  map.info.num_evaluations = 0;
  EXPECT_NO_THROW((void)read_map(written("evaluation_unknown", map)));
}

/// replaces the uncompressed payload of the map in `dir` by `raw`, with a consistent header
/// `header` with the value of every line "KEY = ..." replaced by `value` (TOML keys at the
/// start of a line; std::regex is avoided: GCC 12 warns falsely inside it under -O1 + ASan)
std::string with_value(std::string header, const std::string& key, const std::string& value) {
  std::size_t at = 0;
  bool found = false;
  while (at < header.size()) {
    const std::size_t end = std::min(header.find('\n', at), header.size());
    if (header.compare(at, key.size() + 3, key + " = ") == 0) {
      header.replace(at, end - at, key + " = " + value);
      found = true;
    }
    at = std::min(header.find('\n', at), header.size()) + 1;
  }
  EXPECT_TRUE(found) << "no line '" << key << " = ...' in the header";
  return header;
}

void rewrite_payload(const std::filesystem::path& dir, const std::string& raw) {
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  ASSERT_EQ(
      compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()), 6),
      Z_OK);
  packed.resize(packed_size);
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uInt>(raw.size())));
  spit(dir / payload_name(dir), packed);
  std::string header = slurp(dir / "map.toml");
  header = with_value(header, "bytes", std::to_string(packed.size()));
  header = with_value(header, "uncompressed_bytes", std::to_string(raw.size()));
  header = with_value(header, "crc32", fmt::format("'{:08x}'", crc));
  spit(dir / "map.toml", header);
}

std::string raw_payload(const std::filesystem::path& dir, std::size_t raw_bytes) {
  const std::string packed = slurp(dir / payload_name(dir));
  std::string raw(raw_bytes, '\0');
  uLongf size = static_cast<uLongf>(raw.size());
  EXPECT_EQ(
      uncompress(reinterpret_cast<Bytef*>(raw.data()), &size,
                 reinterpret_cast<const Bytef*>(packed.data()), static_cast<uLong>(packed.size())),
      Z_OK);
  raw.resize(size);
  return raw;
}

TEST(MapInvariantsTest, CentroidsInAGridMapAreRefused) {
  const auto dir = written("grid_centroids", small_map());
  // 8 magic + 4 counts + 3 records of (3 + 2 + 4) values
  std::string raw = raw_payload(dir, 8 + 32 + 3 * 8 * 9);
  ASSERT_EQ(raw.size(), 8u + 32u + 3u * 8u * 9u);
  const std::uint64_t num_centroid_values = 2;
  std::memcpy(raw.data() + 8 + 24, &num_centroid_values, sizeof num_centroid_values);
  const double c = 0.5;
  for (int k = 0; k < 2; ++k) {
    raw.append(reinterpret_cast<const char*>(&c), sizeof c);
  }
  rewrite_payload(dir, raw);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("map.toml"), HasSubstr("uncompressed_bytes"),
                                           HasSubstr("3 elites of 4 genes"))));
}

TEST(MapInvariantsTest, UncompressedBytesAreBoundedByTheHeadersCounts) {
  const auto dir = written("huge", small_map());
  std::string header = slurp(dir / "map.toml");
  header = with_value(header, "uncompressed_bytes", "1099511627776");
  spit(dir / "map.toml", header);
  // before: std::bad_alloc (a terabyte reserved for the inflated payload)
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("map.toml"),
                                           HasSubstr("payload.uncompressed_bytes = 1099511627776"),
                                           HasSubstr("make 256 bytes"))));
}

TEST(MapInvariantsTest, AClaimOfManyElitesInATinyPayloadIsRefusedBeforeInflating) {
  const auto dir = written("many", small_map());
  std::string header = slurp(dir / "map.toml");
  // 2^32 elites of 9 values: consistent counts, but no 1.7 kB payload inflates to 309 GB
  ASSERT_NE(header.find("\nelites = 3\n"), std::string::npos);
  header = with_value(header, "elites", "4294967296");
  header = with_value(header, "uncompressed_bytes", "309237645352");
  spit(dir / "map.toml", header);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("zlib compresses at most 1032:1")));
}

TEST(MapInvariantsTest, GridSizesOutsideIntsRangeAreRefusedNamingTheField) {
  const auto dir = written("cells", small_map());
  const std::string header = slurp(dir / "map.toml");
  ASSERT_NE(header.find("\ncells_per_dim = [ 5, 5 ]\n"), std::string::npos);
  // found by fuzz_map_reader: a size beyond int's range was converted (undefined behaviour)
  for (const std::string sizes : {"[ 1.0e15, 5 ]", "[ 2.5, 5 ]", "[ 0, 5 ]", "[ -3, 5 ]"}) {
    spit(dir / "map.toml",
         with_value(header, "cells_per_dim", sizes));
    EXPECT_THAT([&] { (void)read_map(dir); },
                ThrowsMessage<IoError>(AllOf(HasSubstr("map.toml"), HasSubstr("cells.cells_per_dim"),
                                             HasSubstr("expected integers in [1, 1048576]"))))
        << sizes;
  }
}

}  // namespace
}  // namespace ite::io
