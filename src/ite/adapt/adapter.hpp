#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace ite::adapt {

/// `Proposal::entry_index` and `cell_index` of a controller that is not a map entry (the
/// controller-space baselines BoParams and PolicyGradient).
inline constexpr std::int64_t kNoEntry = -1;

/// What an adapter asks the robot to test next.
struct Proposal {
  std::int64_t entry_index{kNoEntry};  ///< row of the Repertoire, or kNoEntry
  std::int64_t cell_index{kNoEntry};   ///< the entry's map cell, or kNoEntry
  std::vector<double> genome;          ///< the controller to run (36 values in [0, 1], hexapod)
  std::vector<double> descriptor;      ///< the entry's raw descriptor; empty without an entry
  /// the prior mean P at the entry (map fitness, or the baseline's constant); NaN without one
  double prior{std::numeric_limits<double>::quiet_NaN()};
  /// the model's μ at the proposal before testing it (performance units); NaN without a model
  double mean{std::numeric_limits<double>::quiet_NaN()};
  /// the model's σ = √σ² at the proposal; NaN without a model
  double stddev{std::numeric_limits<double>::quiet_NaN()};
  /// the acquisition value μ + κσ; NaN without a model
  double ucb{std::numeric_limits<double>::quiet_NaN()};
};

/// One trial: the proposal, what the robot did, and the state of the stop test afterwards.
struct Trial {
  Proposal proposal;
  double observed{0.0};       ///< the measured performance (m in 5 s for the hexapod)
  double best_observed{0.0};  ///< the best observed value so far, this trial included
  /// max over all entries of μ after this observation (M-BOA's stop test); NaN for adapters
  /// without a posterior over a finite set (RandomSearch, BoParams, PolicyGradient)
  double max_mean{std::numeric_limits<double>::quiet_NaN()};
  /// the value `best_observed` is compared to: stop_ratio · max_mean; NaN without a stop test
  double stop_threshold{std::numeric_limits<double>::quiet_NaN()};
  /// best_observed ≥ stop_threshold (informative for the fixed-budget baselines)
  bool stop_met{false};
};

/// Why an adaptation is over, or not.
enum class StopReason {
  kRunning,          ///< neither the stop criterion nor the budget says stop
  kCriterionMet,     ///< M-BOA: best observed ≥ stop_ratio · max μ after the last trial
  kBudgetExhausted,  ///< max_trials trials done (or every entry tested, RandomSearch)
};

/// Everything an adaptation did so far.
struct AdaptationResult {
  std::vector<Trial> trace;  ///< one per observed trial, in order
  int best_trial_index{-1};  ///< the trial with the highest observed value (the earliest
                             ///< among equal ones); −1 before the first trial
  StopReason stop_reason{StopReason::kRunning};

  /// @returns the best tested trial: its proposal (entry index, genome, descriptor) and the
  ///          value observed
  /// @throws std::invalid_argument if no trial has been observed yet
  [[nodiscard]] const Trial& best() const;
};

/// The ask/tell shape every adaptation algorithm shares (M-BOA and the paper's baselines,
/// Extended Data Fig. 2): `propose()` what to test, run it on the robot, `observe()` the
/// outcome, until `should_stop()`. Exactly one observation per proposal, in that order.
/// Implementations are deterministic given their inputs and seed, and not synchronised.
class Adapter {
 public:
  Adapter() = default;
  Adapter(const Adapter&) = default;
  Adapter(Adapter&&) = default;
  Adapter& operator=(const Adapter&) = default;
  Adapter& operator=(Adapter&&) = default;
  virtual ~Adapter() = default;

  /// @returns the next controller to test
  /// @throws std::invalid_argument if the previous proposal has not been observed yet, or the
  ///         budget (max_trials) is used up
  [[nodiscard]] virtual Proposal propose() = 0;

  /// Records what the robot did with the last proposal.
  /// @param value the measured performance, finite
  /// @throws std::invalid_argument if there is no proposal waiting for an observation, or
  ///         `value` is not finite
  virtual void observe(double value) = 0;

  /// @returns true when the adaptation is over (its stop rule or its budget)
  [[nodiscard]] virtual bool should_stop() const = 0;

  /// @returns the trace, the best tested controller and the stop reason so far
  [[nodiscard]] virtual const AdaptationResult& result() const = 0;

  /// @returns the number of observed trials
  [[nodiscard]] virtual int num_trials() const = 0;

  /// @returns the trial budget: `propose()` refuses once `num_trials()` reaches it (max_trials;
  ///          RandomSearch: at most the number of entries). A stop rule may end earlier.
  [[nodiscard]] virtual int budget() const = 0;
};

}  // namespace ite::adapt
