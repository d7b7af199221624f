#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "ite/sim/mujoco/mjcf_robot.hpp"

namespace ite::robots::mjcf {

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
/// key, value and the expectation). Names are checked against the MJCF by
/// `sim::mujoco::MjcfRobot`.
/// @param model_override if not empty, the MJCF to use instead of `model`
/// @throws ite::ConfigError naming the file, the key and the expectation; ite::IoError if the
///         file cannot be read
[[nodiscard]] sim::mujoco::MjcfRobotConfig load_robot_config(
    const std::filesystem::path& path, const std::filesystem::path& model_override = {});

/// The config as a robot config file (every key; `model` is `config.model_path` as it is, so
/// write an absolute path where the file may move): `load_robot_config` of it gives `config`
/// back (but `source` and the damage and slope, which come from flags).
[[nodiscard]] std::string robot_config_to_toml(const sim::mujoco::MjcfRobotConfig& config);

}  // namespace ite::robots::mjcf
