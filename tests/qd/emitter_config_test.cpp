// The emitter of a map run from its settings: the emitter made, its name in the map header and
// the checks of the settings (qd/emitter_config.hpp).
#include "ite/qd/emitter_config.hpp"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite::qd {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr std::size_t kBatch = 400;

TEST(EmitterConfigTest, TheDefaultIsThePapersSampledEmitter) {
  const EmitterConfig c;
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(describe_emitter(c, kBatch), "sampled");
  const auto emitter = make_emitter(c, 36, kBatch);
  EXPECT_NE(dynamic_cast<SampledEmitter*>(emitter.get()), nullptr);
  EXPECT_EQ(emitter->genome_dim(), 36U);
  EXPECT_EQ(make_emitter(c, 8, kBatch)->genome_dim(), 8U);
}

TEST(EmitterConfigTest, OtherSettingsAreNamedWithTheirValues) {
  EmitterConfig sampled;
  sampled.spec.sampled.mutation_rate = 0.1;
  EXPECT_EQ(describe_emitter(sampled, kBatch), "sampled(num_values=21, mutation_rate=0.1)");
  EmitterConfig curious;
  curious.spec.type = "iso_line";
  curious.spec.selector.kind = ParentSelector::kCuriosity;
  EXPECT_EQ(describe_emitter(curious, kBatch),
            "iso_line(iso_stddev=0.01, line_stddev=0.2, selector=curiosity, tournament_size=2)");
  EXPECT_NE(dynamic_cast<IsoLineEmitter*>(make_emitter(curious, 36, kBatch).get()), nullptr);
}

TEST(EmitterConfigTest, CmaMeSharesTheBatchBetweenBatchOverLambdaEmitters) {
  // lambda = 4 + floor(3 ln 36) = 14 for 36 genes: 400 / 14 = 28 emitters
  EmitterConfig c;
  c.spec.type = "cma_me";
  EXPECT_EQ(describe_emitter(c, kBatch), "cma_me(sigma0=0.1, lambda=14) x 28");
  EXPECT_NE(dynamic_cast<MultiEmitter*>(make_emitter(c, 36, kBatch).get()), nullptr);
  EXPECT_EQ(describe_emitter(c, 10), "cma_me(sigma0=0.1, lambda=14)");
  EXPECT_NE(dynamic_cast<CmaMeEmitter*>(make_emitter(c, 36, 10).get()), nullptr);
  c.spec.num_emitters = 3;
  EXPECT_EQ(describe_emitter(c, kBatch), "cma_me(sigma0=0.1, lambda=14) x 3");
  // the optimizing emitter and the best-elite start are named; the defaults are not (so the
  // headers of earlier maps read the same)
  c.spec.cma_me.ranker = CmaMeRanker::kObjective;
  EXPECT_EQ(describe_emitter(c, kBatch), "cma_me(sigma0=0.1, lambda=14, ranker=objective) x 3");
  c.spec.cma_me.start = CmaMeStart::kBestElite;
  EXPECT_EQ(describe_emitter(c, kBatch),
            "cma_me(sigma0=0.1, lambda=14, ranker=objective, start=best) x 3");
  c.spec.num_emitters = 1;
  const auto made = make_emitter(c, 36, kBatch);
  const auto* one = dynamic_cast<CmaMeEmitter*>(made.get());
  ASSERT_NE(one, nullptr);
  EXPECT_EQ(one->config().ranker, CmaMeRanker::kObjective);
  EXPECT_EQ(one->config().start, CmaMeStart::kBestElite);
}

TEST(EmitterConfigTest, MultiRunsItsChildrenSideBySide) {
  EmitterConfig c;
  c.spec.type = "multi";
  c.multi.allocation = Allocation::kBandit;
  c.children.resize(2);
  c.children[0].type = "iso_line";
  c.children[1].type = "cma_me";
  EXPECT_NO_THROW(c.validate());
  EXPECT_EQ(describe_emitter(c, kBatch),
            "multi(bandit num_active=1 exploration=1: iso_line(iso_stddev=0.01, "
            "line_stddev=0.2), cma_me(sigma0=0.1, lambda=14))");
  c.multi.allocation = Allocation::kFixed;
  c.multi.shares = {3.0, 1.0};
  EXPECT_THAT(describe_emitter(c, kBatch), HasSubstr("multi(fixed shares=3:1: "));
  EXPECT_NE(dynamic_cast<MultiEmitter*>(make_emitter(c, 36, kBatch).get()), nullptr);
}

TEST(EmitterConfigTest, ThePiecesAssembleTheWholeDescription) {
  // the optimizer run's emitter set (data/map_building/configs/iso_cma_opt.toml)
  EmitterConfig c;
  c.spec.type = "multi";
  c.multi.shares = {0.45, 0.45, 0.1};
  c.children.resize(3);
  c.children[0].type = "iso_line";
  c.children[0].selector.kind = ParentSelector::kCuriosity;
  c.children[1].type = "cma_me";
  c.children[1].num_emitters = 14;
  c.children[2].type = "cma_me";
  c.children[2].cma_me.ranker = CmaMeRanker::kObjective;
  c.children[2].cma_me.start = CmaMeStart::kBestElite;
  c.children[2].cma_me.lambda = 40;
  ASSERT_NO_THROW(c.validate());
  std::vector<std::string> kids;
  for (const EmitterSpec& child : c.children) {
    kids.push_back(describe_emitter_spec(child));
  }
  EXPECT_EQ(kids[0], "iso_line(iso_stddev=0.01, line_stddev=0.2, selector=curiosity, "
                     "tournament_size=2)");
  EXPECT_EQ(kids[1], "cma_me(sigma0=0.1, lambda=14) x 14");
  EXPECT_EQ(kids[2], "cma_me(sigma0=0.1, lambda=40, ranker=objective, start=best)");
  EXPECT_EQ(describe_multi_emitter(c.multi, kids), describe_emitter(c, kBatch));
  // a single emitter: the spec's text is the whole text, the paper's sampled one included
  EmitterConfig paper;
  EXPECT_EQ(describe_emitter_spec(paper.spec), "sampled");
  EXPECT_EQ(describe_emitter_spec(paper.spec), describe_emitter(paper, kBatch));
  EXPECT_THAT([&] { (void)describe_emitter_spec(c.spec); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("describe_multi_emitter")));
}

TEST(EmitterConfigTest, BadSettingsNameTheFieldAndTheExpectation) {
  const auto refused = [](const EmitterConfig& c, const std::string& message) {
    EXPECT_THAT([&] { c.validate(); }, ThrowsMessage<ConfigError>(HasSubstr(message))) << message;
  };
  EmitterConfig type;
  type.spec.type = "genetic";
  refused(type, "map config: emitter.type = genetic, expected 'sampled', 'polynomial', "
                "'iso_line', 'cma_me' or 'multi'");
  EmitterConfig no_children;
  no_children.spec.type = "multi";
  refused(no_children, "map config: emitter.children = [], expected at least one child");
  EmitterConfig nested = no_children;
  nested.children.resize(1);
  nested.children[0].type = "multi";
  refused(nested, "map config: emitter.children[0].type = multi, expected 'sampled', "
                  "'polynomial', 'iso_line' or 'cma_me' (a child is not 'multi')");
  EmitterConfig orphans;
  orphans.children.resize(2);
  refused(orphans, "map config: emitter.children = 2 tables, expected none unless "
                   "emitter.type = 'multi'");
  EmitterConfig curious_cma;
  curious_cma.spec.type = "cma_me";
  curious_cma.spec.selector.kind = ParentSelector::kCuriosity;
  refused(curious_cma, "map config: emitter.selector = 'curiosity', expected 'uniform' with "
                       "type 'cma_me'");
}

}  // namespace
}  // namespace ite::qd
