// `ite experiment damage|knockouts|slopes|descriptors`: the paper's hexapod adaptation
// experiments (Cully et al. 2015: Fig. 3, Extended Data Figs. 2, 3 and 4) on the simulated robot,
// resumable, with raw CSV, a summary, figures and a report that sets each result beside the
// paper's claim. The experiments are ite::experiments::HexapodExperiment; this file parses the
// flags, prints the progress and runs the figure script.
#include "apps/ite/hexapod_experiments.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "apps/ite/python_figures.hpp"
#include "ite/core/error.hpp"
#include "ite/experiments/hexapod_experiment.hpp"

namespace ite::app {

namespace {

namespace fs = std::filesystem;
namespace ex = ite::experiments;

ex::HexapodExperimentOptions experiment_options(const std::string& name,
                                                const HexapodExperimentOptions& opt) {
  ex::HexapodExperimentOptions o;
  o.name = name;
  o.scale = opt.scale;
  o.dir = opt.out.empty() ? fs::path("experiments") / name : fs::path(opt.out);
  for (const std::string& m : opt.maps) {
    o.maps.emplace_back(m);
  }
  if (o.maps.empty()) {
    o.maps.emplace_back(default_map_path());
  }
  o.replicates = opt.replicates;
  o.trials = opt.trials;
  o.only = opt.only;
  o.methods = opt.methods;
  o.seed = opt.seed;
  o.map_evaluations = opt.map_evals;
  o.physics = opt.physics;
  o.threads = opt.threads;
  return o;
}

void print_header(const ex::HexapodExperiment& e, const Distributed& dist) {
  const ex::Plan& plan = e.plan();
  fmt::print(stderr, "ite experiment {} ({} scale): {} conditions x {} methods x {} maps x {} "
             "replicates = {} adaptations of up to {} trials; {} already done in {}{}\n",
             plan.name, e.options().scale, plan.conditions.size(), plan.methods.size(),
             plan.methods_are_descriptors ? 1 : e.map_paths().size(), plan.replicates,
             e.num_cells(), plan.budget, e.num_cells() - e.num_pending_all(),
             e.options().dir.string(),
             dist.size() > 1 ? fmt::format(", on {} MPI ranks", dist.size()) : "");
}

void print_result(const std::string& name, const ex::HexapodExperiment& e,
                  const nlohmann::ordered_json& summary, bool json) {
  if (json) {
    fmt::print("{}\n", summary.dump());
    return;
  }
  fmt::print("ite experiment {}: {} adaptations; results, figures and report in {}/ "
             "(report.md, report.html)\n",
             name, summary["adaptations"].get<std::size_t>(), e.options().dir.string());
  for (const nlohmann::ordered_json& c : summary["claims"]) {
    fmt::print("  [{}] {}: {}\n", c["agrees"].get<bool>() ? "agrees" : "differs",
               c["paper"].get<std::string>(), c["ours"].get<std::string>());
  }
}

void run_experiment(const std::string& name, const HexapodExperimentOptions& opt,
                    Distributed& dist) {
  if (opt.scale != "small" && opt.scale != "paper") {
    throw ConfigError(fmt::format("--scale '{}': expected 'small' or 'paper'", opt.scale));
  }
  (void)resolve_physics(opt.physics);  // --physics checked before anything runs
  const ex::RankShare share{.rank = dist.rank(), .num_ranks = dist.size(),
                            .barrier = [&dist] { dist.barrier(); }};
  ex::LogFn log;
  if (!opt.quiet) {
    log = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  }
  ex::HexapodExperiment e = ex::HexapodExperiment::open(experiment_options(name, opt), share, log);
  if (!opt.quiet && dist.is_root()) {
    print_header(e, dist);
  }
  const auto start = std::chrono::steady_clock::now();
  e.run([&](const ex::CellResult& last, std::size_t finished, std::size_t total) {
    if (opt.quiet) {
      return;
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta =
        elapsed / static_cast<double>(finished) * static_cast<double>(total - finished);
    fmt::print(stderr, "  [{:>4}/{}] {:<14} {:<16} map {} rep {}: {:>3} trials, best "
               "{:.2f} m (reference {:.2f}) | {:.0f} s elapsed, ETA {:.0f} s\n",
               finished, total, last.condition, last.method, last.map_index, last.replicate,
               last.trials, last.best_measured, last.reference, elapsed, eta);
  });
  const std::optional<ex::HexapodSummary> summary = e.finish();
  if (!summary) {
    // the other ranks wait for the end of the job
    const std::atomic<bool> never{false};
    dist.serve([](const auto&, auto, auto&) {}, never);
    return;
  }
  run_figure_script("experiment.py", {"--dir", e.options().dir.string()});
  print_result(name, e, summary->json, opt.json);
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
