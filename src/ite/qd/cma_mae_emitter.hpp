#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/emitter.hpp"

namespace ite::qd {

/// CMA-MAE's soft archive (Fontaine & Nikolaidis 2023, "Covariance Matrix Adaptation
/// MAP-Annealing", GECCO, Alg. 1): one acceptance threshold t_e per cell, `threshold_min` until
/// a solution of the cell passes it, then t_e <- (1 - alpha) t_e + alpha f for every f > t_e.
/// The result archive (the map) keeps its own insertion rule; only the emitters' ranking reads
/// these thresholds.
class CellThresholds {
 public:
  /// @param learning_rate alpha in [0, 1]
  /// @param threshold_min finite
  /// @throws ite::ConfigError naming the value and the expectation
  CellThresholds(double learning_rate, double threshold_min);

  [[nodiscard]] double learning_rate() const { return learning_rate_; }

  [[nodiscard]] double threshold_min() const { return threshold_min_; }

  /// @returns t_e of a cell (threshold_min when nothing has passed it yet)
  [[nodiscard]] double threshold(std::int64_t cell) const;

  /// Offers one solution: its value is f - t_e (t_e before the offer), and t_e rises to
  /// (1 - alpha) t_e + alpha f when f > t_e.
  /// @param cell a cell index >= 0
  /// @param fitness finite
  /// @returns f - t_e
  /// @throws std::invalid_argument for a negative cell or a non-finite fitness
  double offer(std::int64_t cell, double fitness);

  /// @returns the cells whose threshold has risen above threshold_min's start
  [[nodiscard]] std::size_t size() const { return thresholds_.size(); }

  /// @returns the thresholds as exact text (cell order)
  [[nodiscard]] std::string state() const;

  /// Puts back a `state()` of thresholds with the same learning rate and minimum. All or
  /// nothing.
  /// @throws std::invalid_argument when the text is not such a state
  void restore_state(const std::string& text);

 private:
  double learning_rate_;
  double threshold_min_;
  std::map<std::int64_t, double> thresholds_;
};

/// CMA-MAE (Fontaine & Nikolaidis 2023): `num_emitters` CMA-ME emitters with the threshold
/// ranker (`CmaMeRanker::kThreshold`) that share each batch equally (as `MultiEmitter` with
/// equal fixed shares) and one `CellThresholds`. The emitters' offspring are offered to the
/// thresholds in batch order as each is told; offspring of other emitters of a run (a
/// `MultiEmitter` sibling) do not move them, unlike pyribs, where every emitter adds to the one
/// soft archive.
///
/// State: the thresholds once, then the group's (every emitter's CMA-ES).
class CmaMaeEmitter final : public Emitter {
 public:
  /// @param config a config with ranker kThreshold
  /// @param num_emitters >= 1
  /// @throws ite::ConfigError when the config is invalid or its ranker is not kThreshold, or
  ///         num_emitters is 0
  CmaMaeEmitter(CmaMeEmitterConfig config, std::size_t num_emitters);

  [[nodiscard]] std::size_t genome_dim() const override { return group_->genome_dim(); }

  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override {
    return group_->random_genome(rng);
  }

  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) override {
    return group_->ask(archive, rng, batch_size);
  }

  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) override {
    group_->tell_results(genomes, results);
  }

  [[nodiscard]] std::string state() const override;

  void restore_state(const std::string& text) override;

  [[nodiscard]] const CellThresholds& thresholds() const { return *thresholds_; }

  [[nodiscard]] std::size_t num_emitters() const { return emitters_.size(); }

  /// @returns the k-th emitter of the group
  [[nodiscard]] const CmaMeEmitter& emitter(std::size_t k) const { return *emitters_.at(k); }

 private:
  std::shared_ptr<CellThresholds> thresholds_;
  std::vector<const CmaMeEmitter*> emitters_;  // owned by group_
  std::unique_ptr<Emitter> group_;             // the one emitter, or a MultiEmitter of them
};

/// `num_emitters` CMA-ME emitters of one config: one `CmaMeEmitter`, or a `MultiEmitter` of
/// them sharing each batch equally; with ranker kThreshold always a `CmaMaeEmitter` (the group
/// that owns the thresholds). What `type = "cma_me"` of a map config and Python's CmaMeEmitter
/// build.
/// @throws ite::ConfigError when the config is invalid or num_emitters is 0
[[nodiscard]] std::unique_ptr<Emitter> make_cma_me_emitters(const CmaMeEmitterConfig& config,
                                                            std::size_t num_emitters);

}  // namespace ite::qd
