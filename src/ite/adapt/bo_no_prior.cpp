#include "ite/adapt/bo_no_prior.hpp"

#include "ite/adapt/trial_log.hpp"

namespace ite::adapt {

BoNoPrior::BoNoPrior(const Repertoire& repertoire,
                     const MboaConfig& config,
                     Rng rng,
                     std::optional<double> prior_mean)
    : flat_(std::make_unique<const Repertoire>(
        repertoire.with_constant_prior(prior_mean.value_or(repertoire.mean_prior())))),
      mboa_(*flat_, config),
      rng_(rng) {
  result_.trace.reserve(static_cast<std::size_t>(detail::reserved_trials(config.max_trials)));
}

Proposal BoNoPrior::propose() {
  if (mboa_.num_trials() == 0 && !mboa_.has_pending_proposal()) {
    // all entries tie under a constant prior: a random first trial
    const auto entry = static_cast<std::int64_t>(
        rng_.uniform_int(static_cast<std::uint64_t>(flat_->num_entries())));
    return mboa_.propose_entry(entry);
  }
  return mboa_.propose();
}

void BoNoPrior::observe(double value) {
  mboa_.observe(value);
  result_.trace.push_back(mboa_.result().trace.back());
  result_.best_trial_index = mboa_.result().best_trial_index;
  result_.stop_reason = should_stop() ? StopReason::kBudgetExhausted : StopReason::kRunning;
}

bool BoNoPrior::should_stop() const {
  return mboa_.num_trials() >= mboa_.config().max_trials;
}

}  // namespace ite::adapt
