#include "ite/adapt/posterior.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/gp/kernel.hpp"

namespace ite::adapt {
namespace {

// initial number of observation columns when the posterior first grows without a reserve()
constexpr Eigen::Index kMinCapacity = 8;

}  // namespace

CandidatePosterior::CandidatePosterior(const gp::GaussianProcessConfig& config,
                                       Eigen::MatrixXd candidates,
                                       Eigen::VectorXd priors)
    : config_(config), candidates_(std::move(candidates)), priors_(std::move(priors)) {
  config_.validate();
  ITE_CHECK(candidates_.rows() >= 1 && candidates_.cols() >= 1,
            "CandidatePosterior: candidates are " + std::to_string(candidates_.rows()) + " x "
                + std::to_string(candidates_.cols()) + ", expected at least 1 x 1");
  ITE_CHECK(priors_.size() == candidates_.rows(),
            "CandidatePosterior: " + std::to_string(priors_.size()) + " priors for "
                + std::to_string(candidates_.rows()) + " candidates, expected one per candidate");
  ITE_CHECK(candidates_.allFinite() && priors_.allFinite(),
            "CandidatePosterior: a candidate coordinate or prior is not finite, expected finite "
            "values");
  prior_variance_ = gp::prior_variance(config_.kernel);
  mean_ = priors_;
  variance_ = Eigen::VectorXd::Constant(candidates_.rows(), prior_variance_);
}

void CandidatePosterior::reserve(int num_observations) {
  ITE_CHECK(num_observations >= 0, "CandidatePosterior::reserve: num_observations = "
                                       + std::to_string(num_observations) + ", expected >= 0");
  if (num_observations > solved_.cols()) {
    solved_.conservativeResize(candidates_.rows(), num_observations);
    observed_points_.conservativeResize(num_observations, candidates_.cols());
    beta_.conservativeResize(num_observations);
  }
  cholesky_.reserve(num_observations);
  observed_indices_.reserve(static_cast<std::size_t>(num_observations));
  observed_values_.reserve(static_cast<std::size_t>(num_observations));
}

void CandidatePosterior::add_observation(std::int64_t candidate_index, double value) {
  ITE_CHECK(
      candidate_index >= 0 && candidate_index < num_candidates(),
      "CandidatePosterior::add_observation: candidate_index = " + std::to_string(candidate_index)
          + ", expected in [0, " + std::to_string(num_candidates()) + ")");
  ITE_CHECK(std::isfinite(value),
            "CandidatePosterior::add_observation: value = " + format_number(value)
                + " at candidate " + std::to_string(candidate_index) + ", expected finite");
  const int n = num_observations();

  // grow first (geometrically), so that a failure below leaves the posterior as it was
  if (n == solved_.cols()) {
    reserve(static_cast<int>(std::max<Eigen::Index>(2 * solved_.cols(), kMinCapacity)));
  }

  // the new row of K + σ_n² I, then of L (checked pivot; the factor is unchanged on failure)
  const Eigen::RowVectorXd x = candidates_.row(candidate_index);
  cross_.resize(n);
  if (n > 0) {
    gp::cross_covariance(config_.kernel, observed_points_.topRows(n), x, cross_);
  }
  try {
    cholesky_.add_row(cross_, prior_variance_ + config_.noise_variance);
  } catch (const NumericalError& error) {
    throw NumericalError(
        "CandidatePosterior::add_observation: observation " + std::to_string(n) + " at candidate "
        + std::to_string(candidate_index) + " makes K + noise_variance I (noise_variance = "
        + format_number(config_.noise_variance) + ") not positive definite: " + error.what());
  }
  step_.resize(n);
  for (int j = 0; j < n; ++j) {
    step_(j) = cholesky_.at(n, j);
  }
  const double pivot = cholesky_.at(n, n);
  const double inverse_pivot = 1.0 / pivot;

  // new row of V: (k(x, C) − Vᵀ l) / L(n, n), written straight into column n of solved_
  Eigen::Ref<Eigen::VectorXd> v = solved_.col(n);
  gp::cross_covariance(config_.kernel, candidates_, x, v);
  if (n > 0) {
    v.noalias() -= solved_.leftCols(n) * step_;
  }
  v *= inverse_pivot;

  // β_n = (r_n − l·β) / L(n, n); then μ += β_n v and σ² −= v²
  const double residual = value - priors_(candidate_index);
  const double beta = (residual - (n > 0 ? step_.dot(beta_.head(n)) : 0.0)) * inverse_pivot;
  beta_(n) = beta;
  mean_ += beta * v;
  variance_ -= v.cwiseAbs2();

  observed_points_.row(n) = x;
  observed_indices_.push_back(candidate_index);
  observed_values_.push_back(value);
}

void CandidatePosterior::clear() {
  cholesky_.clear();
  observed_indices_.clear();
  observed_values_.clear();
  mean_ = priors_;
  variance_.setConstant(prior_variance_);
}

double CandidatePosterior::variance(std::int64_t candidate_index) const {
  assert(candidate_index >= 0 && candidate_index < num_candidates());
  return std::max(0.0, variance_(candidate_index));
}

}  // namespace ite::adapt
