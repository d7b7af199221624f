#include "ite/robots/hexapod/robot.hpp"

#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/core/version.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/emitter_config.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/robots/hexapod/descriptor_evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::robots::hexapod {

namespace {

/// the spec's config file with the spec's fields over it, checked
MapRunConfig resolve_config(const run::RobotSpec& spec) {
  if (spec.name != "hexapod") {
    throw ConfigError(fmt::format("robot '{}': expected hexapod", spec.name));
  }
  if (!spec.target.empty()) {
    throw ConfigError("target: the hexapod walks; a target to reach is the arm's");
  }
  MapRunConfig c;
  if (!spec.config.empty()) {
    load_map_config(spec.config, c);
  }
  if (!spec.descriptor.empty()) {
    c.descriptor = spec.descriptor;
  }
  if (spec.seed) {
    c.seed = *spec.seed;
  }
  if (!spec.physics.empty()) {
    c.physics = spec.physics;
  }
  if (spec.evaluations) {
    c.evaluations = *spec.evaluations;
  }
  if (spec.checkpoint_every) {
    c.checkpoint_every = *spec.checkpoint_every;
  }
  if (!spec.damages.empty()) {
    c.damage = spec.damages;
  }
  if (spec.slope_deg) {
    c.slope_deg = *spec.slope_deg;
  }
  if (spec.variant == "map") {
    c.evaluation.variant = EvalConfig::Variant::kMapCreation;
  } else if (spec.variant == "adaptation") {
    c.evaluation.variant = EvalConfig::Variant::kAdaptation;
  } else if (!spec.variant.empty()) {
    throw ConfigError(fmt::format("variant '{}': expected 'map' or 'adaptation'", spec.variant));
  }
  c.map_elites.seed = c.seed;
  c.validate();
  return c;
}

}  // namespace

sim::WorldConfig world_of(const MapRunConfig& c, sim::Physics physics) {
  sim::WorldConfig world;
  world.slope_rad = c.slope_deg * std::numbers::pi / 180.0;
  const double dt_2015 = EvalConfig{}.dt_s;
  if (physics == sim::Physics::kOde && c.evaluation.dt_s != dt_2015) {
    world = world.with_contact_time_step(dt_2015, c.evaluation.dt_s);
  }
  return world;
}

io::MapInfo map_info_of(const MapRunConfig& c) {
  io::MapInfo info;
  info.robot = c.robot;
  info.descriptor = c.descriptor;
  info.damage = parse_damages(c.damage).to_string();
  info.emitter = qd::describe_emitter(c.emitter, c.map_elites.batch_size);
  info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  info.physics = c.physics;
  info.engine = sim::engine_version(sim::parse_physics(c.physics, "physics"));
  info.seed = c.seed;
  info.evaluation = {
      {"variant", c.evaluation.variant == EvalConfig::Variant::kMapCreation ? "map"
                                                                             : "adaptation"},
      {"duration_s", fmt::format("{}", c.evaluation.duration_s)},
      {"dt_s", fmt::format("{}", c.evaluation.dt_s)},
      {"slope_deg", fmt::format("{}", c.slope_deg)}};
  return info;
}

HexapodRobot::HexapodRobot(const run::RobotSpec& spec)
    : config_(resolve_config(spec)),
      damage_(parse_damages(config_.damage)),
      physics_(sim::parse_physics(config_.physics, "--physics")),
      model_(build_model(HexapodParams{}, damage_)),
      world_(world_of(config_, physics_)),
      evaluation_(config_.evaluation.for_physics(physics_)),
      factory_(sim::plant_factory(physics_)),
      descriptor_dim_(descriptor_spec(config_.descriptor).grid.lower.size()) {}

std::string HexapodRobot::description() const {
  return fmt::format("{} on {} ({})", config_.robot, sim::engine_version(physics_),
                     damage_.to_string());
}

std::unique_ptr<qd::Evaluator> HexapodRobot::make_evaluator() const {
  return std::make_unique<DescriptorEvaluator>(model_, world_, evaluation_, factory_,
                                               config_.descriptor);
}

run::MapSettings HexapodRobot::map_settings() const {
  run::MapSettings s;
  s.genome_dim = kNumParams;
  s.descriptor_dim = descriptor_dim_;
  s.make_cells = [c = config_](int threads) -> qd::CellSpace {
    // the descriptor's grid, or a CVT over the same box (saved with the map)
    const DescriptorSpec spec = descriptor_spec(c.descriptor);
    if (c.cells != "cvt") {
      return qd::Grid(spec.grid);
    }
    qd::CvtConfig cvt;
    cvt.num_centroids = c.cvt_cells;
    cvt.num_samples = c.cvt_samples;
    cvt.lower = spec.grid.lower;
    cvt.upper = spec.grid.upper;
    cvt.seed = c.seed;
    return qd::Cvt::build(cvt, threads);
  };
  s.make_emitter = [emitter = config_.emitter, batch = config_.map_elites.batch_size] {
    return qd::make_emitter(emitter, kNumParams, batch);
  };
  s.map_elites = config_.map_elites;
  s.evaluations = config_.evaluations;
  s.checkpoint_every = config_.checkpoint_every;
  s.info = map_info_of(config_);
  s.config_toml = config_.to_toml();
  return s;
}

void HexapodRobot::check_map(const io::MapFile& map, const std::string& where) const {
  if (map.info.robot != "hexapod" || map.genome_dim != static_cast<std::size_t>(kNumParams)) {
    throw ConfigError(fmt::format("{}: a {} map with {} parameters; ite adapt drives the "
                                  "hexapod (36 parameters)",
                                  where, map.info.robot, map.genome_dim));
  }
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("{}: the map has no entries", where));
  }
}

adapt::Repertoire HexapodRobot::repertoire(const io::MapFile& map) const {
  return adapt::Repertoire::from_elites(map.elites);
}

run::AdaptationSettings HexapodRobot::adaptation_settings() const {
  run::AdaptationSettings s;
  s.bo_params.genome_dim = kNumParams;
  const auto reference = reference_gait();
  s.start.assign(reference.begin(), reference.end());
  s.default_noise = "paper";
  return s;
}

}  // namespace ite::robots::hexapod
