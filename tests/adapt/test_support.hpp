#pragma once

// Test helpers for ite::adapt: fixed-seed data, repertoires, and an independent dense GP
// reference written from the paper's formulas (not the library's GP, kernel or Cholesky).

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "ite/adapt/repertoire.hpp"

namespace ite::adapt::test_support {

/// Uniform doubles in [0, 1) from a fixed-seed mt19937_64 with our own transform (53 bits).
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}

  double next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  double next(double low, double high) { return low + (high - low) * next(); }

 private:
  std::mt19937_64 engine_;
};

/// n entries with uniform descriptors in [0, 1]^dim, uniform priors in [0, 2.5), genomes of
/// `genome_dim` uniform values and cell indices 3 i + 1 (distinct, not the entry index).
inline Repertoire random_repertoire(int n, int dim, std::uint64_t seed, int genome_dim = 4) {
  Uniform uniform(seed);
  Eigen::MatrixXd descriptors(n, dim);
  Eigen::VectorXd priors(n);
  Repertoire::GenomeMatrix genomes(n, genome_dim);
  std::vector<std::int64_t> cells(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < dim; ++k) {
      descriptors(i, k) = uniform.next();
    }
    priors(i) = uniform.next(0.0, 2.5);
    for (int k = 0; k < genome_dim; ++k) {
      genomes(i, k) = uniform.next();
    }
    cells[static_cast<std::size_t>(i)] = 3 * static_cast<std::int64_t>(i) + 1;
  }
  return {descriptors, priors, genomes, cells};
}

/// A repertoire of 1-D points with the given positions and priors (no genomes).
inline Repertoire line_repertoire(const std::vector<double>& positions,
                                  const std::vector<double>& priors) {
  const auto n = static_cast<Eigen::Index>(positions.size());
  Eigen::MatrixXd descriptors(n, 1);
  Eigen::VectorXd prior_vector(n);
  std::vector<std::int64_t> cells;
  for (Eigen::Index i = 0; i < n; ++i) {
    descriptors(i, 0) = positions[static_cast<std::size_t>(i)];
    prior_vector(i) = priors[static_cast<std::size_t>(i)];
    cells.push_back(i);
  }
  return {descriptors, prior_vector, Repertoire::GenomeMatrix(n, 0), cells};
}

/// The test's own Matérn 5/2, from k = σ_f² (1 + √5 r/ℓ + 5r²/(3ℓ²)) exp(−√5 r/ℓ).
inline double matern52(const Eigen::VectorXd& a,
                       const Eigen::VectorXd& b,
                       double length_scale,
                       double signal_variance) {
  const double r = (a - b).norm();
  const double s = std::sqrt(5.0) * r / length_scale;
  return signal_variance * (1.0 + s + 5.0 * r * r / (3.0 * length_scale * length_scale))
         * std::exp(-s);
}

/// Dense posterior over all entries: μ = P + kᵀ (K + σ_n² I)⁻¹ (y − P(X)),
/// σ² = k(x,x) − kᵀ (K + σ_n² I)⁻¹ k, solved with a full-pivot LU.
struct DensePosterior {
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
};

inline DensePosterior dense_posterior(const Eigen::MatrixXd& points,
                                      const Eigen::VectorXd& priors,
                                      const std::vector<std::int64_t>& observed,
                                      const std::vector<double>& values,
                                      double length_scale,
                                      double signal_variance,
                                      double noise_variance) {
  const auto m = points.rows();
  const auto n = static_cast<Eigen::Index>(observed.size());
  DensePosterior out{priors, Eigen::VectorXd::Constant(m, signal_variance)};
  if (n == 0) {
    return out;
  }
  Eigen::MatrixXd gram(n, n);
  Eigen::VectorXd residuals(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd xi = points.row(observed[static_cast<std::size_t>(i)]).transpose();
    for (Eigen::Index j = 0; j < n; ++j) {
      const Eigen::VectorXd xj = points.row(observed[static_cast<std::size_t>(j)]).transpose();
      gram(i, j) = matern52(xi, xj, length_scale, signal_variance);
    }
    gram(i, i) += noise_variance;
    residuals(i) =
        values[static_cast<std::size_t>(i)] - priors(observed[static_cast<std::size_t>(i)]);
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(gram);
  const Eigen::VectorXd alpha = lu.solve(residuals);
  for (Eigen::Index c = 0; c < m; ++c) {
    const Eigen::VectorXd x = points.row(c).transpose();
    Eigen::VectorXd k(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      k(i) = matern52(x, points.row(observed[static_cast<std::size_t>(i)]).transpose(),
                      length_scale, signal_variance);
    }
    out.mean(c) = priors(c) + k.dot(alpha);
    out.variance(c) = signal_variance - k.dot(lu.solve(k));
  }
  return out;
}

/// The brute-force UCB argmax over a dense posterior (lowest index on ties).
inline Eigen::Index brute_force_argmax(const DensePosterior& posterior, double kappa) {
  Eigen::Index best = 0;
  double best_ucb = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < posterior.mean.size(); ++i) {
    const double ucb = posterior.mean(i) + kappa * std::sqrt(std::max(0.0, posterior.variance(i)));
    if (ucb > best_ucb) {
      best_ucb = ucb;
      best = i;
    }
  }
  return best;
}

}  // namespace ite::adapt::test_support
