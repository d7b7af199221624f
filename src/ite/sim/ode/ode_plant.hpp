#pragma once

#include <memory>
#include <string>

#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"

namespace ite::sim::ode {

/// Builds a plant on the Open Dynamics Engine, reproducing the 2015 simulator (ITE_SPEC.md,
/// "The 2015 simulator in detail"): `dWorldStep`, a hash space, an infinite ground plane, soft
/// slipping contacts, each joint a hinge plus a one-axis Euler angular motor driven as a
/// velocity servo from the angle ODE computed at the previous step.
///
/// The plant owns its own ODE world, space and joint groups: create one per thread.
/// ODE's error and debug handlers are installed so that an internal assertion during a step
/// makes that step fail (`StepResult::ok == false`) instead of aborting the process.
/// @param model kept by reference: it must outlive the plant
/// @throws ite::ConfigError if the world config is invalid, std::invalid_argument if the model
///         is, ite::SimError if ODE fails while building the robot
[[nodiscard]] std::unique_ptr<Plant> make_ode_plant(const RobotModel& model,
                                                    const WorldConfig& config);

/// ODE's version and build configuration, e.g. "ODE 0.16.2 (ODE_double_precision ...)".
[[nodiscard]] std::string engine_version();

}  // namespace ite::sim::ode
