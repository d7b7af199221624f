#include "ite/robots/hexapod/robot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/version.hpp"
#include "ite/io/csv.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/emitter_config.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/robots/hexapod/descriptor_evaluator.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/robots/hexapod/params_io.hpp"
#ifdef ITE_WITH_RENDER
#include "ite/sim/render/scene_renderer.hpp"
#endif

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
    : config_file_(spec.config),
      config_(resolve_config(spec)),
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
  s.subject = fmt::format("the hexapod ({}, slope {} deg)", damage_.to_string(), config_.slope_deg);
  s.default_map = "hexapod_duty";
  return s;
}

std::optional<double> HexapodRobot::reference_performance() const {
  HexapodEvaluator evaluator(model_, world_, evaluation_, factory_);
  return evaluator.run(reference_gait()).fitness_m;
}

// ---- ite eval ----------------------------------------------------------------------------------

namespace {

/// The telemetry of one trial as CSV, one row per physics step.
std::string telemetry_csv(const Telemetry& t) {
  std::vector<std::string> columns{"time_s", "x_m",    "y_m",      "z_m",      "qw",
                                   "qx",     "qy",     "qz",       "vx_m_s",   "vy_m_s",
                                   "vz_m_s", "wx_rad_s", "wy_rad_s", "wz_rad_s"};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    columns.push_back(fmt::format("contact{}", leg));
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (const char* axis : {"x", "y", "z"}) {
      columns.push_back(fmt::format("f{}{}_n", axis, leg));
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    columns.push_back(fmt::format("angle{}_rad", j));
  }
  for (int j = 0; j < kNumJoints; ++j) {
    columns.push_back(fmt::format("torque{}_nm", j));
  }
  io::CsvWriter table(std::move(columns), "the telemetry of ite eval");
  for (std::size_t k = 0; k < t.time_s.size(); ++k) {
    const Eigen::Vector3d& p = t.base_position_m[k];
    const Eigen::Quaterniond& q = t.base_orientation[k];
    const Eigen::Vector3d& v = t.base_linear_velocity_m_s[k];
    const Eigen::Vector3d& w = t.base_angular_velocity_rad_s[k];
    // full precision (the shortest text that reads back as the same double), so that traces
    // can be compared where departures start (1e-9 m and below)
    io::CsvRow row;
    row.add(t.time_s[k]).add(p.x()).add(p.y()).add(p.z());
    row.add(q.w()).add(q.x()).add(q.y()).add(q.z());
    row.add(v.x()).add(v.y()).add(v.z()).add(w.x()).add(w.y()).add(w.z());
    for (const bool c : t.foot_contact[k]) {
      row.add(c);
    }
    for (const Eigen::Vector3d& f : t.foot_force_n[k]) {
      row.add(f.x()).add(f.y()).add(f.z());
    }
    row.add_all(t.joint_angle_rad[k]).add_all(t.joint_torque_nm[k]);
    table.write(row);
  }
  return table.text();
}

const char* status_name(TrialResult::Status s) {
  switch (s) {
    case TrialResult::Status::kAlive:
      return "alive";
    case TrialResult::Status::kDied:
      return "died";
    case TrialResult::Status::kInvalid:
      return "invalid";
  }
  return "?";
}

nlohmann::ordered_json to_json(int line, const TrialResult& r) {
  nlohmann::ordered_json j;
  j["line"] = line;
  j["alive"] = r.alive();
  j["status"] = status_name(r.status);
  if (r.alive()) {
    j["fitness"] = r.fitness_m;
    j["descriptor"] = r.duty_factors;
    j["cell"] = r.cell;
  } else {
    j["fitness"] = nullptr;
    j["descriptor"] = nullptr;
    j["cell"] = nullptr;
  }
  j["reason"] = r.reason;
  return j;
}

std::string fixed_list(const std::array<double, kNumLegs>& v) {
  std::string s;
  for (double x : v) {
    s += fmt::format("{}{:.2f}", s.empty() ? "" : " ", x);
  }
  return s;
}

std::string int_list(const std::array<int, kNumLegs>& v) {
  std::string s;
  for (int x : v) {
    s += fmt::format("{}{}", s.empty() ? "" : " ", x);
  }
  return s;
}

/// the controllers of the request: --reference, --params or --params-file (one of them)
std::vector<ParamsLine> eval_inputs(const run::EvalRequest& r) {
  const int num_sources =
      (r.reference ? 1 : 0) + (r.params.empty() ? 0 : 1) + (r.params_file.empty() ? 0 : 1);
  if (num_sources != 1) {
    throw ConfigError("ite eval: give exactly one of --reference, --params or --params-file");
  }
  if (r.reference) {
    return {{1, reference_gait()}};
  }
  if (!r.params.empty()) {
    return {{1, parse_params(r.params, "--params")}};
  }
  return read_params_file(r.params_file);
}

/// the simulated hexapod of `ite eval`: damaged, on its slope, on its engine, at its step
struct EvalSetup {
  Damage damage;
  EvalConfig config;
  sim::Physics physics{sim::Physics::kOde};
  sim::mujoco::MujocoConfig mujoco;
  sim::WorldConfig world;
};

EvalSetup eval_setup(const run::EvalRequest& r) {
  EvalSetup t;
  if (!std::isfinite(r.slope_deg) || r.slope_deg < -20.0 || r.slope_deg > 20.0) {
    throw ConfigError(fmt::format("--slope {}: expected degrees in [-20, 20]", r.slope_deg));
  }
  t.damage = parse_damages(r.damages);
  if (r.variant == "map") {
    t.config.variant = EvalConfig::Variant::kMapCreation;
  } else if (r.variant == "adaptation") {
    t.config.variant = EvalConfig::Variant::kAdaptation;
  } else {
    throw ConfigError(fmt::format("--variant '{}': expected 'map' or 'adaptation'", r.variant));
  }
  t.physics = sim::parse_physics(r.physics, "--physics");
  if (r.euler_axes != 1 && r.euler_axes != 3) {
    throw ConfigError(fmt::format("--euler-axes {}: expected 1 or 3", r.euler_axes));
  }
  if (r.euler_axes == 3 && t.physics != sim::Physics::kOde) {
    throw ConfigError("--euler-axes 3: the 2015 servo's motor rows exist on ODE only");
  }
  t.world.servo.all_euler_axes = r.euler_axes == 3;
  if (r.dt_s != 0.0 && t.physics == sim::Physics::kMujoco) {
    // MuJoCo: the physics step under the unchanged 0.015 s control step
    if (!std::isfinite(r.dt_s) || r.dt_s <= 0.0 || r.dt_s > 0.015) {
      throw ConfigError(
          fmt::format("--dt {}: expected a MuJoCo physics step in (0, 0.015] s", r.dt_s));
    }
    t.mujoco.timestep_s = r.dt_s;
  } else if (r.dt_s != 0.0) {
    // the same protocol and the same contact spring and damper at another step
    t.world = t.world.with_contact_time_step(t.config.dt_s, r.dt_s);
    t.config = t.config.with_time_step(r.dt_s);
  }
  t.config = t.config.for_physics(t.physics);
  t.world.slope_rad = r.slope_deg * std::numbers::pi / 180.0;
  return t;
}

/// the table of `ite eval` (without --json)
std::string eval_table(const run::EvalRequest& r, const EvalSetup& t,
                       const std::vector<ParamsLine>& inputs,
                       const std::vector<TrialResult>& results) {
  std::string out = fmt::format(
      "hexapod on {}, {}, damage: {}, slope {} deg\n", sim::engine_version(t.physics),
      t.config.variant == EvalConfig::Variant::kMapCreation
          ? "map-creation trial (the 2015 death rules)"
          : "adaptation trial (2015: a fall scores 0 m)",
      t.damage.to_string(), r.slope_deg);
  out += fmt::format("{:>6}  {:<8} {:>10}  {:<29}  {:<11}  {}\n", "line", "status", "distance",
                     "duty factors (legs 0..5)", "cell", "reason");
  for (std::size_t i = 0; i < results.size(); ++i) {
    const TrialResult& res = results[i];
    if (res.alive()) {
      out += fmt::format("{:>6}  {:<8} {:>8.2f} m  {:<29}  {:<11}  {}\n", inputs[i].line,
                         status_name(res.status), res.fitness_m, fixed_list(res.duty_factors),
                         int_list(res.cell), res.reason);
    } else {
      out += fmt::format("{:>6}  {:<8} {:>10}  {:<29}  {:<11}  {}\n", inputs[i].line,
                         status_name(res.status), "-", "-", "-", res.reason);
    }
  }
  return out;
}

}  // namespace

run::EvalReport HexapodRobot::evaluate_controllers(const run::EvalRequest& r) const {
  const std::vector<ParamsLine> inputs = eval_inputs(r);
  const EvalSetup t = eval_setup(r);
  const sim::PlantFactory factory = sim::plant_factory(t.physics, t.mujoco);
  const sim::RobotModel model = build_model(HexapodParams{}, t.damage);
  std::vector<std::array<double, kNumParams>> params;
  params.reserve(inputs.size());
  for (const auto& in : inputs) {
    params.push_back(in.params);
  }
  run::EvalReport report;
  report.threads = std::min<int>(resolve_num_threads(r.threads), static_cast<int>(params.size()));
  if (!r.telemetry.empty() && params.size() != 1) {
    throw ConfigError(
        fmt::format("--telemetry {}: records one trial, but {} controllers were given",
                    r.telemetry.string(), params.size()));
  }
  std::vector<TrialResult> results;
  if (!r.telemetry.empty()) {
    HexapodEvaluator evaluator(model, t.world, t.config, factory);
    Telemetry telemetry;
    results.push_back(evaluator.run(params[0], &telemetry));
    write_file_atomically(r.telemetry, telemetry_csv(telemetry));
  } else {
    const auto on_done = [&](std::size_t done) {
      if (r.on_done) {
        r.on_done(done, params.size());
      }
    };
    results = evaluate_all(model, t.world, t.config, params, report.threads, on_done, factory);
  }
  if (r.json) {
    for (std::size_t i = 0; i < results.size(); ++i) {
      report.text += to_json(inputs[i].line, results[i]).dump() + "\n";
    }
  } else {
    report.text = eval_table(r, t, inputs, results);
  }
  report.evaluations = results.size();
  long steps = 0;
  for (const auto& res : results) {
    steps += res.num_steps;
  }
  report.physics_steps = steps;
  return report;
}

// ---- ite render ------------------------------------------------------------------------------

namespace {

/// the controller of `ite render` and its words for the caption
struct RenderedController {
  std::vector<double> genome;
  std::string what;
};

RenderedController render_controller(const run::RenderRequest& r) {
  const int num_sources = (r.reference ? 1 : 0) + (r.params.empty() ? 0 : 1) +
                          (r.map.empty() ? 0 : 1);
  if (num_sources != 1) {
    throw ConfigError("ite render: give exactly one of --reference, --params or --map (with "
                      "--entry)");
  }
  const std::string variant = r.variant.empty() ? "adaptation" : r.variant;
  if (variant != "map" && variant != "adaptation") {
    throw ConfigError(fmt::format("--variant '{}': expected 'map' or 'adaptation'", variant));
  }
  const double duration_s = r.duration_s.value_or(5.0);
  if (!(duration_s > 0.0 && duration_s <= 60.0)) {
    throw ConfigError(fmt::format("--duration {}: expected 0..60 s", duration_s));
  }
  RenderedController c;
  if (r.reference) {
    const auto ref = reference_gait();
    c.genome.assign(ref.begin(), ref.end());
    c.what = "the reference tripod gait";
    return c;
  }
  if (!r.params.empty()) {
    const auto p = parse_params(r.params, "--params");
    c.genome.assign(p.begin(), p.end());
    c.what = "--params";
    return c;
  }
  const io::MapFile map = io::read_map(r.map);
  if (map.info.robot != "hexapod" || map.genome_dim != kNumParams) {
    throw ConfigError(fmt::format("--map {}: a {} map with {} parameters; ite render draws the "
                                  "hexapod (36 parameters)",
                                  r.map.string(), map.info.robot, map.genome_dim));
  }
  if (r.entry < 0 || static_cast<std::size_t>(r.entry) >= map.elites.size()) {
    throw ConfigError(fmt::format("--entry {}: expected an entry index of {} in 0..{}", r.entry,
                                  r.map.string(), map.elites.size() - 1));
  }
  const qd::Elite& e = map.elites[static_cast<std::size_t>(r.entry)];
  c.genome = e.genome;
  c.what = fmt::format("map entry {} (cell {}, {:.2f} m in the map)", r.entry, e.cell_index,
                       e.fitness);
  return c;
}

#ifdef ITE_WITH_RENDER
/// draws the recorded trial: the sample nearest to each frame's time, the camera following
/// the robot on the ground's plane (without its bobbing)
void draw_trial(const sim::RobotModel& model, const sim::WorldConfig& world,
                const EvalConfig& config, const Telemetry& telemetry, const run::RenderRequest& r,
                const std::string& caption, const std::function<void(run::Image)>& frame) {
  sim::render::RenderConfig rc;
  rc.width = r.width;
  rc.height = r.height;
  sim::render::SceneRenderer renderer(model, world, rc);
  const Eigen::Vector3d start = telemetry.base_position_m.front();
  const double dt = config.dt_s;
  const auto num_frames =
      static_cast<int>(std::floor(telemetry.time_s.back() * r.fps + 1e-9)) + 1;
  std::vector<sim::render::BodyPose> poses(model.bodies.size());
  for (int f = 0; f < num_frames; ++f) {
    // samples are taken after each step: sample k is at (k + 1) dt
    const double t = f / r.fps;
    const long nearest = std::lround(t / dt) - 1;
    const auto k = static_cast<std::size_t>(
        std::clamp(nearest, 0L, static_cast<long>(telemetry.time_s.size()) - 1));
    for (std::size_t b = 0; b < poses.size(); ++b) {
      poses[b].position_m = telemetry.body_position_m[k][b];
      poses[b].orientation = telemetry.body_orientation[k][b];
    }
    const Eigen::Vector3d base = telemetry.base_position_m[k];
    const Eigen::Vector3d look_at(base.x(), base.y(), start.z());
    sim::render::Image image = renderer.render(
        poses, look_at,
        fmt::format("{}\nt = {:.2f} s   forward {:+.2f} m", caption, telemetry.time_s[k],
                    base.y() - start.y()));
    frame(run::Image{.width = image.width, .height = image.height, .rgb = std::move(image.rgb)});
  }
}
#endif

}  // namespace

std::string HexapodRobot::render_trial(const run::RenderRequest& r,
                                       const std::function<void(run::Image)>& frame) const {
  if (!config_file_.empty()) {
    throw ConfigError("--robot-config is for --robot mjcf:FILE.xml");
  }
  const RenderedController c = render_controller(r);
  if (!std::isfinite(r.slope_deg) || r.slope_deg < -20.0 || r.slope_deg > 20.0) {
    throw ConfigError(fmt::format("--slope {}: expected degrees in [-20, 20]", r.slope_deg));
  }
  const Damage damage = parse_damages(r.damages);
  const std::string physics_name = r.physics.empty() ? "ode" : r.physics;
  const std::string caption =
      fmt::format("ite: {} ({}, slope {} deg, {})", c.what, damage.to_string(), r.slope_deg,
                  physics_name == "mujoco" ? "MuJoCo" : "ODE");
  if (r.log) {
    r.log(fmt::format("ite render: {} on the hexapod ({}), {} x {} at {} fps -> {}\n", c.what,
                      damage.to_string(), r.width, r.height, r.fps, r.out.string()));
  }
  const sim::RobotModel model = build_model(HexapodParams{}, damage);
  sim::WorldConfig world;
  world.slope_rad = r.slope_deg * std::numbers::pi / 180.0;
  EvalConfig config;
  config.variant = r.variant == "map" ? EvalConfig::Variant::kMapCreation
                                      : EvalConfig::Variant::kAdaptation;
  config.duration_s = r.duration_s.value_or(5.0);
  config.stop_at_death = false;  // show the whole trial
  const sim::Physics physics = sim::parse_physics(physics_name, "--physics");
  config = config.for_physics(physics);
  config.validate();
  HexapodEvaluator robot(model, world, config, sim::plant_factory(physics));
  Telemetry telemetry;
  telemetry.record_body_poses = true;
  const TrialResult result = robot.run(c.genome, &telemetry);
  if (telemetry.time_s.empty()) {
    throw SimError(fmt::format("the trial produced no samples to render ({})", result.reason));
  }
#ifdef ITE_WITH_RENDER
  draw_trial(model, world, config, telemetry, r, caption, frame);
#else
  (void)frame;
  throw ConfigError("ite render: this ite was built without rendering (ITE_WITH_RENDER)");
#endif
  return fmt::format("{:.2f} m{}", result.fitness_m,
                     result.reason.empty() ? "" : " (" + result.reason + ")");
}

}  // namespace ite::robots::hexapod
