#include "ite/robots/hexapod/descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/sim/ode/ode_plant.hpp"

namespace ite::robots::hexapod {
namespace {

using testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-9;
// sample quantisation of piecewise quantities (one 0.015 s step of motion)
constexpr double kSamplingTol = 0.01;
// the simulated tibia against forward kinematics: the joint angles are read in single
// precision and the heavy trunk turns a little under the leg's reaction torques
constexpr double kSimulatedTibiaTolRad = 2e-3;
constexpr double kSimulatedTibiaAtRestTolRad = 2e-4;

const std::vector<std::string> kNamed = {
    "duty",      "orientation",  "displacement", "energy_total", "energy_relative", "deviation",
    "grf_total", "grf_relative", "leg_pitch",    "leg_roll",     "leg_yaw"};

/// samples every dt from t = dt while t - dt < duration (334 in 5 s, as the evaluator takes):
/// body at rest, level, facing +y; joints at 0; no contact, no force
Telemetry still_telemetry(const EvalConfig& config) {
  const auto n = static_cast<std::size_t>(std::ceil(config.duration_s / config.dt_s - 1e-9));
  Telemetry t;
  for (std::size_t i = 0; i < n; ++i) {
    t.time_s.push_back(static_cast<double>(i + 1) * config.dt_s);
    t.base_position_m.emplace_back(0.0, 0.0, 0.15);
    t.base_orientation.push_back(Eigen::Quaterniond::Identity());
    t.base_linear_velocity_m_s.emplace_back(Eigen::Vector3d::Zero());
    t.base_angular_velocity_rad_s.emplace_back(Eigen::Vector3d::Zero());
    t.joint_angle_rad.push_back({});
    t.joint_velocity_rad_s.push_back({});
    t.joint_torque_nm.push_back({});
    t.foot_contact.push_back({});
    std::array<Eigen::Vector3d, kNumLegs> zero;
    zero.fill(Eigen::Vector3d::Zero());
    t.foot_force_n.push_back(zero);
  }
  return t;
}

Eigen::Quaterniond rotation(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis.normalized()));
}

Eigen::Quaterniond zxy(double yaw, double pitch, double roll) {
  return rotation(Eigen::Vector3d::UnitZ(), yaw) * rotation(Eigen::Vector3d::UnitX(), pitch)
         * rotation(Eigen::Vector3d::UnitY(), roll);
}

std::vector<double> compute(const std::string& name,
                            const Telemetry& t,
                            const EvalConfig& config = EvalConfig{}) {
  return compute_descriptor(name, t, TrialResult{}, config);
}

/// the recorded time over the nominal duration (334 x 0.015 / 5 = 1.002)
double recorded_fraction(const Telemetry& t, const EvalConfig& config) {
  return static_cast<double>(t.time_s.size()) * config.dt_s / config.duration_s;
}

void expect_all_near(const std::vector<double>& actual,
                     const std::vector<double>& expected,
                     double tol,
                     const std::string& what = "") {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (std::size_t k = 0; k < actual.size(); ++k) {
    EXPECT_NEAR(actual[k], expected[k], tol) << what << " component " << k;
  }
}

// ---- registry ----

TEST(HexapodDescriptorTest, RegistryListsTheNamedDescriptorsAndTheRandomPattern) {
  std::vector<std::string> expected = kNamed;
  expected.emplace_back("random:SEED");
  EXPECT_EQ(descriptor_names(), expected);
  const std::vector<std::string> all = all_component_names();
  EXPECT_EQ(all.size(), 66u);
  EXPECT_EQ(std::set<std::string>(all.begin(), all.end()).size(), 66u);
  EXPECT_EQ(all.front(), "duty.leg0");
  EXPECT_EQ(all.back(), "leg_yaw.leg5");
}

TEST(HexapodDescriptorTest, EverySpecIsSixDimensionalWithAFiveCellRoundGridOnTheUnitBox) {
  for (const std::string& name : kNamed) {
    const DescriptorSpec spec = descriptor_spec(name);
    EXPECT_EQ(spec.name, name);
    EXPECT_EQ(spec.dims, 6) << name;
    ASSERT_EQ(spec.component_names.size(), 6u) << name;
    for (const std::string& c : spec.component_names) {
      EXPECT_THAT(c, testing::StartsWith(name + ".")) << name;
    }
    EXPECT_FALSE(spec.description.empty()) << name;
    EXPECT_EQ(spec.grid.cells_per_dim, std::vector<int>(6, 5)) << name;
    EXPECT_EQ(spec.grid.lower, std::vector<double>(6, 0.0)) << name;
    EXPECT_EQ(spec.grid.upper, std::vector<double>(6, 1.0)) << name;
    EXPECT_EQ(spec.grid.binning, qd::BinningMode::kRound) << name;
    EXPECT_EQ(qd::Grid(spec.grid).num_cells(), 15625) << name;
  }
  // the duty factor's grid is the paper's map
  EXPECT_EQ(descriptor_spec("duty").grid.cells_per_dim,
            qd::Grid::hexapod_duty().config().cells_per_dim);
}

TEST(HexapodDescriptorTest, UnknownNamesGiveAConfigErrorListingTheValidNames) {
  const Telemetry t;
  for (const std::string bad : {"energy", "Duty", "", "random", "random:", "random:x", "random:-1",
                                "random:12a", "random:99999999999999999999"}) {
    try {
      (void)descriptor_spec(bad);
      ADD_FAILURE() << "no error for \"" << bad << "\"";
    } catch (const ConfigError& e) {
      EXPECT_THAT(e.what(), HasSubstr("\"" + bad + "\""));
      EXPECT_THAT(e.what(), HasSubstr("energy_total"));
      EXPECT_THAT(e.what(), HasSubstr("leg_yaw"));
      EXPECT_THAT(e.what(), HasSubstr("random:SEED"));
    }
    EXPECT_THROW((void)needs_telemetry(bad), ConfigError) << bad;
    EXPECT_THROW((void)compute_descriptor(bad, t, TrialResult{}, EvalConfig{}), ConfigError) << bad;
  }
}

TEST(HexapodDescriptorTest, OnlyTheDutyFactorIsComputedWithoutTelemetry) {
  EXPECT_FALSE(needs_telemetry("duty"));
  for (std::size_t k = 1; k < kNamed.size(); ++k) {
    EXPECT_TRUE(needs_telemetry(kNamed[k])) << kNamed[k];
  }
  TrialResult r;
  r.duty_factors = {0.1, 0.2, 0.3, 0.4, 0.5, 0.99};
  EXPECT_EQ(compute_descriptor("duty", Telemetry{}, r, EvalConfig{}),
            (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.99}));
  EXPECT_THAT([] { (void)compute("energy_total", Telemetry{}); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("telemetry is empty")));
  Telemetry broken = still_telemetry(EvalConfig{});
  broken.foot_force_n.pop_back();
  EXPECT_THAT([&] { (void)compute("grf_total", broken); },
              testing::ThrowsMessage<std::invalid_argument>(HasSubstr("different length")));
}

TEST(HexapodDescriptorTest, RandomSubsetsAreReproducibleDocumentedAndDifferBetweenSeeds) {
  const std::vector<std::string> all = all_component_names();
  std::set<std::vector<std::string>> distinct;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const std::string name = "random:" + std::to_string(seed);
    const DescriptorSpec a = descriptor_spec(name);
    const DescriptorSpec b = descriptor_spec(name);
    EXPECT_EQ(a.component_names, b.component_names) << name;
    ASSERT_EQ(a.dims, 6);
    // the documented draw: a partial Fisher-Yates shuffle of 0..65 with Rng(seed), sorted
    std::vector<int> pool(66);
    for (int i = 0; i < 66; ++i) {
      pool[static_cast<std::size_t>(i)] = i;
    }
    Rng rng(seed, Rng::Algorithm::kMt19937_64);
    for (std::size_t i = 0; i < 6; ++i) {
      const std::size_t j = i + rng.uniform_int(66 - i);
      std::swap(pool[i], pool[j]);
    }
    std::sort(pool.begin(), pool.begin() + 6);
    std::vector<std::string> expected;
    for (std::size_t i = 0; i < 6; ++i) {
      expected.push_back(all[static_cast<std::size_t>(pool[i])]);
    }
    EXPECT_EQ(a.component_names, expected) << name;
    EXPECT_EQ(qd::Grid(a.grid).num_cells(), 15625);
    EXPECT_THAT(a.description, HasSubstr(expected.front()));
    distinct.insert(a.component_names);
  }
  EXPECT_GE(distinct.size(), 19u) << "different seeds should pick different subsets";
  // the names are definitions that map files refer to: "random:0" picks these components in
  // every version (the first ite to have it, too), whatever the library's default generator
  EXPECT_EQ(descriptor_spec("random:0").component_names,
            (std::vector<std::string>{"duty.leg0", "orientation.roll_left", "deviation.right1",
                                      "deviation.left2", "grf_relative.leg4", "leg_roll.leg5"}));
  EXPECT_NE(descriptor_spec("random:1").component_names,
            descriptor_spec("random:2").component_names);
  // the largest seed parses
  EXPECT_EQ(descriptor_spec("random:18446744073709551615").dims, 6);
}

// ---- hand-made telemetry with known answers ----

TEST(HexapodDescriptorTest, ConstantTorqueTimesVelocityGivesTheKnownEnergy) {
  const EvalConfig config;
  Telemetry t = still_telemetry(config);
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      t.joint_torque_nm[i][j] = 0.5;  // leg 0: 0.5 N m at 2 rad/s on its 3 joints
      t.joint_velocity_rad_s[i][j] = 2.0;
      t.joint_torque_nm[i][9 + j] = (j == 1) ? -0.25 : 0.25;  // leg 3: half, braking counts
      t.joint_velocity_rad_s[i][9 + j] = 2.0;
    }
  }
  // leg 0 delivers 3 x 1 W for the trial (about 15 J); the scale is a fifth of
  // 3 x 1.5 x 6.28 x 5 J
  const double scale_j = 0.2 * 3.0 * 1.5 * 6.28 * 5.0;
  const double work_j = 3.0 * 1.0 * 5.0 * recorded_fraction(t, config);
  const std::vector<double> total = compute("energy_total", t, config);
  EXPECT_NEAR(total[0], work_j / scale_j, kTol);
  EXPECT_NEAR(total[3], 0.5 * work_j / scale_j, kTol);
  for (std::size_t leg : {1u, 2u, 4u, 5u}) {
    EXPECT_EQ(total[leg], 0.0);
  }
  EXPECT_EQ(compute("energy_relative", t, config),
            (std::vector<double>{1.0, 0.0, 0.0, 0.5, 0.0, 0.0}));
  // a trial with no work at all
  EXPECT_EQ(compute("energy_relative", still_telemetry(config), config),
            std::vector<double>(6, 0.0));
  // more than a fifth of the servos' maximum is clipped to 1
  for (auto& tau : t.joint_torque_nm) {
    tau.fill(1.5);
  }
  for (auto& w : t.joint_velocity_rad_s) {
    w.fill(6.28);
  }
  EXPECT_EQ(compute("energy_total", t, config), std::vector<double>(6, 1.0));
}

TEST(HexapodDescriptorTest, GroundReactionForceIsTheMeanForceOverHalfTheWeight) {
  const EvalConfig config;
  Telemetry t = still_telemetry(config);
  const double weight_n = 3.16 * 9.81;
  for (auto& f : t.foot_force_n) {
    // a tripod carrying the weight, with friction on leg 2 (|(3, 0, 4)| = 5)
    f[0] = {0.0, 0.0, weight_n / 3.0};
    f[2] = Eigen::Vector3d(3.0, 0.0, 4.0) * (weight_n / 3.0 / 5.0);
    f[4] = {0.0, 0.0, weight_n / 6.0};
  }
  const double f = recorded_fraction(t, config);
  const std::vector<double> total = compute("grf_total", t, config);
  EXPECT_NEAR(total[0], f * 2.0 / 3.0, kTol);
  EXPECT_NEAR(total[2], f * 2.0 / 3.0, kTol);
  EXPECT_NEAR(total[4], f * 1.0 / 3.0, kTol);
  EXPECT_EQ(total[1], 0.0);
  const std::vector<double> relative = compute("grf_relative", t, config);
  EXPECT_NEAR(relative[0], 1.0, kTol);
  EXPECT_NEAR(relative[2], 1.0, kTol);
  EXPECT_NEAR(relative[4], 0.5, kTol);
  EXPECT_EQ(relative[5], 0.0);
  // force only half of the time: half the value
  for (std::size_t i = 0; i < t.time_s.size(); i += 2) {
    t.foot_force_n[i][4].setZero();
  }
  EXPECT_NEAR(compute("grf_total", t, config)[4], 1.0 / 6.0, 0.01);
}

TEST(HexapodDescriptorTest, BodyYawingAtAConstantRateGivesTheKnownOrientationFractions) {
  const EvalConfig config;
  Telemetry t = still_telemetry(config);
  const double rate = 0.05;  // rad/s, to the left
  const double threshold = 0.005 * kPi;
  int num_beyond = 0;
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    // the angle relative to the first sample
    const double yaw = rate * (t.time_s[i] - t.time_s[0]);
    t.base_orientation[i] = rotation(Eigen::Vector3d::UnitZ(), yaw + 0.3);  // any start heading
    num_beyond += yaw > threshold ? 1 : 0;
  }
  const auto n = static_cast<double>(t.time_s.size());
  // the yaw passes 0.0157 rad after 0.314 s: about 94 % of the trial
  EXPECT_NEAR(num_beyond / n, 1.0 - (threshold / rate) / 5.0, kSamplingTol);
  const std::vector<double> v = compute("orientation", t, config);
  EXPECT_EQ(v, (std::vector<double>{0.0, 0.0, 0.0, 0.0, num_beyond / n, 0.0}));
  // turning right: the other component
  for (auto& q : t.base_orientation) {
    q = q.conjugate();
  }
  EXPECT_EQ(compute("orientation", t, config),
            (std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0, num_beyond / n}));
}

TEST(HexapodDescriptorTest, OscillatingPitchAndRollGiveTheFractionsOfASine) {
  const EvalConfig config;
  Telemetry t = still_telemetry(config);
  const double amplitude = 0.05;
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    // one cycle per second, starting level (sample 0 at phase 2 pi dt, nearly level)
    const double phase = 2.0 * kPi * (t.time_s[i] - t.time_s[0]);
    t.base_orientation[i] =
        zxy(0.0, amplitude * std::sin(phase), -amplitude * std::cos(phase) + amplitude);
  }
  // a sine of amplitude A spends (pi - 2 asin(d / A)) / (2 pi) of its period above d
  const double threshold = 0.005 * kPi;
  const double above = (kPi - 2.0 * std::asin(threshold / amplitude)) / (2.0 * kPi);
  // roll = A (1 - cos): never negative, above d when cos < 1 - d / A
  const double roll_above = 1.0 - std::acos(1.0 - threshold / amplitude) / kPi;
  const std::vector<double> v = compute("orientation", t, config);
  EXPECT_NEAR(v[0], above, kSamplingTol);       // pitch up
  EXPECT_NEAR(v[1], above, kSamplingTol);       // pitch down
  EXPECT_NEAR(v[2], roll_above, kSamplingTol);  // roll > 0: right side down
  EXPECT_EQ(v[3], 0.0);                         // roll < 0
  EXPECT_EQ(v[4], 0.0);
  EXPECT_EQ(v[5], 0.0);
}

TEST(HexapodDescriptorTest, YawPitchRollInvertsTheZxyComposition) {
  for (const auto& [yaw, pitch, roll] :
       std::vector<std::array<double, 3>>{{0.3, -0.2, 0.1}, {-2.5, 0.7, -1.2}, {1.0, 0.0, 3.0}}) {
    const YawPitchRoll a = yaw_pitch_roll(zxy(yaw, pitch, roll).toRotationMatrix());
    EXPECT_NEAR(a.yaw_rad, yaw, kTol);
    EXPECT_NEAR(a.pitch_rad, pitch, kTol);
    EXPECT_NEAR(a.roll_rad, roll, kTol);
  }
  // the signs: pitch > 0 lifts the front (+y), roll > 0 lowers the right side (+x), yaw > 0
  // turns the front to the left (-x)
  const Eigen::Matrix3d nose_up = zxy(0.0, 0.1, 0.0).toRotationMatrix();
  EXPECT_GT((nose_up * Eigen::Vector3d::UnitY()).z(), 0.0);
  const Eigen::Matrix3d right_down = zxy(0.0, 0.0, 0.1).toRotationMatrix();
  EXPECT_LT((right_down * Eigen::Vector3d::UnitX()).z(), 0.0);
  const Eigen::Matrix3d left = zxy(0.1, 0.0, 0.0).toRotationMatrix();
  EXPECT_LT((left * Eigen::Vector3d::UnitY()).x(), 0.0);
}

TEST(HexapodDescriptorTest, StraightWalkGivesKnownDisplacementAndZeroDeviation) {
  const EvalConfig config;
  for (const Eigen::Vector2d& velocity :
       {Eigen::Vector2d(0.0, 0.15), Eigen::Vector2d(0.06, -0.09), Eigen::Vector2d(-0.2, 0.0)}) {
    Telemetry t = still_telemetry(config);
    for (std::size_t i = 0; i < t.time_s.size(); ++i) {
      t.base_position_m[i].head<2>() = velocity * t.time_s[i];
    }
    // per third: displacement v T / 3 over the scale 0.3 m/s x T / 3
    const double x = 0.5 + velocity.x() / (2.0 * 0.3);
    const double y = 0.5 + velocity.y() / (2.0 * 0.3);
    const std::vector<double> d = compute("displacement", t, config);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(d[2 * k], x, kSamplingTol) << velocity.transpose() << " third " << k;
      EXPECT_NEAR(d[2 * k + 1], y, kSamplingTol) << velocity.transpose() << " third " << k;
    }
    expect_all_near(compute("deviation", t, config), std::vector<double>(6, 0.0), 1e-12,
                    "straight walk");
  }
  // at rest: the centre of every displacement component
  EXPECT_EQ(compute("displacement", still_telemetry(config), config), std::vector<double>(6, 0.5));
  // faster than the scale: clipped
  Telemetry fast = still_telemetry(config);
  for (std::size_t i = 0; i < fast.time_s.size(); ++i) {
    fast.base_position_m[i].y() = 1.0 * fast.time_s[i];
  }
  EXPECT_EQ(compute("displacement", fast, config),
            (std::vector<double>{0.5, 1.0, 0.5, 1.0, 0.5, 1.0}));
}

TEST(HexapodDescriptorTest, AnArcGivesItsDistanceFromTheChordOnOneSide) {
  const EvalConfig config;
  const double bulge_m = 0.02;
  Telemetry t = still_telemetry(config);
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    const double s = t.time_s[i] / config.duration_s;
    // walking forward, bowing out to the right (+x) by bulge sin(pi s)
    t.base_position_m[i].head<2>() = Eigen::Vector2d(bulge_m * std::sin(kPi * s), 0.8 * s);
  }
  // the chord runs from the first to the last sample, nearly along +y
  const double edge = bulge_m * std::sin(kPi / 3.0) / 0.05;
  const std::vector<double> right = compute("deviation", t, config);
  EXPECT_NEAR(right[0], edge, kSamplingTol);
  EXPECT_NEAR(right[2], bulge_m / 0.05, kSamplingTol);
  EXPECT_NEAR(right[4], edge, kSamplingTol);
  EXPECT_NEAR(right[1], 0.0, 1e-12);
  EXPECT_NEAR(right[3], 0.0, 1e-12);
  EXPECT_NEAR(right[5], 0.0, 1e-12);
  // mirrored: to the left
  for (auto& p : t.base_position_m) {
    p.x() = -p.x();
  }
  const std::vector<double> left = compute("deviation", t, config);
  EXPECT_NEAR(left[1], edge, kSamplingTol);
  EXPECT_NEAR(left[3], bulge_m / 0.05, kSamplingTol);
  EXPECT_NEAR(left[0], 0.0, 1e-12);
  // out and back, 1 cm to the right of the start (chord < 5 cm): measured from the line
  // along the start heading (+y)
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    const double s = t.time_s[i] / config.duration_s;
    t.base_position_m[i].head<2>() = Eigen::Vector2d(i == 0 ? 0.0 : 0.01, 0.4 * std::sin(kPi * s));
  }
  expect_all_near(compute("deviation", t, config), {0.2, 0.0, 0.2, 0.0, 0.2, 0.0}, 1e-12,
                  "out and back");
}

TEST(HexapodDescriptorTest, LowerLegAnglesAtTouchDownHaveTheKnownValues) {
  const EvalConfig config;
  Telemetry t = still_telemetry(config);
  const std::size_t n = t.time_s.size();
  const auto set_leg = [&](std::size_t i, std::size_t leg, double hip, double knee, double ankle) {
    t.joint_angle_rad[i][3 * leg] = hip;
    t.joint_angle_rad[i][3 * leg + 1] = knee;
    t.joint_angle_rad[i][3 * leg + 2] = ankle;
  };
  // the contact that appears at sample i describes the state after step i - 1: the body
  // orientation of sample i - 1 and the joint angles of sample i + 1 (the servos read the
  // angle ODE computed during the step before)
  for (std::size_t i = 0; i < n; ++i) {
    const bool down = i >= 10;
    // leg 0: lands at sample 10 with hip 0.1 (turned clockwise): yaw -0.1
    t.foot_contact[i][0] = down;
    set_leg(i, 0, i == 11 ? 0.1 : 0.3, 0.0, 0.0);
    // leg 1 (radial angle pi/2, knee axis -y): knee 0.1 rotates the tibia by +0.1 about +y,
    // the foot moves inwards (-x, to the left): roll +0.1
    t.foot_contact[i][1] = down;
    set_leg(i, 1, 0.0, i == 11 ? 0.1 : -0.3, 0.0);
    // leg 2: lands at sample 20, a straight leg under a body pitched up by 0.05 at sample 19
    t.foot_contact[i][2] = i >= 20;
    // leg 3: lands twice, with hip -0.1 and -0.3: mean yaw +0.2
    t.foot_contact[i][3] = (i >= 10 && i < 50) || i >= 100;
    set_leg(i, 3, i == 11 ? -0.1 : (i == 101 ? -0.3 : 0.0), 0.0, 0.0);
    // leg 4 never touches the ground; leg 5 never lifts: its mean angle while standing
    t.foot_contact[i][5] = true;
    set_leg(i, 5, -0.2, 0.0, 0.0);
  }
  t.base_orientation[19] = rotation(Eigen::Vector3d::UnitX(), 0.05);
  t.base_orientation[20] = rotation(Eigen::Vector3d::UnitX(), 0.3);  // not the touch-down state

  const auto map = [](double angle, double range) { return 0.5 + angle / (2.0 * range); };
  const double yaw_range_rad = 25.0 * kPi / 180.0;
  const std::vector<double> yaw = compute("leg_yaw", t, config);
  const std::vector<double> pitch = compute("leg_pitch", t, config);
  const std::vector<double> roll = compute("leg_roll", t, config);
  EXPECT_NEAR(yaw[0], map(-0.1, yaw_range_rad), 1e-9);
  EXPECT_NEAR(pitch[0], 0.5, 1e-9);
  EXPECT_NEAR(roll[0], 0.5, 1e-9);
  EXPECT_NEAR(yaw[1], 0.5, 1e-9);
  EXPECT_NEAR(pitch[1], 0.5, 1e-9);
  EXPECT_NEAR(roll[1], map(0.1, kPi / 16.0), 1e-9);
  EXPECT_NEAR(pitch[2], map(0.05, kPi / 12.0), 1e-9);
  EXPECT_NEAR(yaw[2], 0.5, 1e-9);
  EXPECT_NEAR(roll[2], 0.5, 1e-9);
  EXPECT_NEAR(yaw[3], map(0.2, yaw_range_rad), 1e-9);
  EXPECT_EQ(yaw[4], 0.0);
  EXPECT_EQ(pitch[4], 0.0);
  EXPECT_EQ(roll[4], 0.0);
  // (two of its samples stand under the pitched body: a small mix of pitch into yaw)
  EXPECT_NEAR(yaw[5], map(0.2, yaw_range_rad), 1e-4);
  // a turned body changes nothing: yaw is measured from the body's heading
  for (auto& q : t.base_orientation) {
    q = rotation(Eigen::Vector3d::UnitZ(), 2.0) * q;
  }
  const std::vector<double> turned = compute("leg_yaw", t, config);
  for (std::size_t leg = 0; leg < 6; ++leg) {
    EXPECT_NEAR(turned[leg], yaw[leg], 1e-9) << leg;
  }
}

// ---- forward kinematics of the tibia ----

TEST(HexapodDescriptorTest, TibiaIsVerticalInTheConstructionPoseAndWithAnkleEqualMinusKnee) {
  const HexapodParams p;
  for (const LegMount& m : p.mounts) {
    EXPECT_NEAR(tibia_orientation(Eigen::Quaterniond::Identity(), m.angle_rad, 0, 0, 0)
                    .angularDistance(Eigen::Quaterniond::Identity()),
                0.0, kTol);
    for (int k = -6; k <= 6; ++k) {
      const double knee = 0.25 * k;
      for (double hip : {-0.4, 0.0, 0.3}) {
        const Eigen::Vector3d axis =
            tibia_orientation(Eigen::Quaterniond::Identity(), m.angle_rad, hip, knee, -knee)
            * Eigen::Vector3d::UnitZ();
        EXPECT_NEAR((axis - Eigen::Vector3d::UnitZ()).norm(), 0.0, kTol) << knee << " " << hip;
      }
    }
  }
}

TEST(HexapodDescriptorTest, TibiaOrientationMatchesTheJointChainOfTheModel) {
  // direct computation from build_model's joints: rotate the child subtree about each
  // joint's current world axis by -angle, hip first (moving axes)
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  const HexapodParams p;
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Quaterniond body =
        zxy(rng.uniform(-3, 3), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    for (int leg = 0; leg < 6; ++leg) {
      Eigen::Quaterniond r = body;
      std::array<double, 3> angle{};
      for (std::size_t k = 0; k < 3; ++k) {
        angle[k] = rng.uniform(-1.5, 1.5);
        const sim::Joint& j = model.joints[static_cast<std::size_t>(3 * leg) + k];
        const Eigen::Vector3d world_axis = r * j.axis;  // the axis moves with the parent
        r = rotation(world_axis, -angle[k]) * r;
      }
      const Eigen::Quaterniond fk = tibia_orientation(
          body, p.mounts[static_cast<std::size_t>(leg)].angle_rad, angle[0], angle[1], angle[2]);
      EXPECT_NEAR(fk.angularDistance(r), 0.0, 1e-9) << "leg " << leg;
    }
  }
}

/// The model of one leg with the tibia as body 0 (so that the plant reports its orientation)
/// and a very heavy trunk, lifted 1 m, for a plant without gravity.
sim::RobotModel tibia_as_base(int leg) {
  Damage damage;
  for (int other = 0; other < 6; ++other) {
    if (other != leg) {
      damage.legs.push_back({LegDamage::Kind::kMissing, other, 0.5});
    }
  }
  sim::RobotModel m = build_model(HexapodParams{}, damage);
  // bodies: [0] trunk, [1] coxa, [2] femur, [3] tibia
  std::swap(m.bodies[0], m.bodies[3]);
  m.bodies[0].limb_index = -1;
  m.bodies[0].is_foot = false;
  m.bodies[3].mass_kg = 1e4;
  const auto remap = [](int b) { return b == 0 ? 3 : (b == 3 ? 0 : b); };
  for (sim::Body& b : m.bodies) {
    b.position_m.z() += 1.0;
  }
  for (sim::Joint& j : m.joints) {
    j.parent_index = remap(j.parent_index);
    j.child_index = remap(j.child_index);
    j.anchor_m.z() += 1.0;
  }
  m.validate();
  return m;
}

TEST(HexapodDescriptorTest, TibiaOrientationMatchesTheSimulatedTibia) {
  const HexapodParams p;
  sim::WorldConfig world;
  world.gravity_mps2 = 0.0;
  const std::vector<std::array<double, 3>> poses = {{0.0, 0.0, 0.0},    {0.3, 0.0, 0.0},
                                                    {0.0, 0.6, 0.0},    {0.0, 0.0, -0.5},
                                                    {-0.35, 0.7, -0.7}, {0.2, -0.5, 0.9}};
  for (int leg = 0; leg < 6; ++leg) {
    const sim::RobotModel model = tibia_as_base(leg);
    const std::unique_ptr<sim::Plant> plant = sim::ode::make_ode_plant(model, world);
    plant->reset();
    const double mount = p.mounts[static_cast<std::size_t>(leg)].angle_rad;
    double worst = 0.0;
    // orientation[k]: the tibia after k steps
    std::vector<Eigen::Quaterniond> orientation = {plant->base_orientation()};
    for (const auto& pose : poses) {
      std::array<double, kNumJoints> targets{};
      std::copy(pose.begin(), pose.end(), targets.begin() + std::ptrdiff_t{3} * leg);
      plant->set_targets(targets);
      for (int step = 0; step < 150; ++step) {
        ASSERT_TRUE(plant->step(0.005).ok);
        orientation.push_back(plant->base_orientation());
        // the angles the servos read at the start of step k were computed by ODE during
        // step k - 1, on the state after k - 2 steps
        const std::size_t k = orientation.size() - 1;
        if (k < 3) {
          continue;
        }
        const Eigen::Quaterniond fk =
            tibia_orientation(Eigen::Quaterniond::Identity(), mount, plant->joint_angle(0),
                              plant->joint_angle(1), plant->joint_angle(2));
        worst = std::max(worst, fk.angularDistance(orientation[k - 2]));
      }
      // at rest on the target: the servo reached it, and the tibia agrees closely (what
      // remains is the trunk's small turn; in motion the constraints also lag a little)
      EXPECT_NEAR(tibia_orientation(Eigen::Quaterniond::Identity(), mount, plant->joint_angle(0),
                                    plant->joint_angle(1), plant->joint_angle(2))
                      .angularDistance(plant->base_orientation()),
                  0.0, kSimulatedTibiaAtRestTolRad)
          << leg;
      EXPECT_NEAR(plant->joint_angle(0), pose[0], 0.01) << leg;
      EXPECT_NEAR(plant->joint_angle(1), pose[1], 0.01) << leg;
      EXPECT_NEAR(plant->joint_angle(2), pose[2], 0.01) << leg;
    }
    EXPECT_LT(worst, kSimulatedTibiaTolRad) << "leg " << leg;
    // ankle = -knee: the simulated tibia hangs vertically
    std::array<double, kNumJoints> targets{};
    const auto first = std::size_t{3} * static_cast<std::size_t>(leg);
    targets[first] = 0.25;
    targets[first + 1] = 0.7;
    targets[first + 2] = -0.7;
    plant->set_targets(targets);
    for (int step = 0; step < 200; ++step) {
      ASSERT_TRUE(plant->step(0.005).ok);
    }
    const Eigen::Vector3d axis = plant->base_orientation() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR((axis - Eigen::Vector3d::UnitZ()).norm(), 0.0, kSimulatedTibiaTolRad) << leg;
    EXPECT_EQ(plant->num_warnings(), 0);
  }
}

// ---- real trials ----

std::vector<std::array<double, kNumParams>> some_controllers() {
  std::vector<std::array<double, kNumParams>> out = {reference_gait()};
  Rng rng(11);
  for (int c = 0; c < 5; ++c) {
    std::array<double, kNumParams> p{};
    for (double& x : p) {
      x = static_cast<double>(rng.uniform_int(21)) * 0.05;
    }
    out.push_back(p);
  }
  return out;
}

TEST(HexapodDescriptorTest, RealTrialsGiveValuesInTheUnitBoxAndDutyEqualsTheTrialResult) {
  const EvalConfig config;
  for (const std::vector<std::string>& damage :
       {std::vector<std::string>{}, std::vector<std::string>{"missing:1"}}) {
    const sim::RobotModel model = build_model(HexapodParams{}, parse_damages(damage));
    HexapodEvaluator evaluator(model, sim::WorldConfig{}, config);
    int num_alive = 0;
    for (const auto& params : some_controllers()) {
      Telemetry t;
      const TrialResult r = evaluator.run(params, &t);
      if (!r.alive()) {
        continue;
      }
      ++num_alive;
      std::vector<std::string> names = kNamed;
      for (const char* random : {"random:0", "random:5", "random:123456789"}) {
        names.emplace_back(random);
      }
      for (const std::string& name : names) {
        const std::vector<double> d = compute_descriptor(name, t, r, config);
        ASSERT_EQ(d.size(), 6u) << name;
        for (double v : d) {
          EXPECT_TRUE(std::isfinite(v) && v >= 0.0 && v <= 1.0) << name << " " << v;
        }
        EXPECT_TRUE(qd::Grid(descriptor_spec(name).grid).index_of(d).has_value()) << name;
      }
      EXPECT_EQ(compute_descriptor("duty", t, r, config),
                std::vector<double>(r.duty_factors.begin(), r.duty_factors.end()));
      EXPECT_EQ(compute_descriptor("duty", Telemetry{}, r, config),
                std::vector<double>(r.duty_factors.begin(), r.duty_factors.end()));
      // a random subset takes its values from the named descriptors
      const DescriptorSpec spec = descriptor_spec("random:5");
      const std::vector<double> random = compute_descriptor("random:5", t, r, config);
      for (std::size_t k = 0; k < 6; ++k) {
        const std::string& c = spec.component_names[k];
        const std::string base = c.substr(0, c.find('.'));
        const std::vector<std::string> names_of_base = descriptor_spec(base).component_names;
        const auto at =
            std::find(names_of_base.begin(), names_of_base.end(), c) - names_of_base.begin();
        EXPECT_EQ(random[k], compute_descriptor(base, t, r, config)[static_cast<std::size_t>(at)]);
      }
      if (!damage.empty()) {
        // the missing leg: 0 in every per-leg component
        for (const char* name : {"duty", "energy_total", "energy_relative", "grf_total",
                                 "grf_relative", "leg_pitch", "leg_roll", "leg_yaw"}) {
          EXPECT_EQ(compute_descriptor(name, t, r, config)[1], 0.0) << name;
        }
      }
    }
    EXPECT_GE(num_alive, 3) << "too few controllers survived to test anything";
  }
}

TEST(HexapodDescriptorTest, TheReferenceGaitWalksForwardAndEveryLegWorks) {
  const EvalConfig config;
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, config);
  Telemetry t;
  const TrialResult r = evaluator.run(reference_gait(), &t);
  ASSERT_TRUE(r.alive()) << r.reason;
  // 1.27 m in 5 s: about 0.25 m/s, so y of each third well above the centre 0.5
  const std::vector<double> d = compute_descriptor("displacement", t, r, config);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GT(d[2 * k + 1], 0.75) << k;
    EXPECT_NEAR(d[2 * k], 0.5, 0.1) << k;
  }
  // every leg lands, even those that land at the end of the hip's swing (yaw 0.05 or 0.95)
  for (const char* name : {"energy_total", "grf_total", "grf_relative", "energy_relative",
                           "leg_pitch", "leg_roll", "leg_yaw"}) {
    for (double v : compute_descriptor(name, t, r, config)) {
      EXPECT_GT(v, 0.0) << name;
    }
  }
  // the legs carry the robot's weight: the mean force magnitudes add up to at least the
  // weight (the vertical parts to about it) plus the friction forces
  const std::vector<double> grf = compute_descriptor("grf_total", t, r, config);
  double sum = 0.0;
  for (double v : grf) {
    sum += v * 0.5;  // fractions of half the weight
  }
  EXPECT_GT(sum, 0.95);
  EXPECT_LT(sum, 1.3);
}

TEST(HexapodDescriptorTest, TelemetryJointAnglesLagTheBodyStateByTwoSteps) {
  // the lower-leg angles pair the joint angles of sample i + 1 with the body of sample i - 1
  // (descriptor.cpp, leg_angles_at): the angles of sample k are those of the state after step
  // k - 2. ODE moves bodies with the velocity computed in the step, so the angle of sample
  // i + 1 is that of sample i advanced by the joint velocity of sample i - 1 (after step i - 1)
  const EvalConfig config;
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, config);
  Telemetry t;
  ASSERT_TRUE(evaluator.run(reference_gait(), &t).alive());
  std::array<double, 3> error{};  // velocity of sample i - 1, i, i + 1
  for (std::size_t i = 1; i + 1 < t.time_s.size(); ++i) {
    for (std::size_t ch = 0; ch < static_cast<std::size_t>(kNumJoints); ++ch) {
      const double change = t.joint_angle_rad[i + 1][ch] - t.joint_angle_rad[i][ch];
      for (std::size_t k = 0; k < 3; ++k) {
        error[k] += std::pow(change - t.joint_velocity_rad_s[i - 1 + k][ch] * config.dt_s, 2);
      }
    }
  }
  EXPECT_LT(error[0], 0.1 * std::min(error[1], error[2]))
      << "the telemetry's sample alignment changed (errors " << error[0] << ", " << error[1] << ", "
      << error[2] << "): update leg_angles_at in descriptor.cpp";
}

}  // namespace
}  // namespace ite::robots::hexapod
