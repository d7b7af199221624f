#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/mutation_emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::qd {

/// The Iso+LineDD operator (Vassiliades & Mouret 2018, "Discovering the elite hypervolume by
/// leveraging interspecies correlation", GECCO): child = x_i + iso_stddev N(0, I)
/// + line_stddev N(0, 1) (x_j - x_i), clipped to [0, 1]. (The paper's sigma_iso and sigma_line.)
struct IsoLineEmitterConfig {
  std::size_t genome_dim{36};  ///< genes, >= 1
  double iso_stddev{0.01};     ///< isotropic Gaussian step, finite, >= 0
  double line_stddev{0.2};     ///< step along the line between the parents, finite, >= 0

  SelectorConfig selector{};   ///< parent selection: uniform (default) or curiosity

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// Offspring from two parents drawn independently and uniformly among the filled cells (they
/// may be the same elite, when the line term vanishes); random genomes are uniform in [0, 1].
class IsoLineEmitter final : public MutationEmitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit IsoLineEmitter(IsoLineEmitterConfig config);

  [[nodiscard]] const IsoLineEmitterConfig& config() const { return config_; }

  /// One `normal()` for the line step, then one `normal()` per gene for the isotropic step.
  /// Before clipping, the child is distributed as N(x_i, iso_stddev^2 I + line_stddev^2 d d^T)
  /// with d = x_j - x_i.
  /// @param x_i the first parent, size `genome_dim()`
  /// @param x_j the second parent, size `genome_dim()`
  /// @throws std::invalid_argument when a size is wrong
  [[nodiscard]] std::vector<double> vary(std::span<const double> x_i,
                                         std::span<const double> x_j,
                                         Rng& rng) const;

 protected:
  /// `vary(x_i, x_j)` (`ask()`: two parents per offspring, x_i then x_j; curiosity credits
  /// x_i).
  [[nodiscard]] std::vector<double> vary_parents(std::span<const std::span<const double>> parents,
                                                 Rng& rng) const override {
    return vary(parents[0], parents[1], rng);
  }

 private:
  IsoLineEmitterConfig config_;
};

}  // namespace ite::qd
