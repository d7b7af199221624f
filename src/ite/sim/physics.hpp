#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "ite/sim/mujoco/mjcf.hpp"
#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"

namespace ite::sim {

/// The physics engines a plant can run on.
enum class Physics {
  kOde,     ///< Open Dynamics Engine: the 2015 simulator, reproduced (the default)
  kMujoco,  ///< MuJoCo 2.2.2: faster, soft contacts; its maps are its own (docs/mujoco.md)
};

/// Makes a plant for a robot model in a world. Called once per worker thread.
using PlantFactory = std::function<std::unique_ptr<Plant>(const RobotModel&, const WorldConfig&)>;

/// "ode" or "mujoco".
[[nodiscard]] std::string_view physics_name(Physics physics);

/// Parses a `--physics` value (or a map file's `physics` field).
/// @param source what the value came from, for the message (e.g. "--physics")
/// @throws ite::ConfigError naming the source and the value, expecting ode or mujoco; also for
///         mujoco when ite was built without it
[[nodiscard]] Physics parse_physics(std::string_view value, std::string_view source);

/// Whether this build has the MuJoCo backend (CMake option ITE_WITH_MUJOCO).
[[nodiscard]] bool has_mujoco();

/// A factory for the given engine. The MuJoCo factory compiles the model once and shares it
/// (read-only) between the plants it makes for the same robot and world.
/// @param mujoco MuJoCo's settings (ignored for ODE)
/// @throws ite::ConfigError for mujoco in a build without it, or if `mujoco` is invalid
[[nodiscard]] PlantFactory plant_factory(Physics physics, const mujoco::MujocoConfig& mujoco = {});

/// The engine's name and version, e.g. "ODE 0.16.2 (...)" or "MuJoCo 2.2.2".
[[nodiscard]] std::string engine_version(Physics physics);

}  // namespace ite::sim
