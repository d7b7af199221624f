#include "ite/adapt/bo_params.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "ite/adapt/acquisition.hpp"
#include "ite/adapt/trial_log.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::adapt {
namespace {

[[noreturn]] void config_error(const std::string& field,
                               const std::string& value,
                               const char* expectation) {
  throw ConfigError("adapt::BoParamsConfig: " + field + " = " + value + ", expected "
                    + expectation);
}

void check_int(const char* field, int value, int minimum) {
  if (value < minimum) {
    config_error(field, std::to_string(value), minimum == 0 ? ">= 0" : ">= 1");
  }
}

}  // namespace

void BoParamsConfig::validate() const {
  check_int("genome_dim", genome_dim, 1);
  check_int("max_trials", max_trials, 1);
  if (!std::isfinite(ucb_kappa) || ucb_kappa < 0.0) {
    config_error("ucb_kappa", format_number(ucb_kappa), "a finite value >= 0");
  }
  if (!std::isfinite(noise_variance) || noise_variance <= 0.0) {
    config_error("noise_variance", format_number(noise_variance), "a finite value > 0");
  }
  try {
    gp::validate(kernel);
  } catch (const ConfigError& error) {
    throw ConfigError(std::string("adapt::BoParamsConfig: kernel: ") + error.what());
  }
  if (!std::isfinite(prior_mean)) {
    config_error("prior_mean", format_number(prior_mean), "a finite value");
  }
  check_int("num_random_candidates", num_random_candidates, 1);
  check_int("num_local_candidates", num_local_candidates, 0);
  if (!std::isfinite(local_stddev) || local_stddev <= 0.0) {
    config_error("local_stddev", format_number(local_stddev), "a finite value > 0");
  }
  if (!(refine_initial_step > 0.0 && refine_initial_step <= 1.0)) {
    config_error("refine_initial_step", format_number(refine_initial_step), "a value in (0, 1]");
  }
  check_int("refine_num_steps", refine_num_steps, 0);
  check_int("refine_max_sweeps", refine_max_sweeps, 1);
  if (stop_value && !std::isfinite(*stop_value)) {
    config_error("stop_value", format_number(*stop_value), "a finite value");
  }
}

BoParams::BoParams(const BoParamsConfig& config, Rng rng, std::optional<std::vector<double>> start)
    : config_((config.validate(), config)),
      rng_(rng),
      start_(std::move(start)),
      gp_(gp::GaussianProcessConfig{.kernel = config_.kernel,
                                    .noise_variance = config_.noise_variance},
          config_.genome_dim) {
  if (start_) {
    ITE_CHECK(static_cast<int>(start_->size()) == config_.genome_dim,
              "BoParams: start has " + std::to_string(start_->size()) + " values, expected "
                  + std::to_string(config_.genome_dim) + " (genome_dim)");
    for (std::size_t j = 0; j < start_->size(); ++j) {
      const double value = (*start_)[j];
      ITE_CHECK(value >= 0.0 && value <= 1.0, "BoParams: start[" + std::to_string(j) + "] = "
                                                  + format_number(value) + ", expected in [0, 1]");
    }
  }
  gp_.reserve(detail::reserved_trials(config_.max_trials));
  result_.trace.reserve(static_cast<std::size_t>(detail::reserved_trials(config_.max_trials)));
}

std::pair<Eigen::Index, double> BoParams::best_ucb(const Eigen::MatrixXd& points) {
  const Eigen::VectorXd priors = Eigen::VectorXd::Constant(points.rows(), config_.prior_mean);
  gp_.predict_all(points, priors, mean_work_, variance_work_);
  const UcbChoice choice = ucb_argmax(mean_work_, variance_work_, config_.ucb_kappa);
  return {choice.index, choice.ucb};
}

Proposal BoParams::propose() {
  detail::check_can_propose("BoParams::propose", pending_.has_value(), num_trials(),
                            config_.max_trials);
  const Eigen::Index dim = config_.genome_dim;
  Eigen::VectorXd x(dim);
  if (num_trials() == 0 && start_) {
    x = Eigen::Map<const Eigen::VectorXd>(start_->data(), dim);
  } else {
    // 1. random candidates, then candidates around the best observed controller
    const bool have_data = num_trials() > 0;
    const Eigen::Index num_local = have_data ? config_.num_local_candidates : 0;
    Eigen::MatrixXd candidates(config_.num_random_candidates + num_local, dim);
    for (Eigen::Index i = 0; i < config_.num_random_candidates; ++i) {
      for (Eigen::Index j = 0; j < dim; ++j) {
        candidates(i, j) = rng_.uniform01();
      }
    }
    if (have_data) {
      const std::vector<double>& best = result_.best().proposal.genome;
      for (Eigen::Index i = config_.num_random_candidates; i < candidates.rows(); ++i) {
        for (Eigen::Index j = 0; j < dim; ++j) {
          const double value =
              best[static_cast<std::size_t>(j)] + config_.local_stddev * rng_.normal();
          candidates(i, j) = std::clamp(value, 0.0, 1.0);
        }
      }
    }
    const auto [start_row, start_ucb] = best_ucb(candidates);
    x = candidates.row(start_row).transpose();
    double ucb = start_ucb;

    // 2. coordinate refinement on a halving step (the UCB is flat without data: skip)
    double step = config_.refine_initial_step;
    Eigen::MatrixXd neighbours(2 * dim, dim);
    for (int s = 0; have_data && s < config_.refine_num_steps; ++s) {
      for (int sweep = 0; sweep < config_.refine_max_sweeps; ++sweep) {
        for (Eigen::Index j = 0; j < dim; ++j) {
          neighbours.row(2 * j) = x.transpose();
          neighbours(2 * j, j) = std::min(1.0, x(j) + step);
          neighbours.row(2 * j + 1) = x.transpose();
          neighbours(2 * j + 1, j) = std::max(0.0, x(j) - step);
        }
        const auto [row, value] = best_ucb(neighbours);
        if (!(value > ucb)) {
          break;
        }
        x = neighbours.row(row).transpose();
        ucb = value;
      }
      step *= 0.5;
    }
  }
  const gp::Prediction prediction = gp_.predict(x, config_.prior_mean);
  const double stddev = std::sqrt(prediction.variance);
  pending_ = Proposal{.entry_index = kNoEntry,
                      .cell_index = kNoEntry,
                      .genome = std::vector<double>(x.data(), x.data() + x.size()),
                      .descriptor = {},
                      .prior = config_.prior_mean,
                      .mean = prediction.mean,
                      .stddev = stddev,
                      .ucb = prediction.mean + config_.ucb_kappa * stddev};
  return *pending_;
}

void BoParams::observe(double value) {
  detail::check_can_observe("BoParams::observe", pending_.has_value(), value);
  const Eigen::Map<const Eigen::VectorXd> x(pending_->genome.data(), config_.genome_dim);
  gp_.add_sample(x, value, config_.prior_mean);
  detail::append_trial(result_, std::move(*pending_), value,
                       std::numeric_limits<double>::quiet_NaN(),
                       config_.stop_value ? *config_.stop_value
                                          : std::numeric_limits<double>::quiet_NaN());
  pending_.reset();
  if (config_.stop_value && result_.best().observed >= *config_.stop_value) {
    result_.stop_reason = StopReason::kCriterionMet;
  } else if (num_trials() >= config_.max_trials) {
    result_.stop_reason = StopReason::kBudgetExhausted;
  }
}

bool BoParams::should_stop() const {
  return result_.stop_reason != StopReason::kRunning;
}

}  // namespace ite::adapt
