#pragma once

#include <memory>
#include <optional>

#include "ite/adapt/adapter.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/rng.hpp"

namespace ite::adapt {

/// The "Bayesian optimisation in the behaviour space, without the map's prior" knock-out of
/// Cully et al. 2015 (Extended Data Fig. 2): M-BOA's GP, kernel, noise and UCB over the same
/// entries, but the prior mean is one constant instead of each entry's map fitness.
///
/// The constant: by default the **mean fitness of the map** (`Repertoire::mean_prior()`). It
/// keeps the one thing a flat prior may know, the scale of the performance, so that an untested
/// entry is expected to be "average" and κ, σ_f² and the reported stop test mean the same as in
/// M-BOA. A prior of 0 would rank every untested entry below any positive observation and turn
/// UCB with κ = 0.05 into pure local exploitation around the first trial. Pass `prior_mean` to
/// use another constant (e.g. 0).
///
/// With a constant prior all entries tie before the first observation, so the first trial is an
/// entry drawn uniformly with `rng` (replicates then differ); later trials are the UCB argmax
/// (ties → lowest index). Fixed budget: runs config.max_trials trials, no early stop (the trace
/// still records M-BOA's stop test). The repertoire is borrowed for the constructor only (the
/// adapter keeps its own constant-prior copy).
class BoNoPrior final : public Adapter {
 public:
  /// @param repertoire the search space; its priors are ignored except for the default constant
  /// @param config M-BOA's GP and UCB settings and max_trials (stop_ratio only in the trace)
  /// @param rng draws the first trial
  /// @param prior_mean the constant prior mean; default: the repertoire's mean prior
  /// @throws ite::ConfigError if `config` is invalid
  /// @throws std::invalid_argument if `prior_mean` is not finite
  BoNoPrior(const Repertoire& repertoire,
            const MboaConfig& config,
            Rng rng,
            std::optional<double> prior_mean = std::nullopt);

  [[nodiscard]] Proposal propose() override;

  void observe(double value) override;

  /// @returns true after config.max_trials trials
  [[nodiscard]] bool should_stop() const override;

  [[nodiscard]] const AdaptationResult& result() const override { return result_; }

  [[nodiscard]] int num_trials() const override { return mboa_.num_trials(); }

  [[nodiscard]] int budget() const override { return mboa_.config().max_trials; }

  /// @returns the constant prior mean in use
  [[nodiscard]] double prior_mean() const { return flat_->prior(0); }

  /// @returns the underlying M-BOA on the constant-prior repertoire
  [[nodiscard]] const Mboa& mboa() const { return mboa_; }

 private:
  std::unique_ptr<const Repertoire> flat_;  // the entries with the constant prior
  Mboa mboa_;                               // borrows *flat_ (stable when moved)
  Rng rng_;
  AdaptationResult result_;
};

}  // namespace ite::adapt
