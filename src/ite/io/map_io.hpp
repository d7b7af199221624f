#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ite/qd/archive.hpp"

namespace ite::io {

/// The map format version this build writes and the newest it reads (docs/map_format.md).
inline constexpr int kMapFormatVersion = 1;

/// Everything a map says about itself besides its elites (the `map.toml` header).
struct MapInfo {
  std::string robot{"hexapod"};
  std::string descriptor{"duty"};
  std::string damage{"intact"};         ///< the robot the map was made on
  /// the variation operator, e.g. "sampled", "cma_me(sigma0=0.1, lambda=14) x 28" or
  /// "multi(bandit: iso_line, cma_me(...))" (the emitter set of the run)
  std::string emitter{"sampled"};
  std::string code_version;             ///< ite version and git revision
  std::string engine;                   ///< physics engine and version
  /// which physics made the map: "ode" or "mujoco" (maps written before the field read as ode)
  std::string physics{"ode"};
  std::string created_utc;              ///< ISO 8601, set by write_map when empty
  std::uint64_t seed{0};
  std::uint64_t num_evaluations{0};
  std::uint64_t num_generations{0};
  /// evaluation settings (variant, duration_s, dt_s, slope_deg, ...), as given
  std::map<std::string, std::string> evaluation;
};

/// A behaviour-performance map as stored on disk; also a MAP-Elites checkpoint when
/// `rng_state` is set.
struct MapFile {
  MapInfo info;
  qd::CellSpace cells{qd::Grid::hexapod_duty()};
  qd::ArchiveConfig archive_config;
  std::size_t genome_dim{0};
  std::vector<qd::Elite> elites;  ///< in cell order
  std::optional<std::string> rng_state;  ///< MAP-Elites generator (checkpoints only)
  /// the emitter's state (`qd::Emitter::state()`; checkpoints of adaptive emitters only: absent
  /// for stateless emitters and in maps written before emitters had state)
  std::optional<std::string> emitter_state;

  /// Builds an archive holding the elites.
  /// @throws std::invalid_argument when an elite does not fit the cells
  [[nodiscard]] qd::Archive to_archive() const;
};

/// Collects a map from an archive (elites in cell order).
[[nodiscard]] MapFile map_from_archive(const qd::Archive& archive, MapInfo info);

/// Writes `dir/map.toml` and its payload `dir/map.<evaluations>.bin` so that an interruption at
/// any point leaves either the previous map or the new one readable: the payload is written
/// first under a new name, then `map.toml` (which names it and holds its checksum) is replaced
/// atomically, then older payloads are removed. Creates `dir` if needed.
/// @throws ite::IoError naming the path
void write_map(const std::filesystem::path& dir, const MapFile& map);

/// Reads a map written by `write_map`.
/// @param path the map's directory or its `map.toml`
/// @throws ite::IoError naming the file and what is wrong: missing, not a map, a newer format
///         version, a missing/truncated/corrupted payload (size, zlib or CRC-32 mismatch), or
///         an inconsistent elite (wrong size, non-finite value, cell index not the descriptor's)
[[nodiscard]] MapFile read_map(const std::filesystem::path& path);

/// The `map.toml` of a map directory (or `path` itself when it is a file).
[[nodiscard]] std::filesystem::path map_header_path(const std::filesystem::path& path);

}  // namespace ite::io
