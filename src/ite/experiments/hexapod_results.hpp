#pragma once

// The raw results of the hexapod experiments: one row of raw.csv per adaptation (cell), written
// after every adaptation so that an interrupted experiment loses nothing finished and a restart
// skips what is done.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "ite/experiments/hexapod_plan.hpp"

namespace ite::experiments {

/// One adaptation's outcome, as in raw.csv.
struct CellResult {
  std::string condition;  ///< Condition::name
  std::string method;     ///< the plan's method (descriptors: the descriptor)
  std::size_t map_index{0};
  int replicate{0};
  double slope_deg{0.0};
  int trials{0};
  bool stopped{false};        ///< M-BOA's stop criterion was met at the end
  double best_observed{0.0};  ///< the best observed value (noise included)
  double best_measured{0.0};  ///< what the best-observed controller really does (no noise)
  double reference{0.0};      ///< the reference gait under the same condition
  double compute_s{0.0};      ///< the adapter's own time (simulation excluded)
  std::vector<double> curve;  ///< best_measured after each trial
};

/// The header line of raw.csv (with its newline).
[[nodiscard]] const char* raw_header();

/// One row of raw.csv (with its newline): values with 6 decimals, the curve with 4, ';'
/// separated.
[[nodiscard]] std::string raw_row(const CellResult& result);

/// Reads raw.csv (or a rank's raw.rank-R.csv); a missing file is no rows.
/// @throws ite::ConfigError "PATH: not the raw results of ite experiment (header '...')";
///         "PATH:LINE: N fields, expected 12 (a damaged file? delete it to start over)";
///         "PATH:LINE: a value is not a number ('LINE')"
[[nodiscard]] std::vector<CellResult> read_raw(const std::filesystem::path& path);

/// Writes `rows` to `path` atomically in plan order (the order of `cells`), so the file does not
/// depend on the thread count or the restarts. Rows of cells not in `cells` go last.
void write_raw(const std::filesystem::path& path, const Plan& plan,
               const std::vector<Cell>& cells, const std::vector<CellResult>& rows);

/// @returns `cell_key` of a result
[[nodiscard]] std::string cell_key(const CellResult& result);

}  // namespace ite::experiments
