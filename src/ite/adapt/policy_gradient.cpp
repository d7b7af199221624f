#include "ite/adapt/policy_gradient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "ite/adapt/trial_log.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::adapt {

void PolicyGradientConfig::validate() const {
  const std::string prefix = "adapt::PolicyGradientConfig: ";
  if (max_trials < 1) {
    throw ConfigError(prefix + "max_trials = " + std::to_string(max_trials) + ", expected >= 1");
  }
  if (!(epsilon > 0.0 && epsilon <= 1.0)) {
    throw ConfigError(prefix + "epsilon = " + format_number(epsilon)
                      + ", expected a value in (0, 1]");
  }
  if (!std::isfinite(step_size) || step_size <= 0.0) {
    throw ConfigError(prefix + "step_size = " + format_number(step_size)
                      + ", expected a finite value > 0");
  }
  if (num_policies_per_iteration < 2) {
    throw ConfigError(prefix + "num_policies_per_iteration = "
                      + std::to_string(num_policies_per_iteration) + ", expected >= 2");
  }
}

PolicyGradient::PolicyGradient(const PolicyGradientConfig& config,
                               std::vector<double> start_policy,
                               Rng rng)
    : config_((config.validate(), config)), policy_(std::move(start_policy)), rng_(rng) {
  ITE_CHECK(!policy_.empty(), "PolicyGradient: the start policy is empty, expected >= 1 values");
  for (std::size_t j = 0; j < policy_.size(); ++j) {
    ITE_CHECK(policy_[j] >= 0.0 && policy_[j] <= 1.0,
              "PolicyGradient: start_policy[" + std::to_string(j)
                  + "] = " + format_number(policy_[j]) + ", expected in [0, 1]");
  }
  result_.trace.reserve(static_cast<std::size_t>(detail::reserved_trials(config_.max_trials)));
}

void PolicyGradient::start_iteration() {
  const auto t = static_cast<std::size_t>(config_.num_policies_per_iteration);
  signs_.assign(t, std::vector<int>(policy_.size(), 0));
  for (std::vector<int>& signs : signs_) {
    for (int& sign : signs) {
      sign = static_cast<int>(rng_.uniform_int(3)) - 1;
    }
  }
  scores_.clear();
}

void PolicyGradient::finish_iteration() {
  const std::size_t dim = policy_.size();
  std::vector<double> step(dim, 0.0);
  for (std::size_t j = 0; j < dim; ++j) {
    // average score of the policies with δ_j = −1, 0, +1
    std::array<double, 3> sum{};
    std::array<int, 3> count{};
    for (std::size_t k = 0; k < scores_.size(); ++k) {
      const int sign = signs_[k][j];
      const std::size_t group = sign < 0 ? 0 : (sign == 0 ? 1 : 2);
      sum[group] += scores_[k];
      ++count[group];
    }
    if (count[0] == 0 || count[2] == 0) {
      continue;  // no finite difference along j this iteration
    }
    const double minus = sum[0] / count[0];
    const double plus = sum[2] / count[2];
    const double zero = count[1] > 0 ? sum[1] / count[1] : -std::numeric_limits<double>::infinity();
    if (zero > plus && zero > minus) {
      continue;  // the unperturbed value is best: stay
    }
    step[j] = plus - minus;
  }
  double norm_squared = 0.0;
  for (const double a : step) {
    norm_squared += a * a;
  }
  if (norm_squared > 0.0) {
    const double scale = config_.step_size / std::sqrt(norm_squared);
    for (std::size_t j = 0; j < dim; ++j) {
      policy_[j] = std::clamp(policy_[j] + scale * step[j], 0.0, 1.0);
    }
  }
  ++num_iterations_;
  signs_.clear();
  scores_.clear();
}

Proposal PolicyGradient::propose() {
  detail::check_can_propose("PolicyGradient::propose", pending_.has_value(), num_trials(),
                            config_.max_trials);
  if (signs_.empty()) {
    start_iteration();
  }
  const std::vector<int>& signs = signs_[scores_.size()];
  std::vector<double> genome(policy_.size());
  for (std::size_t j = 0; j < genome.size(); ++j) {
    genome[j] = std::clamp(policy_[j] + config_.epsilon * signs[j], 0.0, 1.0);
  }
  Proposal proposal;
  proposal.genome = std::move(genome);
  pending_ = std::move(proposal);
  return *pending_;
}

void PolicyGradient::observe(double value) {
  detail::check_can_observe("PolicyGradient::observe", pending_.has_value(), value);
  detail::append_trial(result_, std::move(*pending_), value,
                       std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::quiet_NaN());
  pending_.reset();
  scores_.push_back(value);
  if (static_cast<int>(scores_.size()) == config_.num_policies_per_iteration) {
    finish_iteration();
  }
  if (should_stop()) {
    result_.stop_reason = StopReason::kBudgetExhausted;
  }
}

bool PolicyGradient::should_stop() const {
  return num_trials() >= config_.max_trials;
}

}  // namespace ite::adapt
