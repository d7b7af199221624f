#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/robots/hexapod/evaluator.hpp"

namespace ite::app {

/// One emitter of `ite map`: the `[emitter]` table, or one of its `[[emitter.children]]`.
struct EmitterSpec {
  std::string type{"sampled"};  ///< sampled | polynomial | iso_line | cma_me (| multi: top only)
  qd::SampledEmitterConfig sampled{};
  qd::PolynomialEmitterConfig polynomial{};
  qd::IsoLineEmitterConfig iso_line{};
  qd::CmaMeEmitterConfig cma_me{};
  /// cma_me: independent CMA-ME emitters sharing each batch equally (pyribs runs several);
  /// 0: batch_size / lambda (at least 1) in [emitter], 1 in a child
  std::size_t num_emitters{0};
  /// parent selection of sampled, polynomial and iso_line (copied into their configs)
  qd::SelectorConfig selector{};
};

/// Everything `ite map` runs with; defaults = Cully et al. 2015 (ITE_SPEC.md). A TOML file
/// (`--config`) overlays the defaults; see configs/map_hexapod.toml for every key.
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
  /// the emitter (`[emitter]`); type multi runs `children` side by side (`multi`)
  EmitterSpec emitter{};
  qd::MultiEmitterConfig multi{};
  std::vector<EmitterSpec> children;
  robots::hexapod::EvalConfig evaluation{};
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

/// Builds the configured emitter (for 36-gene hexapod genomes, or `genome_dim`).
/// @throws ite::ConfigError when the emitter settings are invalid
[[nodiscard]] std::unique_ptr<qd::Emitter> make_map_emitter(const MapRunConfig& config,
                                                            std::size_t genome_dim);

/// @returns the emitter set as the map header records it: "sampled" (the default), e.g.
///          "cma_me(sigma0=0.1, lambda=14) x 28" or "multi(bandit: iso_line, cma_me(...))"
[[nodiscard]] std::string describe_emitter(const MapRunConfig& config);

}  // namespace ite::app
