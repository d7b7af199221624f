#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// Flags of `ite experiment damage|knockouts|slopes`.
struct HexapodExperimentOptions {
  std::string scale{"small"};
  std::string out;
  int threads{0};
  std::vector<std::string> maps;
  int replicates{0};  ///< 0: by scale
  int trials{0};      ///< 0: by experiment
  std::vector<std::string> only;
  std::vector<std::string> methods;
  std::uint64_t seed{1};
  std::uint64_t map_evals{0};  ///< descriptors: 0 = by scale
  std::string physics{"ode"};  ///< the simulated damaged robot's engine
  bool json{false};
  bool quiet{false};
};

/// Adds the hexapod experiments (damage, knockouts, slopes, descriptors) under `ite experiment`.
/// Under mpirun, rank r runs the adaptations i with i mod size == r (each rank with its own
/// threads) and rank 0 merges the results.
void add_hexapod_experiments(CLI::App& experiment, Distributed& dist);

}  // namespace ite::app
