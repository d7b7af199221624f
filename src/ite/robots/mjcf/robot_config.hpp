#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ite::robots::mjcf {

/// One periodic signal of a user's robot: its (alpha, phi, tau) drive the listed actuators, each
/// as ctrl = mid + sign * half_range * s(t), with [mid - half_range, mid + half_range] the
/// actuator's control range (or `ctrl_range`) and s in [-alpha, alpha] the paper's smoothed
/// square wave (docs/mujoco.md, "Your own robot").
struct SignalGroup {
  std::string name;
  std::vector<std::string> actuators;
  std::vector<double> signs;  ///< one per actuator (+1 or -1: mirrored signals); empty = all +1
  /// overrides the actuators' ctrlrange when lower < upper
  double ctrl_lower{0.0};
  double ctrl_upper{0.0};
};

/// A legged robot from the user's MJCF: which actuators the periodic controller drives, which
/// geoms are feet (one duty-factor dimension each), the trial and the fitness.
struct MjcfRobotConfig {
  std::filesystem::path model_path;                   ///< the MJCF file
  std::string source;                                 ///< where the config came from, for messages
  std::string base_body;                              ///< its displacement is the fitness
  std::array<double, 3> forward_axis{1.0, 0.0, 0.0};  ///< fitness = base displacement . axis
  std::vector<SignalGroup> signals;
  std::vector<std::string> feet;  ///< geom names
  std::string ground_geom{"floor"};
  double duration_s{5.0};
  double control_dt_s{0.01};  ///< targets and contact samples; a multiple of the MJCF timestep
  double settle_s{0.5};       ///< before the first trial, at mid control, once
  /// damage: these bodies and everything below them are removed (made massless ghosts that
  /// touch nothing; their actuators exert nothing; their feet give duty factor 0)
  std::vector<std::string> missing_bodies;
  /// damage: these actuators exert nothing (their joints go limp)
  std::vector<std::string> unpowered_actuators;
  /// the ground's slope along `forward_axis` (positive: uphill), simulated by tilting gravity
  /// (the MJCF's gravity must point along -z); in [-pi/4, pi/4]
  double slope_rad{0.0};

  /// genome = (alpha, phi, tau) per signal group
  [[nodiscard]] int genome_dim() const { return 3 * static_cast<int>(signals.size()); }

  [[nodiscard]] int num_feet() const { return static_cast<int>(feet.size()); }
};

/// Parses `--robot mjcf:FILE.xml`: the MJCF path after "mjcf:".
/// @throws ite::ConfigError naming the value when it does not start with "mjcf:" or names no file
[[nodiscard]] std::filesystem::path parse_robot_flag(std::string_view value);

/// Reads a robot config (TOML, docs/mujoco.md "Your own robot"):
///
///     model = "quadruped.xml"          # MJCF, relative to the config file
///     base_body = "torso"
///     forward_axis = [1, 0, 0]
///     feet = ["fl_foot", "fr_foot", "hl_foot", "hr_foot"]
///     ground_geom = "floor"            # default "floor"
///     duration_s = 5.0                 # defaults: 5 s, control every 0.01 s, settle 0.5 s
///     [[signal]]
///     name = "hips_diagonal"
///     actuators = ["fl_hip", "hr_hip"]
///     signs = [1, -1]                  # optional; mirrored signals
///     ctrl_range = [-0.5, 0.5]         # optional; default the actuators' ctrlrange
///
/// Unknown keys, wrong types and missing required keys are errors (io::TomlReader: file, line,
/// key, value and the expectation). Names are checked against the MJCF by `MjcfModel`
/// (model.hpp).
/// @param model_override if not empty, the MJCF to use instead of `model`
/// @throws ite::ConfigError naming the file, the key and the expectation; ite::IoError if the
///         file cannot be read
[[nodiscard]] MjcfRobotConfig load_robot_config(
    const std::filesystem::path& path, const std::filesystem::path& model_override = {});

/// The config as a robot config file (every key; `model` is `config.model_path` as it is, so
/// write an absolute path where the file may move): `load_robot_config` of it gives `config`
/// back (but `source` and the damage and slope, which come from flags).
[[nodiscard]] std::string robot_config_to_toml(const MjcfRobotConfig& config);

}  // namespace ite::robots::mjcf
