#include "ite/robots/arm/robot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/genome_text.hpp"
#include "ite/core/version.hpp"
#include "ite/io/csv.hpp"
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
  s.subject = fmt::format("the arm ({})", damage_.to_string());
  s.default_map = "arm";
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

// ---- ite adapt --robot arm -------------------------------------------------------------------

namespace {

/// one adaptation of the arm to one damage condition, as `ite adapt` reports it
struct ArmAdaptRun {
  std::string damage;
  int trials{0};
  bool stopped{false};
  double best_performance{0.0};
  int best_trial{0};
  std::vector<double> best_params;
  std::vector<double> best_descriptor;
  Point best_position;
};

/// the request with its defaults resolved and checked
struct ArmSession {
  const run::AdaptationRequest* request{nullptr};
  std::string method;  ///< "ite" | "bo"
  int trials{0};
  std::vector<DamageCondition> conditions;
  Point target{kDefaultTarget};
  /// the trace so far
  io::CsvWriter trace{{"damage", "trial", "entry", "cell", "prior", "predicted_mean",
                       "predicted_stddev", "ucb", "x_m", "y_m", "distance_m", "best_distance_m",
                       "stop_met", "target_x_m", "target_y_m"},
                      "the arm's adaptation trace"};
};

void log(const ArmSession& s, const std::string& line) {
  if (s.request->log) {
    s.request->log(line);
  }
}

ArmSession arm_session(const run::AdaptationRequest& r) {
  if (r.slope_deg != 0.0 || r.external || !r.noise.empty()) {
    throw ConfigError("--robot arm: --slope, --external, --resume and --noise are the hexapod's");
  }
  ArmSession s;
  s.request = &r;
  s.method = r.method == "bo-params" ? "bo" : r.method;
  if (s.method != "ite" && s.method != "bo") {
    throw ConfigError(fmt::format("--method '{}': the arm adapts with ite (M-BOA on the map) or "
                                  "bo (GP-UCB in the 8-D joint space)",
                                  s.method));
  }
  if (r.trials < 0 || r.trials > 100000) {
    throw ConfigError(
        fmt::format("--trials {}: expected a number of trials in 1..100000", r.trials));
  }
  s.trials = r.trials > 0 ? r.trials : kDefaultMaxTrials;
  constexpr int kMaxGpTrials = 2000;  // as apps/ite/cli_checks.hpp (both methods keep a GP)
  if (s.trials > kMaxGpTrials) {
    throw ConfigError(fmt::format("--trials {}: --method {} keeps a Gaussian process of every "
                                  "trial (n^2 numbers): expected 1..{} trials (random and "
                                  "policy-gradient take up to 100000)",
                                  s.trials, s.method, kMaxGpTrials));
  }
  if (!r.damage_set.empty() && r.damage_set != "paper") {
    throw ConfigError(fmt::format("--damage-set '{}': expected 'paper' (the 14 conditions of "
                                  "Extended Data Fig. 7b)",
                                  r.damage_set));
  }
  if (!r.damage_set.empty() && !r.damages.empty()) {
    throw ConfigError("--damage-set paper runs its own 14 conditions: do not give --damage too");
  }
  if (r.damage_set == "paper") {
    s.conditions = paper_damage_set();
  } else {
    const Damage damage = parse_damages(r.damages);
    s.conditions.push_back({damage.to_string(), damage});
  }
  s.target = r.target.empty() ? kDefaultTarget : parse_target(r.target);
  check_reachable(s.target);
  return s;
}

/// the line and trace row of one trial
void on_arm_trial(ArmSession& s, const Damage& damage, const run::TrialRecord& r, int k) {
  const adapt::Proposal& p = r.trial.proposal;
  const adapt::Trial& t = r.trial;
  const bool stopped = t.stop_met;
  log(s, fmt::format("{:>5} {:>6} {:>9} {:>8} {:>9.4f} {:>9.4f}  {:.4f} {} -{}{}\n", k,
                     p.cell_index >= 0 ? std::to_string(p.cell_index) : "-",
                     std::isfinite(p.mean) ? fmt::format("{:.4f}", p.mean) : "-",
                     std::isfinite(p.stddev) ? fmt::format("{:.4f}", p.stddev) : "-",
                     -r.measured, -t.best_observed, t.best_observed, stopped ? ">=" : "<",
                     kSuccessDistanceM, stopped ? "  -> stop" : ""));
  io::CsvRow row;
  row.add(damage.to_string()).add(k).add(p.entry_index).add(p.cell_index).add(p.prior);
  row.add(p.mean).add(p.stddev).add(p.ucb).add(r.behaviour[0]).add(r.behaviour[1]);
  row.add(-r.measured).add(-t.best_observed).add(stopped).add(s.target.x_m).add(s.target.y_m);
  s.trace.write(row);
  if (!s.request->trace.empty()) {
    write_file_atomically(s.request->trace, s.trace.text());
  }
}

ArmAdaptRun adapt_once(ArmSession& s, const adapt::Repertoire& repertoire, const Damage& damage) {
  log(s, fmt::format("ite adapt: {} on the arm ({}), target ({}, {}) m, up to {} trials, stop "
                     "within {} m\n",
                     s.method, damage.to_string(), s.target.x_m, s.target.y_m, s.trials,
                     kSuccessDistanceM));
  log(s, fmt::format("{:>5} {:>6} {:>9} {:>8} {:>9} {:>9}  {}\n", "trial", "cell", "predicted",
                     "stddev", "distance", "best", "stop test"));
  // the same rule for both methods: stop within 5 cm (their stop_value), else the budget
  run::AdaptationOptions options;
  options.on_trial = [&](const run::TrialRecord& r, const adapt::Adapter& a) {
    on_arm_trial(s, damage, r, a.num_trials());
  };
  const RunResult result =
      run_adaptation(s.method == "ite" ? Method::kIte : Method::kBo, &repertoire, damage,
                     s.target, s.request->seed, s.trials, options);
  const std::vector<run::TrialRecord>& records = result.run.trials;
  // the best trial: the earliest of the highest observed (as the adapter's best)
  const auto best_it = std::max_element(
      records.begin(), records.end(), [](const run::TrialRecord& x, const run::TrialRecord& y) {
        return x.trial.observed < y.trial.observed;
      });
  const run::TrialRecord& best = *best_it;
  ArmAdaptRun run{.damage = damage.to_string(),
                  .trials = static_cast<int>(records.size()),
                  .stopped = result.run.stop_reason == adapt::StopReason::kCriterionMet,
                  .best_performance = best.trial.observed,
                  .best_trial = static_cast<int>(best_it - records.begin()) + 1,
                  .best_params = best.trial.proposal.genome,
                  .best_descriptor = best.trial.proposal.descriptor,
                  .best_position = Point{.x_m = best.behaviour[0], .y_m = best.behaviour[1]}};
  log(s, fmt::format("ite adapt: {} after {} trials; best: trial {}, {:.4f} m from the target "
                     "(end effector at ({:.4f}, {:.4f}))\n",
                     run.stopped ? "reached the target" : "budget used", run.trials,
                     run.best_trial, -run.best_performance, run.best_position.x_m,
                     run.best_position.y_m));
  return run;
}

nlohmann::ordered_json run_json(const ArmSession& s, const ArmAdaptRun& run) {
  nlohmann::ordered_json j;
  j["robot"] = "arm";
  j["method"] = s.method;
  j["trials"] = run.trials;
  j["stopped"] = run.stopped;
  j["best_performance"] = run.best_performance;
  j["distance"] = -run.best_performance;
  j["best_trial"] = run.best_trial;
  j["best_params"] = run.best_params;
  j["best_descriptor"] = run.best_descriptor;
  j["best_position"] = {run.best_position.x_m, run.best_position.y_m};
  j["target"] = {s.target.x_m, s.target.y_m};
  j["damage"] = run.damage;
  j["seed"] = s.request->seed;
  j["map"] = s.method == "ite" ? nlohmann::ordered_json(s.request->map.string()) : nullptr;
  return j;
}

/// `--json` of a damage set: every condition's run and the successes
nlohmann::ordered_json damage_set_json(const ArmSession& s, const std::vector<ArmAdaptRun>& runs) {
  nlohmann::ordered_json j;
  j["robot"] = "arm";
  j["method"] = s.method;
  j["damage_set"] = s.request->damage_set;
  int successes = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ArmAdaptRun& r : runs) {
    successes += static_cast<int>(r.stopped);
    list.push_back(run_json(s, r));
  }
  j["conditions"] = runs.size();
  j["successes"] = successes;
  j["runs"] = std::move(list);
  return j;
}

}  // namespace

std::optional<std::string> ArmRobot::adaptation_session(const run::AdaptationRequest& r) const {
  ArmSession s = arm_session(r);
  const std::string where = "--map " + r.map.string();
  const io::MapFile map = io::read_map(r.map);
  check_map(map, where);
  const adapt::Repertoire repertoire = [&] {
    try {
      return target_repertoire(map.elites, s.target);
    } catch (const std::invalid_argument& e) {
      throw IoError(fmt::format("{}: {}", where, e.what()));
    }
  }();
  std::vector<ArmAdaptRun> runs;
  for (const DamageCondition& c : s.conditions) {
    runs.push_back(adapt_once(s, repertoire, c.damage));
  }
  if (!r.json) {
    return std::string{};
  }
  return (r.damage_set.empty() ? run_json(s, runs[0]) : damage_set_json(s, runs)).dump() + "\n";
}

}  // namespace ite::robots::arm
