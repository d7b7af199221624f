#include "ite/qd/map_elites.hpp"

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr std::size_t kGenomeDim = 3;

// descriptor = the first two genes, fitness peaks at g2 = 0.5
Evaluation toy_evaluate(std::span<const double> genome) {
  return Evaluation{.fitness = -(genome[2] - 0.5) * (genome[2] - 0.5),
                    .descriptor = {genome[0], genome[1]},
                    .valid = true,
                    .reason = {}};
}

std::vector<Evaluation> evaluate_batch(const Batch& batch) {
  std::vector<Evaluation> out;
  out.reserve(batch.size());
  for (const auto& g : batch.genomes) {
    out.push_back(toy_evaluate(g));
  }
  return out;
}

Grid toy_grid() {
  return Grid(GridConfig{.cells_per_dim = {10, 10},
                         .lower = {0.0, 0.0},
                         .upper = {1.0, 1.0},
                         .binning = BinningMode::kUniform});
}

std::unique_ptr<Emitter> toy_emitter() {
  return std::make_unique<SampledEmitter>(
      SampledEmitterConfig{.genome_dim = kGenomeDim, .num_values = 21, .mutation_rate = 0.3});
}

MapElites toy_map_elites(MapElitesConfig config = {}) {
  return {std::move(config), toy_grid(), toy_emitter()};
}

MapElitesConfig small_batches(std::uint64_t seed = 1) {
  return MapElitesConfig{.num_random_init = 50, .batch_size = 50, .archive = {}, .seed = seed};
}

TEST(MapElitesTest, DefaultsAreThePapers) {
  const MapElitesConfig config;
  EXPECT_EQ(config.num_random_init, 200U);
  EXPECT_EQ(config.batch_size, 400U);
  EXPECT_EQ(config.archive.insertion_rule, InsertionRule::kPaper);
  EXPECT_EQ(config.archive.epsilon, 0.05);
}

TEST(MapElitesTest, RandomInitialisationComesFirstThenEmitterBatches) {
  MapElites me = toy_map_elites();
  const Batch first = me.ask();
  EXPECT_EQ(first.size(), 200U);
  EXPECT_TRUE(first.random_init);
  EXPECT_EQ(first.first_evaluation_index, 0U);
  (void)me.tell(first, evaluate_batch(first));
  const Batch second = me.ask();
  EXPECT_EQ(second.size(), 400U);
  EXPECT_FALSE(second.random_init);
  EXPECT_EQ(second.first_evaluation_index, 200U);
  (void)me.tell(second, evaluate_batch(second));
  EXPECT_EQ(me.num_evaluations(), 600U);
  EXPECT_EQ(me.num_generations(), 2U);
}

TEST(MapElitesTest, ALargeRandomInitialisationIsSplitIntoBatches) {
  MapElites me = toy_map_elites(
      MapElitesConfig{.num_random_init = 1000, .batch_size = 400, .archive = {}, .seed = 0});
  std::vector<std::size_t> sizes;
  std::vector<bool> random;
  for (int i = 0; i < 4; ++i) {
    const Batch b = me.ask();
    sizes.push_back(b.size());
    random.push_back(b.random_init);
    (void)me.tell(b, evaluate_batch(b));
  }
  EXPECT_EQ(sizes, (std::vector<std::size_t>{400, 400, 200, 400}));
  EXPECT_EQ(random, (std::vector<bool>{true, true, true, false}));
}

TEST(MapElitesTest, AskTellProtocolIsChecked) {
  MapElites me = toy_map_elites(small_batches());
  const Batch never_asked{.genomes = {{0.0, 0.0, 0.0}}, .first_evaluation_index = 0};
  EXPECT_THAT([&] { (void)me.tell(never_asked, evaluate_batch(never_asked)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("no batch was asked")));
  const Batch batch = me.ask();
  EXPECT_TRUE(me.has_outstanding_batch());
  EXPECT_THAT([&] { (void)me.ask(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("has not been told yet")));
  EXPECT_THAT([&] { (void)me.state(); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("a batch is outstanding")));
  std::vector<Evaluation> too_few = evaluate_batch(batch);
  too_few.pop_back();
  EXPECT_THAT([&] { (void)me.tell(batch, too_few); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("49 evaluations for 50 genomes")));
  std::vector<Evaluation> bad_descriptor = evaluate_batch(batch);
  bad_descriptor[7].descriptor.push_back(0.0);
  EXPECT_THAT([&] { (void)me.tell(batch, bad_descriptor); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("evaluation 7 has a descriptor of 3 entries, expected 2")));
  EXPECT_EQ(me.archive().num_elites(), 0) << "a rejected tell inserts nothing";
  Batch other = batch;
  other.first_evaluation_index = 1;
  EXPECT_THAT([&] { (void)me.tell(other, evaluate_batch(other)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected the outstanding batch")));
  // the outstanding batch can still be told
  (void)me.tell(batch, evaluate_batch(batch));
  EXPECT_EQ(me.num_evaluations(), 50U);
  EXPECT_THAT([&] { (void)me.ask(0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("max_size = 0")));
}

TEST(MapElitesTest, InvalidEvaluationsAreCountedButNeverInserted) {
  MapElites me = toy_map_elites(small_batches());
  const Batch batch = me.ask();
  std::vector<Evaluation> evaluations = evaluate_batch(batch);
  for (std::size_t i = 1; i < evaluations.size(); i += 2) {
    evaluations[i].valid = false;
    evaluations[i].fitness = 1e9;  // must be ignored
    evaluations[i].reason = "died";
  }
  const std::vector<AddStatus> statuses = me.tell(batch, evaluations);
  for (std::size_t i = 1; i < statuses.size(); i += 2) {
    EXPECT_EQ(statuses[i], AddStatus::kNotAdded);
  }
  EXPECT_EQ(me.num_evaluations(), 50U);
  EXPECT_EQ(me.history().back().num_invalid, 25U);
  me.archive().for_each_elite(
      [](const Elite& e) { EXPECT_EQ(e.evaluation_index % 2, 0U) << e.evaluation_index; });
  EXPECT_LT(me.archive().stats().best_fitness, 1.0);
}

TEST(MapElitesTest, WhileTheArchiveIsEmptyBatchesStayRandom) {
  MapElites me = toy_map_elites(small_batches());
  const Batch first = me.ask();
  std::vector<Evaluation> dead(first.size());  // valid = false by default
  (void)me.tell(first, dead);
  const Batch second = me.ask();
  EXPECT_TRUE(second.random_init);
  EXPECT_EQ(second.size(), 50U);
  EXPECT_EQ(second.first_evaluation_index, 50U);
}

TEST(MapElitesTest, RunStopsExactlyAtTheEvaluationBudget) {
  MapElites me = toy_map_elites(
      MapElitesConfig{.num_random_init = 200, .batch_size = 400, .archive = {}, .seed = 3});
  std::vector<std::size_t> sizes;
  std::uint64_t next_index = 0;
  const BatchEvaluate evaluate = [&](const Batch& b) {
    EXPECT_EQ(b.first_evaluation_index, next_index);
    next_index += b.size();
    sizes.push_back(b.size());
    return evaluate_batch(b);
  };
  std::vector<GenerationStats> rows;
  me.run(evaluate, 1234, [&](const GenerationStats& s) { rows.push_back(s); });
  EXPECT_EQ(sizes, (std::vector<std::size_t>{200, 400, 400, 234}));
  EXPECT_EQ(me.num_evaluations(), 1234U);
  ASSERT_EQ(rows.size(), 4U);
  EXPECT_EQ(rows.back().num_evaluations, 1234U);
  EXPECT_EQ(rows.back().generation, 4U);
  me.run(evaluate, 1234);  // already there
  EXPECT_EQ(sizes.size(), 4U);
  me.run(evaluate, 1300);
  EXPECT_EQ(sizes.back(), 66U);
  EXPECT_EQ(me.num_evaluations(), 1300U);
}

TEST(MapElitesTest, AThrowingEvaluatorLeavesTheObjectUsable) {
  MapElites me = toy_map_elites(small_batches());
  me.run(evaluate_batch, 100);
  const BatchEvaluate failing = [](const Batch&) -> std::vector<Evaluation> {
    throw std::runtime_error("simulator crashed");
  };
  EXPECT_THAT([&] { me.run(failing, 200); },
              ThrowsMessage<std::runtime_error>(HasSubstr("simulator crashed")));
  EXPECT_FALSE(me.has_outstanding_batch());
  EXPECT_EQ(me.num_evaluations(), 100U);
  const BatchEvaluate wrong_count = [](const Batch& b) {
    return std::vector<Evaluation>(b.size() + 1);
  };
  EXPECT_THAT([&] { me.run(wrong_count, 200); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("51 evaluations for 50 genomes")));
  EXPECT_FALSE(me.has_outstanding_batch());
  me.run(evaluate_batch, 150);
  EXPECT_EQ(me.num_evaluations(), 150U);
}

TEST(MapElitesTest, HistoryRowsAgreeWithTheArchive) {
  MapElites me = toy_map_elites(small_batches());
  std::uint64_t total_new = 0;
  me.run(evaluate_batch, 2000, [&](const GenerationStats& row) {
    total_new += row.num_new;
    EXPECT_EQ(row.archive.num_elites, me.archive().num_elites());
    EXPECT_EQ(row.archive.best_fitness, me.archive().stats().best_fitness);
    EXPECT_EQ(row.archive.qd_score, me.archive().stats().qd_score);
    EXPECT_GE(row.elapsed_s, 0.0);
  });
  // elites are only ever replaced, so each kNew is one filled cell
  EXPECT_EQ(total_new, static_cast<std::uint64_t>(me.archive().num_elites()));
  EXPECT_EQ(me.history().size(), me.num_generations());
  EXPECT_GT(me.archive().num_elites(), 50);
}

TEST(MapElitesTest, ElitesRecordTheEvaluationThatProducedThem) {
  MapElites me = toy_map_elites(small_batches());
  std::map<std::uint64_t, std::vector<double>> genome_of_index;
  me.run(
      [&](const Batch& b) {
        for (std::size_t i = 0; i < b.size(); ++i) {
          genome_of_index[b.first_evaluation_index + i] = b.genomes[i];
        }
        return evaluate_batch(b);
      },
      1500);
  me.archive().for_each_elite([&](const Elite& e) {
    ASSERT_EQ(genome_of_index.count(e.evaluation_index), 1U);
    EXPECT_EQ(e.genome, genome_of_index[e.evaluation_index]);
    const Evaluation again = toy_evaluate(e.genome);
    EXPECT_EQ(e.fitness, again.fitness);
    EXPECT_EQ(e.descriptor, again.descriptor);
    EXPECT_EQ(me.archive().index_of(e.descriptor), e.cell_index);
  });
}

TEST(MapElitesTest, SameSeedGivesTheSameArchiveAndAnotherSeedDoesNot) {
  MapElites a = toy_map_elites(small_batches(7));
  MapElites b = toy_map_elites(small_batches(7));
  MapElites c = toy_map_elites(small_batches(8));
  a.run(evaluate_batch, 3000);
  b.run(evaluate_batch, 3000);
  c.run(evaluate_batch, 3000);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_NE(a.state().elites, c.state().elites);
}

TEST(MapElitesTest, ACheckpointResumesToTheIdenticalArchive) {
  // N at a batch boundary: 50 random + 50 * 54
  constexpr std::uint64_t kN = 50 + 50 * 54;
  MapElites straight = toy_map_elites(small_batches(11));
  straight.run(evaluate_batch, 2 * kN);

  MapElites first_half = toy_map_elites(small_batches(11));
  first_half.run(evaluate_batch, kN);
  const MapElitesState saved = first_half.state();
  EXPECT_EQ(saved.num_evaluations, kN);
  EXPECT_EQ(saved.num_generations, 55U);
  // a fresh object, as after a restart (the seed in the config no longer matters)
  MapElites resumed = toy_map_elites(small_batches(999));
  resumed.restore_state(saved);
  EXPECT_EQ(resumed.state(), saved);
  resumed.run(evaluate_batch, 2 * kN);
  EXPECT_EQ(resumed.history().front().generation, 56U);

  const MapElitesState expected = straight.state();
  const MapElitesState actual = resumed.state();
  EXPECT_EQ(actual.num_evaluations, expected.num_evaluations);
  EXPECT_EQ(actual.num_generations, expected.num_generations);
  EXPECT_EQ(actual.rng_state, expected.rng_state);
  ASSERT_EQ(actual.elites.size(), expected.elites.size());
  for (std::size_t i = 0; i < expected.elites.size(); ++i) {
    ASSERT_EQ(actual.elites[i], expected.elites[i]) << "elite " << i;
  }
  // the archive kept changing after the checkpoint, so the comparison is not vacuous
  EXPECT_NE(saved.elites, expected.elites);
}

TEST(MapElitesTest, ACheckpointOfTheLegacyGeneratorResumesWithIt) {
  // checkpoints written before the xoshiro256++ default hold an mt19937_64 state: a resume
  // must keep drawing from mt19937_64 (and its polar normals), exactly as the old run would
  MapElites first = toy_map_elites(small_batches(5));
  first.run(evaluate_batch, 1000);
  MapElitesState saved = first.state();
  Rng legacy(77, Rng::Algorithm::kMt19937_64);
  saved.rng_state = legacy.state();

  MapElites resumed = toy_map_elites(small_batches(5));
  resumed.restore_state(saved);
  EXPECT_EQ(resumed.rng().algorithm(), Rng::Algorithm::kMt19937_64);
  resumed.run(evaluate_batch, 2000);
  EXPECT_EQ(resumed.rng().algorithm(), Rng::Algorithm::kMt19937_64);
  // the same resume again gives the same archive; with the default generator it differs
  MapElites again = toy_map_elites(small_batches(5));
  again.restore_state(saved);
  again.run(evaluate_batch, 2000);
  EXPECT_EQ(again.state(), resumed.state());
  MapElites modern = toy_map_elites(small_batches(5));
  saved.rng_state = Rng(77).state();
  modern.restore_state(saved);
  modern.run(evaluate_batch, 2000);
  EXPECT_EQ(modern.rng().algorithm(), Rng::Algorithm::kXoshiro256pp);
  EXPECT_NE(modern.state().elites, resumed.state().elites);
}

TEST(MapElitesTest, AFailedRestoreLeavesTheRunUnchanged) {
  MapElites me = toy_map_elites(small_batches());
  me.run(evaluate_batch, 500);
  const MapElitesState before = me.state();
  MapElitesState bad_rng = before;
  bad_rng.rng_state = "mt19937_64 1 2";
  EXPECT_THAT([&] { me.restore_state(bad_rng); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("malformed mt19937_64 state")));
  MapElitesState bad_elite = before;
  bad_elite.elites.front().cell_index = (bad_elite.elites.front().cell_index + 1) % 100;
  EXPECT_THAT([&] { me.restore_state(bad_elite); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("belongs to cell")));
  EXPECT_EQ(me.state(), before);
}

class SpyEmitter final : public Emitter {
 public:
  SpyEmitter() : inner_(SampledEmitterConfig{.genome_dim = kGenomeDim}) {}

  [[nodiscard]] std::size_t genome_dim() const override { return kGenomeDim; }

  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override {
    return inner_.random_genome(rng);
  }

  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) override {
    return inner_.ask(archive, rng, batch_size);
  }

  void tell(const std::vector<std::vector<double>>& genomes,
            const std::vector<AddStatus>& statuses) override {
    told_genomes_.push_back(genomes);
    told_statuses_.push_back(statuses);
  }

  std::vector<std::vector<std::vector<double>>> told_genomes_;
  std::vector<std::vector<AddStatus>> told_statuses_;

 private:
  SampledEmitter inner_;
};

TEST(MapElitesTest, TheEmitterIsToldEveryGenerationsStatuses) {
  auto spy = std::make_unique<SpyEmitter>();
  SpyEmitter* view = spy.get();
  MapElites me(small_batches(), toy_grid(), std::move(spy));
  for (int g = 0; g < 3; ++g) {
    const Batch b = me.ask();
    const std::vector<AddStatus> statuses = me.tell(b, evaluate_batch(b));
    ASSERT_EQ(view->told_statuses_.size(), static_cast<std::size_t>(g + 1));
    EXPECT_EQ(view->told_statuses_.back(), statuses);
    EXPECT_EQ(view->told_genomes_.back(), b.genomes);
  }
}

TEST(MapElitesConfigTest, InvalidConfigurationsNameTheFieldValueAndExpectation) {
  EXPECT_THAT([] { (void)toy_map_elites(MapElitesConfig{.batch_size = 0}); },
              ThrowsMessage<ConfigError>(HasSubstr("map_elites.batch_size = 0, expected >= 1")));
  EXPECT_THAT([] { (void)toy_map_elites(MapElitesConfig{.num_random_init = 0}); },
              ThrowsMessage<ConfigError>(HasSubstr("map_elites.num_random_init = 0")));
  EXPECT_THAT([] { (void)toy_map_elites(MapElitesConfig{.archive = {.epsilon = -1.0}}); },
              ThrowsMessage<ConfigError>(HasSubstr("archive.epsilon = -1")));
  EXPECT_THAT([] { MapElites me(MapElitesConfig{}, toy_grid(), nullptr); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the emitter is null")));
}

}  // namespace
}  // namespace ite::qd
