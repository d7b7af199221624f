// `ite experiment damage|knockouts|slopes`: the paper's hexapod adaptation experiments (Cully et
// al. 2015: Fig. 3, Extended Data Figs. 2 and 3) on the simulated robot, resumable, with raw CSV,
// a summary, figures and a report that sets each result beside the paper's claim.
#include "apps/ite/hexapod_experiments.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fmt/core.h>
#include <limits>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "apps/ite/python_figures.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/core/statistics.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/run/adaptation.hpp"
#include "ite/experiments/hexapod_plan.hpp"
#include "ite/experiments/hexapod_results.hpp"
#include "ite/experiments/hexapod_summary.hpp"

namespace ite::app {

namespace {

namespace fs = std::filesystem;
namespace hx = ite::robots::hexapod;
namespace ex = ite::experiments;
using Json = nlohmann::ordered_json;

using ex::Cell;
using ex::CellResult;
using ex::Condition;
using ex::Plan;
using ex::cell_key;
using ex::make_plan;
using ex::raw_row;
using ex::read_raw;

// ---- one adaptation ----------------------------------------------------------------------------

CellResult run_cell(const Plan& plan, const Cell& cell, const adapt::Repertoire& repertoire,
                    std::uint64_t seed, double reference, const PhysicsChoice& physics) {
  const Condition& cond = plan.conditions[cell.condition];
  const std::string& method = plan.methods[cell.method];
  const sim::RobotModel model =
      hx::build_model(hx::HexapodParams{}, hx::parse_damages(cond.damages));
  sim::WorldConfig world;
  world.slope_rad = slope_flag_rad(cond.slope_deg);
  hx::EvalConfig config;
  config.variant = hx::EvalConfig::Variant::kAdaptation;
  config = config.for_physics(physics.physics);
  hx::HexapodEvaluator robot(model, world, config, physics.factory());
  run::AdaptationSettings settings;
  const auto ref = hx::reference_gait();
  settings.start.assign(ref.begin(), ref.end());
  const std::unique_ptr<adapt::Adapter> adapter = run::make_adapter(
      plan.methods_are_descriptors ? run::Method::kIte : run::parse_method(method), repertoire,
      plan.budget, seed, settings);
  Rng noise = Rng::derive(seed, 2);
  CellResult r;
  r.condition = cond.name;
  r.method = method;
  r.map_index = cell.map_index;
  r.replicate = cell.replicate;
  r.slope_deg = cond.slope_deg;
  r.reference = reference;
  double trial_s = 0.0;  // in the simulator
  double best_obs = -1e300;
  double best_true = 0.0;
  run::AdaptationOptions options;
  options.use_stop_rule = plan.use_stop;
  options.noise = [&noise](double measured) { return paper_noise(measured, noise); };
  options.on_trial = [&](const run::TrialRecord& t, const adapt::Adapter&) {
    if (t.trial.observed > best_obs) {  // the controller the method would keep
      best_obs = t.trial.observed;
      best_true = t.measured;
    }
    r.curve.push_back(best_true);
  };
  const auto start = std::chrono::steady_clock::now();
  const run::AdaptationRun run = run::run_adaptation(
      *adapter,
      [&](const adapt::Proposal& p) {
        const auto t0 = std::chrono::steady_clock::now();
        qd::Evaluation e = robot.evaluate(p.genome);
        trial_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return e;
      },
      options);
  r.trials = adapter->num_trials();
  r.stopped = run.stop_reason == adapt::StopReason::kCriterionMet;
  r.best_observed = best_obs;
  r.best_measured = best_true;
  // the adapter's own time (and the loop's): the simulation excluded
  r.compute_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - trial_s;
  return r;
}

// ---- the command -------------------------------------------------------------------------------

std::string sanitized(const std::string& name) {
  std::string s = name;
  std::replace(s.begin(), s.end(), ':', '_');
  return s;
}

/// Builds (or resumes, or leaves as it is when complete) the map of one descriptor with this
/// very program: `ite map --descriptor NAME --evals N --out DIR` in a child process.
void build_descriptor_map(const std::string& descriptor, const fs::path& dir,
                          std::uint64_t evaluations, const HexapodExperimentOptions& opt) {
  if (fs::exists(dir / "map.toml")) {
    const io::MapFile m = io::read_map(dir);
    if (m.info.descriptor != descriptor) {
      throw ConfigError(fmt::format("{}: a map of descriptor '{}', expected '{}'", dir.string(),
                                    m.info.descriptor, descriptor));
    }
    if (m.info.num_evaluations >= evaluations) {
      return;
    }
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::string cmd;
  if (fs::exists(dir / "map.toml")) {
    cmd = fmt::format("'{}' map --resume '{}' --evals {} --threads {} --quiet", self,
                      dir.string(), evaluations, opt.threads);
  } else {
    cmd = fmt::format("'{}' map --descriptor '{}' --evals {} --threads {} --seed {} --out '{}' "
                      "--physics {} --quiet",
                      self, descriptor, evaluations, opt.threads, opt.seed, dir.string(),
                      opt.physics);
  }
  if (!opt.quiet) {
    fmt::print(stderr, "  building the {} map ({} evaluations) in {}\n", descriptor, evaluations,
               dir.string());
  }
  const int status = std::system(cmd.c_str());
  if (status != 0) {
    throw IoError(fmt::format("building the {} map in {} failed (exit status {}; its message is "
                              "above)",
                              descriptor, dir.string(), status));
  }
}

void run_experiment(const std::string& name, const HexapodExperimentOptions& opt,
                    Distributed& dist) {
  if (opt.scale != "small" && opt.scale != "paper") {
    throw ConfigError(fmt::format("--scale '{}': expected 'small' or 'paper'", opt.scale));
  }
  Plan plan = make_plan(name, opt.scale);
  const PhysicsChoice physics = resolve_physics(opt.physics);
  if (opt.replicates > 0) {
    plan.replicates = opt.replicates;
  }
  if (opt.trials > 0) {
    plan.budget = opt.trials;  // "after 150 trials" then means after the whole, smaller budget
  }
  ex::select_conditions(plan, opt.only);
  ex::select_methods(plan, opt.methods);
  std::vector<std::string> map_paths = opt.maps;
  if (map_paths.empty()) {
    map_paths.push_back(default_map_path());
  }
  std::vector<io::MapFile> maps;
  std::vector<adapt::Repertoire> repertoires;
  for (const std::string& p : map_paths) {
    maps.push_back(io::read_map(p));
    if (maps.back().info.robot != "hexapod" || maps.back().elites.empty()) {
      throw ConfigError(fmt::format("--map {}: expected a non-empty hexapod map", p));
    }
  }
  const fs::path dir = opt.out.empty() ? fs::path("experiments") / name : fs::path(opt.out);
  fs::create_directories(dir);
  if (plan.methods_are_descriptors) {
    // one map per descriptor, built (or resumed) by `ite map` itself in DIR/maps/NAME
    if (opt.map_evals > 0) {
      plan.map_evaluations = opt.map_evals;
    }
    maps.clear();
    map_paths.clear();
    for (const std::string& d : plan.methods) {
      if (dist.is_root()) {
        build_descriptor_map(d, dir / "maps" / sanitized(d), plan.map_evaluations, opt);
      }
    }
    dist.barrier();  // the other ranks read the maps rank 0 built
    for (const std::string& d : plan.methods) {
      const fs::path md = dir / "maps" / sanitized(d);
      maps.push_back(io::read_map(md));
      map_paths.push_back(md.string());
    }
  }
  for (std::size_t i = 0; i < maps.size(); ++i) {
    repertoires.push_back(adapt::Repertoire::from_elites(maps[i].elites));
    if (maps[i].info.physics != sim::physics_name(physics.physics) && dist.is_root()
        && !opt.quiet) {
      fmt::print(stderr,
                 "warning: reality gap: the map {} was made with {} physics, the damaged robot "
                 "is simulated with {} (docs/mujoco.md)\n",
                 map_paths[i], maps[i].info.physics, sim::physics_name(physics.physics));
    }
  }

  // the settings of the run: a restart must use the same ones
  Json settings;
  settings["experiment"] = name;
  settings["scale"] = opt.scale;
  settings["seed"] = opt.seed;
  settings["replicates"] = plan.replicates;
  settings["budget"] = plan.budget;
  Json conds = Json::array();
  for (const Condition& c : plan.conditions) {
    conds.push_back(c.name);
  }
  settings["conditions"] = conds;
  settings["methods"] = plan.methods;
  settings["physics"] = opt.physics;
  if (plan.methods_are_descriptors) {
    settings["map_evaluations"] = plan.map_evaluations;
  }
  Json fps = Json::array();
  for (const adapt::Repertoire& r : repertoires) {
    fps.push_back(fmt::format("{:016x}", r.fingerprint()));
  }
  settings["map_fingerprints"] = fps;
  const fs::path settings_path = dir / "settings.json";
  if (fs::exists(settings_path)) {
    std::ifstream in(settings_path);
    Json old;
    try {
      old = Json::parse(in);
    } catch (const std::exception& e) {
      throw ConfigError(fmt::format("{}: not JSON ({})", settings_path.string(), e.what()));
    }
    if (old != settings) {
      throw ConfigError(fmt::format("{} holds a run of other settings ({}); use another --out or "
                                    "delete the folder",
                                    dir.string(), old.dump()));
    }
  } else if (dist.is_root()) {
    write_file_atomically(settings_path, settings.dump(2) + "\n");
  }

  // the work, and what a previous run already did
  std::vector<Cell> cells;
  for (std::size_t c = 0; c < plan.conditions.size(); ++c) {
    for (std::size_t m = 0; m < plan.methods.size(); ++m) {
      for (std::size_t k = 0; k < maps.size(); ++k) {
        if (plan.methods_are_descriptors && k != m) {
          continue;  // each descriptor adapts with its own map
        }
        for (int r = 0; r < plan.replicates; ++r) {
          cells.push_back({c, m, k, r});
        }
      }
    }
  }
  const fs::path raw_path = dir / "raw.csv";
  // rows of raw.csv, and of the per-rank files an interrupted MPI run left
  auto rank_file = [&](int rank) { return dir / fmt::format("raw.rank-{}.csv", rank); };
  std::vector<CellResult> done_rows = read_raw(raw_path);
  {
    std::set<std::string> seen;
    for (const CellResult& r : done_rows) {
      seen.insert(cell_key(r.condition, r.method, r.map_index, r.replicate));
    }
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string f = entry.path().filename().string();
      if (f.rfind("raw.rank-", 0) == 0 && entry.path().extension() == ".csv") {
        for (CellResult& r : read_raw(entry.path())) {
          if (seen.insert(cell_key(r.condition, r.method, r.map_index, r.replicate)).second) {
            done_rows.push_back(std::move(r));
          }
        }
      }
    }
  }
  std::set<std::string> done;
  for (const CellResult& r : done_rows) {
    done.insert(cell_key(r.condition, r.method, r.map_index, r.replicate));
  }
  std::vector<std::size_t> pending;  // this rank's share: cell i with i mod size == rank
  std::size_t num_pending_all = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Cell& c = cells[i];
    if (done.count(cell_key(plan.conditions[c.condition].name, plan.methods[c.method],
                            c.map_index, c.replicate)) == 0) {
      ++num_pending_all;
      if (static_cast<int>(i % static_cast<std::size_t>(dist.size())) == dist.rank()) {
        pending.push_back(i);
      }
    }
  }
  if (!opt.quiet && dist.is_root()) {
    fmt::print(stderr, "ite experiment {} ({} scale): {} conditions x {} methods x {} maps x {} "
               "replicates = {} adaptations of up to {} trials; {} already done in {}{}\n",
               name, opt.scale, plan.conditions.size(), plan.methods.size(),
               plan.methods_are_descriptors ? 1 : maps.size(), plan.replicates, cells.size(),
               plan.budget, cells.size() - num_pending_all, dir.string(),
               dist.size() > 1 ? fmt::format(", on {} MPI ranks", dist.size()) : "");
  }

  // the reference gait under each condition (deterministic, once)
  std::vector<double> reference(plan.conditions.size(), 0.0);
  parallel_for_each_index(
      plan.conditions.size(), opt.threads, [] { return std::make_unique<int>(0); },
      [&](int&, std::size_t c) {
        const sim::RobotModel model = hx::build_model(
            hx::HexapodParams{}, hx::parse_damages(plan.conditions[c].damages));
        sim::WorldConfig world;
        world.slope_rad = slope_flag_rad(plan.conditions[c].slope_deg);
        hx::EvalConfig config;
        config.variant = hx::EvalConfig::Variant::kAdaptation;
        config = config.for_physics(physics.physics);
        hx::HexapodEvaluator robot(model, world, config, physics.factory());
        reference[c] = robot.run(hx::reference_gait()).fitness_m;
      });

  std::mutex mutex;
  std::vector<CellResult> rows = done_rows;  // alone: everything; under MPI: this rank's new rows
  if (dist.size() > 1) {
    rows.clear();
  }
  const fs::path my_raw = dist.size() > 1 ? rank_file(dist.rank()) : raw_path;
  const auto start = std::chrono::steady_clock::now();
  std::size_t finished = 0;
  auto write_raw = [&](const fs::path& path) {
    // in plan order, so the file does not depend on the thread count or the restarts
    std::map<std::string, std::size_t> order;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Cell& c = cells[i];
      order[cell_key(plan.conditions[c.condition].name, plan.methods[c.method], c.map_index,
                     c.replicate)] = i;
    }
    std::vector<const CellResult*> sorted;
    for (const CellResult& r : rows) {
      sorted.push_back(&r);
    }
    std::sort(sorted.begin(), sorted.end(), [&](const CellResult* a, const CellResult* b) {
      return order[cell_key(a->condition, a->method, a->map_index, a->replicate)] <
             order[cell_key(b->condition, b->method, b->map_index, b->replicate)];
    });
    std::string text = ex::raw_header();
    for (const CellResult* r : sorted) {
      text += raw_row(*r);
    }
    write_file_atomically(path, text);
  };
  parallel_for_each_index(
      pending.size(), opt.threads, [] { return std::make_unique<int>(0); },
      [&](int&, std::size_t i) {
        const std::size_t index = pending[i];
        const Cell& c = cells[index];
        // a stream per cell of the full plan: the same adaptation whatever ran before
        const std::uint64_t seed = Rng::derive(opt.seed, 1000 + index).uniform_int(1ULL << 62);
        CellResult r = run_cell(plan, c, repertoires[c.map_index], seed, reference[c.condition],
                                physics);
        const std::lock_guard<std::mutex> lock(mutex);
        rows.push_back(std::move(r));
        write_raw(my_raw);  // after every adaptation: an interrupted run loses nothing finished
        ++finished;
        if (!opt.quiet) {
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          const double eta = elapsed / static_cast<double>(finished) *
                             static_cast<double>(pending.size() - finished);
          const CellResult& last = rows.back();
          fmt::print(stderr, "  [{:>4}/{}] {:<14} {:<16} map {} rep {}: {:>3} trials, best "
                     "{:.2f} m (reference {:.2f}) | {:.0f} s elapsed, ETA {:.0f} s\n",
                     finished, pending.size(), last.condition, last.method, last.map_index,
                     last.replicate, last.trials, last.best_measured, last.reference, elapsed,
                     eta);
        }
      });
  if (dist.size() > 1) {
    // rank 0 merges every rank's rows into raw.csv; the others wait for the end of the job
    dist.barrier();
    if (!dist.is_root()) {
      const std::atomic<bool> never{false};
      dist.serve([](const auto&, auto, auto&) {}, never);
      return;
    }
    rows = done_rows;
    std::set<std::string> seen;
    for (const CellResult& r : rows) {
      seen.insert(cell_key(r.condition, r.method, r.map_index, r.replicate));
    }
    for (int rank = 0; rank < dist.size(); ++rank) {
      if (!fs::exists(rank_file(rank))) {
        continue;
      }
      for (CellResult& r : read_raw(rank_file(rank))) {
        if (seen.insert(cell_key(r.condition, r.method, r.map_index, r.replicate)).second) {
          rows.push_back(std::move(r));
        }
      }
    }
  }
  if (rows.empty()) {
    throw ConfigError("ite experiment: nothing to run");
  }
  write_raw(raw_path);
  for (const auto& entry : fs::directory_iterator(dir)) {  // merged into raw.csv
    const std::string f = entry.path().filename().string();
    if (f.rfind("raw.rank-", 0) == 0 && entry.path().extension() == ".csv") {
      fs::remove(entry.path());
    }
  }

  const ex::HexapodSummary s = ex::summarise(plan, rows, map_paths);
  const Json& summary = s.json;
  write_file_atomically(dir / "summary.csv", s.csv);
  write_file_atomically(dir / "summary.json", summary.dump(2) + "\n");
  run_figure_script("experiment.py", {"--dir", dir.string()});
  if (opt.json) {
    fmt::print("{}\n", summary.dump());
  } else {
    fmt::print("ite experiment {}: {} adaptations; results, figures and report in {}/ "
               "(report.md, report.html)\n",
               name, rows.size(), dir.string());
    for (const Json& c : summary["claims"]) {
      fmt::print("  [{}] {}: {}\n", c["agrees"].get<bool>() ? "agrees" : "differs",
                 c["paper"].get<std::string>(), c["ours"].get<std::string>());
    }
  }
}

}  // namespace

void add_hexapod_experiments(CLI::App& experiment, Distributed& dist) {
  const std::vector<std::pair<const char*, const char*>> kinds = {
      {"damage", "C1-C6 analogues and the six leg removals: trials, time, speed vs the "
                 "reference gait (Fig. 3)"},
      {"knockouts", "IT&E vs random, bo-noprior, bo-params, policy-gradient after 17 and 150 "
                    "trials on the six leg removals (Extended Data Fig. 2)"},
      {"slopes", "-20..+20 degree slopes, intact and each leg removed, IT&E vs the reference "
                 "gait (Extended Data Fig. 3)"},
      {"descriptors", "maps built with each alternative behaviour descriptor, IT&E after 17 and "
                      "150 trials on the six leg removals (Extended Data Fig. 4)"}};
  for (const auto& [name, help] : kinds) {
    auto opt = std::make_shared<HexapodExperimentOptions>();
    CLI::App* cmd = experiment.add_subcommand(name, help);
    cmd->add_option("--scale", opt->scale, "small (minutes) or paper (the paper's counts)")
        ->capture_default_str();
    cmd->add_option("--out", opt->out, "output folder (default experiments/NAME); a restart "
                                       "skips the adaptations already done");
    cmd->add_option("--threads", opt->threads, "threads (default: all cores)")
        ->check(threads_validator());
    cmd->add_option("--map", opt->maps, "map(s) to adapt with (repeatable; default: the shipped "
                                        "map; the paper used 8 per setting)");
    cmd->add_option("--replicates", opt->replicates, "replicates per condition and map "
                                                     "(default: by scale)")
        ->check(unsigned_flag(1, 100000));
    cmd->add_option("--trials", opt->trials,
                    "trial budget (default: 20; knockouts and descriptors 150)")
        ->check(unsigned_flag(1, 2000));
    if (std::string(name) == "descriptors") {
      cmd->add_option("--map-evals", opt->map_evals,
                      "evaluations per descriptor map (default: 600 small, 200000 paper)")
          ->check(unsigned_flag(1, kMaxStoredInteger));
    }
    cmd->add_option("--only", opt->only, "run only these conditions (repeatable)");
    cmd->add_option("--method", opt->methods, "run only these methods (repeatable)");
    cmd->add_option("--seed", opt->seed, "seed of the whole experiment")
        ->capture_default_str()
        ->check(unsigned_flag(0, kMaxStoredInteger));
    add_physics_option(*cmd, opt->physics);
    cmd->add_flag("--json", opt->json, "print summary.json on stdout");
    cmd->add_flag("--quiet", opt->quiet, "no progress on stderr");
    const std::string n = name;
    cmd->callback([n, opt, &dist] { run_experiment(n, *opt, dist); });
  }
}

}  // namespace ite::app
