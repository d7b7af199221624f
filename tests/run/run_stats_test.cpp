// run::read_map_run_stats on a real arm run (against what the run reported while it ran and the
// map it wrote), its budget lookup against a brute-force scan, the header fallbacks and the
// errors naming the file.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/map_run.hpp"
#include "ite/run/run_stats.hpp"

namespace ite::run {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::ThrowsMessage;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("ite_run_stats_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

constexpr std::uint64_t kBudget = 1000;
constexpr double kArmOffset = -3.0;  // the arm archive's qd_score_offset

/// An arm run of 10 generations of 100, as `ite map --robot arm` makes it, and what its
/// progress callback saw.
fs::path arm_run(const fs::path& dir, std::vector<MapProgress>& seen) {
  const fs::path config = dir / "arm.toml";
  std::ofstream(config) << "[map]\ncells_per_dim = 20\nseed = 3\n"
                           "[map_elites]\nnum_random_init = 100\nbatch_size = 100\n";
  RobotSpec spec;
  spec.name = "arm";
  spec.config = config;
  spec.evaluations = kBudget;
  spec.checkpoint_every = 4;
  const auto robot = robots::make_robot(spec);
  const fs::path run_dir = dir / "poly_s12";
  MapRun run = MapRun::create(run_dir, *robot, 1);
  EXPECT_TRUE(run.run(0, thread_pool_evaluate(*robot, 1),
                      [&](const MapProgress& p) { seen.push_back(p); }));
  return run_dir;
}

TEST(RunStatsTest, ReadsWhatTheRunReportedAndItsHeader) {
  const fs::path dir = fresh_dir("read");
  std::vector<MapProgress> seen;
  const fs::path run_dir = arm_run(dir, seen);
  const MapRunStats s = read_map_run_stats(run_dir);
  EXPECT_EQ(s.dir, run_dir);
  EXPECT_EQ(s.name, "poly_s12");
  EXPECT_EQ(s.robot, "arm");
  EXPECT_EQ(s.emitter, "polynomial");
  EXPECT_EQ(s.qd_score_offset, kArmOffset);
  EXPECT_EQ(s.offset_source, "map.toml");
  ASSERT_EQ(s.size(), seen.size());
  ASSERT_EQ(s.cpu_s.size(), seen.size());
  EXPECT_TRUE(s.no_cpu_reason.empty());
  constexpr double kText = 1e-6;  // stats.csv's printed digits
  for (std::size_t i = 0; i < s.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(s.generations[i], static_cast<std::int64_t>(seen[i].generation));
    EXPECT_EQ(s.evaluations[i], static_cast<std::int64_t>(seen[i].evaluations));
    EXPECT_EQ(s.elites[i], seen[i].stats.num_elites);
    EXPECT_NEAR(s.coverage[i], seen[i].stats.coverage, kText);
    EXPECT_NEAR(s.best[i], seen[i].stats.best_fitness, kText);
    EXPECT_NEAR(s.mean[i], seen[i].stats.mean_fitness, kText);
    EXPECT_NEAR(s.qd_score[i], seen[i].stats.qd_score, 1e-3);
    // the fitness sum, two ways: from the QD score and offset, and from the mean
    EXPECT_NEAR(s.fitness_sum(i), static_cast<double>(s.elites[i]) * s.mean[i], 1e-3);
    if (i > 0) {
      EXPECT_GE(s.cpu_s[i], s.cpu_s[i - 1]);
    }
  }
  // the last row's fitness sum is the sum over the map's elites
  double sum = 0.0;
  const io::MapFile map = io::read_map(run_dir);
  for (const auto& e : map.elites) {
    sum += e.fitness;
  }
  EXPECT_EQ(static_cast<std::size_t>(s.elites.back()), map.elites.size());
  EXPECT_NEAR(s.fitness_sum(s.size() - 1), sum, 1e-3);
  fs::remove_all(dir);
}

TEST(RunStatsTest, RowAtIsTheLastRowWithinTheBudget) {
  MapRunStats s;
  s.evaluations = {100, 200, 200, 350, 500};
  for (std::int64_t budget = -1; budget <= 600; ++budget) {
    SCOPED_TRACE(budget);
    // brute force: scan every row
    std::optional<std::size_t> expected;
    for (std::size_t i = 0; i < s.evaluations.size(); ++i) {
      if (s.evaluations[i] <= budget) {
        expected = i;
      }
    }
    if (budget > s.evaluations.back()) {
      expected.reset();  // the run has not reached the budget
    }
    EXPECT_EQ(s.row_at(budget), expected);
  }
  EXPECT_EQ(MapRunStats{}.row_at(0), std::nullopt);
}

TEST(RunStatsTest, SeedGroupNameDropsOnlyATrailingSeedSuffix) {
  EXPECT_EQ(seed_group_name("sampled_s2"), "sampled");
  EXPECT_EQ(seed_group_name("iso_cma_opt_s10"), "iso_cma_opt");
  EXPECT_EQ(seed_group_name("a_s1_s2"), "a_s1");
  EXPECT_EQ(seed_group_name("run_s"), "run_s");
  EXPECT_EQ(seed_group_name("run_sx"), "run_sx");
  EXPECT_EQ(seed_group_name("_s1"), "_s1");
  EXPECT_EQ(seed_group_name("hexapod_duty"), "hexapod_duty");
  EXPECT_EQ(seed_group_name("maps_s2b"), "maps_s2b");
}

const char* const kHeader =
    "generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,qd_score,"
    "elapsed_s";

TEST(RunStatsTest, HeaderFallsBackToTheConfigThenToTheDefaults) {
  const fs::path dir = fresh_dir("fallback");
  std::ofstream(dir / "stats.csv") << kHeader << "\n1,400,400,0,10,0,10,0.1,1.5,0.5,15,2.0\n";
  MapRunStats s = read_map_run_stats(dir);
  EXPECT_EQ(s.emitter, "unknown");
  EXPECT_EQ(s.robot, "hexapod");
  EXPECT_EQ(s.qd_score_offset, -1.0);
  EXPECT_EQ(s.offset_source, "default");
  EXPECT_TRUE(s.cpu_s.empty());
  EXPECT_EQ(s.no_cpu_reason, "no cpu_s column (a run from before it)");
  EXPECT_DOUBLE_EQ(s.fitness_sum(0), 15.0 - 10.0);

  std::ofstream(dir / "config.toml") << "[map]\nrobot = 'arm'\n[emitter]\ntype = 'iso_line'\n"
                                        "[archive]\nqd_score_offset = -2.5\n";
  s = read_map_run_stats(dir);
  EXPECT_EQ(s.emitter, "iso_line");
  EXPECT_EQ(s.robot, "arm");
  EXPECT_EQ(s.qd_score_offset, -2.5);
  EXPECT_EQ(s.offset_source, "config.toml");

  // rows from before the cpu_s column (a run resumed by a newer ite): no CPU times
  std::ofstream(dir / "stats.csv") << kHeader << ",cpu_s\n1,400,400,0,10,0,10,0.1,1.5,0.5,15,2.0,"
                                   << "\n2,800,400,0,10,0,20,0.2,1.5,0.5,30,4.0,3.5\n";
  s = read_map_run_stats(dir);
  EXPECT_EQ(s.size(), 2U);
  EXPECT_TRUE(s.cpu_s.empty());
  EXPECT_THAT(s.no_cpu_reason, HasSubstr("cpu_s empty in rows from before the column"));
  fs::remove_all(dir);
}

TEST(RunStatsTest, BadRunsNameTheFile) {
  const fs::path dir = fresh_dir("bad");
  EXPECT_THAT([&] { (void)read_map_run_stats(dir / "nothing"); },
              ThrowsMessage<ConfigError>(HasSubstr("nothing: not a directory")));
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<ConfigError>(HasSubstr(dir.string() + ": no stats.csv")));
  std::ofstream(dir / "stats.csv") << kHeader << "\n";
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<ConfigError>(HasSubstr("stats.csv: no generations recorded yet")));
  std::ofstream(dir / "stats.csv") << kHeader << "\n1,400,400,0,10,0,10,0.1,1.5,0.5,15,2.0\n"
                                   << "2,300,400,0,10,0,10,0.1,1.5,0.5,15,2.0\n";
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<IoError>(HasSubstr("stats.csv:3: evaluations 300 after 400")));
  std::ofstream(dir / "stats.csv") << "generation,evaluations\n1,400\n";
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<Error>(HasSubstr("no 'elites' column")));
  std::ofstream(dir / "stats.csv") << kHeader << "\n1,400,400,0,10,0,10,0.1,1.5,x,15,2.0\n";
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<IoError>(HasSubstr("stats.csv:2: column 'mean' is 'x'")));
  std::ofstream(dir / "stats.csv") << kHeader << "\n1,400,400,0,10,0,10,0.1,1.5,0.5,15,2.0\n";
  std::ofstream(dir / "map.toml") << "[map\n";
  EXPECT_THAT([&] { (void)read_map_run_stats(dir); },
              ThrowsMessage<ConfigError>(HasSubstr("map.toml:1:")));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ite::run
