// `ite experiment arm` (Extended Data Fig. 7: IT&E against plain BO on the 14 arm damages), with
// the experiments' common flags (--scale small|paper, --out DIR, --threads T, --json); resumable:
// every finished (condition, replicate) cell is saved in DIR/cells/ as it finishes and skipped on
// restart. Outputs in DIR: raw.csv, summary.csv (per condition), summary.json and figures.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/cli_checks.hpp"
#include "apps/ite/python_figures.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/core/version.hpp"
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

double median(std::vector<double> v) {
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// one method's result in one cell, as in raw.csv
struct CellRow {
  std::string method;
  arm::Point target;
  int trials_to_success{0};  // 0: not within 5 cm after all trials
  double final_distance_m{0.0};
};

constexpr const char* kRawHeader =
    "condition_index,condition,replicate,method,target_x_m,target_y_m,success,"
    "trials_to_success,distance_after_trials_m,trials\n";

std::string row_text(
    int condition, const std::string& name, int replicate, const CellRow& row, int trials) {
  return fmt::format("{},\"{}\",{},{},{},{},{},{},{},{}\n", condition, name, replicate, row.method,
                     row.target.x_m, row.target.y_m, row.trials_to_success > 0 ? 1 : 0,
                     row.trials_to_success, row.final_distance_m, trials);
}

// the rows of a finished cell file, or nothing when it is missing or incomplete
std::optional<std::vector<std::string>> read_cell(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    return std::nullopt;
  }
  std::vector<std::string> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (!line.empty()) {
      rows.push_back(line + "\n");
    }
  }
  if (rows.size() != 2) {
    return std::nullopt;
  }
  return rows;
}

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
  const std::filesystem::path dir = opt.out.empty() ? "experiments/arm" : opt.out;
  const std::string map_path = arm_opt.map.empty() ? default_arm_map() : arm_opt.map;
  const io::MapFile map = read_arm_map(map_path);
  const std::uint64_t fingerprint = adapt::Repertoire::from_elites(map.elites).fingerprint();
  const std::vector<arm::DamageCondition> conditions = arm::paper_damage_set();

  // the settings a resumed run must share (the replicate count may grow)
  nlohmann::ordered_json manifest;
  manifest["experiment"] = "arm";
  manifest["trials"] = arm_opt.trials;
  manifest["seed"] = opt.seed;
  manifest["map_fingerprint"] = fmt::format("{:016x}", fingerprint);
  const std::filesystem::path manifest_path = dir / "experiment.json";
  if (std::filesystem::exists(manifest_path)) {
    std::ifstream in(manifest_path);
    nlohmann::ordered_json old;
    try {
      old = nlohmann::ordered_json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw IoError(fmt::format("{}: not JSON", manifest_path.string()));
    }
    for (const char* key : {"experiment", "trials", "seed", "map_fingerprint"}) {
      if (!old.contains(key) || old[key] != manifest[key]) {
        throw ConfigError(
            fmt::format("--out {}: holds an experiment with {} = {}, this run has "
                        "{}; choose another directory (or the same settings to "
                        "resume)",
                        dir.string(), key, old.contains(key) ? old[key].dump() : "(missing)",
                        manifest[key].dump()));
      }
    }
  } else {
    std::filesystem::create_directories(dir / "cells");
    write_file_atomically(manifest_path, manifest.dump(2) + "\n");
  }
  std::filesystem::create_directories(dir / "cells");

  struct Cell {
    int condition{0};
    int replicate{0};
    std::filesystem::path path;
  };

  std::vector<Cell> all;
  std::vector<std::size_t> pending;
  for (int c = 0; c < static_cast<int>(conditions.size()); ++c) {
    for (int r = 0; r < replicates; ++r) {
      Cell cell{c, r, dir / "cells" / fmt::format("c{:02d}_r{:04d}.csv", c, r)};
      if (!read_cell(cell.path)) {
        pending.push_back(all.size());
      }
      all.push_back(std::move(cell));
    }
  }
  const int num_threads = resolve_num_threads(opt.threads);
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite experiment arm: {} conditions x {} replicates, IT&E (map {}, {} "
               "entries) vs BO in the joint space, {} trials, {} threads; {} of {} cells to run "
               "({} done), writing {}\n",
               conditions.size(), replicates, map_path, map.elites.size(), arm_opt.trials,
               num_threads, pending.size(), all.size(), all.size() - pending.size(), dir.string());
  }
  const bool tty = isatty(fileno(stderr)) != 0;
  std::atomic<std::size_t> num_done{0};
  std::mutex print_mutex;
  parallel_for_each_index(
      pending.size(), num_threads, [] { return std::make_unique<int>(0); },
      [&](int& /*state*/, std::size_t k) {
        const Cell& cell = all[pending[k]];
        const arm::DamageCondition& condition =
            conditions[static_cast<std::size_t>(cell.condition)];
        // one seed per (condition, replicate): results do not depend on the thread count
        const std::uint64_t cell_seed =
            Rng::splitmix64(Rng::splitmix64(opt.seed)
                            ^ (static_cast<std::uint64_t>(cell.condition) << 32U
                               | static_cast<std::uint64_t>(cell.replicate)));
        const arm::Point target = arm::experiment_target(condition.damage, cell_seed);
        const adapt::Repertoire repertoire = arm::target_repertoire(map.elites, target);
        std::string text = kRawHeader;
        for (const arm::Method method : {arm::Method::kIte, arm::Method::kBo}) {
          const arm::RunResult r = arm::run_adaptation(method, &repertoire, condition.damage,
                                                       target, cell_seed, arm_opt.trials);
          text += row_text(cell.condition, condition.name, cell.replicate,
                           CellRow{.method = arm::method_name(method),
                                   .target = target,
                                   .trials_to_success = r.trials_to_success,
                                   .final_distance_m = r.best_distance_m.back()},
                           arm_opt.trials);
        }
        write_file_atomically(cell.path, text);
        const std::size_t done = ++num_done;
        // a live counter on a terminal, else a line every 10 %
        const std::size_t step = std::max<std::size_t>(1, pending.size() / 10);
        if (!opt.quiet && (tty || done % step == 0 || done == pending.size())) {
          const std::lock_guard<std::mutex> lock(print_mutex);
          fmt::print(stderr, "{}  {}/{} cells{}", tty ? "\r" : "", done, pending.size(),
                     tty ? "" : "\n");
          std::fflush(stderr);
        }
      });
  if (!opt.quiet && !pending.empty() && tty) {
    fmt::print(stderr, "\n");
  }

  // gather: raw.csv, summary.csv, summary.json
  std::string raw = kRawHeader;

  struct Stats {
    std::vector<double> trials;    // failures count as trials + 1
    std::vector<double> distance;  // after all trials
    int successes{0};
  };

  std::vector<std::array<Stats, 2>> per_condition(conditions.size());
  std::array<Stats, 2> overall;
  for (const Cell& cell : all) {
    const std::optional<std::vector<std::string>> rows = read_cell(cell.path);
    if (!rows) {
      throw IoError(fmt::format("{}: missing or incomplete cell file", cell.path.string()));
    }
    for (const std::string& row : *rows) {
      raw += row;
      // condition_index,"name",replicate,method,tx,ty,success,trials_to_success,distance,trials
      const std::size_t close = row.find('"', row.find('"') + 1);
      std::vector<std::string> f;
      std::stringstream tail(row.substr(close + 2));
      std::string field;
      while (std::getline(tail, field, ',')) {
        f.push_back(field);
      }
      if (f.size() != 8) {
        throw IoError(fmt::format("{}: malformed row '{}'", cell.path.string(), row));
      }
      const int m = f[1] == "ite" ? 0 : 1;
      const bool success = f[4] == "1";
      const double trials = success ? std::stod(f[5]) : arm_opt.trials + 1.0;
      const double distance = std::stod(f[6]);
      for (Stats* s : {&per_condition[static_cast<std::size_t>(cell.condition)][m], &overall[m]}) {
        s->trials.push_back(trials);
        s->distance.push_back(distance);
        s->successes += static_cast<int>(success);
      }
    }
  }
  write_file_atomically(dir / "raw.csv", raw);
  std::string summary =
      "condition_index,condition,replicates,ite_success_rate,bo_success_rate,ite_median_trials,"
      "bo_median_trials,ite_median_distance_m,bo_median_distance_m\n";
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    const auto& s = per_condition[c];
    summary += fmt::format("{},\"{}\",{},{},{},{},{},{},{}\n", c, conditions[c].name, replicates,
                           s[0].successes / static_cast<double>(replicates),
                           s[1].successes / static_cast<double>(replicates), median(s[0].trials),
                           median(s[1].trials), median(s[0].distance), median(s[1].distance));
  }
  write_file_atomically(dir / "summary.csv", summary);
  const double n = static_cast<double>(all.size());
  nlohmann::ordered_json j;
  j["conditions"] = conditions.size();
  j["replicates"] = replicates;
  j["ite_success_rate"] = overall[0].successes / n;
  j["bo_success_rate"] = overall[1].successes / n;
  j["ite_median_trials"] = median(overall[0].trials);
  j["bo_median_trials"] = median(overall[1].trials);
  j["ite_median_distance_m"] = median(overall[0].distance);
  j["bo_median_distance_m"] = median(overall[1].distance);
  j["trials"] = arm_opt.trials;
  j["seed"] = opt.seed;
  j["map"] = map_path;
  j["out"] = dir.string();
  j["code_version"] = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  write_file_atomically(dir / "summary.json", j.dump(2) + "\n");
  if (!opt.no_figures) {
    run_figure_script("arm_experiment.py",
                      {(dir / "raw.csv").string(), (dir / "arm_experiment").string()});
  }
  if (!opt.quiet) {
    fmt::print(stderr,
               "ite experiment arm: IT&E reached the target (5 cm) in {:.0f}% of {} runs "
               "(median {} trials), BO in {:.0f}% (median {} trials); median distance after {} "
               "trials {:.3f} m vs {:.3f} m; results in {}{}\n",
               100.0 * overall[0].successes / n, all.size(), median(overall[0].trials),
               100.0 * overall[1].successes / n, median(overall[1].trials), arm_opt.trials,
               median(overall[0].distance), median(overall[1].distance), dir.string(),
               opt.no_figures ? "" : " (figures arm_experiment.png, .svg)");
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
