#include "ite/io/map_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <fmt/format.h>
#include <unistd.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/io/map_text.hpp"
#include "ite/qd/cma_me_emitter.hpp"

namespace ite::io {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("ite_io_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

/// a hexapod-like map: random descriptors on the duty grid, genomes on the 21-value grid
MapFile sample_map(int num_candidates) {
  qd::Archive archive(qd::Grid::hexapod_duty(), qd::ArchiveConfig{});
  Rng rng(7);
  for (int i = 0; i < num_candidates; ++i) {
    std::vector<double> genome(36);
    for (double& g : genome) {
      g = static_cast<double>(rng.uniform_int(21)) / 20.0;
    }
    std::vector<double> d(6);
    for (double& x : d) {
      x = std::round(rng.uniform01() * 100.0) / 100.0;
    }
    (void)archive.add(genome, rng.uniform01() * 2.0 - 0.5, d, static_cast<std::uint64_t>(i));
  }
  MapInfo info;
  info.seed = 42;
  info.num_evaluations = static_cast<std::uint64_t>(num_candidates);
  info.num_generations = 3;
  info.code_version = "test";
  info.evaluation = {{"variant", "map"}, {"dt_s", "0.015"}};
  return map_from_archive(archive, info);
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

std::filesystem::path payload_of(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".bin") {
      return e.path();
    }
  }
  return {};
}

TEST(MapIoTest, RoundTripIsExact) {
  const MapFile map = sample_map(2000);
  ASSERT_GT(map.elites.size(), 500u);
  const auto dir = fresh_dir("roundtrip");
  write_map(dir, map);
  const MapFile back = read_map(dir);
  EXPECT_EQ(back.elites, map.elites);
  EXPECT_EQ(back.genome_dim, 36u);
  EXPECT_EQ(back.info.seed, 42u);
  EXPECT_EQ(back.info.num_evaluations, 2000u);
  EXPECT_EQ(back.info.evaluation.at("dt_s"), "0.015");
  EXPECT_FALSE(back.rng_state.has_value());
  EXPECT_EQ(back.to_archive().num_elites(), static_cast<std::int64_t>(map.elites.size()));
  // also through the header's path
  EXPECT_EQ(read_map(dir / "map.toml").elites, map.elites);
}

TEST(MapIoTest, CheckpointKeepsTheGeneratorStateAndOldPayloadsGo) {
  MapFile map = sample_map(300);
  Rng rng(3);
  (void)rng.uniform01();
  map.rng_state = rng.state();
  const auto dir = fresh_dir("checkpoint");
  write_map(dir, map);
  map.info.num_evaluations = 600;
  write_map(dir, map);
  const MapFile back = read_map(dir);
  ASSERT_TRUE(back.rng_state.has_value());
  Rng restored(0);
  restored.set_state(*back.rng_state);
  EXPECT_EQ(restored.uniform01(), rng.uniform01());
  int payloads = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    payloads += e.path().extension() == ".bin" ? 1 : 0;
  }
  EXPECT_EQ(payloads, 1) << "the superseded payload is removed";
}

TEST(MapIoTest, AMalformedGeneratorStateIsRejectedWithTheFileAndField) {
  MapFile map = sample_map(300);
  map.rng_state = Rng(3).state();
  const auto dir = fresh_dir("bad_rng_state");
  write_map(dir, map);
  const std::string good = slurp(dir / "map.toml");
  // an old checkpoint's mt19937_64 state is read as before
  map.rng_state = Rng(3, Rng::Algorithm::kMt19937_64).state();
  write_map(dir, map);
  EXPECT_EQ(read_map(dir).rng_state, map.rng_state);
  std::string bad = good;
  const std::string words = Rng(3).state();
  bad.replace(bad.find(words), words.size(), "xoshiro256++ 1 2 -3 4");
  spit(dir / "map.toml", bad);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(testing::AllOf(
                  HasSubstr("map.toml"), HasSubstr("checkpoint.rng_state"),
                  HasSubstr("xoshiro256++ 1 2 -3 4"), HasSubstr("expected four 64-bit words"))));
}

TEST(MapIoTest, TheEmitterStateIsAnOptionalCheckpointField) {
  MapFile map = sample_map(300);
  map.rng_state = Rng(3).state();
  const auto dir = fresh_dir("emitter_state");
  // a stateless emitter's checkpoint (and every map written before the field) has none
  write_map(dir, map);
  EXPECT_FALSE(read_map(dir).emitter_state.has_value());
  EXPECT_EQ(slurp(dir / "map.toml").find("emitter_state"), std::string::npos);
  // an adaptive emitter's state comes back character for character
  qd::CmaMeEmitter emitter(qd::CmaMeEmitterConfig{});
  map.emitter_state = emitter.state();
  map.info.emitter = "cma_me(sigma0=0.1, lambda=14) x 28";
  write_map(dir, map);
  const MapFile back = read_map(dir);
  ASSERT_TRUE(back.emitter_state.has_value());
  EXPECT_EQ(*back.emitter_state, *map.emitter_state);
  EXPECT_EQ(back.info.emitter, map.info.emitter);
  qd::CmaMeEmitter restored(qd::CmaMeEmitterConfig{});
  restored.restore_state(*back.emitter_state);
  EXPECT_EQ(restored.state(), emitter.state());
}

TEST(MapIoTest, CvtCentroidsAreSavedWithTheMap) {
  qd::CvtConfig c;
  c.num_centroids = 50;
  c.lower = {0.0, 0.0, 0.0};
  c.upper = {1.0, 1.0, 1.0};
  c.num_samples = 2000;
  c.num_iterations = 5;
  c.seed = 1;
  const qd::Cvt cvt = qd::Cvt::build(c);
  qd::Archive archive(cvt, qd::ArchiveConfig{});
  Rng rng(2);
  for (int i = 0; i < 300; ++i) {
    const std::vector<double> d = {rng.uniform01(), rng.uniform01(), rng.uniform01()};
    const std::vector<double> g = {rng.uniform01(), rng.uniform01()};
    (void)archive.add(g, rng.uniform01(), d, static_cast<std::uint64_t>(i));
  }
  const auto dir = fresh_dir("cvt");
  write_map(dir, map_from_archive(archive, MapInfo{}));
  const MapFile back = read_map(dir);
  ASSERT_TRUE(std::holds_alternative<qd::Cvt>(back.cells));
  EXPECT_EQ(std::get<qd::Cvt>(back.cells).centroids(), cvt.centroids());
  EXPECT_EQ(back.to_archive().num_elites(), archive.num_elites());
}

TEST(MapIoTest, BadFilesGiveClearErrors) {
  const auto dir = fresh_dir("bad");
  write_map(dir, sample_map(400));
  const auto header = dir / "map.toml";
  const std::string good_header = slurp(header);
  const auto payload = payload_of(dir);
  const std::string good_payload = slurp(payload);

  EXPECT_THAT([&] { (void)read_map(fresh_dir("missing")); },
              ThrowsMessage<IoError>(HasSubstr("cannot open the map header")));

  spit(header, "this is = not [ toml");
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("not a valid map header")));
  spit(header, "format = \"something-else\"\n");
  EXPECT_THAT([&] { (void)read_map(dir); }, ThrowsMessage<IoError>(HasSubstr("not an ite map")));

  std::string future = good_header;
  future.replace(future.find("format_version = 1"), 18, "format_version = 9");
  spit(header, future);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("format_version 9 was written by a newer ite")));
  spit(header, good_header);

  spit(payload, good_payload.substr(0, good_payload.size() / 2));
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("(truncated or replaced)")));
  std::string flipped = good_payload;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  spit(payload, flipped);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(testing::AnyOf(HasSubstr("corrupted payload"),
                                                    HasSubstr("checksum mismatch"))));
  std::filesystem::remove(payload);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("cannot open the map payload")));
  spit(payload, good_payload);
  EXPECT_NO_THROW((void)read_map(dir));

  std::string wrong_crc = good_header;
  const auto at = wrong_crc.find("crc32 = '") + 9;
  wrong_crc[at] = wrong_crc[at] == '0' ? '1' : '0';
  spit(header, wrong_crc);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("checksum mismatch")));
  std::string missing_key = good_header;
  missing_key.replace(missing_key.find("robot = "), 8, "rabbit = ");
  spit(header, missing_key);
  EXPECT_THAT([&] { (void)read_map(dir); },
              ThrowsMessage<IoError>(HasSubstr("missing key 'map.robot'")));
}

TEST(MapIoTest, Ite2015TextRoundTripAndErrors) {
  const MapFile map = sample_map(800);
  const auto dir = fresh_dir("text");
  std::filesystem::create_directories(dir);
  const auto file = dir / "archive.dat";
  spit(file, "# a 2015 archive\n" + to_ite2015_text(map));
  const MapFile back = read_ite2015_text(file, qd::Grid::hexapod_duty(), 36, MapInfo{});
  ASSERT_EQ(back.elites.size(), map.elites.size());
  for (std::size_t i = 0; i < map.elites.size(); ++i) {
    EXPECT_EQ(back.elites[i].genome, map.elites[i].genome);
    EXPECT_EQ(back.elites[i].descriptor, map.elites[i].descriptor);
    EXPECT_EQ(back.elites[i].fitness, map.elites[i].fitness);
    EXPECT_EQ(back.elites[i].cell_index, map.elites[i].cell_index);
  }
  spit(file, "0.5 0.5 0.5\n");
  EXPECT_THAT([&] { (void)read_ite2015_text(file, qd::Grid::hexapod_duty(), 36, MapInfo{}); },
              ThrowsMessage<ConfigError>(HasSubstr("archive.dat:1: found 3 numbers, expected 43")));
  const std::string line = to_ite2015_text(map).substr(0, to_ite2015_text(map).find('\n'));
  spit(file, line + "\n" + line + "\n");
  EXPECT_THAT([&] { (void)read_ite2015_text(file, qd::Grid::hexapod_duty(), 36, MapInfo{}); },
              ThrowsMessage<ConfigError>(HasSubstr(":2: falls in cell")));
  EXPECT_THAT(
      [&] { (void)read_ite2015_text(dir / "nope.dat", qd::Grid::hexapod_duty(), 36, MapInfo{}); },
      ThrowsMessage<IoError>(HasSubstr("cannot open the 2015 archive")));
}

TEST(MapIoTest, A2015ArchiveAndContinuousGenomesStayExactThroughImportAndExport) {
  // the 2015 controller's genes take the 21 values k / 20, written as short decimals; the
  // continuous emitters (iso_line, polynomial, cma_me) write any double in [0, 1]
  const auto dir = fresh_dir("exact2015");
  std::filesystem::create_directories(dir);
  std::string text_2015;
  std::string text_continuous;
  Rng rng(11);
  std::vector<std::vector<double>> continuous_genomes;
  for (int line = 0; line < 40; ++line) {
    // distinct cells: descriptor values k/4 over the 5^6 grid, from the line number
    std::string descriptor;
    int n = line;
    for (int d = 0; d < 6; ++d) {
      descriptor += fmt::format("{} ", (n % 5) * 0.25);
      n /= 5;
    }
    text_2015 += descriptor + "0.731";
    text_continuous += descriptor + "0.731";
    std::vector<double> genome(36);
    for (int g = 0; g < 36; ++g) {
      const int k = static_cast<int>(rng.uniform_int(21));
      text_2015 += " " + std::vector<std::string>{"0", "0.05", "0.1", "0.15", "0.2", "0.25",
                                                  "0.3", "0.35", "0.4", "0.45", "0.5", "0.55",
                                                  "0.6", "0.65", "0.7", "0.75", "0.8", "0.85",
                                                  "0.9", "0.95", "1"}[static_cast<std::size_t>(k)];
      genome[static_cast<std::size_t>(g)] = rng.uniform01();
      text_continuous += fmt::format(" {}", genome[static_cast<std::size_t>(g)]);
    }
    continuous_genomes.push_back(genome);
    text_2015 += "\n";
    text_continuous += "\n";
  }
  spit(dir / "2015.dat", text_2015);
  spit(dir / "continuous.dat", text_continuous);
  for (const auto& [file, text] : {std::pair{"2015.dat", text_2015},
                                   std::pair{"continuous.dat", text_continuous}}) {
    const MapFile imported =
        read_ite2015_text(dir / file, qd::Grid::hexapod_duty(), 36, MapInfo{});
    write_map(dir / (std::string(file) + ".map"), imported);
    const MapFile back = read_map(dir / (std::string(file) + ".map"));
    EXPECT_EQ(back.elites, imported.elites) << file;
    if (std::string(file) == "2015.dat") {
      // the genes are exactly k / 20 (the sampled emitter's values), and the export is the input
      for (const auto& e : back.elites) {
        for (double g : e.genome) {
          EXPECT_EQ(g, std::round(g * 20.0) / 20.0);
        }
      }
      std::istringstream expected(text_2015);
      std::istringstream exported(to_ite2015_text(back));
      std::string a;
      std::string b;
      std::multiset<std::string> lines_in;
      std::multiset<std::string> lines_out;
      while (std::getline(expected, a)) {
        lines_in.insert(a);
      }
      while (std::getline(exported, b)) {
        lines_out.insert(b);
      }
      EXPECT_EQ(lines_out, lines_in);  // the export writes in cell order
    } else {
      std::multiset<std::vector<double>> in(continuous_genomes.begin(), continuous_genomes.end());
      std::multiset<std::vector<double>> out;
      for (const auto& e : back.elites) {
        out.insert(e.genome);
      }
      EXPECT_EQ(out, in);  // shortest round-trip decimals: every double comes back
      spit(dir / "again.dat", to_ite2015_text(back));
      // (the evaluation index is the line number, so it follows the export's cell order)
      const MapFile again =
          read_ite2015_text(dir / "again.dat", qd::Grid::hexapod_duty(), 36, MapInfo{});
      ASSERT_EQ(again.elites.size(), back.elites.size());
      for (std::size_t i = 0; i < again.elites.size(); ++i) {
        EXPECT_EQ(again.elites[i].genome, back.elites[i].genome);
        EXPECT_EQ(again.elites[i].descriptor, back.elites[i].descriptor);
        EXPECT_EQ(again.elites[i].fitness, back.elites[i].fitness);
        EXPECT_EQ(again.elites[i].cell_index, back.elites[i].cell_index);
      }
    }
  }
}

TEST(MapIoTest, CsvHasAHeaderAndOneRowPerElite) {
  const MapFile map = sample_map(100);
  const std::string csv = to_csv(map);
  std::istringstream s(csv);
  std::string header;
  std::getline(s, header);
  EXPECT_THAT(header, testing::StartsWith("cell_index,evaluation_index,fitness,d0,"));
  EXPECT_THAT(header, testing::EndsWith(",p35"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'),
            static_cast<long>(map.elites.size()) + 1);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 3 + 6 + 36 - 1);
}

}  // namespace
}  // namespace ite::io
