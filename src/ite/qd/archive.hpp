#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "ite/core/rng.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/grid.hpp"
#include "ite/qd/stats.hpp"

namespace ite::qd {

/// The cells of an archive: a regular grid (the paper's) or a CVT (many-dimensional descriptors).
using CellSpace = std::variant<Grid, Cvt>;

/// Result of `Archive::add()`.
enum class AddStatus {
  kNotAdded,  ///< rejected: the cell's elite stays (or the descriptor/fitness was unusable)
  kImproved,  ///< replaced the cell's previous elite
  kNew,       ///< filled an empty cell
};

/// When a candidate replaces the elite of an occupied cell.
enum class InsertionRule {
  /// Cully et al. 2015 (Methods) and their sferes2 code: replace when the new fitness is higher
  /// by more than epsilon; when |new - old| <= epsilon, the one whose raw descriptor is closer
  /// (Euclidean, strictly) to the cell centre wins, so a slightly worse but more typical
  /// candidate can replace the elite.
  kPaper,
  /// Plain MAP-Elites (Mouret & Clune 2015): replace when the new fitness is strictly higher.
  kElitist,
};

/// Archive settings (defaults = Cully et al. 2015 for the hexapod).
struct ArchiveConfig {
  InsertionRule insertion_rule{InsertionRule::kPaper};
  /// kPaper's fitness tolerance (fitness units: metres for the hexapod), >= 0
  double epsilon{0.05};
  /// subtracted from each fitness in the QD score. The QD score is meaningful only when every
  /// fitness exceeds the offset: for the hexapod (displacement in m, can be negative) pass a
  /// lower bound such as -1.0.
  double qd_score_offset{0.0};

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// What `Archive::offer` did with a candidate.
struct AddOutcome {
  AddStatus status{AddStatus::kNotAdded};
  std::optional<std::int64_t> cell_index;  ///< the candidate's cell (nullopt: none)
  /// the fitness of the cell's elite before the offer (nullopt: the cell was empty or none)
  std::optional<double> previous_fitness;
};

/// The best solution found for one cell.
struct Elite {
  std::vector<double> genome;
  double fitness{0.0};
  std::vector<double> descriptor;  ///< raw (not clipped, not binned)
  std::int64_t cell_index{0};
  std::uint64_t evaluation_index{0};  ///< which evaluation produced it (0-based, in ask order)

  friend bool operator==(const Elite&, const Elite&) = default;
};

/// The MAP-Elites archive (STYLE.md's `GridArchive`; the alias below): one elite per cell,
/// stored densely by cell index (fine for the hexapod's 15,625 cells and for ~1e5 CVT cells).
/// Everything it does is deterministic; `sample_elite()` depends only on the set of filled
/// cells, not on the order in which they were filled (so a restored archive samples alike).
class Archive {
 public:
  /// @param cells the cell space
  /// @param config validated here
  /// @throws ite::ConfigError when the config is invalid
  explicit Archive(CellSpace cells, ArchiveConfig config = {});

  [[nodiscard]] const CellSpace& cells() const { return cells_; }

  [[nodiscard]] const ArchiveConfig& config() const { return config_; }

  /// @returns the descriptor dimension
  [[nodiscard]] std::size_t num_dims() const;

  [[nodiscard]] std::int64_t num_cells() const { return num_cells_; }

  [[nodiscard]] std::int64_t num_elites() const { return num_elites_; }

  /// @returns num_elites() / num_cells()
  [[nodiscard]] double coverage() const {
    return static_cast<double>(num_elites_) / static_cast<double>(num_cells_);
  }

  /// @returns the genome size fixed by the first elite, or 0 while the archive has never held one
  [[nodiscard]] std::size_t genome_dim() const { return genome_dim_; }

  /// The cell space's descriptor -> cell conversion (`Grid::index_of` or `Cvt::index_of`).
  /// @throws std::invalid_argument when the size is wrong
  [[nodiscard]] std::optional<std::int64_t> index_of(std::span<const double> descriptor) const;

  /// @returns the centre of a cell (grid centre or CVT centroid)
  /// @throws std::invalid_argument when the index is out of range
  [[nodiscard]] std::vector<double> cell_centre(std::int64_t cell_index) const;

  /// Offers a candidate to its cell, following `config().insertion_rule`.
  /// @param genome the candidate's parameters; every genome of an archive has the same size
  /// @param fitness higher is better; a non-finite fitness is rejected (kNotAdded)
  /// @param descriptor raw behaviour descriptor, size `num_dims()`; one that `index_of` rejects
  ///        (NaN, infinite) gives kNotAdded
  /// @param evaluation_index stored with the elite
  /// @returns kNew, kImproved or kNotAdded
  /// @throws std::invalid_argument when the genome or descriptor has the wrong size
  AddStatus add(std::span<const double> genome,
                double fitness,
                std::span<const double> descriptor,
                std::uint64_t evaluation_index);

  /// `add()`, also returning the candidate's cell and the fitness of the elite it met there
  /// (one descriptor -> cell conversion for both).
  AddOutcome offer(std::span<const double> genome,
                   double fitness,
                   std::span<const double> descriptor,
                   std::uint64_t evaluation_index);

  /// Puts a saved elite back exactly as it was (map files, checkpoints), overwriting the cell.
  /// @param elite its cell_index must be the cell `index_of(elite.descriptor)` gives
  /// @throws std::invalid_argument when the cell index is out of range or disagrees with the
  ///         descriptor, the fitness is not finite or the genome has the wrong size
  void restore(const Elite& elite);

  /// Empties every cell (the genome size is forgotten too).
  void clear();

  /// @returns the cell's elite, or nullptr when the cell is empty
  /// @throws std::invalid_argument when the index is out of range
  [[nodiscard]] const Elite* elite(std::int64_t cell_index) const;

  /// @returns the indices of the filled cells, increasing
  [[nodiscard]] std::vector<std::int64_t> filled_cells() const;

  /// Calls `fn(const Elite&)` for every elite in increasing cell-index order.
  template <typename Fn>
  void for_each_elite(Fn&& fn) const {
    for (std::size_t c = 0; c < elites_.size(); ++c) {
      if (filled_[c] != 0) {
        fn(elites_[c]);
      }
    }
  }

  /// @param rng the caller's generator (one `uniform_int(num_elites())` draw)
  /// @returns an elite drawn uniformly among the filled cells
  /// @throws std::invalid_argument when the archive is empty
  [[nodiscard]] const Elite& sample_elite(Rng& rng) const;

  /// Coverage, best/mean/median fitness and QD score (see `ArchiveStats`), summed in a fixed
  /// order of the cells (four interleaved partial sums by cell index, so a restored archive
  /// gives bit-identical values). O(num_cells).
  /// @param with_median false skips the median (then NaN), which needs a copy and a partial
  ///        sort of all fitness values; MapElites' per-generation rows skip it
  /// @returns the statistics
  [[nodiscard]] ArchiveStats stats(bool with_median = true) const;

 private:
  void store(std::int64_t cell_index,
             std::span<const double> genome,
             double fitness,
             std::span<const double> descriptor,
             std::uint64_t evaluation_index);

  [[nodiscard]] double squared_distance_to_centre(std::int64_t cell_index,
                                                  std::span<const double> point) const;

  void check_genome(std::size_t size, const char* where) const;

  CellSpace cells_;
  ArchiveConfig config_;
  std::int64_t num_cells_{0};
  std::int64_t num_elites_{0};
  std::size_t genome_dim_{0};
  std::vector<Elite> elites_;         // by cell index
  std::vector<std::uint8_t> filled_;  // by cell index
  std::vector<double> fitness_;       // by cell index (0 when empty): a compact copy for stats()
  // Fenwick tree over filled_ (1-based): sample_elite picks the k-th filled cell in O(log n)
  std::vector<std::int64_t> fenwick_;
  std::int64_t fenwick_top_{0};  // largest power of two <= num_cells_
};

/// STYLE.md's name for the archive.
using GridArchive = Archive;

}  // namespace ite::qd
