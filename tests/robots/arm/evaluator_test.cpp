// The arm as a qd::Evaluator, its grid and its adaptation helpers.
#include "ite/robots/arm/evaluator.hpp"

#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/arm/adaptation.hpp"

namespace ite::robots::arm {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kTolerance = 1e-12;

TEST(ArmEvaluatorTest, FitnessIsMinusTheAngleVarianceAndDescriptorTheEndEffector) {
  ArmEvaluator evaluator;
  EXPECT_EQ(evaluator.genome_dim(), 8);
  EXPECT_EQ(evaluator.descriptor_dim(), 2);
  const qd::Evaluation straight = evaluator.evaluate(std::vector<double>(8, 0.5));
  EXPECT_TRUE(straight.valid);
  EXPECT_NEAR(straight.fitness, 0.0, kTolerance);
  EXPECT_NEAR(straight.descriptor[0], 0.0, kTolerance);
  EXPECT_NEAR(straight.descriptor[1], 0.62, kTolerance);
  // joint 0 at +90 (genome 1), the rest straight: along -x; variance (pi/2)^2 * 7/64
  std::vector<double> genome(8, 0.5);
  genome[0] = 1.0;
  const qd::Evaluation bent = evaluator.evaluate(genome);
  EXPECT_NEAR(bent.descriptor[0], -0.62, kTolerance);
  EXPECT_NEAR(bent.descriptor[1], 0.0, kTolerance);
  EXPECT_NEAR(bent.fitness, -std::pow(std::numbers::pi / 2, 2) * 7.0 / 64.0, kTolerance);
}

TEST(ArmEvaluatorTest, DamageChangesTheDescriptorAndTheFitness) {
  ArmEvaluator evaluator(parse_damages({"stuck:0"}));
  const qd::Evaluation e = evaluator.evaluate(std::vector<double>(8, 0.5));
  EXPECT_NEAR(e.descriptor[0], -0.62 / std::sqrt(2.0), kTolerance);
  EXPECT_NEAR(e.fitness, -std::pow(std::numbers::pi / 4, 2) * 7.0 / 64.0, kTolerance);
}

TEST(ArmGridTest, SquareAroundTheBaseWithUniformBins) {
  const qd::Grid grid(grid_config());
  EXPECT_EQ(grid.num_cells(), 100 * 100);
  // the straight arm's tip (0, 0.62) is in the top row, middle column (x = 0 starts bin 50)
  EXPECT_EQ(grid.index_of(std::vector<double>{0.0, 0.62}), 50 * 100 + 99);
  EXPECT_EQ(grid.index_of(std::vector<double>{-0.62, -0.62}), 0);
  EXPECT_THAT([] { (void)grid_config(0); },
              ThrowsMessage<ConfigError>(HasSubstr("cells_per_dim = 0, expected >= 1")));
}

TEST(ArmAdaptationTest, RepertoirePriorIsMinusTheDistanceOfTheDescriptorToTheTarget) {
  std::vector<qd::Elite> elites(2);
  elites[0] = qd::Elite{.genome = std::vector<double>(8, 0.5),
                        .fitness = -0.1,
                        .descriptor = {0.0, 0.62},
                        .cell_index = 3,
                        .evaluation_index = 0};
  elites[1] = qd::Elite{.genome = std::vector<double>(8, 0.25),
                        .fitness = -0.2,
                        .descriptor = {0.3, 0.2},
                        .cell_index = 9,
                        .evaluation_index = 1};
  const adapt::Repertoire r = target_repertoire(elites, Point{0.0, 0.2});
  EXPECT_NEAR(r.prior(0), -0.42, kTolerance);
  EXPECT_NEAR(r.prior(1), -0.3, kTolerance);
  EXPECT_EQ(r.cell_index(1), 9);
  EXPECT_EQ(r.genome(1)[0], 0.25);
  elites[1].descriptor = {1.0, 2.0, 3.0};
  EXPECT_THAT([&] { (void)target_repertoire(elites, Point{}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("not an arm map?")));
}

TEST(ArmAdaptationTest, ReachPerformanceIsMinusTheDistanceOfTheDamagedTip) {
  const std::vector<double> straight(8, 0.5);
  EXPECT_NEAR(reach_performance(straight, {}, Point{0.0, 0.32}), -0.3, kTolerance);
  const Damage stuck0 = parse_damages({"stuck:0"});
  const double h = 0.62 / std::sqrt(2.0);
  EXPECT_NEAR(reach_performance(straight, stuck0, Point{-h, h}), 0.0, kTolerance);
}

TEST(ArmAdaptationTest, ExperimentTargetsAreReachableByTheDamagedArm) {
  for (const DamageCondition& c : paper_damage_set()) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      const Point t = experiment_target(c.damage, seed);
      const double r = std::hypot(t.x_m, t.y_m);
      EXPECT_GE(r, 0.3);
      EXPECT_LE(r, 0.55);
      EXPECT_LT(closest_reachable(t, c.damage).distance_m, 1e-3) << c.name;
      EXPECT_EQ(experiment_target(c.damage, seed), t);  // deterministic
    }
  }
}

TEST(ArmAdaptationTest, ConfigsAreTheArmsParameters) {
  const adapt::MboaConfig m = mboa_config();
  EXPECT_EQ(m.ucb_kappa, 0.3);
  EXPECT_EQ(m.noise_variance, 0.03);
  EXPECT_EQ(std::get<gp::Matern52>(m.kernel).length_scale, 0.1);
  ASSERT_TRUE(m.stop_value.has_value());
  EXPECT_EQ(*m.stop_value, -0.05);
  EXPECT_EQ(m.max_trials, 30);
  const adapt::BoParamsConfig b = bo_config(12);
  EXPECT_EQ(b.genome_dim, 8);
  EXPECT_EQ(b.max_trials, 12);
  EXPECT_EQ(b.ucb_kappa, 0.3);
  // the same stop rule as M-BOA's: within 5 cm (ite adapt --robot arm --method bo stops there)
  ASSERT_TRUE(b.stop_value.has_value());
  EXPECT_EQ(*b.stop_value, -0.05);
}

}  // namespace
}  // namespace ite::robots::arm
