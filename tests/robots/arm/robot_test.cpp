// The arm as a run::Robot (robots/arm/robot.hpp), made through the registry.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "ite/core/error.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/robots/arm/map_config.hpp"
#include "ite/robots/arm/robot.hpp"
#include "ite/robots/registry.hpp"

namespace ite::robots::arm {
namespace {

using testing::AllOf;
using testing::HasSubstr;
using testing::ThrowsMessage;

run::RobotSpec arm_spec() {
  run::RobotSpec spec;
  spec.name = "arm";
  return spec;
}

std::filesystem::path write_config(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path()
                    / ("ite_arm_robot_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(ArmRobotTest, TheRegistryMakesTheArmAndNamesTheRobotsItHas) {
  EXPECT_TRUE(knows_robot("arm"));
  EXPECT_FALSE(knows_robot("wheel"));
  EXPECT_THAT(robot_names(), testing::Contains("arm"));
  const auto robot = make_robot(arm_spec());
  EXPECT_EQ(robot->name(), "arm");
  EXPECT_EQ(robot->condition(), "intact");
  EXPECT_EQ(robot->genome_dim(), 8U);
  EXPECT_EQ(robot->descriptor_dim(), 2U);
  run::RobotSpec wheel;
  wheel.name = "wheel";
  EXPECT_THAT([&] { (void)make_robot(wheel); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("--robot wheel: unknown robot"),
                                               HasSubstr("arm"))));
}

TEST(ArmRobotTest, TheMapSettingsAreTheConfigsWithTheSpecsOverrides) {
  run::RobotSpec spec = arm_spec();
  spec.config = write_config("overlay.toml", "[map]\ncells_per_dim = 30\nseed = 9\n"
                                             "evaluations = 5000\n[emitter]\neta = 4.0\n");
  spec.seed = 11;
  spec.evaluations = 7000;
  spec.checkpoint_every = 2;
  const auto robot = make_robot(spec);
  const run::MapSettings s = robot->map_settings();
  EXPECT_EQ(s.genome_dim, 8U);
  EXPECT_EQ(s.descriptor_dim, 2U);
  EXPECT_EQ(s.evaluations, 7000U);
  EXPECT_EQ(s.checkpoint_every, 2);
  EXPECT_EQ(s.map_elites.seed, 11U);
  EXPECT_EQ(s.map_elites.batch_size, 400U);
  EXPECT_EQ(s.info.robot, "arm");
  EXPECT_EQ(s.info.seed, 11U);
  EXPECT_EQ(s.info.evaluation.at("cells_per_dim"), "30");
  EXPECT_EQ(std::get<qd::Grid>(s.make_cells(1)).num_cells(), 900);
  EXPECT_EQ(robot->description(), "arm (30 x 30 cells, polynomial mutation eta 4, rate 0.125)");
  // the resolved config records the overrides and reads back to the same settings
  EXPECT_THAT(s.config_toml, AllOf(HasSubstr("evaluations = 7000"), HasSubstr("seed = 11"),
                                   HasSubstr("checkpoint_every = 2")));
  run::RobotSpec again = arm_spec();
  again.config = write_config("resolved.toml", s.config_toml);
  EXPECT_EQ(make_robot(again)->map_settings().config_toml, s.config_toml);
}

TEST(ArmRobotTest, FieldsThatDoNotApplyToTheArmAreRefused) {
  run::RobotSpec spec = arm_spec();
  spec.descriptor = "duty";
  EXPECT_THAT([&] { (void)make_robot(spec); },
              ThrowsMessage<ConfigError>(HasSubstr("the arm's descriptor is its end effector")));
  spec = arm_spec();
  spec.physics = "ode";
  EXPECT_THAT([&] { (void)make_robot(spec); },
              ThrowsMessage<ConfigError>(HasSubstr("physics 'ode' does not apply")));
  spec = arm_spec();
  spec.slope_deg = 5.0;
  EXPECT_THROW((void)make_robot(spec), ConfigError);
  spec = arm_spec();
  spec.damages = {"stuck:2"};  // the map is made on the intact arm
  EXPECT_THAT([&] { (void)make_robot(spec); }, ThrowsMessage<ConfigError>(HasSubstr("damage")));
  spec = arm_spec();
  spec.variant = "walk";
  EXPECT_THAT([&] { (void)make_robot(spec); }, ThrowsMessage<ConfigError>(HasSubstr("'walk'")));
  spec = arm_spec();
  spec.variant = "adaptation";
  spec.evaluations = 100;
  EXPECT_THAT([&] { (void)make_robot(spec); },
              ThrowsMessage<ConfigError>(HasSubstr("evaluations")));
  spec = arm_spec();
  spec.config = write_config("typo.toml", "[emitter]\netta = 3.0\n");
  EXPECT_THAT([&] { (void)make_robot(spec); },
              ThrowsMessage<ConfigError>(HasSubstr(":2: unknown key 'emitter.etta'")));
}

// the config's one field list (io/toml_config): the config.toml ite map wrote before the move
// (tests/golden) reads back and is written again byte for byte; messages carry the line
TEST(ArmMapConfigTest, TheResolvedConfigOfBeforeTheMoveIsWrittenTheSame) {
  std::ifstream in(std::filesystem::path(ITE_TEST_DATA_DIR) / ".." / "golden" / "expected"
                   / "map_arm" / "run" / "config.toml.out");
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_FALSE(text.str().empty());
  ArmMapConfig c;
  load_arm_map_config(write_config("golden.toml", text.str()), c);
  EXPECT_EQ(c.evaluations, 3000U);
  EXPECT_EQ(c.checkpoint_every, 3);
  EXPECT_EQ(c.to_toml(), text.str());
  ArmMapConfig d;
  load_arm_map_config(write_config("defaults.toml", ArmMapConfig{}.to_toml()), d);
  EXPECT_EQ(d.to_toml(), ArmMapConfig{}.to_toml());
  EXPECT_THAT([] {
    ArmMapConfig e;
    load_arm_map_config(write_config("hexapod.toml", "[map]\nrobot = 'hexapod'\n"), e);
  }, ThrowsMessage<ConfigError>(HasSubstr(":2: map.robot = 'hexapod', expected 'arm' (this is "
                                          "ite map --robot arm)")));
  EXPECT_THAT([] {
    ArmMapConfig e;
    load_arm_map_config(write_config("seed.toml", "[map]\n\nseed = -1\n"), e);
  }, ThrowsMessage<ConfigError>(HasSubstr(":3: map.seed = -1, expected an integer in "
                                          "0..9223372036854775807")));
  EXPECT_THAT([] {
    ArmMapConfig e;
    load_arm_map_config(write_config("every.toml", "[map]\ncheckpoint_every = 0\n"), e);
  }, ThrowsMessage<ConfigError>(HasSubstr("map.checkpoint_every = 0, expected an integer >= 1")));
}

TEST(ArmRobotTest, TheAdaptationVariantReachesTheTargetWithTheDamagedArm) {
  run::RobotSpec spec = arm_spec();
  spec.variant = "adaptation";
  spec.damages = {"stuck:3:30"};
  spec.target = {0.1, 0.45};
  const auto robot = make_robot(spec);
  EXPECT_EQ(robot->condition(), "stuck:3:30");
  EXPECT_THROW((void)robot->map_settings(), ConfigError);
  const std::vector<double> genome{0.2, 0.9, 0.4, 0.6, 0.5, 0.1, 0.7, 0.3};
  const qd::Evaluation e = robot->make_evaluator()->evaluate(genome);
  // independently: the stuck joint at 30 degrees, the others at (g - 1/2) pi
  JointAngles angles{};
  for (int j = 0; j < kNumJoints; ++j) {
    angles[static_cast<std::size_t>(j)] = (genome[static_cast<std::size_t>(j)] - 0.5) * std::numbers::pi;
  }
  angles[3] = 30.0 * std::numbers::pi / 180.0;
  double heading = 0.0;
  double x = 0.0;
  double y = 0.0;
  for (const double a : angles) {
    heading += a;
    x += -std::sin(heading) * kLinkLengthM;
    y += std::cos(heading) * kLinkLengthM;
  }
  constexpr double kTolerance = 1e-12;
  EXPECT_TRUE(e.valid);
  ASSERT_EQ(e.descriptor.size(), 2U);
  EXPECT_NEAR(e.descriptor[0], x, kTolerance);
  EXPECT_NEAR(e.descriptor[1], y, kTolerance);
  EXPECT_NEAR(e.fitness, -std::hypot(x - 0.1, y - 0.45), kTolerance);

  // the repertoire's prior is the map's prediction, -|descriptor - target|
  io::MapFile map;
  map.info.robot = "arm";
  map.genome_dim = 8;
  map.elites.push_back(qd::Elite{.genome = genome, .fitness = -0.1, .descriptor = {0.3, 0.2}});
  robot->check_map(map, "--map m");
  const adapt::Repertoire repertoire = robot->repertoire(map);
  ASSERT_EQ(repertoire.num_entries(), 1);
  EXPECT_NEAR(repertoire.prior(0), -std::hypot(0.3 - 0.1, 0.2 - 0.45), kTolerance);
  const run::AdaptationSettings a = robot->adaptation_settings();
  EXPECT_EQ(a.mboa.max_trials, mboa_config().max_trials);
  EXPECT_EQ(a.start, std::vector<double>(8, 0.5));
}

TEST(ArmRobotTest, AMapOfAnotherRobotOrWithoutEntriesIsRefused) {
  const auto robot = make_robot(arm_spec());
  io::MapFile map;
  map.info.robot = "hexapod";
  map.genome_dim = 36;
  EXPECT_THAT([&] { robot->check_map(map, "--map h"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("--map h: a hexapod map with 36 parameters, expected an arm map")));
  map.info.robot = "arm";
  map.genome_dim = 8;
  EXPECT_THAT([&] { robot->check_map(map, "--map a"); },
              ThrowsMessage<ConfigError>(HasSubstr("--map a: the map has no entries")));
  // the map variant has no target, so no repertoire
  EXPECT_THROW((void)robot->repertoire(map), ConfigError);
  run::RobotSpec far = arm_spec();
  far.variant = "adaptation";
  far.target = {0.7, 0.0};  // beyond the arm's 0.62 m
  EXPECT_THAT([&] { (void)make_robot(far); }, ThrowsMessage<ConfigError>(HasSubstr("--target")));
}

TEST(ArmRobotTest, EvaluateControllersReportsTheHandComputedPoseAsIteEval) {
  const auto robot = make_robot(arm_spec());
  run::EvalRequest request;
  // joint 0 at +90 degrees (gene 1), the rest straight: the tip at (-0.62, 0)
  request.params = "1 0.5 0.5 0.5 0.5 0.5 0.5 0.5";
  request.json = true;
  const run::EvalReport json = robot->evaluate_controllers(request);
  EXPECT_EQ(json.evaluations, 1U);
  EXPECT_FALSE(json.physics_steps.has_value());
  EXPECT_THAT(json.text, HasSubstr("\"robot\":\"arm\",\"damage\":\"intact\""));
  EXPECT_THAT(json.text, HasSubstr("\"end_effector\":[-0.62,"));
  EXPECT_EQ(json.text.back(), '\n');
  request.json = false;
  request.damages = {"stuck:0"};  // stuck at 45 degrees: the command is ignored
  const run::EvalReport text = robot->evaluate_controllers(request);
  EXPECT_THAT(text.text, HasSubstr("arm (stuck:0:45): end effector (-0.4384, 0.4384) m, joint "
                                   "angles (deg) 45.0 0.0"));
}

TEST(ArmRobotTest, EvaluateControllersRefusesTheHexapodsFieldsAndNoController) {
  const auto robot = make_robot(arm_spec());
  run::EvalRequest request;
  request.params = "0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5";
  request.slope_deg = 3.0;
  EXPECT_THAT([&] { (void)robot->evaluate_controllers(request); },
              ThrowsMessage<ConfigError>(HasSubstr("--robot arm: --reference, --slope, "
                                                   "--telemetry, --dt and --euler-axes are the "
                                                   "hexapod's")));
  request = {};
  EXPECT_THAT([&] { (void)robot->evaluate_controllers(request); },
              ThrowsMessage<ConfigError>(HasSubstr("ite eval --robot arm: give a controller")));
}

TEST(ArmRobotTest, AdaptationSessionReachesTheTargetAndRefusesTheHexapodsFlags) {
  const auto robot = make_robot(arm_spec());
  EXPECT_EQ(robot->adaptation_settings().default_map, "arm");
  run::AdaptationRequest request;
  request.map = std::filesystem::path(ITE_SOURCE_DATA_DIR) / "maps" / "arm";
  request.json = true;
  std::vector<std::string> lines;
  request.log = [&](const std::string& line) { lines.push_back(line); };
  const std::optional<std::string> out = robot->adaptation_session(request);
  ASSERT_TRUE(out.has_value());
  // the outcome: within the 5 cm of the stop rule, at the end effector the JSON reports
  const std::string& j = *out;
  EXPECT_THAT(j, HasSubstr("\"robot\":\"arm\",\"method\":\"ite\""));
  EXPECT_THAT(j, HasSubstr("\"stopped\":true"));
  EXPECT_THAT(j, HasSubstr("\"target\":[-0.2,0.4]"));
  ASSERT_GE(lines.size(), 3U);
  EXPECT_THAT(lines.front(), HasSubstr("ite adapt: ite on the arm (intact), target (-0.2, 0.4) m"));
  EXPECT_THAT(lines.back(), HasSubstr("ite adapt: reached the target after"));
  request.noise = "paper";
  EXPECT_THAT([&] { (void)robot->adaptation_session(request); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "--robot arm: --slope, --external, --resume and --noise are the hexapod's")));
}

TEST(ArmRobotTest, OtherRobotsHaveNoAdaptationSessionOfTheirOwn) {
  class Plain final : public run::Robot {
   public:
    std::string name() const override { return "plain"; }
    std::string condition() const override { return "intact"; }
    std::string description() const override { return "plain"; }
    std::size_t genome_dim() const override { return 1; }
    std::size_t descriptor_dim() const override { return 1; }
    std::unique_ptr<qd::Evaluator> make_evaluator() const override { return nullptr; }
    run::MapSettings map_settings() const override { return {}; }
    void check_map(const io::MapFile&, const std::string&) const override {}
    adapt::Repertoire repertoire(const io::MapFile& map) const override {
      return adapt::Repertoire::from_elites(map.elites);
    }
    run::AdaptationSettings adaptation_settings() const override { return {}; }
  };
  const Plain plain;
  EXPECT_FALSE(plain.adaptation_session(run::AdaptationRequest{}).has_value());
  EXPECT_FALSE(plain.reference_performance().has_value());
  EXPECT_THAT([&] { (void)plain.evaluate_controllers(run::EvalRequest{}); },
              ThrowsMessage<ConfigError>(HasSubstr("--robot plain: ite eval has no report")));
  // the arm is not drawn: the seam's default says so
  const auto arm = make_robot(arm_spec());
  EXPECT_THAT([&] { (void)arm->render_trial(run::RenderRequest{}, [](run::Image) {}); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "--robot 'arm': ite render draws the hexapod or an MJCF robot")));
}

}  // namespace
}  // namespace ite::robots::arm
