#include "ite/adapt/mboa.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "adapt/test_support.hpp"
#include "ite/adapt/acquisition.hpp"
#include "ite/adapt/stop.hpp"
#include "ite/core/error.hpp"
#include "ite/gp/gaussian_process.hpp"

namespace ite::adapt {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// library posterior against the test's dense solve
constexpr double kDenseTolerance = 1e-9;
// closed forms on far-apart entries (the cross-covariance there is ~1e-22)
constexpr double kClosedFormTolerance = 1e-12;

// a deterministic "damaged robot": each entry performs at 30–100 % of its prior, depending
// smoothly on the descriptor
double damaged_performance(const Repertoire& repertoire, std::int64_t entry) {
  const Eigen::VectorXd x = repertoire.descriptors().row(entry).transpose();
  return repertoire.prior(entry) * (0.65 + 0.35 * std::cos(3.0 * x(0) + 2.0 * x(1)));
}

TEST(MboaTest, FirstProposalIsTheBestMapEntry) {
  const Repertoire repertoire = test_support::random_repertoire(1000, 6, 1);
  Mboa mboa(repertoire);
  const Proposal proposal = mboa.propose();
  Eigen::Index best = 0;
  repertoire.priors().maxCoeff(&best);
  EXPECT_EQ(proposal.entry_index, best);
  EXPECT_EQ(proposal.cell_index, repertoire.cell_index(best));
  EXPECT_EQ(proposal.prior, repertoire.prior(best));
  EXPECT_EQ(proposal.mean, repertoire.prior(best));
  EXPECT_EQ(proposal.stddev, 1.0);
  EXPECT_DOUBLE_EQ(proposal.ucb, repertoire.prior(best) + 0.05);
  EXPECT_EQ(proposal.descriptor, repertoire.descriptor(best));
  const std::span<const double> genome = repertoire.genome(best);
  EXPECT_EQ(proposal.genome, std::vector<double>(genome.begin(), genome.end()));
}

TEST(MboaTest, FirstProposalTieGoesToTheLowestIndex) {
  const Repertoire repertoire =
      test_support::line_repertoire({0.0, 0.3, 0.6, 0.9}, {1.0, 2.0, 0.5, 2.0});
  Mboa mboa(repertoire);
  EXPECT_EQ(mboa.propose().entry_index, 1);
}

// 20 trials (past the stop criterion) with κ = `kappa`; every proposal, its μ, σ and UCB, and
// the whole posterior against the dense solve
void expect_brute_force_proposals(double kappa) {
  const Repertoire repertoire = test_support::random_repertoire(400, 6, 2);
  const MboaConfig config{.ucb_kappa = kappa, .max_trials = 20};
  Mboa mboa(repertoire, config);
  std::vector<std::int64_t> observed;
  std::vector<double> values;
  for (int trial = 0; trial < config.max_trials; ++trial) {
    const test_support::DensePosterior dense = test_support::dense_posterior(
        repertoire.descriptors(), repertoire.priors(), observed, values, 0.4, 1.0, 0.001);
    const Eigen::Index expected = test_support::brute_force_argmax(dense, config.ucb_kappa);
    const Proposal proposal = mboa.propose();
    ASSERT_EQ(proposal.entry_index, expected) << "trial " << trial;
    EXPECT_NEAR(proposal.mean, dense.mean(expected), kDenseTolerance);
    EXPECT_NEAR(proposal.stddev, std::sqrt(dense.variance(expected)), kDenseTolerance);
    EXPECT_NEAR(proposal.ucb, dense.mean(expected) + kappa * std::sqrt(dense.variance(expected)),
                kDenseTolerance);
    // the whole posterior, too
    EXPECT_LT((mboa.mean() - dense.mean).cwiseAbs().maxCoeff(), kDenseTolerance);
    EXPECT_LT((mboa.variance() - dense.variance).cwiseAbs().maxCoeff(), kDenseTolerance);
    const double value = damaged_performance(repertoire, proposal.entry_index);
    mboa.observe(value);
    observed.push_back(proposal.entry_index);
    values.push_back(value);
  }
  EXPECT_TRUE(mboa.should_stop());
}

TEST(MboaTest, EveryProposalIsTheBruteForceUcbArgmaxWithThePapersKappa) {
  expect_brute_force_proposals(0.05);
}

TEST(MboaTest, EveryProposalIsTheBruteForceUcbArgmaxWithAnExploringKappa) {
  expect_brute_force_proposals(0.3);
}

// the full-size case (15,625 entries, 6-D): M-BOA's incremental posterior picks the same 20
// entries as a GaussianProcess re-predicting all entries with predict_all before each trial
TEST(MboaTest, ProposalsOnAFullSizeMapEqualThePredictAllArgmax) {
  const Repertoire repertoire = test_support::random_repertoire(15625, 6, 15625);
  const MboaConfig config;
  Mboa mboa(repertoire, config);
  gp::GaussianProcess gp(config.gp_config(), 6);
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  for (int trial = 0; trial < config.max_trials; ++trial) {
    gp.predict_all(repertoire.descriptors(), repertoire.priors(), mean, variance);
    const UcbChoice expected = ucb_argmax(mean, variance, config.ucb_kappa);
    const Proposal proposal = mboa.propose();
    ASSERT_EQ(proposal.entry_index, expected.index) << "trial " << trial;
    EXPECT_NEAR(proposal.ucb, expected.ucb, kDenseTolerance);
    const double value = damaged_performance(repertoire, proposal.entry_index);
    mboa.observe(value);
    gp.add_sample(repertoire.descriptors().row(proposal.entry_index).transpose(), value,
                  repertoire.prior(proposal.entry_index));
  }
}

TEST(MboaTest, TraceRecordsEveryTrial) {
  const Repertoire repertoire = test_support::random_repertoire(300, 3, 4);
  Mboa mboa(repertoire, MboaConfig{.stop_ratio = 1.0, .max_trials = 8});
  double best = -std::numeric_limits<double>::infinity();
  while (!mboa.should_stop()) {
    const Proposal proposal = mboa.propose();
    const double value = damaged_performance(repertoire, proposal.entry_index);
    mboa.observe(value);
    best = std::max(best, value);
    const Trial& trial = mboa.result().trace.back();
    EXPECT_EQ(trial.proposal.entry_index, proposal.entry_index);
    EXPECT_EQ(trial.observed, value);
    EXPECT_EQ(trial.best_observed, best);
    EXPECT_EQ(trial.max_mean, mboa.mean().maxCoeff());
    EXPECT_EQ(trial.stop_threshold, 1.0 * trial.max_mean);
    EXPECT_EQ(trial.stop_met, best >= trial.max_mean);
  }
  const AdaptationResult& result = mboa.result();
  EXPECT_EQ(result.best().observed, best);
  EXPECT_EQ(result.trace[static_cast<std::size_t>(result.best_trial_index)].observed, best);
}

// three entries 10 apart (k ≈ 6e-22 between them): each observation only moves its own entry,
// μ = P + (y − P) / (1 + σ_n²) there and σ² = 1 − 1 / (1 + σ_n²)
TEST(MboaTest, StopsWhenBestObservedReachesNinetyPercentOfTheMaxPredictedMean) {
  const Repertoire repertoire = test_support::line_repertoire({0.0, 10.0, 20.0}, {1.0, 0.8, 0.5});
  Mboa mboa(repertoire);
  const double shrink = 1.0 / 1.001;

  ASSERT_EQ(mboa.propose().entry_index, 0);
  mboa.observe(0.5);  // μ0 = 0.5005, max μ = 0.8 (entry 1): 0.5 < 0.72
  EXPECT_NEAR(mboa.mean()(0), 1.0 + (0.5 - 1.0) * shrink, kClosedFormTolerance);
  EXPECT_NEAR(mboa.result().trace[0].max_mean, 0.8, kClosedFormTolerance);
  EXPECT_NEAR(mboa.result().trace[0].stop_threshold, 0.72, kClosedFormTolerance);
  EXPECT_FALSE(mboa.should_stop());
  EXPECT_EQ(mboa.result().stop_reason, StopReason::kRunning);

  // UCB: entry 1 0.85 > entry 2 0.55 > entry 0 0.5005 + 0.05·√(1 − 1/1.001)
  const Proposal second = mboa.propose();
  ASSERT_EQ(second.entry_index, 1);
  EXPECT_NEAR(second.ucb, 0.85, kClosedFormTolerance);
  mboa.observe(0.75);  // μ1 = 0.8 − 0.05/1.001 = max μ; 0.9 · 0.75005 = 0.675 ≤ 0.75
  const double max_mean = 0.8 + (0.75 - 0.8) * shrink;
  EXPECT_NEAR(mboa.result().trace[1].max_mean, max_mean, kClosedFormTolerance);
  EXPECT_NEAR(mboa.result().trace[1].stop_threshold, 0.9 * max_mean, kClosedFormTolerance);
  EXPECT_TRUE(mboa.result().trace[1].stop_met);
  EXPECT_TRUE(mboa.should_stop());
  EXPECT_EQ(mboa.result().stop_reason, StopReason::kCriterionMet);
  EXPECT_EQ(mboa.result().best().proposal.entry_index, 1);
  EXPECT_EQ(mboa.result().best().observed, 0.75);
  EXPECT_EQ(mboa.num_trials(), 2);
}

TEST(MboaTest, StopsAtTheTrialBudgetWhenTheCriterionNeverHolds) {
  const Repertoire repertoire = test_support::line_repertoire({0.0, 10.0, 20.0}, {1.0, 0.8, 0.7});
  Mboa mboa(repertoire, MboaConfig{.max_trials = 2});
  ASSERT_EQ(mboa.propose().entry_index, 0);
  mboa.observe(0.3);  // max μ = 0.8: 0.3 < 0.72
  EXPECT_FALSE(mboa.should_stop());
  ASSERT_EQ(mboa.propose().entry_index, 1);
  mboa.observe(0.2);  // max μ = 0.7 (entry 2): 0.3 < 0.63
  EXPECT_FALSE(mboa.result().trace[1].stop_met);
  EXPECT_NEAR(mboa.result().trace[1].max_mean, 0.7, kClosedFormTolerance);
  EXPECT_TRUE(mboa.should_stop());
  EXPECT_EQ(mboa.result().stop_reason, StopReason::kBudgetExhausted);
  EXPECT_EQ(mboa.result().best().proposal.entry_index, 0);
  EXPECT_THAT([&] { static_cast<void>(mboa.propose()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("max_trials = 2")));
}

// the absolute stop rule (the arm's "within 5 cm"): the ratio rule no longer applies
TEST(MboaTest, StopValueReplacesTheRatioRule) {
  const Repertoire repertoire = test_support::line_repertoire({0.0, 10.0, 20.0}, {1.0, 0.2, 0.1});
  MboaConfig config;
  config.stop_value = 0.95;
  Mboa mboa(repertoire, config);
  ASSERT_EQ(mboa.propose().entry_index, 0);
  // max μ = μ0 ≈ 0.9001: the ratio rule would stop (0.9 ≥ 0.81), the absolute one does not
  mboa.observe(0.9);
  EXPECT_TRUE(stop_criterion_met(0.9, mboa.result().trace[0].max_mean, 0.9));
  EXPECT_EQ(mboa.result().trace[0].stop_threshold, 0.95);
  EXPECT_FALSE(mboa.result().trace[0].stop_met);
  EXPECT_FALSE(mboa.should_stop());
  // UCB ≈ 0.9017 > 0.25; then an observation at the stop value itself: stop
  ASSERT_EQ(mboa.propose().entry_index, 0);
  mboa.observe(0.95);
  EXPECT_TRUE(mboa.result().trace[1].stop_met);
  EXPECT_TRUE(mboa.should_stop());
  EXPECT_EQ(mboa.result().stop_reason, StopReason::kCriterionMet);
  EXPECT_EQ(mboa.result().best().observed, 0.95);
}

TEST(MboaTest, StopCriterionHoldsAtEquality) {
  EXPECT_TRUE(stop_criterion_met(0.9, 1.0, 0.9));
  EXPECT_FALSE(stop_criterion_met(std::nextafter(0.9, 0.0), 1.0, 0.9));
  EXPECT_TRUE(stop_criterion_met(1.0, 1.0, 1.0));
}

// the entry observed best stays the UCB argmax, so M-BOA proposes it again; the two
// observations act as independent noisy samples: μ = P + (r₁ + r₂)/(2 + σ_n²),
// σ² = σ_n²/(2 + σ_n²); the best tested is the single highest observation
TEST(MboaTest, RepeatedEntryIsTestedAgainAsAnIndependentObservation) {
  const Repertoire repertoire = test_support::line_repertoire({0.0, 10.0}, {1.0, 0.1});
  Mboa mboa(repertoire);
  ASSERT_EQ(mboa.propose().entry_index, 0);
  mboa.observe(0.95);
  EXPECT_TRUE(mboa.should_stop());  // 0.95 ≥ 0.9 · 0.95005
  // proposing after the stop criterion is allowed (fixed-budget comparisons)
  const Proposal again = mboa.propose();
  ASSERT_EQ(again.entry_index, 0);
  mboa.observe(0.9);
  EXPECT_NEAR(mboa.mean()(0), 1.0 + (-0.05 - 0.1) / 2.001, kClosedFormTolerance);
  EXPECT_NEAR(mboa.variance()(0), 0.001 / 2.001, kClosedFormTolerance);
  EXPECT_EQ(mboa.result().best_trial_index, 0);
  EXPECT_EQ(mboa.result().best().observed, 0.95);
  EXPECT_EQ(mboa.posterior().num_observations(), 2);
}

TEST(MboaTest, EqualObservationsKeepTheEarliestAsBest) {
  const Repertoire repertoire = test_support::line_repertoire({0.0, 10.0, 20.0}, {1.0, 0.9, 0.8});
  Mboa mboa(repertoire, MboaConfig{.stop_ratio = 1.0});
  static_cast<void>(mboa.propose());
  mboa.observe(0.4);
  static_cast<void>(mboa.propose());
  mboa.observe(0.4);
  EXPECT_EQ(mboa.result().best_trial_index, 0);
}

TEST(MboaTest, ProtocolIsOneObservationPerProposal) {
  const Repertoire repertoire = test_support::random_repertoire(20, 2, 8);
  Mboa mboa(repertoire);
  EXPECT_THAT([&] { mboa.observe(1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no proposal is waiting")));
  EXPECT_THAT([&] { static_cast<void>(mboa.result().best()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no trial observed yet")));
  static_cast<void>(mboa.propose());
  EXPECT_TRUE(mboa.has_pending_proposal());
  EXPECT_THAT([&] { static_cast<void>(mboa.propose()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("still waiting")));
  EXPECT_THAT([&] { static_cast<void>(mboa.propose_entry(3)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("still waiting")));
  EXPECT_THAT([&] { mboa.observe(std::numeric_limits<double>::quiet_NaN()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("value = nan")));
  mboa.observe(1.0);  // the proposal was still pending
  EXPECT_THAT([&] { mboa.observe(1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no proposal is waiting")));
  EXPECT_EQ(mboa.num_trials(), 1);
  EXPECT_THAT([&] { static_cast<void>(mboa.propose_entry(20)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("entry_index = 20")));
}

TEST(MboaTest, ProposeEntryReportsThatEntrysPosterior) {
  const Repertoire repertoire = test_support::random_repertoire(100, 3, 9);
  Mboa mboa(repertoire);
  static_cast<void>(mboa.propose());
  mboa.observe(0.3);
  const Proposal chosen = mboa.propose_entry(42);
  EXPECT_EQ(chosen.entry_index, 42);
  EXPECT_EQ(chosen.mean, mboa.mean()(42));
  EXPECT_EQ(chosen.stddev, std::sqrt(mboa.variance()(42)));
  mboa.observe(0.2);
  EXPECT_EQ(mboa.result().trace[1].proposal.entry_index, 42);
}

TEST(MboaTest, UcbArgmaxTakesTheLowestIndexOnTiesAndReadsNegativeVarianceAsZero) {
  const Eigen::Vector4d mean(1.0, 2.0, 2.0, 1.9);
  const Eigen::Vector4d variance(0.0, 0.0, 0.0, -1e-17);
  const UcbChoice choice = ucb_argmax(mean, variance, 0.5);
  EXPECT_EQ(choice.index, 1);
  EXPECT_EQ(choice.ucb, 2.0);
  EXPECT_THAT([&] { static_cast<void>(ucb_argmax(mean, Eigen::Vector3d::Zero(), 0.5)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("4 means and 3 variances")));
}

TEST(MboaConfigTest, DefaultsAreThePapers) {
  const MboaConfig config;
  EXPECT_EQ(config.ucb_kappa, 0.05);
  EXPECT_EQ(config.stop_ratio, 0.9);
  EXPECT_EQ(config.max_trials, 20);
  EXPECT_EQ(config.noise_variance, 0.001);
  EXPECT_FALSE(config.stop_value.has_value());
  ASSERT_TRUE(std::holds_alternative<gp::Matern52>(config.kernel));
  EXPECT_EQ(std::get<gp::Matern52>(config.kernel).length_scale, 0.4);
  EXPECT_EQ(std::get<gp::Matern52>(config.kernel).signal_variance, 1.0);
  EXPECT_NO_THROW(config.validate());
}

TEST(MboaConfigTest, ValidateNamesFieldValueAndExpectation) {
  const auto expect_error = [](const MboaConfig& config, const char* text) {
    EXPECT_THAT([&] { config.validate(); }, ThrowsMessage<ConfigError>(HasSubstr(text)));
  };
  expect_error(MboaConfig{.ucb_kappa = -0.1}, "ucb_kappa = -0.1, expected a finite value >= 0");
  expect_error(MboaConfig{.ucb_kappa = std::numeric_limits<double>::infinity()}, "ucb_kappa = inf");
  expect_error(MboaConfig{.stop_ratio = 0.0}, "stop_ratio = 0, expected a value in (0, 1]");
  expect_error(MboaConfig{.stop_ratio = 1.5}, "stop_ratio = 1.5");
  expect_error(MboaConfig{.stop_ratio = std::numeric_limits<double>::quiet_NaN()},
               "stop_ratio = nan");
  expect_error(MboaConfig{.max_trials = 0}, "max_trials = 0, expected >= 1");
  expect_error(MboaConfig{.stop_value = std::numeric_limits<double>::quiet_NaN()},
               "stop_value = nan, expected a finite performance level (or unset)");
  expect_error(MboaConfig{.noise_variance = 0.0},
               "noise_variance = 0, expected a finite value > 0");
  expect_error(MboaConfig{.kernel = gp::Matern52{.length_scale = -1.0}},
               "kernel: gp::Matern52: length_scale = -1");
  const Repertoire repertoire = test_support::random_repertoire(5, 2, 1);
  EXPECT_THAT([&] { Mboa mboa(repertoire, MboaConfig{.max_trials = -3}); },
              ThrowsMessage<ConfigError>(HasSubstr("max_trials = -3")));
}

}  // namespace
}  // namespace ite::adapt
