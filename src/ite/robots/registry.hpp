#pragma once

// The robot registry: the one place that turns a robot's name into a robot (and the only
// `#ifdef ITE_WITH_MUJOCO` outside src/ite/sim). A new robot is a folder under src/ite/robots/
// with a `run::Robot` and one line here.
#include <memory>
#include <string>
#include <vector>

#include "ite/run/robot.hpp"

namespace ite::robots {

/// Builds the robot `spec` names, in its condition.
/// @throws ite::ConfigError naming the field, value and what was expected (an unknown robot, a
///         bad damage, a field that does not apply to this robot, a bad config file);
///         ite::SimError when the robot cannot be simulated (it does not settle)
[[nodiscard]] std::unique_ptr<run::Robot> make_robot(const run::RobotSpec& spec);

/// Whether `make_robot` takes this name in this build ("arm", "mjcf:anything.xml", ...).
[[nodiscard]] bool knows_robot(const std::string& name);

/// The robot names `make_robot` takes, as users write them: "hexapod", "arm", "mjcf:FILE.xml"
/// (those this build has: no hexapod without ODE, no MJCF robots without MuJoCo).
[[nodiscard]] std::vector<std::string> robot_names();

}  // namespace ite::robots
