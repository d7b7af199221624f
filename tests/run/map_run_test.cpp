// run::MapRun on the arm (no physics engine): what a run writes, resume after a stop at every
// generation equal to the uninterrupted run, thread-count independence, and the refusals.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/file_lock.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/robots/arm/evaluator.hpp"
#include "ite/robots/arm/robot.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/map_run.hpp"

namespace ite::run {
namespace {

namespace fs = std::filesystem;
using testing::AllOf;
using testing::HasSubstr;
using testing::ThrowsMessage;

// a small arm run: 12 generations of 100 on a 20 x 20 grid, a checkpoint every 3
constexpr std::uint64_t kBudget = 1200;
constexpr std::uint64_t kGenerations = 12;
constexpr int kCheckpointEvery = 3;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("ite_map_run_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

/// the stats rows without their timing columns (elapsed_s, cpu_s)
std::vector<std::string> stats_without_timing(const fs::path& dir) {
  std::vector<std::string> rows;
  for (const std::string& line : lines_of(read_file(dir / "stats.csv"))) {
    const auto cpu = line.rfind(',');
    rows.push_back(line.substr(0, line.rfind(',', cpu - 1)));
  }
  return rows;
}

/// map.toml without its creation time
std::string header_without_time(const fs::path& dir) {
  std::string out;
  for (const std::string& line : lines_of(read_file(dir / "map.toml"))) {
    if (!line.starts_with("created_utc")) {
      out += line + "\n";
    }
  }
  return out;
}

fs::path small_arm_config() {
  const fs::path path = fresh_dir("config") / "arm.toml";
  std::ofstream(path) << "[map]\ncells_per_dim = 20\nseed = 5\n"
                         "[map_elites]\nnum_random_init = 100\nbatch_size = 100\n";
  return path;
}

std::unique_ptr<Robot> small_arm() {
  RobotSpec spec;
  spec.name = "arm";
  spec.config = small_arm_config();
  spec.evaluations = kBudget;
  spec.checkpoint_every = kCheckpointEvery;
  return robots::make_robot(spec);
}

/// creates a run in `dir` and runs it with `threads` to `budget` (0: the robot's)
void run_straight(const fs::path& dir, const Robot& robot, int threads = 2,
                  std::uint64_t budget = 0) {
  MapRun run = MapRun::create(dir, robot, threads);
  ASSERT_TRUE(run.run(budget, thread_pool_evaluate(robot, threads)));
}

TEST(MapRunTest, TheProgressRateLooksBackOverTheLastGenerations) {
  const auto robot = small_arm();
  const fs::path dir = fresh_dir("rate") / "run";
  constexpr std::uint64_t kLonger = 100 * (kProgressRateWindow + 10);  // 100 per generation
  std::vector<MapProgress> seen;
  MapRun run = MapRun::create(dir, *robot, 1);
  ASSERT_TRUE(run.run(kLonger, thread_pool_evaluate(*robot, 1),
                      [&](const MapProgress& p) { seen.push_back(p); }));
  ASSERT_EQ(seen.size(), kProgressRateWindow + 10);
  for (std::size_t g = 0; g < seen.size(); ++g) {
    // from the progress of kProgressRateWindow generations before (the run's start at first)
    const bool whole = g < kProgressRateWindow;
    const double w0 = whole ? 0.0 : seen[g - kProgressRateWindow].wall_s;
    const double e0 = whole ? 0.0 : static_cast<double>(seen[g - kProgressRateWindow].evaluations);
    const double rate = (static_cast<double>(seen[g].evaluations) - e0) / (seen[g].wall_s - w0);
    EXPECT_DOUBLE_EQ(seen[g].evals_per_s, rate) << "generation " << g + 1;
    EXPECT_DOUBLE_EQ(seen[g].eta_s, static_cast<double>(kLonger - seen[g].evaluations) / rate);
  }
  EXPECT_EQ(seen.back().eta_s, 0.0);
}

TEST(MapRunTest, ANewRunWritesTheConfigTheMapAndOneStatsRowPerGeneration) {
  const auto robot = small_arm();
  const fs::path dir = fresh_dir("new") / "run";  // created by the run
  std::vector<MapProgress> seen;
  {
    MapRun run = MapRun::create(dir, *robot, 1);
    EXPECT_FALSE(run.resumed());
    EXPECT_EQ(read_file(dir / "config.toml"), robot->map_settings().config_toml);
    ASSERT_TRUE(run.run(0, thread_pool_evaluate(*robot, 1),
                        [&](const MapProgress& p) { seen.push_back(p); }));
    EXPECT_EQ(run.evaluations(), kBudget);
  }
  ASSERT_EQ(seen.size(), kGenerations);
  for (std::size_t g = 0; g < seen.size(); ++g) {
    EXPECT_EQ(seen[g].generation, g + 1);
    EXPECT_EQ(seen[g].evaluations, 100 * (g + 1));
    EXPECT_EQ(seen[g].budget, kBudget);
    EXPECT_EQ(seen[g].checkpoint, (g + 1) % kCheckpointEvery == 0 || g + 1 == kGenerations);
  }
  const std::vector<std::string> stats = lines_of(read_file(dir / "stats.csv"));
  ASSERT_EQ(stats.size(), kGenerations + 1);
  EXPECT_EQ(stats[0],
            "generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,"
            "qd_score,elapsed_s,cpu_s");
  EXPECT_THAT(stats[1], testing::StartsWith("1,100,100,0,"));
  EXPECT_THAT(stats[12], testing::StartsWith("12,1200,100,0,"));

  // the map is what MAP-Elites gives with the same settings and the arm's evaluator
  const io::MapFile map = io::read_map(dir);
  EXPECT_EQ(map.info.robot, "arm");
  EXPECT_EQ(map.info.num_evaluations, kBudget);
  EXPECT_EQ(map.info.num_generations, kGenerations);
  EXPECT_EQ(map.info.seed, 5U);
  EXPECT_EQ(map.genome_dim, 8U);
  ASSERT_TRUE(map.rng_state.has_value());
  qd::MapElitesConfig config;
  config.num_random_init = 100;
  config.batch_size = 100;
  config.archive.qd_score_offset = -3.0;
  config.seed = 5;
  qd::MapElites me(config, qd::Grid(robots::arm::grid_config(20)),
                   std::make_unique<qd::PolynomialMutationEmitter>(qd::PolynomialEmitterConfig{
                       .genome_dim = 8, .eta = 10.0, .mutation_rate = 1.0 / 8}));
  robots::arm::ArmEvaluator evaluator;
  me.run(
      [&](const qd::Batch& batch) {
        std::vector<qd::Evaluation> out;
        for (const auto& g : batch.genomes) {
          out.push_back(evaluator.evaluate(g));
        }
        return out;
      },
      kBudget);
  const qd::MapElitesState expected = me.state();
  EXPECT_EQ(map.elites, expected.elites);
  EXPECT_EQ(*map.rng_state, expected.rng_state);
}

TEST(MapRunTest, AStopAtAnyGenerationResumesToTheUninterruptedMap) {
  const auto robot = small_arm();
  const fs::path straight = fresh_dir("straight");
  run_straight(straight, *robot);
  const std::string payload = read_file(straight / "map.1200.bin");
  ASSERT_FALSE(payload.empty());
  for (std::uint64_t k = 1; k < kGenerations; ++k) {
    SCOPED_TRACE("stopped after generation " + std::to_string(k));
    const fs::path dir = fresh_dir("stopped_" + std::to_string(k));
    std::atomic<bool> stop{false};
    {
      MapRun run = MapRun::create(dir, *robot, 2);
      const bool done = run.run(0, thread_pool_evaluate(*robot, 2, &stop),
                                [&](const MapProgress& p) { stop = p.generation == k; }, &stop);
      EXPECT_FALSE(done);
      EXPECT_EQ(run.evaluations(), 100 * k);  // the checkpoint's
    }
    const io::MapFile checkpoint = io::read_map(dir);
    EXPECT_EQ(checkpoint.info.num_generations, k);
    const std::vector<std::string> rows_before = lines_of(read_file(dir / "stats.csv"));
    ASSERT_EQ(rows_before.size(), k + 1);
    {
      MapRun run = MapRun::resume(dir, *robot);
      EXPECT_TRUE(run.resumed());
      EXPECT_EQ(run.evaluations(), 100 * k);
      EXPECT_TRUE(run.run(0, thread_pool_evaluate(*robot, 3)));
    }
    EXPECT_EQ(read_file(dir / "map.1200.bin"), payload);
    EXPECT_EQ(header_without_time(dir), header_without_time(straight));
    EXPECT_EQ(stats_without_timing(dir), stats_without_timing(straight));
    // the rows before the stop are kept as written, their times included
    const std::vector<std::string> rows_after = lines_of(read_file(dir / "stats.csv"));
    EXPECT_EQ(std::vector<std::string>(rows_after.begin(), rows_after.begin() + k + 1),
              rows_before);
  }
}

TEST(MapRunTest, AStoppedRunContinuesInTheSameObjectAsIfResumed) {
  const auto robot = small_arm();
  const fs::path straight = fresh_dir("straight_object");
  run_straight(straight, *robot);
  const fs::path dir = fresh_dir("same_object");
  std::atomic<bool> stop{false};
  MapRun run = MapRun::create(dir, *robot, 2);
  const BatchEvaluate evaluate = thread_pool_evaluate(*robot, 2, &stop);
  EXPECT_FALSE(run.run(0, evaluate, [&](const MapProgress& p) { stop = p.generation == 4; },
                       &stop));
  stop = false;
  EXPECT_TRUE(run.run(0, evaluate, {}, &stop));
  EXPECT_EQ(read_file(dir / "map.1200.bin"), read_file(straight / "map.1200.bin"));
  EXPECT_EQ(stats_without_timing(dir), stats_without_timing(straight));
}

TEST(MapRunTest, ExtendingTheBudgetFromAGenerationBoundaryEqualsTheLargerRun) {
  // `ite map --evals 700` then `--resume --evals 1200` is the straight 1200 run: the first
  // budget ends on a generation boundary (100 random + 6 batches of 100)
  const auto robot = small_arm();
  const fs::path straight = fresh_dir("extend_straight");
  run_straight(straight, *robot);
  const fs::path dir = fresh_dir("extend_aligned");
  run_straight(dir, *robot, 2, 700);
  {
    MapRun run = MapRun::resume(dir, *robot);
    EXPECT_EQ(run.evaluations(), 700U);
    ASSERT_TRUE(run.run(0, thread_pool_evaluate(*robot, 1)));
  }
  EXPECT_EQ(read_file(dir / "map.1200.bin"), read_file(straight / "map.1200.bin"));
  EXPECT_EQ(header_without_time(dir), header_without_time(straight));
  EXPECT_EQ(stats_without_timing(dir), stats_without_timing(straight));

  // a budget inside a generation cuts it short (750: a last batch of 50), and the extension
  // goes on from there, one generation more than the straight run, to the same budget
  const fs::path cut = fresh_dir("extend_cut");
  run_straight(cut, *robot, 2, 750);
  const std::vector<std::string> first = lines_of(read_file(cut / "stats.csv"));
  ASSERT_EQ(first.size(), 1 + 8U);  // header, the random generation and 7 batches
  EXPECT_TRUE(first.back().starts_with("8,750,50,")) << first.back();
  {
    MapRun run = MapRun::resume(cut, *robot);
    ASSERT_TRUE(run.run(0, thread_pool_evaluate(*robot, 2)));
  }
  const std::vector<std::string> rows = lines_of(read_file(cut / "stats.csv"));
  ASSERT_EQ(rows.size(), 1 + kGenerations + 1);
  EXPECT_TRUE(rows[9].starts_with("9,850,100,")) << rows[9];
  EXPECT_TRUE(rows.back().starts_with("13,1200,50,")) << rows.back();
  EXPECT_EQ(io::read_map(cut).info.num_evaluations, 1200U);
}

TEST(MapRunTest, TheMapDoesNotDependOnTheNumberOfThreads) {
  const auto robot = small_arm();
  const fs::path one = fresh_dir("threads_1");
  const fs::path three = fresh_dir("threads_3");
  run_straight(one, *robot, 1);
  run_straight(three, *robot, 3);
  EXPECT_EQ(read_file(one / "map.1200.bin"), read_file(three / "map.1200.bin"));
  EXPECT_EQ(stats_without_timing(one), stats_without_timing(three));
}

TEST(MapRunTest, ResumingRemovesTheTemporariesOfKilledWritersAndKeepsOldStatsWithoutCpuTime) {
  const auto robot = small_arm();
  const fs::path straight = fresh_dir("straight_old");
  run_straight(straight, *robot);
  const fs::path dir = fresh_dir("old_stats");
  std::atomic<bool> stop{false};
  {
    MapRun run = MapRun::create(dir, *robot, 1);
    (void)run.run(0, thread_pool_evaluate(*robot, 1, &stop),
                  [&](const MapProgress& p) { stop = p.generation == 6; }, &stop);
  }
  // stats.csv as runs wrote it before the cpu_s column
  std::string old_stats;
  for (const std::string& line : lines_of(read_file(dir / "stats.csv"))) {
    old_stats += line.substr(0, line.rfind(',')) + "\n";
  }
  std::ofstream(dir / "stats.csv") << old_stats;
  // a temporary of a writer that was killed (a process that has ended), and one of ours
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::_exit(0);
  }
  ::waitpid(pid, nullptr, 0);
  const fs::path stale = dir / (".map.toml.tmp." + std::to_string(pid));
  const fs::path live = dir / (".map.toml.tmp." + std::to_string(::getpid()));
  std::ofstream(stale) << "x";
  std::ofstream(live) << "x";
  {
    MapRun run = MapRun::resume(dir, *robot);
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(live));
    EXPECT_TRUE(run.run(0, thread_pool_evaluate(*robot, 1)));
  }
  const std::vector<std::string> rows = lines_of(read_file(dir / "stats.csv"));
  ASSERT_EQ(rows.size(), kGenerations + 1);
  EXPECT_THAT(rows[6], testing::EndsWith(","));  // no cpu_s for the rows before
  EXPECT_THAT(rows[7], testing::Not(testing::EndsWith(",")));
  EXPECT_EQ(read_file(dir / "map.1200.bin"), read_file(straight / "map.1200.bin"));
}

TEST(MapRunTest, ANewRunRefusesAFolderThatHoldsAMapOrIsLocked) {
  const auto robot = small_arm();
  const fs::path dir = fresh_dir("holds_a_map");
  run_straight(dir, *robot);
  const std::string stats = read_file(dir / "stats.csv");
  EXPECT_THAT([&] { (void)MapRun::create(dir, *robot); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("--out " + dir.string()),
                                               HasSubstr("already holds a map"),
                                               HasSubstr("--resume " + dir.string()))));
  EXPECT_EQ(read_file(dir / "stats.csv"), stats);  // untouched

  const fs::path locked = fresh_dir("locked");
  const FileLock other = FileLock::acquire(locked / ".ite.lock", "another run");
  EXPECT_THAT([&] { (void)MapRun::create(locked, *robot); },
              ThrowsMessage<IoError>(HasSubstr("the run folder " + locked.string()
                                               + " is in use by process "
                                               + std::to_string(::getpid()))));
  EXPECT_FALSE(fs::exists(locked / "config.toml"));
}

TEST(MapRunTest, ResumeRefusesALockedFolderAndFoldersWithoutACheckpoint) {
  const auto robot = small_arm();
  const fs::path dir = fresh_dir("resume_locked");
  run_straight(dir, *robot);
  {
    const FileLock other = FileLock::acquire(dir / ".ite.lock", "another run");
    EXPECT_THAT([&] { (void)MapRun::resume(dir, *robot); },
                ThrowsMessage<IoError>(HasSubstr("is in use by process")));
  }
  // a folder without a run
  const fs::path empty = fresh_dir("empty");
  EXPECT_THROW((void)MapRun::resume(empty, *robot), IoError);
  // a run stopped before its first checkpoint
  const fs::path first = fresh_dir("first");
  std::ofstream(first / "config.toml") << robot->map_settings().config_toml;
  EXPECT_THAT([&] { (void)MapRun::resume(first, *robot); },
              ThrowsMessage<IoError>(AllOf(HasSubstr("stopped before its first checkpoint"),
                                           HasSubstr("start it again"))));
  // a map without the checkpoint state (a map, not a run)
  const fs::path plain = fresh_dir("plain");
  io::MapFile map = io::read_map(dir);
  map.rng_state.reset();
  io::write_map(plain, map);
  EXPECT_THAT([&] { (void)MapRun::resume(plain, *robot); },
              ThrowsMessage<IoError>(HasSubstr("has no checkpoint state")));
}

/// an analytic robot that is not the arm: 8 genes, the first two are the descriptor
class PlaneRobot final : public Robot {
 public:
  class Evaluator final : public qd::Evaluator {
   public:
    [[nodiscard]] qd::Evaluation evaluate(std::span<const double> g) override {
      return {.fitness = -g[2], .descriptor = {g[0], g[1]}, .valid = true, .reason = {}};
    }

    [[nodiscard]] int genome_dim() const override { return 8; }

    [[nodiscard]] int descriptor_dim() const override { return 2; }
  };

  [[nodiscard]] std::string name() const override { return "plane"; }
  [[nodiscard]] std::string condition() const override { return "intact"; }
  [[nodiscard]] std::string description() const override { return "plane"; }
  [[nodiscard]] std::size_t genome_dim() const override { return 8; }
  [[nodiscard]] std::size_t descriptor_dim() const override { return 2; }

  [[nodiscard]] std::unique_ptr<qd::Evaluator> make_evaluator() const override {
    return std::make_unique<Evaluator>();
  }

  [[nodiscard]] MapSettings map_settings() const override {
    MapSettings s;
    s.genome_dim = 8;
    s.descriptor_dim = 2;
    s.make_cells = [](int) {
      return qd::CellSpace(qd::Grid(qd::GridConfig{
          .cells_per_dim = {10, 10}, .lower = {0.0, 0.0}, .upper = {1.0, 1.0}}));
    };
    s.make_emitter = [] {
      return std::make_unique<qd::PolynomialMutationEmitter>(
          qd::PolynomialEmitterConfig{.genome_dim = 8});
    };
    s.map_elites.num_random_init = 50;
    s.map_elites.batch_size = 50;
    s.evaluations = 200;
    s.info.robot = "plane";
    s.config_toml = "[map]\nrobot = \"plane\"\n";
    return s;
  }

  void check_map(const io::MapFile& /*map*/, const std::string& /*where*/) const override {}

  [[nodiscard]] adapt::Repertoire repertoire(const io::MapFile& /*map*/) const override {
    throw ConfigError("plane: no adaptation");
  }

  [[nodiscard]] AdaptationSettings adaptation_settings() const override { return {}; }
};

TEST(MapRunTest, ResumeRefusesARunOfAnotherRobot) {
  const PlaneRobot plane;
  const auto arm = small_arm();
  const fs::path dir = fresh_dir("plane");
  {
    MapRun run = MapRun::create(dir, plane, 1);
    ASSERT_TRUE(run.run(0, thread_pool_evaluate(plane, 1)));
  }
  EXPECT_THAT([&] { (void)MapRun::resume(dir, *arm); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("--resume " + dir.string()
                            + ": a plane map with 8 parameters, expected an arm map")));
  // a checkpoint of the first generation holds no elite yet: still another robot's
  const fs::path early = fresh_dir("plane_early");
  {
    std::atomic<bool> stop{true};
    MapRun run = MapRun::create(early, plane, 1);
    EXPECT_FALSE(run.run(0, thread_pool_evaluate(plane, 1, &stop), {}, &stop));
  }
  EXPECT_TRUE(io::read_map(early).elites.empty());
  EXPECT_THAT([&] { (void)MapRun::resume(early, *arm); },
              ThrowsMessage<ConfigError>(HasSubstr("a run of the plane robot, not of arm")));
  // and the robot's own run resumes from it
  MapRun again = MapRun::resume(early, plane);
  EXPECT_EQ(again.evaluations(), 0U);
  EXPECT_TRUE(again.run(0, thread_pool_evaluate(plane, 1)));
  EXPECT_EQ(again.evaluations(), 200U);
}

TEST(MapRunTest, ARunNeedsABudget) {
  RobotSpec spec;
  spec.name = "arm";  // no map.evaluations configured
  const auto robot = robots::make_robot(spec);
  const fs::path dir = fresh_dir("no_budget");
  MapRun run = MapRun::create(dir, *robot, 1);
  EXPECT_THROW((void)run.run(0, thread_pool_evaluate(*robot, 1)), ConfigError);
  EXPECT_TRUE(run.run(400, thread_pool_evaluate(*robot, 1)));
  EXPECT_EQ(io::read_map(dir).info.num_evaluations, 400U);
}

TEST(MapRunTest, TheSpecOfARunNamesItsRobotAndConfig) {
  const auto robot = small_arm();
  const fs::path dir = fresh_dir("spec");
  run_straight(dir, *robot);
  const RobotSpec spec = robot_spec_of_run(dir);
  EXPECT_EQ(spec.name, "arm");
  EXPECT_EQ(spec.config, dir / "config.toml");
  // the robot it makes is the run's: resuming it to a larger budget continues the run
  RobotSpec more = spec;
  more.evaluations = 1500;
  const auto again = robots::make_robot(more);
  MapRun run = MapRun::resume(dir, *again);
  EXPECT_TRUE(run.run(0, thread_pool_evaluate(*again, 2)));
  EXPECT_EQ(run.evaluations(), 1500U);

  const fs::path old = fresh_dir("spec_old");
  std::ofstream(old / "config.toml") << "[map]\nevaluations = 10\n";
  EXPECT_EQ(robot_spec_of_run(old).name, "hexapod");  // runs before the field were hexapods
  EXPECT_THAT([&] { (void)robot_spec_of_run(fresh_dir("spec_none")); },
              ThrowsMessage<IoError>(HasSubstr("config.toml: cannot open the config file")));
  const fs::path broken = fresh_dir("spec_broken");
  std::ofstream(broken / "config.toml") << "[map]\nrobot = \n";
  EXPECT_THAT([&] { (void)robot_spec_of_run(broken); },
              ThrowsMessage<ConfigError>(HasSubstr((broken / "config.toml").string() + ":2:")));
}

}  // namespace
}  // namespace ite::run
