#pragma once

#include <string>

#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"

namespace ite::sim::mujoco {

/// MuJoCo-specific physics settings (docs/mujoco.md explains the choices). Everything else
/// (gravity, slope, friction, servo) comes from `WorldConfig` and the `RobotModel`.
struct MujocoConfig {
  /// the physics step; `Plant::step(dt)` takes round(dt / timestep_s) steps of it (at least one)
  double timestep_s{0.005};
  /// constraint solver iterations (Newton; it converges in a few)
  int solver_iterations{20};
  double solver_tolerance{1e-8};
  /// the velocity servo's gain kv: servo torque = clip(kv (omega - joint velocity), +-limit),
  /// omega = clip(gain (target - angle), +-max velocity) (WorldConfig::servo). Integrated
  /// implicitly as joint damping kv plus an applied torque (docs/mujoco.md, "Servo"), so any kv
  /// is stable; the ODE servo is a constraint (kv -> infinity)
  double servo_kv_nm_s{1.0};
  /// reflected rotor inertia of each servo (MuJoCo's joint armature). MuJoCo's Euler step
  /// integrates the servo's damping after the constraint solve, which the contacts do not see;
  /// without armature that mismatch makes a standing robot buzz at steps above ~3 ms
  /// (docs/mujoco.md, "Servo")
  double servo_armature_kg_m2{0.002};

  /// @throws ite::ConfigError naming the field, value and expected range
  void validate() const;
};

/// The MJCF document of a robot in a world: one `<body>` tree rooted at the base (a free joint),
/// one geom per body (box or capsule, uniform density, the body's mass), one hinge per joint
/// (range = the joint's stops; powered joints get damping = servo kv and an unlimited `<motor>`
/// whose control is kv * joint velocity + clip(kv (omega - joint velocity), +-torque limit)), and a
/// ground plane tilted by the slope. Collision filter (contype/conaffinity): the ground touches
/// everything; limbs touch other limbs (a collision event) but not themselves or the base. Joint
/// angles are relative to the construction pose (qpos0 = 0) and, as in the ODE backend, positive
/// for a rotation of the child about -axis (the MJCF hinge axis is -axis).
/// @throws std::invalid_argument if the model is invalid or not a tree (each non-base body must
///         be the child of exactly one joint); ite::ConfigError if a config is invalid
[[nodiscard]] std::string to_mjcf(const RobotModel& model,
                                  const WorldConfig& world,
                                  const MujocoConfig& config);

/// Geom name of a body in the generated MJCF.
[[nodiscard]] std::string geom_name(const Body& body);
/// Actuator name of a powered joint in the generated MJCF.
[[nodiscard]] std::string actuator_name(const Joint& joint);
inline constexpr const char* kGroundGeomName = "ground";

}  // namespace ite::sim::mujoco
