// End-to-end tests of the MuJoCo backend's command line: `--physics`, `ite model export`, the
// map's physics field and the reality-gap warning of `ite adapt`.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/cli_runner.hpp"

namespace {

using ite::test::run_cli;
using testing::HasSubstr;

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path()
         / ("ite_mujoco_cli_" + std::to_string(getpid()) + "_" + name);
}

/// 24 quadruped parameters: every signal's alpha = `alpha`, phase and duty 0.5
std::string quadruped_params(const std::string& alpha) {
  std::string params;
  for (int i = 0; i < 24; ++i) {
    if (i > 0) {
      params += ' ';
    }
    params += i % 3 == 0 ? alpha : std::string("0.5");
  }
  return params;
}

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(MujocoCliTest, EvalWithMujocoWalksTheReferenceGaitForward) {
  const auto r = run_cli("eval --reference --physics mujoco --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["alive"].get<bool>());
  EXPECT_GT(j["fitness"].get<double>(), 0.8) << "the tripod gait walks (ODE: 1.27 m)";
  EXPECT_LT(j["fitness"].get<double>(), 2.0);
  const auto text = run_cli("eval --reference --physics mujoco");
  EXPECT_THAT(text.out, HasSubstr("MuJoCo 2.2.2"));
}

TEST(MujocoCliTest, OdeStaysTheDefault) {
  const auto a = run_cli("eval --reference --json");
  const auto b = run_cli("eval --reference --physics ode --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(a.out)["fitness"].get<double>(), 1.27)
      << "the calibrated ODE result is unchanged";
}

TEST(MujocoCliTest, BadPhysicsAndDtAreClearErrors) {
  const auto r = run_cli("eval --reference --physics bullet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--physics 'bullet': expected 'ode' or 'mujoco'"));
  const auto dt = run_cli("eval --reference --physics mujoco --dt 0.05");
  EXPECT_EQ(dt.exit_code, 2);
  EXPECT_THAT(dt.err, HasSubstr("--dt 0.05"));
  const auto ode_export = run_cli("model export --physics ode --out /tmp/x.xml");
  EXPECT_EQ(ode_export.exit_code, 2);
  EXPECT_THAT(ode_export.err, HasSubstr("only mujoco models can be exported"));
}

TEST(MujocoCliTest, ModelExportWritesTheDamagedRobotOnItsSlope) {
  const auto path = temp_path("hexapod.xml");
  const auto r = run_cli("model export --physics mujoco --out " + path.string()
                         + " --damage missing:1 --slope 10");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string xml = read(path);
  std::filesystem::remove(path);
  EXPECT_THAT(xml, HasSubstr("<mujoco model=\"hexapod\">"));
  EXPECT_THAT(xml, testing::Not(HasSubstr("tibia1")));
  EXPECT_THAT(xml, HasSubstr("tibia4"));
  EXPECT_THAT(xml, HasSubstr("axisangle=\"1 0 0 0.17453292519943295\""));  // 10 degrees
}

TEST(MujocoCliTest, MujocoMapRecordsItsPhysicsAndAdaptWarnsAboutTheGap) {
  const auto dir = temp_path("map");
  std::filesystem::remove_all(dir);
  const auto r =
      run_cli("map --physics mujoco --evals 200 --threads 2 --quiet --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string toml = read(dir / "map.toml");
  EXPECT_THAT(toml, HasSubstr("physics = 'mujoco'"));
  EXPECT_THAT(toml, HasSubstr("engine = 'MuJoCo 2.2.2'"));
  const auto info = run_cli("map info --json " + dir.string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["physics"], "mujoco");
  const auto same = run_cli("adapt --quiet --trials 2 --map " + dir.string());
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_THAT(same.err, testing::Not(HasSubstr("reality gap")));
  const auto gap = run_cli("adapt --quiet --trials 2 --physics ode --map " + dir.string());
  ASSERT_EQ(gap.exit_code, 0) << gap.err;
  EXPECT_THAT(gap.err, HasSubstr("warning: reality gap: the map was made with mujoco physics, "
                                 "the damaged robot is simulated with ode"));
  std::filesystem::remove_all(dir);
}

TEST(MujocoCliTest, MapsWithoutThePhysicsFieldReadAsOde) {
  const auto info = run_cli(std::string("map info --json ") + ITE_TEST_DATA_DIR
                            + "/../../data/maps/hexapod_duty");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["physics"], "ode");
}

TEST(MujocoCliTest, OwnRobotFromMjcfEvaluatesMapsAndAdapts) {
  const std::string robot = std::string("--robot mjcf:") + ITE_TEST_DATA_DIR
                            + "/../../examples/quadruped.xml";
  const std::string params = quadruped_params("0");
  const auto still = run_cli("eval " + robot + " --json --params \"" + params + "\"");
  ASSERT_EQ(still.exit_code, 0) << still.err;
  const auto j = nlohmann::json::parse(still.out);
  EXPECT_TRUE(j["alive"].get<bool>());
  EXPECT_NEAR(j["fitness"].get<double>(), 0.0, 0.01) << "alpha = 0: it stands";
  const auto wrong = run_cli("eval " + robot + " --params \"0.5 0.5\"");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("2 numbers, expected 24"));
  const auto dir = temp_path("quadruped_map");
  std::filesystem::remove_all(dir);
  const auto map = run_cli("map " + robot + " --evals 400 --threads 2 --quiet --out " + dir.string());
  ASSERT_EQ(map.exit_code, 0) << map.err;
  EXPECT_THAT(read(dir / "map.toml"), HasSubstr("physics = 'mujoco'"));
  const auto intact = run_cli("adapt " + robot + " --json --map " + dir.string());
  ASSERT_EQ(intact.exit_code, 0) << intact.err;
  const auto first = nlohmann::json::parse(intact.out);
  EXPECT_EQ(first["trials"], 1) << "intact: the best entry works at once\n" << intact.err;
  EXPECT_EQ(first["best_trial"], 1);
  EXPECT_TRUE(first["stopped"].get<bool>());
  EXPECT_DOUBLE_EQ(first["best_performance"].get<double>(),
                   first["map_best_performance"].get<double>())
      << "the intact robot walks its map's best gait as the map says (no noise by default)";
  const auto damaged = run_cli("adapt " + robot + " --map " + dir.string()
                               + " --damage missing:fr_thigh --trials 5");
  ASSERT_EQ(damaged.exit_code, 0) << damaged.err;
  EXPECT_THAT(damaged.err, HasSubstr("(missing fr_thigh)"));
  const auto bad = run_cli("adapt " + robot + " --map " + dir.string() + " --damage shortened:1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("expected missing:BODY"));
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST(MujocoCliTest, OwnRobotMapResumesToTheUninterruptedMapAndRefusesChangedRobotFiles) {
  // the robot's files in a folder of their own, so that the test can change one
  const auto robot_dir = temp_path("own_robot");
  std::filesystem::remove_all(robot_dir);
  std::filesystem::create_directories(robot_dir);
  const std::filesystem::path examples = std::string(ITE_TEST_DATA_DIR) + "/../../examples";
  std::filesystem::copy_file(examples / "quadruped.xml", robot_dir / "quadruped.xml");
  std::filesystem::copy_file(examples / "quadruped.toml", robot_dir / "quadruped.toml");
  const std::string robot = "--robot mjcf:" + (robot_dir / "quadruped.xml").string();
  const auto whole = robot_dir / "whole";
  const auto part = robot_dir / "part";
  // 300 evaluations: the 200 random ones and 100 offspring, one checkpoint per generation
  const auto a = run_cli("map " + robot + " --evals 300 --seed 5 --threads 2 --quiet "
                         "--checkpoint-every 1 --out " + whole.string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = run_cli("map " + robot + " --evals 200 --seed 5 --threads 1 --quiet "
                         "--checkpoint-every 1 --out " + part.string());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto again = run_cli("map " + robot + " --evals 300 --out " + part.string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("already holds a map; continue it with --resume"));
  const auto seed = run_cli("map --resume " + part.string() + " --evals 300 --seed 6");
  EXPECT_EQ(seed.exit_code, 2);
  EXPECT_THAT(seed.err, HasSubstr("only --evals and --threads may be given"));
  // resumed without --robot: the run directory says which robot it is
  const auto c = run_cli("map --resume " + part.string() + " --evals 300 --threads 2");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_THAT(c.err, HasSubstr("resumed at 200"));
  const auto csv_whole = run_cli("map export --format csv " + whole.string());
  const auto csv_part = run_cli("map export --format csv " + part.string());
  ASSERT_EQ(csv_whole.exit_code, 0) << csv_whole.err;
  EXPECT_GT(std::count(csv_whole.out.begin(), csv_whole.out.end(), '\n'), 50);
  EXPECT_EQ(csv_whole.out, csv_part.out) << "interrupted at 200 and resumed = uninterrupted";
  const std::string stats = read(part / "stats.csv");
  EXPECT_EQ(std::count(stats.begin(), stats.end(), '\n'), 3) << stats;  // header + 2 generations
  EXPECT_THAT(read(part / "map.toml"), HasSubstr("evaluations = 300"));

  // a changed robot config: the checkpoint belongs to another robot
  std::ofstream(robot_dir / "quadruped.toml", std::ios::app) << "# edited\n";
  const auto changed = run_cli("map --resume " + part.string() + " --evals 400");
  EXPECT_EQ(changed.exit_code, 2);
  EXPECT_THAT(changed.err, HasSubstr("quadruped.toml changed since the run started"));
  std::filesystem::remove_all(robot_dir);
}

TEST(MujocoCliTest, ExperimentOnAnotherEngineThanTheMapsWarnsAboutTheGap) {
  const auto dir = temp_path("experiment_gap");
  std::filesystem::remove_all(dir);
  const std::string common =
      "experiment damage --replicates 1 --only leg1 --trials 1 --threads 1 --out ";
  const auto mujoco = run_cli(common + dir.string() + "_mujoco --physics mujoco");
  ASSERT_EQ(mujoco.exit_code, 0) << mujoco.err;
  EXPECT_THAT(mujoco.err, HasSubstr("warning: reality gap: the map"));
  EXPECT_THAT(mujoco.err, HasSubstr("made with ode physics, the damaged robot is simulated with "
                                    "mujoco"));
  const auto ode = run_cli(common + dir.string() + "_ode");
  ASSERT_EQ(ode.exit_code, 0) << ode.err;
  EXPECT_THAT(ode.err, testing::Not(HasSubstr("reality gap")));
  std::filesystem::remove_all(dir.string() + "_mujoco");
  std::filesystem::remove_all(dir.string() + "_ode");
}

TEST(MujocoCliTest, OwnRobotTakesDamagesAndSlopesAndRefusesHexapodOnlyFlags) {
  const std::string robot = std::string("--robot mjcf:") + ITE_TEST_DATA_DIR
                            + "/../../examples/quadruped.xml";
  const std::string params = quadruped_params("0.9");
  const auto flat = run_cli("eval " + robot + " --params \"" + params + "\" --json");
  const auto damaged = run_cli("eval " + robot + " --params \"" + params
                               + "\" --damage unpowered:fl_hip,missing:hr_thigh --slope 10");
  ASSERT_EQ(damaged.exit_code, 0) << damaged.err;
  EXPECT_THAT(damaged.out, HasSubstr("(missing hr_thigh, unpowered fl_hip, slope 10 deg)"));
  const auto damaged_json = run_cli("eval " + robot + " --params \"" + params
                                    + "\" --damage unpowered:fl_hip,missing:hr_thigh --slope 10 "
                                      "--json");
  ASSERT_EQ(flat.exit_code, 0) << flat.err;
  ASSERT_EQ(damaged_json.exit_code, 0) << damaged_json.err;
  const auto a = nlohmann::json::parse(flat.out);
  const auto b = nlohmann::json::parse(damaged_json.out);
  EXPECT_NE(a["fitness"].get<double>(), b["fitness"].get<double>());
  EXPECT_EQ(b["descriptor"][3].get<double>(), 0.0) << "the removed hind-right foot";
  const auto steep = run_cli("eval " + robot + " --params \"" + params + "\" --slope 30");
  EXPECT_EQ(steep.exit_code, 2);
  EXPECT_THAT(steep.err, HasSubstr("--slope: '30': expected degrees in [-20, 20]"));
  const auto bad = run_cli("eval " + robot + " --params \"" + params + "\" --damage shortened:1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("expected missing:BODY"));
  const auto reference = run_cli("eval " + robot + " --reference --dt 0.01");
  EXPECT_EQ(reference.exit_code, 2);
  EXPECT_THAT(reference.err, HasSubstr("--reference, --dt do not apply to an MJCF robot"));
  // observations: exact by default, the 2015 noise on request (and then seeded)
  const std::string adapt = "adapt " + robot + " --map " + ITE_TEST_DATA_DIR
                            + "/../../data/maps/quadruped_duty --damage missing:fl_thigh --trials 3";
  const auto trace_dir = temp_path("mjcf_adapt_trace");
  std::filesystem::create_directories(trace_dir);
  const auto traced = [&](const std::string& args, const std::string& name) {
    const auto path = trace_dir / name;
    const auto r = run_cli(args + " --trace " + path.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return std::pair<ite::test::CliRun, std::string>(r, read(path));
  };
  const auto [exact, exact_csv] = traced(adapt, "exact.csv");
  EXPECT_THAT(exact.err, HasSubstr("noise none"));
  const auto [noisy, noisy_csv] = traced(adapt + " --noise paper --seed 2", "noisy.csv");
  const auto [again, again_csv] = traced(adapt + " --noise paper --seed 2", "again.csv");
  EXPECT_THAT(noisy.err, HasSubstr("noise paper, seed 2"));
  EXPECT_EQ(noisy_csv, again_csv) << "the seed fixes the noise";
  // the first trial's row: trial, entry, cell, prior, mean, stddev, ucb, measured, observed, ...
  const auto first_trial = [](const std::string& csv) {
    std::istringstream in(csv);
    std::string header;
    std::string row;
    std::getline(in, header);
    std::getline(in, row);
    std::vector<std::string> f;
    std::istringstream fields(row);
    for (std::string v; std::getline(fields, v, ',');) {
      f.push_back(v);
    }
    EXPECT_EQ(f.size(), 13U + 4U) << "13 columns and the 4 feet's duty factors: " << row;
    return std::pair<double, double>(std::stod(f.at(8)), std::stod(f.at(7)));
  };
  const auto [eo, et] = first_trial(exact_csv);
  const auto [no, nt] = first_trial(noisy_csv);
  EXPECT_EQ(eo, et);
  EXPECT_EQ(nt, et) << "the same first trial, the same true performance";
  EXPECT_NE(no, nt) << "the observation is noisy";
  std::filesystem::remove_all(trace_dir);
  const auto bad_noise = run_cli(adapt + " --noise loud");
  EXPECT_EQ(bad_noise.exit_code, 2);
  EXPECT_THAT(bad_noise.err, HasSubstr("--noise 'loud': expected 'paper' or 'none'"));
}

TEST(MujocoCliTest, OwnRobotAdaptsWithTheBaselinesAndOverTheRobotProtocol) {
  const std::string robot = std::string("--robot mjcf:") + ITE_TEST_DATA_DIR
                            + "/../../examples/quadruped.xml";
  const std::string map = std::string(ITE_TEST_DATA_DIR) + "/../../data/maps/quadruped_duty";
  // the map's best entry, independently of ite adapt: the highest fitness of the CSV export
  const auto csv = run_cli("map export --format csv " + map);
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  std::istringstream rows(csv.out);
  std::string header;
  std::getline(rows, header);
  std::vector<std::string> columns;
  {
    std::istringstream h(header);
    for (std::string c; std::getline(h, c, ',');) {
      columns.push_back(c);
    }
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    EXPECT_NE(it, columns.end()) << name << " in " << header;
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::size_t fitness_col = column("fitness");
  const std::size_t p0 = column("p0");
  double best = -1e9;
  std::vector<double> best_genome;
  for (std::string row; std::getline(rows, row);) {
    std::vector<double> v;
    std::istringstream f(row);
    for (std::string x; std::getline(f, x, ',');) {
      v.push_back(std::stod(x));
    }
    if (v.at(fitness_col) > best) {
      best = v[fitness_col];
      best_genome.assign(v.begin() + static_cast<long>(p0), v.begin() + static_cast<long>(p0) + 24);
    }
  }
  ASSERT_EQ(best_genome.size(), 24U);

  // the baselines use their whole budget and search the robot's 24 parameters
  for (const std::string method : {"random", "bo-noprior", "bo-params", "policy-gradient"}) {
    const auto r = run_cli("adapt " + robot + " --map " + map + " --damage missing:fl_thigh "
                           "--trials 3 --json --quiet --method " + method);
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["trials"], 3) << method;
    EXPECT_FALSE(j["stopped"].get<bool>()) << method;
    ASSERT_EQ(j["best_params"].size(), 24U) << method;
    EXPECT_EQ(j["best_descriptor"].size(), 4U) << method;
    if (method == "policy-gradient") {
      // its first iteration perturbs the start policy, the map's best entry, by at most 0.05
      for (std::size_t i = 0; i < 24; ++i) {
        EXPECT_NEAR(j["best_params"][i].get<double>(), best_genome[i], 0.05 + 1e-9) << i;
      }
    }
  }

  // a physical quadruped: ite proposes map entries of 24 parameters and 4 duty factors; the
  // "robot" here is the MJCF robot without its front-left leg, run by ite eval
  const auto log = temp_path("mjcf_session.json");
  std::filesystem::remove(log);
  ite::test::PipedCli session("adapt --external --quiet " + robot + " --map " + map
                              + " --trials 5 --log " + log.string());
  nlohmann::json done;
  int answered = 0;
  while (true) {
    const nlohmann::json m = session.read();
    if (m.is_null() || m.contains("done")) {
      done = m;
      break;
    }
    ASSERT_EQ(m["params"].size(), 24U);
    ASSERT_EQ(m["descriptor"].size(), 4U);
    std::ostringstream params;
    params.precision(17);
    for (const auto& v : m["params"]) {
      params << v.get<double>() << ' ';
    }
    const auto trial = run_cli("eval " + robot + " --damage missing:fl_thigh --json --params '"
                               + params.str() + "'");
    ASSERT_EQ(trial.exit_code, 0) << trial.err;
    const double measured = nlohmann::json::parse(trial.out)["fitness"].get<double>();
    session.write(nlohmann::json{{"trial", m["trial"]}, {"performance", measured}}.dump());
    ++answered;
  }
  const auto [code, err] = session.finish();
  ASSERT_EQ(code, 0) << err;
  ASSERT_FALSE(done.is_null());
  EXPECT_EQ(done["trials"], answered);
  EXPECT_LE(answered, 5);
  EXPECT_EQ(done["best_params"].size(), 24U);
  const auto state = nlohmann::json::parse(read(log));
  EXPECT_EQ(state["observations"].size(), static_cast<std::size_t>(answered));
  // on a physical robot, damages and slopes are what they are: such flags are refused
  const auto refused = run_cli("adapt --external " + robot + " --map " + map
                               + " --damage missing:fl_thigh --slope 5");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("--damage, --slope do not apply to a physical robot"));
  std::filesystem::remove(log);
}
