#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"

namespace ite::qd {

/// Produces offspring from an archive (the variation operator of MAP-Elites). An open set, hence
/// a virtual interface. Every random draw comes from the `Rng` passed in (MapElites' own), on
/// the caller's thread, so the offspring depend only on the archive and the generator state.
///
/// Emitters are assumed stateless (as all of ite's are): a MapElites checkpoint does not save
/// emitter state. An adaptive emitter would have to extend the checkpoint.
class Emitter {
 public:
  Emitter() = default;
  Emitter(const Emitter&) = delete;
  Emitter& operator=(const Emitter&) = delete;
  Emitter(Emitter&&) = delete;
  Emitter& operator=(Emitter&&) = delete;
  virtual ~Emitter() = default;

  /// @returns the size of the genomes this emitter produces
  [[nodiscard]] virtual std::size_t genome_dim() const = 0;

  /// A genome for MAP-Elites' random initialisation.
  /// @param rng the caller's generator
  /// @returns a genome of size `genome_dim()` in this emitter's search space
  [[nodiscard]] virtual std::vector<double> random_genome(Rng& rng) const = 0;

  /// @param archive the current archive; must hold at least one elite of size `genome_dim()`
  /// @param rng the caller's generator
  /// @param batch_size number of offspring
  /// @returns `batch_size` offspring, each of size `genome_dim()`
  /// @throws std::invalid_argument when the archive is empty or its genomes have another size
  [[nodiscard]] virtual std::vector<std::vector<double>> ask(const Archive& archive,
                                                             Rng& rng,
                                                             std::size_t batch_size) = 0;

  /// Feedback on the offspring of the last `ask()` (for adaptive emitters); default: nothing.
  /// @param genomes the offspring, as evaluated
  /// @param statuses what `Archive::add` returned for each (kNotAdded for invalid evaluations)
  virtual void tell(const std::vector<std::vector<double>>& genomes,
                    const std::vector<AddStatus>& statuses) {
    (void)genomes;
    (void)statuses;
  }
};

/// Uniform parent selection for one batch: the same draws and the same parents as calling
/// `Archive::sample_elite(rng)` each time, from a snapshot of the filled cells taken once (so
/// the archive must not change while the sampler is used).
class ParentSampler {
 public:
  /// @param archive borrowed for the sampler's lifetime; must not be empty
  /// @throws std::invalid_argument when the archive is empty
  explicit ParentSampler(const Archive& archive);

  /// @param rng one `uniform_int(num_elites)` draw
  /// @returns the elite of the k-th filled cell (cell order) for a draw k
  [[nodiscard]] const Elite& sample(Rng& rng) const;

 private:
  const Archive* archive_;
  std::vector<std::int64_t> filled_;
};

/// @throws std::invalid_argument unless the archive has elites whose genomes have `genome_dim`
///         entries (`where` names the caller in the message)
void check_parent_archive(const Archive& archive, std::size_t genome_dim, const char* where);

}  // namespace ite::qd
