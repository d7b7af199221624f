#include "ite/qd/selection.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

Archive archive_of(int n) {
  Archive archive(Grid(GridConfig{.cells_per_dim = {10, 10},
                                  .lower = {0.0, 0.0},
                                  .upper = {1.0, 1.0},
                                  .binning = BinningMode::kUniform}));
  for (int k = 0; k < n; ++k) {
    const double x = 0.05 + 0.1 * k;
    (void)archive.add(std::vector<double>{x, 0.05, 0.5}, 0.0, std::vector<double>{x, 0.05}, 0);
  }
  return archive;
}

TellInfo told(AddStatus status, std::int64_t cell) {
  return TellInfo{.status = status, .valid = true, .fitness = 0.0, .previous_fitness = {},
                  .cell_index = cell};
}

TEST(ParentSelectionTest, UniformDrawsExactlyAsTheParentSampler) {
  const Archive archive = archive_of(7);
  ParentSelection uniform(SelectorConfig{});
  uniform.begin(archive);
  const ParentSampler sampler(archive);
  Rng a(3);
  Rng b(3);
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(&uniform.pick(a), &sampler.sample(b));
  }
  EXPECT_EQ(uniform.state(), "");
  EXPECT_THAT([&] { uniform.restore_state("curiosity 0"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("uniform selection has no state")));
}

TEST(ParentSelectionTest, CuriosityCreditsParentsAndResetsNewElites) {
  const Archive archive = archive_of(3);  // cells 0, 1, 2
  ParentSelection curiosity(SelectorConfig{.kind = ParentSelector::kCuriosity});
  curiosity.begin(archive);
  Rng rng(1);
  std::vector<std::int64_t> parents;
  for (int i = 0; i < 4; ++i) {
    parents.push_back(curiosity.pick(rng).cell_index);
    curiosity.credit_last_pick();
  }
  // offspring 0 and 2 get in (cells 50 and the parent's own), 1 and 3 do not
  std::vector<TellInfo> results{told(AddStatus::kNew, 50), told(AddStatus::kNotAdded, 1),
                                told(AddStatus::kImproved, parents[2]),
                                told(AddStatus::kNotAdded, 2)};
  std::map<std::int64_t, double> expected;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const bool added = results[k].status != AddStatus::kNotAdded;
    if (added) {
      expected[*results[k].cell_index] = 0.0;
    }
    expected[parents[k]] += added ? 1.0 : -0.5;
  }
  curiosity.tell(results);
  for (const auto& [cell, s] : expected) {
    EXPECT_EQ(curiosity.score(cell), s) << "cell " << cell;
  }
  EXPECT_EQ(curiosity.score(99), 0.0);
  // the state round-trips exactly
  ParentSelection copy(SelectorConfig{.kind = ParentSelector::kCuriosity});
  copy.restore_state(curiosity.state());
  EXPECT_EQ(copy.state(), curiosity.state());
  for (const auto& [cell, s] : expected) {
    EXPECT_EQ(copy.score(cell), s);
  }
  // results of a batch not begun (random initialisation) change nothing
  const std::string before = curiosity.state();
  curiosity.tell(results);
  EXPECT_EQ(curiosity.state(), before);
}

TEST(ParentSelectionTest, TheTournamentPicksTheMoreCuriousElite) {
  const Archive archive = archive_of(4);
  ParentSelection curiosity(SelectorConfig{.kind = ParentSelector::kCuriosity,
                                           .tournament_size = 4});
  // make the third filled cell curious: three of its offspring got in
  const std::int64_t curious_cell = archive.filled_cells()[2];
  curiosity.begin(archive);
  Rng rng(2);
  std::vector<TellInfo> results;
  for (int i = 0; i < 200 && results.size() < 3; ++i) {
    if (curiosity.pick(rng).cell_index == curious_cell) {
      curiosity.credit_last_pick();
      results.push_back(told(AddStatus::kNew, 60 + static_cast<std::int64_t>(results.size())));
    }
  }
  curiosity.tell(results);
  ASSERT_EQ(curiosity.score(curious_cell), 3.0);
  curiosity.begin(archive);
  int from_two = 0;
  constexpr int kPicks = 2000;
  for (int i = 0; i < kPicks; ++i) {
    from_two += static_cast<int>(curiosity.pick(rng).cell_index == curious_cell);
  }
  // P(that cell among 4 uniform draws of 4 cells) = 1 - (3/4)^4 = 0.68, against 0.25 uniformly
  EXPECT_NEAR(from_two / static_cast<double>(kPicks), 1.0 - 0.75 * 0.75 * 0.75 * 0.75, 0.05);
}

TEST(ParentSelectionTest, EveryMutationEmitterTakesTheCuriositySelector) {
  const Archive archive = archive_of(5);
  const SelectorConfig curious{.kind = ParentSelector::kCuriosity};
  SampledEmitter sampled(SampledEmitterConfig{.genome_dim = 3, .selector = curious});
  PolynomialMutationEmitter polynomial(
      PolynomialEmitterConfig{.genome_dim = 3, .selector = curious});
  IsoLineEmitter iso_line(IsoLineEmitterConfig{.genome_dim = 3, .selector = curious});
  for (Emitter* e : std::vector<Emitter*>{&sampled, &polynomial, &iso_line}) {
    Rng rng(4);
    const auto offspring = e->ask(archive, rng, 6);
    std::vector<TellInfo> results(6, told(AddStatus::kNotAdded, 0));
    e->tell_results(offspring, results);
    // six rejected offspring: -0.5 each, spread over their parents
    const std::string state = e->state();
    EXPECT_THAT(state, testing::StartsWith("curiosity "));
    SampledEmitter plain(SampledEmitterConfig{.genome_dim = 3});
    EXPECT_EQ(plain.state(), "");
  }
  EXPECT_THAT([] { (void)ParentSelection(SelectorConfig{.tournament_size = 0}); },
              ThrowsMessage<ConfigError>(HasSubstr("selector.tournament_size = 0")));
}

}  // namespace
}  // namespace ite::qd
