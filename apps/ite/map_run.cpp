#include "apps/ite/map_run.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <vector>

#include <fmt/core.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"

namespace ite::app {

namespace {

std::atomic<bool> g_stop_requested{false};

extern "C" void on_stop_signal(int /*signal*/) {
  g_stop_requested.store(true);
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) {
    return "?";
  }
  const auto total = static_cast<long>(s);
  if (total >= 3600) {
    return fmt::format("{}h{:02d}m", total / 3600, static_cast<int>((total % 3600) / 60));
  }
  if (total >= 60) {
    return fmt::format("{}m{:02d}s", total / 60, static_cast<int>(total % 60));
  }
  return fmt::format("{}s", total);
}

/// the batch evaluator of one rank's share (genomes[indices[k]] into out[k])
Distributed::LocalEvaluate share_of(const run::BatchEvaluate& evaluate) {
  return [evaluate](const std::vector<std::vector<double>>& genomes,
                    std::span<const std::size_t> indices, std::vector<qd::Evaluation>& out) {
    if (indices.size() == genomes.size()) {  // all of them, in order
      evaluate(genomes, out);
      return;
    }
    std::vector<std::vector<double>> mine;
    mine.reserve(indices.size());
    for (const std::size_t i : indices) {
      mine.push_back(genomes[i]);
    }
    evaluate(mine, out);
  };
}

/// the live progress line: at most once a second, and after the last generation
run::MapProgressFn progress_line(const run::MapSettings& settings) {
  const bool tty = isatty(fileno(stderr)) != 0;
  auto last_print = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  const int decimals = settings.fitness_decimals;
  return [tty, last_print, decimals](const run::MapProgress& p) mutable {
    const bool last = p.evaluations >= p.budget;
    const auto now = std::chrono::steady_clock::now();
    if (!(now - last_print > std::chrono::seconds(1) || last)) {
      return;
    }
    last_print = now;
    fmt::print(stderr,
               "{}{:>10}/{} evals ({:5.1f}%) | {:6.1f} evals/s | ETA {:>7} | coverage {:5.1f}% "
               "| best {:.{}f} | mean {:.{}f} | QD {:.0f}{}",
               tty ? "\r" : "", p.evaluations, p.budget,
               100.0 * static_cast<double>(p.evaluations) / static_cast<double>(p.budget),
               p.evals_per_s, format_duration(p.eta_s), 100.0 * p.stats.coverage,
               p.stats.best_fitness, decimals, p.stats.mean_fitness, decimals, p.stats.qd_score,
               tty && !last ? "" : "\n");
    std::fflush(stderr);
  };
}

void require_budget(const run::MapSettings& settings) {
  if (settings.evaluations == 0) {
    throw ConfigError("ite map: give the budget with --evals N (or map.evaluations in --config)");
  }
}

}  // namespace

std::atomic<bool>& map_stop_flag() {
  return g_stop_requested;
}

void install_map_stop_handlers() {
  std::signal(SIGINT, &on_stop_signal);
  std::signal(SIGTERM, &on_stop_signal);
}

std::string run_dir_robot(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "config.toml";
  if (!std::filesystem::is_regular_file(path)) {
    return {};
  }
  try {
    const toml::table root = toml::parse_file(path.string());
    // a run from before the key: the default robot (RobotSpec's)
    return root["map"]["robot"].value_or(run::RobotSpec{}.name);
  } catch (const toml::parse_error&) {
    return {};  // the robot's own loader reports where the file is broken
  }
}

void execute_map_run(const run::Robot& robot, const MapCliRun& cli, Distributed& dist) {
  std::atomic<bool>& stop = map_stop_flag();
  if (!cli.resume) {
    require_budget(robot.map_settings());  // before the new run writes its folder
  }
  const run::BatchEvaluate local = run::thread_pool_evaluate(robot, cli.threads, &stop);
  const Distributed::LocalEvaluate share = share_of(local);
  if (!dist.is_root()) {
    dist.serve(share, stop);
    return;
  }
  run::MapRun map = cli.resume ? run::MapRun::resume(cli.dir, robot)
                               : run::MapRun::create(cli.dir, robot, cli.threads);
  const run::MapSettings& s = map.settings();
  require_budget(s);
  if (!cli.quiet) {
    fmt::print(stderr,
               "ite map: {}, {} threads, {} rank(s), seed {}, budget {} evaluations{}, writing "
               "{}\n",
               robot.description(), resolve_num_threads(cli.threads), dist.size(),
               s.map_elites.seed, s.evaluations,
               map.resumed() ? fmt::format(", resumed at {}", map.evaluations()) : "",
               cli.dir.string());
  }
  const std::size_t descriptor_dim = s.descriptor_dim;
  const run::BatchEvaluate spread = [&](const std::vector<std::vector<double>>& genomes,
                                        std::vector<qd::Evaluation>& out) {
    if (!dist.evaluate(genomes, descriptor_dim, out, share, stop)) {
      stop.store(true);  // another rank was stopped: checkpoint and end here too
    }
  };
  const bool done =
      map.run(s.evaluations, spread, cli.quiet ? run::MapProgressFn{} : progress_line(s), &stop);
  dist.stop();
  if (!done) {
    if (!cli.quiet) {
      fmt::print(stderr,
                 "\nite map: interrupted; checkpoint at {} evaluations in {}; continue "
                 "with: ite map --resume {}\n",
                 map.evaluations(), cli.dir.string(), cli.dir.string());
    }
    throw Interrupted();
  }
  if (!cli.quiet) {
    const qd::Archive& archive = map.map_elites().archive();
    const qd::ArchiveStats a = archive.stats();
    fmt::print(stderr,
               "ite map: done: {} evaluations, {} elites ({:.1f}% of {} cells), best {:.{}f} {}, "
               "median {:.{}f} {}; map in {}\n",
               map.evaluations(), a.num_elites, 100.0 * a.coverage, archive.num_cells(),
               a.best_fitness, s.fitness_decimals, s.fitness_unit, a.median_fitness,
               s.fitness_decimals, s.fitness_unit, cli.dir.string());
  }
}

}  // namespace ite::app
