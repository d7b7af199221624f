#pragma once

#include <cstdint>
#include <limits>
#include <span>

namespace ite::qd {

/// Summary of an archive's content (see `Archive::stats()`).
struct ArchiveStats {
  std::int64_t num_elites{0};
  double coverage{0.0};  ///< num_elites / num_cells, in [0, 1]
  /// best, mean and median elite fitness; NaN when the archive is empty
  double best_fitness{std::numeric_limits<double>::quiet_NaN()};
  double mean_fitness{std::numeric_limits<double>::quiet_NaN()};
  double median_fitness{std::numeric_limits<double>::quiet_NaN()};
  /// sum over elites of (fitness - qd_score_offset) (Pugh, Soros & Stanley 2016); 0 when empty
  double qd_score{0.0};
};

/// One row per MAP-Elites generation (one ask/tell cycle), e.g. for a CSV file.
struct GenerationStats {
  std::uint64_t generation{0};       ///< 1 for the first batch told
  std::uint64_t num_evaluations{0};  ///< evaluations told so far, this generation included
  std::uint64_t batch_size{0};       ///< genomes in this generation
  std::uint64_t num_invalid{0};      ///< evaluations of this generation with valid == false
  std::uint64_t num_new{0};          ///< AddStatus::kNew in this generation
  std::uint64_t num_improved{0};     ///< AddStatus::kImproved in this generation
  ArchiveStats archive;              ///< the archive after this generation (median: NaN, skipped)
  double elapsed_s{0.0};             ///< wall time since the MapElites object was created (s)
};

/// @param values any finite values (reordered in place)
/// @returns the median (mean of the two middle values for an even count); NaN when empty
[[nodiscard]] double median_in_place(std::span<double> values);

}  // namespace ite::qd
