#include "ite/sim/ode/ode_plant.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/ode/engine_guard.hpp"
#include "ite/sim/settle.hpp"

namespace ite::sim::ode {
namespace {

RobotModel hexapod() {
  return robots::hexapod::build_model(robots::hexapod::HexapodParams{}, {});
}

TEST(OdePlantTest, RobotFallsSettlesAndRestsOnItsFeet) {
  const RobotModel model = hexapod();
  auto plant = make_ode_plant(model, WorldConfig{});
  const double z0 = plant->base_position().z();
  const SettleResult s = settle(*plant, SettleConfig{});
  ASSERT_TRUE(s.step.ok) << s.step.error;
  EXPECT_TRUE(s.at_rest);
  EXPECT_LT(plant->base_position().z(), z0 - 0.05) << "it dropped onto the ground";
  EXPECT_GT(plant->base_position().z(), 0.1) << "standing on its legs";
  EXPECT_LT(plant->base_linear_velocity().norm(), 0.05);
  for (int leg = 0; leg < 6; ++leg) {
    EXPECT_TRUE(plant->foot_in_contact(leg)) << leg;
  }
  EXPECT_FALSE(plant->flags().base_touched_ground);
  EXPECT_FALSE(plant->flags().limbs_collided);
  EXPECT_EQ(plant->num_warnings(), 0);
}

TEST(OdePlantTest, ResetReturnsToTheCapturedStateAndRolloutsAreBitwiseDeterministic) {
  const RobotModel model = hexapod();
  auto plant = make_ode_plant(model, WorldConfig{});
  ASSERT_TRUE(settle(*plant, SettleConfig{}).step.ok);
  plant->capture_initial_state();
  const Eigen::Vector3d start = plant->base_position();
  const auto rollout = [&] {
    plant->reset();
    EXPECT_EQ(plant->base_position(), start);
    std::vector<double> targets(18, 0.0);
    std::vector<Eigen::Vector3d> path;
    for (int k = 0; k < 100; ++k) {
      for (std::size_t j = 0; j < targets.size(); ++j) {
        targets[j] = 0.3 * std::sin(0.1 * k + static_cast<double>(j));
      }
      plant->set_targets(targets);
      EXPECT_TRUE(plant->step(0.015).ok);
      path.push_back(plant->base_position());
    }
    return path;
  };
  const auto a = rollout();
  const auto b = rollout();
  EXPECT_EQ(a, b);
  EXPECT_GT((a.back() - start).norm(), 1e-3) << "the robot moved";
}

TEST(OdePlantTest, TheCopyStartsAtRestAndItsServosKeepTheConstructionPoseZero) {
  const RobotModel model = hexapod();
  auto plant = make_ode_plant(model, WorldConfig{});
  // capture while landing: the bodies move, and the joints have sagged from the construction pose
  std::vector<double> targets(18, 0.0);
  plant->set_targets(targets);
  for (int k = 0; k < 200; ++k) {
    ASSERT_TRUE(plant->step(0.001).ok);
  }
  ASSERT_GT(plant->base_linear_velocity().norm(), 1e-3) << "still moving";
  plant->capture_initial_state();
  const Eigen::Vector3d captured = plant->base_position();
  // what the original's servos read at their next step: ODE's angle from the last step,
  // relative to the construction pose
  ASSERT_TRUE(plant->step(0.001).ok);
  std::vector<double> reading(18);
  for (int j = 0; j < 18; ++j) {
    reading[static_cast<std::size_t>(j)] = plant->joint_angle(j);
  }
  plant->reset();
  // the 2015 clone copied positions, orientations and masses only
  EXPECT_EQ(plant->base_position(), captured);
  EXPECT_EQ(plant->base_linear_velocity(), Eigen::Vector3d::Zero());
  EXPECT_EQ(plant->base_angular_velocity(), Eigen::Vector3d::Zero());
  // the copy's first step is commanded from the original's last reading: its servos read angles
  // relative to the construction pose, not zero at the captured pose
  plant->set_targets(targets);
  ASSERT_TRUE(plant->step(0.001).ok);
  double sag = 0.0;
  for (int j = 0; j < 18; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    EXPECT_NEAR(plant->joint_angle(j), reading[jj], 1e-12) << "joint " << j;
    sag = std::max(sag, std::abs(reading[jj]));
  }
  EXPECT_GT(sag, 1e-4) << "the joints had moved away from the construction pose";
}

TEST(OdePlantTest, ServoTracksItsTarget) {
  const RobotModel model = hexapod();
  auto plant = make_ode_plant(model, WorldConfig{});
  ASSERT_TRUE(settle(*plant, SettleConfig{}).step.ok);
  std::vector<double> targets(18, 0.0);
  targets[0] = 0.3;  // hip of leg 0
  plant->set_targets(targets);
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE(plant->step(0.015).ok);
  }
  // velocity-limited at 6.28 rad/s, then proportional: it gets there within 1.5 s
  EXPECT_NEAR(plant->joint_angle(0), 0.3, 0.02);
}

TEST(OdePlantTest, GuardTurnsAnOdeAssertionIntoAnErrorAndTheProcessGoesOn) {
  init_engine();
  const GuardResult r = run_guarded(
      [](void*) {
        dVector3 zero = {0.0, 0.0, 0.0};
        dNormalize3(zero);  // ODE asserts on a zero vector
      },
      nullptr);
  EXPECT_FALSE(r.ok);
  EXPECT_THAT(r.error, testing::HasSubstr("ODE"));
  const GuardResult fine = run_guarded([](void*) {}, nullptr);
  EXPECT_TRUE(fine.ok);
  // and a plant still works afterwards, also on another thread
  std::thread t([] {
    const RobotModel model = hexapod();
    auto plant = make_ode_plant(model, WorldConfig{});
    EXPECT_TRUE(plant->step(0.001).ok);
  });
  t.join();
}

TEST(OdePlantTest, InvalidWorldConfigIsAConfigError) {
  const RobotModel model = hexapod();
  WorldConfig c;
  c.max_contacts_per_pair = 0;
  EXPECT_THAT([&] { (void)make_ode_plant(model, c); },
              testing::ThrowsMessage<ConfigError>(testing::HasSubstr("max_contacts_per_pair")));
}

// the servo law of both backends: omega = clip(16 (target - angle), +-6.28), 0 below 1e-5 rad/s
TEST(ServoLawTest, VelocityCommandIsProportionalClippedAndHasADeadBand) {
  const ServoConfig servo;  // gain 16 /s, 6.28 rad/s, dead band 1e-5 rad/s
  EXPECT_DOUBLE_EQ(servo.velocity_command(0.25, 0.125), 2.0);
  EXPECT_DOUBLE_EQ(servo.velocity_command(-0.25, 0.0), -4.0);
  EXPECT_EQ(servo.velocity_command(1.0, 0.0), 6.28);
  EXPECT_EQ(servo.velocity_command(-1.0, 0.0), -6.28);
  EXPECT_EQ(servo.velocity_command(0.5e-6, 0.0), 0.0);  // 8e-6 rad/s: in the dead band
  EXPECT_DOUBLE_EQ(servo.velocity_command(1e-6, 0.0), 1.6e-5);
  EXPECT_EQ(servo.velocity_command(0.0, std::nan("")), 0.0);
}

TEST(OdePlantTest, InvalidModelIsRejectedBeforeOdeSeesIt) {
  RobotModel model = hexapod();
  model.bodies[3].mass_kg = -1.0;
  EXPECT_THAT([&] { (void)make_ode_plant(model, WorldConfig{}); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("mass")));
}

}  // namespace
}  // namespace ite::sim::ode

namespace ite::sim::ode {
namespace {

TEST(OdePlantTest, HashAndSimpleSpacesGiveBitwiseIdenticalRollouts) {
  const RobotModel model = hexapod();
  const auto rollout = [&](WorldConfig::Space space) {
    WorldConfig c;
    c.space = space;
    auto plant = make_ode_plant(model, c);
    EXPECT_TRUE(settle(*plant, SettleConfig{}).step.ok);
    std::vector<double> targets(18, 0.0);
    std::vector<Eigen::Vector3d> path;
    for (int k = 0; k < 200; ++k) {
      for (std::size_t j = 0; j < targets.size(); ++j) {
        targets[j] = 0.4 * std::sin(0.07 * k + 1.3 * static_cast<double>(j));
      }
      plant->set_targets(targets);
      EXPECT_TRUE(plant->step(0.015).ok);
      path.push_back(plant->base_position());
    }
    return path;
  };
  EXPECT_EQ(rollout(WorldConfig::Space::kSimple), rollout(WorldConfig::Space::kHash));
}

}  // namespace
}  // namespace ite::sim::ode
