#include "ite/adapt/mboa.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "ite/adapt/acquisition.hpp"
#include "ite/adapt/format.hpp"
#include "ite/adapt/stop.hpp"
#include "ite/adapt/trial_log.hpp"
#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::adapt {
namespace {

[[noreturn]] void config_error(const std::string& field, double value, const char* expectation) {
  throw ConfigError("adapt::MboaConfig: " + field + " = " + format_number(value) + ", expected "
                    + expectation);
}

}  // namespace

void MboaConfig::validate() const {
  if (!std::isfinite(ucb_kappa) || ucb_kappa < 0.0) {
    config_error("ucb_kappa", ucb_kappa, "a finite value >= 0");
  }
  if (!std::isfinite(stop_ratio) || stop_ratio <= 0.0 || stop_ratio > 1.0) {
    config_error("stop_ratio", stop_ratio, "a value in (0, 1]");
  }
  if (max_trials < 1) {
    throw ConfigError("adapt::MboaConfig: max_trials = " + std::to_string(max_trials)
                      + ", expected >= 1");
  }
  if (!std::isfinite(noise_variance) || noise_variance <= 0.0) {
    config_error("noise_variance", noise_variance,
                 "a finite value > 0 (M-BOA may test an entry twice; without noise the repeat "
                 "makes K singular)");
  }
  if (stop_value && !std::isfinite(*stop_value)) {
    config_error("stop_value", *stop_value, "a finite performance level (or unset)");
  }
  try {
    gp::validate(kernel);
  } catch (const ConfigError& error) {
    throw ConfigError(std::string("adapt::MboaConfig: kernel: ") + error.what());
  }
}

Mboa::Mboa(const Repertoire& repertoire, const MboaConfig& config)
    : repertoire_(&repertoire),
      config_((config.validate(), config)),
      posterior_(config_.gp_config(), repertoire.descriptors(), repertoire.priors()) {
  posterior_.reserve(detail::reserved_trials(config_.max_trials));
  result_.trace.reserve(static_cast<std::size_t>(detail::reserved_trials(config_.max_trials)));
}

Mboa Mboa::restore(const Repertoire& repertoire, const MboaState& state) {
  Mboa mboa(repertoire, state.config);
  if (state.num_entries != repertoire.num_entries()) {
    throw ConfigError("MboaState: repertoire.num_entries = " + std::to_string(state.num_entries)
                      + ", but the repertoire has " + std::to_string(repertoire.num_entries())
                      + " entries (a state of another map?)");
  }
  if (state.repertoire_fingerprint != repertoire.fingerprint()) {
    throw ConfigError(
        "MboaState: repertoire.fingerprint = " + detail::format_hex64(state.repertoire_fingerprint)
        + ", but the repertoire's is " + detail::format_hex64(repertoire.fingerprint())
        + " (a state of another map, or the map changed)");
  }
  if (static_cast<std::int64_t>(state.observations.size()) > state.config.max_trials) {
    throw ConfigError("MboaState: " + std::to_string(state.observations.size())
                      + " observations, expected at most config.max_trials = "
                      + std::to_string(state.config.max_trials));
  }
  for (std::size_t k = 0; k < state.observations.size(); ++k) {
    const MboaObservation& observation = state.observations[k];
    const std::string field = "MboaState: observations[" + std::to_string(k) + "]";
    if (observation.entry_index < 0 || observation.entry_index >= repertoire.num_entries()) {
      throw ConfigError(field + ".entry_index = " + std::to_string(observation.entry_index)
                        + ", expected in [0, " + std::to_string(repertoire.num_entries()) + ")");
    }
    if (observation.cell_index != repertoire.cell_index(observation.entry_index)) {
      throw ConfigError(field + ".cell_index = " + std::to_string(observation.cell_index)
                        + ", but entry " + std::to_string(observation.entry_index)
                        + " of the repertoire is cell "
                        + std::to_string(repertoire.cell_index(observation.entry_index)));
    }
    if (!std::isfinite(observation.value)) {
      throw ConfigError(field + ".value = " + format_number(observation.value)
                        + ", expected finite");
    }
    static_cast<void>(mboa.propose_entry(observation.entry_index));
    mboa.observe(observation.value);
  }
  return mboa;
}

Proposal Mboa::propose() {
  detail::check_can_propose("Mboa::propose", pending_.has_value(), num_trials(),
                            config_.max_trials);
  // one pass over the incrementally maintained posterior of all entries
  const UcbChoice choice =
      ucb_argmax(posterior_.mean(), posterior_.raw_variance(), config_.ucb_kappa);
  pending_ = make_proposal(choice.index, choice.ucb);
  return *pending_;
}

Proposal Mboa::propose_entry(std::int64_t entry_index) {
  detail::check_can_propose("Mboa::propose_entry", pending_.has_value(), num_trials(),
                            config_.max_trials);
  ITE_CHECK(entry_index >= 0 && entry_index < repertoire_->num_entries(),
            "Mboa::propose_entry: entry_index = " + std::to_string(entry_index)
                + ", expected in [0, " + std::to_string(repertoire_->num_entries()) + ")");
  const double ucb = posterior_.mean()(entry_index)
                     + config_.ucb_kappa * std::sqrt(posterior_.variance(entry_index));
  pending_ = make_proposal(entry_index, ucb);
  return *pending_;
}

void Mboa::observe(double value) {
  detail::check_can_observe("Mboa::observe", pending_.has_value(), value);
  // may throw NumericalError; the posterior is then unchanged and the proposal still pending
  posterior_.add_observation(pending_->entry_index, value);
  const double max_mean = posterior_.mean().maxCoeff();
  const double threshold = config_.stop_value ? *config_.stop_value : config_.stop_ratio * max_mean;
  detail::append_trial(result_, std::move(*pending_), value, max_mean, threshold);
  pending_.reset();
  const double best = result_.best().observed;
  const bool met = config_.stop_value ? best >= *config_.stop_value
                                      : stop_criterion_met(best, max_mean, config_.stop_ratio);
  if (met) {
    result_.stop_reason = StopReason::kCriterionMet;
  } else if (num_trials() >= config_.max_trials) {
    result_.stop_reason = StopReason::kBudgetExhausted;
  } else {
    result_.stop_reason = StopReason::kRunning;
  }
}

bool Mboa::should_stop() const {
  return result_.stop_reason != StopReason::kRunning;
}

MboaState Mboa::state() const {
  MboaState state{.config = config_,
                  .num_entries = repertoire_->num_entries(),
                  .repertoire_fingerprint = repertoire_->fingerprint(),
                  .observations = {}};
  state.observations.reserve(result_.trace.size());
  for (const Trial& trial : result_.trace) {
    state.observations.push_back(MboaObservation{.entry_index = trial.proposal.entry_index,
                                                 .cell_index = trial.proposal.cell_index,
                                                 .value = trial.observed});
  }
  return state;
}

Proposal Mboa::make_proposal(std::int64_t entry_index, double ucb) const {
  const std::span<const double> genome = repertoire_->genome(entry_index);
  return Proposal{.entry_index = entry_index,
                  .cell_index = repertoire_->cell_index(entry_index),
                  .genome = std::vector<double>(genome.begin(), genome.end()),
                  .descriptor = repertoire_->descriptor(entry_index),
                  .prior = repertoire_->prior(entry_index),
                  .mean = posterior_.mean()(entry_index),
                  .stddev = std::sqrt(posterior_.variance(entry_index)),
                  .ucb = ucb};
}

}  // namespace ite::adapt
