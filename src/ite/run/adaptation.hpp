#pragma once

// The one adaptation loop (step 2 of IT&E): propose → trial on the robot → observation model →
// observe → trace, until the adapter's stop rule or the budget. Every method on every robot goes
// through it: simulated damage (the trial is a robot's evaluator), the experiments, and sessions
// with a physical robot (the trial asks the robot's driver).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/adapt/adapter.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/rng.hpp"
#include "ite/io/csv.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/run/robot.hpp"

namespace ite::run {

/// The adaptation methods: M-BOA on the map (IT&E) and the paper's baselines (Extended Data
/// Fig. 2).
enum class Method { kIte, kRandom, kBoNoPrior, kBoParams, kPolicyGradient };

/// @returns "ite", "random", "bo-noprior", "bo-params" or "policy-gradient"
[[nodiscard]] std::string method_name(Method method);

/// @param where names the source in the message (e.g. "--method")
/// @throws ite::ConfigError "WHERE 'TEXT': expected ite, random, ..." for an unknown name
[[nodiscard]] Method parse_method(const std::string& text, const std::string& where = "--method");

/// The adapter of `method` with a budget of `max_trials`, the robot's settings (`settings`, from
/// `Robot::adaptation_settings()`; their own `max_trials` are replaced), its randomness (random,
/// bo-noprior, bo-params, policy-gradient) from the stream `Rng::derive(seed, 1)`.
/// ite and bo-noprior use `settings.mboa`, bo-params `settings.bo_params`, policy-gradient
/// `settings.policy_gradient`, starting from `settings.start` or, when it is empty, from the
/// repertoire's entry with the highest prior (the map's best; the first one on ties).
/// @param repertoire the map's entries (ite, random, bo-noprior; and policy-gradient's start);
///        bo-params and policy-gradient search the controller space [0, 1]^genome_dim instead.
///        Borrowed: it must outlive the adapter.
/// @param max_trials the budget, >= 1
/// @throws ite::ConfigError when a setting is invalid (naming it)
[[nodiscard]] std::unique_ptr<adapt::Adapter> make_adapter(Method method,
                                                           const adapt::Repertoire& repertoire,
                                                           int max_trials, std::uint64_t seed,
                                                           const AdaptationSettings& settings);

/// One trial on the robot: the controller's measured performance (`fitness`; meaningful when
/// `valid`) and its measured behaviour (`descriptor`, may be empty). An invalid trial is
/// observed as 0. The trial gets the whole proposal (the controller `genome`, and what the
/// adapter predicts of it, which a physical robot's driver may show); it may throw to end the
/// adaptation (e.g. the driver hung up).
using TrialFn = std::function<qd::Evaluation(const adapt::Proposal& proposal)>;

/// The observation model: what the adapter is told, given what was measured (0 for an invalid
/// trial). Called once per trial, in trial order.
using NoiseFn = std::function<double(double measured)>;

/// One trial as the loop ran it.
struct TrialRecord {
  adapt::Trial trial;             ///< proposal, observed value, best so far, stop test
  double measured{0.0};           ///< before the observation model (0 for an invalid trial)
  bool valid{true};
  std::vector<double> behaviour;  ///< the measured descriptor (empty if the trial gave none)
};

struct AdaptationOptions {
  /// stop at this many trials in all, those of a restored adapter included (0: the adapter's
  /// budget; more than the budget: the budget)
  int max_trials{0};
  /// false: run the whole budget even when the adapter's stop rule is met (the experiments'
  /// fixed-budget curves)
  bool use_stop_rule{true};
  NoiseFn noise;  ///< empty: observe what was measured
  /// called after every trial (a trace file, a progress line, a session log)
  std::function<void(const TrialRecord&, const adapt::Adapter&)> on_trial;
  /// checked before each proposal; the loop returns when set
  const std::atomic<bool>* stop{nullptr};
};

struct AdaptationRun {
  std::vector<TrialRecord> trials;  ///< the trials this call ran, in order
  /// the adapter's `result().stop_reason` at the end: kCriterionMet, kBudgetExhausted, or
  /// kRunning when `max_trials` or `stop` ended it first (with use_stop_rule = false the
  /// criterion may be met at the end of the whole budget)
  adapt::StopReason stop_reason{adapt::StopReason::kRunning};
  bool interrupted{false};          ///< `options.stop` ended it before a proposal
};

/// Runs `adapter` on `trial`: propose → trial → measured (0 when invalid) → noise → observe →
/// on_trial, until its stop rule (when `use_stop_rule`), its budget, or `max_trials`, checking
/// `stop` before each proposal. A restored adapter (a resumed session) continues where it was.
/// @throws std::invalid_argument when the adapter has a proposal waiting for its observation
/// @throws what `trial`, `noise`, `on_trial` or the adapter throw (an observed value that is not
///         finite: std::invalid_argument), after the trials before it were passed to `on_trial`
AdaptationRun run_adaptation(adapt::Adapter& adapter, const TrialFn& trial,
                             const AdaptationOptions& options = {});

/// The trace of an adaptation as a CSV table, one row per trial (what `ite adapt --trace`
/// writes): trial, entry, cell, prior, predicted_mean, predicted_stddev, ucb, measured,
/// observed, best, max_mean, stop_threshold, stop_met, then the measured descriptor d0..dK-1
/// ("nan" where the trial gave none). Predictions a method does not make are "nan".
class AdaptationTrace {
 public:
  explicit AdaptationTrace(std::size_t descriptor_dim);

  /// appends trial number `trial` (1-based)
  void add(int trial, const TrialRecord& record);

  /// @returns the header and the rows so far
  [[nodiscard]] const std::string& csv() const { return table_.text(); }

 private:
  std::size_t descriptor_dim_;
  io::CsvWriter table_;
};

/// The trial of a robot's evaluator (one evaluator, made now, used on the caller's thread): its
/// `evaluate(proposal.genome)`. The robot must outlive the function (and its copies).
[[nodiscard]] TrialFn robot_trial(const Robot& robot);

}  // namespace ite::run
