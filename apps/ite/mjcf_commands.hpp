#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// Whether a `--robot` value names a user's MJCF robot ("mjcf:FILE.xml").
[[nodiscard]] bool is_mjcf_robot(const std::string& robot);

/// `ite eval --robot mjcf:FILE.xml [--robot-config FILE.toml] --params "..." | --params-file F`
/// @param robot_config default: FILE.toml beside the MJCF
/// @throws ite::ConfigError on bad flags, configs or parameters
void run_mjcf_eval(const std::string& robot,
                   const std::string& robot_config,
                   const std::string& params,
                   const std::string& params_file,
                   const std::vector<std::string>& damages,
                   double slope_deg,
                   int threads,
                   bool json);

struct MjcfMapOptions {
  std::string robot;         ///< "mjcf:FILE.xml"; on --resume, checked against the run's
  std::string robot_config;  ///< default FILE.toml beside the MJCF
  std::uint64_t evals{0};
  int threads{0};
  std::uint64_t seed{0};
  bool seed_given{false};
  std::string out;
  std::string resume;
  bool quiet{false};
  int checkpoint_every{0};
};

/// `ite map --robot mjcf:FILE.xml [--robot-config FILE.toml] --evals N --out DIR [--seed S]`
/// (or `--resume DIR`): MAP-Elites with the paper's settings on a grid of 5 duty-factor bins per
/// foot, with the hexapod's checkpoints, progress, stats.csv and MPI (apps/ite/map_run.hpp);
/// writes a map directory (docs/map_format.md; robot = "mjcf:FILE.xml", physics = "mujoco").
/// A resumed run refuses an MJCF or robot config that changed since it started.
void run_mjcf_map(const MjcfMapOptions& options, Distributed& dist);

struct MjcfAdaptOptions {
  std::string robot;
  std::string robot_config;
  std::string map;
  std::vector<std::string> damages;  ///< missing:BODY | unpowered:ACTUATOR
  double slope_deg{0.0};
  int trials{0};           ///< 0: M-BOA's default budget
  std::string noise{"paper"};  ///< "paper": observations x N(0.95, 0.1^2), as the hexapod's
  std::uint64_t seed{1};   ///< of the noise
  bool quiet{false};
};

/// `ite adapt --robot mjcf:FILE.xml [--robot-config F] --map DIR [--damage missing:BODY |
/// unpowered:ACTUATOR ...] [--slope DEG] [--noise paper|none] [--seed S]`: M-BOA (paper
/// settings) on the map, each trial one run of the damaged robot.
void run_mjcf_adapt(const MjcfAdaptOptions& options);

}  // namespace ite::app
