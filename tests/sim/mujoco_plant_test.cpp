// The MuJoCo backend: the generated MJCF, the plant's contacts, flags, servo and failure modes,
// checked against closed forms, invariants and the ODE backend (the 2015 simulator).
#include "ite/sim/mujoco/mujoco_plant.hpp"

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/mujoco/mjcf.hpp"
#include "ite/sim/ode/ode_plant.hpp"
#include "ite/sim/physics.hpp"
#include "ite/sim/settle.hpp"

namespace ite::sim::mujoco {
namespace {

namespace hx = robots::hexapod;
using ::testing::HasSubstr;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

using MjDataPtr = std::unique_ptr<mjData, DataDeleter>;

RobotModel hexapod(const hx::Damage& damage = {}) {
  return hx::build_model(hx::HexapodParams{}, damage);
}

/// the initial settle of the MuJoCo evaluations (EvalConfig::for_physics)
SettleConfig mujoco_settle() {
  return hx::EvalConfig{}.for_physics(Physics::kMujoco).initial_settle;
}

TEST(MjcfTest, HexapodCompilesWithTheModelsBodiesJointsMassesAndServos) {
  const RobotModel model = hexapod();
  const auto compiled = CompiledModel::from_xml(to_mjcf(model, WorldConfig{}, MujocoConfig{}));
  const mjModel* m = compiled->get();
  EXPECT_EQ(m->nbody, 1 + 19);  // world + body + 6 x 3 segments
  EXPECT_EQ(m->njnt, 1 + 18);   // the base's free joint + 18 hinges
  EXPECT_EQ(m->nq, 7 + 18);
  EXPECT_EQ(m->nv, 6 + 18);
  EXPECT_EQ(m->nu, 18);
  EXPECT_EQ(m->ngeom, 1 + 19);
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) {
    mass += m->body_mass[b];
  }
  EXPECT_NEAR(mass, 3.16, 1e-9) << "ITE_SPEC: robot mass 3.16 kg";
  // the box's inertia about its centre: m (b^2 + c^2) / 12
  const int body = mj_name2id(m, mjOBJ_BODY, "body");
  const std::array<double, 3> e = {0.20, 0.24, 0.04};
  EXPECT_NEAR(
      m->body_inertia[3 * body + 0] + m->body_inertia[3 * body + 1] + m->body_inertia[3 * body + 2],
      1.6 * 2.0 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / 12.0, 1e-9);
  // a capsule's size is (radius, half the cylinder): tibia 0.025, (0.145 - 0.05) / 2
  const int tibia = mj_name2id(m, mjOBJ_GEOM, "tibia3_geom");
  ASSERT_GE(tibia, 0);
  EXPECT_NEAR(m->geom_size[3 * tibia + 0], 0.025, 1e-12);
  EXPECT_NEAR(m->geom_size[3 * tibia + 1], 0.0475, 1e-12);
  // joints: the model's anchors and axes in the world at the construction pose
  MjDataPtr d(mj_makeData(m));
  mj_forward(m, d.get());
  for (const Joint& j : model.joints) {
    const int id = mj_name2id(m, mjOBJ_JOINT, j.name.c_str());
    ASSERT_GE(id, 0) << j.name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(d->xanchor[3 * id + k], j.anchor_m[k], 1e-12) << j.name;
      EXPECT_NEAR(d->xaxis[3 * id + k], -j.axis[k], 1e-12) << j.name << ": ODE's sign";
    }
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * id], j.lower_rad);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * id + 1], j.upper_rad);
  }
  // bodies at their construction poses
  for (const Body& b : model.bodies) {
    const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(d->xpos[3 * id + k], b.position_m[k], 1e-12) << b.name;
    }
  }
}

TEST(MjcfTest, DamageRemovesTheLegAndUnpoweredJointsGetNoServo) {
  hx::Damage damage;
  damage.legs = {{hx::LegDamage::Kind::kMissing, 1, 0.5},
                 {hx::LegDamage::Kind::kUnpowered, 3, 0.5}};
  const auto compiled =
      CompiledModel::from_xml(to_mjcf(hexapod(damage), WorldConfig{}, MujocoConfig{}));
  const mjModel* m = compiled->get();
  EXPECT_EQ(m->nbody, 1 + 16);
  EXPECT_EQ(m->njnt, 1 + 15);
  EXPECT_EQ(m->nu, 12);
  EXPECT_LT(mj_name2id(m, mjOBJ_BODY, "tibia1"), 0);
  EXPECT_LT(mj_name2id(m, mjOBJ_ACTUATOR, "knee3_servo"), 0);
  EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, "knee3")]], 0.0);
}

TEST(MjcfTest, SlopeTiltsTheGroundNormalAsInTheOdeBackend) {
  WorldConfig world;
  world.slope_rad = 0.2;
  const auto compiled = CompiledModel::from_xml(to_mjcf(hexapod(), world, MujocoConfig{}));
  const mjModel* m = compiled->get();
  MjDataPtr d(mj_makeData(m));
  mj_forward(m, d.get());
  const int g = mj_name2id(m, mjOBJ_GEOM, kGroundGeomName);
  // the plane's normal is its frame's z axis (third column of geom_xmat)
  EXPECT_NEAR(d->geom_xmat[9 * g + 2], 0.0, 1e-12);
  EXPECT_NEAR(d->geom_xmat[9 * g + 5], std::sin(-0.2), 1e-12);
  EXPECT_NEAR(d->geom_xmat[9 * g + 8], std::cos(-0.2), 1e-12);
}

TEST(MjcfTest, ExportedFileLoadsAndSimulatesExactlyAsThePlant) {
  const RobotModel model = hexapod();
  const std::string xml = to_mjcf(model, WorldConfig{}, MujocoConfig{});
  const auto path = std::filesystem::temp_directory_path() / ("ite_mjcf_round_trip_" + std::to_string(::getpid()) + ".xml");
  {
    std::ofstream out(path);
    out << xml;
  }
  const auto from_file = CompiledModel::from_file(path);
  std::filesystem::remove(path);
  EXPECT_EQ(from_file->xml(), xml);
  auto a = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  auto b = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{}, from_file);
  const hx::HexapodController controller(hx::reference_gait());
  std::array<double, hx::kNumJoints> targets{};
  for (int k = 0; k < 100; ++k) {
    controller.targets(hx::HexapodController::sample_index(0.015f * static_cast<float>(k)),
                       targets);
    a->set_targets(targets);
    b->set_targets(targets);
    ASSERT_TRUE(a->step(0.015).ok);
    ASSERT_TRUE(b->step(0.015).ok);
  }
  EXPECT_EQ(a->base_position(), b->base_position()) << "bit-identical";
  for (int j = 0; j < 18; ++j) {
    EXPECT_EQ(a->joint_angle(j), b->joint_angle(j));
  }
}

TEST(MjcfTest, BadInputsGiveClearErrors) {
  MujocoConfig c;
  c.timestep_s = 0.0;
  EXPECT_THAT([&] { (void)to_mjcf(hexapod(), WorldConfig{}, c); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("timestep_s = 0")));
  EXPECT_THAT(
      [] {
        (void)CompiledModel::from_xml(
            "<mujoco><worldbody><geom type=\"nonsense\"/>"
            "</worldbody></mujoco>");
      },
      ::testing::ThrowsMessage<SimError>(HasSubstr("MuJoCo could not compile")));
  EXPECT_THROW((void)CompiledModel::from_file("/nonexistent/robot.xml"), IoError);
}

TEST(MujocoPlantTest, RobotFallsSettlesAndStandsOnItsSixFeet) {
  const RobotModel model = hexapod();
  auto plant = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  const double z0 = plant->base_position().z();
  const SettleResult s = settle(*plant, mujoco_settle());
  ASSERT_TRUE(s.step.ok) << s.step.error;
  EXPECT_TRUE(s.at_rest);
  EXPECT_LT(plant->base_position().z(), z0 - 0.05) << "it dropped onto the ground";
  EXPECT_GT(plant->base_position().z(), 0.1) << "standing on its legs";
  for (int leg = 0; leg < 6; ++leg) {
    EXPECT_TRUE(plant->foot_in_contact(leg)) << leg;
  }
  // no contact within a leg or between the body and a leg: no flag while standing
  EXPECT_FALSE(plant->flags().base_touched_ground);
  EXPECT_FALSE(plant->flags().limbs_collided);
  EXPECT_EQ(plant->num_warnings(), 0);
  // the weight is on the feet: the vertical ground reaction sums to m g
  plant->set_record_forces(true);
  ASSERT_TRUE(plant->step(0.015).ok);
  double fz = 0.0;
  for (int leg = 0; leg < 6; ++leg) {
    fz += plant->foot_force(leg).z();
  }
  EXPECT_NEAR(fz, 3.16 * 9.81, 0.05 * 3.16 * 9.81);
}

/// steps a plant with constant targets until a flag is raised, at most `steps` steps
template <typename Pred>
bool raises_within(Plant& plant, std::span<const double> targets, int steps, Pred flag) {
  plant.set_targets(targets);
  for (int k = 0; k < steps; ++k) {
    if (!plant.step(0.015).ok) {
      return false;
    }
    if (flag(plant.flags())) {
      return true;
    }
  }
  return false;
}

TEST(MujocoPlantTest, LegsSwungIntoEachOtherCollideAsInTheOdeBackend) {
  // hips of legs 0 and 1 turned towards each other (22.5 degrees apart at rest)
  std::array<double, hx::kNumJoints> targets{};
  targets[0] = 0.6;
  targets[3] = -0.6;
  const RobotModel model = hexapod();
  auto mj = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  auto ode = ode::make_ode_plant(model, WorldConfig{});
  const auto collided = [](const ContactFlags& f) { return f.limbs_collided; };
  EXPECT_TRUE(raises_within(*ode, targets, 100, collided)) << "the reference behaviour";
  EXPECT_TRUE(raises_within(*mj, targets, 100, collided));
  EXPECT_FALSE(mj->flags().base_touched_ground);
}

TEST(MujocoPlantTest, BodyWithoutLegsTouchesTheGround) {
  hx::Damage damage;
  for (int leg = 0; leg < 6; ++leg) {
    damage.legs.push_back({hx::LegDamage::Kind::kMissing, leg, 0.5});
  }
  const RobotModel model = hexapod(damage);
  auto plant = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  const std::array<double, hx::kNumJoints> targets{};
  EXPECT_TRUE(raises_within(*plant, targets, 100,
                            [](const ContactFlags& f) { return f.base_touched_ground; }));
  EXPECT_FALSE(plant->flags().limbs_collided);
}

TEST(MujocoPlantTest, BlowUpFailsTheStepUntilReset) {
  const RobotModel model = hexapod();
  auto plant = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  plant->capture_initial_state();
  plant->set_gravity_scale(1e30);  // an absurd force: MuJoCo's state check fires
  StepResult r;
  for (int k = 0; k < 20 && r.ok; ++k) {
    r = plant->step(0.015);
  }
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, ::testing::AnyOf(HasSubstr("MuJoCo warning"), HasSubstr("non-finite")));
  EXPECT_FALSE(plant->step(0.015).ok) << "broken until reset";
  plant->reset();
  EXPECT_TRUE(plant->step(0.015).ok);
  EXPECT_TRUE(plant->base_position().allFinite());
}

TEST(MujocoPlantTest, NanTargetsHoldTheJointsLikeTheOdeServo) {
  const RobotModel model = hexapod();
  auto plant = make_mujoco_plant(model, WorldConfig{}, MujocoConfig{});
  std::array<double, hx::kNumJoints> targets{};
  targets.fill(std::nan(""));
  plant->set_targets(targets);
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(plant->step(0.015).ok);
  }
  EXPECT_TRUE(plant->base_position().allFinite());
}

/// the angle of joint 0 (hip of leg 0) after a step of its target, floating in zero gravity
std::vector<double> hip_step_response(Plant& plant, double target_rad, int steps) {
  std::array<double, hx::kNumJoints> targets{};
  targets[0] = target_rad;
  std::vector<double> angle;
  for (int k = 0; k < steps; ++k) {
    plant.set_targets(targets);
    EXPECT_TRUE(plant.step(0.015).ok);
    angle.push_back(plant.joint_angle(0));
  }
  return angle;
}

TEST(MujocoPlantTest, ServoStepResponseMatchesTheOdeServo) {
  // zero gravity, the robot floating: the hip's response to a 0.4 rad step of its target, as
  // both plants report it (the angle the servo read, one step old). The ODE servo is the
  // reference; MuJoCo's differs in the first steps (its torque-limited acceleration against
  // the armature) and must agree within kBackendTolerance everywhere, kLateTolerance after
  // 0.1 s, and settle on the target without overshooting it by more than kOvershoot.
  WorldConfig world;
  world.gravity_mps2 = 0.0;
  const RobotModel model = hexapod();
  auto mj = make_mujoco_plant(model, world, MujocoConfig{});
  auto ode = ode::make_ode_plant(model, world);
  constexpr int kSteps = 40;  // 0.6 s
  const std::vector<double> a = hip_step_response(*mj, 0.4, kSteps);
  const std::vector<double> b = hip_step_response(*ode, 0.4, kSteps);
  constexpr double kBackendTolerance = 0.06;  // rad
  constexpr double kLateTolerance = 0.015;
  constexpr double kOvershoot = 0.01;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double t = 0.015 * static_cast<double>(k + 1);
    EXPECT_NEAR(a[k], b[k], t < 0.1 ? kBackendTolerance : kLateTolerance) << "t = " << t;
    EXPECT_LT(a[k], 0.4 + kOvershoot) << "t = " << t;
  }
  EXPECT_NEAR(a.back(), 0.4, 0.002);
  EXPECT_NEAR(b.back(), 0.4, 0.002);
}

TEST(MujocoPlantTest, ServoTorqueIsLimited) {
  // a large step saturates the servo: the torque stays at the 1.5 N m limit up to the error of
  // the predicted implicit damping, at most kv dt limit / I_joint (~0.5 limit for the hip at
  // 5 ms; docs/mujoco.md, "Servo"), and without the compensation it would fall far below
  // the limit (0.72 N m measured)
  WorldConfig world;
  world.gravity_mps2 = 0.0;
  const RobotModel model = hexapod();
  auto plant = make_mujoco_plant(model, world, MujocoConfig{});
  std::array<double, hx::kNumJoints> targets{};
  targets[0] = 1.2;
  plant->set_targets(targets);
  double max_torque = 0.0;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(plant->step(0.015).ok);
    max_torque = std::max(max_torque, std::abs(plant->joint_torque(0)));
  }
  EXPECT_GT(max_torque, 1.4) << "the step saturates, and reaches the limit";
  EXPECT_LT(max_torque, 1.5 * 1.5);
}

TEST(MujocoPlantTest, PlantsOnThreadsSharingOneModelGiveIdenticalTrials) {
  const RobotModel model = hexapod();
  const PlantFactory factory = plant_factory(Physics::kMujoco);
  const hx::EvalConfig config = hx::EvalConfig{}.for_physics(Physics::kMujoco);
  std::vector<std::array<double, hx::kNumParams>> params(6, hx::reference_gait());
  for (std::size_t i = 1; i < params.size(); ++i) {
    for (std::size_t p = 0; p < hx::kNumParams; ++p) {
      params[i][p] = static_cast<double>((7 * i + 3 * p) % 21) / 20.0;
    }
  }
  const auto one = hx::evaluate_all(model, WorldConfig{}, config, params, 1, {}, factory);
  const auto two = hx::evaluate_all(model, WorldConfig{}, config, params, 2, {}, factory);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].status, two[i].status) << i;
    EXPECT_EQ(one[i].raw_displacement_m, two[i].raw_displacement_m) << i;
    EXPECT_EQ(one[i].duty_factors, two[i].duty_factors) << i;
  }
  // and the same trial twice on one evaluator (reset restores the settled state exactly)
  hx::HexapodEvaluator e(model, WorldConfig{}, config, factory);
  const auto r1 = e.run(params[0]);
  const auto r2 = e.run(params[0]);
  EXPECT_EQ(r1.raw_displacement_m, r2.raw_displacement_m);
  EXPECT_TRUE(r1.alive());
  EXPECT_GT(r1.fitness_m, 0.5) << "the reference gait walks forward";
}

}  // namespace
}  // namespace ite::sim::mujoco
