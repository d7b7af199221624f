#pragma once

// The hexapod's map configuration: everything a map run of the hexapod is made with, read from
// a TOML file (configs/map_hexapod.toml lists every key) over the paper's defaults, and
// written back, resolved, to each run directory (DIR/config.toml).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ite/qd/emitter_config.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/robots/hexapod/evaluator.hpp"

namespace ite::robots::hexapod {

/// Everything `ite map` runs the hexapod with; defaults = Cully et al. 2015 (ITE_SPEC.md). A
/// TOML file (`--config`) overlays the defaults; see configs/map_hexapod.toml for every key.
struct MapRunConfig {
  std::string robot{"hexapod"};
  std::string descriptor{"duty"};
  std::uint64_t evaluations{0};  ///< total budget (0: must come from --evals)
  std::uint64_t seed{1};
  int checkpoint_every{10};  ///< generations between checkpoints
  /// "grid": the descriptor's regular grid (the paper); "cvt": a centroidal Voronoi
  /// tessellation of the same box with `cvt_cells` cells (for many-dimensional descriptors)
  std::string cells{"grid"};
  int cvt_cells{10000};
  int cvt_samples{100000};
  qd::MapElitesConfig map_elites{};
  /// the emitter (`[emitter]`); type multi runs `children` side by side
  qd::EmitterConfig emitter{};
  EvalConfig evaluation{};
  double slope_deg{0.0};
  std::vector<std::string> damage;
  /// the physics engine: "ode" (the 2015 simulator) or "mujoco" (map.physics, or --physics)
  std::string physics{"ode"};

  MapRunConfig();

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;

  /// The resolved configuration as TOML (every key), written to each run directory.
  [[nodiscard]] std::string to_toml() const;
};

/// Overlays a TOML file on `config`. Unknown keys and wrong types are errors.
/// @throws ite::ConfigError naming the file, line, key, value and what was expected;
///         ite::IoError when the file cannot be read
void load_map_config(const std::filesystem::path& path, MapRunConfig& config);

}  // namespace ite::robots::hexapod
