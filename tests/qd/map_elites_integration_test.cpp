// MAP-Elites on an analytic toy problem (no physics engine): the planar arm of Cully et al.
// 2015 (8 joints in [-pi/2, pi/2], equal links, total length 0.62 m), descriptor = end-effector
// position, fitness = -variance of the joint angles.
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/parallel.hpp"
#include "ite/core/rng.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

constexpr int kNumJoints = 8;
constexpr double kArmLength = 0.62;
constexpr int kCellsPerDim = 20;
constexpr std::uint64_t kBudget = 20000;

struct ArmPose {
  double x{0.0};
  double y{0.0};
  double angle_variance{0.0};
};

ArmPose arm_pose(std::span<const double> genome) {
  const double link = kArmLength / kNumJoints;
  ArmPose pose;
  double heading = 0.0;
  double mean = 0.0;
  for (const double g : genome) {
    mean += (g - 0.5) * std::numbers::pi / kNumJoints;
  }
  for (const double g : genome) {
    const double angle = (g - 0.5) * std::numbers::pi;
    heading += angle;
    pose.x += link * std::cos(heading);
    pose.y += link * std::sin(heading);
    pose.angle_variance += (angle - mean) * (angle - mean) / kNumJoints;
  }
  return pose;
}

/// The arm as a qd::Evaluator (one per thread); the descriptor maps [-L, L]^2 to [0, 1]^2.
class ArmEvaluator final : public Evaluator {
 public:
  [[nodiscard]] Evaluation evaluate(std::span<const double> genome) override {
    ++num_calls_;
    const ArmPose pose = arm_pose(genome);
    return Evaluation{
        .fitness = -pose.angle_variance,
        .descriptor = {0.5 + 0.5 * pose.x / kArmLength, 0.5 + 0.5 * pose.y / kArmLength},
        .valid = true,
        .reason = {}};
  }

  [[nodiscard]] int genome_dim() const override { return kNumJoints; }

  [[nodiscard]] int descriptor_dim() const override { return 2; }

  [[nodiscard]] int num_calls() const { return num_calls_; }

 private:
  int num_calls_{0};
};

Grid arm_grid() {
  return Grid(GridConfig{.cells_per_dim = {kCellsPerDim, kCellsPerDim},
                         .lower = {0.0, 0.0},
                         .upper = {1.0, 1.0},
                         .binning = BinningMode::kUniform});
}

// evaluates a batch on `num_threads` threads, one evaluator per thread, results by slot
BatchEvaluate parallel_evaluate(int num_threads) {
  return [num_threads](const Batch& batch) {
    std::vector<Evaluation> out(batch.size());
    parallel_for_each_index(
        batch.size(), num_threads, [] { return std::make_unique<ArmEvaluator>(); },
        [&](ArmEvaluator& evaluator, std::size_t i) {
          out[i] = evaluator.evaluate(batch.genomes[i]);
        });
    return out;
  };
}

MapElitesConfig arm_config() {
  return MapElitesConfig{.num_random_init = 200,
                         .batch_size = 400,
                         .archive = {.insertion_rule = InsertionRule::kPaper,
                                     .epsilon = 0.05,
                                     .qd_score_offset = -3.0},
                         .seed = 2015};
}

std::unique_ptr<Emitter> sampled_arm_emitter() {
  return std::make_unique<SampledEmitter>(
      SampledEmitterConfig{.genome_dim = kNumJoints, .num_values = 21, .mutation_rate = 0.125});
}

// cells that the arm cannot reach: every point of the cell is farther than L from the base
bool cell_is_out_of_reach(const Grid& grid, std::int64_t cell) {
  const std::vector<double> c = grid.cell_centre(cell);
  const double half = 0.5 / kCellsPerDim;
  const double dx = std::max(0.0, std::abs(c[0] - 0.5) - half);
  const double dy = std::max(0.0, std::abs(c[1] - 0.5) - half);
  return std::sqrt(dx * dx + dy * dy) > 0.5;
}

TEST(MapElitesArmTest, ReachesTheFixedSeedCoverageTargetAndBeatsRandomSearch) {
  MapElites me(arm_config(), arm_grid(), sampled_arm_emitter());
  me.run(parallel_evaluate(1), kBudget);
  ASSERT_EQ(me.num_evaluations(), kBudget);
  // the baseline: random search through the same archive (every evaluation a random genome)
  MapElitesConfig random_config = arm_config();
  random_config.num_random_init = kBudget;
  MapElites random_search(random_config, arm_grid(), sampled_arm_emitter());
  random_search.run(parallel_evaluate(1), kBudget);

  const Grid grid = arm_grid();
  int num_in_reach = 0;
  for (std::int64_t c = 0; c < grid.num_cells(); ++c) {
    num_in_reach += static_cast<int>(!cell_is_out_of_reach(grid, c));
  }
  ASSERT_EQ(num_in_reach, 352);  // cells meeting the disk of radius L around the base
  const ArchiveStats ours = me.archive().stats();
  const ArchiveStats random = random_search.archive().stats();
  // fixed seed 2015 (measured): MAP-Elites fills 312 cells, best -0.012, mean -0.114;
  // random search fills 297 cells, best -0.049, mean -0.245
  constexpr std::int64_t kCoverageTarget = 300;
  constexpr double kBestFitnessTarget = -0.02;  // rad^2: a nearly straight arm
  constexpr double kMeanFitnessMargin = 0.05;   // rad^2
  EXPECT_GE(ours.num_elites, kCoverageTarget);
  EXPECT_GT(ours.num_elites, random.num_elites);
  EXPECT_GT(ours.best_fitness, kBestFitnessTarget);
  EXPECT_GT(ours.best_fitness, random.best_fitness);
  EXPECT_GT(ours.mean_fitness, random.mean_fitness + kMeanFitnessMargin);
  EXPECT_GT(ours.qd_score, random.qd_score);
  me.archive().for_each_elite([&](const Elite& e) {
    EXPECT_FALSE(cell_is_out_of_reach(grid, e.cell_index)) << "cell " << e.cell_index;
  });
}

TEST(MapElitesArmTest, ElitesAreConsistentWithTheirEvaluations) {
  MapElites me(arm_config(), arm_grid(), sampled_arm_emitter());
  me.run(parallel_evaluate(2), kBudget);
  ArmEvaluator evaluator;
  me.archive().for_each_elite([&](const Elite& e) {
    const Evaluation again = evaluator.evaluate(e.genome);
    ASSERT_EQ(e.fitness, again.fitness);
    ASSERT_EQ(e.descriptor, again.descriptor);
    ASSERT_EQ(me.archive().index_of(e.descriptor), e.cell_index);
    ASSERT_LT(e.evaluation_index, kBudget);
    // the fitness is minus a variance
    ASSERT_LE(e.fitness, 0.0);
  });
  const ArchiveStats stats = me.archive().stats();
  constexpr double kSumTolerance = 1e-9;
  EXPECT_NEAR(stats.qd_score, static_cast<double>(stats.num_elites) * (stats.mean_fitness + 3.0),
              kSumTolerance);
}

TEST(MapElitesArmTest, OneAndFourThreadsGiveTheIdenticalArchive) {
  for (const bool iso_line : {false, true}) {
    const auto make_emitter = [&]() -> std::unique_ptr<Emitter> {
      if (iso_line) {
        return std::make_unique<IsoLineEmitter>(IsoLineEmitterConfig{.genome_dim = kNumJoints});
      }
      return sampled_arm_emitter();
    };
    MapElites one(arm_config(), arm_grid(), make_emitter());
    MapElites four(arm_config(), arm_grid(), make_emitter());
    one.run(parallel_evaluate(1), 6000);
    four.run(parallel_evaluate(4), 6000);
    const MapElitesState a = one.state();
    const MapElitesState b = four.state();
    ASSERT_GT(a.elites.size(), 100U);
    EXPECT_EQ(a.rng_state, b.rng_state);
    ASSERT_EQ(a.elites.size(), b.elites.size()) << "iso_line " << iso_line;
    for (std::size_t i = 0; i < a.elites.size(); ++i) {
      ASSERT_EQ(a.elites[i], b.elites[i]) << "elite " << i << ", iso_line " << iso_line;
    }
  }
}

TEST(MapElitesArmTest, CvtCellsAreFilledToo) {
  const Cvt cvt = Cvt::build(CvtConfig{.num_centroids = 100,
                                       .lower = {0.0, 0.0},
                                       .upper = {1.0, 1.0},
                                       .num_samples = 20000,
                                       .num_iterations = 50,
                                       .seed = 3});
  // only cells meeting the disk of reach (area pi/4 of the square, plus the border cells) can
  // be filled
  MapElites me(arm_config(), cvt,
               std::make_unique<IsoLineEmitter>(IsoLineEmitterConfig{.genome_dim = kNumJoints}));
  me.run(parallel_evaluate(2), 10000);
  // fixed seed (measured): 87 of the 100 cells
  constexpr std::int64_t kCvtCoverageTarget = 80;
  EXPECT_GE(me.archive().num_elites(), kCvtCoverageTarget);
}

}  // namespace
}  // namespace ite::qd
