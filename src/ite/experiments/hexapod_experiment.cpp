#include "ite/experiments/hexapod_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <mutex>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ite/core/atomic_file.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/robots/hexapod/noise.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/adaptation.hpp"
#include "ite/run/map_run.hpp"
#include "ite/sim/physics.hpp"

namespace ite::experiments {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

/// the damaged hexapod of a condition, as the 2015 adaptation experiments simulated it
std::unique_ptr<run::Robot> damaged_hexapod(const Condition& condition,
                                            const std::string& physics) {
  run::RobotSpec spec;
  spec.name = "hexapod";
  spec.damages = condition.damages;
  spec.slope_deg = condition.slope_deg;
  spec.physics = physics;
  spec.variant = "adaptation";
  return robots::make_robot(spec);
}

fs::path rank_file(const fs::path& dir, int rank) {
  return dir / fmt::format("raw.rank-{}.csv", rank);
}

bool is_rank_file(const fs::path& path) {
  return path.filename().string().rfind("raw.rank-", 0) == 0 && path.extension() == ".csv";
}

// the settings of the run: a restart must use the same ones
Json settings_json(const HexapodExperimentOptions& opt, const Plan& plan,
                   const std::vector<adapt::Repertoire>& repertoires) {
  Json settings;
  settings["experiment"] = plan.name;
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
  return settings;
}

void check_or_write_settings(const fs::path& dir, const Json& settings, bool root) {
  const fs::path path = dir / "settings.json";
  if (fs::exists(path)) {
    std::ifstream in(path);
    Json old;
    try {
      old = Json::parse(in);
    } catch (const std::exception& e) {
      throw ConfigError(fmt::format("{}: not JSON ({})", path.string(), e.what()));
    }
    if (old != settings) {
      throw ConfigError(fmt::format("{} holds a run of other settings ({}); use another --out or "
                                    "delete the folder",
                                    dir.string(), old.dump()));
    }
  } else if (root) {
    write_file_atomically(path, settings.dump(2) + "\n");
  }
}

// rows of raw.csv, and of the per-rank files an interrupted MPI run left
std::vector<CellResult> rows_done(const fs::path& dir) {
  std::vector<CellResult> rows = read_raw(dir / "raw.csv");
  std::set<std::string> seen;
  for (const CellResult& r : rows) {
    seen.insert(cell_key(r));
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (is_rank_file(entry.path())) {
      for (CellResult& r : read_raw(entry.path())) {
        if (seen.insert(cell_key(r)).second) {
          rows.push_back(std::move(r));
        }
      }
    }
  }
  return rows;
}

}  // namespace

std::string descriptor_folder(const std::string& descriptor) {
  std::string s = descriptor;
  std::replace(s.begin(), s.end(), ':', '_');
  return s;
}

void build_descriptor_map(const std::string& descriptor, const fs::path& dir,
                          std::uint64_t evaluations, std::uint64_t seed,
                          const std::string& physics, int threads, const LogFn& log) {
  const bool exists = fs::exists(dir / "map.toml");
  if (exists) {
    const io::MapFile m = io::read_map(dir);
    if (m.info.descriptor != descriptor) {
      throw ConfigError(fmt::format("{}: a map of descriptor '{}', expected '{}'", dir.string(),
                                    m.info.descriptor, descriptor));
    }
    if (m.info.num_evaluations >= evaluations) {
      return;
    }
  }
  run::RobotSpec spec;
  if (exists) {
    spec = run::robot_spec_of_run(dir);
  } else {
    spec.name = "hexapod";
    spec.descriptor = descriptor;
    spec.seed = seed;
    spec.physics = physics;
  }
  spec.evaluations = evaluations;
  if (log) {
    log(fmt::format("  building the {} map ({} evaluations) in {}", descriptor, evaluations,
                    dir.string()));
  }
  const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  if (!exists) {
    fs::create_directories(dir);
  }
  run::MapRun map_run = exists ? run::MapRun::resume(dir, *robot) : run::MapRun::create(dir, *robot);
  (void)map_run.run(evaluations, run::thread_pool_evaluate(*robot, threads));
}

double reference_performance(const Condition& condition, const std::string& physics) {
  const std::unique_ptr<run::Robot> robot = damaged_hexapod(condition, physics);
  adapt::Proposal reference;
  reference.genome = robot->adaptation_settings().start;
  return run::robot_trial(*robot)(reference).fitness;
}

CellResult run_cell(const Plan& plan, const Cell& cell, const adapt::Repertoire& repertoire,
                    std::uint64_t seed, double reference, const std::string& physics) {
  const Condition& cond = plan.conditions[cell.condition];
  const std::string& method = plan.methods[cell.method];
  const std::unique_ptr<run::Robot> robot = damaged_hexapod(cond, physics);
  const std::unique_ptr<adapt::Adapter> adapter = run::make_adapter(
      plan.methods_are_descriptors ? run::Method::kIte : run::parse_method(method, "--method"),
      repertoire, plan.budget, seed, robot->adaptation_settings());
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
  options.noise = [&noise](double measured) {
    return robots::hexapod::paper_noise(measured, noise);
  };
  options.on_trial = [&](const run::TrialRecord& t, const adapt::Adapter&) {
    if (t.trial.observed > best_obs) {  // the controller the method would keep
      best_obs = t.trial.observed;
      best_true = t.measured;
    }
    r.curve.push_back(best_true);
  };
  const run::TrialFn trial = run::robot_trial(*robot);
  const auto start = std::chrono::steady_clock::now();
  const run::AdaptationRun run = run::run_adaptation(
      *adapter,
      [&](const adapt::Proposal& p) {
        const auto t0 = std::chrono::steady_clock::now();
        qd::Evaluation e = trial(p);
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

struct HexapodExperiment::Impl {
  HexapodExperimentOptions options;
  RankShare share;
  Plan plan;
  fs::path dir;
  std::vector<std::string> map_paths;
  std::vector<adapt::Repertoire> repertoires;
  std::vector<Cell> cells;
  std::vector<CellResult> done_rows;    // found on disk when opened
  std::vector<CellResult> rows;         // alone: everything; under MPI: this rank's new rows
  std::vector<std::size_t> pending;     // this rank's share
  std::size_t num_pending_all{0};

  [[nodiscard]] bool root() const { return share.rank == 0; }
  [[nodiscard]] bool distributed() const { return share.num_ranks > 1; }
};

HexapodExperiment::HexapodExperiment(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HexapodExperiment::HexapodExperiment(HexapodExperiment&&) noexcept = default;
HexapodExperiment& HexapodExperiment::operator=(HexapodExperiment&&) noexcept = default;
HexapodExperiment::~HexapodExperiment() = default;

HexapodExperiment HexapodExperiment::open(const HexapodExperimentOptions& opt,
                                          const RankShare& share, const LogFn& log) {
  ITE_CHECK(share.num_ranks >= 1 && share.rank >= 0 && share.rank < share.num_ranks
                && (share.num_ranks == 1 || share.barrier),
            fmt::format("HexapodExperiment: rank {} of {}, expected 0 <= rank < num_ranks (and a "
                        "barrier with more than one rank)",
                        share.rank, share.num_ranks));
  auto impl = std::make_unique<Impl>();
  Impl& x = *impl;
  x.options = opt;
  x.share = share;
  x.plan = make_plan(opt.name, opt.scale);
  (void)sim::parse_physics(opt.physics, "--physics");  // before anything is written
  Plan& plan = x.plan;
  if (opt.replicates > 0) {
    plan.replicates = opt.replicates;
  }
  if (opt.trials > 0) {
    plan.budget = opt.trials;  // "after 150 trials" then means after the whole, smaller budget
  }
  select_conditions(plan, opt.only);
  select_methods(plan, opt.methods);
  std::vector<io::MapFile> maps;
  for (const fs::path& p : opt.maps) {
    maps.push_back(io::read_map(p));
    x.map_paths.push_back(p.string());
    if (maps.back().info.robot != "hexapod" || maps.back().elites.empty()) {
      throw ConfigError(fmt::format("--map {}: expected a non-empty hexapod map", p.string()));
    }
  }
  x.dir = opt.dir;
  fs::create_directories(x.dir);
  if (plan.methods_are_descriptors) {
    // one map per descriptor, built (or resumed) in DIR/maps/NAME
    if (opt.map_evaluations > 0) {
      plan.map_evaluations = opt.map_evaluations;
    }
    maps.clear();
    x.map_paths.clear();
    for (const std::string& d : plan.methods) {
      if (x.root()) {
        build_descriptor_map(d, x.dir / "maps" / descriptor_folder(d), plan.map_evaluations,
                             opt.seed, opt.physics, opt.threads, log);
      }
    }
    if (x.distributed()) {
      share.barrier();  // the other ranks read the maps rank 0 built
    }
    for (const std::string& d : plan.methods) {
      const fs::path md = x.dir / "maps" / descriptor_folder(d);
      maps.push_back(io::read_map(md));
      x.map_paths.push_back(md.string());
    }
  }
  ITE_CHECK(!maps.empty(), "HexapodExperiment: no map to adapt with");
  for (std::size_t i = 0; i < maps.size(); ++i) {
    x.repertoires.push_back(adapt::Repertoire::from_elites(maps[i].elites));
    if (maps[i].info.physics != opt.physics && x.root() && log) {
      log(fmt::format("warning: reality gap: the map {} was made with {} physics, the damaged "
                      "robot is simulated with {} (docs/mujoco.md)",
                      x.map_paths[i], maps[i].info.physics, opt.physics));
    }
  }
  check_or_write_settings(x.dir, settings_json(opt, plan, x.repertoires), x.root());

  // the work, and what a previous run already did
  x.cells = plan_cells(plan, maps.size());
  x.done_rows = rows_done(x.dir);
  std::set<std::string> done;
  for (const CellResult& r : x.done_rows) {
    done.insert(cell_key(r));
  }
  for (std::size_t i = 0; i < x.cells.size(); ++i) {
    const Cell& c = x.cells[i];
    if (done.count(cell_key(plan.conditions[c.condition].name, plan.methods[c.method],
                            c.map_index, c.replicate))
        == 0) {
      ++x.num_pending_all;
      if (static_cast<int>(i % static_cast<std::size_t>(share.num_ranks)) == share.rank) {
        x.pending.push_back(i);
      }
    }
  }
  if (!x.distributed()) {
    x.rows = x.done_rows;
  }
  return HexapodExperiment(std::move(impl));
}

const Plan& HexapodExperiment::plan() const { return impl_->plan; }
const HexapodExperimentOptions& HexapodExperiment::options() const { return impl_->options; }
const std::vector<std::string>& HexapodExperiment::map_paths() const { return impl_->map_paths; }
std::size_t HexapodExperiment::num_cells() const { return impl_->cells.size(); }
std::size_t HexapodExperiment::num_pending_all() const { return impl_->num_pending_all; }
std::size_t HexapodExperiment::num_pending() const { return impl_->pending.size(); }

void HexapodExperiment::run(const CellFn& on_cell, const std::atomic<bool>* stop) {
  Impl& x = *impl_;
  const Plan& plan = x.plan;
  const std::string& physics = x.options.physics;
  // the reference gait under each condition (deterministic, once)
  std::vector<double> reference(plan.conditions.size(), 0.0);
  parallel_for_each_index(
      plan.conditions.size(), x.options.threads, [] { return std::make_unique<int>(0); },
      [&](int&, std::size_t c) {
        reference[c] = reference_performance(plan.conditions[c], physics);
      });
  const fs::path my_raw = x.distributed() ? rank_file(x.dir, x.share.rank) : x.dir / "raw.csv";
  std::mutex mutex;
  std::size_t finished = 0;
  std::vector<bool> ran(x.pending.size(), false);
  parallel_for_each_index(
      x.pending.size(), x.options.threads, [] { return std::make_unique<int>(0); },
      [&](int&, std::size_t i) {
        if (stop != nullptr && stop->load()) {
          return;
        }
        const std::size_t index = x.pending[i];
        const Cell& c = x.cells[index];
        // a stream per cell of the full plan: the same adaptation whatever ran before
        CellResult r = run_cell(plan, c, x.repertoires[c.map_index],
                                cell_seed(x.options.seed, index), reference[c.condition],
                                physics);
        const std::lock_guard<std::mutex> lock(mutex);
        x.rows.push_back(std::move(r));
        ran[i] = true;
        // after every adaptation: an interrupted run loses nothing finished
        write_raw(my_raw, plan, x.cells, x.rows);
        ++finished;
        if (on_cell) {
          on_cell(x.rows.back(), finished, x.pending.size());
        }
      });
  std::vector<std::size_t> left;
  for (std::size_t i = 0; i < x.pending.size(); ++i) {
    if (!ran[i]) {
      left.push_back(x.pending[i]);
    }
  }
  x.num_pending_all -= x.pending.size() - left.size();
  x.pending = std::move(left);
}

std::optional<HexapodSummary> HexapodExperiment::finish() {
  Impl& x = *impl_;
  if (x.distributed()) {
    // rank 0 merges every rank's rows into raw.csv; the others are done
    x.share.barrier();
    if (!x.root()) {
      return std::nullopt;
    }
    x.rows = x.done_rows;
    std::set<std::string> seen;
    for (const CellResult& r : x.rows) {
      seen.insert(cell_key(r));
    }
    for (int rank = 0; rank < x.share.num_ranks; ++rank) {
      if (!fs::exists(rank_file(x.dir, rank))) {
        continue;
      }
      for (CellResult& r : read_raw(rank_file(x.dir, rank))) {
        if (seen.insert(cell_key(r)).second) {
          x.rows.push_back(std::move(r));
        }
      }
    }
  }
  if (x.rows.empty()) {
    throw ConfigError("ite experiment: nothing to run");
  }
  write_raw(x.dir / "raw.csv", x.plan, x.cells, x.rows);
  for (const auto& entry : fs::directory_iterator(x.dir)) {  // merged into raw.csv
    if (is_rank_file(entry.path())) {
      fs::remove(entry.path());
    }
  }
  HexapodSummary summary = summarise(x.plan, x.rows, x.map_paths);
  write_file_atomically(x.dir / "summary.csv", summary.csv);
  write_file_atomically(x.dir / "summary.json", summary.json.dump(2) + "\n");
  return summary;
}

}  // namespace ite::experiments
