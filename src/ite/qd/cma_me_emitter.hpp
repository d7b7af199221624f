#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/cma_es.hpp"
#include "ite/qd/emitter.hpp"

namespace ite::qd {

/// How `CmaMeEmitter` ranks its offspring into CMA-ES parents.
enum class CmaMeRanker {
  /// CMA-ME's improvement emitter: the offspring that entered the archive, new cells first
  /// (by fitness), then improvements (by the gain over the cell's previous elite)
  kImprovement,
  /// CMA-ME's optimizing emitter: the best floor(n / 2) of the n offspring by fitness alone
  /// (a plain CMA-ES on the fitness; every offspring is still offered to the archive)
  kObjective,
  /// CMA-MAE's annealed improvement (Fontaine & Nikolaidis 2023): the best floor(n / 2) of the
  /// n offspring by f - t_e, t_e the threshold of the offspring's cell in the `CellThresholds`
  /// the emitter shares with its group (`CmaMaeEmitter`), which each offering raises
  kThreshold,
};

/// Where `CmaMeEmitter` (re)starts its CMA-ES.
enum class CmaMeStart {
  kRandomElite,  ///< an elite drawn uniformly among the filled cells (Fontaine et al.)
  kBestElite,    ///< the elite of highest fitness (the first such cell in index order)
};

class CellThresholds;

/// @returns "improvement", "objective" or "threshold" (the names of map configs, headers and Python)
[[nodiscard]] const char* to_string(CmaMeRanker ranker);

/// @returns "random" or "best"
[[nodiscard]] const char* to_string(CmaMeStart start);

/// Settings of `CmaMeEmitter` (genes in [0, 1]).
struct CmaMeEmitterConfig {
  std::size_t genome_dim{36};  ///< genes, >= 1
  /// the CMA-ES step size at every (re)start, in gene units (the genes span [0, 1]), > 0
  double sigma0{0.1};
  /// the CMA-ES population (its default number of parents and the TolFun window); 0: the
  /// default 4 + floor(3 ln n) (14 for 36 genes). The offspring per ask are what the caller asks
  /// for (a MapElites batch or a scheduler's share).
  std::size_t lambda{0};
  /// an offspring outside [0, 1]^n is drawn again up to this many times, then clipped
  std::size_t max_resamples{10};
  CmaMeRanker ranker{CmaMeRanker::kImprovement};  ///< parents: see `CmaMeRanker`
  CmaMeStart start{CmaMeStart::kRandomElite};     ///< the mean at each (re)start
  /// kThreshold: CMA-MAE's archive learning rate alpha in [0, 1] (0: the thresholds stay at
  /// threshold_min, a CMA-ES on the fitness; 1: a threshold is its cell's best fitness)
  double learning_rate{0.01};
  /// kThreshold: the threshold of a cell no offspring has entered yet (finite)
  double threshold_min{0.0};

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;

  /// @returns the CMA-ES settings of the emitter (tolerances: `CmaEsConfig`'s defaults)
  [[nodiscard]] CmaEsConfig cma_es() const;
};

/// @returns ", ranker=objective", ", start=best", both, or "" (the defaults): the non-default
///          options, for the emitter descriptions of map headers ("cma_me(sigma0=0.1, lambda=14,
///          ranker=objective, start=best)"); with ranker=threshold also the learning rate and
///          the minimum threshold (", ranker=threshold, learning_rate=0.01, threshold_min=0")
[[nodiscard]] std::string describe_cma_me_options(const CmaMeEmitterConfig& config);

/// The emitters of CMA-ME (Fontaine, Togelius, Nikolaidis & Hoover 2020, "Covariance Matrix
/// Adaptation for the Rapid Illumination of Behavior Space", GECCO, Sec. 3): a CMA-ES in genome
/// space whose offspring are ranked by what they did to the archive (the improvement emitter,
/// the default) or by their fitness alone (the optimizing emitter, `CmaMeRanker::kObjective`).
///
/// - (Re)start: the mean is the genome of an elite drawn uniformly among the filled cells (one
///   `uniform_int` draw at the next `ask`), or with `CmaMeStart::kBestElite` that of the best
///   elite (no draw), sigma = sigma0, C = I. It starts so at its first ask, and restarts when
///   the CMA-ES meets a stopping criterion (TolX, ConditionCov, NoEffectCoord, numerical
///   trouble; with the objective ranker also TolFun and NoImprovement on the fitness), and,
///   ranked by improvement, after a batch in which no offspring entered the archive (by
///   objective: in which no offspring was valid).
/// - Ranking by improvement: the offspring that entered the archive, those that filled a new
///   cell first (ranked by fitness), then those that improved a cell (ranked by the fitness
///   gain over the cell's previous elite; under the paper's insertion rule it can be
///   negative); ties keep batch order. These are the CMA-ES parents (their number varies; the
///   weights are the tutorial's for that many parents); the others are not used.
/// - Ranking by objective: the valid offspring of finite fitness by fitness (ties keep batch
///   order), the best max(1, floor(n / 2)) of the n offspring as parents (the standard CMA-ES
///   update when n is the CMA-ES's lambda).
/// - Bounds: each offspring is drawn from the CMA-ES; while it has a gene outside [0, 1] it is
///   drawn again, up to `max_resamples` times; the last draw is then clipped to [0, 1]. The
///   clipped genome (the one evaluated) is what the CMA-ES is told. Genes stay continuous.
/// - Ranking by threshold (CMA-MAE): each valid offspring with a cell, in batch order, is
///   offered to the shared `CellThresholds` (its value f - t_e, then t_e rises when f > t_e);
///   the best max(1, floor(n / 2)) by that value are the parents. It restarts, beside the
///   CMA-ES's own criteria, after a batch in which no offspring passed its threshold.
///
/// State (`state()`): the CMA-ES's whole state, the restart flag and the restart count (not
/// the shared thresholds: their owner, `CmaMaeEmitter`, keeps them).
class CmaMeEmitter final : public Emitter {
 public:
  /// @param thresholds the thresholds the ranker kThreshold reads and raises (shared with the
  ///        other emitters of a `CmaMaeEmitter`); required by kThreshold, unused otherwise
  /// @throws ite::ConfigError when the config is invalid; std::invalid_argument when kThreshold
  ///         has no thresholds
  explicit CmaMeEmitter(CmaMeEmitterConfig config,
                        std::shared_ptr<CellThresholds> thresholds = nullptr);

  [[nodiscard]] const CmaMeEmitterConfig& config() const { return config_; }

  [[nodiscard]] std::size_t genome_dim() const override { return config_.genome_dim; }

  /// Each gene `uniform01()`.
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// `batch_size` offspring of the current CMA-ES (after a restart if one is due).
  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) override;

  /// Ranks the offspring and updates (or schedules a restart of) the CMA-ES; results of a
  /// batch it did not ask are ignored.
  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) override;

  [[nodiscard]] std::string state() const override;

  void restore_state(const std::string& text) override;

  [[nodiscard]] const CmaEs& cma_es() const { return es_; }

  /// @returns restarts so far (the first start counts)
  [[nodiscard]] std::uint64_t num_restarts() const { return num_restarts_; }

  /// @returns true when the next ask restarts from a random elite
  [[nodiscard]] bool restart_due() const { return restart_due_; }

  /// @returns the indices of the offspring that become parents, best first (the ranking above;
  ///          not for kThreshold, which needs the thresholds: std::invalid_argument)
  [[nodiscard]] static std::vector<std::size_t> rank(
      std::span<const TellInfo> results, CmaMeRanker ranker = CmaMeRanker::kImprovement);

 private:
  CmaMeEmitterConfig config_;
  CmaEs es_;
  std::shared_ptr<CellThresholds> thresholds_;
  bool restart_due_{true};
  std::uint64_t num_restarts_{0};
  std::optional<std::size_t> pending_;  // offspring of the last ask, until told
};

}  // namespace ite::qd
