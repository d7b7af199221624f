#include "ite/qd/archive.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStatsTolerance = 1e-12;

// 1-D, 5 cells on [0, 1], kRound: centres 0, 0.25, 0.5, 0.75, 1
Grid line_grid() {
  return Grid(GridConfig{.cells_per_dim = {5}, .lower = {0.0}, .upper = {1.0}});
}

Archive paper_archive() {
  return Archive(line_grid(),
                 ArchiveConfig{.insertion_rule = InsertionRule::kPaper, .epsilon = 0.05});
}

AddStatus add(Archive& archive, double gene, double fitness, double d, std::uint64_t index = 0) {
  const std::vector<double> genome{gene};
  const std::vector<double> descriptor{d};
  return archive.add(genome, fitness, descriptor, index);
}

TEST(ArchiveTest, EmptyCellTakesAnyFiniteCandidate) {
  Archive archive = paper_archive();
  EXPECT_EQ(archive.num_elites(), 0);
  EXPECT_EQ(add(archive, 0.1, -3.0, 0.55, 7), AddStatus::kNew);
  ASSERT_EQ(archive.num_elites(), 1);
  const Elite* e = archive.elite(2);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->genome, std::vector<double>{0.1});
  EXPECT_EQ(e->fitness, -3.0);
  EXPECT_EQ(e->descriptor, std::vector<double>{0.55});
  EXPECT_EQ(e->cell_index, 2);
  EXPECT_EQ(e->evaluation_index, 7U);
  EXPECT_EQ(archive.elite(1), nullptr);
  EXPECT_DOUBLE_EQ(archive.coverage(), 0.2);
}

TEST(ArchiveTest, PaperRuleReplacesWhenBetterByMoreThanEpsilonEvenIfLessCentral) {
  Archive archive = paper_archive();
  ASSERT_EQ(add(archive, 0.1, 1.0, 0.50), AddStatus::kNew);  // exactly on the centre
  EXPECT_EQ(add(archive, 0.2, 1.0625, 0.60), AddStatus::kImproved);
  EXPECT_EQ(archive.elite(2)->genome, std::vector<double>{0.2});
  EXPECT_EQ(archive.num_elites(), 1);
}

TEST(ArchiveTest, PaperRuleWithinEpsilonTheMoreCentralDescriptorWins) {
  // descriptors chosen so that distances to the centre 0.5 are exact binary fractions
  Archive archive = paper_archive();
  // cell 2 is [0.375, 0.625) around the centre 0.5
  ASSERT_EQ(add(archive, 0.1, 1.0, 0.59375), AddStatus::kNew);  // 0.09375 from the centre
  // better by less than epsilon but farther from the centre: rejected
  EXPECT_EQ(add(archive, 0.2, 1.04, 0.609375), AddStatus::kNotAdded);
  // worse by less than epsilon but closer to the centre: replaces (the paper's rule)
  EXPECT_EQ(add(archive, 0.3, 0.96, 0.4375), AddStatus::kImproved);
  EXPECT_EQ(archive.elite(2)->genome, std::vector<double>{0.3});
  // exactly as central (0.0625 on the other side), similar fitness: the incumbent stays
  EXPECT_EQ(add(archive, 0.4, 1.0, 0.5625), AddStatus::kNotAdded);
  // worse by more than epsilon, even if exactly central: rejected
  EXPECT_EQ(add(archive, 0.5, 0.90, 0.50), AddStatus::kNotAdded);
  EXPECT_EQ(archive.elite(2)->genome, std::vector<double>{0.3});
}

TEST(ArchiveTest, PaperRuleAtExactlyEpsilonUsesTheCentreComparison) {
  Archive archive(line_grid(), ArchiveConfig{.epsilon = 0.25});
  ASSERT_EQ(add(archive, 0.1, 1.0, 0.5), AddStatus::kNew);
  ASSERT_EQ(archive.index_of(std::vector<double>{0.5625}), 2);
  // better by exactly epsilon (|1.25 - 1| <= 0.25) and less central: not a replacement
  EXPECT_EQ(add(archive, 0.2, 1.25, 0.5625), AddStatus::kNotAdded);
  // better by just more than epsilon: replaces
  EXPECT_EQ(add(archive, 0.3, 1.2500001, 0.5625), AddStatus::kImproved);
  EXPECT_EQ(archive.num_elites(), 1);
}

TEST(ArchiveTest, PaperRuleUsesTheCvtCentroidAsTheCentre) {
  const Cvt cvt({0.0, 0.0, 1.0, 1.0}, {0.0, 0.0}, {1.0, 1.0});
  Archive archive(cvt, ArchiveConfig{});
  const std::vector<double> genome{0.0};
  const std::vector<double> far{0.4, 0.4};
  const std::vector<double> near{0.1, 0.2};
  ASSERT_EQ(archive.add(genome, 1.0, far, 0), AddStatus::kNew);
  EXPECT_EQ(archive.elite(0)->cell_index, 0);
  EXPECT_EQ(archive.add(genome, 1.01, near, 1), AddStatus::kImproved);
  EXPECT_EQ(archive.add(genome, 1.02, far, 2), AddStatus::kNotAdded);
}

TEST(ArchiveTest, ElitistRuleReplacesOnlyWhenStrictlyBetter) {
  Archive archive(line_grid(), ArchiveConfig{.insertion_rule = InsertionRule::kElitist});
  ASSERT_EQ(add(archive, 0.1, 1.0, 0.60), AddStatus::kNew);
  EXPECT_EQ(add(archive, 0.2, 1.0, 0.50), AddStatus::kNotAdded);   // equal, even if central
  EXPECT_EQ(add(archive, 0.3, 0.99, 0.50), AddStatus::kNotAdded);  // worse, even if central
  EXPECT_EQ(add(archive, 0.4, 1.0001, 0.62), AddStatus::kImproved);
  EXPECT_EQ(archive.elite(2)->genome, std::vector<double>{0.4});
}

TEST(ArchiveTest, UnusableCandidatesAreNotAddedAndChangeNothing) {
  Archive archive = paper_archive();
  ASSERT_EQ(add(archive, 0.1, 1.0, 0.5), AddStatus::kNew);
  EXPECT_EQ(add(archive, 0.2, 2.0, kNaN), AddStatus::kNotAdded);
  EXPECT_EQ(add(archive, 0.2, 2.0, kInf), AddStatus::kNotAdded);
  EXPECT_EQ(add(archive, 0.2, kNaN, 0.5), AddStatus::kNotAdded);
  EXPECT_EQ(add(archive, 0.2, kInf, 0.5), AddStatus::kNotAdded);
  EXPECT_EQ(add(archive, 0.2, -kInf, 0.0), AddStatus::kNotAdded);
  EXPECT_EQ(archive.num_elites(), 1);
  EXPECT_EQ(archive.elite(2)->genome, std::vector<double>{0.1});
}

TEST(ArchiveTest, RawDescriptorIsStoredEvenWhenClippedIntoABorderCell) {
  Archive archive = paper_archive();
  ASSERT_EQ(add(archive, 0.1, 1.0, 1.3), AddStatus::kNew);
  ASSERT_NE(archive.elite(4), nullptr);
  EXPECT_EQ(archive.elite(4)->descriptor, std::vector<double>{1.3});
  // distances use the raw descriptor: 1.0 is closer to the centre 1.0 than 1.3
  EXPECT_EQ(add(archive, 0.2, 1.0, 1.0), AddStatus::kImproved);
}

TEST(ArchiveTest, WrongSizesThrow) {
  Archive archive = paper_archive();
  const std::vector<double> genome{0.1, 0.2};
  const std::vector<double> descriptor2{0.1, 0.2};
  const std::vector<double> descriptor1{0.1};
  EXPECT_THAT([&] { (void)archive.add(genome, 1.0, descriptor2, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("2 entries, expected 1")));
  ASSERT_EQ(archive.add(genome, 1.0, descriptor1, 0), AddStatus::kNew);
  const std::vector<double> other_genome{0.1};
  EXPECT_THAT([&] { (void)archive.add(other_genome, 1.0, descriptor1, 0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("genome has 1 entries, expected 2")));
  EXPECT_THAT([&] { (void)archive.elite(5); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cell index 5 out of range")));
}

TEST(ArchiveTest, StatsOnAHandBuiltArchive) {
  Archive archive(line_grid(), ArchiveConfig{.qd_score_offset = -5.0});
  const ArchiveStats empty = archive.stats();
  EXPECT_EQ(empty.num_elites, 0);
  EXPECT_EQ(empty.coverage, 0.0);
  EXPECT_TRUE(std::isnan(empty.best_fitness));
  EXPECT_TRUE(std::isnan(empty.mean_fitness));
  EXPECT_TRUE(std::isnan(empty.median_fitness));
  EXPECT_EQ(empty.qd_score, 0.0);
  // fitness 1, 3, -2, 6 in cells 0, 1, 2, 4
  ASSERT_EQ(add(archive, 0.0, 1.0, 0.0), AddStatus::kNew);
  ASSERT_EQ(add(archive, 0.0, 3.0, 0.25), AddStatus::kNew);
  ASSERT_EQ(add(archive, 0.0, -2.0, 0.5), AddStatus::kNew);
  ASSERT_EQ(add(archive, 0.0, 6.0, 1.0), AddStatus::kNew);
  const ArchiveStats s = archive.stats();
  EXPECT_EQ(s.num_elites, 4);
  EXPECT_NEAR(s.coverage, 0.8, kStatsTolerance);
  EXPECT_NEAR(s.best_fitness, 6.0, kStatsTolerance);
  EXPECT_NEAR(s.mean_fitness, 2.0, kStatsTolerance);
  EXPECT_NEAR(s.median_fitness, 2.0, kStatsTolerance);  // (1 + 3) / 2
  EXPECT_NEAR(s.qd_score, 6.0 + 8.0 + 3.0 + 11.0, kStatsTolerance);
  ASSERT_EQ(add(archive, 0.0, 10.0, 0.75), AddStatus::kNew);
  const ArchiveStats odd = archive.stats();
  EXPECT_NEAR(odd.median_fitness, 3.0, kStatsTolerance);
  EXPECT_NEAR(odd.mean_fitness, 18.0 / 5.0, kStatsTolerance);
  EXPECT_NEAR(odd.best_fitness, 10.0, kStatsTolerance);
  const ArchiveStats quick = archive.stats(/*with_median=*/false);
  EXPECT_TRUE(std::isnan(quick.median_fitness));
  EXPECT_EQ(quick.best_fitness, odd.best_fitness);
  EXPECT_EQ(quick.mean_fitness, odd.mean_fitness);
  EXPECT_EQ(quick.qd_score, odd.qd_score);
  EXPECT_EQ(quick.coverage, odd.coverage);
}

TEST(ArchiveTest, StatsFollowReplacementsThatLowerTheBest) {
  // kPaper can replace the best elite by a slightly worse, more central one
  Archive archive = paper_archive();
  ASSERT_EQ(add(archive, 0.0, 1.0, 0.6), AddStatus::kNew);
  ASSERT_EQ(add(archive, 0.0, 0.5, 0.0), AddStatus::kNew);
  ASSERT_EQ(add(archive, 0.0, 0.97, 0.5), AddStatus::kImproved);
  const ArchiveStats s = archive.stats();
  EXPECT_NEAR(s.best_fitness, 0.97, kStatsTolerance);
  EXPECT_NEAR(s.mean_fitness, (0.97 + 0.5) / 2.0, kStatsTolerance);
  archive.clear();
  EXPECT_EQ(archive.stats().num_elites, 0);
  EXPECT_EQ(archive.stats().qd_score, 0.0);
}

TEST(ArchiveTest, FilledCellsAndIterationAreInCellOrder) {
  Archive archive(Grid(GridConfig{.cells_per_dim = {10, 10},
                                  .lower = {0.0, 0.0},
                                  .upper = {1.0, 1.0},
                                  .binning = BinningMode::kUniform}));
  const std::vector<std::vector<double>> descriptors{
      {0.95, 0.95}, {0.05, 0.05}, {0.55, 0.15}, {0.05, 0.95}};
  for (const auto& d : descriptors) {
    const std::vector<double> genome{d[0]};
    ASSERT_EQ(archive.add(genome, 0.0, d, 0), AddStatus::kNew);
  }
  EXPECT_EQ(archive.filled_cells(), (std::vector<std::int64_t>{0, 9, 51, 99}));
  std::vector<std::int64_t> visited;
  archive.for_each_elite([&](const Elite& e) { visited.push_back(e.cell_index); });
  EXPECT_EQ(visited, archive.filled_cells());
}

TEST(ArchiveTest, SampleEliteIsTheKthFilledCellForADrawOfK) {
  // independent reference: the k-th entry of filled_cells() for k = uniform_int(num_elites)
  for (const int num_cells : {1, 2, 7, 64, 100, 1000}) {
    Archive archive(Grid(GridConfig{.cells_per_dim = {num_cells},
                                    .lower = {0.0},
                                    .upper = {1.0},
                                    .binning = BinningMode::kUniform}));
    Rng fill(static_cast<std::uint64_t>(num_cells));
    for (int i = 0; i < num_cells / 2 + 1; ++i) {
      (void)add(archive, 0.0, 0.0, fill.uniform01());
    }
    const std::vector<std::int64_t> filled = archive.filled_cells();
    Rng rng(1);
    for (int draw = 0; draw < 500; ++draw) {
      Rng reference = rng;
      const auto k = static_cast<std::size_t>(
          reference.uniform_int(static_cast<std::uint64_t>(filled.size())));
      ASSERT_EQ(archive.sample_elite(rng).cell_index, filled[k]) << num_cells << " cells";
      ASSERT_TRUE(rng == reference);
    }
  }
}

TEST(ArchiveTest, SampleEliteIsUniformAndIndependentOfInsertionOrder) {
  const Grid grid(GridConfig{
      .cells_per_dim = {100}, .lower = {0.0}, .upper = {1.0}, .binning = BinningMode::kUniform});
  Archive forward(grid);
  Archive backward(grid);
  const std::vector<double> cells_d{0.035, 0.175, 0.425, 0.995};  // cells 3, 17, 42, 99
  for (std::size_t i = 0; i < cells_d.size(); ++i) {
    (void)add(forward, 0.0, 0.0, cells_d[i]);
    (void)add(backward, 0.0, 0.0, cells_d[cells_d.size() - 1 - i]);
  }
  Rng a(77);
  Rng b(77);
  std::vector<int> counts(4, 0);
  constexpr int kDraws = 40000;
  const std::vector<std::int64_t> cells{3, 17, 42, 99};
  for (int i = 0; i < kDraws; ++i) {
    const std::int64_t c = forward.sample_elite(a).cell_index;
    ASSERT_EQ(backward.sample_elite(b).cell_index, c);
    const auto it = std::find(cells.begin(), cells.end(), c);
    ASSERT_NE(it, cells.end()) << "sampled an empty cell " << c;
    ++counts[static_cast<std::size_t>(it - cells.begin())];
  }
  // chi-square, 3 degrees of freedom: P(X > 25) ~ 1.6e-5
  constexpr double kChiSquareBound = 25.0;
  double chi_square = 0.0;
  for (const int c : counts) {
    chi_square += (c - kDraws / 4.0) * (c - kDraws / 4.0) / (kDraws / 4.0);
  }
  EXPECT_LT(chi_square, kChiSquareBound);
  Archive empty(grid);
  EXPECT_THAT([&] { (void)empty.sample_elite(a); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("archive is empty")));
}

TEST(ArchiveTest, RestorePutsBackExactlyTheSavedElites) {
  Archive original = paper_archive();
  (void)add(original, 0.11, 1.5, 0.03, 4);
  (void)add(original, 0.22, -0.5, 0.77, 9);
  (void)add(original, 0.33, 2.5, 1.2, 12);
  Archive restored = paper_archive();
  original.for_each_elite([&](const Elite& e) { restored.restore(e); });
  EXPECT_EQ(restored.filled_cells(), original.filled_cells());
  for (const std::int64_t c : original.filled_cells()) {
    EXPECT_EQ(*restored.elite(c), *original.elite(c));
  }
  Rng a(3);
  Rng b(3);
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(restored.sample_elite(a), original.sample_elite(b));
  }
  EXPECT_EQ(restored.stats().qd_score, original.stats().qd_score);
  EXPECT_EQ(restored.stats().median_fitness, original.stats().median_fitness);
  restored.clear();
  EXPECT_EQ(restored.num_elites(), 0);
  EXPECT_EQ(restored.genome_dim(), 0U);
  EXPECT_EQ(restored.elite(0), nullptr);
}

TEST(ArchiveTest, RestoreRejectsAnEliteThatDoesNotFitTheCells) {
  Archive archive = paper_archive();
  const Elite misplaced{.genome = {0.1}, .fitness = 1.0, .descriptor = {0.9}, .cell_index = 1};
  EXPECT_THAT([&] { archive.restore(misplaced); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("the descriptor of the elite of cell 1 belongs to cell 4")));
  const Elite out_of_range{.genome = {0.1}, .fitness = 1.0, .descriptor = {0.9}, .cell_index = 5};
  EXPECT_THAT([&] { archive.restore(out_of_range); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cell index 5 out of range")));
  const Elite nan_fitness{.genome = {0.1}, .fitness = kNaN, .descriptor = {0.9}, .cell_index = 4};
  EXPECT_THAT([&] { archive.restore(nan_fitness); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected a finite value")));
  EXPECT_EQ(archive.num_elites(), 0);
}

TEST(ArchiveConfigTest, InvalidConfigurationsNameTheFieldValueAndExpectation) {
  EXPECT_THAT([] { Archive a(line_grid(), ArchiveConfig{.epsilon = -0.1}); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "archive.epsilon = -0.1, expected a finite value >= 0")));
  EXPECT_THAT([] { ArchiveConfig{.qd_score_offset = kNaN}.validate(); },
              ThrowsMessage<ConfigError>(HasSubstr("archive.qd_score_offset = nan")));
  EXPECT_NO_THROW(ArchiveConfig{}.validate());
  EXPECT_EQ(ArchiveConfig{}.epsilon, 0.05);
  EXPECT_EQ(ArchiveConfig{}.insertion_rule, InsertionRule::kPaper);
}

}  // namespace
}  // namespace ite::qd
