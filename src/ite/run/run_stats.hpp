#pragma once

// The progress of a map run as its run directory records it, for comparing runs (`ite plot
// compare`, a script's own tables): the rows of DIR/stats.csv (one per generation) and what
// DIR/map.toml or DIR/config.toml say about the run (emitter, robot, the QD-score offset that
// turns the recorded QD score into the sum of fitness over the elites).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ite::run {

/// A run's stats.csv, column by column (one entry per recorded generation, in the order of the
/// file: evaluations never decrease), and its header.
struct MapRunStats {
  std::filesystem::path dir;  ///< as given
  std::string name;           ///< the directory's own name (of its canonical path)
  std::string emitter;        ///< map.toml's `[map] emitter`, else config.toml's `[emitter] type`,
                              ///< else "unknown"
  std::string robot;          ///< `[map] robot` of map.toml or config.toml, else "hexapod"
  /// the archive's `qd_score_offset` (map.toml, else config.toml); -1, the default of
  /// `ite map`, when neither says
  double qd_score_offset{-1.0};
  std::string offset_source;  ///< "map.toml", "config.toml" or "default"

  std::vector<std::int64_t> generations;
  std::vector<std::int64_t> evaluations;
  std::vector<std::int64_t> elites;
  std::vector<double> coverage;  ///< fraction of the cells
  std::vector<double> best;
  std::vector<double> mean;      ///< mean fitness over the elites
  std::vector<double> qd_score;  ///< sum of (fitness - offset) over the elites
  std::vector<double> elapsed_s;
  /// CPU seconds of the run (all its processes, across resumes); empty when the file has no
  /// complete cpu_s column (`no_cpu_reason` says why)
  std::vector<double> cpu_s;
  std::string no_cpu_reason;

  /// @returns the number of rows
  [[nodiscard]] std::size_t size() const { return evaluations.size(); }

  /// The sum of fitness over the elites of row `i` (the QD score with offset 0):
  /// qd_score[i] + elites[i] * qd_score_offset.
  [[nodiscard]] double fitness_sum(std::size_t i) const;

  /// The row at a budget: the last row with at most `evaluations` evaluations, or nullopt when
  /// the run has not reached the budget (its last row has fewer) or has no row that early.
  [[nodiscard]] std::optional<std::size_t> row_at(std::int64_t evaluations) const;
};

/// Reads DIR/stats.csv (its columns by name: generation, evaluations, elites, coverage, best,
/// mean, qd_score, elapsed_s and, if present, cpu_s) and the header of the run (DIR/map.toml,
/// else DIR/config.toml; either may be missing, as in a run stopped before its first
/// checkpoint).
/// @throws ite::ConfigError "DIR: not a directory ..." / "DIR: no stats.csv ..." / "DIR/stats.csv:
///         no generations recorded yet"; ite::IoError naming the file, line and column for a
///         missing column, a field that is not a number and evaluations out of order;
///         ite::ConfigError "FILE:LINE: ..." when map.toml or config.toml is not TOML
[[nodiscard]] MapRunStats read_map_run_stats(const std::filesystem::path& dir);

/// The name a run's seeds share: the directory name with a trailing seed suffix `_sN` (N digits)
/// removed, `sampled_s2` -> `sampled`; other names unchanged.
[[nodiscard]] std::string seed_group_name(const std::string& run_name);

}  // namespace ite::run
