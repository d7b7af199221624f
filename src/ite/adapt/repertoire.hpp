#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "ite/qd/archive.hpp"

namespace ite::adapt {

/// The search space of the adaptation step (Cully et al. 2015, Methods, "M-BOA"): the entries of
/// a behaviour-performance map as rows. Entry i has a raw behaviour descriptor (row i of
/// `descriptors()`, the point the GP works on), a prior mean (`priors()(i)`: the map's fitness
/// for M-BOA, a constant for the baselines), a genome (row i of `genomes()`, the controller to
/// test on the robot) and the map cell it came from (`cell_indices()[i]`).
///
/// Everything is looked up by **entry index** (the row), never by a floating-point key. Entries
/// built from a map are in increasing cell order. Immutable after construction; cheap queries.
class Repertoire {
 public:
  /// Row-major so that `genome(i)` is a contiguous span.
  using GenomeMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// @param descriptors n × d raw behaviour descriptors, one entry per row (d = 6 for the
  ///        hexapod's duty factors, in [0, 1])
  /// @param priors size n, the prior mean P of each entry (performance units, m for the hexapod)
  /// @param genomes n × genome_dim controllers (36 for the hexapod; genome_dim may be 0 when only
  ///        the descriptors matter, e.g. in tests)
  /// @param cell_indices size n, the map cell of each entry; pairwise distinct
  /// @throws std::invalid_argument if n = 0 or d = 0, the sizes disagree, a descriptor, prior or
  ///         genome value is not finite, or a cell index is negative or repeated (the message
  ///         names the entry)
  Repertoire(Eigen::MatrixXd descriptors,
             Eigen::VectorXd priors,
             GenomeMatrix genomes,
             std::vector<std::int64_t> cell_indices);

  /// The entries of a map as stored on disk (`io::MapFile::elites`, in cell order) or any list of
  /// elites: entry i = elites[i], prior = its fitness.
  /// @param elites at least one; all with the same descriptor size and genome size
  /// @returns the repertoire, in the order of `elites`
  /// @throws std::invalid_argument if `elites` is empty, the sizes differ, a value is not finite
  ///         or a cell index repeats
  [[nodiscard]] static Repertoire from_elites(std::span<const qd::Elite> elites);

  /// The filled cells of an archive, in increasing cell order; prior = the elite's fitness.
  /// @param archive at least one elite
  /// @returns the repertoire
  /// @throws std::invalid_argument if the archive is empty
  [[nodiscard]] static Repertoire from_archive(const qd::Archive& archive);

  /// The same entries with every prior set to `prior` (the "BO without the map prior" baseline).
  /// @param prior the constant prior mean, finite
  /// @returns a copy with constant priors
  /// @throws std::invalid_argument if `prior` is not finite
  [[nodiscard]] Repertoire with_constant_prior(double prior) const;

  /// @returns n, the number of entries (≥ 1)
  [[nodiscard]] std::int64_t num_entries() const { return descriptors_.rows(); }

  /// @returns d, the descriptor dimension (≥ 1)
  [[nodiscard]] int input_dim() const { return static_cast<int>(descriptors_.cols()); }

  /// @returns the genome size (≥ 0)
  [[nodiscard]] int genome_dim() const { return static_cast<int>(genomes_.cols()); }

  /// @returns n × d, the raw descriptors, one entry per row
  [[nodiscard]] const Eigen::MatrixXd& descriptors() const { return descriptors_; }

  /// @returns size n, the prior mean of every entry
  [[nodiscard]] const Eigen::VectorXd& priors() const { return priors_; }

  /// @returns n × genome_dim, one genome per row
  [[nodiscard]] const GenomeMatrix& genomes() const { return genomes_; }

  /// @returns size n, the map cell of every entry
  [[nodiscard]] std::span<const std::int64_t> cell_indices() const { return cell_indices_; }

  /// @param entry_index in [0, n)
  /// @returns the entry's raw descriptor, size d (a copy)
  /// @throws std::invalid_argument if the index is out of range
  [[nodiscard]] std::vector<double> descriptor(std::int64_t entry_index) const;

  /// @param entry_index in [0, n)
  /// @returns the entry's genome, size genome_dim (a view valid while the repertoire lives)
  /// @throws std::invalid_argument if the index is out of range
  [[nodiscard]] std::span<const double> genome(std::int64_t entry_index) const;

  /// @param entry_index in [0, n)
  /// @returns the entry's prior mean
  /// @throws std::invalid_argument if the index is out of range
  [[nodiscard]] double prior(std::int64_t entry_index) const;

  /// @param entry_index in [0, n)
  /// @returns the entry's map cell
  /// @throws std::invalid_argument if the index is out of range
  [[nodiscard]] std::int64_t cell_index(std::int64_t entry_index) const;

  /// @param cell_index a map cell
  /// @returns the entry holding that cell, or std::nullopt when the map has no entry there
  ///          (O(log n))
  [[nodiscard]] std::optional<std::int64_t> entry_of_cell(std::int64_t cell_index) const;

  /// @returns the entry with the highest prior (the lowest index among equal ones): M-BOA's
  ///          first trial
  [[nodiscard]] std::int64_t best_entry() const;

  /// @returns the mean of the priors (for a map: its mean fitness)
  [[nodiscard]] double mean_prior() const { return priors_.mean(); }

  /// A 64-bit FNV-1a hash over 64-bit words (not bytes) of n, d, genome_dim and every entry's
  /// cell index, descriptor, prior and genome bits, computed once at construction. An adaptation
  /// state records it so that it is not resumed on a different map.
  /// @returns the fingerprint
  [[nodiscard]] std::uint64_t fingerprint() const { return fingerprint_; }

 private:
  Eigen::MatrixXd descriptors_;
  Eigen::VectorXd priors_;
  GenomeMatrix genomes_;
  std::vector<std::int64_t> cell_indices_;
  std::vector<std::pair<std::int64_t, std::int64_t>> entry_by_cell_;  // (cell, entry), sorted
  std::uint64_t fingerprint_{0};
};

}  // namespace ite::adapt
