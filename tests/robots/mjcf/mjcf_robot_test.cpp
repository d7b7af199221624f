// Users' own robots from MJCF: the robot config, its errors, and the example quadruped
// (examples/quadruped.xml + .toml) under the paper's periodic controller.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <mujoco/mujoco.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/robots/mjcf/evaluator.hpp"
#include "ite/robots/mjcf/robot_config.hpp"

namespace ite::robots::mjcf {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kExamples = std::filesystem::path(ITE_TEST_DATA_DIR) / "../../examples";

MjcfRobotConfig quadruped_config() {
  return load_robot_config(kExamples / "quadruped.toml");
}

/// the best of `n` random controllers on the 21-value grid: (fitness, genome)
std::pair<double, std::vector<double>> best_random_grid_controller(MjcfEvaluator& e, int n,
                                                                   std::uint64_t seed) {
  Rng rng(seed);
  double best = -1e9;
  std::vector<double> best_genome;
  for (int i = 0; i < n; ++i) {
    std::vector<double> genome(24);
    for (double& v : genome) {
      v = static_cast<double>(rng.uniform_int(21)) / 20.0;
    }
    const auto ev = e.evaluate(genome);
    if (ev.valid && ev.fitness > best) {
      best = ev.fitness;
      best_genome = genome;
    }
  }
  return {best, best_genome};
}

/// the example config with one line replaced, written next to the example MJCF
std::filesystem::path edited_config(const std::string& from, const std::string& to) {
  std::ifstream in(kExamples / "quadruped.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const auto path = std::filesystem::temp_directory_path()
                    / ("ite_mjcf_robot_test_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << text;
  return path;
}

void expect_config_error(const std::string& from,
                         const std::string& to,
                         const std::string& message) {
  const auto path = edited_config(from, to);
  EXPECT_THAT([&] { const MjcfModel robot(load_robot_config(path, kExamples / "quadruped.xml")); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr(message)))
      << from << " -> " << to;
  std::filesystem::remove(path);
}

TEST(MjcfRobotConfigTest, ExampleQuadrupedLoads) {
  const MjcfModel robot(quadruped_config());
  EXPECT_EQ(robot.config().genome_dim(), 24);
  EXPECT_EQ(robot.config().num_feet(), 4);
  EXPECT_EQ(robot.drives().size(), 8U);
  // the drive's range is the actuator's ctrlrange: fl_knee [-0.9, 0.1]
  const auto& knee = robot.drives()[1];
  EXPECT_DOUBLE_EQ(knee.mid, -0.4);
  EXPECT_DOUBLE_EQ(knee.half_range, 0.5);
}

TEST(MjcfRobotConfigTest, BadNamesAndCountsNameTheCulprit) {
  expect_config_error("actuators = [\"fl_hip\"]", "actuators = [\"fl_hipp\"]",
                      "unknown actuator 'fl_hipp'");
  expect_config_error("\"hr_foot\"]", "\"hr_toe\"]", "unknown geom 'hr_toe'");
  expect_config_error("base_body = \"torso\"", "base_body = \"trunk\"", "unknown body 'trunk'");
  expect_config_error("actuators = [\"fl_hip\"]", "actuators = [\"fl_hip\"]\nsigns = [1, -1]",
                      "signal 'fl_hip' has 2 signs for 1 actuators");
  expect_config_error("actuators = [\"fr_hip\"]", "actuators = [\"fl_hip\"]",
                      "actuator 'fl_hip' is driven by two signals");
  expect_config_error("duration_s = 5.0", "duration = 5.0", "unknown key 'duration'");
  expect_config_error("base_body = \"torso\"", "", "base_body: expected a string (required)");
  expect_config_error("control_dt_s = 0.01", "control_dt_s = 0.0123",
                      "control_dt_s = 0.0123, expected a multiple of the MJCF timestep");
  expect_config_error("forward_axis = [1, 0, 0]", "forward_axis = [1, 0]",
                      "forward_axis = [ 1, 0 ], expected an array of 3 numbers (got 2)");
  expect_config_error("base_body = \"torso\"", "base_body = 3",
                      ".toml:5: base_body = 3, expected a string");
}

TEST(MjcfRobotConfigTest, WrittenConfigLoadsBackTheSame) {
  MjcfRobotConfig c = quadruped_config();
  c.model_path = std::filesystem::absolute(c.model_path);
  c.signals[1].ctrl_lower = -0.25;  // an explicit range, written and read back
  c.signals[1].ctrl_upper = 0.5;
  c.duration_s = 0.1 + 0.2;
  const auto path = std::filesystem::temp_directory_path()
                    / ("ite_mjcf_robot_test_round_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << robot_config_to_toml(c);
  const MjcfRobotConfig back = load_robot_config(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.model_path, c.model_path);
  EXPECT_EQ(back.base_body, c.base_body);
  EXPECT_EQ(back.forward_axis, c.forward_axis);
  EXPECT_EQ(back.feet, c.feet);
  EXPECT_EQ(back.ground_geom, c.ground_geom);
  EXPECT_EQ(back.duration_s, c.duration_s);
  EXPECT_EQ(back.control_dt_s, c.control_dt_s);
  EXPECT_EQ(back.settle_s, c.settle_s);
  ASSERT_EQ(back.signals.size(), c.signals.size());
  for (std::size_t k = 0; k < c.signals.size(); ++k) {
    EXPECT_EQ(back.signals[k].name, c.signals[k].name);
    EXPECT_EQ(back.signals[k].actuators, c.signals[k].actuators);
    EXPECT_EQ(back.signals[k].signs, c.signals[k].signs);
    EXPECT_EQ(back.signals[k].ctrl_lower, c.signals[k].ctrl_lower);
    EXPECT_EQ(back.signals[k].ctrl_upper, c.signals[k].ctrl_upper);
  }
}

TEST(MjcfRobotConfigTest, RobotFlagNeedsTheMjcfPrefix) {
  EXPECT_EQ(parse_robot_flag("mjcf:robots/dog.xml"), std::filesystem::path("robots/dog.xml"));
  EXPECT_THAT([] { (void)parse_robot_flag("dog.xml"); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("--robot 'dog.xml'")));
}

TEST(MjcfEvaluatorTest, StillControllerStandsOnAllFourFeet) {
  const MjcfModel robot(quadruped_config());
  MjcfEvaluator e(robot);
  std::vector<double> still(24, 0.5);
  for (std::size_t g = 0; g < 8; ++g) {
    still[3 * g] = 0.0;  // alpha = 0: every actuator holds the middle of its range
  }
  const auto t = e.run(still);
  ASSERT_TRUE(t.valid) << t.reason;
  EXPECT_NEAR(t.fitness, 0.0, 0.01);
  for (double d : t.descriptor) {
    EXPECT_GT(d, 0.95);
  }
}

TEST(MjcfEvaluatorTest, TrialsAreDeterministicAcrossEvaluatorsAndThreads) {
  const MjcfModel robot(quadruped_config());
  Rng rng(7);
  std::vector<double> genome(24);
  for (double& v : genome) {
    v = static_cast<double>(rng.uniform_int(21)) / 20.0;
  }
  MjcfEvaluator a(robot);
  const auto first = a.run(genome);
  const auto again = a.run(genome);
  qd::Evaluation other;
  std::thread([&] {
    MjcfEvaluator b(robot);
    other = b.run(genome);
  }).join();
  EXPECT_EQ(first.fitness, again.fitness);
  EXPECT_EQ(first.fitness, other.fitness);
  EXPECT_EQ(first.descriptor, other.descriptor);
}

TEST(MjcfEvaluatorTest, SomeGridControllerWalksTheQuadrupedForward) {
  // the best of 200 random grid controllers walks forward, and does so again when re-run
  const MjcfModel robot(quadruped_config());
  MjcfEvaluator e(robot);
  const auto [best, best_genome] = best_random_grid_controller(e, 200, 20150527);
  std::printf("best of 200: %.3f m\n", best);
  EXPECT_GT(best, 0.3) << "0.3 m in 5 s";
  EXPECT_EQ(e.evaluate(best_genome).fitness, best);
}

TEST(MjcfEvaluatorTest, MissingLegsFootNeverTouchesTheGround) {
  auto config = quadruped_config();
  config.missing_bodies = {"fl_thigh"};
  const MjcfModel damaged(config);
  const MjcfModel intact(quadruped_config());
  MjcfEvaluator e(damaged);
  std::vector<double> genome(24, 0.5);
  for (std::size_t g = 0; g < 8; ++g) {
    genome[3 * g] = 0.0;  // standing still on the three legs left
  }
  const auto t = e.run(genome);
  ASSERT_TRUE(t.valid) << t.reason;
  EXPECT_EQ(t.descriptor[0], 0.0) << "the removed leg's foot";
  EXPECT_GT(t.descriptor[1] + t.descriptor[2] + t.descriptor[3], 0.0)
      << "the other feet still touch the ground";
  MjcfEvaluator ei(intact);
  const auto standing = ei.run(genome);
  EXPECT_GT(standing.descriptor[0], 0.95) << "intact, the same foot stands";
  config.missing_bodies = {"tail"};
  EXPECT_THAT([&] { const MjcfModel r(config); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("unknown body 'tail'")));
}

TEST(MjcfEvaluatorTest, UnpoweredActuatorsExertNothing) {
  auto config = quadruped_config();
  const MjcfModel intact(config);
  config.unpowered_actuators = {"fl_knee"};
  const MjcfModel one(config);
  const mjModel* mi = intact.model().get();
  const mjModel* mo = one.model().get();
  const int knee = mj_name2id(mo, mjOBJ_ACTUATOR, "fl_knee");
  ASSERT_GE(knee, 0);
  for (int a = 0; a < mo->nu; ++a) {
    for (int k = 0; k < mjNGAIN; ++k) {
      EXPECT_EQ(mo->actuator_gainprm[mjNGAIN * a + k],
                a == knee ? 0.0 : mi->actuator_gainprm[mjNGAIN * a + k])
          << "actuator " << a;
    }
    for (int k = 0; k < mjNBIAS; ++k) {
      EXPECT_EQ(mo->actuator_biasprm[mjNBIAS * a + k],
                a == knee ? 0.0 : mi->actuator_biasprm[mjNBIAS * a + k]);
    }
  }
  // a gait that walks: without any actuator the robot goes nowhere
  MjcfEvaluator e(intact);
  const auto [best, best_genome] = best_random_grid_controller(e, 60, 7);
  ASSERT_GT(best, 0.2);
  for (const auto& s : config.signals) {
    for (const auto& a : s.actuators) {
      config.unpowered_actuators.push_back(a);
    }
  }
  const MjcfModel limp(config);
  MjcfEvaluator el(limp);
  const auto t = el.run(best_genome);
  ASSERT_TRUE(t.valid) << t.reason;
  EXPECT_LT(std::abs(t.fitness), 0.05) << "intact the gait walks " << best << " m";
  config.unpowered_actuators = {"fl_hipp"};
  EXPECT_THAT([&] { const MjcfModel r(config); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("unknown actuator 'fl_hipp'")));
}

TEST(MjcfEvaluatorTest, SlopeTiltsGravityBackAlongTheForwardAxis) {
  auto config = quadruped_config();
  const MjcfModel flat(config);
  const double* g0 = flat.model().get()->opt.gravity;
  const double g = std::sqrt(g0[0] * g0[0] + g0[1] * g0[1] + g0[2] * g0[2]);
  config.slope_rad = 0.2;  // uphill along +x
  const MjcfModel up(config);
  const double* gu = up.model().get()->opt.gravity;
  EXPECT_NEAR(gu[0], -g * std::sin(0.2), 1e-12);
  EXPECT_NEAR(gu[1], 0.0, 1e-12);
  EXPECT_NEAR(gu[2], -g * std::cos(0.2), 1e-12);
  config.forward_axis = {0.0, 2.0, 0.0};  // not normalised: only its direction counts
  config.slope_rad = -0.1;
  const MjcfModel down(config);
  const double* gd = down.model().get()->opt.gravity;
  EXPECT_NEAR(gd[0], 0.0, 1e-12);
  EXPECT_NEAR(gd[1], g * std::sin(0.1), 1e-12) << "downhill: gravity pulls forward";
  EXPECT_NEAR(gd[2], -g * std::cos(0.1), 1e-12);
  // standing still (alpha = 0) on a steep slope the robot slides or tips back, not forward
  config.forward_axis = {1.0, 0.0, 0.0};
  config.slope_rad = 0.5;
  const MjcfModel steep(config);
  MjcfEvaluator e(steep);
  std::vector<double> still(24, 0.5);
  for (std::size_t k = 0; k < 8; ++k) {
    still[3 * k] = 0.0;
  }
  const auto t = e.run(still);
  ASSERT_TRUE(t.valid) << t.reason;
  EXPECT_LE(t.fitness, 0.0);
  config.slope_rad = 1.0;
  EXPECT_THAT([&] { const MjcfModel r(config); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("expected within +-pi/4")));
}

}  // namespace
}  // namespace ite::robots::mjcf
