#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"

namespace ite::qd {

/// What became of one offspring, for `Emitter::tell_results` (adaptive emitters: CMA-ME ranks
/// by improvement, curiosity credits the parent).
struct TellInfo {
  AddStatus status{AddStatus::kNotAdded};  ///< what `Archive::add` returned
  bool valid{false};                       ///< false: the evaluation failed (not offered)
  double fitness{0.0};                     ///< the evaluation's fitness (when valid)
  /// the fitness of the cell's elite just before this offspring was offered (nullopt: the cell
  /// was empty, or the evaluation was invalid or had no cell)
  std::optional<double> previous_fitness;
  std::optional<std::int64_t> cell_index;  ///< the offspring's cell (nullopt: none)

  friend bool operator==(const TellInfo&, const TellInfo&) = default;
};

/// Produces offspring from an archive (the variation operator of MAP-Elites). An open set, hence
/// a virtual interface. Every random draw comes from the `Rng` passed in (MapElites' own), on
/// the caller's thread, so the offspring depend only on the archive, the generator state and
/// the emitter's own state.
///
/// Adaptive emitters (CMA-ME, the multi-emitter scheduler, curiosity selection) have state
/// between generations: `state()` gives it as text and `restore_state()` puts it back, and
/// MapElites keeps it in its checkpoint (`MapElitesState::emitter_state`). The state must be
/// taken between a `tell` and the next `ask`; an emitter told about a batch it did not ask
/// (MapElites' random initialisation) ignores it.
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

  /// The richer feedback MapElites gives after each batch (fitness, the cell's previous elite).
  /// Default: `tell(genomes, statuses)`, so emitters written against `tell` keep working.
  /// @param genomes the offspring, as evaluated
  /// @param results one per genome, in batch order
  virtual void tell_results(const std::vector<std::vector<double>>& genomes,
                            std::span<const TellInfo> results) {
    std::vector<AddStatus> statuses;
    statuses.reserve(results.size());
    for (const TellInfo& r : results) {
      statuses.push_back(r.status);
    }
    tell(genomes, statuses);
  }

  /// @returns the emitter's state between generations as text ("" for stateless emitters)
  [[nodiscard]] virtual std::string state() const { return {}; }

  /// Puts back a `state()` of an emitter built with the same config. All or nothing.
  /// @throws std::invalid_argument when the text is not such a state (stateless emitters accept
  ///         only "")
  virtual void restore_state(const std::string& text);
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
