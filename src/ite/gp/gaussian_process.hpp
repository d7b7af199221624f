#pragma once

#include <vector>

#include <Eigen/Core>

#include "ite/gp/cholesky.hpp"
#include "ite/gp/kernel.hpp"

namespace ite::gp {

/// Configuration of the GP (defaults = Cully et al. 2015, Methods, "M-BOA": Matérn 5/2 with
/// ℓ = 0.4 and σ_f² = 1, noise σ_n² = 0.001; no hyper-parameter fitting).
struct GaussianProcessConfig {
  Kernel kernel{Matern52{.length_scale = 0.4, .signal_variance = 1.0}};
  double noise_variance{0.001};  ///< σ_n², observation noise in squared performance units; ≥ 0

  /// @throws ite::ConfigError naming the field, its value and the constraint (the kernel's
  ///         parameters finite and > 0; noise_variance finite and ≥ 0)
  void validate() const;
};

/// The posterior at one point. `variance` is that of the latent performance f(x) (no σ_n²).
struct Prediction {
  double mean{0.0};      ///< μ(x), in performance units
  double variance{0.0};  ///< σ²(x) ≥ 0, in squared performance units
};

/// One observation: everything needed to rebuild the GP (its serialisable state).
struct Sample {
  Eigen::VectorXd x;  ///< the tested point (e.g. the raw behaviour descriptor), size input_dim
  double y{0.0};      ///< the observed performance
  double prior{0.0};  ///< the prior mean P(x) the caller looked up (e.g. the map entry's fitness)
};

/// Gaussian process on residuals around a caller-supplied prior mean (Cully et al. 2015, Methods,
/// "M-BOA"): with K = k(X, X), r = y − P(X) and α = (K + σ_n² I)⁻¹ r,
///   μ(x)  = P(x) + k(x)ᵀ α,
///   σ²(x) = k(x, x) − k(x)ᵀ (K + σ_n² I)⁻¹ k(x).
/// The GP never looks the prior up itself: the caller passes P(x), found by the map entry's cell
/// index, with every sample and query (no floating-point keys).
///
/// Each `add_sample` extends the Cholesky factor of K + σ_n² I by one row (O(n²)) and re-solves α
/// (O(n²)). The same point may be added more than once: with σ_n² > 0 the matrix stays positive
/// definite and the GP treats the repeats as independent noisy measurements (two samples at the
/// same x act like one sample of their mean y with noise σ_n²/2). With σ_n² = 0 an exact duplicate
/// throws ite::NumericalError.
///
/// The predictions depend only on the set of samples, not on their order (up to rounding).
/// Not synchronised: concurrent `const` calls are safe, concurrent `add_sample` calls are not.
class GaussianProcess {
 public:
  /// @param config the kernel and noise; validated here
  /// @param input_dim d, the dimension of the points (6 for the hexapod's duty-factor descriptor)
  /// @throws ite::ConfigError if `config` is invalid
  /// @throws std::invalid_argument if `input_dim` < 1
  GaussianProcess(const GaussianProcessConfig& config, int input_dim);

  /// Reserves storage for `num_samples` samples (e.g. the maximum number of trials), so that
  /// the point matrix and the Cholesky factor are not regrown while adding them.
  /// @param num_samples the number of samples to make room for
  /// @throws std::invalid_argument if `num_samples` < 0
  void reserve(int num_samples);

  /// Adds an observation.
  /// @param x the tested point, size input_dim
  /// @param y the observed performance at x
  /// @param prior_at_x the prior mean P(x) (the map's fitness for the entry at x)
  /// @throws std::invalid_argument if `x` has the wrong size or `x`, `y` or `prior_at_x` is not
  ///         finite
  /// @throws ite::NumericalError if K + σ_n² I would not be numerically positive definite (e.g.
  ///         σ_n² = 0 and x duplicates a sample); the message names the observation index. The GP
  ///         is then unchanged.
  void add_sample(const Eigen::Ref<const Eigen::VectorXd>& x, double y, double prior_at_x);

  /// @param x the query point, size input_dim
  /// @param prior_at_x the prior mean P(x)
  /// @returns μ(x) and σ²(x); a variance that rounding makes negative (it is mathematically ≥ 0)
  ///          is returned as 0
  /// @throws std::invalid_argument if `x` has the wrong size or `x` or `prior_at_x` is not finite
  [[nodiscard]] Prediction predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   double prior_at_x) const;

  /// Batched `predict` for many points at once, e.g. all 15,625 map entries: one cross-covariance
  /// block and one triangular solve for all of them, processed in cache-sized blocks of rows.
  /// Allocates one block-sized buffer per call (not per point); `mean_out` and `variance_out` are
  /// resized only if their size differs. Same clamping of the variance as `predict`.
  /// @param points m × input_dim, one query point per row
  /// @param priors size m, the prior mean P at each row's point
  /// @param mean_out set to size m: μ at each point
  /// @param variance_out set to size m: σ² ≥ 0 at each point
  /// @throws std::invalid_argument if the shapes do not match or a point or prior is not finite
  ///         (the message names the first such row)
  void predict_all(const Eigen::Ref<const Eigen::MatrixXd>& points,
                   const Eigen::Ref<const Eigen::VectorXd>& priors,
                   Eigen::VectorXd& mean_out,
                   Eigen::VectorXd& variance_out) const;

  /// Removes every sample (the prior remains); keeps the reserved storage.
  void clear();

  /// @returns the number of samples added since construction or the last `clear()`
  [[nodiscard]] int num_samples() const { return static_cast<int>(samples_.size()); }

  /// @returns the samples in the order they were added; re-adding them (in any order) to a GP
  ///          with the same configuration rebuilds the same predictions
  [[nodiscard]] const std::vector<Sample>& samples() const { return samples_; }

  [[nodiscard]] int input_dim() const { return input_dim_; }

  [[nodiscard]] const GaussianProcessConfig& config() const { return config_; }

  /// @returns α = (K + σ_n² I)⁻¹ (y − P(X)), size num_samples()
  [[nodiscard]] const Eigen::VectorXd& alpha() const { return alpha_; }

  /// @returns the Cholesky factor of K + σ_n² I
  [[nodiscard]] const IncrementalCholesky& cholesky() const { return cholesky_; }

 private:
  // the observed points as rows, in the first num_samples() rows of points_
  [[nodiscard]] Eigen::Ref<const Eigen::MatrixXd> observed_points() const;

  GaussianProcessConfig config_;
  int input_dim_{0};
  double prior_variance_{0.0};  // k(x, x)
  std::vector<Sample> samples_;
  Eigen::MatrixXd points_;     // capacity × input_dim, grown geometrically
  Eigen::VectorXd residuals_;  // y − P(X), first num_samples() entries used
  Eigen::VectorXd alpha_;      // (K + σ_n² I)⁻¹ (y − P(X))
  Eigen::VectorXd cross_;      // workspace for add_sample: k(X, x)
  IncrementalCholesky cholesky_;
};

}  // namespace ite::gp
