#pragma once

#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ite/qd/grid.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::robots::hexapod {

// The behaviour descriptors of Cully et al. 2015 (Methods and Extended Data Fig. 4), computed
// from one trial. Definitions, normalisations and grids: docs/descriptors.md.

/// Every named descriptor has this many components (the paper's 6-D descriptors).
inline constexpr int kDescriptorDim = 6;
/// Cells per dimension of every descriptor's grid (5^6 = 15,625 cells, as for the duty factor).
inline constexpr int kDescriptorCellsPerDim = 5;

// normalisation constants (docs/descriptors.md)

/// orientation: a body angle counts as positive / negative beyond this, rad (0.9 degrees)
inline constexpr double kOrientationThresholdRad = 0.005 * std::numbers::pi;
/// displacement: a third of the trial at this mean speed along -x / +x (-y / +y) maps to 0 / 1,
/// m/s (the reference tripod gait walks at 0.254 m/s)
inline constexpr double kDisplacementSpeedMPerS = 0.3;
/// deviation: a lateral distance from the chord of this size maps to 1, m
inline constexpr double kDeviationScaleM = 0.05;
/// deviation: a chord shorter than this gives no direction; the start heading is used, m
inline constexpr double kDeviationMinChordM = 0.05;
/// energy: the servos' limits (Dynamixel MX-28, sim::ServoConfig defaults): 1.5 N m, 6.28 rad/s
inline constexpr double kServoMaxTorqueNm = 1.5;
inline constexpr double kServoMaxVelocityRadPerS = 6.28;
/// energy_total: a leg's work is divided by this fraction of what its 3 servos can deliver in
/// the trial (3 x 1.5 N m x 6.28 rad/s x duration = 141.3 J in 5 s; a fifth: 28.3 J)
inline constexpr double kEnergyCapacityFraction = 0.2;
/// ground reaction force: the intact robot's weight, 3.16 kg x 9.81 m/s^2 = 31.0 N
inline constexpr double kRobotWeightN = 3.16 * 9.81;
/// grf_total: a leg's mean force is divided by this fraction of the weight (half: 15.5 N)
inline constexpr double kGrfWeightFraction = 0.5;
/// lower-leg angles: an angle of -range / +range maps to 0 / 1, rad
inline constexpr double kLegPitchRangeRad = std::numbers::pi / 12.0;
inline constexpr double kLegRollRangeRad = std::numbers::pi / 16.0;
/// (yaw: 25 degrees, a little more than the hip's +-22.5 degree swing, so that a full swing,
/// 0.05 / 0.95, stays distinct from "no touch-down", 0)
inline constexpr double kLegYawRangeRad = 25.0 * std::numbers::pi / 180.0;

/// What a named descriptor is: its size, its components, the grid the map uses for it.
struct DescriptorSpec {
  std::string name;                          ///< e.g. "energy_total" or "random:7"
  int dims{0};                               ///< number of components (always kDescriptorDim)
  std::vector<std::string> component_names;  ///< qualified, e.g. "energy_total.leg3"
  qd::GridConfig grid;                       ///< 5 cells per dimension, kRound
  std::string description;                   ///< one paragraph: definition and normalisation
};

/// The descriptor names, in the registry's order: "duty", "orientation", "displacement",
/// "energy_total", "energy_relative", "deviation", "grf_total", "grf_relative", "leg_pitch",
/// "leg_roll", "leg_yaw", then the pattern "random:SEED" (SEED a decimal unsigned 64-bit
/// integer: 6 components drawn from all the others, see `descriptor_spec`).
[[nodiscard]] std::vector<std::string> descriptor_names();

/// The 66 components of the 11 named descriptors, qualified ("duty.leg0" ... "leg_yaw.leg5"),
/// in registry order: the pool "random:SEED" draws from.
[[nodiscard]] std::vector<std::string> all_component_names();

/// @param name a descriptor name (see `descriptor_names`), or "random:SEED"
/// @returns its spec. For "random:SEED": 6 distinct components of `all_component_names()`,
///          drawn by a partial Fisher-Yates shuffle with `ite::Rng(SEED, kMt19937_64).uniform_int`, then put
///          in registry order; each keeps its own grid bounds.
/// @throws ite::ConfigError naming the value and listing the valid names
[[nodiscard]] DescriptorSpec descriptor_spec(std::string_view name);

/// @returns false if the descriptor is computed from the TrialResult alone ("duty", or a
///          random subset made only of duty components), true if it needs the Telemetry
/// @throws ite::ConfigError on an unknown name
[[nodiscard]] bool needs_telemetry(std::string_view name);

/// Computes a descriptor of one trial. Values are in [0, 1]. Legs without telemetry (missing
/// legs: zero torque, no contact, zero force) give 0 for every per-leg component.
/// @param name a descriptor name
/// @param telemetry the trial's samples (`HexapodEvaluator::run(params, &telemetry)`); may be
///        empty when `!needs_telemetry(name)`
/// @param result the trial's result (duty factors)
/// @param config the evaluation config (duration_s and dt_s are used)
/// @returns `descriptor_spec(name).dims` values in [0, 1]
/// @throws ite::ConfigError on an unknown name; std::invalid_argument when the telemetry is
///         needed but empty, or its arrays differ in length
[[nodiscard]] std::vector<double> compute_descriptor(std::string_view name,
                                                     const Telemetry& telemetry,
                                                     const TrialResult& result,
                                                     const EvalConfig& config);

/// Body-fixed angles of a rotation R = Rz(yaw) Rx(pitch) Ry(roll) (z-x-y, intrinsic), in the
/// robot's frame: yaw about z (> 0 turns left), pitch about x, the lateral axis (> 0 lifts the
/// front, +y), roll about y, the forward axis (> 0 lowers the right side, +x).
struct YawPitchRoll {
  double yaw_rad{0.0};    ///< in (-pi, pi]
  double pitch_rad{0.0};  ///< in [-pi/2, pi/2]
  double roll_rad{0.0};   ///< in (-pi, pi]
};

/// @param rotation a rotation matrix
/// @returns its z-x-y angles (at pitch = +-pi/2, yaw takes all of the heading, roll is 0)
[[nodiscard]] YawPitchRoll yaw_pitch_roll(const Eigen::Matrix3d& rotation);

/// Forward kinematics of one leg (consistent with `build_model`): the tibia's orientation,
/// tibia frame -> world frame (identity in the construction pose, where the tibia hangs along
/// -z), R = R_body Rz(-hip) R_t(-knee) R_t(-ankle), with t = (cos a, -sin a, 0) the leg's
/// knee and ankle axis and the motor-angle convention of docs/hexapod.md (a positive angle
/// rotates the child by -angle about the axis, relative to its parent).
/// @param body_orientation the body's orientation, body frame -> world frame
/// @param mount_angle_rad the leg's radial angle a (HexapodParams::mounts)
/// @param hip_rad, knee_rad, ankle_rad the leg's joint angles, relative to the construction pose
[[nodiscard]] Eigen::Quaterniond tibia_orientation(const Eigen::Quaterniond& body_orientation,
                                                   double mount_angle_rad,
                                                   double hip_rad,
                                                   double knee_rad,
                                                   double ankle_rad);

}  // namespace ite::robots::hexapod
