// `ite experiment arm` (Extended Data Fig. 7: IT&E against plain BO on the 14 arm damages), with
// the experiments' common flags (--scale small|paper, --out DIR, --threads T, --json); resumable:
// every finished (condition, replicate) cell is saved in DIR/cells/ as it finishes and skipped on
// restart. Outputs in DIR: raw.csv, summary.csv (per condition), summary.json and figures.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/cli_checks.hpp"
#include "apps/ite/python_figures.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/experiments/arm_experiment.hpp"
#include "ite/robots/arm/adaptation.hpp"

namespace ite::app {

namespace {

namespace arm = ite::robots::arm;

/// the flags every experiment shares
struct ExperimentOptions {
  std::string scale{"paper"};
  std::string out;
  int threads{0};
  bool json{false};
  bool quiet{false};
  bool no_figures{false};
  std::uint64_t seed{1};
};

/// `ite experiment arm` flags
struct ArmExperimentOptions {
  int replicates{0};  ///< 0: by --scale (small 3, paper 15)
  int trials{arm::kDefaultMaxTrials};
  std::string map;
};

void run_arm_experiment(const ExperimentOptions& opt, const ArmExperimentOptions& arm_opt) {
  if (opt.scale != "small" && opt.scale != "paper") {
    throw ConfigError(
        fmt::format("--scale '{}': expected small (3 replicates) or paper (15)", opt.scale));
  }
  const int replicates =
      arm_opt.replicates > 0 ? arm_opt.replicates : (opt.scale == "paper" ? 15 : 3);
  if (arm_opt.replicates < 0 || replicates > 10000) {
    throw ConfigError(fmt::format("--replicates {}: expected 1..10000", arm_opt.replicates));
  }
  if (arm_opt.trials < 1 || arm_opt.trials > 10000) {
    throw ConfigError(fmt::format("--trials {}: expected 1..10000", arm_opt.trials));
  }
  experiments::ArmExperiment experiment = experiments::ArmExperiment::open(
      {.dir = opt.out.empty() ? "experiments/arm" : opt.out,
       .map = arm_opt.map.empty() ? default_arm_map() : arm_opt.map,
       .replicates = replicates,
       .trials = arm_opt.trials,
       .seed = opt.seed});
  const std::string dir = experiment.options().dir.string();
  const std::size_t num_pending = experiment.num_pending();
  const std::size_t num_cells = experiment.num_cells();
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite experiment arm: {} conditions x {} replicates, IT&E (map {}, {} "
               "entries) vs BO in the joint space, {} trials, {} threads; {} of {} cells to run "
               "({} done), writing {}\n",
               experiment.conditions().size(), replicates, experiment.options().map.string(),
               experiment.map().elites.size(), arm_opt.trials, resolve_num_threads(opt.threads),
               num_pending, num_cells, num_cells - num_pending, dir);
  }
  // a live counter on a terminal, else a line every 10 %
  const bool tty = isatty(fileno(stderr)) != 0;
  experiment.run(opt.threads, [&](std::size_t done, std::size_t total) {
    const std::size_t step = std::max<std::size_t>(1, total / 10);
    if (!opt.quiet && (tty || done % step == 0 || done == total)) {
      fmt::print(stderr, "{}  {}/{} cells{}", tty ? "\r" : "", done, total, tty ? "" : "\n");
      std::fflush(stderr);
    }
  });
  if (!opt.quiet && num_pending > 0 && tty) {
    fmt::print(stderr, "\n");
  }
  const experiments::ArmSummary summary = experiment.summarise();
  const nlohmann::ordered_json& j = summary.json;
  const double n = static_cast<double>(summary.num_runs);
  if (!opt.no_figures) {
    run_figure_script("arm_experiment.py", {dir + "/raw.csv", dir + "/arm_experiment"});
  }
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite experiment arm: IT&E reached the target (5 cm) in {:.0f}% of {} runs "
               "(median {} trials), BO in {:.0f}% (median {} trials); median distance after {} "
               "trials {:.3f} m vs {:.3f} m; results in {}{}\n",
               100.0 * summary.ite_successes / n, summary.num_runs,
               j["ite_median_trials"].get<double>(), 100.0 * summary.bo_successes / n,
               j["bo_median_trials"].get<double>(), arm_opt.trials,
               j["ite_median_distance_m"].get<double>(), j["bo_median_distance_m"].get<double>(),
               dir, opt.no_figures ? "" : " (figures arm_experiment.png, .svg)");
  }
  if (opt.json) {
    fmt::print("{}\n", j.dump());
  }
}

// the common flags of every experiment
void add_common_flags(CLI::App* cmd, ExperimentOptions& opt) {
  cmd->add_option("--scale", opt.scale, "small (quick) or paper (the paper's replicates)");
  cmd->add_option("--out", opt.out,
                  "output folder (default experiments/arm; resumable: finished cells are kept)");
  cmd->add_option("--threads", opt.threads, "worker threads (default: all cores)")
      ->check(threads_validator());
  cmd->add_option("--seed", opt.seed, "the experiment's seed (each cell derives its own)")
      ->check(unsigned_flag(0, kMaxStoredInteger));
  cmd->add_flag("--json", opt.json, "end with the summary as one JSON object on stdout");
  cmd->add_flag("--quiet", opt.quiet, "no progress on stderr");
  cmd->add_flag("--no-figures", opt.no_figures, "write the CSV and JSON files only");
}

}  // namespace

void add_arm_experiment(CLI::App& experiment) {
  auto opt = std::make_shared<ExperimentOptions>();
  auto arm_opt = std::make_shared<ArmExperimentOptions>();
  CLI::App* arm_cmd = experiment.add_subcommand(
      "arm", "The arm (Extended Data Fig. 7): IT&E vs plain BO on the 14 damage conditions");
  add_common_flags(arm_cmd, *opt);
  arm_cmd->add_option("--replicates", arm_opt->replicates,
                      "replicates per condition (default: 15 at --scale paper, the default, "
                      "3 at small)")
      ->check(unsigned_flag(1, 100000));
  arm_cmd->add_option("--trials", arm_opt->trials, "trials per run (default 30)")
      ->check(unsigned_flag(1, 2000));
  arm_cmd->add_option("--map", arm_opt->map, "the arm map (default: the shipped data/maps/arm)");
  arm_cmd->callback([opt, arm_opt] { run_arm_experiment(*opt, *arm_opt); });
}

}  // namespace ite::app
