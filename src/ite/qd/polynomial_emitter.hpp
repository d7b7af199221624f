#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/emitter.hpp"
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
class PolynomialMutationEmitter final : public Emitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit PolynomialMutationEmitter(PolynomialEmitterConfig config);

  [[nodiscard]] const PolynomialEmitterConfig& config() const { return config_; }

  [[nodiscard]] std::size_t genome_dim() const override { return config_.genome_dim; }

  /// Each gene `uniform01()`.
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// Per gene: one `bernoulli(mutation_rate)` draw and, when it succeeds, one `uniform01()` u:
  /// with x the gene, d1 = x, d2 = 1 - x, p = 1 / (eta + 1),
  /// u < 1/2: delta = (2u + (1 - 2u)(1 - d1)^(eta+1))^p - 1,
  /// else:    delta = 1 - (2(1 - u) + 2(u - 1/2)(1 - d2)^(eta+1))^p,
  /// and x + delta, which lies in [0, 1] (clipped against rounding).
  /// @param parent size `genome_dim()`, genes in [0, 1]
  /// @throws std::invalid_argument when the size is wrong or a gene is outside [0, 1]
  [[nodiscard]] std::vector<double> mutate(std::span<const double> parent, Rng& rng) const;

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
  PolynomialEmitterConfig config_;
  ParentSelection selection_;
};

}  // namespace ite::qd
