// run_adaptation on an analytic robot: a 2-D controller g in [0, 1]^2 whose behaviour is g itself
// and whose performance is 1 - 4 |g - peak|^2 (peak (0.5, 0.5) intact, elsewhere damaged). The
// map is the 11 x 11 grid of controllers with their intact performance as prior, so every
// expectation below follows from the closed form.
#include "ite/run/adaptation.hpp"

#include <atomic>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/adapt/mboa.hpp"
#include "ite/core/error.hpp"

namespace ite::run {
namespace {

using ::testing::HasSubstr;

constexpr int kGrid = 11;
constexpr std::uint64_t kSeed = 7;

struct Peak {
  double x{0.5};
  double y{0.5};
};

double performance(std::span<const double> g, const Peak& peak) {
  const double dx = g[0] - peak.x;
  const double dy = g[1] - peak.y;
  return 1.0 - 4.0 * (dx * dx + dy * dy);
}

adapt::Repertoire grid_repertoire() {
  const int n = kGrid * kGrid;
  Eigen::MatrixXd descriptors(n, 2);
  Eigen::VectorXd priors(n);
  adapt::Repertoire::GenomeMatrix genomes(n, 2);
  std::vector<std::int64_t> cells(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double g[2] = {(i / kGrid) / 10.0, (i % kGrid) / 10.0};
    descriptors.row(i) << g[0], g[1];
    genomes.row(i) << g[0], g[1];
    priors(i) = performance(g, Peak{});
    cells[static_cast<std::size_t>(i)] = 1000 + i;
  }
  return {std::move(descriptors), std::move(priors), std::move(genomes), std::move(cells)};
}

AdaptationSettings analytic_settings() {
  AdaptationSettings s;
  s.bo_params.genome_dim = 2;
  return s;
}

TrialFn analytic_trial(const Peak& peak) {
  return [peak](const adapt::Proposal& p) {
    qd::Evaluation e;
    e.fitness = performance(p.genome, peak);
    e.descriptor = p.genome;
    e.valid = true;
    return e;
  };
}

/// The analytic robot behind the run::Robot seam (adaptation only).
class AnalyticEvaluator final : public qd::Evaluator {
 public:
  explicit AnalyticEvaluator(Peak peak) : peak_(peak) {}
  qd::Evaluation evaluate(std::span<const double> genome) override {
    return {.fitness = performance(genome, peak_),
            .descriptor = {genome.begin(), genome.end()},
            .valid = true,
            .reason = {}};
  }
  [[nodiscard]] int genome_dim() const override { return 2; }
  [[nodiscard]] int descriptor_dim() const override { return 2; }

 private:
  Peak peak_;
};

class AnalyticRobot final : public Robot {
 public:
  explicit AnalyticRobot(Peak peak) : peak_(peak) {}
  [[nodiscard]] std::string name() const override { return "analytic"; }
  [[nodiscard]] std::string condition() const override { return "damaged"; }
  [[nodiscard]] std::string description() const override { return "an analytic robot"; }
  [[nodiscard]] std::size_t genome_dim() const override { return 2; }
  [[nodiscard]] std::size_t descriptor_dim() const override { return 2; }
  [[nodiscard]] std::unique_ptr<qd::Evaluator> make_evaluator() const override {
    ++num_evaluators;
    return std::make_unique<AnalyticEvaluator>(peak_);
  }
  [[nodiscard]] MapSettings map_settings() const override {
    throw ConfigError("the analytic robot is for adaptation only");
  }
  void check_map(const io::MapFile&, const std::string&) const override {}
  [[nodiscard]] adapt::Repertoire repertoire(const io::MapFile&) const override {
    return grid_repertoire();
  }
  [[nodiscard]] AdaptationSettings adaptation_settings() const override {
    return analytic_settings();
  }
  mutable int num_evaluators{0};

 private:
  Peak peak_;
};

constexpr Method kAllMethods[] = {Method::kIte, Method::kRandom, Method::kBoNoPrior,
                                  Method::kBoParams, Method::kPolicyGradient};

TEST(RunAdaptationTest, MethodNamesRoundTripAndUnknownNamesAreRefused) {
  for (const Method m : kAllMethods) {
    EXPECT_EQ(parse_method(method_name(m)), m);
  }
  EXPECT_EQ(method_name(Method::kBoNoPrior), "bo-noprior");
  try {
    (void)parse_method("bo", "experiment.method");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "experiment.method 'bo': expected ite, random, bo-noprior, "
                                     "bo-params or policy-gradient");
  }
}

TEST(RunAdaptationTest, EveryMethodRunsItsWholeBudgetWithoutTheStopRule) {
  const adapt::Repertoire rep = grid_repertoire();
  const Peak damaged{.x = 0.9, .y = 0.1};
  for (const Method m : kAllMethods) {
    SCOPED_TRACE(method_name(m));
    const auto adapter = make_adapter(m, rep, 12, kSeed, analytic_settings());
    EXPECT_EQ(adapter->budget(), 12);
    AdaptationOptions options;
    options.use_stop_rule = false;
    const AdaptationRun run = run_adaptation(*adapter, analytic_trial(damaged), options);
    ASSERT_EQ(run.trials.size(), 12U);
    EXPECT_FALSE(run.interrupted);
    EXPECT_EQ(adapter->num_trials(), 12);
    double best = -1e300;
    for (const TrialRecord& r : run.trials) {
      ASSERT_EQ(r.trial.proposal.genome.size(), 2U);
      const double expected = performance(r.trial.proposal.genome, damaged);
      EXPECT_EQ(r.measured, expected);
      EXPECT_EQ(r.trial.observed, expected);  // no noise model
      EXPECT_EQ(r.behaviour, r.trial.proposal.genome);
      best = std::max(best, expected);
      EXPECT_EQ(r.trial.best_observed, best);
    }
    EXPECT_EQ(adapter->result().trace.size(), 12U);
    // the baselines have no stop rule: their budget ended them
    if (m != Method::kIte) {
      EXPECT_EQ(run.stop_reason, adapt::StopReason::kBudgetExhausted);
    }
  }
}

TEST(RunAdaptationTest, MapBasedMethodsTestMapEntriesAndControllerSpaceMethodsDoNot) {
  const adapt::Repertoire rep = grid_repertoire();
  for (const Method m : kAllMethods) {
    SCOPED_TRACE(method_name(m));
    const auto adapter = make_adapter(m, rep, 5, kSeed, analytic_settings());
    const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{.x = 0.2, .y = 0.8}));
    ASSERT_FALSE(run.trials.empty());
    const bool on_map = m == Method::kIte || m == Method::kRandom || m == Method::kBoNoPrior;
    for (const TrialRecord& r : run.trials) {
      EXPECT_EQ(r.trial.proposal.entry_index >= 0, on_map);
    }
  }
}

TEST(RunAdaptationTest, TheMethodsSeedsGiveReproducibleRunsAndDifferentSeedsDifferentOnes) {
  const adapt::Repertoire rep = grid_repertoire();
  const Peak damaged{.x = 0.9, .y = 0.1};
  for (const Method m : {Method::kRandom, Method::kBoParams, Method::kPolicyGradient}) {
    SCOPED_TRACE(method_name(m));
    const auto genomes = [&](std::uint64_t seed) {
      const auto adapter = make_adapter(m, rep, 6, seed, analytic_settings());
      std::vector<std::vector<double>> out;
      for (const TrialRecord& r : run_adaptation(*adapter, analytic_trial(damaged)).trials) {
        out.push_back(r.trial.proposal.genome);
      }
      return out;
    };
    EXPECT_EQ(genomes(kSeed), genomes(kSeed));
    EXPECT_NE(genomes(kSeed), genomes(kSeed + 1));
  }
}

TEST(RunAdaptationTest, PolicyGradientStartsFromTheBestPriorEntryWhenTheRobotGivesNoStart) {
  const adapt::Repertoire rep = grid_repertoire();
  // the best prior is the intact peak, (0.5, 0.5): the first policies are within epsilon of it
  AdaptationSettings settings = analytic_settings();
  const auto adapter = make_adapter(Method::kPolicyGradient, rep, 4, kSeed, settings);
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{}));
  const double epsilon = settings.policy_gradient.epsilon;
  for (const TrialRecord& r : run.trials) {
    for (const double g : r.trial.proposal.genome) {
      EXPECT_NEAR(g, 0.5, epsilon + 1e-12);
    }
  }
  // and from the robot's start when it gives one
  settings.start = {0.0, 1.0};
  const auto from_start = make_adapter(Method::kPolicyGradient, rep, 4, kSeed, settings);
  for (const TrialRecord& r : run_adaptation(*from_start, analytic_trial(Peak{})).trials) {
    EXPECT_LE(r.trial.proposal.genome[0], epsilon + 1e-12);
    EXPECT_GE(r.trial.proposal.genome[1], 1.0 - epsilon - 1e-12);
  }
}

TEST(RunAdaptationTest, MakeAdapterUsesTheRobotsSettingsWithTheGivenBudget) {
  const adapt::Repertoire rep = grid_repertoire();
  AdaptationSettings settings = analytic_settings();
  settings.mboa.ucb_kappa = 0.3;
  settings.mboa.max_trials = 99;  // replaced by the budget
  const auto adapter = make_adapter(Method::kIte, rep, 7, kSeed, settings);
  const auto& mboa = dynamic_cast<const adapt::Mboa&>(*adapter);
  EXPECT_EQ(mboa.config().ucb_kappa, 0.3);
  EXPECT_EQ(mboa.config().max_trials, 7);
  settings.bo_params.genome_dim = 3;  // not the robot's: the adapter proposes 3 values
  const auto bo = make_adapter(Method::kBoParams, rep, 2, kSeed, settings);
  EXPECT_EQ(bo->propose().genome.size(), 3U);
}

TEST(RunAdaptationTest, MboaStopsAtItsCriterionOnTheIntactRobot) {
  // intact: the robot does what the map predicts, so the best entry (prior 1) is tested first,
  // observed 1 >= 0.9 x max mu = 0.9: one trial
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter = make_adapter(Method::kIte, rep, 20, kSeed, analytic_settings());
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{}));
  ASSERT_EQ(run.trials.size(), 1U);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kCriterionMet);
  EXPECT_TRUE(run.trials[0].trial.stop_met);
  EXPECT_EQ(run.trials[0].trial.proposal.genome, (std::vector<double>{0.5, 0.5}));
  EXPECT_DOUBLE_EQ(run.trials[0].measured, 1.0);
}

TEST(RunAdaptationTest, MboaStopsAtTheFirstTrialThatMeetsItsCriterionOnTheDamagedRobot) {
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter = make_adapter(Method::kIte, rep, 20, kSeed, analytic_settings());
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{.x = 0.9, .y = 0.1}));
  ASSERT_FALSE(run.trials.empty());
  ASSERT_LT(run.trials.size(), 20U);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kCriterionMet);
  for (std::size_t k = 0; k + 1 < run.trials.size(); ++k) {
    EXPECT_FALSE(run.trials[k].trial.stop_met) << "trial " << k + 1;
  }
  const adapt::Trial& last = run.trials.back().trial;
  EXPECT_TRUE(last.stop_met);
  EXPECT_GE(last.best_observed, 0.9 * last.max_mean);
}

TEST(RunAdaptationTest, WithoutTheStopRuleMboaRunsTheWholeBudgetPastItsCriterion) {
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter = make_adapter(Method::kIte, rep, 5, kSeed, analytic_settings());
  AdaptationOptions options;
  options.use_stop_rule = false;
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{}), options);
  EXPECT_EQ(run.trials.size(), 5U);
  EXPECT_TRUE(run.trials.front().trial.stop_met);  // met at trial 1, and the run went on
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kCriterionMet);
}

TEST(RunAdaptationTest, TheBudgetEndsARunWhoseCriterionIsNeverMet) {
  // every trial invalid: observed 0, while untested entries keep mu near their prior (up to 1)
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter = make_adapter(Method::kIte, rep, 4, kSeed, analytic_settings());
  const TrialFn broken = [](const adapt::Proposal&) {
    return qd::Evaluation{.fitness = 3.0, .descriptor = {}, .valid = false, .reason = "fell"};
  };
  const AdaptationRun run = run_adaptation(*adapter, broken);
  ASSERT_EQ(run.trials.size(), 4U);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kBudgetExhausted);
  for (const TrialRecord& r : run.trials) {
    EXPECT_FALSE(r.valid);
    EXPECT_EQ(r.measured, 0.0);  // invalid: observed as 0, whatever its fitness says
    EXPECT_EQ(r.trial.observed, 0.0);
    EXPECT_TRUE(r.behaviour.empty());
  }
}

TEST(RunAdaptationTest, MaxTrialsCountsTheTrialsInAllAndEndsBeforeTheBudget) {
  const adapt::Repertoire rep = grid_repertoire();
  const Peak damaged{.x = 0.9, .y = 0.1};
  const auto adapter = make_adapter(Method::kRandom, rep, 10, kSeed, analytic_settings());
  AdaptationOptions options;
  options.max_trials = 3;
  AdaptationRun run = run_adaptation(*adapter, analytic_trial(damaged), options);
  EXPECT_EQ(run.trials.size(), 3U);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kRunning);
  options.max_trials = 5;  // 2 more
  run = run_adaptation(*adapter, analytic_trial(damaged), options);
  EXPECT_EQ(run.trials.size(), 2U);
  EXPECT_EQ(adapter->num_trials(), 5);
  options.max_trials = 50;  // beyond the budget: the budget
  run = run_adaptation(*adapter, analytic_trial(damaged), options);
  EXPECT_EQ(run.trials.size(), 5U);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kBudgetExhausted);
}

TEST(RunAdaptationTest, TheStopFlagEndsTheRunBeforeTheNextProposal) {
  const adapt::Repertoire rep = grid_repertoire();
  std::atomic<bool> stop{false};
  const auto adapter = make_adapter(Method::kBoParams, rep, 10, kSeed, analytic_settings());
  AdaptationOptions options;
  options.stop = &stop;
  options.on_trial = [&](const TrialRecord&, const adapt::Adapter& a) {
    if (a.num_trials() == 3) {
      stop = true;
    }
  };
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{}), options);
  EXPECT_EQ(run.trials.size(), 3U);
  EXPECT_TRUE(run.interrupted);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kRunning);
  // set before the first proposal: nothing runs
  const AdaptationRun none = run_adaptation(*adapter, analytic_trial(Peak{}), options);
  EXPECT_TRUE(none.trials.empty());
  EXPECT_TRUE(none.interrupted);
  EXPECT_EQ(adapter->num_trials(), 3);
}

TEST(RunAdaptationTest, AFinishedAdapterIsNotInterruptedByTheStopFlag) {
  const adapt::Repertoire rep = grid_repertoire();
  const std::atomic<bool> stop{true};
  const auto adapter = make_adapter(Method::kIte, rep, 10, kSeed, analytic_settings());
  (void)run_adaptation(*adapter, analytic_trial(Peak{}));  // stops after 1 trial
  AdaptationOptions options;
  options.stop = &stop;
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{}), options);
  EXPECT_TRUE(run.trials.empty());
  EXPECT_FALSE(run.interrupted);
  EXPECT_EQ(run.stop_reason, adapt::StopReason::kCriterionMet);
}

TEST(RunAdaptationTest, TheNoiseModelSeesExactlyTheMeasuredValuesAndTheAdapterItsOutput) {
  const adapt::Repertoire rep = grid_repertoire();
  const Peak damaged{.x = 0.9, .y = 0.1};
  int k = 0;
  // invalid every third trial
  const TrialFn trial = [&](const adapt::Proposal& p) {
    ++k;
    qd::Evaluation e{.fitness = performance(p.genome, damaged), .descriptor = p.genome,
                     .valid = k % 3 != 0, .reason = {}};
    return e;
  };
  std::vector<double> seen;
  AdaptationOptions options;
  options.use_stop_rule = false;
  options.noise = [&](double measured) {
    seen.push_back(measured);
    return 2.0 * measured + 1.0;
  };
  const auto adapter = make_adapter(Method::kRandom, rep, 9, kSeed, analytic_settings());
  const AdaptationRun run = run_adaptation(*adapter, trial, options);
  ASSERT_EQ(run.trials.size(), 9U);
  ASSERT_EQ(seen.size(), 9U);
  for (std::size_t i = 0; i < 9; ++i) {
    const TrialRecord& r = run.trials[i];
    const double expected =
        (i + 1) % 3 == 0 ? 0.0 : performance(r.trial.proposal.genome, damaged);
    EXPECT_EQ(r.measured, expected) << "trial " << i + 1;
    EXPECT_EQ(seen[i], expected);
    EXPECT_EQ(r.trial.observed, 2.0 * expected + 1.0);
    EXPECT_EQ(adapter->result().trace[i].observed, 2.0 * expected + 1.0);
  }
}

TEST(RunAdaptationTest, OnTrialSeesEveryTrialInOrderAsTheAdapterRecordedIt) {
  const adapt::Repertoire rep = grid_repertoire();
  std::vector<TrialRecord> seen;
  std::vector<int> counts;
  AdaptationOptions options;
  options.use_stop_rule = false;
  options.on_trial = [&](const TrialRecord& r, const adapt::Adapter& a) {
    seen.push_back(r);
    counts.push_back(a.num_trials());
    EXPECT_EQ(a.result().trace.back().proposal.genome, r.trial.proposal.genome);
  };
  const auto adapter = make_adapter(Method::kBoNoPrior, rep, 6, kSeed, analytic_settings());
  const AdaptationRun run = run_adaptation(*adapter, analytic_trial(Peak{.x = 0.3}), options);
  ASSERT_EQ(seen.size(), 6U);
  EXPECT_EQ(counts, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].trial.proposal.entry_index, run.trials[i].trial.proposal.entry_index);
    EXPECT_EQ(seen[i].trial.observed, adapter->result().trace[i].observed);
  }
}

TEST(RunAdaptationTest, ATrialThatThrowsEndsTheRunAfterTheEarlierTrialsWereReported) {
  const adapt::Repertoire rep = grid_repertoire();
  int calls = 0;
  const TrialFn trial = [&](const adapt::Proposal& p) {
    if (++calls == 3) {
      throw std::runtime_error("the driver hung up");
    }
    return analytic_trial(Peak{.x = 0.9, .y = 0.1})(p);
  };
  int reported = 0;
  AdaptationOptions options;
  options.use_stop_rule = false;
  options.on_trial = [&](const TrialRecord&, const adapt::Adapter&) { ++reported; };
  const auto adapter = make_adapter(Method::kIte, rep, 10, kSeed, analytic_settings());
  EXPECT_THROW((void)run_adaptation(*adapter, trial, options), std::runtime_error);
  EXPECT_EQ(reported, 2);
  EXPECT_EQ(adapter->num_trials(), 2);
}

TEST(RunAdaptationTest, ARestoredMboaContinuesToTheTraceOfAnUninterruptedOne) {
  const adapt::Repertoire rep = grid_repertoire();
  const TrialFn trial = analytic_trial(Peak{.x = 0.85, .y = 0.05});
  AdaptationSettings settings = analytic_settings();
  settings.mboa.ucb_kappa = 1.0;  // exploring: every trial a new entry, a long varied trace
  AdaptationOptions fixed;        // the whole budget
  fixed.use_stop_rule = false;
  const auto whole = make_adapter(Method::kIte, rep, 12, kSeed, settings);
  (void)run_adaptation(*whole, trial, fixed);

  for (const int cut : {1, 5, 11}) {
    SCOPED_TRACE(cut);
    std::atomic<bool> stop{false};
    adapt::MboaState saved;
    AdaptationOptions first = fixed;
    first.stop = &stop;
    first.on_trial = [&](const TrialRecord&, const adapt::Adapter& a) {
      saved = dynamic_cast<const adapt::Mboa&>(a).state();  // the session log
      stop = a.num_trials() == cut;
    };
    const auto interrupted = make_adapter(Method::kIte, rep, 12, kSeed, settings);
    ASSERT_TRUE(run_adaptation(*interrupted, trial, first).interrupted);
    adapt::Mboa resumed =
        adapt::Mboa::restore(rep, adapt::MboaState::from_json(saved.to_json()));
    const AdaptationRun rest = run_adaptation(resumed, trial, fixed);
    EXPECT_EQ(rest.trials.size(), static_cast<std::size_t>(12 - cut));
    const auto& a = whole->result().trace;
    const auto& b = resumed.result().trace;
    ASSERT_EQ(a.size(), b.size());
    ASSERT_NE(a[cut].proposal.entry_index, a[cut - 1].proposal.entry_index);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].proposal.entry_index, b[i].proposal.entry_index) << "trial " << i + 1;
      EXPECT_EQ(a[i].observed, b[i].observed);
      EXPECT_EQ(a[i].proposal.mean, b[i].proposal.mean);
      EXPECT_EQ(a[i].proposal.stddev, b[i].proposal.stddev);
      EXPECT_EQ(a[i].max_mean, b[i].max_mean);
    }
  }
}

TEST(RunAdaptationTest, RobotTrialRunsOneEvaluatorOfTheRobot) {
  const AnalyticRobot robot(Peak{.x = 0.9, .y = 0.1});
  const TrialFn trial = robot_trial(robot);
  EXPECT_EQ(robot.num_evaluators, 1);
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter =
      make_adapter(Method::kIte, rep, 8, kSeed, robot.adaptation_settings());
  const AdaptationRun run = run_adaptation(*adapter, trial);
  ASSERT_FALSE(run.trials.empty());
  EXPECT_EQ(robot.num_evaluators, 1);  // one evaluator for the whole session
  for (const TrialRecord& r : run.trials) {
    EXPECT_EQ(r.measured, performance(r.trial.proposal.genome, Peak{.x = 0.9, .y = 0.1}));
    EXPECT_EQ(r.behaviour, r.trial.proposal.genome);
  }
}

TEST(RunAdaptationTest, BadArgumentsAreRefused) {
  const adapt::Repertoire rep = grid_repertoire();
  const auto adapter = make_adapter(Method::kIte, rep, 3, kSeed, analytic_settings());
  AdaptationOptions options;
  options.max_trials = -1;
  EXPECT_THAT([&] { (void)run_adaptation(*adapter, analytic_trial(Peak{}), options); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("max_trials = -1")));
  EXPECT_THROW((void)run_adaptation(*adapter, TrialFn{}), std::invalid_argument);
  // a noise model that gives a value that is not finite: the adapter refuses it
  options.max_trials = 0;
  options.noise = [](double) { return std::nan(""); };
  EXPECT_THROW((void)run_adaptation(*adapter, analytic_trial(Peak{}), options),
               std::invalid_argument);
  EXPECT_THROW((void)make_adapter(Method::kIte, rep, 0, kSeed, analytic_settings()), ConfigError);
}

}  // namespace
}  // namespace ite::run
