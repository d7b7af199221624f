#include "ite/gp/gaussian_process.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::gp {
namespace {

// rows of query points handled together in predict_all: a 256 × n cross-covariance block (40 kB
// for n = 20) stays in the L1/L2 cache through distances, kernel, mean and triangular solve
constexpr Eigen::Index kBlockRows = 256;

// initial number of sample rows when the GP first grows without a reserve()
constexpr Eigen::Index kMinCapacity = 8;

std::string format_point(const Eigen::Ref<const Eigen::VectorXd>& x) {
  std::string text(1, '(');
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (i > 0) {
      text += ", ";
    }
    text += format_number(x(i));
  }
  text += ')';
  return text;
}

}  // namespace

void GaussianProcessConfig::validate() const {
  gp::validate(kernel);
  if (!std::isfinite(noise_variance) || noise_variance < 0.0) {
    throw ConfigError("gp::GaussianProcessConfig: noise_variance = " + format_number(noise_variance)
                      + ", expected a finite value >= 0");
  }
}

GaussianProcess::GaussianProcess(const GaussianProcessConfig& config, int input_dim)
    : config_(config), input_dim_(input_dim) {
  config_.validate();
  ITE_CHECK(input_dim >= 1,
            "GaussianProcess: input_dim = " + std::to_string(input_dim) + ", expected >= 1");
  prior_variance_ = gp::prior_variance(config_.kernel);
}

void GaussianProcess::reserve(int num_samples) {
  ITE_CHECK(num_samples >= 0, "GaussianProcess::reserve: num_samples = "
                                  + std::to_string(num_samples) + ", expected >= 0");
  samples_.reserve(static_cast<std::size_t>(num_samples));
  cholesky_.reserve(num_samples);
  if (num_samples > points_.rows()) {
    points_.conservativeResize(num_samples, input_dim_);
    residuals_.conservativeResize(num_samples);
  }
}

void GaussianProcess::add_sample(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 double y,
                                 double prior_at_x) {
  ITE_CHECK(x.size() == input_dim_, "GaussianProcess::add_sample: point of size "
                                        + std::to_string(x.size()) + ", expected "
                                        + std::to_string(input_dim_));
  ITE_CHECK(x.allFinite(),
            "GaussianProcess::add_sample: point " + format_point(x) + " is not finite");
  ITE_CHECK(std::isfinite(y) && std::isfinite(prior_at_x),
            "GaussianProcess::add_sample: y = " + format_number(y)
                + ", prior = " + format_number(prior_at_x) + ", expected finite values");
  const int n = num_samples();

  // grow the storage first (geometrically) so that a failure below leaves the GP as it was
  if (n == points_.rows()) {
    const Eigen::Index rows = std::max<Eigen::Index>(2 * points_.rows(), kMinCapacity);
    points_.conservativeResize(rows, input_dim_);
    residuals_.conservativeResize(rows);
    samples_.reserve(static_cast<std::size_t>(rows));
  }

  // k(X, x): the new row of K, left of the diagonal
  cross_.resize(n);
  if (n > 0) {
    cross_covariance(config_.kernel, observed_points(), x.transpose(), cross_);
  }
  try {
    cholesky_.add_row(cross_, prior_variance_ + config_.noise_variance);
  } catch (const NumericalError& error) {
    throw NumericalError(
        "GaussianProcess::add_sample: observation " + std::to_string(n) + " at " + format_point(x)
        + " makes K + noise_variance I (noise_variance = " + format_number(config_.noise_variance)
        + ") not positive definite (a duplicate point without noise?): " + error.what());
  }

  points_.row(n) = x.transpose();
  residuals_(n) = y - prior_at_x;
  samples_.push_back(Sample{.x = x, .y = y, .prior = prior_at_x});
  alpha_ = cholesky_.solve(residuals_.head(n + 1));
}

Prediction GaussianProcess::predict(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    double prior_at_x) const {
  ITE_CHECK(x.size() == input_dim_, "GaussianProcess::predict: point of size "
                                        + std::to_string(x.size()) + ", expected "
                                        + std::to_string(input_dim_));
  ITE_CHECK(x.allFinite() && std::isfinite(prior_at_x),
            "GaussianProcess::predict: point " + format_point(x)
                + ", prior = " + format_number(prior_at_x) + ", expected finite values");
  const int n = num_samples();
  if (n == 0) {
    return Prediction{.mean = prior_at_x, .variance = prior_variance_};
  }
  Eigen::VectorXd k(n);
  cross_covariance(config_.kernel, observed_points(), x.transpose(), k);
  const Eigen::VectorXd v = cholesky_.solve_lower(k);
  // mathematically ≥ 0; rounding can push it slightly below when x is close to the data
  const double variance = std::max(0.0, prior_variance_ - v.squaredNorm());
  return Prediction{.mean = prior_at_x + k.dot(alpha_), .variance = variance};
}

void GaussianProcess::predict_all(const Eigen::Ref<const Eigen::MatrixXd>& points,
                                  const Eigen::Ref<const Eigen::VectorXd>& priors,
                                  Eigen::VectorXd& mean_out,
                                  Eigen::VectorXd& variance_out) const {
  ITE_CHECK(points.cols() == input_dim_, "GaussianProcess::predict_all: points have "
                                             + std::to_string(points.cols()) + " columns, expected "
                                             + std::to_string(input_dim_));
  ITE_CHECK(priors.size() == points.rows(),
            "GaussianProcess::predict_all: " + std::to_string(priors.size()) + " priors for "
                + std::to_string(points.rows()) + " points, expected one per point");
  if (!points.allFinite() || !priors.allFinite()) {
    Eigen::Index row = 0;
    while (points.row(row).allFinite() && std::isfinite(priors(row))) {
      ++row;
    }
    throw std::invalid_argument("GaussianProcess::predict_all: row " + std::to_string(row)
                                + ": point " + format_point(points.row(row).transpose())
                                + ", prior = " + format_number(priors(row))
                                + ", expected finite values");
  }
  const Eigen::Index num_points = points.rows();
  const int n = num_samples();
  if (mean_out.size() != num_points) {
    mean_out.resize(num_points);
  }
  if (variance_out.size() != num_points) {
    variance_out.resize(num_points);
  }
  if (n == 0) {
    mean_out = priors;
    variance_out.setConstant(prior_variance_);
    return;
  }

  const Eigen::Ref<const Eigen::MatrixXd> observed = observed_points();
  Eigen::MatrixXd block(std::min(kBlockRows, num_points), n);
  for (Eigen::Index first = 0; first < num_points; first += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, num_points - first);
    Eigen::Ref<Eigen::MatrixXd> k_block = block.topRows(rows);
    // k(x)ᵀ for each row's point, then μ = P + k(x)ᵀ α
    cross_covariance(config_.kernel, points.middleRows(first, rows), observed, k_block);
    mean_out.segment(first, rows).noalias() = k_block * alpha_;
    mean_out.segment(first, rows) += priors.segment(first, rows);
    // rows become (L⁻¹ k(x))ᵀ; σ² = k(x, x) − ‖L⁻¹ k(x)‖²
    cholesky_.solve_lower_rows_in_place(k_block);
    variance_out.segment(first, rows).setConstant(prior_variance_);
    for (int j = 0; j < n; ++j) {
      variance_out.segment(first, rows) -= k_block.col(j).cwiseAbs2();
    }
    variance_out.segment(first, rows) = variance_out.segment(first, rows).cwiseMax(0.0);
  }
}

void GaussianProcess::clear() {
  samples_.clear();
  cholesky_.clear();
  alpha_.resize(0);
}

Eigen::Ref<const Eigen::MatrixXd> GaussianProcess::observed_points() const {
  return points_.topRows(num_samples());
}

}  // namespace ite::gp
