#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ite/gp/cholesky.hpp"
#include "ite/gp/gaussian_process.hpp"

namespace ite::adapt {

/// The GP posterior (Cully et al. 2015, Methods, "M-BOA") on a **fixed** set of m candidate
/// points, kept up to date incrementally as observations arrive, every observation being made at
/// one of the candidates (M-BOA only ever tests map entries).
///
/// With L the Cholesky factor of K + σ_n² I over the n observed points X, r = y − P(X), the
/// class keeps V = L⁻¹ K(X, C) (n × m, stored as m × n), β = L⁻¹ r, and for every candidate
///   μ(c)  = P(c) + Σⱼ Vⱼ(c) βⱼ,
///   σ²(c) = k(c, c) − Σⱼ Vⱼ(c)²,
/// which are GaussianProcess's μ = P + k(c)ᵀ(K + σ_n² I)⁻¹ r and σ² = k − k(c)ᵀ(K + σ_n² I)⁻¹ k(c).
/// Observation n at candidate x adds one row to L (gp::IncrementalCholesky, which checks the
/// pivot) with l = L⁻¹ k(X, x), one row to V, vₙ = (k(x, C) − Vᵀ l) / L(n, n), and
/// βₙ = (rₙ − l·β) / L(n, n); μ += βₙ vₙ and σ² −= vₙ². That is m new kernel values and O(m n)
/// work per observation; reading μ and σ² afterwards is free (no per-proposal prediction).
///
/// The same candidate may be observed more than once (independent noisy measurements, as in
/// gp::GaussianProcess); with σ_n² = 0 a repeat throws ite::NumericalError.
class CandidatePosterior {
 public:
  /// @param config kernel and noise; validated here
  /// @param candidates m × d candidate points, one per row (copied)
  /// @param priors size m, the prior mean P at each candidate (copied)
  /// @throws ite::ConfigError if `config` is invalid
  /// @throws std::invalid_argument if m = 0, d = 0, the sizes disagree or a value is not finite
  CandidatePosterior(const gp::GaussianProcessConfig& config,
                     Eigen::MatrixXd candidates,
                     Eigen::VectorXd priors);

  /// Reserves storage for `num_observations` observations (e.g. max_trials), so that V is not
  /// regrown (an m × n copy) while adding them.
  /// @throws std::invalid_argument if `num_observations` < 0
  void reserve(int num_observations);

  /// Adds the observation `value` at candidate `candidate_index` and updates μ and σ² of every
  /// candidate (O(m n)).
  /// @param candidate_index in [0, m)
  /// @param value the observed performance there
  /// @throws std::invalid_argument if the index is out of range or `value` is not finite
  /// @throws ite::NumericalError if K + σ_n² I would not be numerically positive definite (the
  ///         message names the candidate); the posterior is then unchanged
  void add_observation(std::int64_t candidate_index, double value);

  /// Removes every observation (the prior remains); keeps the reserved storage.
  void clear();

  /// @returns size m, μ at every candidate
  [[nodiscard]] const Eigen::VectorXd& mean() const { return mean_; }

  /// @returns size m, σ² ≥ 0 at every candidate (rounding below 0 clamped to 0); a copy
  [[nodiscard]] Eigen::VectorXd variance() const { return variance_.cwiseMax(0.0); }

  /// @param candidate_index in [0, m) (checked only by an assert)
  /// @returns σ² ≥ 0 at that candidate
  [[nodiscard]] double variance(std::int64_t candidate_index) const;

  /// @returns σ² at every candidate before clamping (may be very slightly negative)
  [[nodiscard]] const Eigen::VectorXd& raw_variance() const { return variance_; }

  [[nodiscard]] std::int64_t num_candidates() const { return candidates_.rows(); }

  [[nodiscard]] int input_dim() const { return static_cast<int>(candidates_.cols()); }

  [[nodiscard]] int num_observations() const { return static_cast<int>(observed_indices_.size()); }

  /// @returns the observed candidates, in order
  [[nodiscard]] const std::vector<std::int64_t>& observed_indices() const {
    return observed_indices_;
  }

  /// @returns the observed values, in order
  [[nodiscard]] const std::vector<double>& observed_values() const { return observed_values_; }

  [[nodiscard]] const Eigen::MatrixXd& candidates() const { return candidates_; }

  [[nodiscard]] const Eigen::VectorXd& priors() const { return priors_; }

  [[nodiscard]] const gp::GaussianProcessConfig& config() const { return config_; }

  /// @returns the Cholesky factor of K + σ_n² I over the observed points
  [[nodiscard]] const gp::IncrementalCholesky& cholesky() const { return cholesky_; }

 private:
  gp::GaussianProcessConfig config_;
  double prior_variance_{0.0};       // k(x, x)
  Eigen::MatrixXd candidates_;       // m × d
  Eigen::VectorXd priors_;           // m
  Eigen::VectorXd mean_;             // m, μ
  Eigen::VectorXd variance_;         // m, σ² before clamping
  Eigen::MatrixXd solved_;           // m × capacity: column j = row j of V = L⁻¹ K(X, C)
  Eigen::MatrixXd observed_points_;  // capacity × d
  Eigen::VectorXd beta_;             // capacity: β = L⁻¹ (y − P(X))
  Eigen::VectorXd cross_;            // workspace: k(X, x)
  Eigen::VectorXd step_;             // workspace: L(n, 0..n−1)
  gp::IncrementalCholesky cholesky_;
  std::vector<std::int64_t> observed_indices_;
  std::vector<double> observed_values_;
};

}  // namespace ite::adapt
