#pragma once

#include <array>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ite::robots::arm {

/// The planar arm of Cully et al. 2015 (Extended Data Fig. 7; docs/arm.md): 8 revolute joints in
/// [-pi/2, pi/2], 8 equal links, total length 0.62 m, base at the origin. Closed-form kinematics,
/// no physics engine.
inline constexpr int kNumJoints = 8;
inline constexpr double kTotalLengthM = 0.62;
inline constexpr double kLinkLengthM = kTotalLengthM / kNumJoints;
inline constexpr double kJointLimitRad = std::numbers::pi / 2.0;
/// the default angle of a stuck joint and of a joint's offset: 45 degrees
inline constexpr double kDefaultDamageDeg = 45.0;

/// Joint angles in rad, joint 0 at the base.
using JointAngles = std::array<double, kNumJoints>;

/// A point of the plane in m.
struct Point {
  double x_m{0.0};
  double y_m{0.0};

  friend bool operator==(const Point&, const Point&) = default;
};

/// One damaged joint.
/// - kStuck: the joint stays at `angle_deg` whatever its command.
/// - kOffset: the joint's actual angle is command + `angle_deg`, clamped to the joint range
///   [-pi/2, pi/2] (the range is the mechanism's: a miscalibrated servo still stops at its
///   mechanical limits, so commands beyond the shifted limit saturate; docs/arm.md).
struct JointDamage {
  enum class Kind { kStuck, kOffset };
  Kind kind{Kind::kStuck};
  int joint{0};                         ///< 0..7, counted from the base
  double angle_deg{kDefaultDamageDeg};  ///< stuck angle (within ±90) or offset (within ±180)

  friend bool operator==(const JointDamage&, const JointDamage&) = default;
};

/// A set of joint damages (at most one per joint); empty = intact.
struct Damage {
  std::vector<JointDamage> joints;

  [[nodiscard]] bool empty() const { return joints.empty(); }

  /// @returns e.g. "stuck:2:45,offset:5:45" (in the given order), or "intact"
  [[nodiscard]] std::string to_string() const;

  /// @throws ite::ConfigError naming the joint and value when a joint is out of 0..7, a stuck
  ///         angle is outside [-90, 90] degrees, an offset outside [-180, 180] degrees, or a
  ///         joint is damaged twice
  void validate() const;

  /// The angles the damaged arm actually takes for commanded angles.
  /// @param command commanded angles in rad, each in [-pi/2, pi/2]
  /// @returns the actual angles in rad, each in [-pi/2, pi/2]
  [[nodiscard]] JointAngles apply(const JointAngles& command) const;
};

/// Parses one `--damage` value: `stuck:J[:DEG]` or `offset:J[:DEG]` with J in 0..7 and DEG in
/// degrees (default 45); several may be joined with commas.
/// @throws ite::ConfigError naming the flag value and what was expected
[[nodiscard]] std::vector<JointDamage> parse_damage(std::string_view spec);

/// Parses and combines several `--damage` values (empty list or "intact": no damage).
/// @throws ite::ConfigError (see parse_damage and Damage::validate)
[[nodiscard]] Damage parse_damages(const std::vector<std::string>& specs);

/// A paper damage condition: its name (as `--damage` text) and the damage.
struct DamageCondition {
  std::string name;
  Damage damage;
};

/// The 14 conditions of Cully et al. 2015, Extended Data Fig. 7b, in this order: stuck joint 5,
/// 4, 3, 2; offset joint 5, 4, 3, 2; stuck 2 + offset 5, 4, 3; stuck 5, 4, 3 + offset 2 (45
/// degrees each, joints counted from the base).
[[nodiscard]] std::vector<DamageCondition> paper_damage_set();

/// Controller genome -> commanded joint angles: angle_j = (g_j - 1/2) pi.
/// @param genome size 8, values in [0, 1]
/// @throws std::invalid_argument on a wrong size or a value outside [0, 1] (or NaN)
[[nodiscard]] JointAngles angles_of_genome(std::span<const double> genome);

/// Forward kinematics. The zero pose points along +y; angles are counter-clockwise: link k has
/// the absolute heading phi_k = angle_0 + ... + angle_k (from +y) and direction
/// (-sin phi_k, cos phi_k), so the end effector is sum_k l (-sin phi_k, cos phi_k).
/// @param angles in rad
/// @returns the end-effector position in m
[[nodiscard]] Point end_effector(const JointAngles& angles);

/// @returns the positions of the base, the 7 inner joints and the end effector (9 points)
[[nodiscard]] std::array<Point, kNumJoints + 1> joint_positions(const JointAngles& angles);

/// The population variance of the angles, (1/8) sum (a_j - mean)^2, in rad^2 (the map's
/// performance is its negative: straighter postures are better).
[[nodiscard]] double angle_variance(const JointAngles& angles);

/// @returns the Euclidean distance between two points in m
[[nodiscard]] double distance(const Point& a, const Point& b);

/// The result of `closest_reachable`.
struct Reach {
  Point end_effector;      ///< the closest end effector found, m
  JointAngles angles{};    ///< its commanded angles, rad
  double distance_m{0.0};  ///< from the target
};

/// The point of the (damaged) arm's reachable set closest to `target`, found numerically
/// (deterministic: 24 starts, the straight pose and 23 fixed-seed random ones, each refined by
/// coordinate descent on a halving step down to 1e-5 rad; accurate to well under a millimetre
/// in the tests). Used to check that a target can be reached.
/// @param target in m
/// @param damage applied to the commands (default: intact)
/// @returns the closest end effector found, its commanded angles and its distance
[[nodiscard]] Reach closest_reachable(const Point& target, const Damage& damage = {});

/// Parses a `--target X,Y` value (m).
/// @throws ite::ConfigError naming the value when it is not two finite numbers
[[nodiscard]] Point parse_target(std::string_view text);

/// Checks that the intact arm can reach `target` (to within `tolerance_m`).
/// @throws ite::ConfigError naming the flag `--target`, the value and the closest reachable point
void check_reachable(const Point& target, double tolerance_m = 0.005);

}  // namespace ite::robots::arm
