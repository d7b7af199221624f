#pragma once

// The planar arm as a `run::Robot` (docs/arm.md): its map (MAP-Elites over the end-effector
// position, performance -variance of the joint angles) and its adaptation (reach a target with
// the damaged arm). No physics engine.
#include <memory>
#include <string>

#include "ite/robots/arm/arm.hpp"
#include "ite/robots/arm/map_config.hpp"
#include "ite/run/robot.hpp"

namespace ite::robots::arm {

/// The default target of an arm adaptation: reachable by the intact arm and by all 14 damaged
/// arms of the paper's set (docs/arm.md).
inline constexpr Point kDefaultTarget{.x_m = -0.2, .y_m = 0.4};

/// The arm in one condition, in one of two variants:
/// - "map" (the default): the map of `ite map --robot arm`; `spec.config` is an arm map config
///   (configs/map_arm.toml), overlaid by `seed`, `evaluations` and `checkpoint_every`. The map is
///   made on the intact arm (no `damages`, no `target`).
/// - "adaptation": the damaged arm (`damages`: stuck:J[:DEG], offset:J:DEG) reaching `target`
///   (x, y in m; default kDefaultTarget, checked reachable by the intact arm); performance
///   −‖end effector − target‖ in m, repertoire `target_repertoire`, the arm's M-BOA and BO
///   settings. No map config, seed or budget.
/// The arm has no descriptor choice (its end effector), no slope and no physics engine: those
/// fields are errors.
class ArmRobot final : public run::Robot {
 public:
  /// @param spec its name must be "arm"
  /// @throws ite::ConfigError naming the field and value (a field that does not apply, a bad
  ///         damage, an unreachable target, a bad config file); ite::IoError when the config
  ///         file cannot be opened
  explicit ArmRobot(const run::RobotSpec& spec);

  [[nodiscard]] std::string name() const override { return "arm"; }

  [[nodiscard]] std::string condition() const override;
  [[nodiscard]] std::string description() const override;

  [[nodiscard]] std::size_t genome_dim() const override { return kNumJoints; }

  [[nodiscard]] std::size_t descriptor_dim() const override { return 2; }

  /// map variant: `ArmEvaluator` (the map's trial); adaptation variant: the reaching trial
  /// (fitness −‖end effector − target‖ in m, descriptor the end effector)
  [[nodiscard]] std::unique_ptr<qd::Evaluator> make_evaluator() const override;

  /// @throws ite::ConfigError in the adaptation variant
  [[nodiscard]] run::MapSettings map_settings() const override;

  /// @throws ite::ConfigError "WHERE: a ROBOT map with N parameters, expected an arm map (...)"
  ///         or "WHERE: the map has no entries"
  void check_map(const io::MapFile& map, const std::string& where) const override;

  /// `target_repertoire(map.elites, target)`.
  /// @throws ite::ConfigError in the map variant (no target); std::invalid_argument when the
  ///         map's entries are not the arm's (see `check_map`)
  [[nodiscard]] adapt::Repertoire repertoire(const io::MapFile& map) const override;

  /// `mboa_config()`, `bo_config()`, the policy gradient's defaults from the straight arm
  /// (every gene 0.5); no observation noise; performance in m
  [[nodiscard]] run::AdaptationSettings adaptation_settings() const override;

  /// `ite eval --robot arm`: the controllers of `--params` and `--params-file` (both may be
  /// given) on the arm with the request's damages; one line (or JSON object) each: end
  /// effector, joint angles and performance. The hexapod's fields are refused.
  [[nodiscard]] run::EvalReport evaluate_controllers(
      const run::EvalRequest& request) const override;

  /// `ite adapt --robot arm`: M-BOA on the map (method "ite") or plain BO ("bo", also
  /// "bo-params") reaching the request's target (default kDefaultTarget) with the damaged arm,
  /// or with each of the paper's 14 damage conditions (`damage_set` "paper"); stop within
  /// kSuccessDistanceM, else the budget (default kDefaultMaxTrials). Progress lines go to
  /// `request.log`, every trial to `request.trace`; returns the JSON outcome (`request.json`),
  /// else nothing to print. The hexapod's fields (slope, external, noise) are refused.
  /// @throws ite::ConfigError on a bad flag or a map that is not an arm map; ite::IoError when
  ///         the map cannot be read
  [[nodiscard]] std::optional<std::string> adaptation_session(
      const run::AdaptationRequest& request) const override;

  [[nodiscard]] bool adaptation_variant() const { return adaptation_; }

  [[nodiscard]] const Damage& damage() const { return damage_; }

  [[nodiscard]] const Point& target() const { return target_; }

  [[nodiscard]] const ArmMapConfig& map_config() const { return config_; }

 private:
  bool adaptation_{false};
  Damage damage_;
  Point target_{kDefaultTarget};
  ArmMapConfig config_;
};

}  // namespace ite::robots::arm
