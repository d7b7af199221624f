#include "apps/ite/map_run.hpp"

#include <sys/resource.h>
#include <sys/time.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <vector>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"

namespace ite::app {

namespace {

std::atomic<bool> g_stop_requested{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop_requested.store(true); }

const char* kStatsHeader =
    "generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,qd_score,"
    "elapsed_s,cpu_s\n";

std::string stats_row(const qd::GenerationStats& g, double elapsed_s, double cpu_s) {
  return fmt::format("{},{},{},{},{},{},{},{:.6f},{:.6f},{:.6f},{:.4f},{:.3f},{:.3f}\n",
                     g.generation, g.num_evaluations, g.batch_size, g.num_invalid, g.num_new,
                     g.num_improved, g.archive.num_elites, g.archive.coverage,
                     g.archive.best_fitness, g.archive.mean_fitness, g.archive.qd_score,
                     elapsed_s, cpu_s);
}

/// CPU time (user + system, all threads) of this process so far, s
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

/// The stats rows of a run directory up to (and including) `generations`, with the wall and CPU
/// time of the last one. Runs written before the cpu_s column get an empty cpu_s (and count CPU
/// time from 0 on resume).
std::vector<std::string> read_stats_rows(const std::filesystem::path& path,
                                         std::uint64_t generations, double& elapsed_s,
                                         double& cpu_s) {
  std::vector<std::string> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // the header
  const bool has_cpu = line.size() >= 6 && line.substr(line.size() - 6) == ",cpu_s";
  while (rows.size() < generations && std::getline(in, line) && !line.empty()) {
    const auto last = line.rfind(',');
    const auto before = has_cpu && last != std::string::npos ? line.rfind(',', last - 1) : last;
    try {
      if (has_cpu) {
        elapsed_s = std::stod(line.substr(before + 1, last - before - 1));
        cpu_s = std::stod(line.substr(last + 1));
      } else {
        elapsed_s = std::stod(line.substr(last + 1));
      }
    } catch (const std::exception&) {
      throw IoError(fmt::format("{}: row {}: '{}' does not end with {}", path.string(),
                                rows.size() + 2, line, has_cpu ? "elapsed_s,cpu_s" : "elapsed_s"));
    }
    rows.push_back(has_cpu ? line + "\n" : line + ",\n");
  }
  return rows;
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
    return root["map"]["robot"].value_or(std::string("hexapod"));
  } catch (const toml::parse_error&) {
    return {};  // the robot's own loader reports where the file is broken
  }
}

void require_checkpoint(const io::MapFile& map, const std::filesystem::path& dir) {
  if (!map.rng_state) {
    throw IoError(fmt::format("{}: the map has no checkpoint state (not written by ite map?)",
                              dir.string()));
  }
}

void require_first_checkpoint(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir / "config.toml", ec)
      && !std::filesystem::exists(dir / "map.toml", ec)) {
    throw IoError(fmt::format("{}: the run was stopped before its first checkpoint (a "
                              "config.toml but no map.toml): there is nothing to resume; start "
                              "it again with the command that started it (ite map ... --out {}; "
                              "its settings are in {})",
                              dir.string(), dir.string(), (dir / "config.toml").string()));
  }
}

io::MapFile read_checkpoint(const std::filesystem::path& dir) {
  require_first_checkpoint(dir);
  io::MapFile map = io::read_map(dir);
  require_checkpoint(map, dir);
  return map;
}

void require_new_run_dir(const std::filesystem::path& dir) {
  if (std::filesystem::exists(dir / "map.toml")) {
    throw ConfigError(fmt::format("--out {}: already holds a map; continue it with --resume {} "
                                  "or choose another directory",
                                  dir.string(), dir.string()));
  }
}

FileLock lock_run_dir(const std::filesystem::path& dir, const Distributed& dist) {
  std::error_code ec;
  if (!dist.is_root() || !std::filesystem::is_directory(dir, ec)) {
    return {};
  }
  FileLock lock = FileLock::acquire(dir / ".ite.lock", "the run folder " + dir.string());
  // only the files a run writes, only of processes that are gone
  (void)remove_stale_temporaries(dir, [](std::string_view name) {
    return name == "map.toml" || name == "stats.csv" || name == "config.toml"
           || (name.starts_with("map.") && name.ends_with(".bin"));
  });
  return lock;
}

void require_no_map(const std::filesystem::path& dir, const std::string& command) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == "map.toml" || (name.starts_with("map.") && name.ends_with(".bin"))) {
      throw ConfigError(fmt::format("ite map {} --out {}: the folder already holds a map ({}), "
                                    "which would be replaced; choose a new folder",
                                    command, dir.string(), name));
    }
  }
}

void drive_map(MapRunSetup setup, Distributed& dist, const Distributed::LocalEvaluate& evaluate,
               const std::atomic<bool>& stop) {
  if (!dist.is_root()) {
    dist.serve(evaluate, stop);
    return;
  }
  const std::filesystem::path& dir = setup.dir;
  if (!setup.lock.held()) {
    // a new run: lock the folder, then check again that no other run started in it meanwhile
    std::filesystem::create_directories(dir);
    setup.lock = lock_run_dir(dir, dist);
    if (!setup.checkpoint) {
      require_new_run_dir(dir);
    }
  }
  const qd::CellSpace cells = setup.checkpoint ? setup.checkpoint->cells : setup.make_cells();
  qd::MapElites me(setup.map_elites, cells, std::move(setup.emitter));
  // CPU time of this process (all its threads; with MPI, rank 0's only), from here as elapsed_s
  const double cpu_start = process_cpu_s();
  std::vector<std::string> rows;
  double elapsed_offset = 0.0;
  double cpu_offset = 0.0;
  if (setup.checkpoint) {
    qd::MapElitesState state;
    state.elites = setup.checkpoint->elites;
    state.rng_state = *setup.checkpoint->rng_state;
    state.num_evaluations = setup.checkpoint->info.num_evaluations;
    state.num_generations = setup.checkpoint->info.num_generations;
    state.emitter_state = setup.checkpoint->emitter_state.value_or("");
    me.restore_state(state);
    rows = read_stats_rows(dir / "stats.csv", state.num_generations, elapsed_offset, cpu_offset);
  } else {
    std::filesystem::create_directories(dir);
    write_file_atomically(dir / "config.toml", setup.config_toml);
  }

  const auto save = [&](const qd::MapElitesState& state) {
    io::MapInfo info = setup.info;
    info.num_evaluations = state.num_evaluations;
    info.num_generations = state.num_generations;
    qd::Archive archive(cells, setup.map_elites.archive);
    for (const qd::Elite& e : state.elites) {
      archive.restore(e);
    }
    io::MapFile map = io::map_from_archive(archive, info);
    map.genome_dim = setup.genome_dim;
    map.rng_state = state.rng_state;
    if (!state.emitter_state.empty()) {
      map.emitter_state = state.emitter_state;
    }
    std::string csv = kStatsHeader;
    for (const auto& r : rows) {
      csv += r;
    }
    write_file_atomically(dir / "stats.csv", csv);
    io::write_map(dir, map);
  };

  const bool tty = isatty(fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t start_evals = me.num_evaluations();
  auto last_print = t0 - std::chrono::seconds(10);
  if (!setup.quiet) {
    fmt::print(stderr, "ite map: {}, {} rank(s), seed {}, budget {} evaluations{}, writing {}\n",
               setup.banner, dist.size(), setup.map_elites.seed, setup.budget,
               setup.checkpoint ? fmt::format(", resumed at {}", me.num_evaluations()) : "",
               dir.string());
  }
  std::vector<qd::Evaluation> evaluations;
  while (me.num_evaluations() < setup.budget) {
    // the state before this generation: what a checkpoint holds if the batch is interrupted
    const std::string rng_before = me.rng().state();
    const std::string emitter_before = me.emitter().state();
    const qd::Batch batch = me.ask(setup.budget - me.num_evaluations());
    evaluations.assign(batch.size(), qd::Evaluation{});
    const bool complete =
        dist.evaluate(batch.genomes, setup.descriptor_dim, evaluations, evaluate, stop);
    if (!complete || stop.load()) {
      qd::MapElitesState state;
      state.rng_state = rng_before;
      state.emitter_state = emitter_before;
      state.num_evaluations = batch.first_evaluation_index;
      state.num_generations = me.num_generations();
      me.archive().for_each_elite([&](const qd::Elite& e) { state.elites.push_back(e); });
      save(state);
      dist.stop();
      if (!setup.quiet) {
        fmt::print(stderr, "\nite map: interrupted; checkpoint at {} evaluations in {}; continue "
                   "with: ite map --resume {}\n",
                   state.num_evaluations, dir.string(), dir.string());
      }
      throw Interrupted();
    }
    (void)me.tell(batch, evaluations);
    const qd::GenerationStats& g = me.history().back();
    rows.push_back(stats_row(g, elapsed_offset + g.elapsed_s,
                             cpu_offset + process_cpu_s() - cpu_start));
    const bool last = me.num_evaluations() >= setup.budget;
    if (me.num_generations() % static_cast<std::uint64_t>(setup.checkpoint_every) == 0 || last) {
      save(me.state());
    }
    const auto now = std::chrono::steady_clock::now();
    if (!setup.quiet && (now - last_print > std::chrono::seconds(1) || last)) {
      last_print = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double rate = static_cast<double>(me.num_evaluations() - start_evals) / elapsed;
      const double eta = static_cast<double>(setup.budget - me.num_evaluations()) / rate;
      fmt::print(stderr,
                 "{}{:>10}/{} evals ({:5.1f}%) | {:6.1f} evals/s | ETA {:>7} | coverage {:5.1f}% "
                 "| best {:.{}f} | mean {:.{}f} | QD {:.0f}{}",
                 tty ? "\r" : "", me.num_evaluations(), setup.budget,
                 100.0 * static_cast<double>(me.num_evaluations())
                     / static_cast<double>(setup.budget),
                 rate, format_duration(eta), 100.0 * g.archive.coverage, g.archive.best_fitness,
                 setup.fitness_decimals, g.archive.mean_fitness, setup.fitness_decimals,
                 g.archive.qd_score, tty && !last ? "" : "\n");
      std::fflush(stderr);
    }
  }
  dist.stop();
  if (!setup.quiet) {
    const qd::ArchiveStats s = me.archive().stats();
    fmt::print(stderr,
               "ite map: done: {} evaluations, {} elites ({:.1f}% of {} cells), best {:.{}f} {}, "
               "median {:.{}f} {}; map in {}\n",
               me.num_evaluations(), s.num_elites, 100.0 * s.coverage, me.archive().num_cells(),
               s.best_fitness, setup.fitness_decimals, setup.fitness_unit, s.median_fitness,
               setup.fitness_decimals, setup.fitness_unit, dir.string());
  }
}

}  // namespace ite::app
