// CMA-ME's improvement emitter, and MapElites runs with adaptive emitters (CMA-ME, the bandit
// scheduler, curiosity) that checkpoint and resume at every generation boundary.
#include "ite/qd/cma_me_emitter.hpp"

#include <algorithm>

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/cma_mae_emitter.hpp"
#include "ite/qd/emitter_config.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr std::size_t kGenomeDim = 6;

Grid toy_grid() {
  return Grid(GridConfig{.cells_per_dim = {10, 10},
                         .lower = {0.0, 0.0},
                         .upper = {1.0, 1.0},
                         .binning = BinningMode::kUniform});
}

// descriptor: the first two genes; fitness peaks with the other genes at 0.3
Evaluation toy_evaluate(std::span<const double> genome) {
  double f = 0.0;
  for (std::size_t i = 2; i < genome.size(); ++i) {
    f -= (genome[i] - 0.3) * (genome[i] - 0.3);
  }
  return Evaluation{.fitness = f, .descriptor = {genome[0], genome[1]}, .valid = true,
                    .reason = {}};
}

std::vector<Evaluation> evaluate_batch(const Batch& batch) {
  std::vector<Evaluation> out;
  for (const auto& g : batch.genomes) {
    out.push_back(toy_evaluate(g));
  }
  return out;
}

Archive archive_with(const std::vector<std::vector<double>>& genomes) {
  Archive archive(toy_grid());
  for (const auto& g : genomes) {
    const Evaluation e = toy_evaluate(g);
    (void)archive.add(g, e.fitness, e.descriptor, 0);
  }
  return archive;
}

CmaMeEmitterConfig cma_me_config(double sigma0 = 0.1) {
  return CmaMeEmitterConfig{.genome_dim = kGenomeDim, .sigma0 = sigma0, .lambda = 8};
}

TellInfo result(AddStatus status, double fitness, std::optional<double> previous = {}) {
  return TellInfo{.status = status, .valid = true, .fitness = fitness,
                  .previous_fitness = previous, .cell_index = 0};
}

TellInfo invalid(double fitness) {
  TellInfo r = result(AddStatus::kNotAdded, fitness);
  r.valid = false;
  return r;
}

TEST(CmaMeEmitterTest, RanksNewCellsByFitnessThenImprovementsByTheirGain) {
  const std::vector<TellInfo> results{
      result(AddStatus::kNotAdded, 5.0, 4.0),  // 0: rejected
      result(AddStatus::kImproved, 1.0, 0.9),  // 1: gain 0.1
      result(AddStatus::kNew, -2.0),           // 2
      result(AddStatus::kImproved, 0.5, -1.0),  // 3: gain 1.5
      result(AddStatus::kNew, 3.0),            // 4
      TellInfo{},                              // 5: invalid
      result(AddStatus::kImproved, 0.0, 0.02),  // 6: gain -0.02 (paper rule: within epsilon)
  };
  EXPECT_EQ(CmaMeEmitter::rank(results), (std::vector<std::size_t>{4, 2, 3, 1, 6}));
}

TEST(CmaMeEmitterTest, RanksByObjectiveTheBestHalfOfTheValidOffspringByFitness) {
  // the archive's verdict does not matter to the optimizing emitter, only the fitness
  const std::vector<TellInfo> results{
      result(AddStatus::kNotAdded, 5.0, 6.0),   // 0
      result(AddStatus::kImproved, 1.0, 0.9),   // 1
      result(AddStatus::kNew, -2.0),            // 2
      result(AddStatus::kImproved, 0.5, -1.0),  // 3
      result(AddStatus::kNew, 3.0),             // 4
      invalid(9.0),                             // 5: its fitness is not looked at
      result(AddStatus::kNotAdded, 3.0, 4.0),   // 6: ties with 4, later in the batch
  };
  // floor(7 / 2) = 3 parents of the 6 valid ones: 5.0, then the tie 3.0 in batch order
  EXPECT_EQ(CmaMeEmitter::rank(results, CmaMeRanker::kObjective),
            (std::vector<std::size_t>{0, 4, 6}));
  // at least one parent while one offspring is valid; none when none is
  const std::vector<TellInfo> one_valid{TellInfo{}, result(AddStatus::kNotAdded, -7.0)};
  EXPECT_EQ(CmaMeEmitter::rank(one_valid, CmaMeRanker::kObjective),
            (std::vector<std::size_t>{1}));
  EXPECT_TRUE(CmaMeEmitter::rank(std::vector<TellInfo>(4), CmaMeRanker::kObjective).empty());
  // a valid evaluation whose fitness is not finite is left out, not ranked
  const std::vector<TellInfo> odd{result(AddStatus::kNotAdded, std::nan("")),
                                  result(AddStatus::kNotAdded, HUGE_VAL),
                                  result(AddStatus::kNotAdded, 1.0),
                                  result(AddStatus::kNotAdded, 2.0)};
  EXPECT_EQ(CmaMeEmitter::rank(odd, CmaMeRanker::kObjective), (std::vector<std::size_t>{3, 2}));
}

TEST(CmaMeEmitterTest, AnObjectiveEmitterUpdatesEvenWhenNothingEntersTheArchive) {
  const Archive archive = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  CmaMeEmitterConfig c = cma_me_config();
  c.ranker = CmaMeRanker::kObjective;
  CmaMeEmitter emitter(c);
  Rng rng(3);
  const auto offspring = emitter.ask(archive, rng, 8);
  std::vector<TellInfo> results;
  for (std::size_t k = 0; k < 8; ++k) {
    results.push_back(result(AddStatus::kNotAdded, static_cast<double>(k), 100.0));
  }
  emitter.tell_results(offspring, results);
  EXPECT_FALSE(emitter.restart_due());  // an improvement emitter would restart here
  EXPECT_EQ(emitter.cma_es().num_generations(), 1U);
  // parents 7, 6, 5, 4 with the tutorial's weights for mu = 4 (ln 4.5 - ln i, normalised)
  const Eigen::Index n = static_cast<Eigen::Index>(kGenomeDim);
  double w[4];
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    w[i] = std::log(4.5) - std::log(i + 1.0);
    sum += w[i];
  }
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < 4; ++i) {
    expected += (w[i] / sum) * Eigen::Map<const Eigen::VectorXd>(offspring[7 - i].data(), n);
  }
  EXPECT_LT((emitter.cma_es().mean() - expected).norm(), 1e-12);
  // the fitness reaches the CMA-ES as its objective (lower is better)
  EXPECT_EQ(emitter.cma_es().best_value(), -7.0);
  // a batch without a valid offspring restarts it
  emitter.tell_results(emitter.ask(archive, rng, 8), std::vector<TellInfo>(8));
  EXPECT_TRUE(emitter.restart_due());
}

TEST(CmaMeEmitterTest, StartsFromTheBestEliteWhenAskedTo) {
  const Archive archive = archive_with({{0.05, 0.05, 0.0, 1.0, 0.0, 1.0},
                                        {0.95, 0.95, 0.3, 0.3, 0.3, 0.3},  // fitness 0: best
                                        {0.55, 0.05, 0.3, 0.3, 0.3, 0.9}});
  const Elite* best = archive.elite(*archive.index_of(std::vector<double>{0.95, 0.95}));
  ASSERT_NE(best, nullptr);
  CmaMeEmitterConfig c = cma_me_config();
  c.start = CmaMeStart::kBestElite;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    CmaMeEmitter emitter(c);
    Rng rng(seed);
    (void)emitter.ask(archive, rng, 4);
    EXPECT_EQ(emitter.cma_es().mean(),
              Eigen::Map<const Eigen::VectorXd>(best->genome.data(), kGenomeDim));
  }
  // a random start picks the others too
  int others = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    CmaMeEmitter emitter(cma_me_config());
    Rng rng(seed);
    (void)emitter.ask(archive, rng, 4);
    others += static_cast<int>(emitter.cma_es().mean()[0] != 0.95);
  }
  EXPECT_GT(others, 0);
}

TEST(CmaMeEmitterTest, StartsFromARandomEliteAndStaysInTheUnitBox) {
  const Archive archive = archive_with({{0.05, 0.05, 0.0, 1.0, 0.0, 1.0}});
  CmaMeEmitter emitter(cma_me_config(0.3));
  Rng rng(4);
  EXPECT_TRUE(emitter.restart_due());
  const auto offspring = emitter.ask(archive, rng, 200);
  EXPECT_EQ(emitter.num_restarts(), 1U);
  EXPECT_EQ(emitter.cma_es().mean(),
            Eigen::Map<const Eigen::VectorXd>(archive.elite(0)->genome.data(), kGenomeDim));
  ASSERT_EQ(offspring.size(), 200U);
  int on_a_bound = 0;
  for (const auto& g : offspring) {
    ASSERT_EQ(g.size(), kGenomeDim);
    for (double x : g) {
      ASSERT_GE(x, 0.0);
      ASSERT_LE(x, 1.0);
      on_a_bound += static_cast<int>(x == 0.0 || x == 1.0);
    }
  }
  // the parent has four genes on a bound: resampling rarely gets all inside, clipping does
  EXPECT_GT(on_a_bound, 0);
}

TEST(CmaMeEmitterTest, ResamplesBeforeClipping) {
  // a parent in the middle with a small step: every draw is inside, so no gene is clipped
  const Archive inner = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  CmaMeEmitter emitter(cma_me_config(0.1));
  Rng rng(1);
  for (const auto& g : emitter.ask(inner, rng, 100)) {
    for (double x : g) {
      EXPECT_GT(x, 0.0);
      EXPECT_LT(x, 1.0);
    }
  }
  // without resampling, the draws outside are clipped at once: with resampling there are fewer
  const Archive edge = archive_with({{0.5, 0.5, 0.95, 0.5, 0.5, 0.5}});
  const auto clipped_count = [&](std::size_t max_resamples) {
    CmaMeEmitterConfig c = cma_me_config(0.1);
    c.max_resamples = max_resamples;
    CmaMeEmitter e(c);
    Rng r(2);
    int clipped = 0;
    for (const auto& g : e.ask(edge, r, 400)) {
      clipped += static_cast<int>(g[2] == 1.0);
    }
    return clipped;
  };
  const int without = clipped_count(0);
  const int with = clipped_count(10);
  EXPECT_GT(without, 400 * 0.25);  // P(N(0.95, 0.1^2) > 1) = 0.31
  EXPECT_LT(with, without / 10);
}

TEST(CmaMeEmitterTest, UpdatesWithTheAddedOffspringAndRestartsWhenNoneIsAdded) {
  const Archive archive = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  CmaMeEmitter emitter(cma_me_config());
  Rng rng(3);
  auto offspring = emitter.ask(archive, rng, 8);
  std::vector<TellInfo> results(8, result(AddStatus::kNotAdded, 0.0, 0.0));
  results[3] = result(AddStatus::kNew, 1.0);
  emitter.tell_results(offspring, results);
  EXPECT_FALSE(emitter.restart_due());
  EXPECT_EQ(emitter.cma_es().num_generations(), 1U);
  // one parent: the mean moves all the way to it (weight 1)
  for (std::size_t i = 0; i < kGenomeDim; ++i) {
    EXPECT_NEAR(emitter.cma_es().mean()[static_cast<Eigen::Index>(i)], offspring[3][i], 1e-12);
  }
  offspring = emitter.ask(archive, rng, 8);
  emitter.tell_results(offspring, std::vector<TellInfo>(8, result(AddStatus::kNotAdded, 0.0)));
  EXPECT_TRUE(emitter.restart_due());
  (void)emitter.ask(archive, rng, 8);
  EXPECT_EQ(emitter.num_restarts(), 2U);
  EXPECT_EQ(emitter.cma_es().num_generations(), 0U);
  EXPECT_EQ(emitter.cma_es().sigma(), 0.1);
}

TEST(CmaMeEmitterTest, IgnoresResultsOfABatchItDidNotAsk) {
  CmaMeEmitter emitter(cma_me_config());
  const std::string before = emitter.state();
  const std::vector<std::vector<double>> random(3, std::vector<double>(kGenomeDim, 0.5));
  emitter.tell_results(random, std::vector<TellInfo>(3, result(AddStatus::kNew, 1.0)));
  EXPECT_EQ(emitter.state(), before);
}

TEST(CmaMeEmitterTest, StateRoundTripsAndRejectsOtherEmitters) {
  const Archive archive = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  CmaMeEmitter emitter(cma_me_config());
  Rng rng(3);
  const auto offspring = emitter.ask(archive, rng, 8);
  emitter.tell_results(offspring, std::vector<TellInfo>(8, result(AddStatus::kNew, 1.0)));
  CmaMeEmitter copy(cma_me_config());
  copy.restore_state(emitter.state());
  EXPECT_EQ(copy.state(), emitter.state());
  Rng r1(9);
  Rng r2(9);
  EXPECT_EQ(copy.ask(archive, r1, 8), emitter.ask(archive, r2, 8));
  const std::string before = copy.state();
  EXPECT_THAT([&] { copy.restore_state("multi 1 0"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected 'cma_me'")));
  EXPECT_THAT([&] { copy.restore_state(""); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the text ends")));
  EXPECT_EQ(copy.state(), before);
  EXPECT_THAT([] { (void)CmaMeEmitter(CmaMeEmitterConfig{.sigma0 = -1.0}); },
              ThrowsMessage<ConfigError>(HasSubstr("cma_me.sigma0 = -1")));
}

// ---------------------------------------------------------------- CMA-MAE

TEST(CellThresholdsTest, AnnealsEachCellTowardsTheFitnessesThatPassIt) {
  // t <- (1 - a) t + a f when f > t (Fontaine & Nikolaidis 2023, Alg. 1), values f - t
  CellThresholds t(0.5, 0.0);
  EXPECT_EQ(t.threshold(3), 0.0);
  EXPECT_EQ(t.offer(3, 1.0), 1.0);
  EXPECT_EQ(t.threshold(3), 0.5);
  EXPECT_EQ(t.offer(3, 0.4), 0.4 - 0.5);  // below: no change
  EXPECT_EQ(t.threshold(3), 0.5);
  EXPECT_EQ(t.offer(3, 2.0), 1.5);
  EXPECT_EQ(t.threshold(3), 1.25);
  EXPECT_EQ(t.threshold(4), 0.0);  // other cells keep the minimum
  EXPECT_EQ(t.offer(4, -1.0), -1.0);
  EXPECT_EQ(t.size(), 1U);
  // the limits: learning rate 1 keeps each cell's best fitness (CMA-ME's elitist archive), 0
  // keeps the minimum (every value is f - threshold_min: a CMA-ES on the fitness)
  CellThresholds elitist(1.0, -10.0);
  CellThresholds frozen(0.0, -10.0);
  double best = -10.0;
  for (const double f : {-3.0, -5.0, -1.0, -2.0, 0.5, 0.25}) {
    EXPECT_EQ(elitist.offer(7, f), f - best);
    best = std::max(best, f);
    EXPECT_EQ(elitist.threshold(7), best);
    EXPECT_EQ(frozen.offer(7, f), f + 10.0);
    EXPECT_EQ(frozen.threshold(7), -10.0);
  }
}

TEST(CellThresholdsTest, StateIsExactAndBadInputIsRefused) {
  CellThresholds t(0.01, -1.0);
  (void)t.offer(12, 0.3);
  (void)t.offer(2, 1.0 / 3.0);
  (void)t.offer(12, 0.7);
  CellThresholds copy(0.01, -1.0);
  copy.restore_state(t.state());
  EXPECT_EQ(copy.state(), t.state());
  EXPECT_EQ(copy.threshold(12), t.threshold(12));  // bit for bit
  EXPECT_EQ(copy.threshold(2), t.threshold(2));
  const std::string before = copy.state();
  EXPECT_THAT([&] { copy.restore_state("thresholds 1 2 5 1p+0"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the text ends")));
  EXPECT_THAT([&] { copy.restore_state("thresholds 1 2 5 1p+0 5 1p-1"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cell 5 twice")));
  EXPECT_THAT([&] { copy.restore_state("cma_me 1"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected 'thresholds'")));
  EXPECT_EQ(copy.state(), before);
  EXPECT_THAT([] { (void)CellThresholds(1.5, 0.0); },
              ThrowsMessage<ConfigError>(HasSubstr("cma_me.learning_rate = 1.5, expected a number in [0, 1]")));
  EXPECT_THAT([] { (void)CellThresholds(0.1, HUGE_VAL); },
              ThrowsMessage<ConfigError>(HasSubstr("cma_me.threshold_min = inf")));
  EXPECT_THAT([&] { (void)t.offer(-1, 0.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cell -1")));
  EXPECT_THAT([&] { (void)t.offer(1, std::nan("")); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected finite")));
}

CmaMeEmitterConfig cma_mae_config(double learning_rate, double threshold_min = 0.0) {
  CmaMeEmitterConfig c = cma_me_config(0.2);
  c.ranker = CmaMeRanker::kThreshold;
  c.learning_rate = learning_rate;
  c.threshold_min = threshold_min;
  return c;
}

TellInfo in_cell(std::int64_t cell, double fitness) {
  TellInfo r = result(AddStatus::kNotAdded, fitness);  // the archive's verdict is not used
  r.cell_index = cell;
  return r;
}

TEST(CmaMaeEmitterTest, RanksByTheGainOverEachCellsThresholdInBatchOrder) {
  const Archive archive = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  CmaMaeEmitter group(cma_mae_config(0.5), 1);
  Rng rng(5);
  const auto offspring = group.ask(archive, rng, 8);
  std::vector<TellInfo> results{
      in_cell(1, 1.0),    // 0: value 1.0, t1 -> 0.5
      in_cell(1, 0.8),    // 1: value 0.3, t1 -> 0.65
      in_cell(2, 0.2),    // 2: value 0.2, t2 -> 0.1
      invalid(9.0),       // 3: not ranked
      in_cell(3, -0.5),   // 4: value -0.5
      in_cell(1, 0.6),    // 5: value -0.05
      in_cell(4, 0.25),   // 6: value 0.25, t4 -> 0.125
      result(AddStatus::kNotAdded, 5.0),  // 7: ...
  };
  results[7].cell_index.reset();  // 7: no cell, not ranked
  group.tell_results(offspring, results);
  EXPECT_EQ(group.thresholds().threshold(1), 0.65);
  EXPECT_EQ(group.thresholds().threshold(2), 0.1);
  EXPECT_EQ(group.thresholds().threshold(3), 0.0);
  EXPECT_EQ(group.thresholds().threshold(4), 0.125);
  // parents: the best floor(8 / 2) = 4 by value, 0, 1, 6, 2, with the tutorial's weights
  // w_i ~ ln(4.5) - ln(i); the mean moves to their weighted sum (c_m = 1)
  const std::vector<std::size_t> parents{0, 1, 6, 2};
  std::vector<double> w;
  for (std::size_t i = 1; i <= 4; ++i) {
    w.push_back(std::log(4.5) - std::log(static_cast<double>(i)));
  }
  double sum = 0.0;
  for (double x : w) {
    sum += x;
  }
  const CmaMeEmitter& emitter = group.emitter(0);
  EXPECT_FALSE(emitter.restart_due());
  for (std::size_t g = 0; g < kGenomeDim; ++g) {
    double expected = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      expected += w[i] / sum * offspring[parents[i]][g];
    }
    EXPECT_NEAR(emitter.cma_es().mean()[static_cast<Eigen::Index>(g)], expected, 1e-12);
  }
  // a batch in which no offspring passes its threshold: the CMA-ES still updates, then restarts
  const auto next = group.ask(archive, rng, 8);
  group.tell_results(next, std::vector<TellInfo>(8, in_cell(1, 0.6)));
  EXPECT_EQ(emitter.cma_es().num_generations(), 2U);
  EXPECT_TRUE(emitter.restart_due());
}

TEST(CmaMaeEmitterTest, ItsEmittersShareOneSetOfThresholdsWrittenOnce) {
  const std::unique_ptr<Emitter> made = make_cma_me_emitters(cma_mae_config(0.01, -1.0), 3);
  auto* group = dynamic_cast<CmaMaeEmitter*>(made.get());
  ASSERT_NE(group, nullptr);
  EXPECT_EQ(group->num_emitters(), 3U);
  const Archive archive = archive_with({{0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  Rng rng(2);
  const auto offspring = group->ask(archive, rng, 9);  // 3 each
  std::vector<TellInfo> results;
  for (std::size_t k = 0; k < 9; ++k) {
    results.push_back(in_cell(static_cast<std::int64_t>(k % 2), 0.1 * static_cast<double>(k)));
  }
  group->tell_results(offspring, results);
  // the three emitters' offspring, in batch order, moved the same two thresholds:
  // cell 0 saw 0, 0.2, 0.4, 0.6, 0.8 and cell 1 saw 0.1, 0.3, 0.5, 0.7
  double t0 = -1.0;
  for (const double f : {0.0, 0.2, 0.4, 0.6, 0.8}) {
    t0 = 0.99 * t0 + 0.01 * f;
  }
  double t1 = -1.0;
  for (const double f : {0.1, 0.3, 0.5, 0.7}) {
    t1 = 0.99 * t1 + 0.01 * f;
  }
  EXPECT_DOUBLE_EQ(group->thresholds().threshold(0), t0);
  EXPECT_DOUBLE_EQ(group->thresholds().threshold(1), t1);
  // the state holds the thresholds once and restores them with every CMA-ES
  const std::string state = group->state();
  const std::string thresholds = group->thresholds().state();
  EXPECT_NE(state.find(thresholds), std::string::npos);
  EXPECT_EQ(state.find(thresholds, state.find(thresholds) + 1), std::string::npos);
  CmaMaeEmitter copy(cma_mae_config(0.01, -1.0), 3);
  copy.restore_state(state);
  EXPECT_EQ(copy.state(), state);
  const std::string before = copy.state();
  std::string bad = state;
  bad.replace(bad.find("thresholds 1"), 12, "thresholds 2");
  EXPECT_THAT([&] { copy.restore_state(bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("layout version 2")));
  EXPECT_EQ(copy.state(), before);
  // the header names the ranker's settings, and the ranker needs its group
  EXPECT_EQ(describe_emitter_spec({.type = "cma_me", .cma_me = cma_mae_config(0.01, -1.0),
                                   .num_emitters = 3}),
            "cma_me(sigma0=0.2, lambda=8, ranker=threshold, learning_rate=0.01, "
            "threshold_min=-1) x 3");
  EXPECT_THAT([] { (void)CmaMeEmitter(cma_mae_config(0.01)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("needs the thresholds")));
  EXPECT_THAT([] { (void)CmaMeEmitter::rank({}, CmaMeRanker::kThreshold); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("thresholds of a group")));
}

// ---------------------------------------------------------------- MapElites with state

using EmitterFactory = std::unique_ptr<Emitter> (*)();

std::unique_ptr<Emitter> make_cma_me() {
  return std::make_unique<CmaMeEmitter>(cma_me_config(0.2));
}

std::unique_ptr<Emitter> make_bandit() {
  std::vector<std::unique_ptr<Emitter>> children;
  children.push_back(std::make_unique<IsoLineEmitter>(IsoLineEmitterConfig{
      .genome_dim = kGenomeDim, .selector = {.kind = ParentSelector::kCuriosity}}));
  children.push_back(std::make_unique<CmaMeEmitter>(cma_me_config(0.2)));
  children.push_back(std::make_unique<CmaMeEmitter>(cma_me_config(0.05)));
  return std::make_unique<MultiEmitter>(
      MultiEmitterConfig{.allocation = Allocation::kBandit, .shares = {}, .num_active = 2},
      std::move(children));
}

std::unique_ptr<Emitter> make_optimizing_fixed() {
  CmaMeEmitterConfig optimizing = cma_me_config(0.2);
  optimizing.ranker = CmaMeRanker::kObjective;
  optimizing.start = CmaMeStart::kBestElite;
  std::vector<std::unique_ptr<Emitter>> children;
  children.push_back(std::make_unique<IsoLineEmitter>(IsoLineEmitterConfig{
      .genome_dim = kGenomeDim, .selector = {.kind = ParentSelector::kCuriosity}}));
  children.push_back(std::make_unique<CmaMeEmitter>(cma_me_config(0.2)));
  children.push_back(std::make_unique<CmaMeEmitter>(optimizing));
  return std::make_unique<MultiEmitter>(
      MultiEmitterConfig{.allocation = Allocation::kFixed, .shares = {2.0, 1.0, 1.0}},
      std::move(children));
}

std::unique_ptr<Emitter> make_cma_mae() {
  return make_cma_me_emitters(cma_mae_config(0.05, -1.0), 2);
}

std::unique_ptr<Emitter> make_curious_sampled() {
  return std::make_unique<SampledEmitter>(SampledEmitterConfig{
      .genome_dim = kGenomeDim, .mutation_rate = 0.3,
      .selector = {.kind = ParentSelector::kCuriosity}});
}

MapElitesConfig small_batches() {
  return MapElitesConfig{.num_random_init = 20, .batch_size = 24, .archive = {}, .seed = 7};
}

class ResumeTest : public testing::TestWithParam<EmitterFactory> {};

TEST_P(ResumeTest, StateAndRestoreAtEveryGenerationEndWithTheUninterruptedMap) {
  constexpr std::uint64_t kEvaluations = 20 + 24 * 40;
  MapElites straight(small_batches(), toy_grid(), GetParam()());
  straight.run(evaluate_batch, kEvaluations);

  // resumed from a fresh object at every generation boundary (all state through the text)
  MapElites current(small_batches(), toy_grid(), GetParam()());
  while (current.num_evaluations() < kEvaluations) {
    const MapElitesState state = current.state();
    MapElites next(small_batches(), toy_grid(), GetParam()());
    next.restore_state(state);
    EXPECT_EQ(next.state(), state);
    const Batch batch = next.ask(kEvaluations - next.num_evaluations());
    (void)next.tell(batch, evaluate_batch(batch));
    current.restore_state(next.state());
  }
  const MapElitesState a = straight.state();
  const MapElitesState b = current.state();
  EXPECT_EQ(a.elites, b.elites);
  EXPECT_EQ(a.emitter_state, b.emitter_state);
  EXPECT_EQ(a, b);
  EXPECT_FALSE(a.emitter_state.empty());
  EXPECT_GT(straight.archive().num_elites(), 40);
}

std::string emitter_name(const testing::TestParamInfo<EmitterFactory>& info) {
  const std::vector<std::string> names{"CmaMe", "Bandit", "OptimizingFixed", "CuriousSampled",
                                       "CmaMae"};
  return names.at(info.index);
}

INSTANTIATE_TEST_SUITE_P(AdaptiveEmitters, ResumeTest,
                         testing::Values(&make_cma_me, &make_bandit, &make_optimizing_fixed,
                                         &make_curious_sampled, &make_cma_mae),
                         emitter_name);

TEST(CmaMeMapElitesTest, CmaMeImprovesTheToyMapsFitness) {
  // the toy fitness is a quadratic in four genes that the descriptor does not see: CMA-ME
  // climbs it cell by cell
  MapElites me(small_batches(), toy_grid(), make_cma_me());
  me.run(evaluate_batch, 20 + 24 * 150);
  const ArchiveStats s = me.archive().stats();
  EXPECT_GT(s.best_fitness, -0.01);  // a random genome's is about -0.25
  const auto* emitter = dynamic_cast<const CmaMeEmitter*>(&me.emitter());
  ASSERT_NE(emitter, nullptr);
  EXPECT_GE(emitter->num_restarts(), 1U);
}

TEST(CmaMeMapElitesTest, TheOptimizingEmitterFromTheBestEliteFindsTheToyOptimum) {
  // the toy fitness -|x_2..5 - 0.3|^2 is a sphere: a CMA-ES ranked by fitness converges
  // linearly to its maximum 0, where the improvement emitter (above) gets within 0.01.
  // Elitist archives, so that no elite gives way to a worse one nearer its cell's centre.
  CmaMeEmitterConfig c = cma_me_config(0.2);
  c.ranker = CmaMeRanker::kObjective;
  c.start = CmaMeStart::kBestElite;
  MapElitesConfig config = small_batches();
  config.archive.insertion_rule = InsertionRule::kElitist;
  MapElites optimizing(config, toy_grid(), std::make_unique<CmaMeEmitter>(c));
  optimizing.run(evaluate_batch, 20 + 24 * 150);
  EXPECT_GT(optimizing.archive().stats().best_fitness, -1e-8);
  MapElites improving(config, toy_grid(), make_cma_me());
  improving.run(evaluate_batch, 20 + 24 * 150);
  EXPECT_LT(improving.archive().stats().best_fitness, -1e-8);
  // but it fills fewer cells: it follows the fitness, not the descriptors
  EXPECT_LT(optimizing.archive().num_elites(), improving.archive().num_elites());
}

TEST(CmaMeMapElitesTest, AStatelessEmittersCheckpointRejectsAnotherEmittersState) {
  MapElites me(small_batches(), toy_grid(),
               std::make_unique<SampledEmitter>(SampledEmitterConfig{.genome_dim = kGenomeDim}));
  me.run(evaluate_batch, 44);
  MapElitesState state = me.state();
  EXPECT_EQ(state.emitter_state, "");
  const MapElitesState before = me.state();
  state.emitter_state = make_cma_me()->state();
  EXPECT_THAT([&] { me.restore_state(state); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("has no state")));
  EXPECT_EQ(me.state(), before);
}

TEST(CmaMaeEmitterTest, OnTheToyMapItsThresholdsStayBelowTheElitesAndItClimbs) {
  // elitist map: every threshold is a convex combination of the minimum and fitnesses the
  // group offered to that cell, so at most the cell's elite
  MapElitesConfig config = small_batches();
  config.archive.insertion_rule = InsertionRule::kElitist;
  MapElites me(config, toy_grid(), make_cma_me_emitters(cma_mae_config(0.1, -1.0), 3));
  me.run(evaluate_batch, 20 + 24 * 150);
  const auto* group = dynamic_cast<const CmaMaeEmitter*>(&me.emitter());
  ASSERT_NE(group, nullptr);
  EXPECT_GT(group->thresholds().size(), 40U);
  std::size_t checked = 0;
  me.archive().for_each_elite([&](const Elite& e) {
    const std::int64_t cell = e.cell_index;
    EXPECT_LE(group->thresholds().threshold(cell), e.fitness);
    EXPECT_GE(group->thresholds().threshold(cell), -1.0);
    ++checked;
  });
  EXPECT_EQ(checked, me.archive().num_elites());
  EXPECT_GT(me.archive().stats().best_fitness, -0.01);  // a random genome's is about -0.25
}

}  // namespace
}  // namespace ite::qd
