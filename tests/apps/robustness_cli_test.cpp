// What a fuzzing campaign found (issue 17), end to end: nothing an input names is overwritten,
// a run folder and a session log have one writer, killed runs leave no litter, the thread count
// is bounded, protocol errors name trial and field, and exit codes follow one rule (README).
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "apps/cli_runner.hpp"
#include "ite/core/file_lock.hpp"
#include "ite/core/parallel.hpp"

namespace {

using ite::test::CliRun;
using ite::test::read_file;
using ite::test::run_cli;
using testing::AllOf;
using testing::HasSubstr;
using testing::Not;
namespace fs = std::filesystem;

fs::path fresh(const std::string& name) {
  return ite::test::scratch_dir("robust", name);
}

/// a small arm map (2,000 evaluations, a fraction of a second) in DIR/a
fs::path arm_map(const fs::path& dir) {
  const fs::path map = dir / "a";
  const CliRun r =
      run_cli("map --robot arm --evals 2000 --threads 1 --quiet --out " + map.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return map;
}

/// the PID of a process that has ended
pid_t dead_pid() {
  const pid_t pid = fork();
  if (pid == 0) {
    _exit(0);
  }
  waitpid(pid, nullptr, 0);
  return pid;
}

/// one line of the 2015 archive layout: 6 duty factors, the fitness, 36 parameters
std::string ite2015_line(double duty) {
  std::string line;
  for (int i = 0; i < 6; ++i) {
    line += std::to_string(duty) + " ";
  }
  line += "0.5";
  for (int i = 0; i < 36; ++i) {
    line += " 0.5";
  }
  return line + "\n";
}

// item 1
TEST(RobustnessCliTest, ImportOntoAFolderHoldingAMapIsRefused) {
  const fs::path dir = fresh("import");
  const fs::path map = arm_map(dir);
  const std::string before = read_file(map / "map.toml");
  const fs::path archive = dir / "archive.dat";
  std::ofstream(archive) << ite2015_line(0.0);
  const CliRun r =
      run_cli("map import --format ite2015 " + archive.string() + " --out " + map.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, AllOf(HasSubstr("already holds a map"), HasSubstr(map.string())));
  EXPECT_EQ(read_file(map / "map.toml"), before);
  // a folder with only someone's payloads: they would be deleted
  const fs::path stray = dir / "stray";
  fs::create_directories(stray);
  std::ofstream(stray / "map.7.bin") << "not ours";
  EXPECT_EQ(run_cli("map import --format ite2015 " + archive.string() + " --out " + stray.string())
                .exit_code,
            2);
  EXPECT_EQ(read_file(stray / "map.7.bin"), "not ours");
  // a new folder still works
  const CliRun ok = run_cli("map import --format ite2015 " + archive.string() + " --out "
                            + (dir / "new").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// item 2
TEST(RobustnessCliTest, OutputsOntoTheInputMapsFilesAreRefused) {
  const fs::path dir = fresh("outputs");
  const fs::path map = arm_map(dir);
  const std::string header = read_file(map / "map.toml");
  const std::string payload = read_file(map / "map.2000.bin");
  for (const std::string& args :
       {"adapt --robot arm --quiet --map " + map.string() + " --trace "
            + (map / "map.toml").string(),
        "adapt --robot arm --quiet --map " + map.string() + " --trace " + map.string()
            + "/../a/./map.toml",
        "map export --format csv " + map.string() + " --out " + (map / "map.2000.bin").string(),
        "map export --format ite2015 " + map.string() + " --out " + (map / "stats.csv").string(),
        "eval --reference --quiet --telemetry " + (map / "map.toml").string(),
        "adapt --external --quiet --map " + map.string() + " --log " + (map / "map.toml").string(),
        "model export --out " + (map / "config.toml").string()}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr("choose another file")) << args;
  }
  EXPECT_EQ(read_file(map / "map.toml"), header);
  EXPECT_EQ(read_file(map / "map.2000.bin"), payload);
  // a symbolic link to the map's header is the header
  fs::create_symlink(map / "map.toml", dir / "link.csv");
  EXPECT_EQ(
      run_cli("map export --format csv " + map.string() + " --out " + (dir / "link.csv").string())
          .exit_code,
      2);
  EXPECT_EQ(read_file(map / "map.toml"), header);
  // other files are fine
  EXPECT_EQ(
      run_cli("map export --format csv " + map.string() + " --out " + (dir / "m.csv").string())
          .exit_code,
      0);
}

// item 3
TEST(RobustnessCliTest, ResumeRemovesTheStaleTemporariesOfKilledRunsOnly) {
  const fs::path dir = fresh("stale");
  const fs::path map = arm_map(dir);
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(getpid());
  for (const std::string& name :
       {".map.toml.tmp." + dead, ".map.1000.bin.tmp." + dead, ".stats.csv.tmp." + dead,
        ".stats.csv.tmp." + alive, ".notes.txt.tmp." + dead}) {
    std::ofstream(map / name) << "x";
  }
  const CliRun r = run_cli("map --resume " + map.string() + " --evals 3000 --threads 1 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(map / (".map.toml.tmp." + dead)));
  EXPECT_FALSE(fs::exists(map / (".map.1000.bin.tmp." + dead)));
  EXPECT_FALSE(fs::exists(map / (".stats.csv.tmp." + dead)));
  EXPECT_TRUE(fs::exists(map / (".stats.csv.tmp." + alive)));  // a live process's
  EXPECT_TRUE(fs::exists(map / (".notes.txt.tmp." + dead)));   // not a run's file
}

// item 4
TEST(RobustnessCliTest, ARunFolderAndASessionLogHaveOneWriter) {
  const fs::path dir = fresh("lock");
  const fs::path map = arm_map(dir);
  const std::string header = read_file(map / "map.toml");
  {
    // another process (this test) holds the run folder
    const ite::FileLock held = ite::FileLock::acquire(map / ".ite.lock", "the test's run");
    const CliRun r = run_cli("map --resume " + map.string() + " --evals 3000 --threads 1 --quiet");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, AllOf(HasSubstr("the run folder " + map.string() + " is in use by process "
                                       + std::to_string(getpid()))));
    EXPECT_EQ(read_file(map / "map.toml"), header);
  }
  EXPECT_EQ(run_cli("map --resume " + map.string() + " --evals 3000 --threads 1 --quiet").exit_code,
            0);
  // the session log of an external adaptation
  const fs::path log = dir / "session.json";
  const ite::FileLock held = ite::FileLock::acquire(ite::lock_path_of(log), "the test's session");
  const CliRun r = run_cli("adapt --external --quiet --log " + log.string() + " </dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("the session log " + log.string() + " is in use by process "
                               + std::to_string(getpid())));
}

// item 5
TEST(RobustnessCliTest, ThreadsBeyondASmallMultipleOfTheHardwareAreRefused) {
  const fs::path dir = fresh("threads");
  const std::string too_many = std::to_string(ite::max_num_threads() + 1);
  for (const std::string& args :
       {"map --robot arm --evals 100 --quiet --out " + (dir / "m").string() + " --threads "
            + too_many,
        "eval --reference --quiet --threads " + too_many,
        "experiment arm --out " + (dir / "e").string() + " --threads " + too_many,
        "map --robot arm --evals 100 --quiet --out " + (dir / "m").string() + " --threads -1"}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_THAT(r.err, AllOf(HasSubstr("--threads"), HasSubstr("expected 0 (all")));
  }
  EXPECT_FALSE(fs::exists(dir / "m" / "map.toml"));
  const std::string most = std::to_string(ite::max_num_threads());
  EXPECT_EQ(run_cli("map --robot arm --evals 100 --quiet --out " + (dir / "m").string()
                    + " --threads " + most)
                .exit_code,
            0);
}

// item 17: a run stopped before its first checkpoint
TEST(RobustnessCliTest, ARunStoppedBeforeItsFirstCheckpointSaysToStartAgain) {
  const fs::path dir = fresh("first");
  fs::create_directories(dir / "run");
  std::ofstream(dir / "run" / "config.toml") << "[map]\nrobot = \"arm\"\n";
  const CliRun r = run_cli("map --resume " + (dir / "run").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err,
              AllOf(HasSubstr("stopped before its first checkpoint"), HasSubstr("start it again")));
}

/// `ite adapt --external` on the shipped map with its log at `log`, answered `reply` at trial 1
std::pair<int, std::string> answer_trial_one(const fs::path& log, const std::string& reply) {
  ite::test::PipedCli session("adapt --external --quiet --log " + log.string());
  const nlohmann::json proposal = session.read();
  EXPECT_EQ(proposal["trial"], 1);
  session.write(reply);
  return session.finish();
}

// items 8-11
TEST(RobustnessCliTest, ProtocolErrorsNameTheTrialAndTheFieldAndTellTheTruthAboutTheLog) {
  const fs::path dir = fresh("protocol");
  const fs::path log = dir / "s.json";

  struct Case {
    std::string reply;
    std::string expected;
  };

  for (const Case& c : std::vector<Case>{
           // 8: a retry records nothing, so a retry that measures is refused
           {R"({"trial": 1, "retry": true, "performance": 0.5})",
            "'retry': true with 'performance' 0.5: a retry records nothing"},
           // 9: no raw nlohmann exception
           {R"({"trial": 1, "retry": true, "performance": null})",
            "'retry': true with 'performance' null"},
           {R"({"trial": 1, "retry": "yes"})", "'retry' is \"yes\", expected true or false"},
           {R"({"trial": 1, "performance": "fast"})",
            "expected a finite number in 'performance' (or \"retry\": true), got \"fast\""},
           {R"({"trial": 1, "performance": null})", "'performance' (or \"retry\": true), got null"},
           {R"({"trial": 1})", "'performance' (or \"retry\": true), got none"},
           {R"({"trial": 1.5, "performance": 1})", "'trial' is 1.5, expected the integer 1"},
           {R"([1, 2])", "not a JSON object"},
           // 11: the number as sent
           {R"({"trial": 9223372036854775808, "performance": 1})",
            "answers trial 9223372036854775808, expected trial 1"},
           {R"({"trial": -3, "performance": 1})", "answers trial -3, expected trial 1"}}) {
    const auto [code, err] = answer_trial_one(log, c.reply);
    EXPECT_EQ(code, 1) << c.reply;
    EXPECT_THAT(err,
                AllOf(HasSubstr("robot reply to trial 1"), HasSubstr(c.expected),
                      Not(HasSubstr("json.exception")), Not(HasSubstr("-9223372036854775808"))))
        << c.reply;
    // 10: nothing was saved at trial 1, and the error says so
    EXPECT_THAT(err, AllOf(HasSubstr("nothing was saved: start the session again"),
                           Not(HasSubstr("--resume"))));
    EXPECT_FALSE(fs::exists(log));
  }
  // after an answered trial the log exists, and the error says where
  ite::test::PipedCli session("adapt --external --quiet --log " + log.string());
  (void)session.read();
  session.write(R"({"trial": 1, "performance": 0.0})");
  const nlohmann::json second = session.read();
  ASSERT_EQ(second["trial"], 2);
  session.write(R"({"trial": 2, "retry": true, "performance": 0.1})");
  const auto [code, err] = session.finish();
  EXPECT_EQ(code, 1);
  EXPECT_THAT(err, HasSubstr("the session is saved in " + log.string()
                             + ": continue with "
                               "--resume "
                             + log.string()));
  EXPECT_TRUE(fs::exists(log));
}

// items 12 and 15: numbers on the command line
TEST(RobustnessCliTest, CommandLineNumbersOutsideTheirRangeAreRefusedWithIt) {
  const fs::path dir = fresh("flags");

  struct Case {
    std::string args;
    std::string expected;
  };

  for (const Case& c : std::vector<Case>{
           {"adapt --robot arm --seed -1",
            "--seed: '-1': expected an integer in 0..18446744073709551615"},
           {"adapt --robot arm --seed 18446744073709551616",
            "expected an integer in 0..18446744073709551615"},
           {"adapt --robot arm --trials 0", "--trials: '0': expected an integer in 1..100000"},
           {"adapt --robot arm --trials ''", "--trials: '': expected an integer in 1..100000"},
           {"adapt --robot arm --target ''", "--target: '': expected a value"},
           {"eval --reference --dt 0", "--dt: '0': expected a step in s in (0, 1]"},
           {"eval --reference --slope ''", "--slope: '': expected degrees in [-20, 20]"},
           {"eval --reference --slope 0x10", "--slope: '0x10': expected degrees in [-20, 20]"},
           {"eval --reference --slope inf", "--slope: 'inf'"},
           {"map --robot arm --evals -5 --out " + (dir / "m").string(), "--evals: '-5'"},
           {"map --robot arm --evals 10 --seed 0x10 --out " + (dir / "m").string(),
            "--seed: '0x10'"},
           // 12: the Gaussian-process methods' memory grows as n^2
           {"adapt --robot arm --method bo --trials 100000", "expected 1..2000 trials"},
           {"adapt --method bo-params --trials 100000", "expected 1..2000 trials"}}) {
    const CliRun r = run_cli(c.args + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.expected)) << c.args;
    EXPECT_THAT(r.err, Not(HasSubstr("bad_alloc"))) << c.args;
  }
  EXPECT_FALSE(fs::exists(dir / "m"));
  // the valid extremes still run
  EXPECT_EQ(run_cli("adapt --robot arm --quiet --seed 18446744073709551615 --trials 3").exit_code,
            0);
  EXPECT_EQ(run_cli("adapt --robot arm --quiet --trials 2000").exit_code, 0);
}

// item 16: one number grammar and one comment rule for every text input
TEST(RobustnessCliTest, TextInputsShareOneNumberGrammarAndOneCommentRule) {
  const fs::path dir = fresh("grammar");
  const std::string half =
      "0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 "
      "0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5";
  const auto params_file = [&](const std::string& name, const std::string& last) {
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << half << " " << last << "\n";
    return p;
  };
  // a denormal is a number; an inline comment is a comment (as in the arm's files)
  const CliRun ok = run_cli("eval --quiet --json --params-file "
                            + params_file("ok.txt", "4.9e-324 # the smallest denormal").string());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  // hex floats and tokens cut by a NUL byte are not
  const CliRun hex =
      run_cli("eval --quiet --params-file " + params_file("hex.txt", "0x1p-1").string());
  EXPECT_EQ(hex.exit_code, 2);
  EXPECT_THAT(hex.err, AllOf(HasSubstr("hex.txt:1"), HasSubstr("('0x1p-1') is not a number")));
  const CliRun nul = run_cli("eval --quiet --params-file "
                             + params_file("nul.txt", std::string("0.5\0junk", 8)).string());
  EXPECT_EQ(nul.exit_code, 2);
  EXPECT_THAT(nul.err, HasSubstr("0.5\\x00jun"));
  // the 2015 import: the same grammar, comments, and descriptors inside the cells' box
  const fs::path archive = dir / "archive.dat";
  std::ofstream(archive) << "# a comment line\n" << ite2015_line(0.25).substr(0, 200);
  std::string line = ite2015_line(0.0);
  line.insert(line.size() - 1, " # an inline comment");
  std::ofstream(archive) << line;
  EXPECT_EQ(
      run_cli("map import --format ite2015 " + archive.string() + " --out " + (dir / "i").string())
          .exit_code,
      0);
  std::string outside_line = ite2015_line(0.0);
  outside_line.replace(0, outside_line.find(' '), "1.5");
  std::ofstream(archive) << outside_line;
  const CliRun outside =
      run_cli("map import --format ite2015 " + archive.string() + " --out " + (dir / "j").string());
  EXPECT_EQ(outside.exit_code, 2);
  EXPECT_THAT(outside.err,
              HasSubstr("archive.dat:1: descriptor value d0 = 1.5, expected a number in [0, 1]"));
  std::string hex_line = ite2015_line(0.0);
  hex_line.replace(0, hex_line.find(' '), "0x0p+0");
  std::ofstream(archive) << hex_line;
  EXPECT_EQ(
      run_cli("map import --format ite2015 " + archive.string() + " --out " + (dir / "k").string())
          .exit_code,
      2);
}

// item 13: one exit-code rule (README, "Errors and exit codes")
TEST(RobustnessCliTest, ExitCodesFollowOneRule) {
  const fs::path dir = fresh("codes");
  const fs::path map = arm_map(dir);
  // 2: the command is wrong (a flag, a configuration, a parameter file)
  EXPECT_EQ(run_cli("map info").exit_code, 2);
  EXPECT_EQ(run_cli("adapt --robot arm --no-such-flag").exit_code, 2);
  std::ofstream(dir / "bad.toml") << "[map]\nrobt = \"hexapod\"\n";
  EXPECT_EQ(
      run_cli("map --config " + (dir / "bad.toml").string() + " --out " + (dir / "x").string())
          .exit_code,
      2);
  EXPECT_EQ(run_cli("eval --quiet --params '2 0.5'").exit_code, 2);
  // 1: a data file is missing or damaged, a folder is locked, the driver broke the protocol
  EXPECT_EQ(run_cli("map info " + (dir / "none").string()).exit_code, 1);
  std::string header = read_file(map / "map.toml");
  const std::size_t digit = header.find("crc32 = '") + 9;
  header[digit] = header[digit] == '0' ? '1' : '0';
  std::ofstream(map / "map.toml") << header;
  const CliRun damaged = run_cli("map info " + map.string());
  EXPECT_EQ(damaged.exit_code, 1);
  EXPECT_THAT(damaged.err, HasSubstr("checksum mismatch"));
}

// item 17
TEST(RobustnessCliTest, SmallErrorsSayWhatIsExpected) {
  const fs::path dir = fresh("small");
  std::ofstream(dir / "arm.toml") << "[map]\nrobot = \"arm\"\n";
  const CliRun robot = run_cli("map --robot hexapod --config " + (dir / "arm.toml").string()
                               + " --evals 10 --quiet --out " + (dir / "r").string());
  EXPECT_EQ(robot.exit_code, 2);
  EXPECT_THAT(robot.err, AllOf(HasSubstr("[map] robot = 'arm'"), HasSubstr("--robot arm"),
                               Not(HasSubstr("expected 'hexapod' or 'arm'"))));
  std::ofstream(dir / "cvt.toml") << "[map]\ncells = \"cvt\"\ncvt_samples = 1000000000000\n";
  const CliRun cvt = run_cli("map --config " + (dir / "cvt.toml").string()
                             + " --evals 10 --quiet --out " + (dir / "c").string());
  EXPECT_EQ(cvt.exit_code, 2);
  EXPECT_THAT(cvt.err, HasSubstr("map.cvt_samples = 1000000000000, expected an integer in "
                                 "0..2147483647"));
  // a long value is cut in the error line
  const CliRun big = run_cli("adapt --quiet --method " + std::string(100000, 'x'));
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_LT(big.err.size(), 3000u);
  EXPECT_THAT(big.err, HasSubstr("bytes)"));
}

// item 14: an error about a file names it
TEST(RobustnessCliTest, ErrorsAboutAFileNameIt) {
  const fs::path dir = fresh("names");
  const fs::path map = arm_map(dir);
  std::string header = read_file(map / "map.toml");
  const std::size_t lower = header.find("lower = [");
  header.replace(lower, header.find(']', lower) - lower + 1, "lower = [ 0.0 ]");
  std::ofstream(map / "map.toml") << header;
  for (const std::string& args :
       {"map info " + map.string(), "adapt --robot arm --quiet --map " + map.string()}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_THAT(r.err, AllOf(HasSubstr((map / "map.toml").string()), HasSubstr("cells_per_dim")))
        << args;
  }
  std::ofstream(dir / "dt.toml") << "[evaluation]\ndt_s = 0.007\n";
  const CliRun dt = run_cli("map --config " + (dir / "dt.toml").string()
                            + " --evals 10 --quiet --out " + (dir / "d").string());
  EXPECT_EQ(dt.exit_code, 2);
  EXPECT_THAT(dt.err, AllOf(HasSubstr("dt.toml"), HasSubstr("dt_s = 0.007")));
}

}  // namespace
