// `--robot arm` for `ite map`, `ite eval` and `ite adapt`: the 8-joint planar arm of Cully et al.
// 2015 (Extended Data Fig. 7; docs/arm.md).
#include "apps/ite/arm_commands.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/cli_checks.hpp"
#include "apps/ite/map_run.hpp"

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
#include <toml++/toml.h>
#include <unistd.h>

#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/core/version.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/robots/arm/evaluator.hpp"

namespace ite::app {

namespace {

namespace arm = ite::robots::arm;

constexpr const char* kEngine = "none (closed-form kinematics)";

/// `ite map --robot arm` settings; configs/map_arm.toml lists every key.
struct ArmMapConfig {
  std::uint64_t evaluations{0};
  std::uint64_t seed{1};
  int cells_per_dim{arm::kDefaultCellsPerDim};
  int checkpoint_every{100};
  qd::MapElitesConfig map_elites{};
  qd::PolynomialEmitterConfig polynomial{
      .genome_dim = arm::kNumJoints, .eta = 10.0, .mutation_rate = 1.0 / arm::kNumJoints};

  ArmMapConfig() {
    map_elites.num_random_init = 400;
    map_elites.batch_size = 400;
    map_elites.archive.qd_score_offset = -3.0;  // fitness >= -(pi/2)^2: rad^2
  }

  void validate() const {
    (void)arm::grid_config(cells_per_dim);
    if (checkpoint_every < 1) {
      throw ConfigError(
          fmt::format("arm map config: map.checkpoint_every = {}, expected an "
                      "integer >= 1 (generations)",
                      checkpoint_every));
    }
    map_elites.validate();
    polynomial.validate();
  }

  [[nodiscard]] std::string to_toml() const {
    toml::table t;
    t.insert("map", toml::table{{"robot", "arm"},
                                {"evaluations", static_cast<std::int64_t>(evaluations)},
                                {"seed", static_cast<std::int64_t>(seed)},
                                {"cells_per_dim", cells_per_dim},
                                {"checkpoint_every", checkpoint_every}});
    t.insert("map_elites",
             toml::table{{"num_random_init", static_cast<std::int64_t>(map_elites.num_random_init)},
                         {"batch_size", static_cast<std::int64_t>(map_elites.batch_size)}});
    t.insert("emitter",
             toml::table{{"eta", polynomial.eta}, {"mutation_rate", polynomial.mutation_rate}});
    std::ostringstream s;
    s << "# ite map --robot arm: resolved configuration (docs/arm.md)\n" << t << "\n";
    return s.str();
  }
};

toml::table parse_toml(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) {
      throw IoError(fmt::format("{}: cannot open the config file", path.string()));
    }
    throw ConfigError(
        fmt::format("{}:{}: {}", path.string(), e.source().begin.line, e.description()));
  }
}

void load_arm_config(const std::filesystem::path& path, ArmMapConfig& c) {
  const toml::table root = parse_toml(path);
  const std::string where = path.string();
  const std::map<std::string, std::set<std::string>> known{
      {"map", {"robot", "evaluations", "seed", "cells_per_dim", "checkpoint_every"}},
      {"map_elites", {"num_random_init", "batch_size"}},
      {"emitter", {"eta", "mutation_rate"}}};
  for (const auto& [section, node] : root) {
    const auto it = known.find(std::string(section.str()));
    if (it == known.end() || !node.is_table()) {
      throw ConfigError(
          fmt::format("{}:{}: unknown section '{}' (known: map, map_elites, "
                      "emitter)",
                      where, node.source().begin.line, section.str()));
    }
    for (const auto& [key, value] : *node.as_table()) {
      if (it->second.count(std::string(key.str())) == 0) {
        throw ConfigError(fmt::format("{}:{}: unknown key '{}.{}'", where,
                                      value.source().begin.line, section.str(), key.str()));
      }
    }
  }
  const auto integer = [&](const char* section, const char* key, auto& out) {
    const auto node = root[section][key];
    if (!node) {
      return;
    }
    using T = std::remove_reference_t<decltype(out)>;
    const auto v = node.template value_exact<std::int64_t>();
    const auto max = static_cast<std::int64_t>(std::min<std::uint64_t>(
        static_cast<std::uint64_t>(std::numeric_limits<T>::max()), kMaxStoredInteger));
    if (!v || *v < 0 || *v > max) {
      throw ConfigError(fmt::format("{}:{}: {}.{} must be an integer in 0..{}", where,
                                    node.node()->source().begin.line, section, key, max));
    }
    out = static_cast<T>(*v);
  };
  const auto number = [&](const char* section, const char* key, double& out) {
    const auto node = root[section][key];
    if (!node) {
      return;
    }
    const auto v = node.template value<double>();
    if (!v) {
      throw ConfigError(fmt::format("{}:{}: {}.{} must be a number", where,
                                    node.node()->source().begin.line, section, key));
    }
    out = *v;
  };
  if (const auto robot = root["map"]["robot"].value<std::string>(); robot && *robot != "arm") {
    throw ConfigError(
        fmt::format("{}: map.robot = '{}', expected 'arm' (this is ite map --robot "
                    "arm)",
                    where, *robot));
  }
  integer("map", "evaluations", c.evaluations);
  integer("map", "seed", c.seed);
  integer("map", "cells_per_dim", c.cells_per_dim);
  integer("map", "checkpoint_every", c.checkpoint_every);
  integer("map_elites", "num_random_init", c.map_elites.num_random_init);
  integer("map_elites", "batch_size", c.map_elites.batch_size);
  number("emitter", "eta", c.polynomial.eta);
  number("emitter", "mutation_rate", c.polynomial.mutation_rate);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  }
}

std::vector<double> parse_numbers(const std::string& text, const std::string& where) {
  const std::vector<double> out = parse_number_list(
      text, where, /*commas=*/true, [](double) { return true; }, "a number");
  if (out.size() != static_cast<std::size_t>(arm::kNumJoints)) {
    throw ConfigError(
        fmt::format("{}: {} numbers, expected 8 joint commands in [0, 1] (the "
                    "genome: angle = (g - 0.5) pi)",
                    where, out.size()));
  }
  for (std::size_t j = 0; j < out.size(); ++j) {
    if (!(out[j] >= 0.0 && out[j] <= 1.0)) {
      throw ConfigError(fmt::format("{}: value {} = {}, expected in [0, 1]", where, j, out[j]));
    }
  }
  return out;
}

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

void run_arm_map(const ArmMapOptions& opt, Distributed& dist) {
  const std::filesystem::path dir = opt.resume.empty() ? opt.out : opt.resume;
  ArmMapConfig config;
  std::optional<io::MapFile> checkpoint;
  FileLock lock;  // held from before the checkpoint is read until the run ends
  if (!opt.resume.empty()) {
    if (!opt.config.empty() || opt.seed_given || !opt.out.empty()) {
      throw ConfigError(
          "ite map --resume DIR: the run's settings come from DIR/config.toml; "
          "only --evals and --threads may be given");
    }
    lock = lock_run_dir(dir, dist);
    require_first_checkpoint(dir);
    load_arm_config(dir / "config.toml", config);
    checkpoint = read_arm_map(dir.string(), "--resume");  // one read: the arm's checks, then
    require_checkpoint(*checkpoint, dir);                  // the checkpoint state
  } else {
    if (opt.out.empty()) {
      throw ConfigError("ite map: --out DIR is required (or --resume DIR)");
    }
    if (!opt.config.empty()) {
      load_arm_config(opt.config, config);
    }
    if (opt.seed_given) {
      config.seed = opt.seed;
    }
    require_new_run_dir(dir);
  }
  if (opt.evals > 0) {
    config.evaluations = opt.evals;
  }
  if (opt.checkpoint_every > 0) {
    config.checkpoint_every = opt.checkpoint_every;
  }
  if (config.evaluations == 0) {
    throw ConfigError("ite map: give the budget with --evals N (or map.evaluations in --config)");
  }
  config.map_elites.seed = config.seed;
  config.validate();

  WorkerPool<arm::ArmEvaluator> pool(opt.threads,
                                     [] { return std::make_unique<arm::ArmEvaluator>(); });
  MapRunSetup setup;
  setup.dir = dir;
  setup.budget = config.evaluations;
  setup.checkpoint_every = config.checkpoint_every;
  setup.map_elites = config.map_elites;
  setup.emitter = std::make_unique<qd::PolynomialMutationEmitter>(config.polynomial);
  setup.make_cells = [&] { return qd::CellSpace(qd::Grid(arm::grid_config(config.cells_per_dim))); };
  setup.genome_dim = arm::kNumJoints;
  setup.descriptor_dim = 2;
  setup.info.robot = "arm";
  setup.info.descriptor = "end_effector";
  setup.info.damage = "intact";
  setup.info.emitter = "polynomial";
  setup.info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  setup.info.engine = kEngine;
  setup.info.seed = config.seed;
  setup.info.evaluation = {{"performance", "-variance of the 8 joint angles (rad^2)"},
                           {"descriptor", "end effector x, y (m)"},
                           {"cells_per_dim", std::to_string(config.cells_per_dim)}};
  setup.checkpoint = std::move(checkpoint);
  setup.config_toml = config.to_toml();
  setup.banner = fmt::format("arm ({} x {} cells, polynomial mutation eta {}, rate {}), {} threads",
                             config.cells_per_dim, config.cells_per_dim, config.polynomial.eta,
                             config.polynomial.mutation_rate, pool.num_threads());
  setup.fitness_unit = "rad^2";
  setup.fitness_decimals = 4;
  setup.quiet = opt.quiet;
  setup.lock = std::move(lock);
  drive_map(std::move(setup), dist, pool_evaluate(pool), map_stop_flag());
}

void run_arm_eval(const ArmEvalOptions& opt) {
  const arm::Damage damage = arm::parse_damages(opt.damages);
  std::vector<std::vector<double>> genomes;
  if (!opt.params.empty()) {
    genomes.push_back(parse_numbers(opt.params, "--params"));
  }
  if (!opt.params_file.empty()) {
    std::ifstream in(opt.params_file);
    if (!in) {
      throw IoError(fmt::format("--params-file {}: cannot open", opt.params_file));
    }
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) {
        line.resize(hash);
      }
      if (line.find_first_not_of(" \t\r") == std::string::npos) {
        continue;
      }
      genomes.push_back(parse_numbers(line, fmt::format("{}:{}", opt.params_file, number)));
    }
  }
  if (genomes.empty()) {
    throw ConfigError(
        "ite eval --robot arm: give a controller with --params \"g0 ... g7\" (8 "
        "values in [0, 1]) or --params-file FILE");
  }
  arm::ArmEvaluator evaluator(damage);
  for (const std::vector<double>& genome : genomes) {
    const arm::JointAngles actual = damage.apply(arm::angles_of_genome(genome));
    const qd::Evaluation e = evaluator.evaluate(genome);
    if (opt.json) {
      nlohmann::ordered_json j;
      j["robot"] = "arm";
      j["damage"] = damage.to_string();
      j["params"] = genome;
      j["angles_rad"] = std::vector<double>(actual.begin(), actual.end());
      j["end_effector"] = e.descriptor;
      j["performance"] = e.fitness;
      fmt::print("{}\n", j.dump());
    } else {
      std::string angles;
      for (const double a : actual) {
        angles += fmt::format(" {:.1f}", a * 180.0 / std::numbers::pi);
      }
      fmt::print(
          "arm ({}): end effector ({:.4f}, {:.4f}) m, joint angles (deg){}, performance "
          "-variance = {:.5f} rad^2\n",
          damage.to_string(), e.descriptor[0], e.descriptor[1], angles, e.fitness);
    }
  }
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
  std::unique_ptr<adapt::Adapter> adapter;
  if (opt.method == "ite") {
    adapter = std::make_unique<adapt::Mboa>(repertoire, arm::mboa_config(trials));
  } else {
    adapter = std::make_unique<adapt::BoParams>(arm::bo_config(trials), Rng::derive(opt.seed, 1));
  }
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite adapt: {} on the arm ({}), target ({}, {}) m, up to {} trials, stop "
               "within {} m\n",
               opt.method, damage.to_string(), target.x_m, target.y_m, trials,
               arm::kSuccessDistanceM);
    fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9} {:>9}  {}\n", "trial", "cell", "predicted",
               "stddev", "distance", "best", "stop test");
  }
  bool stopped = false;
  while (!adapter->should_stop() && !stopped) {
    const adapt::Proposal p = adapter->propose();
    const arm::Point tip = arm::end_effector(damage.apply(arm::angles_of_genome(p.genome)));
    const double performance = -arm::distance(tip, target);
    adapter->observe(performance);
    const adapt::Trial& t = adapter->result().trace.back();
    const int k = adapter->num_trials();
    // the same rule for both methods: stop within 5 cm (M-BOA's own stop_value; BO's budget)
    stopped = t.best_observed >= -arm::kSuccessDistanceM;
    if (!opt.quiet) {
      fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9.4f} {:>9.4f}  {:.4f} {} -{}{}\n", k,
                 p.cell_index >= 0 ? std::to_string(p.cell_index) : "-",
                 std::isfinite(p.mean) ? fmt::format("{:.4f}", p.mean) : "-",
                 std::isfinite(p.stddev) ? fmt::format("{:.4f}", p.stddev) : "-", -performance,
                 -t.best_observed, t.best_observed, stopped ? ">=" : "<", arm::kSuccessDistanceM,
                 stopped ? "  -> stop" : "");
    }
    csv +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", damage.to_string(), k,
                    p.entry_index, p.cell_index, p.prior, p.mean, p.stddev, p.ucb, tip.x_m, tip.y_m,
                    -performance, -t.best_observed, stopped ? 1 : 0, target.x_m, target.y_m);
    if (!opt.trace.empty()) {
      write_file_atomically(opt.trace, csv);
    }
  }
  const adapt::AdaptationResult& result = adapter->result();
  const adapt::Trial& best = result.best();
  ArmAdaptRun run;
  run.damage = damage.to_string();
  run.trials = adapter->num_trials();
  run.stopped = stopped;
  run.best_performance = best.observed;
  run.best_trial = result.best_trial_index + 1;
  run.best_params = best.proposal.genome;
  run.best_descriptor = best.proposal.descriptor;
  run.best_position = arm::end_effector(damage.apply(arm::angles_of_genome(best.proposal.genome)));
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite adapt: {} after {} trials; best: trial {}, {:.4f} m from the target "
               "(end effector at ({:.4f}, {:.4f}))\n",
               stopped ? "reached the target" : "budget used", run.trials, run.best_trial,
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
