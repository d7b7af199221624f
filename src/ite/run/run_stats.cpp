#include "ite/run/run_stats.hpp"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <utility>

#include "ite/core/error.hpp"
#include "ite/io/csv.hpp"

namespace ite::run {

namespace fs = std::filesystem;

namespace {

std::optional<toml::table> parse_run_toml(const fs::path& path) {
  if (!fs::is_regular_file(path)) {
    return std::nullopt;
  }
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}: {}", path.string(), e.source().begin.line,
                                  e.description()));
  }
}

/// Reads the rows of RUN/stats.csv (the columns by name) into `run`.
void read_stats(const fs::path& stats, MapRunStats& run) {
  const io::CsvTable csv = io::CsvTable::read_file(
      stats, "the stats.csv of `ite map` (generation,evaluations,...,coverage,best,mean,qd_score,"
             "elapsed_s[,cpu_s])");
  const std::size_t c_gen = csv.column("generation");
  const std::size_t c_ev = csv.column("evaluations");
  const std::size_t c_el = csv.column("elites");
  const std::size_t c_cov = csv.column("coverage");
  const std::size_t c_best = csv.column("best");
  const std::size_t c_mean = csv.column("mean");
  const std::size_t c_qd = csv.column("qd_score");
  const std::size_t c_wall = csv.column("elapsed_s");
  const std::optional<std::size_t> c_cpu = csv.find("cpu_s");
  bool cpu_complete = c_cpu.has_value();
  std::vector<double> cpu;
  for (const io::CsvRecord& f : csv.records()) {
    run.generations.push_back(f.integer(c_gen));
    run.evaluations.push_back(f.integer(c_ev));
    run.elites.push_back(f.integer(c_el));
    run.coverage.push_back(f.number(c_cov));
    run.best.push_back(f.number(c_best));
    run.mean.push_back(f.number(c_mean));
    run.qd_score.push_back(f.number(c_qd));
    run.elapsed_s.push_back(f.number(c_wall));
    if (c_cpu && f.field(*c_cpu).empty()) {
      cpu_complete = false;  // rows from before the column: CPU time counts from the resume
    } else if (c_cpu) {
      cpu.push_back(f.number(*c_cpu));
    }
    if (run.evaluations.size() > 1 &&
        run.evaluations.back() < run.evaluations[run.evaluations.size() - 2]) {
      throw IoError(fmt::format("{}:{}: evaluations {} after {}, expected them in order",
                                stats.string(), f.line(), run.evaluations.back(),
                                run.evaluations[run.evaluations.size() - 2]));
    }
  }
  if (run.evaluations.empty()) {
    throw ConfigError(fmt::format("{}: no generations recorded yet", stats.string()));
  }
  if (cpu_complete) {
    run.cpu_s = std::move(cpu);
  } else {
    run.no_cpu_reason = c_cpu ? "cpu_s empty in rows from before the column (a resumed run)"
                              : "no cpu_s column (a run from before it)";
  }
}

/// The header of a run: emitter, robot and the archive's QD-score offset (map.toml, else
/// config.toml).
void read_run_header(const fs::path& dir, MapRunStats& run) {
  const std::optional<toml::table> map = parse_run_toml(dir / "map.toml");
  const std::optional<toml::table> config = parse_run_toml(dir / "config.toml");
  if (map) {
    run.emitter = (*map)["map"]["emitter"].value_or(std::string{});
    run.robot = (*map)["map"]["robot"].value_or(std::string{});
  }
  if (config && run.emitter.empty()) {
    run.emitter = (*config)["emitter"]["type"].value_or(std::string{});
  }
  if (config && run.robot.empty()) {
    run.robot = (*config)["map"]["robot"].value_or(std::string{});
  }
  run.emitter = run.emitter.empty() ? "unknown" : run.emitter;
  run.robot = run.robot.empty() ? "hexapod" : run.robot;
  run.offset_source = "default";
  for (const auto& [t, file] : {std::pair{&map, "map.toml"}, std::pair{&config, "config.toml"}}) {
    if (*t) {
      if (const std::optional<double> o = (**t)["archive"]["qd_score_offset"].value<double>()) {
        run.qd_score_offset = *o;
        run.offset_source = file;
        break;
      }
    }
  }
}

}  // namespace

double MapRunStats::fitness_sum(std::size_t i) const {
  return qd_score.at(i) + static_cast<double>(elites.at(i)) * qd_score_offset;
}

std::optional<std::size_t> MapRunStats::row_at(std::int64_t budget) const {
  if (evaluations.empty() || evaluations.back() < budget) {
    return std::nullopt;
  }
  const auto it = std::upper_bound(evaluations.begin(), evaluations.end(), budget);
  if (it == evaluations.begin()) {
    return std::nullopt;
  }
  return static_cast<std::size_t>(it - evaluations.begin() - 1);
}

MapRunStats read_map_run_stats(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw ConfigError(fmt::format("{}: not a directory (expected the run directory of `ite map`)",
                                  dir.string()));
  }
  const fs::path stats = dir / "stats.csv";
  if (!fs::is_regular_file(stats)) {
    throw ConfigError(fmt::format("{}: no stats.csv (expected the run directory of `ite map`)",
                                  dir.string()));
  }
  MapRunStats run;
  run.dir = dir;
  run.name = fs::weakly_canonical(fs::absolute(dir)).filename().string();
  read_stats(stats, run);
  read_run_header(dir, run);
  return run;
}

std::string seed_group_name(const std::string& run_name) {
  const std::size_t us = run_name.rfind("_s");
  if (us == std::string::npos || us == 0 || us + 2 == run_name.size()) {
    return run_name;
  }
  const bool digits =
      std::all_of(run_name.begin() + static_cast<std::ptrdiff_t>(us) + 2, run_name.end(),
                  [](char c) { return c >= '0' && c <= '9'; });
  return digits ? run_name.substr(0, us) : run_name;
}

}  // namespace ite::run
