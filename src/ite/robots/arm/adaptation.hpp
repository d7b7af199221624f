#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/qd/archive.hpp"
#include "ite/robots/arm/arm.hpp"
#include "ite/run/adaptation.hpp"

namespace ite::robots::arm {

/// Success: the end effector within 5 cm of the target (Cully et al. 2015, Extended Data Fig. 7).
inline constexpr double kSuccessDistanceM = 0.05;
/// The arm's trial budget.
inline constexpr int kDefaultMaxTrials = 30;

/// M-BOA with the arm's parameters (ITE_SPEC.md, "Robotic arm"): Matérn 5/2 with ℓ = 0.1 m and
/// σ_f² = 1, σ_n² = 0.03, κ = 0.3, and the absolute stop rule best observed ≥ −0.05 (within
/// 5 cm) instead of the 90 % rule.
/// @param max_trials the budget, >= 1
[[nodiscard]] adapt::MboaConfig mboa_config(int max_trials = kDefaultMaxTrials);

/// Plain Bayesian optimisation in the 8-D joint space (the experiment's baseline): adapt::BoParams
/// (GP-UCB, constant prior mean, no map) with the arm's κ = 0.3 and σ_n² = 0.03, a Matérn 5/2 with
/// ℓ = 0.2 in genome units (an 18-degree change of one joint) and prior mean −0.3 m (docs/arm.md),
/// and M-BOA's stop rule: best observed ≥ −0.05 (within 5 cm).
/// @param max_trials the budget, >= 1
[[nodiscard]] adapt::BoParamsConfig bo_config(int max_trials = kDefaultMaxTrials);

/// The arm's search space for reaching `target`: the map's entries, with their end-effector
/// descriptors, and as prior mean the performance the map predicts, −‖descriptor − target‖.
/// @param elites the map's entries (descriptor = end effector (x, y) in m, genome size 8)
/// @param target in m
/// @throws std::invalid_argument when there are no elites or their sizes are wrong
[[nodiscard]] adapt::Repertoire target_repertoire(std::span<const qd::Elite> elites,
                                                  const Point& target);

/// The performance of a controller on the (damaged) arm: −(distance of the end effector to the
/// target) in m.
/// @param genome 8 values in [0, 1]
[[nodiscard]] double reach_performance(std::span<const double> genome,
                                       const Damage& damage,
                                       const Point& target);

/// The adaptation methods compared by `ite experiment arm`.
enum class Method {
  kIte,  ///< M-BOA on the map (IT&E)
  kBo,   ///< GP-UCB in the joint space, constant prior (no map)
};

/// @returns "ite" or "bo"
[[nodiscard]] std::string method_name(Method method);

/// The trial of the damaged arm reaching `target` (the adaptation's trial): fitness =
/// `reach_performance` (−distance to the target, m), descriptor = the end effector (x, y) in m,
/// always valid.
[[nodiscard]] run::TrialFn reach_trial(const Damage& damage, const Point& target);

/// The adapter of `method` with the arm's settings (`mboa_config`, `bo_config`; both stop
/// within 5 cm when their stop rule is used).
/// @param repertoire kIte needs it (built for the target); kBo ignores it
/// @param seed the BO inner optimiser's stream (as `run::make_adapter`; M-BOA is deterministic)
/// @throws std::invalid_argument when kIte is given no repertoire
[[nodiscard]] std::unique_ptr<adapt::Adapter> make_adapter(Method method,
                                                           const adapt::Repertoire* repertoire,
                                                           std::uint64_t seed, int max_trials);

/// One adaptation run.
struct RunResult {
  /// the first trial (1-based) that ended within 5 cm of the target; 0 when none did
  int trials_to_success{0};
  /// the best distance to the target after every trial, in m (size = trials run)
  std::vector<double> best_distance_m;
  /// the trials as run::run_adaptation ran them (behaviour: the end effector), and why it ended
  run::AdaptationRun run;
};

/// The experiment's options: the whole budget, no stop rule, no noise.
[[nodiscard]] run::AdaptationOptions fixed_budget();

/// Runs one adaptation of the damaged arm to `target` through run::run_adaptation. By default
/// for exactly `max_trials` trials (no early stop, so that the accuracy after the whole budget
/// can be compared, as the experiment does); with `options.use_stop_rule` both methods stop
/// within 5 cm (at `trials_to_success`), as `ite adapt --robot arm` does. Deterministic given
/// the arguments.
/// @param method kIte needs `repertoire` (built for this target); kBo ignores it
/// @param seed the BO inner optimiser's stream (M-BOA is deterministic)
/// @param options on_trial, stop flag, ... (noise is the caller's: none by default)
/// @throws std::invalid_argument when kIte is given no repertoire
[[nodiscard]] RunResult run_adaptation(
    Method method, const adapt::Repertoire* repertoire, const Damage& damage, const Point& target,
    std::uint64_t seed, int max_trials = kDefaultMaxTrials,
    const run::AdaptationOptions& options = fixed_budget());

/// The experiment's target for one (condition, replicate): the end effector of the damaged arm
/// under a random controller (drawn from `seed`), redrawn until it lies between 0.3 and 0.55 m
/// from the base. It is therefore reachable by the damaged arm (not only by the intact one) and
/// not trivially close to the base (docs/arm.md).
[[nodiscard]] Point experiment_target(const Damage& damage, std::uint64_t seed);

}  // namespace ite::robots::arm
