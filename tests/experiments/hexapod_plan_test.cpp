// The hexapod experiments' plans against the paper's (Cully et al. 2015; ITE_SPEC.md "Damage
// and environments" and "What the paper reports"), their filters, cells and seeds, and raw.csv.
#include "ite/experiments/hexapod_plan.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/experiments/hexapod_results.hpp"

namespace ite::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::vector<std::string> names(const Plan& p) {
  std::vector<std::string> out;
  for (const Condition& c : p.conditions) {
    out.push_back(c.name);
  }
  return out;
}

const Condition& find(const Plan& p, const std::string& name) {
  for (const Condition& c : p.conditions) {
    if (c.name == name) {
      return c;
    }
  }
  throw std::runtime_error("no condition " + name);
}

TEST(HexapodPlanTest, DamageRunsThePapersSixConditionsAndTheSixLegRemovals) {
  // Fig. 3: C1 intact, C2 a leg shortened by half, C3 a leg unpowered, C4 leg 3 missing, C5 two
  // legs missing, C6 a repaired leg tip; in simulation each of the six legs removed in turn
  const Plan p = make_plan("damage", "paper");
  EXPECT_THAT(names(p), ElementsAre("C1", "C2", "C3", "leg0", "leg1", "leg2", "leg3", "leg4",
                                    "leg5", "C5", "C6"));
  EXPECT_TRUE(find(p, "C1").damages.empty());
  EXPECT_THAT(find(p, "C2").damages, ElementsAre("shortened:5"));
  EXPECT_THAT(find(p, "C3").damages, ElementsAre("unpowered:2"));
  EXPECT_THAT(find(p, "leg3").damages, ElementsAre("missing:3"));
  EXPECT_THAT(find(p, "leg3").label, HasSubstr("(C4)"));
  EXPECT_THAT(find(p, "C5").damages, ElementsAre("missing:1", "missing:4"));
  EXPECT_THAT(find(p, "C6").damages, ElementsAre("repaired:0"));
  for (const Condition& c : p.conditions) {
    EXPECT_EQ(c.slope_deg, 0.0) << c.name;
  }
  EXPECT_THAT(p.methods, ElementsAre("ite"));
  // M-BOA as in the paper: at most 20 trials, stopping at its criterion
  EXPECT_EQ(p.budget, 20);
  EXPECT_TRUE(p.use_stop);
  EXPECT_EQ(p.replicates, 10);
  EXPECT_EQ(make_plan("damage", "small").replicates, 3);
  EXPECT_EQ(make_plan("damage", "small").conditions.size(), p.conditions.size());
}

TEST(HexapodPlanTest, KnockoutsCompareTheFourBaselinesAfter17And150Trials) {
  // Extended Data Fig. 2: IT&E vs map + random search, BO without the map prior, BO and policy
  // gradient in the 36-D controller space; six leg removals; after 17 and 150 trials
  const Plan p = make_plan("knockouts", "paper");
  EXPECT_THAT(names(p), ElementsAre("leg0", "leg1", "leg2", "leg3", "leg4", "leg5"));
  EXPECT_THAT(p.methods,
              ElementsAre("ite", "random", "bo-noprior", "bo-params", "policy-gradient"));
  EXPECT_EQ(p.budget, 150);
  EXPECT_FALSE(p.use_stop);  // every method runs the whole budget
  EXPECT_THAT(p.checkpoints, ElementsAre(17, 150));
  EXPECT_EQ(p.baseline, "ite");
  EXPECT_EQ(p.replicates, 10);
  EXPECT_EQ(make_plan("knockouts", "small").replicates, 1);
}

TEST(HexapodPlanTest, SlopesGoFromMinus20To20DegreesIntactAndWithEachLegRemoved) {
  // Extended Data Fig. 3: slopes -20..+20 degrees, intact and damaged
  const Plan p = make_plan("slopes", "paper");
  std::set<double> slopes;
  std::set<std::string> bases;
  for (const Condition& c : p.conditions) {
    slopes.insert(c.slope_deg);
    bases.insert(c.name.substr(0, c.name.find('@')));
  }
  EXPECT_EQ(slopes, (std::set<double>{-20, -15, -10, -5, 0, 5, 10, 15, 20}));
  EXPECT_EQ(bases, (std::set<std::string>{"intact", "leg0", "leg1", "leg2", "leg3", "leg4",
                                          "leg5"}));
  EXPECT_EQ(p.conditions.size(), 9U * 7U);
  EXPECT_EQ(find(p, "leg3@+10").slope_deg, 10.0);
  EXPECT_THAT(find(p, "leg3@+10").damages, ElementsAre("missing:3"));
  EXPECT_TRUE(find(p, "intact@-20").damages.empty());
  EXPECT_EQ(find(p, "intact@-20").label, "intact, slope -20 deg");
  EXPECT_THAT(p.methods, ElementsAre("ite"));
  EXPECT_EQ(p.budget, 20);
  EXPECT_TRUE(p.use_stop);
  const Plan small = make_plan("slopes", "small");
  EXPECT_EQ(small.conditions.size(), 5U * 7U);  // every 10 degrees
  EXPECT_EQ(small.replicates, 1);
}

TEST(HexapodPlanTest, DescriptorsAdaptWithAMapOfEachAlternativeDescriptor) {
  // Extended Data Fig. 4: the alternative descriptors, each with its own map, duty the baseline
  const Plan p = make_plan("descriptors", "paper");
  EXPECT_TRUE(p.methods_are_descriptors);
  EXPECT_EQ(p.methods.size(), 12U);
  EXPECT_EQ(p.methods.front(), "duty");
  EXPECT_EQ(p.baseline, "duty");
  for (const char* d : {"orientation", "displacement", "energy_total", "energy_relative",
                        "deviation", "grf_total", "grf_relative", "leg_pitch", "leg_roll",
                        "leg_yaw", "random:1"}) {
    EXPECT_NE(std::find(p.methods.begin(), p.methods.end(), d), p.methods.end()) << d;
  }
  EXPECT_THAT(names(p), ElementsAre("leg0", "leg1", "leg2", "leg3", "leg4", "leg5"));
  EXPECT_EQ(p.budget, 150);
  EXPECT_FALSE(p.use_stop);
  EXPECT_THAT(p.checkpoints, ElementsAre(17, 150));
  EXPECT_EQ(p.map_evaluations, 200000U);
  EXPECT_EQ(make_plan("descriptors", "small").map_evaluations, 600U);
}

TEST(HexapodPlanTest, UnknownExperimentsAndScalesAreRefused) {
  EXPECT_THAT([] { (void)make_plan("walking", "small"); },
              ::testing::ThrowsMessage<ConfigError>(
                  ::testing::StrEq("ite experiment walking: unknown experiment")));
  EXPECT_THAT([] { (void)make_plan("damage", "huge"); },
              ::testing::ThrowsMessage<ConfigError>(
                  ::testing::StrEq("--scale 'huge': expected 'small' or 'paper'")));
  for (const std::string& n : experiment_names()) {
    EXPECT_EQ(make_plan(n, "small").name, n);
  }
}

TEST(HexapodPlanTest, FiltersKeepThePlansOrderAndRefuseUnknownNames) {
  Plan p = make_plan("damage", "small");
  select_conditions(p, {"C6", "leg1", "C2"});
  EXPECT_THAT(names(p), ElementsAre("C2", "leg1", "C6"));  // the plan's order
  select_conditions(p, {});
  EXPECT_EQ(p.conditions.size(), 3U);
  EXPECT_THAT([&] { select_conditions(p, {"C4"}); },
              ::testing::ThrowsMessage<ConfigError>(::testing::StrEq(
                  "--only C4: not a condition of damage (expected one of C2, leg1, C6)")));
  Plan k = make_plan("knockouts", "small");
  select_methods(k, {"random", "ite"});
  EXPECT_THAT(k.methods, ElementsAre("random", "ite"));
  EXPECT_THAT([&] { select_methods(k, {"bo"}); },
              ::testing::ThrowsMessage<ConfigError>(
                  ::testing::StrEq("--method bo: not a method of ite experiment knockouts")));
}

TEST(HexapodPlanTest, CellsAreEveryConditionMethodMapAndReplicateInPlanOrder) {
  Plan p = make_plan("knockouts", "small");
  p.replicates = 2;
  const std::vector<Cell> cells = plan_cells(p, 3);
  ASSERT_EQ(cells.size(), 6U * 5U * 3U * 2U);
  EXPECT_EQ(cells[0].condition, 0U);
  EXPECT_EQ(cells[1].replicate, 1);
  EXPECT_EQ(cells[2].map_index, 1U);
  EXPECT_EQ(cells[6].method, 1U);
  std::set<std::string> keys;
  for (const Cell& c : cells) {
    keys.insert(cell_key(p.conditions[c.condition].name, p.methods[c.method], c.map_index,
                         c.replicate));
  }
  EXPECT_EQ(keys.size(), cells.size());
  // descriptors: each adapts with its own map only
  Plan d = make_plan("descriptors", "small");
  const std::vector<Cell> dc = plan_cells(d, d.methods.size());
  ASSERT_EQ(dc.size(), 6U * 12U);
  for (const Cell& c : dc) {
    EXPECT_EQ(c.map_index, c.method);
  }
}

TEST(HexapodPlanTest, EachCellHasItsOwnReproducibleSeed) {
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < 500; ++i) {
    const std::uint64_t s = cell_seed(1, i);
    EXPECT_EQ(s, cell_seed(1, i));
    EXPECT_LT(s, 1ULL << 62);
    seeds.insert(s);
  }
  EXPECT_EQ(seeds.size(), 500U);
  EXPECT_NE(cell_seed(1, 0), cell_seed(2, 0));
}

// ---- raw.csv -------------------------------------------------------------------------------------

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() /
         ("ite_hexapod_raw_" + std::to_string(getpid()) + "_" + name + ".csv");
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CellResult result(const std::string& condition, const std::string& method, int replicate) {
  CellResult r;
  r.condition = condition;
  r.method = method;
  r.replicate = replicate;
  r.slope_deg = -5;
  r.trials = 3;
  r.stopped = true;
  r.best_observed = 0.1234567;
  r.best_measured = 0.25;
  r.reference = 0.5;
  r.compute_s = 0.01;
  r.curve = {0.1, 0.2, 0.25};
  return r;
}

TEST(HexapodResultsTest, RowsAreWrittenInPlanOrderAndReadBack) {
  const Plan p = make_plan("knockouts", "small");
  const std::vector<Cell> cells = plan_cells(p, 1);
  const std::vector<CellResult> rows = {result("leg2", "random", 0), result("leg0", "ite", 0),
                                        result("leg0", "bo-params", 0)};
  const fs::path path = temp_file("order");
  write_raw(path, p, cells, rows);
  const std::string text = read(path);
  EXPECT_EQ(text,
            std::string(raw_header()) +
                "leg0,ite,0,0,-5,3,1,0.123457,0.250000,0.500000,0.010000,0.1000;0.2000;0.2500\n"
                "leg0,bo-params,0,0,-5,3,1,0.123457,0.250000,0.500000,0.010000,"
                "0.1000;0.2000;0.2500\n"
                "leg2,random,0,0,-5,3,1,0.123457,0.250000,0.500000,0.010000,"
                "0.1000;0.2000;0.2500\n");
  const std::vector<CellResult> back = read_raw(path);
  ASSERT_EQ(back.size(), 3U);
  EXPECT_EQ(back[0].method, "ite");
  EXPECT_EQ(back[2].condition, "leg2");
  EXPECT_EQ(back[1].curve, (std::vector<double>{0.1, 0.2, 0.25}));
  EXPECT_EQ(back[1].best_observed, 0.123457);
  EXPECT_TRUE(back[1].stopped);
  fs::remove(path);
  EXPECT_TRUE(read_raw(path).empty());  // no file: nothing done yet
}

TEST(HexapodResultsTest, ADamagedFileIsRefusedWithItsLine) {
  const fs::path path = temp_file("damaged");
  {
    std::ofstream out(path);
    out << raw_header() << "leg0,ite,0,0,0,3,1,0.1\n";
  }
  EXPECT_THAT([&] { (void)read_raw(path); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr(
                  ":2: 8 fields, expected 12 (a damaged file? delete it to start over)")));
  {
    std::ofstream out(path);
    out << "trial,entry\n";
  }
  EXPECT_THAT([&] { (void)read_raw(path); },
              ::testing::ThrowsMessage<ConfigError>(
                  HasSubstr("not the raw results of ite experiment (header 'trial,entry')")));
  {
    std::ofstream out(path);
    out << raw_header() << "leg0,ite,0,0,0,three,1,0.1,0.2,0.3,0.4,0.5\n";
  }
  EXPECT_THAT([&] { (void)read_raw(path); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr(":2: a value is not a number")));
  fs::remove(path);
}

}  // namespace
}  // namespace ite::experiments
