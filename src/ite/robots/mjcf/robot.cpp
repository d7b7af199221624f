#include "ite/robots/mjcf/robot.hpp"

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "ite/core/error.hpp"
#include "ite/core/inapplicable_flags.hpp"
#include "ite/core/genome_text.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/version.hpp"
#include "ite/io/toml_config.hpp"
#include "ite/qd/grid.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/robots/mjcf/evaluator.hpp"
#include "ite/sim/physics.hpp"
#ifdef ITE_WITH_RENDER
#include "ite/sim/render/scene_renderer.hpp"
#endif

namespace ite::robots::mjcf {

namespace {

bool is_mjcf_name(const std::string& robot) { return robot.rfind("mjcf:", 0) == 0; }

/// the robot config a spec names: its own, or FILE.toml beside FILE.xml
std::filesystem::path robot_config_path(const std::string& robot,
                                        const std::filesystem::path& robot_config) {
  if (!robot_config.empty()) {
    return robot_config;
  }
  std::filesystem::path config = parse_robot_flag(robot);
  config.replace_extension(".toml");
  return config;
}

MjcfRobotConfig load_robot_config_file(const std::string& robot,
                                       const std::filesystem::path& config) {
  if (!std::filesystem::exists(config)) {
    throw ConfigError(fmt::format("--robot {}: no robot config {} (give --robot-config FILE.toml)",
                                  robot, config.string()));
  }
  return load_robot_config(config, parse_robot_flag(robot));
}

/// the spec's fields that an MJCF robot does not have
void refuse_inapplicable(const run::RobotSpec& spec) {
  if (!spec.physics.empty() && spec.physics != "mujoco") {
    throw ConfigError(fmt::format("--physics {}: an MJCF robot ({}) is simulated with mujoco",
                                  spec.physics, spec.name));
  }
  if (!spec.descriptor.empty() && spec.descriptor != "duty") {
    throw ConfigError(fmt::format("--descriptor {}: an MJCF robot's ({}) descriptor is the duty "
                                  "factor of each foot (duty)",
                                  spec.descriptor, spec.name));
  }
  if (!spec.variant.empty() && spec.variant != "map" && spec.variant != "adaptation") {
    throw ConfigError(fmt::format("variant '{}': expected 'map' or 'adaptation' (an MJCF robot "
                                  "has one trial: its robot config's)",
                                  spec.variant));
  }
  if (!spec.target.empty()) {
    throw ConfigError(fmt::format("target: an MJCF robot ({}) walks; a target to reach is the "
                                  "arm's",
                                  spec.name));
  }
}

}  // namespace

MjcfRobotConfig load_robot_config_of(const std::string& robot,
                                     const std::filesystem::path& robot_config) {
  return load_robot_config_file(robot, robot_config_path(robot, robot_config));
}

void apply_damages(MjcfRobotConfig& config, const std::vector<std::string>& damages) {
  for (const std::string& d : damages) {
    std::size_t start = 0;
    while (start <= d.size()) {
      const std::size_t comma = std::min(d.find(',', start), d.size());
      const std::string one = d.substr(start, comma - start);
      if (one.rfind("missing:", 0) == 0 && one.size() > 8) {
        config.missing_bodies.push_back(one.substr(8));
      } else if (one.rfind("unpowered:", 0) == 0 && one.size() > 10) {
        config.unpowered_actuators.push_back(one.substr(10));
      } else {
        throw ConfigError(
            fmt::format("--damage '{}': expected missing:BODY (the body and everything below it "
                        "removed) or unpowered:ACTUATOR (it exerts nothing) for an MJCF robot",
                        one));
      }
      start = comma + 1;
    }
  }
}

std::string condition_of(const MjcfRobotConfig& config) {
  std::string text;
  for (const std::string& b : config.missing_bodies) {
    text += fmt::format("{}missing {}", text.empty() ? "" : ", ", b);
  }
  for (const std::string& a : config.unpowered_actuators) {
    text += fmt::format("{}unpowered {}", text.empty() ? "" : ", ", a);
  }
  if (text.empty()) {
    text = "intact";
  }
  if (config.slope_rad != 0.0) {
    text += fmt::format(", slope {:g} deg", config.slope_rad * 180.0 / std::numbers::pi);
  }
  return text;
}

std::string file_fingerprint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError("cannot read " + path.string());
  }
  std::uint64_t h = 14695981039346656037ULL;
  char c = 0;
  while (in.get(c)) {
    h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  }
  return fmt::format("{:016x}", h);
}

namespace {

/// The one field list of an MJCF map run's DIR/config.toml (every key required).
template <typename Archive>
void visit_fields(Archive& a, MjcfMapRunConfig& c) {
  std::string robot_config = c.robot_config.string();
  a.table("map", [&](Archive& m) {
    m.field("robot", c.robot, {.required = true});
    m.field("robot_config", robot_config, {.required = true});
    m.field("evaluations", c.evaluations, {.required = true});
    m.field("seed", c.seed, {.required = true});
    m.field("checkpoint_every", c.checkpoint_every, {.required = true, .min = 1});
  });
  a.table("fingerprints", [&](Archive& f) {
    f.field("model", c.model_fingerprint, {.required = true});
    f.field("robot_config", c.config_fingerprint, {.required = true});
  });
  c.robot_config = robot_config;
}

}  // namespace

std::string MjcfMapRunConfig::to_toml() const {
  return io::write_toml(
      *this, [](io::TomlWriter& w, MjcfMapRunConfig& c) { visit_fields(w, c); },
      "# ite map run of a user's MJCF robot (docs/mujoco.md); resume with ite map --resume\n");
}

bool is_map_run_config(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    return false;
  }
  try {
    const toml::table root = toml::parse_file(path.string());
    return root["map"].is_table();
  } catch (const toml::parse_error&) {
    return false;  // the robot config's reader says where
  }
}

MjcfMapRunConfig load_map_run_config(const std::filesystem::path& path) {
  MjcfMapRunConfig c;
  io::read_toml_file(path, c, [](io::TomlReader& r, MjcfMapRunConfig& config) {
    visit_fields(r, config);
  });
  if (!is_mjcf_name(c.robot)) {
    throw ConfigError(fmt::format("{}: map.robot = '{}', expected mjcf:FILE.xml", path.string(),
                                  c.robot));
  }
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string*>{"map.robot_config", &c.robot_config.native()},
        {"fingerprints.model", &c.model_fingerprint},
        {"fingerprints.robot_config", &c.config_fingerprint}}) {
    if (value->empty()) {
      throw ConfigError(fmt::format("{}: {} is empty, expected a value", path.string(), key));
    }
  }
  return c;
}

MjcfRobot::MjcfRobot(const run::RobotSpec& spec) : spec_(spec) {
  (void)parse_robot_flag(spec.name);
  refuse_inapplicable(spec);
  const bool resumed = is_map_run_config(spec.config);
  if (resumed) {
    run_ = load_map_run_config(spec.config);
    if (spec.name != run_.robot) {
      throw ConfigError(fmt::format("--robot {}: the run in {} is a map of {}", spec.name,
                                    spec.config.parent_path().string(), run_.robot));
    }
  } else {
    run_.robot = spec.name;
    run_.robot_config = std::filesystem::absolute(robot_config_path(spec.name, spec.config));
  }
  if (spec.seed) {
    run_.seed = *spec.seed;
  }
  if (spec.evaluations) {
    run_.evaluations = *spec.evaluations;
  }
  if (spec.checkpoint_every) {
    if (*spec.checkpoint_every < 1) {
      throw ConfigError(fmt::format("checkpoint_every = {}, expected an integer >= 1 "
                                    "(generations)",
                                    *spec.checkpoint_every));
    }
    run_.checkpoint_every = *spec.checkpoint_every;
  }
  // a resumed run loads the config it recorded (absolute); a new one the path as given
  MjcfRobotConfig config = load_robot_config_file(
      run_.robot, resumed ? run_.robot_config : robot_config_path(spec.name, spec.config));
  const std::string model_print = file_fingerprint(config.model_path);
  const std::string config_print = file_fingerprint(run_.robot_config);
  if (resumed && (model_print != run_.model_fingerprint
                  || config_print != run_.config_fingerprint)) {
    const bool model_changed = model_print != run_.model_fingerprint;
    throw ConfigError(fmt::format(
        "ite map --resume {}: {} changed since the run started (FNV-1a {} then, {} now); a map "
        "is made on one robot: start a new run with --out",
        spec.config.parent_path().string(),
        model_changed ? config.model_path.string() : run_.robot_config.string(),
        model_changed ? run_.model_fingerprint : run_.config_fingerprint,
        model_changed ? model_print : config_print));
  }
  run_.model_fingerprint = model_print;
  run_.config_fingerprint = config_print;
  apply_damages(config, spec.damages);
  if (spec.slope_deg) {
    const double slope_deg = *spec.slope_deg;
    if (!std::isfinite(slope_deg) || slope_deg < -20.0 || slope_deg > 20.0) {
      throw ConfigError(fmt::format("--slope {}: expected degrees in [-20, 20]", slope_deg));
    }
    config.slope_rad = slope_deg * std::numbers::pi / 180.0;
  }
  condition_ = condition_of(config);
  model_ = std::make_unique<MjcfModel>(std::move(config));
}

std::string MjcfRobot::description() const {
  return fmt::format("{} on {} ({} signal groups, {} feet)", run_.robot,
                     sim::engine_version(sim::Physics::kMujoco), model_->config().signals.size(),
                     model_->config().num_feet());
}

std::size_t MjcfRobot::genome_dim() const {
  return static_cast<std::size_t>(model_->config().genome_dim());
}

std::size_t MjcfRobot::descriptor_dim() const {
  return static_cast<std::size_t>(model_->config().num_feet());
}

std::unique_ptr<qd::Evaluator> MjcfRobot::make_evaluator() const {
  return std::make_unique<MjcfEvaluator>(*model_);
}

run::MapSettings MjcfRobot::map_settings() const {
  const MjcfRobotConfig& c = model_->config();
  run::MapSettings s;
  s.genome_dim = genome_dim();
  s.descriptor_dim = descriptor_dim();
  s.make_cells = [num_feet = descriptor_dim()](int /*threads*/) {
    qd::GridConfig grid;
    grid.cells_per_dim.assign(num_feet, 5);
    grid.lower.assign(num_feet, 0.0);
    grid.upper.assign(num_feet, 1.0);
    grid.binning = qd::BinningMode::kRound;
    return qd::CellSpace(qd::Grid(grid));
  };
  s.make_emitter = [genome_dim = genome_dim()]() -> std::unique_ptr<qd::Emitter> {
    qd::SampledEmitterConfig emitter;
    emitter.genome_dim = genome_dim;
    return std::make_unique<qd::SampledEmitter>(emitter);
  };
  s.map_elites.seed = run_.seed;
  s.evaluations = run_.evaluations;
  s.checkpoint_every = run_.checkpoint_every;
  s.info.robot = run_.robot;
  s.info.descriptor = "duty";
  s.info.emitter = "sampled";
  s.info.physics = "mujoco";
  s.info.engine = sim::engine_version(sim::Physics::kMujoco);
  s.info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  s.info.seed = run_.seed;
  s.info.evaluation = {{"duration_s", fmt::format("{}", c.duration_s)},
                       {"control_dt_s", fmt::format("{}", c.control_dt_s)},
                       {"robot_config", run_.robot_config.string()}};
  s.config_toml = run_.to_toml();
  return s;
}

void MjcfRobot::check_map(const io::MapFile& map, const std::string& where) const {
  const MjcfRobotConfig& config = model_->config();
  if (static_cast<int>(map.genome_dim) != config.genome_dim()) {
    throw ConfigError(fmt::format("{}: {} parameters per controller, the robot's config "
                                  "has {} (3 per signal group)",
                                  where, map.genome_dim, config.genome_dim()));
  }
  if (!map.elites.empty()
      && static_cast<int>(map.elites.front().descriptor.size()) != config.num_feet()) {
    throw ConfigError(fmt::format("{}: descriptors of {} values, the robot's config has {} "
                                  "feet",
                                  where, map.elites.front().descriptor.size(), config.num_feet()));
  }
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("{}: the map has no entries", where));
  }
}

adapt::Repertoire MjcfRobot::repertoire(const io::MapFile& map) const {
  return adapt::Repertoire::from_elites(map.elites);
}

run::AdaptationSettings MjcfRobot::adaptation_settings() const {
  run::AdaptationSettings s;
  s.bo_params.genome_dim = model_->config().genome_dim();
  s.default_noise = "none";
  s.subject = fmt::format("{} ({})", run_.robot, condition_);
  return s;
}

namespace {

/// an MJCF robot's genome text (--params, --params-file): the reader of every robot
GenomeText genome_text(std::size_t dim) {
  return GenomeText{.genome_dim = dim,
                    .prefixed_dim = 0,
                    .what = "parameters in [0, 1] (3 per signal group)"};
}

/// one evaluated controller as `ite eval --robot mjcf:...` reports it
std::string eval_line(int line, const qd::Evaluation& r, bool json) {
  if (json) {
    nlohmann::ordered_json j;
    j["line"] = line;
    j["alive"] = r.valid;
    j["fitness"] = r.valid ? nlohmann::json(r.fitness) : nlohmann::json(nullptr);
    j["descriptor"] = r.valid ? nlohmann::json(r.descriptor) : nlohmann::json(nullptr);
    j["reason"] = r.reason;
    return j.dump() + "\n";
  }
  if (r.valid) {
    std::string duty;
    for (double d : r.descriptor) {
      duty += fmt::format(" {:.2f}", d);
    }
    return fmt::format("{:>6}  alive {:>8.3f} m  duty factors{}\n", line, r.fitness, duty);
  }
  return fmt::format("{:>6}  invalid  {}\n", line, r.reason);
}

}  // namespace

run::EvalReport MjcfRobot::evaluate_controllers(const run::EvalRequest& r) const {
  InapplicableFlags refused;
  refused.check(r.reference, "--reference");
  refused.check(r.variant != "map", "--variant");
  refused.check(r.dt_s != 0.0, "--dt");
  refused.check(!r.telemetry.empty(), "--telemetry");
  refused.check(r.euler_axes != 1, "--euler-axes");
  refused.check(r.physics != "ode" && r.physics != "mujoco", "--physics");
  refused.throw_if_any("--robot " + spec_.name,
                       "an MJCF robot (its trial comes from its robot config, on MuJoCo)");
  run::RobotSpec spec = spec_;
  if (!r.damages.empty()) {
    spec.damages = r.damages;
  }
  if (r.slope_deg != 0.0) {
    spec.slope_deg = r.slope_deg;
  }
  const MjcfRobot robot(spec);  // damaged, on its slope
  const std::size_t dim = robot.genome_dim();
  std::vector<GenomeLine> genomes;
  if (r.params.empty() == r.params_file.empty()) {
    throw ConfigError("ite eval --robot mjcf:...: give exactly one of --params or --params-file");
  }
  if (!r.params.empty()) {
    genomes.push_back({1, parse_genome_text(r.params, "--params", genome_text(dim))});
  } else {
    genomes = read_genome_file(r.params_file, genome_text(dim));
  }
  std::vector<qd::Evaluation> results(genomes.size());
  run::EvalReport report;
  report.threads = std::min<int>(resolve_num_threads(r.threads), static_cast<int>(genomes.size()));
  parallel_for_each_index(
      genomes.size(), report.threads, [&] { return robot.make_evaluator(); },
      [&](qd::Evaluator& e, std::size_t i) { results[i] = e.evaluate(genomes[i].genome); });
  if (!r.json) {
    report.text = fmt::format("{} on {} ({}): {} signal groups, {} feet\n", spec_.name,
                              sim::engine_version(sim::Physics::kMujoco), robot.condition(),
                              dim / 3, robot.descriptor_dim());
  }
  for (std::size_t i = 0; i < results.size(); ++i) {
    report.text += eval_line(genomes[i].line, results[i], r.json);
  }
  report.evaluations = results.size();
  return report;
}

// ---- ite render ------------------------------------------------------------------------------

namespace {

/// the damaged robot's config for `ite render`: damages, slope, trial length
MjcfRobotConfig render_config(const run::RobotSpec& spec, const run::RenderRequest& r) {
  MjcfRobotConfig config = load_robot_config_of(spec.name, spec.config);
  apply_damages(config, r.damages);
  if (!std::isfinite(r.slope_deg) || r.slope_deg < -20.0 || r.slope_deg > 20.0) {
    throw ConfigError(fmt::format("--slope {}: expected degrees in [-20, 20]", r.slope_deg));
  }
  config.slope_rad = r.slope_deg * std::numbers::pi / 180.0;
  if (r.duration_s) {
    if (!(*r.duration_s > 0.0 && *r.duration_s <= 60.0)) {
      throw ConfigError(fmt::format("--duration {}: expected 0..60 s", *r.duration_s));
    }
    config.duration_s = *r.duration_s;
  }
  if (!(std::isfinite(r.fps) && r.fps >= 1.0 && r.fps <= 240.0)) {
    throw ConfigError(fmt::format("--fps {}: expected 1..240 frames per second", r.fps));
  }
  return config;
}

/// the controller: --params, or a map entry; `what` says which for the caption
std::vector<double> render_genome(const run::RenderRequest& r, const MjcfModel& robot,
                                  std::string& what) {
  const auto dim = static_cast<std::size_t>(robot.config().genome_dim());
  if (r.params.empty() == r.map.empty()) {
    throw ConfigError("ite render --robot mjcf:...: give exactly one of --params or --map (with "
                      "--entry)");
  }
  if (!r.params.empty()) {
    what = "--params";
    return parse_genome_text(r.params, "--params", genome_text(dim));
  }
  const io::MapFile map = io::read_map(r.map);
  if (map.genome_dim != dim) {
    throw ConfigError(fmt::format("--map {}: {} parameters per controller, the robot's config "
                                  "has {} (3 per signal group)",
                                  r.map.string(), map.genome_dim, dim));
  }
  if (r.entry < 0 || static_cast<std::size_t>(r.entry) >= map.elites.size()) {
    throw ConfigError(fmt::format("--entry {}: expected an entry index of {} in 0..{}", r.entry,
                                  r.map.string(), map.elites.size() - 1));
  }
  const qd::Elite& e = map.elites[static_cast<std::size_t>(r.entry)];
  what = fmt::format("map entry {} (cell {}, {:.2f} m in the map)", r.entry, e.cell_index,
                     e.fitness);
  return e.genome;
}

#ifdef ITE_WITH_RENDER
/// draws the trial's samples (at 0, dt, 2 dt, ...), the camera following the base body on its
/// floor (without its bobbing)
void draw_trial(const MjcfModel& robot, const std::vector<double>& qpos, const std::string& caption,
                const run::RenderRequest& r, const std::function<void(run::Image)>& frame) {
  sim::render::RenderConfig rc;
  rc.width = r.width;
  rc.height = r.height;
  rc.validate();
  const auto nq = static_cast<std::size_t>(robot.num_qpos());
  const std::size_t num_samples = qpos.size() / nq;
  sim::render::ModelRenderer renderer(robot.model().get(), rc);
  const auto sample = [&](std::size_t k) {
    return std::span<const double>(qpos.data() + k * nq, nq);
  };
  const MjcfRobotConfig& config = robot.config();
  const Eigen::Vector3d start = renderer.body_position(sample(0), robot.base_body());
  const Eigen::Vector3d forward(config.forward_axis[0], config.forward_axis[1],
                                config.forward_axis[2]);
  const double dt = config.control_dt_s;
  const auto num_frames = static_cast<int>(
      std::floor(static_cast<double>(num_samples - 1) * dt * r.fps + 1e-9)) + 1;
  for (int f = 0; f < num_frames; ++f) {
    const double t = f / r.fps;
    const auto k = std::min(static_cast<std::size_t>(std::lround(t / dt)), num_samples - 1);
    const Eigen::Vector3d base = renderer.body_position(sample(k), robot.base_body());
    const Eigen::Vector3d look_at(base.x(), base.y(), start.z());
    sim::render::Image image = renderer.render(
        sample(k), look_at,
        fmt::format("{}\nt = {:.2f} s   forward {:+.2f} m", caption,
                    static_cast<double>(k) * dt, (base - start).dot(forward)));
    frame(run::Image{.width = image.width, .height = image.height, .rgb = std::move(image.rgb)});
  }
}
#endif

}  // namespace

std::string MjcfRobot::render_trial(const run::RenderRequest& r,
                                    const std::function<void(run::Image)>& frame) const {
  InapplicableFlags refused;
  refused.check(r.reference, "--reference");
  refused.check(!r.variant.empty(), "--variant");
  refused.check(!r.physics.empty() && r.physics != "mujoco", "--physics");
  refused.throw_if_any("ite render --robot " + spec_.name,
                       "an MJCF robot (MuJoCo runs its own trial: the robot config's)");
  MjcfRobotConfig config = render_config(spec_, r);
  const std::string condition = condition_of(config);
  const MjcfModel robot(std::move(config));
  std::string what;
  const std::vector<double> genome = render_genome(r, robot, what);
#ifdef ITE_WITH_RENDER
  {
    sim::render::RenderConfig rc;
    rc.width = r.width;
    rc.height = r.height;
    rc.validate();
  }
#endif
  if (r.log) {
    r.log(fmt::format("ite render: {} on {} ({}), {} x {} at {} fps -> {}\n", what, spec_.name,
                      condition, r.width, r.height, r.fps, r.out.string()));
  }
  MjcfEvaluator evaluator(robot);
  std::vector<double> qpos;
  const qd::Evaluation trial = evaluator.run(genome, &qpos);
  if (qpos.size() / static_cast<std::size_t>(robot.num_qpos()) == 0) {
    throw SimError(fmt::format("the trial produced no samples to render ({})", trial.reason));
  }
#ifdef ITE_WITH_RENDER
  draw_trial(robot, qpos,
             fmt::format("ite: {} ({}, {}, MuJoCo)", what, spec_.name.substr(5), condition), r,
             frame);
#else
  (void)frame;
  throw ConfigError("ite render: this ite was built without rendering (ITE_WITH_RENDER)");
#endif
  return fmt::format("{:.3f} m{}", trial.fitness,
                     trial.valid ? "" : " (invalid: " + trial.reason + ")");
}

}  // namespace ite::robots::mjcf
