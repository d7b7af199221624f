#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/emitter.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/qd/stats.hpp"

namespace ite::qd {

/// MAP-Elites settings (defaults = Cully et al. 2015, Methods: 200 random controllers, then
/// generations of 400 offspring).
struct MapElitesConfig {
  /// evaluations 0 .. num_random_init - 1 are random genomes, >= 1
  std::uint64_t num_random_init{200};
  std::size_t batch_size{400};  ///< genomes per generation, >= 1
  ArchiveConfig archive{};      ///< insertion rule, epsilon, QD-score offset
  std::uint64_t seed{0};        ///< seeds MapElites' single generator

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// Genomes to evaluate; genome i gets evaluation index `first_evaluation_index + i`.
struct Batch {
  std::vector<std::vector<double>> genomes;
  std::uint64_t first_evaluation_index{0};
  bool random_init{false};  ///< true when the genomes are random (initialisation)

  [[nodiscard]] std::size_t size() const { return genomes.size(); }
};

/// Evaluates a whole batch (in parallel if it likes); result i belongs to genome i.
using BatchEvaluate = std::function<std::vector<Evaluation>(const Batch&)>;

/// Called after every generation of `MapElites::run()`.
using ProgressCallback = std::function<void(const GenerationStats&)>;

/// Everything a resumed run needs (with the same config, cells, emitter and evaluator).
struct MapElitesState {
  std::vector<Elite> elites;         ///< in cell order
  std::string rng_state;             ///< `Rng::state()` of MapElites' generator
  std::uint64_t num_evaluations{0};  ///< evaluations told (= the next evaluation index)
  std::uint64_t num_generations{0};  ///< batches told
  /// `Emitter::state()` ("" for stateless emitters, as in checkpoints written before emitters
  /// had state)
  std::string emitter_state;

  friend bool operator==(const MapElitesState&, const MapElitesState&) = default;
};

/// MAP-Elites (Mouret & Clune 2015) with the settings of Cully et al. 2015, as an ask/tell loop.
///
/// Determinism: all variation draws come from one `Rng` owned by this object and used on the
/// caller's thread, and results are inserted in batch order, so the archive after N evaluations
/// depends only on (seed, config, cells, emitter, evaluator), not on how a batch is evaluated.
/// A `state()` taken between generations and given to `restore_state()` of a fresh object
/// continues exactly as the original would have (same batches, same archive). Runs that stop at
/// different evaluation counts agree up to the last batch boundary they share (a truncated last
/// batch is a shorter generation).
///
/// Library code: nothing is printed; progress goes through the callback.
class MapElites {
 public:
  /// @param config validated here
  /// @param cells the archive's cells
  /// @param emitter the variation operator (also makes the random initial genomes)
  /// @throws ite::ConfigError when a config is invalid; std::invalid_argument when the emitter
  ///         is null
  MapElites(MapElitesConfig config, CellSpace cells, std::unique_ptr<Emitter> emitter);

  /// The next generation: random genomes while fewer than `num_random_init` evaluations have
  /// been asked (at most batch_size per batch; also whenever the archive is still empty), then
  /// `batch_size` offspring from the emitter. The batch must be told before the next ask.
  /// @param max_size the batch holds at most this many genomes (e.g. to stop at an exact
  ///        evaluation budget), >= 1
  /// @returns the genomes and their first evaluation index
  /// @throws std::invalid_argument when a batch is still outstanding or max_size is 0
  [[nodiscard]] Batch ask(std::uint64_t max_size = std::numeric_limits<std::uint64_t>::max());

  /// Inserts the evaluations of the outstanding batch, in batch order. An evaluation with
  /// valid == false is counted but not inserted (status kNotAdded). Appends a row to `history()`
  /// and passes each offspring's `TellInfo` (status, fitness, the cell's previous elite
  /// fitness) to the emitter's `tell_results`.
  /// @param batch the batch returned by the last `ask()`
  /// @param evaluations one per genome, in batch order
  /// @returns the status of each genome
  /// @throws std::invalid_argument when the batch is not the outstanding one, the sizes differ,
  ///         or a valid evaluation's descriptor has the wrong size (nothing is inserted then)
  std::vector<AddStatus> tell(const Batch& batch, const std::vector<Evaluation>& evaluations);

  /// ask/evaluate/tell until exactly `max_evaluations` evaluations have been told in total
  /// (counting those before this call and those of a restored state); the last batch is
  /// truncated. Returns at once when that many were already told.
  /// @param evaluate evaluates a batch; must return one evaluation per genome
  /// @param max_evaluations the total evaluation count to stop at
  /// @param progress called after every generation with its statistics (may be empty)
  /// @throws whatever `evaluate` or `progress` throws; std::invalid_argument when `evaluate`
  ///         returns the wrong number of evaluations. When `evaluate` throws, its batch is
  ///         dropped (the next ask reuses its evaluation indices, but the generator has moved
  ///         on), so for a reproducible run resume from the last `state()` instead.
  void run(const BatchEvaluate& evaluate,
           std::uint64_t max_evaluations,
           const ProgressCallback& progress = {});

  [[nodiscard]] const MapElitesConfig& config() const { return config_; }

  [[nodiscard]] const Archive& archive() const { return archive_; }

  [[nodiscard]] const Emitter& emitter() const { return *emitter_; }

  /// @returns the generator all variation draws come from (its `state()` goes in checkpoints)
  [[nodiscard]] const Rng& rng() const { return rng_; }

  /// @returns evaluations told so far (including invalid ones)
  [[nodiscard]] std::uint64_t num_evaluations() const { return num_evaluations_; }

  /// @returns generations (batches) told so far
  [[nodiscard]] std::uint64_t num_generations() const { return num_generations_; }

  /// @returns true between an `ask()` and its `tell()`
  [[nodiscard]] bool has_outstanding_batch() const { return outstanding_.has_value(); }

  /// @returns one row per generation told by this object (not restored by `restore_state()`)
  [[nodiscard]] const std::vector<GenerationStats>& history() const { return history_; }

  /// @returns the checkpoint: elites, generator state, counters and the emitter's state
  /// @throws std::invalid_argument when a batch is outstanding
  [[nodiscard]] MapElitesState state() const;

  /// Replaces the archive, generator state, counters and the emitter's state by a checkpoint's;
  /// the history is cleared. All or nothing: on failure the object is unchanged (the emitter's
  /// `restore_state` is all or nothing too, and runs last).
  /// @param state from `state()` of a run with the same config, cells and emitter
  /// @throws std::invalid_argument when a batch is outstanding, the generator state is
  ///         malformed, an elite does not fit the cells (see `Archive::restore`) or the
  ///         emitter rejects its state
  void restore_state(const MapElitesState& state);

 private:
  struct Outstanding {
    std::uint64_t first_evaluation_index{0};
    std::size_t size{0};
  };

  MapElitesConfig config_;
  Archive archive_;
  std::unique_ptr<Emitter> emitter_;
  Rng rng_;
  std::uint64_t num_evaluations_{0};
  std::uint64_t num_generations_{0};
  std::optional<Outstanding> outstanding_;
  std::vector<GenerationStats> history_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ite::qd
