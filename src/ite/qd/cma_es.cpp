#include "ite/qd/cma_es.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"
#include "ite/qd/state_text.hpp"

namespace ite::qd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> to_vector(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  // column-major, as Eigen stores it
  return {m.data(), m.data() + m.size()};
}

}  // namespace

void CmaEsConfig::validate() const {
  if (dim < 1) {
    throw ConfigError("cma_es.dim = 0, expected >= 1");
  }
  if (lambda == 1) {
    throw ConfigError("cma_es.lambda = 1, expected 0 (the default 4 + floor(3 ln n)) or >= 2");
  }
  if (!std::isfinite(sigma0) || sigma0 <= 0.0) {
    throw ConfigError("cma_es.sigma0 = " + format_number(sigma0)
                      + ", expected a finite step size > 0");
  }
  const auto non_negative = [](const char* name, double v) {
    if (!std::isfinite(v) || v < 0.0) {
      throw ConfigError(std::string("cma_es.") + name + " = " + format_number(v)
                        + ", expected a finite value >= 0 (0: off)");
    }
  };
  non_negative("tol_x", tol_x);
  non_negative("tol_fun", tol_fun);
  non_negative("max_condition", max_condition);
}

const char* to_string(CmaEsStop stop) {
  switch (stop) {
    case CmaEsStop::kTolX:
      return "tol_x";
    case CmaEsStop::kTolFun:
      return "tol_fun";
    case CmaEsStop::kConditionCov:
      return "condition_cov";
    case CmaEsStop::kNoEffectCoord:
      return "no_effect_coord";
    case CmaEsStop::kNoImprovement:
      return "no_improvement";
    case CmaEsStop::kNumerical:
      return "numerical";
  }
  return "?";
}

CmaEs::CmaEs(CmaEsConfig config, const Eigen::Ref<const Eigen::VectorXd>& mean)
    : config_((config.validate(), config)) {
  const auto n = static_cast<double>(config_.dim);
  lambda_ = config_.lambda != 0
                ? config_.lambda
                : 4 + static_cast<std::size_t>(std::floor(3.0 * std::log(n)));
  expected_norm_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  reset(mean);
}

void CmaEs::reset(const Eigen::Ref<const Eigen::VectorXd>& mean) {
  const auto n = static_cast<Eigen::Index>(config_.dim);
  ITE_CHECK(mean.size() == n, "CmaEs: the mean has " + std::to_string(mean.size())
                                  + " entries, expected " + std::to_string(config_.dim));
  ITE_CHECK(mean.allFinite(), "CmaEs: the mean has a non-finite entry");
  mean_ = mean;
  sigma_ = config_.sigma0;
  C_ = Eigen::MatrixXd::Identity(n, n);
  B_ = Eigen::MatrixXd::Identity(n, n);
  D_ = Eigen::VectorXd::Ones(n);
  p_sigma_ = Eigen::VectorXd::Zero(n);
  p_c_ = Eigen::VectorXd::Zero(n);
  generation_ = 0;
  eigen_generation_ = 0;
  best_value_ = kInf;
  best_generation_ = 0;
  numerical_failure_ = false;
  recent_best_.clear();
  last_values_.clear();
}

CmaEs::Weights CmaEs::weights(std::size_t k) const {
  Weights p;
  p.w.resize(k);
  const double top = k == mu() ? std::log((static_cast<double>(lambda_) + 1.0) / 2.0)
                               : std::log(static_cast<double>(k) + 0.5);
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    p.w[i] = top - std::log(static_cast<double>(i + 1));
    sum += p.w[i];
  }
  double sum_squares = 0.0;
  for (double& w : p.w) {
    w /= sum;
    sum_squares += w * w;
  }
  const auto n = static_cast<double>(config_.dim);
  const double mu_eff = 1.0 / sum_squares;
  p.mu_eff = mu_eff;
  p.c_sigma = (mu_eff + 2.0) / (n + mu_eff + 5.0);
  p.d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff - 1.0) / (n + 1.0)) - 1.0) + p.c_sigma;
  p.c_c = (4.0 + mu_eff / n) / (n + 4.0 + 2.0 * mu_eff / n);
  p.c_1 = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff);
  p.c_mu = std::min(1.0 - p.c_1,
                    2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((n + 2.0) * (n + 2.0) + mu_eff));
  return p;
}

std::size_t CmaEs::tol_fun_window() const {
  return 10 + static_cast<std::size_t>(std::ceil(30.0 * static_cast<double>(config_.dim)
                                                 / static_cast<double>(lambda_)));
}

std::size_t CmaEs::stall_window() const {
  if (config_.stall_generations != 0) {
    return config_.stall_generations;
  }
  return 120 + static_cast<std::size_t>(std::ceil(30.0 * static_cast<double>(config_.dim)
                                                  / static_cast<double>(lambda_)));
}

Eigen::VectorXd CmaEs::sample(Rng& rng) const {
  Eigen::VectorXd z(mean_.size());
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    z[i] = rng.normal();
  }
  const Eigen::VectorXd y = B_ * D_.cwiseProduct(z);
  return mean_ + sigma_ * y;
}

std::vector<Eigen::VectorXd> CmaEs::ask(Rng& rng) const {
  std::vector<Eigen::VectorXd> samples;
  samples.reserve(lambda_);
  for (std::size_t k = 0; k < lambda_; ++k) {
    samples.push_back(sample(rng));
  }
  return samples;
}

void CmaEs::tell(const std::vector<Eigen::VectorXd>& parents, std::span<const double> values) {
  const std::size_t k = parents.size();
  ITE_CHECK(k >= 1, "CmaEs::tell: 0 parents, expected at least one");
  ITE_CHECK(values.empty() || values.size() == k,
            "CmaEs::tell: " + std::to_string(values.size()) + " values for "
                + std::to_string(k) + " parents, expected none or one each");
  for (const Eigen::VectorXd& x : parents) {
    ITE_CHECK(x.size() == mean_.size() && x.allFinite(),
              "CmaEs::tell: a parent has " + std::to_string(x.size())
                  + " entries or a non-finite one, expected " + std::to_string(config_.dim)
                  + " finite values");
  }
  for (double v : values) {
    ITE_CHECK(std::isfinite(v), "CmaEs::tell: the value " + format_number(v) + " is not finite");
  }
  const Weights p = weights(k);
  const auto n = static_cast<double>(config_.dim);

  // recombination: y_w = sum w_i (x_i - m) / sigma
  std::vector<Eigen::VectorXd> y(k);
  Eigen::VectorXd y_w = Eigen::VectorXd::Zero(mean_.size());
  for (std::size_t i = 0; i < k; ++i) {
    y[i] = (parents[i] - mean_) / sigma_;
    y_w += p.w[i] * y[i];
  }
  mean_ += sigma_ * y_w;

  // step-size path and cumulative step-size adaptation
  const Eigen::VectorXd c_inv_sqrt_y = B_ * (B_.transpose() * y_w).cwiseQuotient(D_);
  p_sigma_ = (1.0 - p.c_sigma) * p_sigma_
             + std::sqrt(p.c_sigma * (2.0 - p.c_sigma) * p.mu_eff) * c_inv_sqrt_y;
  ++generation_;
  const double p_sigma_norm = p_sigma_.norm();
  const double correction =
      std::sqrt(1.0 - std::pow(1.0 - p.c_sigma, 2.0 * static_cast<double>(generation_)));
  const bool h_sigma =
      p_sigma_norm / correction < (1.4 + 2.0 / (n + 1.0)) * expected_norm_;

  // covariance path and rank-one + rank-mu update
  p_c_ = (1.0 - p.c_c) * p_c_
         + (h_sigma ? std::sqrt(p.c_c * (2.0 - p.c_c) * p.mu_eff) : 0.0) * y_w;
  const double delta_h = h_sigma ? 0.0 : p.c_c * (2.0 - p.c_c);
  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(mean_.size(), mean_.size());
  for (std::size_t i = 0; i < k; ++i) {
    rank_mu.noalias() += p.w[i] * (y[i] * y[i].transpose());
  }
  C_ = (1.0 - p.c_1 - p.c_mu + p.c_1 * delta_h) * C_ + p.c_1 * (p_c_ * p_c_.transpose())
       + p.c_mu * rank_mu;
  sigma_ *= std::exp((p.c_sigma / p.d_sigma) * (p_sigma_norm / expected_norm_ - 1.0));

  const Weights standard = weights(std::max<std::size_t>(mu(), 1));
  const double interval =
      static_cast<double>(lambda_) / (standard.c_1 + standard.c_mu) / n / 10.0;
  if (static_cast<double>(generation_ - eigen_generation_) >= interval) {
    update_eigen();
  }
  if (!std::isfinite(sigma_) || !mean_.allFinite() || !C_.allFinite()) {
    numerical_failure_ = true;
  }

  if (!values.empty()) {
    const double best = *std::min_element(values.begin(), values.end());
    if (best < best_value_) {
      best_value_ = best;
      best_generation_ = generation_;
    }
    recent_best_.push_back(best);
    if (recent_best_.size() > tol_fun_window()) {
      recent_best_.erase(recent_best_.begin());
    }
    last_values_.assign(values.begin(), values.end());
  }
}

void CmaEs::tell_ranked(const std::vector<Eigen::VectorXd>& samples,
                        std::span<const double> values) {
  ITE_CHECK(samples.size() == values.size() && samples.size() >= 2,
            "CmaEs::tell_ranked: " + std::to_string(samples.size()) + " samples and "
                + std::to_string(values.size()) + " values, expected as many of each (>= 2)");
  std::vector<std::size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  const std::size_t k = std::min(mu(), samples.size());
  std::vector<Eigen::VectorXd> parents;
  std::vector<double> parent_values;
  for (std::size_t i = 0; i < k; ++i) {
    parents.push_back(samples[order[i]]);
    parent_values.push_back(values[order[i]]);
  }
  // the TolFun range covers the whole generation, not only its parents
  tell(parents, parent_values);
  last_values_.assign(values.begin(), values.end());
}

void CmaEs::update_eigen() {
  eigen_generation_ = generation_;
  if (!C_.allFinite()) {
    numerical_failure_ = true;
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(C_);
  if (solver.info() != Eigen::Success || solver.eigenvalues().minCoeff() <= 0.0) {
    numerical_failure_ = true;
    return;
  }
  B_ = solver.eigenvectors();
  D_ = solver.eigenvalues().cwiseSqrt();
}

double CmaEs::condition_number() const {
  const double ratio = D_.maxCoeff() / D_.minCoeff();
  return ratio * ratio;
}

std::optional<CmaEsStop> CmaEs::stop_reason() const {
  const Eigen::VectorXd stddev = sigma_ * C_.diagonal().cwiseMax(0.0).cwiseSqrt();
  if (config_.tol_x > 0.0 && (stddev.array() < config_.tol_x).all()
      && ((sigma_ * p_c_.array().abs()) < config_.tol_x).all()) {
    return CmaEsStop::kTolX;
  }
  if (config_.tol_fun > 0.0 && recent_best_.size() >= tol_fun_window()) {
    double lo = kInf;
    double hi = -kInf;
    for (double v : recent_best_) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    for (double v : last_values_) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (hi - lo < config_.tol_fun) {
      return CmaEsStop::kTolFun;
    }
  }
  if (config_.max_condition > 0.0 && condition_number() > config_.max_condition) {
    return CmaEsStop::kConditionCov;
  }
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    if (mean_[i] + 0.2 * stddev[i] == mean_[i]) {
      return CmaEsStop::kNoEffectCoord;
    }
  }
  if (std::isfinite(best_value_) && generation_ - best_generation_ >= stall_window()) {
    return CmaEsStop::kNoImprovement;
  }
  if (numerical_failure_ || !std::isfinite(sigma_)) {
    return CmaEsStop::kNumerical;
  }
  return std::nullopt;
}

std::string CmaEs::state() const {
  detail::StateWriter w;
  w.tag("cma_es");
  w.u64(1);  // layout version
  w.u64(config_.dim);
  w.u64(lambda_);
  w.reals(to_vector(mean_));
  w.real(sigma_);
  w.reals(to_vector(C_));
  w.reals(to_vector(B_));
  w.reals(to_vector(D_));
  w.reals(to_vector(p_sigma_));
  w.reals(to_vector(p_c_));
  w.u64(generation_);
  w.u64(eigen_generation_);
  w.real(best_value_);
  w.u64(best_generation_);
  w.u64(numerical_failure_ ? 1 : 0);
  w.reals(recent_best_);
  w.reals(last_values_);
  return w.str();
}

void CmaEs::restore_state(const std::string& text) {
  detail::StateReader r(text, "CmaEs::restore_state");
  r.expect("cma_es");
  const std::uint64_t version = r.u64();
  ITE_CHECK(version == 1, "CmaEs::restore_state: layout version " + std::to_string(version)
                              + ", expected 1");
  const std::uint64_t dim = r.u64();
  const std::uint64_t lambda = r.u64();
  ITE_CHECK(dim == config_.dim && lambda == lambda_,
            "CmaEs::restore_state: the state is of dim " + std::to_string(dim) + ", lambda "
                + std::to_string(lambda) + "; expected " + std::to_string(config_.dim) + ", "
                + std::to_string(lambda_));
  const auto n = static_cast<Eigen::Index>(dim);
  const auto nn = static_cast<std::size_t>(dim * dim);
  const std::vector<double> mean = r.reals(dim);
  const double sigma = r.real();
  const std::vector<double> c = r.reals(nn);
  const std::vector<double> b = r.reals(nn);
  const std::vector<double> d = r.reals(dim);
  const std::vector<double> p_sigma = r.reals(dim);
  const std::vector<double> p_c = r.reals(dim);
  const std::uint64_t generation = r.u64();
  const std::uint64_t eigen_generation = r.u64();
  const double best_value = r.real();
  const std::uint64_t best_generation = r.u64();
  const std::uint64_t failure = r.u64();
  std::vector<double> recent_best = r.reals();
  std::vector<double> last_values = r.reals();
  r.finish();
  mean_ = Eigen::Map<const Eigen::VectorXd>(mean.data(), n);
  sigma_ = sigma;
  C_ = Eigen::Map<const Eigen::MatrixXd>(c.data(), n, n);
  B_ = Eigen::Map<const Eigen::MatrixXd>(b.data(), n, n);
  D_ = Eigen::Map<const Eigen::VectorXd>(d.data(), n);
  p_sigma_ = Eigen::Map<const Eigen::VectorXd>(p_sigma.data(), n);
  p_c_ = Eigen::Map<const Eigen::VectorXd>(p_c.data(), n);
  generation_ = generation;
  eigen_generation_ = eigen_generation;
  best_value_ = best_value;
  best_generation_ = best_generation;
  numerical_failure_ = failure != 0;
  recent_best_ = std::move(recent_best);
  last_values_ = std::move(last_values);
}

}  // namespace ite::qd
