#include "ite/adapt/repertoire.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "adapt/test_support.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/grid.hpp"

namespace ite::adapt {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

qd::Archive small_archive() {
  // 3 × 3 cells on [0, 1]², kRound: cell = round(2 d) per dimension
  qd::Archive archive(qd::Grid(qd::GridConfig{.cells_per_dim = {3, 3},
                                              .lower = {0.0, 0.0},
                                              .upper = {1.0, 1.0},
                                              .binning = qd::BinningMode::kRound}));
  // added out of cell order: cells 8, 0, 4
  EXPECT_EQ(archive.add(std::vector<double>{0.9, 0.8}, 2.0, std::vector<double>{0.95, 0.9}, 0),
            qd::AddStatus::kNew);
  EXPECT_EQ(archive.add(std::vector<double>{0.1, 0.2}, 0.5, std::vector<double>{0.05, 0.1}, 1),
            qd::AddStatus::kNew);
  EXPECT_EQ(archive.add(std::vector<double>{0.5, 0.4}, 1.5, std::vector<double>{0.45, 0.55}, 2),
            qd::AddStatus::kNew);
  return archive;
}

TEST(RepertoireTest, FromArchiveIsInCellOrderWithFitnessAsPrior) {
  const qd::Archive archive = small_archive();
  const Repertoire repertoire = Repertoire::from_archive(archive);
  ASSERT_EQ(repertoire.num_entries(), 3);
  EXPECT_EQ(repertoire.input_dim(), 2);
  EXPECT_EQ(repertoire.genome_dim(), 2);
  EXPECT_EQ(repertoire.cell_index(0), 0);
  EXPECT_EQ(repertoire.cell_index(1), 4);
  EXPECT_EQ(repertoire.cell_index(2), 8);
  EXPECT_EQ(repertoire.prior(0), 0.5);
  EXPECT_EQ(repertoire.prior(1), 1.5);
  EXPECT_EQ(repertoire.prior(2), 2.0);
  EXPECT_EQ(repertoire.descriptor(1), (std::vector<double>{0.45, 0.55}));
  const std::span<const double> genome = repertoire.genome(2);
  EXPECT_EQ(std::vector<double>(genome.begin(), genome.end()), (std::vector<double>{0.9, 0.8}));
  EXPECT_EQ(repertoire.best_entry(), 2);
  EXPECT_DOUBLE_EQ(repertoire.mean_prior(), (0.5 + 1.5 + 2.0) / 3.0);
}

TEST(RepertoireTest, FromElitesKeepsTheirOrderAndLooksCellsUp) {
  const std::vector<qd::Elite> elites{
      {.genome = {1.0}, .fitness = 0.3, .descriptor = {0.2}, .cell_index = 40},
      {.genome = {2.0}, .fitness = 0.7, .descriptor = {0.9}, .cell_index = 7}};
  const Repertoire repertoire = Repertoire::from_elites(elites);
  EXPECT_EQ(repertoire.cell_index(0), 40);
  EXPECT_EQ(repertoire.entry_of_cell(7), 1);
  EXPECT_EQ(repertoire.entry_of_cell(40), 0);
  EXPECT_EQ(repertoire.entry_of_cell(8), std::nullopt);
  EXPECT_EQ(repertoire.entry_of_cell(-1), std::nullopt);
}

TEST(RepertoireTest, BestEntryTakesTheLowestIndexAmongEqualPriors) {
  const Repertoire repertoire =
      test_support::line_repertoire({0.0, 0.1, 0.2, 0.3}, {1.0, 2.0, 0.5, 2.0});
  EXPECT_EQ(repertoire.best_entry(), 1);
}

TEST(RepertoireTest, ConstantPriorKeepsEverythingElse) {
  const Repertoire repertoire = test_support::random_repertoire(20, 3, 11);
  const Repertoire flat = repertoire.with_constant_prior(0.25);
  EXPECT_EQ(flat.descriptors(), repertoire.descriptors());
  EXPECT_EQ(flat.genomes(), repertoire.genomes());
  EXPECT_TRUE(std::equal(flat.cell_indices().begin(), flat.cell_indices().end(),
                         repertoire.cell_indices().begin()));
  EXPECT_TRUE((flat.priors().array() == 0.25).all());
  EXPECT_NE(flat.fingerprint(), repertoire.fingerprint());
}

TEST(RepertoireTest, FingerprintDependsOnEveryPart) {
  const Repertoire a = test_support::random_repertoire(10, 2, 5);
  const Repertoire same = test_support::random_repertoire(10, 2, 5);
  EXPECT_EQ(a.fingerprint(), same.fingerprint());

  Eigen::MatrixXd descriptors = a.descriptors();
  descriptors(3, 1) = std::nextafter(descriptors(3, 1), 2.0);
  const Repertoire moved(descriptors, a.priors(), a.genomes(),
                         {a.cell_indices().begin(), a.cell_indices().end()});
  EXPECT_NE(moved.fingerprint(), a.fingerprint());

  Repertoire::GenomeMatrix genomes = a.genomes();
  genomes(9, 0) += 0.5;
  const Repertoire other_genome(a.descriptors(), a.priors(), genomes,
                                {a.cell_indices().begin(), a.cell_indices().end()});
  EXPECT_NE(other_genome.fingerprint(), a.fingerprint());
}

TEST(RepertoireTest, RejectsBadInput) {
  const Eigen::MatrixXd descriptors = Eigen::MatrixXd::Zero(2, 1);
  const Eigen::VectorXd priors = Eigen::VectorXd::Ones(2);
  const Repertoire::GenomeMatrix genomes(2, 0);
  EXPECT_THAT([&] { Repertoire(Eigen::MatrixXd(0, 1), Eigen::VectorXd(0), genomes, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("at least one entry")));
  EXPECT_THAT(
      [&] {
        Repertoire(descriptors, Eigen::VectorXd::Ones(3), genomes, {0, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("3 priors")));
  EXPECT_THAT(
      [&] {
        Repertoire(descriptors, priors, genomes, {5, 5});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("share cell_index 5")));
  EXPECT_THAT(
      [&] {
        Repertoire(descriptors, priors, genomes, {0, -2});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("cell_index -2")));
  Eigen::VectorXd bad_priors = priors;
  bad_priors(1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(
      [&] {
        Repertoire(descriptors, bad_priors, genomes, {0, 1});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("entry 1")));
  EXPECT_THAT([] { static_cast<void>(Repertoire::from_elites({})); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no elites")));
  const std::vector<qd::Elite> mixed{{.genome = {1.0}, .descriptor = {0.2}, .cell_index = 0},
                                     {.genome = {1.0, 2.0}, .descriptor = {0.2}, .cell_index = 1}};
  EXPECT_THAT([&] { static_cast<void>(Repertoire::from_elites(mixed)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("elite 1")));

  const Repertoire repertoire(descriptors, priors, genomes, {0, 1});
  EXPECT_THAT([&] { static_cast<void>(repertoire.prior(2)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("entry_index = 2")));
  EXPECT_THAT(
      [&] {
        static_cast<void>(repertoire.with_constant_prior(std::numeric_limits<double>::infinity()));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("expected finite")));
}

}  // namespace
}  // namespace ite::adapt
