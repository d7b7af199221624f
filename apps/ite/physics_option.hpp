#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "ite/sim/physics.hpp"

namespace ite::app {

/// The engine chosen with `--physics` and its settings.
struct PhysicsChoice {
  sim::Physics physics{sim::Physics::kOde};
  sim::mujoco::MujocoConfig mujoco;

  [[nodiscard]] sim::PlantFactory factory() const { return sim::plant_factory(physics, mujoco); }
};

/// Adds `--physics ode|mujoco` (default ode) to a command, storing the raw value.
void add_physics_option(CLI::App& cmd, std::string& value);

/// Checks the `--physics` value.
/// @throws ite::ConfigError naming the flag and value
[[nodiscard]] PhysicsChoice resolve_physics(const std::string& value);

/// Checks a `--dt` value given for MuJoCo (its physics step).
/// @throws ite::ConfigError naming the flag and value
[[nodiscard]] double mujoco_dt_flag_s(double dt_s);

/// `ite model export --physics mujoco --out FILE.xml [--damage ...] [--slope DEG] [--dt S]`.
void add_model_command(CLI::App& app);

}  // namespace ite::app
