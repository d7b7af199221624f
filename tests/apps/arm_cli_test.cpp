// End-to-end tests of `--robot arm` (ite map, eval, adapt, map info) and `ite experiment arm`.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "apps/cli_runner.hpp"

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

using ite::test::CliRun;
using ite::test::run_cli;

fs::path temp_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("ite_arm_cli_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string params_text(const nlohmann::json& params) {
  std::ostringstream s;
  s.precision(17);
  for (const auto& p : params) {
    s << p.get<double>() << ' ';
  }
  return s.str();
}

TEST(ArmCliTest, EvalReportsTheHandComputedPose) {
  // joint 0 at +90 degrees (gene 1), the rest straight: the tip at (-0.62, 0)
  const CliRun r = run_cli("eval --robot arm --json --params '1 0.5 0.5 0.5 0.5 0.5 0.5 0.5'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["end_effector"][0].get<double>(), -0.62, 1e-12);
  EXPECT_NEAR(j["end_effector"][1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(j["performance"].get<double>(), -std::pow(M_PI / 2, 2) * 7 / 64, 1e-12);
  // stuck joint 0 at 45 degrees ignores the command
  const CliRun s = run_cli(
      "eval --robot arm --json --damage stuck:0 "
      "--params '1 0.5 0.5 0.5 0.5 0.5 0.5 0.5'");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NEAR(nlohmann::json::parse(s.out)["end_effector"][0].get<double>(), -0.62 / std::sqrt(2.0),
              1e-12);
}

TEST(ArmCliTest, BadInputNamesTheFlagValueAndExpectation) {
  CliRun r = run_cli("eval --robot arm --params '0.5 0.5' --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--params: found 2 numbers, expected 8 joint commands"));
  r = run_cli("eval --robot arm --damage stuck:9 --params '0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--damage 'stuck:9': joint '9' is not in 0..7"));
  r = run_cli("adapt --robot arm --damage wobbly:3 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown damage 'wobbly'"));
  r = run_cli("adapt --robot arm --target 0,-0.6 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--target 0,-0.6: out of reach"));
  r = run_cli("adapt --robot arm --target 1,1 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("1.414 m from the base"));
  r = run_cli("adapt --robot arm --target 0.3 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--target '0.3': expected two numbers X,Y"));
  // a hexapod map is not an arm map
  r = run_cli("adapt --robot arm --map " + std::string(ITE_SOURCE_DIR)
              + "/data/maps/hexapod_duty --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("a hexapod map with 36 parameters, expected an arm map"));
  r = run_cli("map info --robot hexapod " + std::string(ITE_SOURCE_DIR) + "/data/maps/arm");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("is a map of the arm robot"));
  r = run_cli("adapt --robot arm --slope 5 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--slope, --external, --resume and --noise are the hexapod's"));
  r = run_cli("adapt --robot crane --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--robot 'crane': expected hexapod, arm or mjcf:FILE.xml"));
  r = run_cli("adapt --robot arm --damage-set all --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--damage-set 'all': expected 'paper'"));
}

TEST(ArmCliTest, MapConfigErrorsNameTheFileKeyAndValue) {
  const fs::path dir = temp_dir("config");
  fs::create_directories(dir);
  {
    std::ofstream(dir / "typo.toml") << "[map]\nevaluations = 1000\n[emitter]\netta = 10.0\n";
    std::ofstream(dir / "bad.toml") << "[emitter]\nmutation_rate = 1.5\n";
    std::ofstream(dir / "hexapod.toml") << "[map]\nrobot = \"hexapod\"\n";
  }
  CliRun r = run_cli("map --robot arm --quiet --config " + (dir / "typo.toml").string() + " --out "
                     + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("typo.toml:4: unknown key 'emitter.etta'"));
  r = run_cli("map --robot arm --quiet --evals 100 --config " + (dir / "bad.toml").string()
              + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("mutation_rate = 1.5"));
  r = run_cli("map --robot arm --quiet --evals 100 --config " + (dir / "hexapod.toml").string()
              + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("map.robot = 'hexapod', expected 'arm'"));
  EXPECT_FALSE(fs::exists(dir / "out" / "map.toml"));
  fs::remove_all(dir);
}

TEST(ArmCliTest, MapBuildsResumesAndReportsItsRobot) {
  const fs::path dir = temp_dir("map");
  CliRun r =
      run_cli("map --robot arm --evals 20000 --seed 4 --quiet --threads 2 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("map info --json --robot arm " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["robot"], "arm");
  EXPECT_EQ(info["cells"], 10000);
  EXPECT_EQ(info["evaluations"], 20000);
  EXPECT_GT(info["coverage"].get<double>(), 0.5);
  EXPECT_LE(info["coverage"].get<double>(), 0.785);  // the disk is pi/4 of the square
  // resuming to 40,000 gives the same map as one run of 40,000
  r = run_cli("map --resume " + dir.string() + " --evals 40000 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path straight = temp_dir("map_straight");
  r = run_cli("map --robot arm --evals 40000 --seed 4 --quiet --out " + straight.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto export_csv = [](const fs::path& d) {
    return run_cli("map export --format csv " + d.string()).out;
  };
  EXPECT_EQ(export_csv(dir), export_csv(straight));
  EXPECT_FALSE(export_csv(dir).empty());
  // stats.csv: one row per generation (100 of 400)
  std::ifstream stats(dir / "stats.csv");
  int lines = 0;
  for (std::string line; std::getline(stats, line);) {
    ++lines;
  }
  EXPECT_EQ(lines, 1 + 100);
  fs::remove_all(dir);
  fs::remove_all(straight);
}

TEST(ArmCliTest, AdaptReachesTheTargetAndReportsTheDocumentedFields) {
  const fs::path trace = temp_dir("trace.csv");
  const CliRun r = run_cli(
      "adapt --robot arm --damage offset:3 --target -0.2,0.4 --quiet --json "
      "--trace "
      + trace.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"trials", "stopped", "best_performance", "distance", "best_params"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["stopped"].get<bool>());
  EXPECT_LE(j["trials"].get<int>(), 30);
  EXPECT_LE(j["distance"].get<double>(), 0.05);
  EXPECT_EQ(j["distance"].get<double>(), -j["best_performance"].get<double>());
  // the best controller, evaluated independently on the damaged arm, is that close
  const CliRun e = run_cli("eval --robot arm --json --damage offset:3 --params '"
                           + params_text(j["best_params"]) + "'");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto tip = nlohmann::json::parse(e.out)["end_effector"];
  EXPECT_NEAR(std::hypot(tip[0].get<double>() + 0.2, tip[1].get<double>() - 0.4),
              j["distance"].get<double>(), 1e-9);
  // one trace row per trial
  const std::string csv = read_file(trace);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + j["trials"].get<int>());
  fs::remove(trace);
}

TEST(ArmCliTest, ExperimentIsResumableAndIndependentOfTheThreadCount) {
  const fs::path one = temp_dir("exp1");
  const fs::path two = temp_dir("exp2");
  CliRun r = run_cli(
      "experiment arm --replicates 2 --trials 10 --threads 1 --quiet --json "
      "--no-figures --out "
      + one.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["conditions"], 14);
  EXPECT_EQ(j["replicates"], 2);
  for (const char* key :
       {"ite_success_rate", "bo_success_rate", "ite_median_trials", "bo_median_trials"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  r = run_cli(
      "experiment arm --replicates 2 --trials 10 --threads 2 --quiet --json "
      "--no-figures --out "
      + two.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(one / "raw.csv"), read_file(two / "raw.csv"));
  // 14 x 2 cells x 2 methods + a header
  const std::string raw = read_file(one / "raw.csv");
  EXPECT_EQ(std::count(raw.begin(), raw.end(), '\n'), 1 + 14 * 2 * 2);
  // restart: a lost cell is recomputed, the finished ones are kept (their files untouched)
  const fs::path kept = one / "cells" / "c00_r0000.csv";
  const auto kept_time = fs::last_write_time(kept);
  fs::remove(one / "cells" / "c05_r0001.csv");
  r = run_cli("experiment arm --replicates 2 --trials 10 --quiet --no-figures --out "
              + one.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(one / "raw.csv"), raw);
  EXPECT_EQ(fs::last_write_time(kept), kept_time);
  // other settings in the same directory are refused
  r = run_cli("experiment arm --replicates 2 --trials 12 --quiet --no-figures --out "
              + one.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("holds an experiment with trials = 10"));
  const std::string summary = read_file(one / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 1 + 14);
  fs::remove_all(one);
  fs::remove_all(two);
}

TEST(ArmCliTest, ExperimentWritesTheFigures) {
  const fs::path dir = temp_dir("expfig");
  const CliRun r = run_cli("experiment arm --scale small --trials 5 --quiet --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(fs::file_size(dir / "arm_experiment.png"), 10000u);
  EXPECT_THAT(read_file(dir / "arm_experiment.svg"), HasSubstr("<svg"));
  EXPECT_THAT(read_file(dir / "report.md"), HasSubstr("## The paper's claims and ours"));
  EXPECT_THAT(read_file(dir / "report.html"), HasSubstr("<img src=\"arm_experiment.png\""));
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
