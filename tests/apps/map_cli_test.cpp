// End-to-end tests of `ite map`: determinism across thread counts and MPI ranks, resume after
// SIGKILL equal to the uninterrupted run, SIGINT checkpoints, the map tools, bad inputs.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "ite/io/map_io.hpp"

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

using ite::test::CliRun;
using ite::test::run_cli;

fs::path fresh(const std::string& name) {
  // the pid keeps two suites running at once on one machine apart
  const auto dir =
      fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

/// a small, fast MAP-Elites run: 1 s trials, batches of 50
fs::path small_config() {
  const auto path = fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_small.toml");
  std::ofstream(path) << "[map]\nevaluations = 300\nseed = 11\ncheckpoint_every = 1\n"
                         "[map_elites]\nnum_random_init = 50\nbatch_size = 50\n"
                         "[evaluation]\nduration_s = 1.0\n";
  return path;
}

/// the path `fresh(name)` gives, without removing it
fs::path fresh_path(const std::string& name) {
  return fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_" + name);
}

std::vector<ite::qd::Elite> elites(const fs::path& dir) { return ite::io::read_map(dir).elites; }

TEST(MapCliTest, TheMapDoesNotDependOnTheThreadCount) {
  const auto a = fresh("threads1");
  const auto b = fresh("threads2");
  const CliRun r1 = run_cli("map --config " + small_config().string() + " --out " + a.string() +
                            " --threads 1 --quiet");
  const CliRun r2 = run_cli("map --config " + small_config().string() + " --out " + b.string() +
                            " --threads 2 --quiet");
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto ea = elites(a);
  EXPECT_GT(ea.size(), 50u);
  EXPECT_EQ(ea, elites(b));
  const auto info = ite::io::read_map(a).info;
  EXPECT_EQ(info.num_evaluations, 300u);
  EXPECT_EQ(info.seed, 11u);
  // one stats row per generation: 50 + 5 x 50, each ending with the wall and CPU time so far
  std::ifstream stats(a / "stats.csv");
  std::string line;
  std::getline(stats, line);
  EXPECT_THAT(line, testing::EndsWith(",elapsed_s,cpu_s"));
  int rows = 0;
  double last_cpu = 0.0;
  while (std::getline(stats, line)) {
    ++rows;
    const double cpu = std::stod(line.substr(line.rfind(',') + 1));
    EXPECT_GE(cpu, last_cpu) << line;
    last_cpu = cpu;
  }
  EXPECT_EQ(rows, 6);
  EXPECT_GT(last_cpu, 0.0) << "the run's evaluations took CPU time";
  EXPECT_TRUE(fs::exists(a / "config.toml"));
}

/// the small run with CMA-ME emitters (5 CMA-ES of lambda 10 share each batch of 50)
fs::path cma_me_config() {
  const auto path = fs::temp_directory_path() /
                    ("ite_map_test_" + std::to_string(getpid()) + "_cma_me.toml");
  std::ofstream(path) << "[map]\nevaluations = 300\nseed = 11\ncheckpoint_every = 1\n"
                         "[map_elites]\nnum_random_init = 50\nbatch_size = 50\n"
                         "[evaluation]\nduration_s = 1.0\n"
                         "[emitter]\ntype = \"cma_me\"\nsigma0 = 0.2\nlambda = 10\n";
  return path;
}

/// runs `config` straight, and again killed with SIGKILL after its first checkpoints and
/// resumed: both maps must be the same
void expect_resume_after_sigkill_equals_the_uninterrupted_run(const fs::path& config,
                                                             const std::string& name) {
  const auto straight = fresh(name + "_straight");
  ASSERT_EQ(run_cli("map --config " + config.string() + " --out " + straight.string() +
                    " --quiet")
                .exit_code,
            0);
  const auto killed = fresh(name + "_killed");
  const std::string cmd = std::string(ITE_CLI_PATH) + " map --config " + config.string() +
                          " --out " + killed.string() + " --quiet";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // wait for a checkpoint past the first generation, then kill -9 mid-run (a deadline of
  // 2 min, not a count of polls: on a loaded machine the first checkpoint can take over 12 s)
  bool checkpointed = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
  while (!checkpointed && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      checkpointed = ite::io::read_map(killed).info.num_evaluations >= 100;
    } catch (const std::exception&) {
    }
  }
  ASSERT_TRUE(checkpointed);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run was killed before it finished";
  EXPECT_LT(ite::io::read_map(killed).info.num_evaluations, 300u);
  const CliRun resumed = run_cli("map --resume " + killed.string() + " --quiet");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(elites(killed), elites(straight));
  EXPECT_EQ(ite::io::read_map(killed).info.num_evaluations, 300u);
  EXPECT_EQ(ite::io::read_map(killed).emitter_state, ite::io::read_map(straight).emitter_state);
}

TEST(MapCliTest, ResumeAfterSigkillEqualsTheUninterruptedRun) {
  expect_resume_after_sigkill_equals_the_uninterrupted_run(small_config(), "sampled");
  // the paper's emitter is stateless: its checkpoints hold no emitter state
  EXPECT_FALSE(ite::io::read_map(fresh_path("sampled_straight")).emitter_state.has_value());
}

TEST(MapCliTest, ACmaMeRunResumedAfterSigkillEqualsTheUninterruptedRun) {
  expect_resume_after_sigkill_equals_the_uninterrupted_run(cma_me_config(), "cma_me");
  const auto map = ite::io::read_map(fresh_path("cma_me_straight"));
  ASSERT_TRUE(map.emitter_state.has_value());
  EXPECT_THAT(*map.emitter_state, testing::StartsWith("multi 1 5 "));
  EXPECT_EQ(map.info.emitter, "cma_me(sigma0=0.2, lambda=10) x 5");
  const CliRun info = run_cli("map info " + fresh_path("cma_me_straight").string() + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["emitter"], "cma_me(sigma0=0.2, lambda=10) x 5");
}

TEST(MapCliTest, AMultiEmitterBanditRunRecordsItsEmitterSetAndResumes) {
  const auto cfg = fs::temp_directory_path() /
                   ("ite_map_test_" + std::to_string(getpid()) + "_multi.toml");
  std::ofstream(cfg) << "[map]\nseed = 5\ncheckpoint_every = 1\n"
                        "[map_elites]\nnum_random_init = 50\nbatch_size = 40\n"
                        "[evaluation]\nduration_s = 1.0\n"
                        "[emitter]\ntype = \"multi\"\nallocation = \"bandit\"\n"
                        "[[emitter.children]]\ntype = \"iso_line\"\nselector = \"curiosity\"\n"
                        "[[emitter.children]]\ntype = \"cma_me\"\nsigma0 = 0.15\n";
  const auto dir = fresh("multi");
  ASSERT_EQ(run_cli("map --config " + cfg.string() + " --out " + dir.string() +
                    " --quiet --evals 130")
                .exit_code,
            0);
  ASSERT_EQ(run_cli("map --resume " + dir.string() + " --quiet --evals 250").exit_code, 0);
  const auto straight = fresh("multi_straight");
  ASSERT_EQ(run_cli("map --config " + cfg.string() + " --out " + straight.string() +
                    " --quiet --evals 250")
                .exit_code,
            0);
  EXPECT_EQ(elites(dir), elites(straight));
  const auto map = ite::io::read_map(dir);
  EXPECT_EQ(map.emitter_state, ite::io::read_map(straight).emitter_state);
  EXPECT_EQ(map.info.emitter,
            "multi(bandit num_active=1 exploration=1: iso_line(iso_stddev=0.01, line_stddev=0.2, "
            "selector=curiosity, tournament_size=2), cma_me(sigma0=0.15, lambda=14))");
}

TEST(MapCliTest, EmitterConfigErrorsNameTheFileKeyAndExpectation) {
  const auto dir = fresh("bad_emitter");
  const auto cfg = fs::temp_directory_path() /
                   ("ite_map_test_" + std::to_string(getpid()) + "_bad_emitter.toml");
  const auto run_with = [&](const std::string& text) {
    std::ofstream(cfg) << text;
    return run_cli("map --config " + cfg.string() + " --out " + dir.string() + " --evals 10");
  };
  CliRun r = run_with("[emitter]\ntype = \"cma_es\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.type = cma_es, expected 'sampled', 'polynomial', "
                               "'iso_line', 'cma_me' or 'multi'"));
  r = run_with("[emitter]\ntype = \"multi\"\n[[emitter.children]]\ntype = \"cma_me\"\n"
               "sigma = 0.2\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(cfg.string() + ":5: unknown key 'emitter.children[0].sigma'"));
  r = run_with("[emitter]\ntype = \"multi\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.children = [], expected at least one child"));
  r = run_with("[emitter]\ntype = \"cma_me\"\nselector = \"curiosity\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.selector = 'curiosity', expected 'uniform' with type "
                               "'cma_me'"));
  r = run_with("[emitter]\ntype = \"cma_me\"\nranker = \"fitness\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.ranker = 'fitness', expected 'improvement', "
                               "'objective' or 'threshold'"));
  r = run_with("[emitter]\ntype = \"cma_me\"\nranker = \"threshold\"\nlearning_rate = 2\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cma_me.learning_rate = 2, expected a number in [0, 1]"));
  r = run_with("[emitter]\ntype = \"multi\"\n[[emitter.children]]\ntype = \"cma_me\"\n"
               "start = 3\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.children[0].start"));
  r = run_with("[emitter]\nallocation = \"greedy\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("emitter.allocation = 'greedy', expected 'fixed' or 'bandit'"));
  r = run_with("[emitter]\ntype = \"multi\"\nshares = [1.0]\n[[emitter.children]]\n"
               "type = \"iso_line\"\n[[emitter.children]]\ntype = \"cma_me\"\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("shares has 1 entries, expected one per child emitter (2)"));
  // the shipped config lists every key with its default and loads as is
  const CliRun shipped = run_cli("map --config " + std::string(ITE_SOURCE_DIR) +
                                 "/configs/map_hexapod.toml --out " + dir.string() +
                                 " --evals 5 --quiet");
  EXPECT_EQ(shipped.exit_code, 0) << shipped.err;
}

TEST(MapCliTest, SigintWritesACheckpointThatResumesToTheSameMap) {
  const auto straight = fresh("straight_int");
  ASSERT_EQ(run_cli("map --config " + small_config().string() + " --out " + straight.string() +
                    " --quiet --checkpoint-every 100")
                .exit_code,
            0);
  const auto dir = fresh("interrupted");
  const std::string cmd = std::string(ITE_CLI_PATH) + " map --config " +
                          small_config().string() + " --out " + dir.string() +
                          " --quiet --checkpoint-every 100";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // the run installs its signal handlers before it writes DIR/config.toml: wait for that file
  // (a fixed delay raced with a slow start on a loaded machine: SIGINT then killed the process)
  int status = 0;
  bool exited = false;
  for (int i = 0; i < 6000 && !std::filesystem::exists(dir / "config.toml"); ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(exited || std::filesystem::exists(dir / "config.toml")) << "the run did not start";
  if (!exited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the first batches
    kill(pid, SIGINT);
    waitpid(pid, &status, 0);
  }
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 0) {
    GTEST_SUCCEED() << "the run finished before the signal";
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 130);
    const auto info = ite::io::read_map(dir).info;
    EXPECT_LT(info.num_evaluations, 300u);
    ASSERT_EQ(run_cli("map --resume " + dir.string() + " --quiet").exit_code, 0);
  }
  EXPECT_EQ(elites(dir), elites(straight));
}

TEST(MapCliTest, MpiRanksGiveTheSameMapAsThreads) {
  if (system("command -v mpirun > /dev/null 2>&1") != 0) {
    GTEST_FAIL() << "mpirun is not installed (scripts/install_deps.sh installs openmpi-bin)";
  }
  const auto threaded = fresh("mpi_threads");
  ASSERT_EQ(run_cli("map --config " + small_config().string() + " --out " + threaded.string() +
                    " --quiet")
                .exit_code,
            0);
  const auto mpi = fresh("mpi_ranks");
  const CliRun r = run_cli(
      "map --config " + small_config().string() + " --out " + mpi.string() +
          " --quiet --threads 1",
      // OpenMPI's own allocations (MCA plugins, hwloc) outlive MPI_Finalize: LeakSanitizer
      // (dev preset) would report them as leaks of the ranks; ite's code paths are the same as
      // in the leak-checked threaded runs
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader "
      "ASAN_OPTIONS=detect_leaks=0 mpirun --oversubscribe -np 3 ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(elites(mpi), elites(threaded));
}

TEST(MapCliTest, InfoImportExportRoundTrip) {
  const auto dir = fresh("tools");
  ASSERT_EQ(run_cli("map --config " + small_config().string() + " --out " + dir.string() +
                    " --quiet --evals 100")
                .exit_code,
            0);
  const CliRun info = run_cli("map info " + dir.string() + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  const auto map = ite::io::read_map(dir);
  EXPECT_EQ(j["entries"], map.elites.size());
  EXPECT_EQ(j["cells"], 15625);
  EXPECT_EQ(j["evaluations"], 100);
  EXPECT_EQ(j["descriptor"], "duty");
  EXPECT_NEAR(j["coverage"].get<double>(), static_cast<double>(map.elites.size()) / 15625.0,
              1e-12);
  double best = -1e9;
  for (const auto& e : map.elites) {
    best = std::max(best, e.fitness);
  }
  EXPECT_EQ(j["best"].get<double>(), best);

  const auto text = fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_2015.dat");
  ASSERT_EQ(run_cli("map export --format ite2015 " + dir.string() + " --out " + text.string())
                .exit_code,
            0);
  const auto imported = fresh("imported");
  const CliRun imp =
      run_cli("map import --format ite2015 " + text.string() + " --out " + imported.string());
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  const auto back = ite::io::read_map(imported);
  ASSERT_EQ(back.elites.size(), map.elites.size());
  for (std::size_t i = 0; i < back.elites.size(); ++i) {
    EXPECT_EQ(back.elites[i].genome, map.elites[i].genome);
    EXPECT_EQ(back.elites[i].fitness, map.elites[i].fitness);
  }
  const CliRun csv = run_cli("map export --format csv " + dir.string());
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'),
            static_cast<long>(map.elites.size()) + 1);
}

TEST(MapCliTest, AlternativeDescriptorsBuildTheirOwnMaps) {
  const auto dir = fresh("energy");
  const CliRun r = run_cli("map --config " + small_config().string() + " --out " + dir.string() +
                           " --quiet --evals 100 --descriptor energy_relative");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto map = ite::io::read_map(dir);
  EXPECT_EQ(map.info.descriptor, "energy_relative");
  ASSERT_FALSE(map.elites.empty());
  bool some_differ_from_duty = false;
  for (const auto& e : map.elites) {
    ASSERT_EQ(e.descriptor.size(), 6u);
    for (double d : e.descriptor) {
      EXPECT_GE(d, 0.0);
      EXPECT_LE(d, 1.0);
    }
    // energy relative to the busiest leg: one leg is at 1
    some_differ_from_duty = some_differ_from_duty || *std::max_element(e.descriptor.begin(),
                                                                       e.descriptor.end()) == 1.0;
  }
  EXPECT_TRUE(some_differ_from_duty);
}

TEST(MapCliTest, ACvtMapSavesItsCentroidsAndResumes) {
  const auto cfg = fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_cvt.toml");
  std::ofstream(cfg) << "[map]\nseed = 2\ncells = \"cvt\"\ncvt_cells = 300\ncvt_samples = 3000\n"
                        "checkpoint_every = 1\n[map_elites]\nnum_random_init = 50\n"
                        "batch_size = 50\n[evaluation]\nduration_s = 1.0\n";
  const auto dir = fresh("cvt");
  ASSERT_EQ(run_cli("map --config " + cfg.string() + " --out " + dir.string() +
                    " --quiet --evals 100")
                .exit_code,
            0);
  const auto half = ite::io::read_map(dir);
  ASSERT_TRUE(std::holds_alternative<ite::qd::Cvt>(half.cells));
  EXPECT_EQ(std::get<ite::qd::Cvt>(half.cells).num_cells(), 300);
  ASSERT_EQ(run_cli("map --resume " + dir.string() + " --quiet --evals 200").exit_code, 0);
  const auto straight = fresh("cvt_straight");
  ASSERT_EQ(run_cli("map --config " + cfg.string() + " --out " + straight.string() +
                    " --quiet --evals 200")
                .exit_code,
            0);
  EXPECT_EQ(elites(dir), elites(straight));
}

TEST(MapCliTest, BadInputsGiveClearErrors) {
  const auto dir = fresh("bad");
  const CliRun no_budget = run_cli("map --out " + dir.string());
  EXPECT_EQ(no_budget.exit_code, 2);
  EXPECT_THAT(no_budget.err, HasSubstr("--evals"));
  const auto bad_cfg = fs::temp_directory_path() / ("ite_map_test_" + std::to_string(getpid()) + "_bad.toml");
  std::ofstream(bad_cfg) << "[map_elites]\nbatch_size = 50\nbatchsize = 3\n";
  const CliRun unknown = run_cli("map --config " + bad_cfg.string() + " --out " + dir.string() +
                                 " --evals 10");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr(bad_cfg.string() + ":3: unknown key 'map_elites.batchsize'"));
  std::ofstream(bad_cfg) << "[archive]\nepsilon = -1.0\n";
  const CliRun negative = run_cli("map --config " + bad_cfg.string() + " --out " + dir.string() +
                                  " --evals 10");
  EXPECT_EQ(negative.exit_code, 2);
  EXPECT_THAT(negative.err, HasSubstr("epsilon"));
  const CliRun descriptor = run_cli("map --descriptor bogus --out " + dir.string() + " --evals 10");
  EXPECT_EQ(descriptor.exit_code, 2);
  EXPECT_THAT(descriptor.err, HasSubstr("descriptor = bogus"));
  const CliRun missing = run_cli("map info /nonexistent/map");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.err, HasSubstr("/nonexistent/map"));
  const CliRun resume_seed = run_cli("map --resume " + dir.string() + " --seed 3");
  EXPECT_EQ(resume_seed.exit_code, 2);
  EXPECT_THAT(resume_seed.err, HasSubstr("only --evals and --threads"));
}

}  // namespace
