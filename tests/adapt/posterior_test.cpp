#include "ite/adapt/posterior.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "adapt/test_support.hpp"
#include "ite/core/error.hpp"
#include "ite/gp/gaussian_process.hpp"

namespace ite::adapt {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// incremental update against GaussianProcess::predict_all (the brief's bound)
constexpr double kPredictAllTolerance = 1e-9;
// against the test's dense full-pivot LU solve
constexpr double kDenseTolerance = 1e-9;

// observes a fixed sequence with repeats (entries 7 and 123 twice) and checks the posterior of
// every candidate against a GaussianProcess fed the same samples, after every observation
void expect_matches_gaussian_process(const gp::GaussianProcessConfig& config, bool reserve_first) {
  const Repertoire repertoire = test_support::random_repertoire(3000, 6, 2015);
  CandidatePosterior posterior(config, repertoire.descriptors(), repertoire.priors());
  if (reserve_first) {
    posterior.reserve(30);
  }
  gp::GaussianProcess gp(config, 6);
  test_support::Uniform uniform(7);
  std::vector<std::int64_t> sequence{7, 123, 2999, 0, 7, 1500, 123};
  for (int i = 0; i < 23; ++i) {
    sequence.push_back(static_cast<std::int64_t>(uniform.next() * 3000.0));
  }
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  for (const std::int64_t entry : sequence) {
    const double value = repertoire.prior(entry) * uniform.next(0.2, 1.0);
    posterior.add_observation(entry, value);
    gp.add_sample(repertoire.descriptors().row(entry).transpose(), value, repertoire.prior(entry));
    gp.predict_all(repertoire.descriptors(), repertoire.priors(), mean, variance);
    ASSERT_EQ(posterior.num_observations(), gp.num_samples());
    EXPECT_LT((posterior.mean() - mean).cwiseAbs().maxCoeff(), kPredictAllTolerance)
        << "after " << gp.num_samples() << " observations";
    EXPECT_LT((posterior.variance() - variance).cwiseAbs().maxCoeff(), kPredictAllTolerance)
        << "after " << gp.num_samples() << " observations";
  }
  EXPECT_EQ(posterior.observed_indices(), sequence);
}

TEST(CandidatePosteriorTest, EqualsGaussianProcessPredictAllWithMatern) {
  expect_matches_gaussian_process(gp::GaussianProcessConfig{}, true);
}

TEST(CandidatePosteriorTest, EqualsGaussianProcessPredictAllWhenGrowingWithoutReserve) {
  expect_matches_gaussian_process(gp::GaussianProcessConfig{}, false);
}

TEST(CandidatePosteriorTest, EqualsGaussianProcessPredictAllWithSquaredExponential) {
  expect_matches_gaussian_process(
      gp::GaussianProcessConfig{
          .kernel = gp::SquaredExponential{.length_scale = 0.3, .signal_variance = 2.0},
          .noise_variance = 0.01},
      true);
}

TEST(CandidatePosteriorTest, EqualsDenseSolveOfThePaperEquations) {
  const Repertoire repertoire = test_support::random_repertoire(200, 3, 99);
  CandidatePosterior posterior(gp::GaussianProcessConfig{}, repertoire.descriptors(),
                               repertoire.priors());
  std::vector<std::int64_t> observed;
  std::vector<double> values;
  for (const std::int64_t entry : {5, 17, 5, 199, 42}) {
    observed.push_back(entry);
    values.push_back(0.5 * repertoire.prior(entry) + 0.1);
    posterior.add_observation(entry, values.back());
  }
  const test_support::DensePosterior dense = test_support::dense_posterior(
      repertoire.descriptors(), repertoire.priors(), observed, values, 0.4, 1.0, 0.001);
  EXPECT_LT((posterior.mean() - dense.mean).cwiseAbs().maxCoeff(), kDenseTolerance);
  EXPECT_LT((posterior.variance() - dense.variance).cwiseAbs().maxCoeff(), kDenseTolerance);
}

TEST(CandidatePosteriorTest, WithoutDataMeanIsPriorAndVarianceIsSignalVariance) {
  const Repertoire repertoire = test_support::random_repertoire(50, 2, 3);
  const CandidatePosterior posterior(
      gp::GaussianProcessConfig{.kernel =
                                    gp::Matern52{.length_scale = 0.4, .signal_variance = 1.7}},
      repertoire.descriptors(), repertoire.priors());
  EXPECT_EQ(posterior.mean(), repertoire.priors());
  EXPECT_TRUE((posterior.variance().array() == 1.7).all());
}

TEST(CandidatePosteriorTest, ClearRestoresThePrior) {
  const Repertoire repertoire = test_support::random_repertoire(50, 2, 3);
  CandidatePosterior posterior(gp::GaussianProcessConfig{}, repertoire.descriptors(),
                               repertoire.priors());
  posterior.add_observation(3, 0.1);
  posterior.clear();
  EXPECT_EQ(posterior.num_observations(), 0);
  EXPECT_EQ(posterior.mean(), repertoire.priors());
  posterior.add_observation(4, 0.2);
  CandidatePosterior fresh(gp::GaussianProcessConfig{}, repertoire.descriptors(),
                           repertoire.priors());
  fresh.add_observation(4, 0.2);
  EXPECT_EQ(posterior.mean(), fresh.mean());
}

TEST(CandidatePosteriorTest, NoiselessRepeatThrowsAndLeavesThePosteriorUnchanged) {
  const Repertoire repertoire = test_support::random_repertoire(50, 2, 3);
  CandidatePosterior posterior(gp::GaussianProcessConfig{.noise_variance = 0.0},
                               repertoire.descriptors(), repertoire.priors());
  posterior.add_observation(10, 1.0);
  const Eigen::VectorXd mean = posterior.mean();
  const Eigen::VectorXd variance = posterior.raw_variance();
  EXPECT_THAT([&] { posterior.add_observation(10, 1.1); },
              ThrowsMessage<NumericalError>(HasSubstr("candidate 10")));
  EXPECT_EQ(posterior.num_observations(), 1);
  EXPECT_EQ(posterior.mean(), mean);
  EXPECT_EQ(posterior.raw_variance(), variance);
  posterior.add_observation(11, 0.9);  // still usable
  EXPECT_EQ(posterior.num_observations(), 2);
}

TEST(CandidatePosteriorTest, RejectsBadArguments) {
  const Repertoire repertoire = test_support::random_repertoire(5, 2, 3);
  CandidatePosterior posterior(gp::GaussianProcessConfig{}, repertoire.descriptors(),
                               repertoire.priors());
  EXPECT_THAT([&] { posterior.add_observation(5, 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("candidate_index = 5")));
  EXPECT_THAT([&] { posterior.add_observation(0, std::numeric_limits<double>::infinity()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("value = inf")));
  EXPECT_THAT(
      [&] {
        CandidatePosterior bad(gp::GaussianProcessConfig{}, repertoire.descriptors(),
                               Eigen::VectorXd::Zero(4));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("4 priors for 5 candidates")));
  EXPECT_THAT(
      [&] {
        CandidatePosterior bad(gp::GaussianProcessConfig{.noise_variance = -1.0},
                               repertoire.descriptors(), repertoire.priors());
      },
      ThrowsMessage<ConfigError>(HasSubstr("noise_variance")));
}

}  // namespace
}  // namespace ite::adapt
