// Adaptation of the damaged arm: M-BOA reaches targets within the budget, and IT&E needs fewer
// trials than plain Bayesian optimisation on the paper's 14 conditions (fixed seeds).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "ite/adapt/mboa.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "robots/arm/arm_map_support.hpp"

namespace ite::robots::arm {
namespace {

// without damage the map is right: its entry nearest to the target (the first proposal, prior
// = -distance) is within a cell of it, so M-BOA stops at once
TEST(ArmAdaptTest, IntactArmReachesAnyReachableTargetAtTheFirstTrial) {
  const std::vector<qd::Elite>& elites = test::shared_elites();
  const double cell_diagonal_m = std::sqrt(2.0) * 1.24 / 100.0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const Point target = experiment_target(Damage{}, 500 + seed);
    const adapt::Repertoire repertoire = target_repertoire(elites, target);
    adapt::Mboa mboa(repertoire, mboa_config(30));
    const adapt::Proposal p = mboa.propose();
    const double performance = reach_performance(p.genome, Damage{}, target);
    EXPECT_GE(performance, -cell_diagonal_m);
    mboa.observe(performance);
    EXPECT_TRUE(mboa.should_stop());
    EXPECT_EQ(mboa.result().stop_reason, adapt::StopReason::kCriterionMet);
  }
}

TEST(ArmAdaptTest, DamagedArmReachesTheTargetWithinTheBudgetAndStops) {
  const std::vector<qd::Elite>& elites = test::shared_elites();
  const Damage damage = parse_damages({"offset:3"});
  const Point target = experiment_target(damage, 11);
  const adapt::Repertoire repertoire = target_repertoire(elites, target);
  adapt::Mboa mboa(repertoire, mboa_config(30));
  // the intact arm's best entry misses: the damage matters here
  const std::int64_t first = repertoire.best_entry();
  EXPECT_GT(-reach_performance(repertoire.genome(first), damage, target), kSuccessDistanceM);
  while (!mboa.should_stop()) {
    const adapt::Proposal p = mboa.propose();
    mboa.observe(reach_performance(p.genome, damage, target));
  }
  EXPECT_EQ(mboa.result().stop_reason, adapt::StopReason::kCriterionMet);
  EXPECT_LE(mboa.num_trials(), 30);
  // the best trial is within 5 cm, checked on the kinematics, and it is the last one (the stop
  // rule fires as soon as one is)
  const adapt::Trial& best = mboa.result().best();
  EXPECT_LE(-reach_performance(best.proposal.genome, damage, target), kSuccessDistanceM);
  EXPECT_EQ(mboa.result().best_trial_index, mboa.num_trials() - 1);
}

// with the stop rule (as `ite adapt --robot arm`) both methods end at their first trial within
// 5 cm; without it (the experiment) they run the whole budget, and the trials they share agree
TEST(ArmAdaptTest, WithTheStopRuleBothMethodsEndAtTheirFirstTrialWithinFiveCentimetres) {
  const std::vector<qd::Elite>& elites = test::shared_elites();
  const Damage damage = parse_damages({"offset:3"});
  const Point target = experiment_target(damage, 11);
  const adapt::Repertoire repertoire = target_repertoire(elites, target);
  for (const Method method : {Method::kIte, Method::kBo}) {
    SCOPED_TRACE(method_name(method));
    const RunResult whole = run_adaptation(method, &repertoire, damage, target, 5, 60);
    ASSERT_EQ(whole.run.trials.size(), 60U);
    ASSERT_GT(whole.trials_to_success, 0);
    run::AdaptationOptions options;
    options.use_stop_rule = true;
    const RunResult stopped = run_adaptation(method, &repertoire, damage, target, 5, 60, options);
    EXPECT_EQ(stopped.run.stop_reason, adapt::StopReason::kCriterionMet);
    ASSERT_EQ(stopped.run.trials.size(), static_cast<std::size_t>(whole.trials_to_success));
    EXPECT_EQ(stopped.trials_to_success, whole.trials_to_success);
    for (std::size_t k = 0; k < stopped.run.trials.size(); ++k) {
      const run::TrialRecord& r = stopped.run.trials[k];
      EXPECT_EQ(r.trial.proposal.genome, whole.run.trials[k].trial.proposal.genome);
      // the trial's behaviour is the damaged arm's end effector, its performance -distance
      const Point tip = end_effector(damage.apply(angles_of_genome(r.trial.proposal.genome)));
      EXPECT_EQ(r.behaviour, (std::vector<double>{tip.x_m, tip.y_m}));
      EXPECT_EQ(r.measured, reach_performance(r.trial.proposal.genome, damage, target));
      EXPECT_EQ(r.trial.stop_met, k + 1 == stopped.run.trials.size());
    }
  }
}

TEST(ArmAdaptTest, IteNeedsFewerTrialsThanPlainBoOnThePapersConditions) {
  const std::vector<qd::Elite>& elites = test::shared_elites();
  constexpr int kReplicates = 4;
  constexpr int kNoSuccess = kDefaultMaxTrials + 1;  // counts as 31 trials in the medians
  std::vector<int> ite_trials;
  std::vector<int> bo_trials;
  int ite_successes = 0;
  int bo_successes = 0;
  double ite_distance = 0.0;
  double bo_distance = 0.0;
  const std::vector<DamageCondition> conditions = paper_damage_set();
  for (std::size_t c = 0; c < conditions.size(); ++c) {
    for (int r = 0; r < kReplicates; ++r) {
      const std::uint64_t seed = 1000 * c + static_cast<std::uint64_t>(r);
      const Point target = experiment_target(conditions[c].damage, seed);
      const adapt::Repertoire repertoire = target_repertoire(elites, target);
      const RunResult ite =
          run_adaptation(Method::kIte, &repertoire, conditions[c].damage, target, seed);
      const RunResult bo = run_adaptation(Method::kBo, nullptr, conditions[c].damage, target, seed);
      ite_trials.push_back(ite.trials_to_success > 0 ? ite.trials_to_success : kNoSuccess);
      bo_trials.push_back(bo.trials_to_success > 0 ? bo.trials_to_success : kNoSuccess);
      ite_successes += static_cast<int>(ite.trials_to_success > 0);
      bo_successes += static_cast<int>(bo.trials_to_success > 0);
      ite_distance += ite.best_distance_m.back();
      bo_distance += bo.best_distance_m.back();
      // the best distance never gets worse, and success is the first trial within 5 cm
      EXPECT_TRUE(std::is_sorted(ite.best_distance_m.rbegin(), ite.best_distance_m.rend()));
      if (ite.trials_to_success > 0) {
        EXPECT_LE(ite.best_distance_m[static_cast<std::size_t>(ite.trials_to_success - 1)],
                  kSuccessDistanceM);
      }
    }
  }
  std::sort(ite_trials.begin(), ite_trials.end());
  std::sort(bo_trials.begin(), bo_trials.end());
  const std::size_t mid = ite_trials.size() / 2;
  RecordProperty("ite_median_trials", ite_trials[mid]);
  RecordProperty("bo_median_trials", bo_trials[mid]);
  RecordProperty("ite_successes", ite_successes);
  RecordProperty("bo_successes", bo_successes);
  std::printf(
      "%zu runs: IT&E %d successes, median %d trials, mean distance %.4f m; BO %d "
      "successes, median %d trials, mean distance %.4f m\n",
      ite_trials.size(), ite_successes, ite_trials[mid],
      ite_distance / static_cast<double>(ite_trials.size()), bo_successes, bo_trials[mid],
      bo_distance / static_cast<double>(ite_trials.size()));
  EXPECT_LT(ite_trials[mid], bo_trials[mid]);
  EXPECT_GE(ite_successes, bo_successes);
  EXPECT_LT(ite_distance, bo_distance);  // mean accuracy after 30 trials
}

}  // namespace
}  // namespace ite::robots::arm
