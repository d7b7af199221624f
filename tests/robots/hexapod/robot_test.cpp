// The hexapod behind run::Robot: its evaluator is the evaluator `ite map` ran before the move
// (HexapodEvaluator, with the descriptor computed from the telemetry), its map settings are the
// map header and settings of `ite map`, and its refusals name what is wrong.
#include "ite/robots/hexapod/robot.hpp"

#include <array>
#include <filesystem>
#include <memory>
#include <map>
#include <fstream>
#include <numbers>
#include <string>
#include <unistd.h>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/robots/hexapod/noise.hpp"
#include "ite/robots/registry.hpp"

namespace ite::robots::hexapod {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

/// the reference gait and two controllers on the paper's 21-value grid
std::vector<std::vector<double>> some_genomes() {
  const auto reference = reference_gait();
  std::vector<std::vector<double>> genomes{{reference.begin(), reference.end()}};
  Rng rng(20150527);
  for (int k = 0; k < 2; ++k) {
    std::vector<double> g(kNumParams);
    for (double& v : g) {
      v = static_cast<double>(rng.uniform_int(21)) / 20.0;
    }
    genomes.push_back(g);
  }
  return genomes;
}

/// What `ite map` evaluated before HexapodRobot (apps/ite/map_command.cpp, run_map): the damaged
/// model, the slope, the 2015 evaluation; the duty factors of HexapodEvaluator::evaluate, or the
/// named descriptor from the trial's telemetry.
qd::Evaluation evaluation_before_the_move(const std::vector<double>& genome,
                                          const std::string& descriptor,
                                          const std::vector<std::string>& damages,
                                          double slope_deg) {
  const sim::RobotModel model = build_model(HexapodParams{}, parse_damages(damages));
  sim::WorldConfig world;
  world.slope_rad = slope_deg * std::numbers::pi / 180.0;
  const EvalConfig config;
  HexapodEvaluator evaluator(model, world, config.for_physics(sim::Physics::kOde),
                             ode_plant_factory());
  if (!needs_telemetry(descriptor)) {
    return evaluator.evaluate(genome);
  }
  Telemetry telemetry;
  const TrialResult r = evaluator.run(genome, &telemetry);
  qd::Evaluation e;
  e.fitness = r.fitness_m;
  e.valid = r.alive();
  e.reason = r.reason;
  e.descriptor = r.alive() ? compute_descriptor(descriptor, telemetry, r, config)
                           : std::vector<double>(kDescriptorDim, 0.0);
  return e;
}

TEST(HexapodRobotTest, MakeRobotsEvaluatorEqualsTheMapCommandsEvaluatorBitForBit) {
  struct Case {
    std::string descriptor;
    std::vector<std::string> damages;
    double slope_deg;
  };
  const std::vector<Case> cases{{"duty", {}, 0.0},
                                {"energy_relative", {"missing:2"}, 5.0},
                                {"orientation", {"shortened:4:0.5"}, -3.0}};
  const auto genomes = some_genomes();
  for (const Case& c : cases) {
    run::RobotSpec spec;
    spec.descriptor = c.descriptor;
    spec.damages = c.damages;
    spec.slope_deg = c.slope_deg;
    const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
    const auto evaluator = robot->make_evaluator();
    EXPECT_EQ(evaluator->genome_dim(), kNumParams);
    EXPECT_EQ(evaluator->descriptor_dim(), kDescriptorDim);
    int num_valid = 0;
    for (const auto& genome : genomes) {
      const qd::Evaluation now = evaluator->evaluate(genome);
      const qd::Evaluation before =
          evaluation_before_the_move(genome, c.descriptor, c.damages, c.slope_deg);
      EXPECT_EQ(now.valid, before.valid) << c.descriptor;
      EXPECT_EQ(now.fitness, before.fitness) << c.descriptor;
      EXPECT_EQ(now.descriptor, before.descriptor) << c.descriptor;
      EXPECT_EQ(now.reason, before.reason) << c.descriptor;
      num_valid += now.valid ? 1 : 0;
    }
    EXPECT_GE(num_valid, 1) << c.descriptor << ": compare at least one scored trial";
  }
}

TEST(HexapodRobotTest, AdaptationVariantScoresAFallAsZeroLikeThe2015AdaptationSimulator) {
  run::RobotSpec spec;
  spec.variant = "adaptation";
  spec.damages = {"missing:1", "missing:4"};
  const HexapodRobot robot(spec);
  EXPECT_EQ(robot.evaluation().variant, EvalConfig::Variant::kAdaptation);
  const sim::RobotModel model = build_model(HexapodParams{}, parse_damages(spec.damages));
  EvalConfig config;
  config.variant = EvalConfig::Variant::kAdaptation;
  HexapodEvaluator before(model, sim::WorldConfig{}, config, ode_plant_factory());
  const auto evaluator = robot.make_evaluator();
  for (const auto& genome : some_genomes()) {
    const TrialResult r = before.run(genome);
    const qd::Evaluation e = evaluator->evaluate(genome);
    EXPECT_EQ(e.fitness, r.fitness_m);
    EXPECT_EQ(e.valid, r.status != TrialResult::Status::kInvalid);
    EXPECT_EQ(e.descriptor, std::vector<double>(r.duty_factors.begin(), r.duty_factors.end()));
  }
}

TEST(HexapodRobotTest, MapSettingsAreTheMapHeaderAndSettingsOfIteMap) {
  run::RobotSpec spec;
  spec.damages = {"missing:2"};
  spec.slope_deg = 5.0;
  spec.seed = 7;
  spec.evaluations = 4000;
  spec.checkpoint_every = 3;
  const HexapodRobot robot(spec);
  EXPECT_EQ(robot.name(), "hexapod");
  EXPECT_EQ(robot.condition(), "missing:2");
  EXPECT_EQ(robot.description(),
            "hexapod on " + sim::engine_version(sim::Physics::kOde) + " (missing:2)");
  const run::MapSettings s = robot.map_settings();
  EXPECT_EQ(s.genome_dim, 36U);
  EXPECT_EQ(s.descriptor_dim, 6U);
  EXPECT_EQ(s.evaluations, 4000U);
  EXPECT_EQ(s.checkpoint_every, 3);
  EXPECT_EQ(s.map_elites.seed, 7U);
  EXPECT_EQ(s.map_elites.batch_size, 400U);
  EXPECT_EQ(s.map_elites.num_random_init, 200U);
  EXPECT_EQ(s.map_elites.archive.qd_score_offset, -1.0);
  EXPECT_EQ(s.fitness_unit, "m");
  EXPECT_EQ(s.info.robot, "hexapod");
  EXPECT_EQ(s.info.descriptor, "duty");
  EXPECT_EQ(s.info.damage, "missing:2");
  EXPECT_EQ(s.info.emitter, "sampled");
  EXPECT_EQ(s.info.physics, "ode");
  EXPECT_EQ(s.info.engine, sim::engine_version(sim::Physics::kOde));
  EXPECT_EQ(s.info.seed, 7U);
  EXPECT_THAT(s.info.code_version, HasSubstr("ite "));
  const std::map<std::string, std::string> evaluation{
      {"variant", "map"}, {"duration_s", "5"}, {"dt_s", "0.015"}, {"slope_deg", "5"}};
  EXPECT_EQ(s.info.evaluation, evaluation);
  const qd::CellSpace cells = s.make_cells(1);
  ASSERT_TRUE(std::holds_alternative<qd::Grid>(cells));
  EXPECT_EQ(std::get<qd::Grid>(cells).num_cells(), 15625);
  EXPECT_EQ(s.make_emitter()->genome_dim(), 36U);
  EXPECT_THAT(s.config_toml, HasSubstr("evaluations = 4000"));
  EXPECT_THAT(s.config_toml, HasSubstr("checkpoint_every = 3"));
  EXPECT_THAT(s.config_toml, HasSubstr("damage = [ 'missing:2' ]"));
}

TEST(HexapodRobotTest, ItsResolvedConfigRebuildsTheSameRobot) {
  // a resumed run is built from DIR/config.toml alone
  run::RobotSpec spec;
  spec.descriptor = "grf_total";
  spec.damages = {"unpowered:0"};
  spec.seed = 11;
  spec.evaluations = 800;
  const HexapodRobot robot(spec);
  const std::filesystem::path path = std::filesystem::temp_directory_path()
                                     / ("ite_hexapod_robot_test_" + std::to_string(getpid())
                                        + ".toml");
  std::ofstream(path) << robot.map_settings().config_toml;
  run::RobotSpec resumed;
  resumed.config = path;
  const HexapodRobot again(resumed);
  std::filesystem::remove(path);
  EXPECT_EQ(again.map_settings().config_toml, robot.map_settings().config_toml);
  EXPECT_EQ(again.condition(), "unpowered:0");
  EXPECT_EQ(again.map_settings().info.descriptor, "grf_total");
  EXPECT_EQ(again.map_settings().evaluations, 800U);
  EXPECT_EQ(again.map_settings().map_elites.seed, 11U);
}

TEST(HexapodRobotTest, ACvtMapHasTheConfiguredCells) {
  const std::filesystem::path path = std::filesystem::temp_directory_path()
                                     / ("ite_hexapod_cvt_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "[map]\ncells = \"cvt\"\ncvt_cells = 30\ncvt_samples = 300\n";
  run::RobotSpec spec;
  spec.config = path;
  const HexapodRobot robot(spec);
  std::filesystem::remove(path);
  const qd::CellSpace cells = robot.map_settings().make_cells(2);
  ASSERT_TRUE(std::holds_alternative<qd::Cvt>(cells));
  EXPECT_EQ(std::get<qd::Cvt>(cells).num_cells(), 30);
}

TEST(HexapodRobotTest, SpecFieldsThatDoNotApplyOrAreWrongAreRefused) {
  const auto refused = [](run::RobotSpec spec, const std::string& message) {
    EXPECT_THAT([&] { const HexapodRobot robot(spec); },
                ThrowsMessage<ConfigError>(HasSubstr(message)))
        << message;
  };
  run::RobotSpec target;
  target.target = {0.1, 0.2};
  refused(target, "target");
  run::RobotSpec variant;
  variant.variant = "walk";
  refused(variant, "variant 'walk': expected 'map' or 'adaptation'");
  run::RobotSpec descriptor;
  descriptor.descriptor = "bogus";
  refused(descriptor, "descriptor = bogus");
  run::RobotSpec damage;
  damage.damages = {"missing:9"};
  refused(damage, "--damage 'missing:9': leg '9' is not a leg index");
  run::RobotSpec slope;
  slope.slope_deg = 30.0;
  refused(slope, "evaluation.slope_deg = 30");
  run::RobotSpec physics;
  physics.physics = "bullet";
  refused(physics, "'bullet'");
  const std::filesystem::path path = std::filesystem::temp_directory_path()
                                     / ("ite_hexapod_arm_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "[map]\nrobot = \"arm\"\n";
  run::RobotSpec arm;
  arm.config = path;
  refused(arm, "but this is a run of the hexapod");
  std::filesystem::remove(path);
}

TEST(HexapodRobotTest, CheckMapRefusesOtherRobotsAndEmptyMaps) {
  const HexapodRobot robot(run::RobotSpec{});
  io::MapFile map;
  map.info.robot = "hexapod";
  map.genome_dim = 36;
  map.elites.push_back(qd::Elite{.genome = std::vector<double>(36, 0.5),
                                 .fitness = 0.3,
                                 .descriptor = std::vector<double>(6, 0.5),
                                 .cell_index = 7});
  EXPECT_NO_THROW(robot.check_map(map, "--map good"));
  EXPECT_EQ(robot.repertoire(map).num_entries(), 1);
  io::MapFile arm = map;
  arm.info.robot = "arm";
  arm.genome_dim = 8;
  EXPECT_THAT([&] { robot.check_map(arm, "--map data/maps/arm"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "--map data/maps/arm: a arm map with 8 parameters; ite adapt drives the "
                  "hexapod (36 parameters)")));
  io::MapFile empty = map;
  empty.elites.clear();
  EXPECT_THAT([&] { robot.check_map(empty, "--map empty"); },
              ThrowsMessage<ConfigError>(HasSubstr("--map empty: the map has no entries")));
}

TEST(HexapodRobotTest, EvaluateControllersReportsWhatTheEvaluatorMeasures) {
  const std::unique_ptr<run::Robot> robot = robots::make_robot(run::RobotSpec{});
  run::EvalRequest request;
  request.reference = true;
  request.damages = {"shortened:2:0.8"};
  request.slope_deg = 1.0;
  request.json = true;
  std::size_t last_done = 0;
  request.on_done = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 1U);
    last_done = done;
  };
  const run::EvalReport report = robot->evaluate_controllers(request);
  // the same trial, run directly
  const sim::RobotModel model = build_model(HexapodParams{}, parse_damages({"shortened:2:0.8"}));
  sim::WorldConfig world;
  world.slope_rad = 1.0 * std::numbers::pi / 180.0;
  HexapodEvaluator evaluator(model, world, EvalConfig{}.for_physics(sim::Physics::kOde),
                             ode_plant_factory());
  const TrialResult direct = evaluator.run(reference_gait());
  ASSERT_TRUE(direct.alive()) << direct.reason;
  EXPECT_EQ(report.evaluations, 1U);
  EXPECT_EQ(report.threads, 1);
  EXPECT_EQ(last_done, 1U);
  ASSERT_TRUE(report.physics_steps.has_value());
  EXPECT_EQ(*report.physics_steps, direct.num_steps);
  EXPECT_THAT(report.text, HasSubstr("\"line\":1,\"alive\":true,\"status\":\"alive\""));
  EXPECT_THAT(report.text, HasSubstr(fmt::format("\"fitness\":{}", direct.fitness_m)));
  request.json = false;
  EXPECT_THAT(robot->evaluate_controllers(request).text,
              HasSubstr("damage: shortened:2:0.8, slope 1 deg\n"));
}

TEST(HexapodRobotTest, EvaluateControllersRefusesBadRequests) {
  const std::unique_ptr<run::Robot> robot = robots::make_robot(run::RobotSpec{});
  run::EvalRequest request;
  EXPECT_THAT([&] { (void)robot->evaluate_controllers(request); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "ite eval: give exactly one of --reference, --params or --params-file")));
  request.reference = true;
  request.euler_axes = 2;
  EXPECT_THAT([&] { (void)robot->evaluate_controllers(request); },
              ThrowsMessage<ConfigError>(HasSubstr("--euler-axes 2: expected 1 or 3")));
  request.euler_axes = 1;
  request.variant = "walk";
  EXPECT_THAT([&] { (void)robot->evaluate_controllers(request); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("--variant 'walk': expected 'map' or 'adaptation'")));
}

TEST(HexapodRobotTest, RenderTrialRefusesBadRequestsBeforeDrawing) {
  const std::unique_ptr<run::Robot> robot = robots::make_robot(run::RobotSpec{});
  int frames = 0;
  const auto count = [&](run::Image) { ++frames; };
  run::RenderRequest request;
  EXPECT_THAT([&] { (void)robot->render_trial(request, count); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "ite render: give exactly one of --reference, --params or --map")));
  request.reference = true;
  request.duration_s = 0.0;
  EXPECT_THAT([&] { (void)robot->render_trial(request, count); },
              ThrowsMessage<ConfigError>(HasSubstr("--duration 0: expected 0..60 s")));
  request.duration_s.reset();
  request.variant = "walk";
  EXPECT_THAT([&] { (void)robot->render_trial(request, count); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("--variant 'walk': expected 'map' or 'adaptation'")));
  EXPECT_EQ(frames, 0);
}

TEST(HexapodRobotTest, AdaptationSettingsAreThePapers) {
  const HexapodRobot robot(run::RobotSpec{});
  const run::AdaptationSettings s = robot.adaptation_settings();
  const auto reference = reference_gait();
  EXPECT_EQ(s.start, std::vector<double>(reference.begin(), reference.end()));
  EXPECT_EQ(s.default_noise, "paper");
  EXPECT_EQ(s.bo_params.genome_dim, 36);
  EXPECT_EQ(s.mboa.ucb_kappa, 0.05);
  EXPECT_EQ(s.mboa.stop_ratio, 0.9);
}

TEST(HexapodNoiseTest, PaperNoiseIsTheValueTimesN095And01ClampedToZeroOutside0To25) {
  Rng rng(3);
  Rng same(3);
  for (int k = 0; k < 20; ++k) {
    const double value = 0.1 * k;
    const double noisy = value * (0.95 + 0.1 * same.normal());
    const double expected = noisy < 0.0 || noisy > 2.5 ? 0.0 : noisy;
    EXPECT_EQ(paper_noise(value, rng), expected);
  }
  Rng one(1);
  EXPECT_EQ(paper_noise(-0.5, one), 0.0);  // a negative distance is observed as 0
  EXPECT_EQ(paper_noise(4.0, one), 0.0);   // as is an implausible one
}

}  // namespace
}  // namespace ite::robots::hexapod
