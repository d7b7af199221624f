#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/mutation_emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::qd {

/// Deb's polynomial mutation (Deb & Agrawal 1995; the bounded form of Deb & Goyal 1996, as in
/// NSGA-II's code) on genes in [0, 1]. Defaults are sferes2's examples (eta_m = 15,
/// mutation_rate = 0.1).
struct PolynomialEmitterConfig {
  std::size_t genome_dim{36};  ///< genes, >= 1
  double eta{15.0};            ///< distribution index (larger = smaller steps), finite, >= 0
  double mutation_rate{0.1};   ///< per-gene mutation probability, in [0, 1]

  SelectorConfig selector{};   ///< parent selection: uniform (default) or curiosity

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// Offspring: a parent uniform among the filled cells, each gene mutated with probability
/// `mutation_rate` by the polynomial distribution; random genomes are uniform in [0, 1].
class PolynomialMutationEmitter final : public MutationEmitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit PolynomialMutationEmitter(PolynomialEmitterConfig config);

  [[nodiscard]] const PolynomialEmitterConfig& config() const { return config_; }

  /// Per gene: one `bernoulli(mutation_rate)` draw and, when it succeeds, one `uniform01()` u:
  /// with x the gene, d1 = x, d2 = 1 - x, p = 1 / (eta + 1),
  /// u < 1/2: delta = (2u + (1 - 2u)(1 - d1)^(eta+1))^p - 1,
  /// else:    delta = 1 - (2(1 - u) + 2(u - 1/2)(1 - d2)^(eta+1))^p,
  /// and x + delta, which lies in [0, 1] (clipped against rounding).
  /// @param parent size `genome_dim()`, genes in [0, 1]
  /// @throws std::invalid_argument when the size is wrong or a gene is outside [0, 1]
  [[nodiscard]] std::vector<double> mutate(std::span<const double> parent, Rng& rng) const;

 protected:
  /// `mutate(parents[0])` (`ask()`: one parent per offspring, uniform or curiosity).
  [[nodiscard]] std::vector<double> vary_parents(std::span<const std::span<const double>> parents,
                                                 Rng& rng) const override {
    return mutate(parents[0], rng);
  }

 private:
  PolynomialEmitterConfig config_;
};

}  // namespace ite::qd
