#include "ite/robots/hexapod/model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/damage.hpp"

namespace ite::robots::hexapod {
namespace {

constexpr double kTol = 1e-12;

const sim::Body& body_named(const sim::RobotModel& m, const std::string& name) {
  for (const sim::Body& b : m.bodies) {
    if (b.name == name) {
      return b;
    }
  }
  throw std::runtime_error("no body " + name);
}

TEST(HexapodModelTest, IntactRobotHasThePapersMassesBodiesAndJoints) {
  const sim::RobotModel m = build_model(HexapodParams{}, Damage{});
  EXPECT_NEAR(m.total_mass_kg(), 3.16, kTol);
  EXPECT_EQ(m.bodies.size(), 1u + 6u * 3u);
  EXPECT_EQ(m.joints.size(), 18u);
  EXPECT_EQ(m.num_channels, 18);
  // the body centre at z = 0.1 + tibia length + 0.01
  EXPECT_NEAR(m.bodies[0].position_m.z(), 0.1 + 0.145 + 0.01, kTol);
  for (const sim::Joint& j : m.joints) {
    EXPECT_NEAR(j.lower_rad, -M_PI / 2, kTol);
    EXPECT_NEAR(j.upper_rad, M_PI / 2, kTol);
    EXPECT_TRUE(j.powered);
  }
}

TEST(HexapodModelTest, LegGeometryFollowsTheAttachmentAngles) {
  const HexapodParams p;
  const sim::RobotModel m = build_model(p, Damage{});
  for (int leg = 0; leg < 6; ++leg) {
    const double a = p.mounts[static_cast<std::size_t>(leg)].angle_rad;
    const Eigen::Vector3d radial(std::sin(a), std::cos(a), 0.0);
    const Eigen::Vector3d attach(p.mounts[static_cast<std::size_t>(leg)].x_m,
                                 p.mounts[static_cast<std::size_t>(leg)].y_m,
                                 m.bodies[0].position_m.z());
    const sim::Body& tibia = body_named(m, "tibia" + std::to_string(leg));
    // the tibia hangs vertically from the femur's end, 0.06 + 0.085 m out along the radial line
    const Eigen::Vector3d top = attach + 0.145 * radial;
    EXPECT_NEAR((tibia.position_m - (top - Eigen::Vector3d(0, 0, 0.0725))).norm(), 0.0, kTol);
    EXPECT_TRUE(tibia.is_foot);
    EXPECT_EQ(tibia.limb_index, leg);
    // the tibia's lowest point is 1 cm above z = 0.1 (the drop height)
    EXPECT_NEAR(tibia.position_m.z() - 0.0725, 0.11, kTol);
    const auto& hip = m.joints[static_cast<std::size_t>(3 * leg)];
    const auto& knee = m.joints[static_cast<std::size_t>(3 * leg + 1)];
    EXPECT_NEAR((hip.axis - Eigen::Vector3d::UnitZ()).norm(), 0.0, kTol);
    EXPECT_NEAR((knee.axis - Eigen::Vector3d(std::cos(a), -std::sin(a), 0)).norm(), 0.0, kTol);
    EXPECT_NEAR(knee.axis.dot(radial), 0.0, kTol);
    EXPECT_NEAR((hip.anchor_m - attach).norm(), 0.0, kTol);
    EXPECT_EQ(knee.channel, 3 * leg + 1);
  }
}

TEST(HexapodModelTest, MissingLegIsNotBuilt) {
  const sim::RobotModel m = build_model(HexapodParams{}, parse_damages({"missing:3"}));
  EXPECT_EQ(m.bodies.size(), 16u);
  EXPECT_EQ(m.joints.size(), 15u);
  EXPECT_NEAR(m.total_mass_kg(), 3.16 - 0.26, kTol);
  for (const sim::Joint& j : m.joints) {
    EXPECT_NE(j.channel / 3, 3);
  }
  const sim::RobotModel two = build_model(HexapodParams{}, parse_damages({"missing:1,missing:4"}));
  EXPECT_EQ(two.bodies.size(), 13u);
}

TEST(HexapodModelTest, ShortenedUnpoweredAndRepairedLegsChangeOnlyThatLeg) {
  const sim::RobotModel intact = build_model(HexapodParams{}, Damage{});
  const sim::RobotModel shortened = build_model(HexapodParams{}, parse_damages({"shortened:2"}));
  const sim::Body& t2 = body_named(shortened, "tibia2");
  EXPECT_NEAR(t2.shape.total_length_m, 0.0725, kTol);
  EXPECT_NEAR(t2.mass_kg, 0.03, kTol);
  // the top stays at the knee line
  EXPECT_NEAR(t2.position_m.z() + 0.5 * t2.shape.total_length_m,
              body_named(intact, "tibia2").position_m.z() + 0.0725, kTol);
  EXPECT_NEAR(body_named(shortened, "tibia1").shape.total_length_m, 0.145, kTol);
  const sim::RobotModel very_short =
      build_model(HexapodParams{}, parse_damages({"shortened:2:0.2"}));
  const sim::Body& tiny = body_named(very_short, "tibia2");
  EXPECT_LE(2.0 * tiny.shape.radius_m, tiny.shape.total_length_m + kTol);

  const sim::RobotModel unpowered = build_model(HexapodParams{}, parse_damages({"unpowered:4"}));
  for (const sim::Joint& j : unpowered.joints) {
    EXPECT_EQ(j.powered, j.channel / 3 != 4) << j.name;
  }
  const sim::RobotModel repaired = build_model(HexapodParams{}, parse_damages({"repaired:0"}));
  const sim::Body& r0 = body_named(repaired, "tibia0");
  EXPECT_NEAR(r0.shape.total_length_m, 0.145 - kRepairedTibiaShorteningM, kTol);
  EXPECT_NEAR(r0.shape.radius_m, kRepairedTipRadiusM, kTol);
  EXPECT_NEAR(r0.friction, kRepairedTipFriction, kTol);
  EXPECT_NEAR(body_named(repaired, "tibia1").friction, 0.8, kTol);
}

}  // namespace
}  // namespace ite::robots::hexapod
