#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::qd {

/// The paper's variation for the hexapod (Cully et al. 2015, Methods; sferes2's "sampled"
/// genotype): each gene takes one of `num_values` values k / (num_values - 1), k = 0..num_values-1
/// ({0, 0.05, ..., 1} by default); offspring copy a parent and re-draw each gene uniformly among
/// those values with probability `mutation_rate` (the re-drawn value may equal the old one).
struct SampledEmitterConfig {
  std::size_t genome_dim{36};  ///< genes (36 for the hexapod controller), >= 1
  int num_values{21};          ///< values per gene, >= 2
  double mutation_rate{0.05};  ///< per-gene re-draw probability, in [0, 1]

  SelectorConfig selector{};   ///< parent selection: uniform (default) or curiosity

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// See `SampledEmitterConfig`. No crossover.
class SampledEmitter final : public Emitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit SampledEmitter(SampledEmitterConfig config);

  [[nodiscard]] const SampledEmitterConfig& config() const { return config_; }

  [[nodiscard]] std::size_t genome_dim() const override { return config_.genome_dim; }

  /// @param k in [0, num_values)
  /// @returns exactly static_cast<double>(k) / static_cast<double>(num_values - 1)
  [[nodiscard]] double value(int k) const;

  /// Each gene uniform among the values (one `uniform_int` per gene).
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// Copy of `parent`; per gene, one `bernoulli(mutation_rate)` draw and, when it succeeds, one
  /// `uniform_int(num_values)` draw for the new value.
  /// @param parent size `genome_dim()`
  /// @throws std::invalid_argument when the size is wrong
  [[nodiscard]] std::vector<double> mutate(std::span<const double> parent, Rng& rng) const;

  /// Per offspring: a parent uniform among the filled cells (`Archive::sample_elite`), then
  /// `mutate()`.
  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) override;

  /// Credits the parents (curiosity selection); nothing with uniform selection.
  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) override;

  /// @returns the curiosity scores ("" with uniform selection)
  [[nodiscard]] std::string state() const override { return selection_.state(); }

  void restore_state(const std::string& text) override { selection_.restore_state(text); }

 private:
  SampledEmitterConfig config_;
  ParentSelection selection_;
};

}  // namespace ite::qd
