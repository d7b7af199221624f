#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "adapt/test_support.hpp"
#include "ite/adapt/bo_no_prior.hpp"
#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/random_search.hpp"
#include "ite/core/error.hpp"

namespace ite::adapt {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kDenseTolerance = 1e-9;
// one Kohl & Stone step recomputed in the test (same sums, possibly another order)
constexpr double kStepTolerance = 1e-12;

// runs an adapter to its end on `performance(proposal)`
template <typename Performance>
void run(Adapter& adapter, Performance performance) {
  while (!adapter.should_stop()) {
    const Proposal proposal = adapter.propose();
    adapter.observe(performance(proposal));
  }
}

std::vector<std::int64_t> entries_of(const AdaptationResult& result) {
  std::vector<std::int64_t> entries;
  for (const Trial& trial : result.trace) {
    entries.push_back(trial.proposal.entry_index);
  }
  return entries;
}

// ---------------------------------------------------------------------------------------------
// RandomSearch

TEST(RandomSearchTest, NeverRepeatsAndStopsWhenEveryEntryIsTested) {
  const Repertoire repertoire = test_support::random_repertoire(50, 2, 1);
  RandomSearch search(repertoire, RandomSearchConfig{.max_trials = 80}, Rng(7));
  EXPECT_EQ(search.budget(), 50);
  run(search, [](const Proposal& p) { return p.prior * 0.5; });
  const std::vector<std::int64_t> entries = entries_of(search.result());
  ASSERT_EQ(entries.size(), 50U);
  EXPECT_EQ(std::set<std::int64_t>(entries.begin(), entries.end()).size(), 50U);
  EXPECT_EQ(search.result().stop_reason, StopReason::kBudgetExhausted);
  EXPECT_THAT([&] { static_cast<void>(search.propose()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("budget")));
  // the best tested is the best prior here
  EXPECT_EQ(search.result().best().proposal.entry_index, repertoire.best_entry());
}

TEST(RandomSearchTest, IsSeedReproducibleAndCarriesTheEntry) {
  const Repertoire repertoire = test_support::random_repertoire(1000, 3, 2);
  const auto entries_for_seed = [&](std::uint64_t seed) {
    RandomSearch search(repertoire, RandomSearchConfig{.max_trials = 20}, Rng(seed));
    run(search, [](const Proposal&) { return 1.0; });
    EXPECT_FALSE(search.result().trace.front().stop_met);
    return entries_of(search.result());
  };
  EXPECT_EQ(entries_for_seed(3), entries_for_seed(3));
  EXPECT_NE(entries_for_seed(3), entries_for_seed(4));

  RandomSearch search(repertoire, RandomSearchConfig{}, Rng(5));
  const Proposal proposal = search.propose();
  EXPECT_EQ(proposal.cell_index, repertoire.cell_index(proposal.entry_index));
  EXPECT_EQ(proposal.prior, repertoire.prior(proposal.entry_index));
  EXPECT_EQ(proposal.descriptor, repertoire.descriptor(proposal.entry_index));
  EXPECT_TRUE(std::isnan(proposal.mean) && std::isnan(proposal.stddev) && std::isnan(proposal.ucb));
  // the first draw is one uniform_int(n) of the generator
  Rng rng(5);
  EXPECT_EQ(proposal.entry_index, static_cast<std::int64_t>(rng.uniform_int(1000)));
}

TEST(RandomSearchTest, ConfigAndProtocolErrors) {
  const Repertoire repertoire = test_support::random_repertoire(5, 2, 1);
  EXPECT_THAT([&] { RandomSearch search(repertoire, RandomSearchConfig{.max_trials = 0}, Rng(1)); },
              ThrowsMessage<ConfigError>(HasSubstr("max_trials = 0, expected >= 1")));
  RandomSearch search(repertoire, RandomSearchConfig{}, Rng(1));
  EXPECT_THAT([&] { search.observe(1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no proposal is waiting")));
  static_cast<void>(search.propose());
  EXPECT_THAT([&] { static_cast<void>(search.propose()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("still waiting")));
}

// ---------------------------------------------------------------------------------------------
// BoNoPrior

TEST(BoNoPriorTest, UsesTheMeanMapFitnessAndARandomFirstTrialThenTheUcbArgmax) {
  const Repertoire repertoire = test_support::random_repertoire(300, 6, 11);
  const MboaConfig config{.max_trials = 12};
  BoNoPrior bo(repertoire, config, Rng(21));
  const double constant = repertoire.mean_prior();
  EXPECT_EQ(bo.prior_mean(), constant);
  const Eigen::VectorXd flat = Eigen::VectorXd::Constant(300, constant);

  std::vector<std::int64_t> observed;
  std::vector<double> values;
  Rng first_draw(21);
  while (!bo.should_stop()) {
    const Proposal proposal = bo.propose();
    EXPECT_EQ(proposal.prior, constant);
    if (observed.empty()) {
      EXPECT_EQ(proposal.entry_index, static_cast<std::int64_t>(first_draw.uniform_int(300)));
    } else {
      const test_support::DensePosterior dense = test_support::dense_posterior(
          repertoire.descriptors(), flat, observed, values, 0.4, 1.0, 0.001);
      EXPECT_EQ(proposal.entry_index, test_support::brute_force_argmax(dense, 0.05));
      EXPECT_NEAR(proposal.mean, dense.mean(proposal.entry_index), kDenseTolerance);
    }
    // the real performance follows the map, which this baseline does not know
    const double value = repertoire.prior(proposal.entry_index);
    bo.observe(value);
    observed.push_back(proposal.entry_index);
    values.push_back(value);
  }
  // fixed budget: all 12 trials even though the stop test is met on the way
  EXPECT_EQ(bo.num_trials(), 12);
  EXPECT_EQ(bo.result().stop_reason, StopReason::kBudgetExhausted);
  EXPECT_TRUE(std::any_of(bo.result().trace.begin(), bo.result().trace.end(),
                          [](const Trial& t) { return t.stop_met; }));
  EXPECT_EQ(bo.result().trace.size(), 12U);
  EXPECT_EQ(bo.result().best().observed, *std::max_element(values.begin(), values.end()));
}

TEST(BoNoPriorTest, TakesAnExplicitConstant) {
  const Repertoire repertoire = test_support::random_repertoire(30, 2, 12);
  BoNoPrior bo(repertoire, MboaConfig{}, Rng(1), 0.0);
  EXPECT_EQ(bo.prior_mean(), 0.0);
  EXPECT_EQ(bo.propose().prior, 0.0);
  EXPECT_THAT(
      [&] {
        BoNoPrior bad(repertoire, MboaConfig{}, Rng(1), std::numeric_limits<double>::quiet_NaN());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("expected finite")));
}

// ---------------------------------------------------------------------------------------------
// BoParams

// a concave test function of the 36 parameters, maximum 0 at c_j = 0.3 + 0.4 j/35
double concave(const std::vector<double>& p) {
  double sum = 0.0;
  for (std::size_t j = 0; j < p.size(); ++j) {
    const double c = 0.3 + 0.4 * static_cast<double>(j) / 35.0;
    sum += (p[j] - c) * (p[j] - c);
  }
  return -sum;
}

// like the hexapod's distances, mostly above the prior mean 0 (random points score ≈ 0.3):
// the GP then exploits around good controllers instead of only exploring
double shifted_concave(const std::vector<double>& p) {
  return 3.0 + concave(p);
}

TEST(BoParamsTest, StaysInTheUnitCubeIsSeedReproducibleAndImproves) {
  const BoParamsConfig config{
      .max_trials = 15, .num_random_candidates = 300, .num_local_candidates = 300};
  const auto session = [&](std::uint64_t seed) {
    BoParams bo(config, Rng(seed));
    run(bo, [](const Proposal& p) { return shifted_concave(p.genome); });
    return bo.result();
  };
  const AdaptationResult result = session(17);
  ASSERT_EQ(result.trace.size(), 15U);
  EXPECT_EQ(result.stop_reason, StopReason::kBudgetExhausted);
  for (const Trial& trial : result.trace) {
    ASSERT_EQ(trial.proposal.genome.size(), 36U);
    for (const double value : trial.proposal.genome) {
      EXPECT_GE(value, 0.0);
      EXPECT_LE(value, 1.0);
    }
    EXPECT_EQ(trial.proposal.entry_index, kNoEntry);
    EXPECT_TRUE(trial.proposal.descriptor.empty());
    EXPECT_TRUE(std::isnan(trial.max_mean));
  }
  EXPECT_GT(result.best().observed, result.trace.front().observed);

  const AdaptationResult again = session(17);
  for (std::size_t t = 0; t < result.trace.size(); ++t) {
    EXPECT_EQ(again.trace[t].proposal.genome, result.trace[t].proposal.genome);
  }
  EXPECT_NE(session(18).trace[3].proposal.genome, result.trace[3].proposal.genome);
}

TEST(BoParamsTest, StartsFromTheGivenControllerAndReportsTheGpPrediction) {
  const std::vector<double> start(36, 0.5);
  BoParams bo(
      BoParamsConfig{.max_trials = 4, .num_random_candidates = 50, .num_local_candidates = 50},
      Rng(3), start);
  const Proposal first = bo.propose();
  EXPECT_EQ(first.genome, start);
  EXPECT_EQ(first.mean, 0.0);
  EXPECT_EQ(first.stddev, 1.0);
  bo.observe(concave(first.genome));
  const Proposal second = bo.propose();
  const gp::Prediction prediction =
      bo.gp().predict(Eigen::Map<const Eigen::VectorXd>(second.genome.data(), 36), 0.0);
  EXPECT_EQ(second.mean, prediction.mean);
  EXPECT_EQ(second.stddev, std::sqrt(prediction.variance));
  EXPECT_EQ(second.ucb, prediction.mean + 0.05 * std::sqrt(prediction.variance));
}

TEST(BoParamsTest, ConfigErrors) {
  const auto expect_error = [](const BoParamsConfig& config, const char* text) {
    EXPECT_THAT([&] { config.validate(); }, ThrowsMessage<ConfigError>(HasSubstr(text)));
  };
  EXPECT_NO_THROW(BoParamsConfig{}.validate());
  expect_error(BoParamsConfig{.genome_dim = 0}, "genome_dim = 0, expected >= 1");
  expect_error(BoParamsConfig{.max_trials = 0}, "max_trials = 0");
  expect_error(BoParamsConfig{.ucb_kappa = -1.0}, "ucb_kappa = -1");
  expect_error(BoParamsConfig{.noise_variance = 0.0}, "noise_variance = 0");
  expect_error(BoParamsConfig{.kernel = gp::Matern52{.length_scale = 0.0}},
               "kernel: gp::Matern52: length_scale = 0");
  expect_error(BoParamsConfig{.prior_mean = std::numeric_limits<double>::quiet_NaN()},
               "prior_mean = nan");
  expect_error(BoParamsConfig{.num_random_candidates = 0}, "num_random_candidates = 0");
  expect_error(BoParamsConfig{.num_local_candidates = -1}, "num_local_candidates = -1");
  expect_error(BoParamsConfig{.local_stddev = 0.0}, "local_stddev = 0");
  expect_error(BoParamsConfig{.refine_initial_step = 1.5}, "refine_initial_step = 1.5");
  expect_error(BoParamsConfig{.refine_num_steps = -1}, "refine_num_steps = -1");
  expect_error(BoParamsConfig{.refine_max_sweeps = 0}, "refine_max_sweeps = 0");
  EXPECT_THAT([] { BoParams bo(BoParamsConfig{}, Rng(1), std::vector<double>(35, 0.5)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("35 values, expected 36")));
  EXPECT_THAT([] { BoParams bo(BoParamsConfig{}, Rng(1), std::vector<double>(36, 1.5)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("start[0] = 1.5")));
}

// ---------------------------------------------------------------------------------------------
// PolicyGradient

TEST(PolicyGradientTest, OneIterationIsKohlAndStonesStep) {
  const PolicyGradientConfig config{.max_trials = 15};
  const std::vector<double> start(36, 0.5);  // no clipping at ±ε
  PolicyGradient pg(config, start, Rng(99));
  std::vector<std::vector<int>> signs;
  std::vector<double> scores;
  run(pg, [&](const Proposal& p) {
    std::vector<int> s;
    for (std::size_t j = 0; j < 36; ++j) {
      s.push_back(static_cast<int>(std::lround((p.genome[j] - start[j]) / config.epsilon)));
    }
    signs.push_back(s);
    scores.push_back(concave(p.genome));
    return scores.back();
  });
  ASSERT_EQ(pg.num_iterations(), 1);
  ASSERT_EQ(scores.size(), 15U);
  // the step, written out from Kohl & Stone (2004)
  std::vector<double> a(36, 0.0);
  for (std::size_t j = 0; j < 36; ++j) {
    double sum_plus = 0.0, sum_zero = 0.0, sum_minus = 0.0;
    int n_plus = 0, n_zero = 0, n_minus = 0;
    for (std::size_t k = 0; k < 15; ++k) {
      if (signs[k][j] > 0) {
        sum_plus += scores[k];
        ++n_plus;
      } else if (signs[k][j] < 0) {
        sum_minus += scores[k];
        ++n_minus;
      } else {
        sum_zero += scores[k];
        ++n_zero;
      }
    }
    if (n_plus == 0 || n_minus == 0) {
      continue;
    }
    const double plus = sum_plus / n_plus;
    const double minus = sum_minus / n_minus;
    const double zero = n_zero > 0 ? sum_zero / n_zero : -std::numeric_limits<double>::infinity();
    a[j] = (zero > plus && zero > minus) ? 0.0 : plus - minus;
  }
  double norm = 0.0;
  for (const double v : a) {
    norm += v * v;
  }
  norm = std::sqrt(norm);
  ASSERT_GT(norm, 0.0);
  for (std::size_t j = 0; j < 36; ++j) {
    EXPECT_NEAR(pg.policy()[j], start[j] + config.step_size * a[j] / norm, kStepTolerance)
        << "parameter " << j;
  }
}

TEST(PolicyGradientTest, ClimbsAConcaveFunctionFromAStartPoint) {
  // start 0.25 away from the optimum along every parameter (‖π₀ − c‖ = 1.5)
  std::vector<double> start(36);
  for (std::size_t j = 0; j < 36; ++j) {
    const double c = 0.3 + 0.4 * static_cast<double>(j) / 35.0;
    start[j] = j % 2 == 0 ? c + 0.25 : c - 0.25;
  }
  PolicyGradient pg(PolicyGradientConfig{.max_trials = 450}, start, Rng(5));
  run(pg, [](const Proposal& p) { return concave(p.genome); });
  EXPECT_EQ(pg.num_iterations(), 30);
  // distance to the optimum more than halved; policy and every tested policy in [0, 1]
  EXPECT_LT(-concave(pg.policy()), 0.25 * -concave(start));
  EXPECT_GT(pg.result().best().observed, concave(start));
  for (const Trial& trial : pg.result().trace) {
    for (const double value : trial.proposal.genome) {
      ASSERT_GE(value, 0.0);
      ASSERT_LE(value, 1.0);
    }
  }
}

TEST(PolicyGradientTest, PerturbationsAreClippedAndTheBudgetIsFixed) {
  PolicyGradient pg(PolicyGradientConfig{.max_trials = 20}, std::vector<double>(36, 1.0), Rng(4));
  run(pg, [](const Proposal& p) { return concave(p.genome); });
  EXPECT_EQ(pg.num_trials(), 20);  // one full iteration and 5 trials of the next
  EXPECT_EQ(pg.num_iterations(), 1);
  EXPECT_EQ(pg.result().stop_reason, StopReason::kBudgetExhausted);
  for (const Trial& trial : pg.result().trace) {
    for (const double value : trial.proposal.genome) {
      ASSERT_LE(value, 1.0);
      ASSERT_GE(value, 0.95 - 0.1);  // within ε of the policy, which moved at most η
    }
  }
}

TEST(PolicyGradientTest, ConfigErrors) {
  const auto expect_error = [](const PolicyGradientConfig& config, const char* text) {
    EXPECT_THAT([&] { config.validate(); }, ThrowsMessage<ConfigError>(HasSubstr(text)));
  };
  const PolicyGradientConfig defaults;
  EXPECT_EQ(defaults.epsilon, 0.05);
  EXPECT_EQ(defaults.step_size, 0.1);
  EXPECT_EQ(defaults.num_policies_per_iteration, 15);
  expect_error(PolicyGradientConfig{.max_trials = 0}, "max_trials = 0");
  expect_error(PolicyGradientConfig{.epsilon = 0.0}, "epsilon = 0, expected a value in (0, 1]");
  expect_error(PolicyGradientConfig{.step_size = -0.1}, "step_size = -0.1");
  expect_error(PolicyGradientConfig{.num_policies_per_iteration = 1},
               "num_policies_per_iteration = 1, expected >= 2");
  EXPECT_THAT([] { PolicyGradient pg(PolicyGradientConfig{}, {}, Rng(1)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("empty")));
  EXPECT_THAT(
      [] {
        PolicyGradient pg(PolicyGradientConfig{}, {0.5, -0.5}, Rng(1));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("start_policy[1] = -0.5")));
}

}  // namespace
}  // namespace ite::adapt
