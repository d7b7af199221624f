#include "ite/adapt/random_search.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <span>
#include <string>
#include <utility>

#include "ite/adapt/trial_log.hpp"
#include "ite/core/error.hpp"

namespace ite::adapt {

void RandomSearchConfig::validate() const {
  if (max_trials < 1) {
    throw ConfigError("adapt::RandomSearchConfig: max_trials = " + std::to_string(max_trials)
                      + ", expected >= 1");
  }
}

RandomSearch::RandomSearch(const Repertoire& repertoire, const RandomSearchConfig& config, Rng rng)
    : repertoire_(&repertoire), config_((config.validate(), config)), rng_(rng) {
  order_.resize(static_cast<std::size_t>(repertoire.num_entries()));
  std::iota(order_.begin(), order_.end(), std::int64_t{0});
  result_.trace.reserve(static_cast<std::size_t>(budget()));
}

int RandomSearch::budget() const {
  return static_cast<int>(std::min<std::int64_t>(config_.max_trials, repertoire_->num_entries()));
}

Proposal RandomSearch::propose() {
  detail::check_can_propose("RandomSearch::propose", pending_.has_value(), num_trials(), budget());
  // one step of a Fisher–Yates shuffle: entry k becomes a uniform one of the untested k..n−1
  const auto k = static_cast<std::size_t>(num_trials());
  const std::uint64_t remaining = order_.size() - k;
  const std::size_t pick = k + static_cast<std::size_t>(rng_.uniform_int(remaining));
  std::swap(order_[k], order_[pick]);
  const std::int64_t entry = order_[k];
  const std::span<const double> genome = repertoire_->genome(entry);
  Proposal proposal;
  proposal.entry_index = entry;
  proposal.cell_index = repertoire_->cell_index(entry);
  proposal.genome.assign(genome.begin(), genome.end());
  proposal.descriptor = repertoire_->descriptor(entry);
  proposal.prior = repertoire_->prior(entry);
  pending_ = std::move(proposal);
  return *pending_;
}

void RandomSearch::observe(double value) {
  detail::check_can_observe("RandomSearch::observe", pending_.has_value(), value);
  detail::append_trial(result_, std::move(*pending_), value,
                       std::numeric_limits<double>::quiet_NaN(),
                       std::numeric_limits<double>::quiet_NaN());
  pending_.reset();
  if (num_trials() >= budget()) {
    result_.stop_reason = StopReason::kBudgetExhausted;
  }
}

bool RandomSearch::should_stop() const {
  return num_trials() >= budget();
}

}  // namespace ite::adapt
