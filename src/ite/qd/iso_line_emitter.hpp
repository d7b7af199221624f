#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/emitter.hpp"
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
class IsoLineEmitter final : public Emitter {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit IsoLineEmitter(IsoLineEmitterConfig config);

  [[nodiscard]] const IsoLineEmitterConfig& config() const { return config_; }

  [[nodiscard]] std::size_t genome_dim() const override { return config_.genome_dim; }

  /// Each gene `uniform01()`.
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// One `normal()` for the line step, then one `normal()` per gene for the isotropic step.
  /// Before clipping, the child is distributed as N(x_i, iso_stddev^2 I + line_stddev^2 d d^T)
  /// with d = x_j - x_i.
  /// @param x_i the first parent, size `genome_dim()`
  /// @param x_j the second parent, size `genome_dim()`
  /// @throws std::invalid_argument when a size is wrong
  [[nodiscard]] std::vector<double> vary(std::span<const double> x_i,
                                         std::span<const double> x_j,
                                         Rng& rng) const;

  /// Per offspring: x_i then x_j via `Archive::sample_elite`, then `vary()`.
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
  IsoLineEmitterConfig config_;
  ParentSelection selection_;
};

}  // namespace ite::qd
