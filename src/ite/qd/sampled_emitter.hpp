#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/mutation_emitter.hpp"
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
class SampledEmitter final : public MutationEmitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit SampledEmitter(SampledEmitterConfig config);

  [[nodiscard]] const SampledEmitterConfig& config() const { return config_; }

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

 protected:
  /// `mutate(parents[0])` (`ask()`: one parent per offspring, uniform or curiosity).
  [[nodiscard]] std::vector<double> vary_parents(std::span<const std::span<const double>> parents,
                                                 Rng& rng) const override {
    return mutate(parents[0], rng);
  }

 private:
  SampledEmitterConfig config_;
};

}  // namespace ite::qd
