// The arm's map on a fixed seed: coverage against brute-force sampling, invariants, threads.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>

#include <gtest/gtest.h>

#include "ite/core/rng.hpp"
#include "robots/arm/arm_map_support.hpp"

namespace ite::robots::arm {
namespace {

constexpr std::uint64_t kBudget = 200000;

// the cells hit by `n` uniformly random controllers (brute force, no MAP-Elites)
std::set<std::int64_t> cells_of_random_controllers(int n, std::uint64_t seed) {
  const qd::Grid grid(grid_config());
  ArmEvaluator evaluator;
  Rng rng(seed);
  std::set<std::int64_t> cells;
  std::vector<double> genome(kNumJoints);
  for (int k = 0; k < n; ++k) {
    for (double& g : genome) {
      g = rng.uniform01();
    }
    cells.insert(*grid.index_of(evaluator.evaluate(genome).descriptor));
  }
  return cells;
}

TEST(ArmMapTest, FixedSeedMapCoversTheReachableCellsBetterThanRandomSampling) {
  const auto me = test::build_map(kBudget, 1);
  const qd::Grid grid(grid_config());
  const double half_cell = 0.62 / 100.0;
  std::int64_t num_elites = 0;
  me->archive().for_each_elite([&](const qd::Elite& e) {
    ++num_elites;
    // every elite's tip is within the arm's length, and in its own cell
    EXPECT_LE(std::hypot(e.descriptor[0], e.descriptor[1]), 0.62 + 1e-12);
    EXPECT_EQ(grid.index_of(e.descriptor), e.cell_index);
    // its fitness is the evaluator's (the map stores what was measured)
    EXPECT_EQ(ArmEvaluator().evaluate(e.genome).fitness, e.fitness);
    EXPECT_LE(e.fitness, 0.0);
  });
  // no cell lying wholly outside the disk of radius 0.62 can be filled: at most the cells
  // meeting the disk (counted here by brute force over the grid)
  std::int64_t num_meeting_disk = 0;
  for (std::int64_t c = 0; c < grid.num_cells(); ++c) {
    const std::vector<double> centre = grid.cell_centre(c);
    const double dx = std::max(0.0, std::abs(centre[0]) - half_cell);
    const double dy = std::max(0.0, std::abs(centre[1]) - half_cell);
    num_meeting_disk += static_cast<std::int64_t>(std::hypot(dx, dy) <= 0.62);
  }
  EXPECT_LE(num_elites, num_meeting_disk);
  // five times the budget of random controllers reaches fewer cells than MAP-Elites
  const std::set<std::int64_t> random_cells = cells_of_random_controllers(5 * kBudget, 7);
  EXPECT_GT(num_elites, static_cast<std::int64_t>(random_cells.size()));
  // fixed seed 1, 200,000 evaluations (measured): see docs/arm.md; the target leaves a margin
  constexpr std::int64_t kCoverageTarget = 7300;  // measured 7474 of 10,000 (the disk: 78.5 %)
  EXPECT_GE(num_elites, kCoverageTarget);
  // the cell of the straight arm's tip (0, 0.62) can only be reached nearly straight (y >= 0.6076
  // of 0.62 m): its elite is there, with a small angle variance
  const std::int64_t tip_cell = *grid.index_of(std::vector<double>{0.0, 0.62});
  std::optional<qd::Elite> tip;
  me->archive().for_each_elite([&](const qd::Elite& e) {
    if (e.cell_index == tip_cell) {
      tip = e;
    }
  });
  ASSERT_TRUE(tip.has_value());
  EXPECT_GT(tip->fitness, -0.05);
  RecordProperty("num_elites", static_cast<int>(num_elites));
  RecordProperty("num_random_cells", static_cast<int>(random_cells.size()));
  std::printf(
      "arm map, seed 1, %d evaluations: %lld elites; random controllers (x5): %zu cells; "
      "tip cell fitness %.4f\n",
      static_cast<int>(kBudget), static_cast<long long>(num_elites), random_cells.size(),
      tip->fitness);
}

TEST(ArmMapTest, SameArchiveWithOneAndTwoThreads) {
  const auto one = test::build_map(20000, 3, 1);
  const auto two = test::build_map(20000, 3, 2);
  EXPECT_EQ(one->state(), two->state());
}

}  // namespace
}  // namespace ite::robots::arm
