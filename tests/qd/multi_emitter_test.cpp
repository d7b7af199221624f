#include "ite/qd/multi_emitter.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr std::size_t kGenomeDim = 3;

Archive archive_of_five() {
  Archive archive(Grid(GridConfig{.cells_per_dim = {10, 10},
                                  .lower = {0.0, 0.0},
                                  .upper = {1.0, 1.0},
                                  .binning = BinningMode::kUniform}));
  for (int k = 0; k < 5; ++k) {
    const double x = 0.1 + 0.2 * k;
    const std::vector<double> genome{x, 1.0 - x, 0.5};
    (void)archive.add(genome, 0.0, std::vector<double>{x, 1.0 - x}, 0);
  }
  return archive;
}

/// a child that records what it is asked and told
class CountingEmitter final : public Emitter {
 public:
  explicit CountingEmitter(double value) : value_(value) {}

  [[nodiscard]] std::size_t genome_dim() const override { return kGenomeDim; }

  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override {
    (void)rng;
    return std::vector<double>(kGenomeDim, value_);
  }

  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive, Rng& rng,
                                                     std::size_t batch_size) override {
    (void)archive;
    (void)rng;
    asked.push_back(batch_size);
    return std::vector<std::vector<double>>(batch_size, std::vector<double>(kGenomeDim, value_));
  }

  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) override {
    told.push_back(results.size());
    for (const auto& g : genomes) {
      EXPECT_EQ(g[0], value_);
    }
  }

  std::vector<std::size_t> asked;
  std::vector<std::size_t> told;

 private:
  double value_;
};

struct Children {
  std::vector<std::unique_ptr<Emitter>> owned;
  std::vector<CountingEmitter*> views;
};

Children counting(std::size_t n) {
  Children c;
  for (std::size_t k = 0; k < n; ++k) {
    auto e = std::make_unique<CountingEmitter>(static_cast<double>(k) / 10.0);
    c.views.push_back(e.get());
    c.owned.push_back(std::move(e));
  }
  return c;
}

TEST(MultiEmitterTest, FixedSharesSplitEachBatchByLargestRemainder) {
  Children c = counting(3);
  MultiEmitter multi(MultiEmitterConfig{.shares = {1.0, 2.0, 1.0}}, std::move(c.owned));
  EXPECT_EQ(multi.allocate(400), (std::vector<std::size_t>{100, 200, 100}));
  EXPECT_EQ(multi.allocate(10), (std::vector<std::size_t>{3, 5, 2}));  // 2.5, 5, 2.5
  EXPECT_EQ(multi.allocate(1), (std::vector<std::size_t>{0, 1, 0}));
  const Archive archive = archive_of_five();
  Rng rng(1);
  const auto offspring = multi.ask(archive, rng, 10);
  ASSERT_EQ(offspring.size(), 10U);
  // concatenated in child order
  EXPECT_EQ(offspring[0][0], 0.0);
  EXPECT_EQ(offspring[3][0], 0.1);
  EXPECT_EQ(offspring[9][0], 0.2);
  multi.tell_results(offspring, std::vector<TellInfo>(10));
  EXPECT_EQ(c.views[0]->told, (std::vector<std::size_t>{3}));
  EXPECT_EQ(c.views[1]->told, (std::vector<std::size_t>{5}));
  EXPECT_EQ(c.views[2]->told, (std::vector<std::size_t>{2}));
  // a zero share is never asked; equal shares by default
  Children d = counting(2);
  MultiEmitter equal(MultiEmitterConfig{}, std::move(d.owned));
  EXPECT_EQ(equal.allocate(7), (std::vector<std::size_t>{4, 3}));
  Children z = counting(2);
  MultiEmitter zero(MultiEmitterConfig{.shares = {0.0, 1.0}}, std::move(z.owned));
  EXPECT_EQ(zero.allocate(7), (std::vector<std::size_t>{0, 7}));
}

TEST(MultiEmitterTest, TheBanditTriesEveryChildThenFavoursTheOneWhoseOffspringGetIn) {
  Children c = counting(3);
  MultiEmitter bandit(
      MultiEmitterConfig{.allocation = Allocation::kBandit, .shares = {}, .num_active = 1, .exploration = 0.3},
      std::move(c.owned));
  const Archive archive = archive_of_five();
  Rng rng(1);
  std::vector<int> chosen(3, 0);
  for (int g = 0; g < 60; ++g) {
    const std::vector<std::size_t> parts = bandit.allocate(10);
    const auto offspring = bandit.ask(archive, rng, 10);
    std::vector<TellInfo> results(10);
    // child 1's offspring get in 80 % of the time, the others' 10 %
    std::size_t k = 0;
    for (std::size_t child = 0; child < 3; ++child) {
      for (std::size_t i = 0; i < parts[child]; ++i, ++k) {
        const std::size_t per_ten = child == 1 ? 8 : 1;
        results[k].status = i < per_ten ? AddStatus::kNew : AddStatus::kNotAdded;
      }
      chosen[child] += parts[child] > 0 ? 1 : 0;
    }
    if (g < 3) {
      EXPECT_EQ(parts[static_cast<std::size_t>(g)], 10U) << "untried children come first";
    }
    bandit.tell_results(offspring, results);
  }
  EXPECT_GT(chosen[1], 45);
  EXPECT_GE(chosen[0], 1);
  EXPECT_GE(chosen[2], 1);
  EXPECT_EQ(bandit.num_pulls()[1], static_cast<std::uint64_t>(chosen[1]));
  EXPECT_NEAR(bandit.total_reward()[1], 0.8 * chosen[1], 1e-9);
}

TEST(MultiEmitterTest, DeterministicForASeedAndItsStateRoundTrips) {
  const auto make = [] {
    std::vector<std::unique_ptr<Emitter>> children;
    children.push_back(std::make_unique<SampledEmitter>(SampledEmitterConfig{
        .genome_dim = kGenomeDim, .selector = {.kind = ParentSelector::kCuriosity}}));
    children.push_back(std::make_unique<CmaMeEmitter>(CmaMeEmitterConfig{.genome_dim = kGenomeDim}));
    return std::make_unique<MultiEmitter>(
        MultiEmitterConfig{.allocation = Allocation::kBandit, .shares = {}, .num_active = 1},
        std::move(children));
  };
  const Archive archive = archive_of_five();
  auto a = make();
  auto b = make();
  Rng ra(5);
  Rng rb(5);
  for (int g = 0; g < 6; ++g) {
    const auto oa = a->ask(archive, ra, 9);
    const auto ob = b->ask(archive, rb, 9);
    ASSERT_EQ(oa, ob);
    std::vector<TellInfo> results(9);
    for (std::size_t k = 0; k < 9; ++k) {
      results[k] = TellInfo{.status = k % 3 == 0 ? AddStatus::kNew : AddStatus::kNotAdded,
                            .valid = true, .fitness = 0.1 * static_cast<double>(k),
                            .previous_fitness = {}, .cell_index = static_cast<std::int64_t>(k)};
    }
    a->tell_results(oa, results);
    b->tell_results(ob, results);
  }
  const std::string state = a->state();
  EXPECT_EQ(state, b->state());
  auto c = make();
  c->restore_state(state);
  EXPECT_EQ(c->state(), state);
  Rng rc = ra;
  EXPECT_EQ(c->ask(archive, rc, 9), a->ask(archive, ra, 9));
  // another emitter's state is rejected and changes nothing
  const std::string before = c->state();
  EXPECT_THAT([&] { c->restore_state(CmaMeEmitter(CmaMeEmitterConfig{}).state()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected 'multi'")));
  EXPECT_EQ(c->state(), before);
}

TEST(MultiEmitterTest, BadConfigurationsAreRejected) {
  EXPECT_THAT([] { (void)MultiEmitter(MultiEmitterConfig{}, {}); },
              ThrowsMessage<ConfigError>(HasSubstr("no child emitters")));
  EXPECT_THAT([] { (void)MultiEmitter(MultiEmitterConfig{.shares = {1.0}}, counting(2).owned); },
              ThrowsMessage<ConfigError>(HasSubstr("shares has 1 entries, expected one per")));
  EXPECT_THAT(
      [] { (void)MultiEmitter(MultiEmitterConfig{.shares = {1.0, -1.0}}, counting(2).owned); },
      ThrowsMessage<ConfigError>(HasSubstr("shares[1] = -1")));
  EXPECT_THAT(
      [] {
        (void)MultiEmitter(
            MultiEmitterConfig{.allocation = Allocation::kBandit, .shares = {}, .num_active = 3},
            counting(2).owned);
      },
      ThrowsMessage<ConfigError>(HasSubstr("num_active = 3")));
  std::vector<std::unique_ptr<Emitter>> mixed;
  mixed.push_back(std::make_unique<SampledEmitter>(SampledEmitterConfig{.genome_dim = 3}));
  mixed.push_back(std::make_unique<SampledEmitter>(SampledEmitterConfig{.genome_dim = 4}));
  EXPECT_THAT([&] { (void)MultiEmitter(MultiEmitterConfig{}, std::move(mixed)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("child 1 makes genomes of 4")));
}

}  // namespace
}  // namespace ite::qd
