#include "ite/adapt/adapter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "ite/adapt/trial_log.hpp"
#include "ite/core/check.hpp"
#include "ite/core/number.hpp"

namespace ite::adapt {

const Trial& AdaptationResult::best() const {
  ITE_CHECK(best_trial_index >= 0 && best_trial_index < static_cast<int>(trace.size()),
            "AdaptationResult::best: no trial observed yet (" + std::to_string(trace.size())
                + " trials), expected at least one");
  return trace[static_cast<std::size_t>(best_trial_index)];
}

namespace detail {

void check_can_propose(const char* where, bool pending, int num_trials, int max_trials) {
  ITE_CHECK(!pending, std::string(where) + ": the proposal of trial " + std::to_string(num_trials)
                          + " is still waiting for its observation; call observe() first");
  ITE_CHECK(num_trials < max_trials, std::string(where) + ": " + std::to_string(num_trials)
                                         + " trials done, the budget (max_trials = "
                                         + std::to_string(max_trials) + ") is used up");
}

void check_can_observe(const char* where, bool pending, double value) {
  ITE_CHECK(pending, std::string(where)
                         + ": no proposal is waiting for an observation; call propose() first "
                           "(exactly one observation per proposal)");
  ITE_CHECK(std::isfinite(value), std::string(where) + ": value = " + format_number(value)
                                      + ", expected a finite performance");
}

void append_trial(AdaptationResult& result,
                  Proposal proposal,
                  double observed,
                  double max_mean,
                  double stop_threshold) {
  const bool improved = result.best_trial_index < 0 || observed > result.best().observed;
  const double best_observed = improved ? observed : result.best().observed;
  Trial trial{.proposal = std::move(proposal),
              .observed = observed,
              .best_observed = best_observed,
              .max_mean = max_mean,
              .stop_threshold = stop_threshold,
              .stop_met = !std::isnan(stop_threshold) && best_observed >= stop_threshold};
  result.trace.push_back(std::move(trial));
  if (improved) {
    result.best_trial_index = static_cast<int>(result.trace.size()) - 1;
  }
}

}  // namespace detail
}  // namespace ite::adapt
