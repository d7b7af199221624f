#pragma once

// The settings of an arm map run (`ite map --robot arm`, robots::arm::ArmRobot);
// configs/map_arm.toml lists every key.
#include <cstdint>
#include <filesystem>
#include <string>

#include "ite/qd/map_elites.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/robots/arm/arm.hpp"
#include "ite/robots/arm/evaluator.hpp"

namespace ite::robots::arm {

/// An arm map run's settings (docs/arm.md). Defaults: 400 random controllers, generations of 400,
/// polynomial mutation with eta 10 and rate 1/8, 100 x 100 cells, a checkpoint every 100
/// generations, seed 1, no budget.
struct ArmMapConfig {
  std::uint64_t evaluations{0};  ///< the budget; 0: none configured
  std::uint64_t seed{1};
  int cells_per_dim{kDefaultCellsPerDim};
  int checkpoint_every{100};  ///< generations between checkpoints, >= 1
  qd::MapElitesConfig map_elites{};
  qd::PolynomialEmitterConfig polynomial{
      .genome_dim = kNumJoints, .eta = 10.0, .mutation_rate = 1.0 / kNumJoints};

  ArmMapConfig();

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;

  /// @returns the resolved configuration as TOML (a run directory's config.toml), which
  ///          `load_arm_map_config` reads back to this configuration
  [[nodiscard]] std::string to_toml() const;
};

/// Overlays the TOML file `path` on `config`, then validates it. Unknown sections and keys are
/// errors; `[map] robot`, when given, must be "arm".
/// @throws ite::IoError when the file cannot be opened; ite::ConfigError "FILE:LINE: ..." for a
///         syntax error, an unknown key or a bad value, and "FILE: ..." when the result is invalid
void load_arm_map_config(const std::filesystem::path& path, ArmMapConfig& config);

}  // namespace ite::robots::arm
