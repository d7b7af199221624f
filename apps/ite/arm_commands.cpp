// `--robot arm` for `ite map`, `ite eval` and `ite adapt`: the 8-joint planar arm of Cully et al.
// 2015 (Extended Data Fig. 7; docs/arm.md).
#include "apps/ite/arm_commands.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/cli_checks.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include <algorithm>
#include <fmt/core.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/genome_text.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/core/version.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/robots/arm/evaluator.hpp"

namespace ite::app {

namespace {

namespace arm = ite::robots::arm;

}  // namespace

std::string default_arm_map() {
  if (const char* dir = std::getenv("ITE_DATA_DIR")) {
    return std::string(dir) + "/maps/arm";
  }
  return std::string(ITE_SOURCE_DATA_DIR) + "/maps/arm";
}

io::MapFile read_arm_map(const std::string& path, const char* flag) {
  io::MapFile map = io::read_map(path);
  if (map.info.robot != "arm" || map.genome_dim != static_cast<std::size_t>(arm::kNumJoints)) {
    throw ConfigError(
        fmt::format("{} {}: a {} map with {} parameters, expected an arm map (8 "
                    "joint parameters; build one with ite map --robot arm)",
                    flag, path, map.info.robot, map.genome_dim));
  }
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("{} {}: the map has no entries", flag, path));
  }
  return map;
}

namespace {

/// the default target: reachable by the intact arm and by all 14 damaged arms (docs/arm.md)
constexpr arm::Point kDefaultTarget{.x_m = -0.2, .y_m = 0.4};

struct ArmAdaptRun {
  std::string damage;
  int trials{0};
  bool stopped{false};
  double best_performance{0.0};
  int best_trial{0};
  std::vector<double> best_params;
  std::vector<double> best_descriptor;
  arm::Point best_position;
};

ArmAdaptRun adapt_once(const ArmAdaptOptions& opt,
                       const adapt::Repertoire& repertoire,
                       const arm::Damage& damage,
                       const arm::Point& target,
                       int trials,
                       std::string& csv) {
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite adapt: {} on the arm ({}), target ({}, {}) m, up to {} trials, stop "
               "within {} m\n",
               opt.method, damage.to_string(), target.x_m, target.y_m, trials,
               arm::kSuccessDistanceM);
    fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9} {:>9}  {}\n", "trial", "cell", "predicted",
               "stddev", "distance", "best", "stop test");
  }
  // the same rule for both methods: stop within 5 cm (their stop_value), else the budget
  run::AdaptationOptions options;
  options.on_trial = [&](const run::TrialRecord& r, const adapt::Adapter& a) {
    const adapt::Proposal& p = r.trial.proposal;
    const adapt::Trial& t = r.trial;
    const int k = a.num_trials();
    const bool stopped = t.stop_met;
    if (!opt.quiet) {
      fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9.4f} {:>9.4f}  {:.4f} {} -{}{}\n", k,
                 p.cell_index >= 0 ? std::to_string(p.cell_index) : "-",
                 std::isfinite(p.mean) ? fmt::format("{:.4f}", p.mean) : "-",
                 std::isfinite(p.stddev) ? fmt::format("{:.4f}", p.stddev) : "-", -r.measured,
                 -t.best_observed, t.best_observed, stopped ? ">=" : "<", arm::kSuccessDistanceM,
                 stopped ? "  -> stop" : "");
    }
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", damage.to_string(), k,
                       p.entry_index, p.cell_index, p.prior, p.mean, p.stddev, p.ucb,
                       r.behaviour[0], r.behaviour[1], -r.measured, -t.best_observed,
                       stopped ? 1 : 0, target.x_m, target.y_m);
    if (!opt.trace.empty()) {
      write_file_atomically(opt.trace, csv);
    }
  };
  const arm::RunResult result =
      arm::run_adaptation(opt.method == "ite" ? arm::Method::kIte : arm::Method::kBo, &repertoire,
                          damage, target, opt.seed, trials, options);
  const std::vector<run::TrialRecord>& records = result.run.trials;
  // the best trial: the earliest of the highest observed (as the adapter's best)
  const auto best_it = std::max_element(
      records.begin(), records.end(), [](const run::TrialRecord& x, const run::TrialRecord& y) {
        return x.trial.observed < y.trial.observed;
      });
  const run::TrialRecord& best = *best_it;
  ArmAdaptRun run;
  run.damage = damage.to_string();
  run.trials = static_cast<int>(records.size());
  run.stopped = result.run.stop_reason == adapt::StopReason::kCriterionMet;
  run.best_performance = best.trial.observed;
  run.best_trial = static_cast<int>(best_it - records.begin()) + 1;
  run.best_params = best.trial.proposal.genome;
  run.best_descriptor = best.trial.proposal.descriptor;
  run.best_position = arm::Point{.x_m = best.behaviour[0], .y_m = best.behaviour[1]};
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite adapt: {} after {} trials; best: trial {}, {:.4f} m from the target "
               "(end effector at ({:.4f}, {:.4f}))\n",
               run.stopped ? "reached the target" : "budget used", run.trials, run.best_trial,
               -run.best_performance, run.best_position.x_m, run.best_position.y_m);
  }
  return run;
}

nlohmann::ordered_json run_json(const ArmAdaptOptions& opt,
                                const ArmAdaptRun& run,
                                const arm::Point& target,
                                const std::string& map_path) {
  nlohmann::ordered_json j;
  j["robot"] = "arm";
  j["method"] = opt.method;
  j["trials"] = run.trials;
  j["stopped"] = run.stopped;
  j["best_performance"] = run.best_performance;
  j["distance"] = -run.best_performance;
  j["best_trial"] = run.best_trial;
  j["best_params"] = run.best_params;
  j["best_descriptor"] = run.best_descriptor;
  j["best_position"] = {run.best_position.x_m, run.best_position.y_m};
  j["target"] = {target.x_m, target.y_m};
  j["damage"] = run.damage;
  j["seed"] = opt.seed;
  j["map"] = opt.method == "ite" ? nlohmann::ordered_json(map_path) : nullptr;
  return j;
}

}  // namespace

void run_arm_adapt(const ArmAdaptOptions& options) {
  ArmAdaptOptions opt = options;
  if (opt.method == "bo-params") {
    opt.method = "bo";
  }
  if (opt.method != "ite" && opt.method != "bo") {
    throw ConfigError(
        fmt::format("--method '{}': the arm adapts with ite (M-BOA on the map) or "
                    "bo (GP-UCB in the 8-D joint space)",
                    opt.method));
  }
  if (opt.trials < 0 || opt.trials > 100000) {
    throw ConfigError(
        fmt::format("--trials {}: expected a number of trials in 1..100000", opt.trials));
  }
  const int trials = opt.trials > 0 ? opt.trials : arm::kDefaultMaxTrials;
  check_trials_for_method(trials, opt.method);
  if (!opt.damage_set.empty() && opt.damage_set != "paper") {
    throw ConfigError(
        fmt::format("--damage-set '{}': expected 'paper' (the 14 conditions of "
                    "Extended Data Fig. 7b)",
                    opt.damage_set));
  }
  if (!opt.damage_set.empty() && !opt.damages.empty()) {
    throw ConfigError("--damage-set paper runs its own 14 conditions: do not give --damage too");
  }
  std::vector<arm::DamageCondition> conditions;
  if (opt.damage_set == "paper") {
    conditions = arm::paper_damage_set();
  } else {
    arm::Damage damage = arm::parse_damages(opt.damages);
    conditions.push_back({damage.to_string(), damage});
  }
  const arm::Point target = opt.target.empty() ? kDefaultTarget : arm::parse_target(opt.target);
  arm::check_reachable(target);
  const std::string map_path = opt.map.empty() ? default_arm_map() : opt.map;
  if (!opt.trace.empty()) {
    refuse_overwriting_inputs(opt.trace, "--trace", {map_path});
  }
  const io::MapFile map = read_arm_map(map_path);
  const adapt::Repertoire repertoire = [&] {
    try {
      return arm::target_repertoire(map.elites, target);
    } catch (const std::invalid_argument& e) {
      throw IoError(fmt::format("--map {}: {}", map_path, e.what()));
    }
  }();
  std::string csv =
      "damage,trial,entry,cell,prior,predicted_mean,predicted_stddev,ucb,x_m,y_m,distance_m,"
      "best_distance_m,stop_met,target_x_m,target_y_m\n";
  std::vector<ArmAdaptRun> runs;
  for (const arm::DamageCondition& c : conditions) {
    runs.push_back(adapt_once(opt, repertoire, c.damage, target, trials, csv));
  }
  if (opt.json) {
    if (opt.damage_set.empty()) {
      fmt::print("{}\n", run_json(opt, runs[0], target, map_path).dump());
    } else {
      nlohmann::ordered_json j;
      j["robot"] = "arm";
      j["method"] = opt.method;
      j["damage_set"] = opt.damage_set;
      int successes = 0;
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const ArmAdaptRun& r : runs) {
        successes += static_cast<int>(r.stopped);
        list.push_back(run_json(opt, r, target, map_path));
      }
      j["conditions"] = runs.size();
      j["successes"] = successes;
      j["runs"] = std::move(list);
      fmt::print("{}\n", j.dump());
    }
  }
}

}  // namespace ite::app
