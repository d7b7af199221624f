#pragma once

// The paper's hexapod behind the run layer's robot seam (run/robot.hpp): its map runs (the
// hexapod map config, map_config.hpp) and its adaptation (the 2015 adaptation simulator).
#include <cstddef>
#include <memory>
#include <string>

#include "ite/run/robot.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/map_config.hpp"
#include "ite/sim/physics.hpp"
#include "ite/sim/robot_model.hpp"

namespace ite::robots::hexapod {

/// The hexapod in one condition: damaged (`spec.damages`, or the config's `evaluation.damage`),
/// on its slope, on ODE (the 2015 simulator) or MuJoCo, with the map-creation or the adaptation
/// trial. Its model, world and plant factory are built once and shared by its evaluators.
class HexapodRobot final : public run::Robot {
 public:
  /// @param spec name "hexapod"; `config` a hexapod map config (configs/map_hexapod.toml, or a
  ///        run directory's config.toml); damages, slope_deg, physics, variant ("map" |
  ///        "adaptation"), descriptor, seed, evaluations and checkpoint_every replace the
  ///        config's; `target` must be empty
  /// @throws ite::ConfigError naming the file, field, value and expectation; ite::IoError when
  ///         the config cannot be read
  explicit HexapodRobot(const run::RobotSpec& spec);

  [[nodiscard]] std::string name() const override { return config_.robot; }
  /// the damage as `Damage::to_string` writes it ("intact", "missing:3"); the slope is not in
  /// it (the hexapod's reports give slope_deg apart)
  [[nodiscard]] std::string condition() const override { return damage_.to_string(); }
  /// "hexapod on ODE 0.16.2 (intact)"
  [[nodiscard]] std::string description() const override;

  [[nodiscard]] std::size_t genome_dim() const override { return kNumParams; }
  [[nodiscard]] std::size_t descriptor_dim() const override { return descriptor_dim_; }

  /// A `DescriptorEvaluator` of the configured trial and descriptor: what `ite map` evaluates
  /// (and, with the adaptation variant and the duty descriptor, what `ite adapt` measures).
  [[nodiscard]] std::unique_ptr<qd::Evaluator> make_evaluator() const override;

  /// The descriptor's grid (or a CVT of its box, `map.cells = "cvt"`), the configured emitter
  /// and MAP-Elites settings, the map header of `ite map`, the resolved config.
  [[nodiscard]] run::MapSettings map_settings() const override;

  /// @throws ite::ConfigError "WHERE: a ROBOT map with N parameters; ite adapt drives the
  ///         hexapod (36 parameters)", or "WHERE: the map has no entries"
  void check_map(const io::MapFile& map, const std::string& where) const override;

  /// the map's entries, prior = their fitness (M-BOA)
  /// @throws std::invalid_argument as `adapt::Repertoire::from_elites`
  [[nodiscard]] adapt::Repertoire repertoire(const io::MapFile& map) const override;

  /// the paper's M-BOA and baselines; the policy gradient starts from the reference gait; the
  /// 2015 observation noise ("paper", noise.hpp); the shipped map hexapod_duty
  [[nodiscard]] run::AdaptationSettings adaptation_settings() const override;

  /// the reference gait's performance on this robot's trial (`HexapodEvaluator::run`)
  [[nodiscard]] std::optional<double> reference_performance() const override;

  /// `ite render` on the hexapod: the reference gait, `--params` or a map entry, in the
  /// request's condition (damage, slope, physics, variant: default adaptation, duration:
  /// default 5 s), the whole trial (no stop at death), drawn by sim::render::SceneRenderer.
  /// A robot built with a config file refuses to render ("--robot-config is for --robot
  /// mjcf:FILE.xml").
  [[nodiscard]] std::string render_trial(
      const run::RenderRequest& request,
      const std::function<void(run::Image)>& frame) const override;

  /// `ite eval` on the hexapod: the request's controllers (its reference gait, `--params` or a
  /// params file) in the request's condition (damage, slope, variant, physics, step, servo
  /// rows; this robot's config is not used), evaluated on `threads` threads; `telemetry`
  /// records one trial. The report: one JSON object per controller, or the header and table.
  [[nodiscard]] run::EvalReport evaluate_controllers(
      const run::EvalRequest& request) const override;

  /// the resolved map configuration
  [[nodiscard]] const MapRunConfig& config() const { return config_; }
  [[nodiscard]] const Damage& damage() const { return damage_; }
  [[nodiscard]] sim::Physics physics() const { return physics_; }
  [[nodiscard]] const sim::RobotModel& model() const { return model_; }
  [[nodiscard]] const sim::WorldConfig& world() const { return world_; }
  /// the trial's settings on this robot's engine (`EvalConfig::for_physics`)
  [[nodiscard]] const EvalConfig& evaluation() const { return evaluation_; }
  [[nodiscard]] const sim::PlantFactory& factory() const { return factory_; }

 private:
  std::filesystem::path config_file_;  ///< the spec's config file, if any
  MapRunConfig config_;
  Damage damage_;
  sim::Physics physics_{sim::Physics::kOde};
  sim::RobotModel model_;
  sim::WorldConfig world_;
  EvalConfig evaluation_;
  sim::PlantFactory factory_;
  std::size_t descriptor_dim_{0};
};

/// The world a hexapod map config runs in: its slope; on ODE with another step than the 2015
/// simulator's 0.015 s, the same contact spring and damper at that step
/// (`WorldConfig::with_contact_time_step`).
[[nodiscard]] sim::WorldConfig world_of(const MapRunConfig& config, sim::Physics physics);

/// The map header of a hexapod map run (`io::MapInfo` without the counters and the date).
/// @throws ite::ConfigError on a bad damage or physics in `config`
[[nodiscard]] io::MapInfo map_info_of(const MapRunConfig& config);

}  // namespace ite::robots::hexapod
