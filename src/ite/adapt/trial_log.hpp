#pragma once

// Internal to ite::adapt: the ask/tell protocol checks and the trace bookkeeping every adapter
// shares.

#include "ite/adapt/adapter.hpp"

namespace ite::adapt::detail {

/// The trials an adapter reserves memory for up front: its budget, at most this many (a GP of
/// n trials holds n^2 numbers; beyond this it grows as trials come, so a large budget that is
/// not used costs nothing).
inline constexpr int kMaxReservedTrials = 256;

/// min(max_trials, kMaxReservedTrials)
[[nodiscard]] inline int reserved_trials(int max_trials) {
  return max_trials < kMaxReservedTrials ? max_trials : kMaxReservedTrials;
}

/// @throws std::invalid_argument naming `where` if a proposal is pending or the budget is spent
void check_can_propose(const char* where, bool pending, int num_trials, int max_trials);

/// @throws std::invalid_argument naming `where` if no proposal is pending or `value` is not
///         finite
void check_can_observe(const char* where, bool pending, double value);

/// Appends a trial to `result.trace` with its best-so-far value and updates
/// `result.best_trial_index` (a later trial must be strictly better to become the best).
/// `stop_threshold` NaN means "no stop test" (stop_met false).
void append_trial(AdaptationResult& result,
                  Proposal proposal,
                  double observed,
                  double max_mean,
                  double stop_threshold);

}  // namespace ite::adapt::detail
