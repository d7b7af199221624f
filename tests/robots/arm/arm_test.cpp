// The arm's kinematics and damage models against hand-computed poses.
#include "ite/robots/arm/arm.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite::robots::arm {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kTolerance = 1e-12;      // closed forms, a few roundings
constexpr double kReachTolerance = 1e-3;  // the numerical closest-point search, m

JointAngles all(double a) {
  JointAngles angles{};
  angles.fill(a);
  return angles;
}

TEST(ArmKinematicsTest, ZeroPosePointsAlongPlusYWithTheFullLength) {
  const Point p = end_effector(all(0.0));
  EXPECT_NEAR(p.x_m, 0.0, kTolerance);
  EXPECT_NEAR(p.y_m, 0.62, kTolerance);
}

TEST(ArmKinematicsTest, BaseJointAtPlusNinetyDegreesPointsAlongMinusX) {
  JointAngles a = all(0.0);
  a[0] = kPi / 2;  // counter-clockwise from +y
  const Point p = end_effector(a);
  EXPECT_NEAR(p.x_m, -0.62, kTolerance);
  EXPECT_NEAR(p.y_m, 0.0, kTolerance);
}

TEST(ArmKinematicsTest, HandComputedElbowPoses) {
  // joint 0 at +90 and joint 4 at -90: four links along -x, then four along +y
  JointAngles a = all(0.0);
  a[0] = kPi / 2;
  a[4] = -kPi / 2;
  Point p = end_effector(a);
  EXPECT_NEAR(p.x_m, -0.31, kTolerance);
  EXPECT_NEAR(p.y_m, 0.31, kTolerance);
  // joint 7 alone at -90: seven links up, the last one along +x
  a = all(0.0);
  a[7] = -kPi / 2;
  p = end_effector(a);
  EXPECT_NEAR(p.x_m, 0.0775, kTolerance);
  EXPECT_NEAR(p.y_m, 7 * 0.0775, kTolerance);
  // every joint at +45 degrees: the headings 45, 90, ..., 360 degrees close a regular octagon
  p = end_effector(all(kPi / 4));
  EXPECT_NEAR(p.x_m, 0.0, kTolerance);
  EXPECT_NEAR(p.y_m, 0.0, kTolerance);
  // joint 1 at -90 and joint 2 at +90: up one link, right one link, then six links up
  a = all(0.0);
  a[1] = -kPi / 2;
  a[2] = kPi / 2;
  p = end_effector(a);
  EXPECT_NEAR(p.x_m, 0.0775, kTolerance);
  EXPECT_NEAR(p.y_m, 7 * 0.0775, kTolerance);
}

TEST(ArmKinematicsTest, JointPositionsAreOneLinkApart) {
  JointAngles a{0.3, -1.2, 0.7, 1.5, -0.4, 0.0, -1.5, 0.9};
  const auto points = joint_positions(a);
  EXPECT_EQ(points.front(), (Point{0.0, 0.0}));
  for (std::size_t k = 1; k < points.size(); ++k) {
    EXPECT_NEAR(distance(points[k], points[k - 1]), kLinkLengthM, kTolerance);
  }
  EXPECT_EQ(points.back(), end_effector(a));
}

TEST(ArmKinematicsTest, GenomeMapsLinearlyOntoTheJointRange) {
  const std::vector<double> genome{0.0, 1.0, 0.5, 0.25, 0.75, 0.5, 0.5, 0.5};
  const JointAngles a = angles_of_genome(genome);
  EXPECT_DOUBLE_EQ(a[0], -kPi / 2);
  EXPECT_DOUBLE_EQ(a[1], kPi / 2);
  EXPECT_DOUBLE_EQ(a[2], 0.0);
  EXPECT_DOUBLE_EQ(a[3], -kPi / 4);
  EXPECT_DOUBLE_EQ(a[4], kPi / 4);
  EXPECT_THAT([] { (void)angles_of_genome(std::vector<double>(7, 0.5)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("7 values, expected 8")));
  EXPECT_THAT(
      [] {
        (void)angles_of_genome(std::vector<double>{0.5, 0.5, 1.5, 0, 0, 0, 0, 0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("genome[2] = 1.5")));
}

TEST(ArmKinematicsTest, AngleVarianceIsThePopulationVariance) {
  EXPECT_NEAR(angle_variance(all(0.7)), 0.0, kTolerance);
  JointAngles a = all(0.0);
  a[3] = 0.8;  // mean 0.1: (0.7^2 + 7 * 0.1^2) / 8 = 0.07
  EXPECT_NEAR(angle_variance(a), 0.07, kTolerance);
  const JointAngles alternating{1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0};
  EXPECT_NEAR(angle_variance(alternating), 1.0, kTolerance);
}

TEST(ArmDamageTest, StuckJointIgnoresItsCommand) {
  const Damage d = parse_damages({"stuck:3"});
  for (const double command : {-kPi / 2, -0.3, 0.0, 1.1, kPi / 2}) {
    JointAngles c = all(0.2);
    c[3] = command;
    const JointAngles actual = d.apply(c);
    EXPECT_DOUBLE_EQ(actual[3], kPi / 4);
    for (int j = 0; j < kNumJoints; ++j) {
      if (j != 3) {
        EXPECT_EQ(actual[static_cast<std::size_t>(j)], 0.2);
      }
    }
  }
  const Damage custom = parse_damages({"stuck:0:-30"});
  EXPECT_DOUBLE_EQ(custom.apply(all(0.0))[0], -kPi / 6);
}

TEST(ArmDamageTest, OffsetAddsToTheCommandWithinTheJointRange) {
  const Damage d = parse_damages({"offset:2"});
  JointAngles c = all(0.0);
  c[2] = -0.5;
  EXPECT_DOUBLE_EQ(d.apply(c)[2], -0.5 + kPi / 4);
  c[2] = kPi / 2;  // saturates at the +90 degree stop
  EXPECT_DOUBLE_EQ(d.apply(c)[2], kPi / 2);
  const Damage negative = parse_damages({"offset:2:-45"});
  c[2] = -kPi / 2;
  EXPECT_DOUBLE_EQ(negative.apply(c)[2], -kPi / 2);
  c[2] = kPi / 2;
  EXPECT_DOUBLE_EQ(negative.apply(c)[2], kPi / 4);
}

TEST(ArmDamageTest, StuckBaseJointMovesTheWholeArm) {
  // stuck:0 at 45 degrees with the rest straight: the arm points up-left at 45 degrees
  const Point p = end_effector(parse_damages({"stuck:0"}).apply(all(0.0)));
  EXPECT_NEAR(p.x_m, -0.62 / std::sqrt(2.0), kTolerance);
  EXPECT_NEAR(p.y_m, 0.62 / std::sqrt(2.0), kTolerance);
}

TEST(ArmDamageTest, ParsesCombinationsAndRoundTripsTheText) {
  const Damage d = parse_damages({"stuck:2,offset:5", "offset:4:30"});
  ASSERT_EQ(d.joints.size(), 3U);
  EXPECT_EQ(d.joints[0], (JointDamage{JointDamage::Kind::kStuck, 2, 45.0}));
  EXPECT_EQ(d.joints[1], (JointDamage{JointDamage::Kind::kOffset, 5, 45.0}));
  EXPECT_EQ(d.joints[2], (JointDamage{JointDamage::Kind::kOffset, 4, 30.0}));
  EXPECT_EQ(d.to_string(), "stuck:2:45,offset:5:45,offset:4:30");
  EXPECT_EQ(parse_damages({d.to_string()}).joints, d.joints);
  EXPECT_TRUE(parse_damages({}).empty());
  EXPECT_TRUE(parse_damages({"intact"}).empty());
  EXPECT_EQ(parse_damages({}).to_string(), "intact");
}

TEST(ArmDamageTest, BadFlagsNameTheValueAndTheExpectation) {
  EXPECT_THAT(
      [] { (void)parse_damages({"broken:2"}); },
      ThrowsMessage<ConfigError>(HasSubstr("--damage 'broken:2': unknown damage 'broken'")));
  EXPECT_THAT([] { (void)parse_damages({"stuck:8"}); },
              ThrowsMessage<ConfigError>(HasSubstr("joint '8' is not in 0..7")));
  EXPECT_THAT([] { (void)parse_damages({"offset:-1"}); },
              ThrowsMessage<ConfigError>(HasSubstr("joint '-1' is not in 0..7")));
  EXPECT_THAT([] { (void)parse_damages({"stuck"}); },
              ThrowsMessage<ConfigError>(HasSubstr("expected stuck:J[:DEG] or offset:J[:DEG]")));
  EXPECT_THAT([] { (void)parse_damages({"stuck:2:abc"}); },
              ThrowsMessage<ConfigError>(HasSubstr("angle 'abc' is not a number of degrees")));
  EXPECT_THAT([] { (void)parse_damages({"stuck:2:100"}); },
              ThrowsMessage<ConfigError>(HasSubstr("angle = 100 degrees, expected in [-90, 90]")));
  EXPECT_THAT(
      [] {
        (void)parse_damages({"stuck:2", "offset:2"});
      },
      ThrowsMessage<ConfigError>(HasSubstr("joint 2 is damaged twice")));
  EXPECT_THAT([] { (void)parse_damages({"stuck:2,"}); },
              ThrowsMessage<ConfigError>(HasSubstr("an empty damage")));
}

TEST(ArmDamageTest, PaperSetHasTheFourteenConditionsOfExtendedDataFig7b) {
  const std::vector<DamageCondition> set = paper_damage_set();
  const std::vector<std::string> expected{
      "stuck:5",          "stuck:4",          "stuck:3",          "stuck:2",
      "offset:5",         "offset:4",         "offset:3",         "offset:2",
      "stuck:2,offset:5", "stuck:2,offset:4", "stuck:2,offset:3", "stuck:5,offset:2",
      "stuck:4,offset:2", "stuck:3,offset:2"};
  ASSERT_EQ(set.size(), expected.size());
  for (std::size_t k = 0; k < set.size(); ++k) {
    EXPECT_EQ(set[k].name, expected[k]);
    // the name is a valid --damage value giving the same damage
    EXPECT_EQ(parse_damages({set[k].name}).joints, set[k].damage.joints);
    for (const JointDamage& j : set[k].damage.joints) {
      EXPECT_EQ(j.angle_deg, 45.0);
    }
  }
}

TEST(ArmReachTest, FindsAReachablePointAndRejectsAnUnreachableOne) {
  const JointAngles a{0.3, -1.2, 0.7, 1.5, -0.4, 0.0, -1.5, 0.9};
  const Point target = end_effector(a);
  EXPECT_LT(closest_reachable(target).distance_m, kReachTolerance);
  EXPECT_NO_THROW(check_reachable(target));
  // straight down at 0.6 m: the first link points up (joint 0 within +-90), and the arm would
  // need to turn back through 180 degrees while keeping 0.6 of its 0.62 m
  EXPECT_GT(closest_reachable(Point{0.0, -0.6}).distance_m, 0.05);
  EXPECT_THAT(
      [] {
        check_reachable(Point{0.0, -0.6});
      },
      ThrowsMessage<ConfigError>(HasSubstr("--target 0,-0.6: out of reach")));
  EXPECT_THAT(
      [] {
        check_reachable(Point{0.5, 0.5});
      },
      ThrowsMessage<ConfigError>(HasSubstr("0.707 m from the base; the arm is 0.62 m")));
}

TEST(ArmReachTest, DamagedReachIsWithinTheIntactReach) {
  // a stuck base joint at 45 degrees: +x at full length is no longer reachable
  const Damage stuck0 = parse_damages({"stuck:0"});
  EXPECT_LT(closest_reachable(Point{0.6, 0.1}).distance_m, kReachTolerance);
  EXPECT_GT(closest_reachable(Point{0.6, 0.1}, stuck0).distance_m, 0.1);
}

TEST(ArmTargetTest, ParsesXYAndNamesBadValues) {
  EXPECT_EQ(parse_target("0.3,0.4"), (Point{0.3, 0.4}));
  EXPECT_EQ(parse_target(" -0.1 , 0.2 "), (Point{-0.1, 0.2}));
  EXPECT_THAT([] { (void)parse_target("0.3"); },
              ThrowsMessage<ConfigError>(HasSubstr("--target '0.3': expected two numbers X,Y")));
  EXPECT_THAT([] { (void)parse_target("a,b"); },
              ThrowsMessage<ConfigError>(HasSubstr("--target 'a,b'")));
}

}  // namespace
}  // namespace ite::robots::arm
