#include "ite/io/map_io.hpp"

#include <zlib.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>
#include <unordered_set>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"

namespace ite::io {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the map payload is little-endian; add byte swapping for this host");

constexpr std::string_view kFormatName = "ite-map";
constexpr std::string_view kPayloadMagic = "ITEMAPB1";

std::string now_utc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::array<char, 32> buf{};
  std::strftime(buf.data(), buf.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf.data();
}

template <typename T>
void put(std::string& out, T value) {
  std::array<char, sizeof(T)> bytes{};
  std::memcpy(bytes.data(), &value, sizeof(T));
  out.append(bytes.data(), bytes.size());
}

/// reads little-endian values from a byte buffer, failing with the map's path
class Reader {
 public:
  Reader(std::string_view data, std::string path) : data_(data), path_(std::move(path)) {}

  template <typename T>
  T get() {
    if (pos_ + sizeof(T) > data_.size()) {
      throw IoError(fmt::format("{}: payload ends early at byte {} (truncated or corrupted)",
                                path_, pos_));
    }
    T value{};
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }

 private:
  std::string_view data_;
  std::string path_;
  std::size_t pos_{0};
};

template <typename T>
toml::array to_array(const std::vector<T>& v) {
  toml::array a;
  for (const T& x : v) {
    if constexpr (std::is_integral_v<T>) {
      a.push_back(static_cast<std::int64_t>(x));
    } else {
      a.push_back(x);
    }
  }
  return a;
}

std::string binning_name(qd::BinningMode mode) {
  return mode == qd::BinningMode::kRound ? "round" : "uniform";
}

/// field access on the parsed header with errors naming the file, the key and the expectation
class Header {
 public:
  Header(const toml::table& table, std::string path) : table_(table), path_(std::move(path)) {}

  [[nodiscard]] const toml::node& node(std::string_view key) const {
    const toml::node_view<const toml::node> n = table_.at_path(key);
    if (!n) {
      throw IoError(fmt::format("{}: missing key '{}'", path_, key));
    }
    return *n.node();
  }

  [[nodiscard]] std::string string(std::string_view key) const {
    const auto v = node(key).value<std::string>();
    if (!v) {
      throw IoError(fmt::format("{}: '{}' must be a string", path_, key));
    }
    return *v;
  }

  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback) const {
    return table_.at_path(key) ? string(key) : fallback;
  }

  [[nodiscard]] std::int64_t integer(std::string_view key, std::int64_t min,
                                     std::int64_t max) const {
    const auto v = node(key).value_exact<std::int64_t>();
    if (!v || *v < min || *v > max) {
      throw IoError(fmt::format("{}: '{}' must be an integer in [{}, {}]", path_, key, min, max));
    }
    return *v;
  }

  [[nodiscard]] double real(std::string_view key) const {
    const auto v = node(key).value<double>();
    if (!v || !std::isfinite(*v)) {
      throw IoError(fmt::format("{}: '{}' must be a finite number", path_, key));
    }
    return *v;
  }

  [[nodiscard]] std::vector<double> reals(std::string_view key) const {
    const toml::array* a = node(key).as_array();
    if (a == nullptr) {
      throw IoError(fmt::format("{}: '{}' must be an array of numbers", path_, key));
    }
    std::vector<double> out;
    for (const toml::node& e : *a) {
      const auto v = e.value<double>();
      if (!v || !std::isfinite(*v)) {
        throw IoError(fmt::format("{}: '{}' must hold finite numbers", path_, key));
      }
      out.push_back(*v);
    }
    return out;
  }

  [[nodiscard]] const std::string& path() const { return path_; }

  [[nodiscard]] const toml::table& table() const { return table_; }

 private:
  const toml::table& table_;
  std::string path_;
};

std::string read_file(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError(fmt::format("{}: cannot open the {}", path.string(), what));
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

qd::Archive MapFile::to_archive() const {
  qd::Archive archive(cells, archive_config);
  for (const qd::Elite& e : elites) {
    archive.restore(e);
  }
  return archive;
}

MapFile map_from_archive(const qd::Archive& archive, MapInfo info) {
  MapFile map;
  map.info = std::move(info);
  map.cells = archive.cells();
  map.archive_config = archive.config();
  map.genome_dim = archive.genome_dim();
  archive.for_each_elite([&](const qd::Elite& e) { map.elites.push_back(e); });
  return map;
}

std::filesystem::path map_header_path(const std::filesystem::path& path) {
  return std::filesystem::is_directory(path) ? path / "map.toml" : path;
}

void write_map(const std::filesystem::path& dir, const MapFile& map) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw IoError(fmt::format("{}: cannot create the map directory: {}", dir.string(),
                              ec.message()));
  }
  const std::size_t descriptor_dim = std::visit([](const auto& c) { return c.num_dims(); },
                                                map.cells);
  // payload: header, elites, then the CVT centroids
  std::string raw;
  raw.append(kPayloadMagic);
  put<std::uint64_t>(raw, map.elites.size());
  put<std::uint64_t>(raw, map.genome_dim);
  put<std::uint64_t>(raw, descriptor_dim);
  const std::vector<double>* centroids = nullptr;
  if (const auto* cvt = std::get_if<qd::Cvt>(&map.cells)) {
    centroids = &cvt->centroids();
  }
  put<std::uint64_t>(raw, centroids != nullptr ? centroids->size() : 0);
  for (const qd::Elite& e : map.elites) {
    if (e.genome.size() != map.genome_dim || e.descriptor.size() != descriptor_dim) {
      throw IoError(fmt::format("{}: elite of cell {} has {} genes and {} descriptor values, "
                                "expected {} and {}",
                                dir.string(), e.cell_index, e.genome.size(),
                                e.descriptor.size(), map.genome_dim, descriptor_dim));
    }
    put<std::int64_t>(raw, e.cell_index);
    put<std::uint64_t>(raw, e.evaluation_index);
    put<double>(raw, e.fitness);
    for (double d : e.descriptor) {
      put<double>(raw, d);
    }
    for (double g : e.genome) {
      put<double>(raw, g);
    }
  }
  if (centroids != nullptr) {
    for (double c : *centroids) {
      put<double>(raw, c);
    }
  }
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uInt>(raw.size())));
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK) {
    throw IoError(fmt::format("{}: zlib failed to compress the map", dir.string()));
  }
  packed.resize(packed_size);
  const std::string payload_name = fmt::format("map.{}.bin", map.info.num_evaluations);

  // header
  toml::table t;
  t.insert("format", std::string(kFormatName));
  t.insert("format_version", kMapFormatVersion);
  toml::table m;
  m.insert("robot", map.info.robot);
  m.insert("descriptor", map.info.descriptor);
  m.insert("damage", map.info.damage);
  m.insert("emitter", map.info.emitter);
  m.insert("code_version", map.info.code_version);
  m.insert("engine", map.info.engine);
  m.insert("physics", map.info.physics);
  m.insert("created_utc", map.info.created_utc.empty() ? now_utc() : map.info.created_utc);
  m.insert("seed", static_cast<std::int64_t>(map.info.seed));
  m.insert("evaluations", static_cast<std::int64_t>(map.info.num_evaluations));
  m.insert("generations", static_cast<std::int64_t>(map.info.num_generations));
  m.insert("elites", static_cast<std::int64_t>(map.elites.size()));
  m.insert("genome_dim", static_cast<std::int64_t>(map.genome_dim));
  t.insert("map", m);
  toml::table c;
  std::visit(
      [&](const auto& cells) {
        using T = std::decay_t<decltype(cells)>;
        if constexpr (std::is_same_v<T, qd::Grid>) {
          c.insert("kind", "grid");
          c.insert("cells_per_dim", to_array(cells.config().cells_per_dim));
          c.insert("lower", to_array(cells.config().lower));
          c.insert("upper", to_array(cells.config().upper));
          c.insert("binning", binning_name(cells.config().binning));
        } else {
          c.insert("kind", "cvt");
          c.insert("num_cells", static_cast<std::int64_t>(cells.num_cells()));
          c.insert("lower", to_array(cells.lower()));
          c.insert("upper", to_array(cells.upper()));
        }
      },
      map.cells);
  t.insert("cells", c);
  toml::table a;
  a.insert("insertion_rule",
           map.archive_config.insertion_rule == qd::InsertionRule::kPaper ? "paper" : "elitist");
  a.insert("epsilon", map.archive_config.epsilon);
  a.insert("qd_score_offset", map.archive_config.qd_score_offset);
  t.insert("archive", a);
  toml::table ev;
  for (const auto& [k, v] : map.info.evaluation) {
    ev.insert(k, v);
  }
  t.insert("evaluation", ev);
  toml::table p;
  p.insert("file", payload_name);
  p.insert("compression", "zlib");
  p.insert("bytes", static_cast<std::int64_t>(packed.size()));
  p.insert("uncompressed_bytes", static_cast<std::int64_t>(raw.size()));
  p.insert("crc32", fmt::format("{:08x}", crc));
  p.insert("layout",
           "little-endian: magic 'ITEMAPB1'; u64 elites, genome_dim, descriptor_dim, "
           "centroid values; per elite: i64 cell, u64 evaluation, f64 fitness, "
           "f64[descriptor_dim] descriptor, f64[genome_dim] genome; then f64 centroids");
  t.insert("payload", p);
  if (map.rng_state || (map.emitter_state && !map.emitter_state->empty())) {
    toml::table ck;
    if (map.rng_state) {
      ck.insert("rng_state", *map.rng_state);
    }
    if (map.emitter_state && !map.emitter_state->empty()) {
      ck.insert("emitter_state", *map.emitter_state);
    }
    t.insert("checkpoint", ck);
  }
  std::ostringstream header;
  header << "# ite behaviour-performance map (docs/map_format.md)\n" << t << "\n";

  write_file_atomically(dir / payload_name, packed);
  write_file_atomically(dir / "map.toml", header.str());
  // older payloads are no longer referenced
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name != payload_name && name.starts_with("map.") && name.ends_with(".bin")) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
}

MapFile read_map(const std::filesystem::path& path) {
  const std::filesystem::path header_path = map_header_path(path);
  const std::string where = header_path.string();
  const std::string text = read_file(header_path, "map header (map.toml)");
  toml::table table;
  try {
    table = toml::parse(text, where);
  } catch (const toml::parse_error& e) {
    throw IoError(fmt::format("{}:{}: not a valid map header: {}", where,
                              e.source().begin.line, e.description()));
  }
  const Header h(table, where);
  if (!table.at_path("format") || h.string("format") != kFormatName) {
    throw IoError(fmt::format("{}: not an ite map (expected format = \"{}\")", where,
                              kFormatName));
  }
  const std::int64_t version = h.integer("format_version", 1, 1 << 20);
  if (version > kMapFormatVersion) {
    throw IoError(fmt::format("{}: format_version {} was written by a newer ite; this ite reads "
                              "up to version {}",
                              where, version, kMapFormatVersion));
  }
  MapFile map;
  map.info.robot = h.string("map.robot");
  map.info.descriptor = h.string("map.descriptor");
  map.info.damage = h.string_or("map.damage", "intact");
  map.info.emitter = h.string_or("map.emitter", "");
  map.info.code_version = h.string_or("map.code_version", "");
  map.info.engine = h.string_or("map.engine", "");
  map.info.physics = h.string_or("map.physics", "ode");
  if (map.info.physics != "ode" && map.info.physics != "mujoco") {
    throw IoError(fmt::format("{}: map.physics = '{}', expected 'ode' or 'mujoco'", where,
                              map.info.physics));
  }
  map.info.created_utc = h.string_or("map.created_utc", "");
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  map.info.seed = static_cast<std::uint64_t>(h.integer("map.seed", 0, kMax));
  map.info.num_evaluations = static_cast<std::uint64_t>(h.integer("map.evaluations", 0, kMax));
  map.info.num_generations = static_cast<std::uint64_t>(h.integer("map.generations", 0, kMax));
  const auto num_elites = static_cast<std::uint64_t>(h.integer("map.elites", 0, kMax));
  map.genome_dim = static_cast<std::size_t>(h.integer("map.genome_dim", 0, 1 << 20));
  if (const toml::table* ev = table["evaluation"].as_table()) {
    for (const auto& [k, v] : *ev) {
      if (const auto s = v.value<std::string>()) {
        map.info.evaluation[std::string(k.str())] = *s;
      }
    }
  }
  // cells
  const std::string kind = h.string("cells.kind");
  const std::vector<double> lower = h.reals("cells.lower");
  const std::vector<double> upper = h.reals("cells.upper");
  std::int64_t num_cvt_cells = 0;
  try {
    if (kind == "grid") {
      qd::GridConfig g;
      for (double n : h.reals("cells.cells_per_dim")) {
        // checked before the conversion: a value beyond int's range is undefined behaviour
        if (!(n >= 1.0 && n <= 1048576.0) || n != std::floor(n)) {
          throw IoError(fmt::format(
              "{}: 'cells.cells_per_dim' holds {}, expected integers in [1, 1048576]", where, n));
        }
        g.cells_per_dim.push_back(static_cast<int>(n));
      }
      g.lower = lower;
      g.upper = upper;
      const std::string binning = h.string("cells.binning");
      if (binning != "round" && binning != "uniform") {
        throw IoError(fmt::format("{}: cells.binning = '{}', expected 'round' or 'uniform'",
                                  where, binning));
      }
      g.binning = binning == "round" ? qd::BinningMode::kRound : qd::BinningMode::kUniform;
      map.cells = qd::Grid(g);
    } else if (kind == "cvt") {
      num_cvt_cells = h.integer("cells.num_cells", 1, 1 << 26);
    } else {
      throw IoError(fmt::format("{}: cells.kind = '{}', expected 'grid' or 'cvt'", where, kind));
    }
  } catch (const IoError&) {
    throw;  // names the file already
  } catch (const std::exception& e) {
    // the grid's own checks (ConfigError, std::invalid_argument) do not know the file
    throw IoError(fmt::format("{}: invalid [cells]: {}", where, e.what()));
  }
  // archive
  const std::string rule = h.string("archive.insertion_rule");
  if (rule != "paper" && rule != "elitist") {
    throw IoError(fmt::format("{}: archive.insertion_rule = '{}', expected 'paper' or "
                              "'elitist'",
                              where, rule));
  }
  map.archive_config.insertion_rule =
      rule == "paper" ? qd::InsertionRule::kPaper : qd::InsertionRule::kElitist;
  map.archive_config.epsilon = h.real("archive.epsilon");
  map.archive_config.qd_score_offset = h.real("archive.qd_score_offset");
  if (table.at_path("checkpoint.rng_state")) {
    map.rng_state = h.string("checkpoint.rng_state");
    try {
      Rng(0).set_state(*map.rng_state);  // either algorithm's text (the text names it)
    } catch (const std::invalid_argument& e) {
      throw IoError(fmt::format("{}: checkpoint.rng_state: {}", where, e.what()));
    }
  }
  if (table.at_path("checkpoint.emitter_state")) {
    map.emitter_state = h.string("checkpoint.emitter_state");
  }

  // payload
  const std::string payload_name = h.string("payload.file");
  if (payload_name.find('/') != std::string::npos || payload_name.empty()) {
    throw IoError(fmt::format("{}: payload.file = '{}' must be a file name in the map's "
                              "directory",
                              where, payload_name));
  }
  if (h.string("payload.compression") != "zlib") {
    throw IoError(fmt::format("{}: payload.compression must be 'zlib'", where));
  }
  const auto bytes = static_cast<std::size_t>(h.integer("payload.bytes", 0, kMax));
  const auto raw_bytes = static_cast<std::size_t>(h.integer("payload.uncompressed_bytes", 0,
                                                            std::int64_t{1} << 40));
  // the payload's size follows from the header's counts: a larger claim is refused before any
  // memory is reserved for it
  {
    constexpr std::uint64_t kMaxRawBytes = std::uint64_t{1} << 40;  // as accepted above
    const std::uint64_t record = 8 * (3 + lower.size() + map.genome_dim);
    const std::uint64_t centroid_bytes =
        8 * static_cast<std::uint64_t>(num_cvt_cells) * lower.size();
    const bool too_large = num_elites > kMaxRawBytes / record || centroid_bytes > kMaxRawBytes;
    const std::uint64_t expected = too_large ? 0 : 8 * 5 + num_elites * record + centroid_bytes;
    if (too_large || expected != raw_bytes) {
      throw IoError(fmt::format(
          "{}: payload.uncompressed_bytes = {}, but {} elites of {} genes and {} descriptor values"
          "{} make {} bytes",
          where, raw_bytes, num_elites, map.genome_dim, lower.size(),
          kind == "cvt" ? fmt::format(" and {} centroids", num_cvt_cells) : "",
          too_large ? std::string("more than 2^40") : std::to_string(expected)));
    }
  }
  // zlib's deflate compresses at most 1032:1
  constexpr std::size_t kMaxDeflateRatio = 1032;
  if (raw_bytes / kMaxDeflateRatio > bytes + 64) {
    throw IoError(fmt::format("{}: payload.uncompressed_bytes = {} cannot come from a payload of "
                              "{} bytes (zlib compresses at most {}:1)",
                              where, raw_bytes, bytes, kMaxDeflateRatio));
  }
  const std::string crc_text = h.string("payload.crc32");
  const std::filesystem::path payload_path = header_path.parent_path() / payload_name;
  const std::string ppath = payload_path.string();
  const std::string packed = read_file(payload_path, "map payload");
  if (packed.size() != bytes) {
    throw IoError(fmt::format("{}: {} bytes, the header says {} (truncated or replaced)", ppath,
                              packed.size(), bytes));
  }
  std::string raw(raw_bytes, '\0');
  uLongf raw_size = static_cast<uLongf>(raw_bytes);
  const int z = uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                           reinterpret_cast<const Bytef*>(packed.data()),
                           static_cast<uLong>(packed.size()));
  if (z != Z_OK || raw_size != raw_bytes) {
    throw IoError(fmt::format("{}: corrupted payload (zlib: {})", ppath,
                              z == Z_OK ? "wrong size" : zError(z)));
  }
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uInt>(raw.size())));
  if (fmt::format("{:08x}", crc) != crc_text) {
    throw IoError(fmt::format("{}: checksum mismatch (CRC-32 {:08x}, the header says {})", ppath,
                              crc, crc_text));
  }
  Reader r(raw, ppath);
  std::array<char, 8> magic{};
  for (char& ch : magic) {
    ch = r.get<char>();
  }
  if (std::string_view(magic.data(), magic.size()) != kPayloadMagic) {
    throw IoError(fmt::format("{}: not an ite map payload", ppath));
  }
  const auto n = r.get<std::uint64_t>();
  const auto genome_dim = r.get<std::uint64_t>();
  const auto descriptor_dim = r.get<std::uint64_t>();
  const auto num_centroid_values = r.get<std::uint64_t>();
  if (n != num_elites || genome_dim != map.genome_dim || descriptor_dim != lower.size()) {
    throw IoError(fmt::format("{}: payload holds {} elites of {} genes and {} descriptor values; "
                              "the header says {}, {} and {}",
                              ppath, n, genome_dim, descriptor_dim, num_elites, map.genome_dim,
                              lower.size()));
  }
  const std::size_t record = 8 * (3 + descriptor_dim + genome_dim);
  if (r.remaining() != n * record + 8 * num_centroid_values) {
    throw IoError(fmt::format("{}: payload size does not match its elite count", ppath));
  }
  if (kind == "grid" && num_centroid_values != 0) {
    throw IoError(fmt::format("{}: {} centroid values in the payload of a grid map, expected 0",
                              ppath, num_centroid_values));
  }
  // the format's invariants, record by record (docs/map_format.md, "Checked on reading")
  const auto bad_record = [&](std::uint64_t i, const std::string& what) {
    return IoError(fmt::format("{}: record {} (of {}): {}", ppath, i, n, what));
  };
  std::unordered_set<std::int64_t> seen_cells;
  seen_cells.reserve(n);
  map.elites.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    qd::Elite e;
    e.cell_index = r.get<std::int64_t>();
    e.evaluation_index = r.get<std::uint64_t>();
    e.fitness = r.get<double>();
    if (!seen_cells.insert(e.cell_index).second) {
      throw bad_record(i, fmt::format("cell {} holds a second elite, expected one per cell",
                                      e.cell_index));
    }
    if (map.info.num_evaluations > 0 && e.evaluation_index >= map.info.num_evaluations) {
      throw bad_record(i, fmt::format("evaluation index {}, expected one below the map's {} "
                                      "evaluations",
                                      e.evaluation_index, map.info.num_evaluations));
    }
    if (!std::isfinite(e.fitness)) {
      throw bad_record(i, fmt::format("fitness {}, expected a finite value", e.fitness));
    }
    e.descriptor.resize(descriptor_dim);
    for (std::size_t k = 0; k < e.descriptor.size(); ++k) {
      e.descriptor[k] = r.get<double>();
      if (!std::isfinite(e.descriptor[k])) {
        throw bad_record(i, fmt::format("descriptor[{}] = {}, expected a finite value", k,
                                        e.descriptor[k]));
      }
    }
    e.genome.resize(genome_dim);
    for (std::size_t k = 0; k < e.genome.size(); ++k) {
      e.genome[k] = r.get<double>();
      if (!(e.genome[k] >= 0.0 && e.genome[k] <= 1.0)) {
        throw bad_record(i, fmt::format("genome[{}] = {}, expected a gene in [0, 1]", k,
                                        e.genome[k]));
      }
    }
    map.elites.push_back(std::move(e));
  }
  if (kind == "cvt") {
    if (num_centroid_values != static_cast<std::uint64_t>(num_cvt_cells) * lower.size()) {
      throw IoError(fmt::format("{}: {} centroid values, expected {} x {}", ppath,
                                num_centroid_values, num_cvt_cells, lower.size()));
    }
    std::vector<double> centroids(num_centroid_values);
    for (double& c : centroids) {
      c = r.get<double>();
    }
    try {
      map.cells = qd::Cvt(std::move(centroids), lower, upper);
    } catch (const std::exception& e) {
      throw IoError(fmt::format("{}: invalid CVT centroids: {}", ppath, e.what()));
    }
  }
  // every elite must be where its descriptor says
  try {
    (void)map.to_archive();
  } catch (const std::exception& e) {
    throw IoError(fmt::format("{}: inconsistent elite: {}", ppath, e.what()));
  }
  return map;
}

}  // namespace ite::io
