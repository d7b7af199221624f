// A user's MJCF robot behind run::Robot: its trials are the trials `ite eval --robot mjcf:...`
// and `ite adapt` ran before the trial runner moved out of sim/ (values recorded with the binary
// of d9ab8a8), its map settings are those of `ite map --robot mjcf:...`, and a resumed run
// refuses a robot that changed.
#include "ite/robots/mjcf/robot.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <unistd.h>
#include <variant>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/registry.hpp"
#include "ite/sim/physics.hpp"

namespace ite::robots::mjcf {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const std::filesystem::path kExamples =
    std::filesystem::weakly_canonical(std::filesystem::path(ITE_TEST_DATA_DIR) / "../../examples");

std::string quadruped() { return "mjcf:" + (kExamples / "quadruped.xml").string(); }

std::vector<double> genome_from(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> g;
  for (double v = 0.0; in >> v;) {
    g.push_back(v);
  }
  return g;
}

/// three controllers with what the trial runner of d9ab8a8 measured (ite eval --json)
struct RecordedTrial {
  std::string genome;
  double fitness_m;
  std::vector<double> duty_factors;
};

const std::vector<std::string> kGenomes{
    "0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 "
    "0.5",
    "1 0.25 0.5 0.8 0.1 0.3 0.6 0.9 0.2 0.4 0.7 0.55 1 0 0.5 0.35 0.65 0.45 0.15 0.85 0.95 0.05 "
    "0.75 0.25",
    "0.9 0.6 0.3 0.2 0.8 0.5 0.7 0.1 0.4 0.6 0.9 0.3 0.5 0.2 0.8 0.1 0.7 0.4 0.3 0.9 0.6 0.8 0.2 "
    "0.5"};

void expect_recorded_trials(const run::Robot& robot, const std::vector<RecordedTrial>& recorded) {
  const auto evaluator = robot.make_evaluator();
  for (const RecordedTrial& r : recorded) {
    const qd::Evaluation e = evaluator->evaluate(genome_from(r.genome));
    ASSERT_TRUE(e.valid) << e.reason;
    EXPECT_EQ(e.fitness, r.fitness_m) << r.genome;
    EXPECT_EQ(e.descriptor, r.duty_factors) << r.genome;
  }
}

TEST(MjcfRobotTest, MakeRobotsTrialsEqualTheTrialRunnerBeforeTheMove) {
  run::RobotSpec spec;
  spec.name = quadruped();
  const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  ASSERT_NE(dynamic_cast<const MjcfRobot*>(robot.get()), nullptr);
  EXPECT_EQ(robot->genome_dim(), 24U);
  EXPECT_EQ(robot->descriptor_dim(), 4U);
  EXPECT_EQ(robot->condition(), "intact");
  expect_recorded_trials(*robot, {{kGenomes[0], -0.22281840733197952, {0.274, 0.274, 0.288, 0.288}},
                                 {kGenomes[1], 0.30066713284017915, {0.106, 0.04, 0.018, 0.032}},
                                 {kGenomes[2], -0.0883167062566783, {0.086, 0.192, 0.088, 0.108}}});
}

TEST(MjcfRobotTest, DamagedTrialsOnASlopeEqualTheTrialRunnerBeforeTheMove) {
  run::RobotSpec spec;
  spec.name = quadruped();
  spec.damages = {"missing:fl_thigh,unpowered:hr_hip"};
  spec.slope_deg = 10.0;
  const MjcfRobot robot(spec);
  EXPECT_EQ(robot.condition(), "missing fl_thigh, unpowered hr_hip, slope 10 deg");
  expect_recorded_trials(robot, {{kGenomes[0], 0.05073973025730213, {0.0, 0.104, 0.326, 0.124}},
                                 {kGenomes[1], 0.10599100146575037, {0.0, 0.026, 0.034, 0.028}},
                                 {kGenomes[2], -0.12667306980176501, {0.0, 0.082, 0.146, 0.034}}});
}

TEST(MjcfRobotTest, MapSettingsAreThoseOfIteMap) {
  run::RobotSpec spec;
  spec.name = quadruped();
  spec.seed = 5;
  spec.evaluations = 200;
  const MjcfRobot robot(spec);
  const run::MapSettings s = robot.map_settings();
  EXPECT_EQ(s.genome_dim, 24U);
  EXPECT_EQ(s.descriptor_dim, 4U);
  EXPECT_EQ(s.evaluations, 200U);
  EXPECT_EQ(s.checkpoint_every, 10);
  EXPECT_EQ(s.map_elites.seed, 5U);
  EXPECT_EQ(s.map_elites.batch_size, 400U);
  EXPECT_EQ(s.info.robot, quadruped());
  EXPECT_EQ(s.info.descriptor, "duty");
  EXPECT_EQ(s.info.emitter, "sampled");
  EXPECT_EQ(s.info.physics, "mujoco");
  EXPECT_EQ(s.info.engine, sim::engine_version(sim::Physics::kMujoco));
  EXPECT_EQ(s.info.seed, 5U);
  const std::map<std::string, std::string> evaluation{
      {"duration_s", "5"},
      {"control_dt_s", "0.01"},
      {"robot_config", (kExamples / "quadruped.toml").string()}};
  EXPECT_EQ(s.info.evaluation, evaluation);
  const qd::CellSpace cells = s.make_cells(1);
  ASSERT_TRUE(std::holds_alternative<qd::Grid>(cells));
  EXPECT_EQ(std::get<qd::Grid>(cells).num_cells(), 625);  // 5 duty-factor bins per foot
  EXPECT_EQ(s.make_emitter()->genome_dim(), 24U);
  EXPECT_EQ(robot.description(), quadruped() + " on " + sim::engine_version(sim::Physics::kMujoco)
                                     + " (8 signal groups, 4 feet)");
  EXPECT_THAT(s.config_toml, HasSubstr("robot_config = '" + (kExamples / "quadruped.toml").string()));
  EXPECT_THAT(s.config_toml, HasSubstr("model = '" + file_fingerprint(kExamples / "quadruped.xml")));
  EXPECT_EQ(robot.adaptation_settings().default_noise, "none");
  EXPECT_TRUE(robot.adaptation_settings().start.empty());
  EXPECT_EQ(robot.adaptation_settings().bo_params.genome_dim, 24);
}

/// a run directory holding the resolved config of a run of a copy of the example's robot config
class MjcfResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path()
           / ("ite_mjcf_resume_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    std::filesystem::copy_file(kExamples / "quadruped.toml", dir_ / "robot.toml",
                               std::filesystem::copy_options::overwrite_existing);
    run::RobotSpec spec;
    spec.name = quadruped();
    spec.config = dir_ / "robot.toml";
    spec.seed = 9;
    spec.evaluations = 100;
    const MjcfRobot robot(spec);
    toml_ = robot.map_settings().config_toml;
    std::ofstream(dir_ / "config.toml") << toml_;
  }

  void TearDown() override { std::filesystem::remove_all(dir_); }

  [[nodiscard]] run::RobotSpec resumed() const {
    run::RobotSpec spec;
    spec.name = quadruped();
    spec.config = dir_ / "config.toml";
    return spec;
  }

  std::filesystem::path dir_;
  std::string toml_;
};

TEST_F(MjcfResumeTest, TheRunConfigRebuildsTheSameRobot) {
  EXPECT_TRUE(is_map_run_config(dir_ / "config.toml"));
  EXPECT_FALSE(is_map_run_config(dir_ / "robot.toml"));
  run::RobotSpec spec = resumed();
  spec.evaluations = 300;  // a resumed run may get a larger budget
  const MjcfRobot robot(spec);
  const run::MapSettings s = robot.map_settings();
  EXPECT_EQ(s.map_elites.seed, 9U);
  EXPECT_EQ(s.evaluations, 300U);
  EXPECT_EQ(s.info.evaluation.at("robot_config"), (dir_ / "robot.toml").string());
  EXPECT_EQ(robot.run_config().config_fingerprint, file_fingerprint(dir_ / "robot.toml"));
}

TEST_F(MjcfResumeTest, AChangedRobotConfigIsRefused) {
  std::ofstream(dir_ / "robot.toml", std::ios::app) << "# edited\n";
  EXPECT_THAT([&] { const MjcfRobot robot(resumed()); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "ite map --resume " + dir_.string() + ": " + (dir_ / "robot.toml").string()
                  + " changed since the run started")));
}

TEST_F(MjcfResumeTest, AnotherRobotIsRefused) {
  run::RobotSpec spec = resumed();
  spec.name = "mjcf:other.xml";
  EXPECT_THAT([&] { const MjcfRobot robot(spec); },
              ThrowsMessage<ConfigError>(HasSubstr("--robot mjcf:other.xml: the run in "
                                                   + dir_.string() + " is a map of "
                                                   + quadruped())));
}

TEST(MjcfRobotTest, CheckMapRefusesOtherControllersDescriptorsAndEmptyMaps) {
  run::RobotSpec spec;
  spec.name = quadruped();
  const MjcfRobot robot(spec);
  io::MapFile map;
  map.info.robot = quadruped();
  map.genome_dim = 24;
  map.elites.push_back(qd::Elite{.genome = std::vector<double>(24, 0.5),
                                 .fitness = 0.1,
                                 .descriptor = std::vector<double>(4, 0.25),
                                 .cell_index = 3});
  EXPECT_NO_THROW(robot.check_map(map, "--map m"));
  EXPECT_EQ(robot.repertoire(map).num_entries(), 1);
  io::MapFile genomes = map;
  genomes.genome_dim = 36;
  EXPECT_THAT([&] { robot.check_map(genomes, "--map hex"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "--map hex: 36 parameters per controller, the robot's config has 24 (3 per "
                  "signal group)")));
  io::MapFile descriptors = map;
  descriptors.elites.front().descriptor.resize(6, 0.0);
  EXPECT_THAT([&] { robot.check_map(descriptors, "--map six"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "--map six: descriptors of 6 values, the robot's config has 4 feet")));
  io::MapFile empty = map;
  empty.elites.clear();
  EXPECT_THAT([&] { robot.check_map(empty, "--map none"); },
              ThrowsMessage<ConfigError>(HasSubstr("--map none: the map has no entries")));
}

TEST(MjcfRobotTest, BadSpecsAreRefusedWithWhatIsExpected) {
  const auto refused = [](const run::RobotSpec& spec, const std::string& message) {
    EXPECT_THAT([&] { const MjcfRobot robot(spec); },
                ThrowsMessage<ConfigError>(HasSubstr(message)))
        << message;
  };
  run::RobotSpec spec;
  spec.name = quadruped();
  run::RobotSpec physics = spec;
  physics.physics = "ode";
  refused(physics, "--physics ode: an MJCF robot (" + quadruped() + ") is simulated with mujoco");
  run::RobotSpec descriptor = spec;
  descriptor.descriptor = "orientation";
  refused(descriptor, "--descriptor orientation");
  run::RobotSpec damage = spec;
  damage.damages = {"shortened:1"};
  refused(damage, "--damage 'shortened:1': expected missing:BODY");
  run::RobotSpec body = spec;
  body.damages = {"missing:tail"};
  refused(body, "unknown body 'tail'");
  run::RobotSpec slope = spec;
  slope.slope_deg = 30.0;
  refused(slope, "--slope 30: expected degrees in [-20, 20]");
  run::RobotSpec no_config = spec;
  no_config.name = "mjcf:" + (kExamples / "nothing.xml").string();
  refused(no_config, "no robot config");
  run::RobotSpec name = spec;
  name.name = "quadruped.xml";
  refused(name, "--robot 'quadruped.xml'");
}

}  // namespace
}  // namespace ite::robots::mjcf
