#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ite::robots::hexapod {

/// One damaged leg. Physical models (docs/hexapod.md, "Damage"):
/// - kMissing: the leg is not built (no coxa, femur, tibia, no joints); its targets are ignored
///   and its duty factor is 0.
/// - kShortened: the tibia's total length is multiplied by `factor` (its top stays at the knee
///   line, its mass scales with the length; the radius shrinks only if the capsule gets shorter
///   than its diameter).
/// - kUnpowered: the leg's three joints get no motor torque; they swing freely between stops.
/// - kRepaired: the makeshift repair of the leg's tip (the paper's condition C6): the tibia is
///   1.5 cm shorter, its tip is bulkier (radius 0.03 m instead of 0.025 m) and slipperier
///   (friction 0.5 instead of 0.8).
struct LegDamage {
  enum class Kind { kMissing, kShortened, kUnpowered, kRepaired };
  Kind kind{Kind::kMissing};
  int leg{0};           ///< 0..5
  double factor{0.5};   ///< kShortened only: tibia length factor in (0, 1]
};

inline constexpr double kRepairedTibiaShorteningM = 0.015;
inline constexpr double kRepairedTipRadiusM = 0.03;
inline constexpr double kRepairedTipFriction = 0.5;

/// A set of leg damages; applied together when the robot is built.
struct Damage {
  std::vector<LegDamage> legs;

  [[nodiscard]] bool empty() const { return legs.empty(); }
  [[nodiscard]] bool is_missing(int leg) const;
  /// A short text such as "missing:1,shortened:3:0.5", or "intact".
  [[nodiscard]] std::string to_string() const;
  /// Legs removed, in increasing order.
  [[nodiscard]] std::vector<int> missing_legs() const;

  /// @throws ite::ConfigError if a leg is out of range, a factor is out of range, or a missing
  ///         leg is also given another damage
  void validate() const;
};

/// Parses one `--damage` value: `missing:L`, `shortened:L[:FACTOR]`, `unpowered:L`,
/// `repaired:L`, with L in 0..5. Several may be joined with commas.
/// @throws ite::ConfigError naming the value and what was expected
[[nodiscard]] std::vector<LegDamage> parse_damage(std::string_view spec);

/// Parses and combines several `--damage` values.
/// @throws ite::ConfigError (see parse_damage and Damage::validate)
[[nodiscard]] Damage parse_damages(const std::vector<std::string>& specs);

}  // namespace ite::robots::hexapod
