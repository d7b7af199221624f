#pragma once

#include <array>
#include <numbers>

#include "ite/robots/hexapod/damage.hpp"
#include "ite/sim/robot_model.hpp"

namespace ite::robots::hexapod {

/// A capsule leg segment: radius, total length including both caps, mass.
struct Segment {
  double radius_m{0.02};
  double total_length_m{0.06};
  double mass_kg{0.02};
};

/// Where a leg is attached on the body and the direction it points (sin a, cos a, 0).
struct LegMount {
  double x_m{0.0};
  double y_m{0.0};
  double angle_rad{0.0};
};

/// The paper's simulated hexapod ("long-leg" model; ITE_SPEC.md). Frame: x lateral, y forward,
/// z up. Every number is a field so that variants (and damages) are generated, not copied.
struct HexapodParams {
  double body_mass_kg{1.6};
  double body_size_x_m{0.20};
  double body_size_y_m{0.24};
  double body_size_z_m{0.04};
  Segment coxa{0.02, 0.06, 0.02};
  Segment femur{0.02, 0.085, 0.18};
  Segment tibia{0.025, 0.145, 0.06};
  std::array<LegMount, 6> mounts{{{0.06, 0.12, 3.0 * std::numbers::pi / 8.0},
                                   {0.10, 0.0, std::numbers::pi / 2.0},
                                   {0.06, -0.12, 5.0 * std::numbers::pi / 8.0},
                                   {-0.06, -0.12, -5.0 * std::numbers::pi / 8.0},
                                   {-0.10, 0.0, -std::numbers::pi / 2.0},
                                   {-0.06, 0.12, -3.0 * std::numbers::pi / 8.0}}};
  double joint_limit_rad{std::numbers::pi / 2.0};
  double friction{0.8};
  /// the robot is built with the body centre at z = drop_height + tibia length + clearance
  double drop_height_m{0.1};
  double clearance_m{0.01};
};

/// Builds the rigid-body model of the hexapod with the given damage applied.
/// Bodies: [0] the body, then coxa, femur, tibia of each leg that is not missing. Joints: hip
/// (vertical axis), knee and ankle (axis tangential to the body, (cos a, -sin a, 0)) per leg,
/// channel = 3 * leg + {0, 1, 2}. Limb index = the leg's index 0..5.
/// @throws ite::ConfigError if the damage is invalid
[[nodiscard]] sim::RobotModel build_model(const HexapodParams& params, const Damage& damage);

}  // namespace ite::robots::hexapod
