#include "ite/robots/arm/robot.hpp"

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "ite/core/error.hpp"
#include "ite/core/genome_text.hpp"
#include "ite/core/version.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/robots/arm/evaluator.hpp"

namespace ite::robots::arm {

namespace {

constexpr const char* kEngine = "none (closed-form kinematics)";

/// the adaptation variant's trial: reach the target with the damaged arm
class ReachEvaluator final : public qd::Evaluator {
 public:
  ReachEvaluator(Damage damage, const Point& target)
      : damage_(std::move(damage)), target_(target) {}

  [[nodiscard]] qd::Evaluation evaluate(std::span<const double> genome) override {
    const Point tip = end_effector(damage_.apply(angles_of_genome(genome)));
    qd::Evaluation e;
    e.fitness = -distance(tip, target_);
    e.descriptor = {tip.x_m, tip.y_m};
    e.valid = true;
    return e;
  }

  [[nodiscard]] int genome_dim() const override { return kNumJoints; }

  [[nodiscard]] int descriptor_dim() const override { return 2; }

 private:
  Damage damage_;
  Point target_;
};

void refuse(bool given, const char* field, const char* why) {
  if (given) {
    throw ConfigError(fmt::format("--robot arm: {} {}", field, why));
  }
}

}  // namespace

ArmRobot::ArmRobot(const run::RobotSpec& spec) {
  if (spec.name != "arm") {
    throw ConfigError(fmt::format("ArmRobot: robot '{}', expected 'arm'", spec.name));
  }
  if (!spec.descriptor.empty()) {
    throw ConfigError("--descriptor: the arm's descriptor is its end effector (x, y)");
  }
  refuse(spec.slope_deg.has_value(), "slope:", "does not apply (the arm is planar: no ground)");
  if (!spec.physics.empty()) {
    throw ConfigError(
        fmt::format("--robot arm: physics '{}' does not apply (the arm has no "
                    "physics engine: {})",
                    spec.physics, kEngine));
  }
  if (spec.variant == "adaptation") {
    adaptation_ = true;
  } else if (!spec.variant.empty() && spec.variant != "map") {
    throw ConfigError(
        fmt::format("--robot arm: variant '{}', expected 'map' or 'adaptation'", spec.variant));
  }
  if (!adaptation_) {
    refuse(!spec.damages.empty(), "damage:",
           "the arm's map is made on the intact arm (damages are the adaptation variant's)");
    refuse(!spec.target.empty(), "target:", "applies to the adaptation variant only");
    if (!spec.config.empty()) {
      load_arm_map_config(spec.config, config_);
    }
    if (spec.seed) {
      config_.seed = *spec.seed;
    }
    if (spec.evaluations) {
      config_.evaluations = *spec.evaluations;
    }
    if (spec.checkpoint_every) {
      config_.checkpoint_every = *spec.checkpoint_every;
    }
    config_.map_elites.seed = config_.seed;
    config_.validate();
    return;
  }
  const char* map_only = "is a map run setting (the adaptation variant has none)";
  refuse(!spec.config.empty(), "config:", map_only);
  refuse(spec.seed.has_value(), "seed:", map_only);
  refuse(spec.evaluations.has_value(), "evaluations:", map_only);
  refuse(spec.checkpoint_every.has_value(), "checkpoint_every:", map_only);
  damage_ = parse_damages(spec.damages);
  if (!spec.target.empty()) {
    if (spec.target.size() != 2 || !std::isfinite(spec.target[0])
        || !std::isfinite(spec.target[1])) {
      throw ConfigError(
          fmt::format("--robot arm: target: {} values, expected two finite "
                      "numbers x, y (m)",
                      spec.target.size()));
    }
    target_ = Point{.x_m = spec.target[0], .y_m = spec.target[1]};
  }
  check_reachable(target_);
}

std::string ArmRobot::condition() const {
  return damage_.to_string();
}

std::string ArmRobot::description() const {
  if (adaptation_) {
    return fmt::format("arm ({}), target ({}, {}) m", damage_.to_string(), target_.x_m,
                       target_.y_m);
  }
  return fmt::format("arm ({} x {} cells, polynomial mutation eta {}, rate {})",
                     config_.cells_per_dim, config_.cells_per_dim, config_.polynomial.eta,
                     config_.polynomial.mutation_rate);
}

std::unique_ptr<qd::Evaluator> ArmRobot::make_evaluator() const {
  if (adaptation_) {
    return std::make_unique<ReachEvaluator>(damage_, target_);
  }
  return std::make_unique<ArmEvaluator>(damage_);
}

run::MapSettings ArmRobot::map_settings() const {
  if (adaptation_) {
    throw ConfigError("--robot arm: the adaptation variant makes no map (use variant 'map')");
  }
  run::MapSettings s;
  s.genome_dim = kNumJoints;
  s.descriptor_dim = 2;
  const int cells_per_dim = config_.cells_per_dim;
  s.make_cells = [cells_per_dim](int /*threads*/) {
    return qd::CellSpace(qd::Grid(grid_config(cells_per_dim)));
  };
  const qd::PolynomialEmitterConfig polynomial = config_.polynomial;
  s.make_emitter = [polynomial]() -> std::unique_ptr<qd::Emitter> {
    return std::make_unique<qd::PolynomialMutationEmitter>(polynomial);
  };
  s.map_elites = config_.map_elites;
  s.evaluations = config_.evaluations;
  s.checkpoint_every = config_.checkpoint_every;
  s.info.robot = "arm";
  s.info.descriptor = "end_effector";
  s.info.damage = "intact";
  s.info.emitter = "polynomial";
  s.info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  s.info.engine = kEngine;
  s.info.seed = config_.seed;
  s.info.evaluation = {{"performance", "-variance of the 8 joint angles (rad^2)"},
                       {"descriptor", "end effector x, y (m)"},
                       {"cells_per_dim", std::to_string(config_.cells_per_dim)}};
  s.config_toml = config_.to_toml();
  s.fitness_unit = "rad^2";
  s.fitness_decimals = 4;
  return s;
}

void ArmRobot::check_map(const io::MapFile& map, const std::string& where) const {
  if (map.info.robot != "arm" || map.genome_dim != static_cast<std::size_t>(kNumJoints)) {
    throw ConfigError(
        fmt::format("{}: a {} map with {} parameters, expected an arm map (8 "
                    "joint parameters; build one with ite map --robot arm)",
                    where, map.info.robot, map.genome_dim));
  }
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("{}: the map has no entries", where));
  }
}

adapt::Repertoire ArmRobot::repertoire(const io::MapFile& map) const {
  if (!adaptation_) {
    throw ConfigError(
        "--robot arm: the repertoire needs a target: build the arm with variant "
        "'adaptation'");
  }
  return target_repertoire(map.elites, target_);
}

run::AdaptationSettings ArmRobot::adaptation_settings() const {
  run::AdaptationSettings s;
  s.mboa = mboa_config();
  s.bo_params = bo_config();
  s.start.assign(static_cast<std::size_t>(kNumJoints), 0.5);  // the straight arm
  // the defaults: no observation noise, performance in m
  return s;
}

namespace {

/// the arm's genome text (--params, --params-file): the reader of every robot (core/genome_text)
const GenomeText kArmGenome{
    .genome_dim = kNumJoints,
    .what = "joint commands in [0, 1] (the genome: angle = (g - 0.5) pi)"};

/// one evaluated controller as `ite eval --robot arm` reports it
std::string eval_line(const Damage& damage, const std::vector<double>& genome,
                      const qd::Evaluation& e, bool json) {
  const JointAngles actual = damage.apply(angles_of_genome(genome));
  if (json) {
    nlohmann::ordered_json j;
    j["robot"] = "arm";
    j["damage"] = damage.to_string();
    j["params"] = genome;
    j["angles_rad"] = std::vector<double>(actual.begin(), actual.end());
    j["end_effector"] = e.descriptor;
    j["performance"] = e.fitness;
    return j.dump() + "\n";
  }
  std::string angles;
  for (const double a : actual) {
    angles += fmt::format(" {:.1f}", a * 180.0 / std::numbers::pi);
  }
  return fmt::format(
      "arm ({}): end effector ({:.4f}, {:.4f}) m, joint angles (deg){}, performance "
      "-variance = {:.5f} rad^2\n",
      damage.to_string(), e.descriptor[0], e.descriptor[1], angles, e.fitness);
}

}  // namespace

run::EvalReport ArmRobot::evaluate_controllers(const run::EvalRequest& r) const {
  if (r.reference || r.slope_deg != 0.0 || !r.telemetry.empty() || r.dt_s != 0.0
      || r.euler_axes != 1) {
    throw ConfigError("--robot arm: --reference, --slope, --telemetry, --dt and --euler-axes "
                      "are the hexapod's");
  }
  const Damage damage = parse_damages(r.damages);
  std::vector<std::vector<double>> genomes;
  if (!r.params.empty()) {
    genomes.push_back(parse_genome_text(r.params, "--params", kArmGenome));
  }
  if (!r.params_file.empty()) {
    for (GenomeLine& g : read_genome_file(r.params_file, kArmGenome)) {
      genomes.push_back(std::move(g.genome));
    }
  }
  if (genomes.empty()) {
    throw ConfigError(
        "ite eval --robot arm: give a controller with --params \"g0 ... g7\" (8 "
        "values in [0, 1]) or --params-file FILE");
  }
  ArmEvaluator evaluator(damage);
  run::EvalReport report;
  for (const std::vector<double>& genome : genomes) {
    report.text += eval_line(damage, genome, evaluator.evaluate(genome), r.json);
  }
  report.evaluations = genomes.size();
  return report;
}

}  // namespace ite::robots::arm
