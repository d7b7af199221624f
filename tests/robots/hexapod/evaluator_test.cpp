#include "ite/robots/hexapod/evaluator.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::robots::hexapod {
namespace {

// calibration targets of ITE_SPEC.md (the 2015 simulator)
constexpr double kReferenceDistanceM = 1.27;
constexpr double kReferenceToleranceM = 0.05;
constexpr double kDutyTolerance = 0.05;
constexpr double kDamagedToleranceM = 0.1;

TrialResult run_reference(const std::vector<std::string>& damage,
                          const EvalConfig& config = EvalConfig{},
                          const sim::WorldConfig& world = sim::WorldConfig{}) {
  const sim::RobotModel model = build_model(HexapodParams{}, parse_damages(damage));
  HexapodEvaluator evaluator(model, world, config);
  return evaluator.run(reference_gait());
}

TEST(HexapodCalibrationTest, ReferenceGaitIntactMatchesThe2015Simulator) {
  const TrialResult r = run_reference({});
  ASSERT_TRUE(r.alive()) << r.reason;
  EXPECT_NEAR(r.fitness_m, kReferenceDistanceM, kReferenceToleranceM);
  const std::array<double, 6> duty = {0.40, 0.50, 0.43, 0.45, 0.50, 0.36};
  for (std::size_t leg = 0; leg < 6; ++leg) {
    EXPECT_NEAR(r.duty_factors[leg], duty[leg], kDutyTolerance) << "leg " << leg;
    EXPECT_EQ(r.cell[leg], static_cast<int>(std::lround(4.0 * r.duty_factors[leg])));
  }
}

TEST(HexapodCalibrationTest, ReferenceGaitWithLegOneOrFourRemoved) {
  const TrialResult leg1 = run_reference({"missing:1"});
  ASSERT_TRUE(leg1.alive()) << leg1.reason;
  EXPECT_NEAR(leg1.fitness_m, 0.29, kDamagedToleranceM);
  EXPECT_EQ(leg1.duty_factors[1], 0.0) << "a missing leg has duty factor 0";
  const TrialResult leg4 = run_reference({"missing:4"});
  ASSERT_TRUE(leg4.alive()) << leg4.reason;
  EXPECT_NEAR(leg4.fitness_m, 0.26, kDamagedToleranceM);
  EXPECT_EQ(leg4.duty_factors[4], 0.0);
  const TrialResult both = run_reference({"missing:1,missing:4"});
  ASSERT_TRUE(both.alive()) << both.reason;
  EXPECT_NEAR(both.fitness_m, 0.0, kDamagedToleranceM);
}

TEST(HexapodCalibrationTest, ReferenceGaitWithACornerLegRemovedTouchesTheGround) {
  for (const char* leg : {"missing:0", "missing:2", "missing:3", "missing:5"}) {
    const TrialResult r = run_reference({leg});
    EXPECT_EQ(r.status, TrialResult::Status::kDied) << leg;
    EXPECT_THAT(r.reason, testing::HasSubstr("body touched the ground")) << leg;
  }
}

TEST(HexapodEvaluatorTest, FirstContactSampleIsTakenBeforeAnyStep) {
  // amplitude 0: every foot stays on the ground, yet the first sample (before any step) is 0,
  // so the duty factor is 166/167 -> 0.99
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  const std::vector<double> still(36, 0.0);
  const TrialResult r = evaluator.run(still);
  ASSERT_TRUE(r.alive()) << r.reason;
  for (double d : r.duty_factors) {
    EXPECT_DOUBLE_EQ(d, 0.99);
  }
  EXPECT_NEAR(r.fitness_m, 0.0, 0.01);
  EXPECT_EQ(evaluator.plant().num_warnings(), 0);
}

TEST(HexapodEvaluatorTest, TrialsAreRepeatableAndStartFromTheSameSettledState) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  std::vector<double> other(36, 0.5);
  const TrialResult a = evaluator.run(reference_gait());
  const TrialResult b = evaluator.run(other);
  const TrialResult c = evaluator.run(reference_gait());
  EXPECT_EQ(a.raw_displacement_m, c.raw_displacement_m) << "bitwise identical";
  EXPECT_EQ(a.duty_factors, c.duty_factors);
  EXPECT_NE(a.raw_displacement_m, b.raw_displacement_m);
  EXPECT_GT(evaluator.num_settle_steps(), 100);
  EXPECT_LE(evaluator.num_settle_steps(), 1000);
}

TEST(HexapodEvaluatorTest, ResultsDoNotDependOnTheThreadCount) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  std::vector<std::array<double, kNumParams>> params;
  for (int i = 0; i < 8; ++i) {
    std::array<double, kNumParams> p{};
    for (int k = 0; k < kNumParams; ++k) {
      p[static_cast<std::size_t>(k)] = static_cast<double>((i * 7 + k * 3) % 21) / 20.0;
    }
    params.push_back(p);
  }
  const auto one = evaluate_all(model, sim::WorldConfig{}, EvalConfig{}, params, 1);
  const auto two = evaluate_all(model, sim::WorldConfig{}, EvalConfig{}, params, 2);
  ASSERT_EQ(one.size(), params.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    EXPECT_EQ(one[i].status, two[i].status) << i;
    EXPECT_EQ(one[i].raw_displacement_m, two[i].raw_displacement_m) << i;
    EXPECT_EQ(one[i].duty_factors, two[i].duty_factors) << i;
    EXPECT_EQ(one[i].num_steps, two[i].num_steps) << i;
  }
}

TEST(HexapodEvaluatorTest, DeathStopsTheTrialEarly) {
  const TrialResult r = run_reference({"missing:0"});
  ASSERT_EQ(r.status, TrialResult::Status::kDied);
  EXPECT_LT(r.num_steps, 334) << "no wasted steps once death is certain";
}

/// The ODE plant, with the body-touched-ground flag raised after one chosen physics step of a
/// trial (steps counted from the last reset), to test when the death rules look at the flags.
class FlagAtStepPlant final : public sim::Plant {
 public:
  FlagAtStepPlant(std::unique_ptr<sim::Plant> inner, int fire_at)
      : inner_(std::move(inner)), fire_at_(fire_at) {}
  void capture_initial_state() override { inner_->capture_initial_state(); }
  void reset() override {
    inner_->reset();
    steps_ = 0;
    flags_ = {};
  }
  void set_targets(std::span<const double> t) override { inner_->set_targets(t); }
  sim::StepResult step(double dt_s) override {
    const sim::StepResult r = inner_->step(dt_s);
    ++steps_;
    flags_ = inner_->flags();
    flags_.base_touched_ground = flags_.base_touched_ground || steps_ == fire_at_;
    return r;
  }
  void set_gravity_scale(double s) override { inner_->set_gravity_scale(s); }
  Eigen::Vector3d base_position() const override { return inner_->base_position(); }
  Eigen::Quaterniond base_orientation() const override { return inner_->base_orientation(); }
  Eigen::Vector3d base_linear_velocity() const override { return inner_->base_linear_velocity(); }
  Eigen::Vector3d base_angular_velocity() const override {
    return inner_->base_angular_velocity();
  }
  Eigen::Vector3d body_position(int b) const override { return inner_->body_position(b); }
  Eigen::Quaterniond body_orientation(int b) const override { return inner_->body_orientation(b); }
  const sim::ContactFlags& flags() const override { return flags_; }
  bool foot_in_contact(int l) const override { return inner_->foot_in_contact(l); }
  Eigen::Vector3d foot_force(int l) const override { return inner_->foot_force(l); }
  double joint_angle(int j) const override { return inner_->joint_angle(j); }
  double joint_velocity(int j) const override { return inner_->joint_velocity(j); }
  double joint_torque(int j) const override { return inner_->joint_torque(j); }
  void set_record_forces(bool on) override { inner_->set_record_forces(on); }
  int num_warnings() const override { return inner_->num_warnings(); }

 private:
  std::unique_ptr<sim::Plant> inner_;
  int fire_at_;
  int steps_{0};
  sim::ContactFlags flags_;
};

TrialResult reference_with_flag_at(int step) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  const PlantFactory factory = [step](const sim::RobotModel& m, const sim::WorldConfig& w) {
    return std::make_unique<FlagAtStepPlant>(ode_plant_factory()(m, w), step);
  };
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{}, factory);
  return evaluator.run(reference_gait());
}

TEST(HexapodEvaluatorTest, DeathRulesReadTheFlagsOfTheStepBeforeEachIterationAsIn2015) {
  // the 2015 loop checks death at the top of iteration i on the flags step i set: the flags of
  // step 333 are checked (iteration 333 is the last of 334), those of step 334, the last trial
  // step, never; the final settle checks no contact at all
  const TrialResult clean = run_reference({});
  ASSERT_TRUE(clean.alive()) << clean.reason;
  for (int step : {1, 100, 333}) {
    const TrialResult r = reference_with_flag_at(step);
    EXPECT_EQ(r.status, TrialResult::Status::kDied) << "flag after step " << step;
    EXPECT_EQ(r.reason, "body touched the ground") << step;
    EXPECT_EQ(r.num_steps, step) << "stops at the next iteration's check";
  }
  for (int step : {334, 335, 350}) {
    const TrialResult r = reference_with_flag_at(step);
    ASSERT_TRUE(r.alive()) << "flag after step " << step << ": " << r.reason;
    EXPECT_EQ(r.fitness_m, clean.fitness_m) << step;
    EXPECT_EQ(r.num_steps, clean.num_steps) << step;
  }
}

TEST(HexapodEvaluatorTest, WithoutStopAtDeathTheTrialRunsToItsEndWithTheSameOutcome) {
  EvalConfig config;
  config.stop_at_death = false;
  const TrialResult stopped = run_reference({"missing:0"});
  const TrialResult full = run_reference({"missing:0"}, config);
  EXPECT_EQ(full.status, stopped.status);
  EXPECT_EQ(full.reason, stopped.reason);
  EXPECT_LT(stopped.num_steps, full.num_steps);
  EXPECT_EQ(full.num_steps, 334);  // 5 s of 0.015 s steps (single-precision time, as in 2015)
  // an alive trial is unaffected by the flag
  EXPECT_EQ(run_reference({}, config).fitness_m, run_reference({}).fitness_m);
}

TEST(HexapodEvaluatorTest, RecordedBodyPosesIncludeTheBaseTelemetry) {
  const sim::RobotModel model = build_model(HexapodParams{}, parse_damages({"missing:4"}));
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  Telemetry t;
  t.record_body_poses = true;
  const TrialResult r = evaluator.run(reference_gait(), &t);
  ASSERT_TRUE(r.alive()) << r.reason;
  ASSERT_EQ(t.body_position_m.size(), t.time_s.size());
  ASSERT_EQ(t.body_orientation.size(), t.time_s.size());
  for (std::size_t k = 0; k < t.time_s.size(); ++k) {
    ASSERT_EQ(t.body_position_m[k].size(), model.bodies.size());
    EXPECT_EQ(t.body_position_m[k][0], t.base_position_m[k]);
    EXPECT_TRUE(t.body_orientation[k][0].isApprox(t.base_orientation[k], 0.0));
  }
  // rigid links: a capsule's centre stays within its leg's reach of the base
  for (std::size_t b = 1; b < model.bodies.size(); ++b) {
    const double d0 = (model.bodies[b].position_m - model.bodies[0].position_m).norm();
    const double d = (t.body_position_m.back()[b] - t.body_position_m.back()[0]).norm();
    EXPECT_LT(d, d0 + 0.1) << "body " << b;
  }
  Telemetry plain;
  (void)evaluator.run(reference_gait(), &plain);
  EXPECT_TRUE(plain.body_position_m.empty()) << "poses only on request";
}

TEST(HexapodEvaluatorTest, AdaptationVariantScoresAFallAsZero) {
  EvalConfig config;
  config.variant = EvalConfig::Variant::kAdaptation;
  const TrialResult r = run_reference({"missing:0"}, config);
  ASSERT_TRUE(r.alive());
  EXPECT_EQ(r.fitness_m, 0.0);
  EXPECT_THAT(r.reason, testing::HasSubstr("scored 0"));
  const TrialResult intact = run_reference({}, config);
  ASSERT_TRUE(intact.alive());
  EXPECT_NEAR(intact.fitness_m, kReferenceDistanceM, 0.1);
}

TEST(HexapodEvaluatorTest, EveryDamageKindBuildsAndRuns) {
  for (const char* d : {"shortened:0", "shortened:3:0.3", "unpowered:1", "unpowered:3",
                        "repaired:2", "missing:1,unpowered:4"}) {
    const TrialResult r = run_reference({d});
    EXPECT_NE(r.status, TrialResult::Status::kInvalid) << d << ": " << r.reason;
    if (r.alive()) {
      EXPECT_LT(r.fitness_m, kReferenceDistanceM) << d << " should hurt the reference gait";
    }
  }
}

TEST(HexapodEvaluatorTest, UphillIsHarderThanDownhill) {
  sim::WorldConfig up;
  up.slope_rad = 10.0 * std::numbers::pi / 180.0;
  sim::WorldConfig down;
  down.slope_rad = -10.0 * std::numbers::pi / 180.0;
  const TrialResult u = run_reference({}, EvalConfig{}, up);
  const TrialResult d = run_reference({}, EvalConfig{}, down);
  ASSERT_TRUE(u.alive()) << u.reason;
  ASSERT_TRUE(d.alive()) << d.reason;
  EXPECT_LT(u.fitness_m, d.fitness_m);
}

TEST(HexapodEvaluatorTest, TelemetryRecordsEveryStepWithoutChangingTheResult) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  const TrialResult plain = evaluator.run(reference_gait());
  Telemetry t;
  const TrialResult recorded = evaluator.run(reference_gait(), &t);
  EXPECT_EQ(plain.raw_displacement_m, recorded.raw_displacement_m);
  ASSERT_EQ(t.time_s.size(), 334u) << "5 s at 0.015 s";
  ASSERT_EQ(t.foot_force_n.size(), t.time_s.size());
  EXPECT_NEAR(t.time_s.back(), 334 * 0.015, 1e-4);
  // standing, the ground carries the robot's weight on average
  double mean_fz = 0.0;
  for (const auto& f : t.foot_force_n) {
    for (const auto& leg : f) {
      mean_fz += leg.z() / static_cast<double>(t.foot_force_n.size());
    }
  }
  EXPECT_NEAR(mean_fz, 3.16 * 9.81, 0.25 * 3.16 * 9.81);
  // a foot with a force is a foot in contact
  for (std::size_t s = 0; s < t.time_s.size(); ++s) {
    for (std::size_t leg = 0; leg < 6; ++leg) {
      if (!t.foot_contact[s][leg]) {
        EXPECT_EQ(t.foot_force_n[s][leg].norm(), 0.0);
      }
    }
  }
}

TEST(HexapodEvaluatorTest, InvalidParametersAreRejectedBeforeSimulating) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  std::vector<double> p(36, 0.5);
  p[3] = 2.0;
  EXPECT_THROW((void)evaluator.run(p), std::invalid_argument);
}

TEST(HexapodEvaluatorTest, BadConfigsAreConfigErrors) {
  const sim::RobotModel model = build_model(HexapodParams{}, Damage{});
  EvalConfig config;
  config.dt_s = -1.0;
  EXPECT_THAT([&] { HexapodEvaluator e(model, sim::WorldConfig{}, config); },
              testing::ThrowsMessage<ConfigError>(testing::HasSubstr("dt_s = -1")));
  sim::WorldConfig world;
  world.slope_rad = 2.0;
  EXPECT_THAT([&] { HexapodEvaluator e(model, world, EvalConfig{}); },
              testing::ThrowsMessage<ConfigError>(testing::HasSubstr("slope_rad = 2")));
}

}  // namespace
}  // namespace ite::robots::hexapod

namespace ite::robots::hexapod {
namespace {

TEST(HexapodEvaluatorTest, AnotherTimeStepKeepsTheProtocolAndTheContactSpring) {
  const EvalConfig base;
  const EvalConfig fine = base.with_time_step(0.003);
  EXPECT_DOUBLE_EQ(fine.dt_s, 0.003);
  EXPECT_EQ(fine.contact_sample_period_steps, 10) << "still every 0.03 s";
  EXPECT_DOUBLE_EQ(fine.final_settle.dt_s, 0.003);
  EXPECT_EQ(fine.final_settle.num_still_steps, 150) << "30 steps of 0.015 s = 0.45 s";
  EXPECT_NEAR(fine.final_settle.threshold_m, 2e-5, 1e-15) << "the same rest speed";
  EXPECT_THROW((void)base.with_time_step(0.007), ConfigError) << "0.007 does not divide 0.03";

  const sim::WorldConfig w;
  const sim::WorldConfig v = w.with_contact_time_step(0.015, 0.003);
  const auto kp = [](const sim::WorldConfig& c, double dt) {
    return c.contact_soft_erp / (dt * c.contact_soft_cfm);
  };
  const auto kd = [](const sim::WorldConfig& c) {
    return (1.0 - c.contact_soft_erp) / c.contact_soft_cfm;
  };
  EXPECT_NEAR(kp(v, 0.003), kp(w, 0.015), 1e-9 * kp(w, 0.015));
  EXPECT_NEAR(kd(v), kd(w), 1e-9 * kd(w));
  EXPECT_NEAR(kp(w, 0.015), 0.1 / (0.015 * 0.001), 1e-9);
}

}  // namespace
}  // namespace ite::robots::hexapod

namespace ite::robots::hexapod {
namespace {

// legs of 10 ug make ODE's LCP solver hit an internal assertion within a few steps
HexapodParams featherweight_legs() {
  HexapodParams p;
  p.coxa.mass_kg = 1e-8;
  p.femur.mass_kg = 1e-8;
  p.tibia.mass_kg = 1e-8;
  return p;
}

TEST(HexapodEvaluatorTest, AnOdeAssertionMarksTheTrialInvalidAndTheEvaluatorGoesOn) {
  const sim::RobotModel model = build_model(featherweight_legs(), Damage{});
  EvalConfig config;
  config.initial_settle.max_steps = 0;  // start the trial from the drop
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, config);
  const TrialResult r = evaluator.run(reference_gait());
  EXPECT_EQ(r.status, TrialResult::Status::kInvalid);
  EXPECT_THAT(r.reason, testing::HasSubstr("ODE assertion"));
  EXPECT_LT(r.num_steps, 334);
  // the plant rebuilt its world: the same trial fails the same way, it does not crash
  const TrialResult again = evaluator.run(reference_gait());
  EXPECT_EQ(again.status, TrialResult::Status::kInvalid);
  EXPECT_EQ(again.num_steps, r.num_steps);
  EXPECT_EQ(again.reason, r.reason);
}

TEST(HexapodEvaluatorTest, AnOdeAssertionWhileSettlingIsASimError) {
  const sim::RobotModel model = build_model(featherweight_legs(), Damage{});
  EXPECT_THAT([&] { HexapodEvaluator e(model, sim::WorldConfig{}, EvalConfig{}); },
              testing::ThrowsMessage<SimError>(testing::HasSubstr("failed to settle: ODE")));
}

}  // namespace
}  // namespace ite::robots::hexapod
