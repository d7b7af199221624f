// `ite eval` and `ite map` on a user's own robot: --robot mjcf:FILE.xml (docs/mujoco.md).
#include "apps/ite/mjcf_commands.hpp"

#include "apps/ite/commands.hpp"
#include "apps/ite/map_run.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "ite/core/error.hpp"
#ifdef ITE_WITH_MUJOCO
#include "ite/core/parallel.hpp"
#include "ite/core/version.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/robots/mjcf/evaluator.hpp"
#include "ite/robots/mjcf/robot_config.hpp"
#include "ite/sim/physics.hpp"
#ifdef ITE_WITH_RENDER
#include "apps/ite/video.hpp"
#include "ite/sim/render/scene_renderer.hpp"
#endif
#endif

namespace ite::app {

#ifdef ITE_WITH_MUJOCO

namespace {

namespace mj = ite::robots::mjcf;

std::filesystem::path robot_config_path(const std::string& robot,
                                        const std::string& robot_config) {
  if (!robot_config.empty()) {
    return robot_config;
  }
  std::filesystem::path config = mj::parse_robot_flag(robot);
  config.replace_extension(".toml");
  return config;
}

sim::mujoco::MjcfRobotConfig load_robot_config_file(const std::string& robot,
                                                    const std::filesystem::path& config) {
  if (!std::filesystem::exists(config)) {
    throw ConfigError(fmt::format("--robot {}: no robot config {} (give --robot-config FILE.toml)",
                                  robot, config.string()));
  }
  return mj::load_robot_config(config, mj::parse_robot_flag(robot));
}

sim::mujoco::MjcfRobotConfig robot_config_of(const std::string& robot,
                                             const std::string& robot_config) {
  return load_robot_config_file(robot, robot_config_path(robot, robot_config));
}

/// FNV-1a (64 bits) of a file's bytes, as 16 hex digits: a resumed run checks that its robot
/// files did not change
std::string fingerprint(const std::filesystem::path& path) {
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

/// DIR/config.toml of an MJCF robot's map run: what `--resume` needs to rebuild the run
struct MjcfMapRunConfig {
  std::string robot;                   ///< "mjcf:FILE.xml" as given
  std::filesystem::path robot_config;  ///< absolute
  std::uint64_t evaluations{0};
  std::uint64_t seed{1};
  int checkpoint_every{10};
  std::string model_fingerprint;
  std::string config_fingerprint;

  [[nodiscard]] std::string to_toml() const {
    toml::table t;
    t.insert("map", toml::table{{"robot", robot},
                                {"robot_config", robot_config.string()},
                                {"evaluations", static_cast<std::int64_t>(evaluations)},
                                {"seed", static_cast<std::int64_t>(seed)},
                                {"checkpoint_every", checkpoint_every}});
    t.insert("fingerprints", toml::table{{"model", model_fingerprint},
                                         {"robot_config", config_fingerprint}});
    std::ostringstream out;
    out << "# ite map run of a user's MJCF robot (docs/mujoco.md); resume with ite map --resume\n"
        << t << "\n";
    return out.str();
  }
};

MjcfMapRunConfig load_mjcf_run_config(const std::filesystem::path& path) {
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}: {}", path.string(), e.source().begin.line,
                                  std::string(e.description())));
  }
  MjcfMapRunConfig c;
  const auto text = [&](const char* table, const char* key) {
    const auto v = root[table][key].value<std::string>();
    if (!v || v->empty()) {
      throw ConfigError(
          fmt::format("{}: {}.{} is missing or not a string", path.string(), table, key));
    }
    return *v;
  };
  const auto integer = [&](const char* key, std::int64_t least) {
    const auto v = root["map"][key].value<std::int64_t>();
    if (!v || *v < least) {
      throw ConfigError(fmt::format("{}: map.{} is missing or not an integer >= {}",
                                    path.string(), key, least));
    }
    return *v;
  };
  c.robot = text("map", "robot");
  if (!is_mjcf_robot(c.robot)) {
    throw ConfigError(fmt::format("{}: map.robot = '{}', expected mjcf:FILE.xml", path.string(),
                                  c.robot));
  }
  c.robot_config = text("map", "robot_config");
  c.evaluations = static_cast<std::uint64_t>(integer("evaluations", 0));
  c.seed = static_cast<std::uint64_t>(integer("seed", 0));
  c.checkpoint_every = static_cast<int>(integer("checkpoint_every", 1));
  c.model_fingerprint = text("fingerprints", "model");
  c.config_fingerprint = text("fingerprints", "robot_config");
  return c;
}

/// `--damage` values of an MJCF robot (repeatable or comma-separated) and `--slope`
void apply_damages(sim::mujoco::MjcfRobotConfig& config, const std::vector<std::string>& damages,
                   double slope_deg) {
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
  config.slope_rad = slope_flag_rad(slope_deg);
}

std::string damage_description(const sim::mujoco::MjcfRobotConfig& config) {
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

std::vector<double> parse_genome(const std::string& text, int dim, const std::string& where) {
  const std::vector<double> g = parse_number_list(
      text, where, /*commas=*/false,
      [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }, "a number in [0, 1]");
  if (static_cast<int>(g.size()) != dim) {
    throw ConfigError(
        fmt::format("{}: {} numbers, expected {} (3 per signal group)", where, g.size(), dim));
  }
  return g;
}

}  // namespace

bool is_mjcf_robot(const std::string& robot) {
  return robot.rfind("mjcf:", 0) == 0;
}

void run_mjcf_eval(const std::string& robot,
                   const std::string& robot_config,
                   const std::string& params,
                   const std::string& params_file,
                   const std::vector<std::string>& damages,
                   double slope_deg,
                   int threads,
                   bool json) {
  sim::mujoco::MjcfRobotConfig config = robot_config_of(robot, robot_config);
  apply_damages(config, damages, slope_deg);
  const sim::mujoco::MjcfRobot model(config);
  const int dim = model.config().genome_dim();
  std::vector<std::vector<double>> genomes;
  std::vector<int> lines;
  if (params.empty() == params_file.empty()) {
    throw ConfigError("ite eval --robot mjcf:...: give exactly one of --params or --params-file");
  }
  if (!params.empty()) {
    genomes.push_back(parse_genome(params, dim, "--params"));
    lines.push_back(1);
  } else {
    std::ifstream in(params_file);
    if (!in) {
      throw IoError("cannot read --params-file " + params_file);
    }
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      line = line.substr(0, line.find('#'));
      if (line.find_first_not_of(" \t\r") == std::string::npos) {
        continue;
      }
      genomes.push_back(parse_genome(line, dim, fmt::format("{}:{}", params_file, n)));
      lines.push_back(n);
    }
  }
  std::vector<sim::mujoco::MjcfTrial> results(genomes.size());
  parallel_for_each_index(
      genomes.size(), std::min<int>(resolve_num_threads(threads), static_cast<int>(genomes.size())),
      [&] { return std::make_unique<mj::MjcfEvaluator>(model); },
      [&](mj::MjcfEvaluator& e, std::size_t i) { results[i] = e.run(genomes[i]); });
  if (!json) {
    fmt::print("{} on {} ({}): {} signal groups, {} feet\n", robot,
               sim::engine_version(sim::Physics::kMujoco), damage_description(config),
               model.config().signals.size(), model.config().num_feet());
  }
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    if (json) {
      nlohmann::ordered_json j;
      j["line"] = lines[i];
      j["alive"] = r.valid;
      j["fitness"] = r.valid ? nlohmann::json(r.fitness_m) : nlohmann::json(nullptr);
      j["descriptor"] = r.valid ? nlohmann::json(r.duty_factors) : nlohmann::json(nullptr);
      j["reason"] = r.reason;
      fmt::print("{}\n", j.dump());
    } else if (r.valid) {
      std::string duty;
      for (double d : r.duty_factors) {
        duty += fmt::format(" {:.2f}", d);
      }
      fmt::print("{:>6}  alive {:>8.3f} m  duty factors{}\n", lines[i], r.fitness_m, duty);
    } else {
      fmt::print("{:>6}  invalid  {}\n", lines[i], r.reason);
    }
  }
}

void run_mjcf_map(const MjcfMapOptions& opt, Distributed& dist) {
  const std::filesystem::path dir = opt.resume.empty() ? opt.out : opt.resume;
  MjcfMapRunConfig run;
  if (!opt.resume.empty()) {
    if (opt.seed_given || !opt.out.empty() || !opt.robot_config.empty()) {
      throw ConfigError("ite map --resume DIR: the run's settings come from DIR/config.toml; "
                        "only --evals and --threads may be given");
    }
    run = load_mjcf_run_config(dir / "config.toml");
    if (!opt.robot.empty() && opt.robot != run.robot) {
      throw ConfigError(fmt::format("--robot {}: the run in {} is a map of {}", opt.robot,
                                    dir.string(), run.robot));
    }
  } else {
    if (opt.out.empty()) {
      throw ConfigError("ite map --robot mjcf:...: --out DIR is required (or --resume DIR)");
    }
    ite::run::require_new_run_dir(dir);
    run.robot = opt.robot;
    run.robot_config = std::filesystem::absolute(robot_config_path(opt.robot, opt.robot_config));
    run.seed = opt.seed_given ? opt.seed : 1;
  }
  const sim::mujoco::MjcfRobotConfig robot_config =
      load_robot_config_file(run.robot, run.robot_config);
  const std::string model_print = fingerprint(robot_config.model_path);
  const std::string config_print = fingerprint(run.robot_config);
  if (!opt.resume.empty()
      && (model_print != run.model_fingerprint || config_print != run.config_fingerprint)) {
    throw ConfigError(fmt::format(
        "ite map --resume {}: {} changed since the run started (FNV-1a {} then, {} now); a map "
        "is made on one robot: start a new run with --out",
        dir.string(),
        model_print != run.model_fingerprint ? robot_config.model_path.string()
                                             : run.robot_config.string(),
        model_print != run.model_fingerprint ? run.model_fingerprint : run.config_fingerprint,
        model_print != run.model_fingerprint ? model_print : config_print));
  }
  run.model_fingerprint = model_print;
  run.config_fingerprint = config_print;
  if (opt.evals > 0) {
    run.evaluations = opt.evals;
  }
  if (opt.checkpoint_every > 0) {
    run.checkpoint_every = opt.checkpoint_every;
  }
  if (run.evaluations == 0) {
    throw ConfigError("ite map --robot mjcf:...: give the budget with --evals N");
  }
  const sim::mujoco::MjcfRobot model(robot_config);
  const int dim = model.config().genome_dim();
  const auto num_feet = static_cast<std::size_t>(model.config().num_feet());
  ite::run::MapSettings s;
  s.evaluations = run.evaluations;
  s.checkpoint_every = run.checkpoint_every;
  s.map_elites.seed = run.seed;
  qd::SampledEmitterConfig emitter;
  emitter.genome_dim = static_cast<std::size_t>(dim);
  s.make_emitter = [emitter] { return std::make_unique<qd::SampledEmitter>(emitter); };
  s.make_cells = [num_feet](int /*threads*/) {
    qd::GridConfig grid;
    grid.cells_per_dim.assign(num_feet, 5);
    grid.lower.assign(num_feet, 0.0);
    grid.upper.assign(num_feet, 1.0);
    grid.binning = qd::BinningMode::kRound;
    return qd::CellSpace(qd::Grid(grid));
  };
  s.genome_dim = static_cast<std::size_t>(dim);
  s.descriptor_dim = num_feet;
  s.info.robot = run.robot;
  s.info.descriptor = "duty";
  s.info.emitter = "sampled";
  s.info.physics = "mujoco";
  s.info.engine = sim::engine_version(sim::Physics::kMujoco);
  s.info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  s.info.seed = run.seed;
  s.info.evaluation = {{"duration_s", fmt::format("{}", model.config().duration_s)},
                       {"control_dt_s", fmt::format("{}", model.config().control_dt_s)},
                       {"robot_config", model.config().source}};
  s.config_toml = run.to_toml();
  const MapOnlyRobot robot(
      fmt::format("{} on {} ({} signal groups, {} feet)", run.robot,
                  sim::engine_version(sim::Physics::kMujoco), model.config().signals.size(),
                  num_feet),
      std::move(s), [&]() -> std::unique_ptr<qd::Evaluator> {
        return std::make_unique<mj::MjcfEvaluator>(model);
      });
  execute_map_run(robot, {.dir = dir, .resume = !opt.resume.empty(), .threads = opt.threads,
                          .quiet = opt.quiet},
                  dist);
}

namespace {

/// @throws ite::ConfigError if the map's controllers are not `config`'s (3 per signal group)
void check_map_genomes(const io::MapFile& map, const std::string& map_path,
                       const sim::mujoco::MjcfRobotConfig& config) {
  if (static_cast<int>(map.genome_dim) != config.genome_dim()) {
    throw ConfigError(fmt::format("--map {}: {} parameters per controller, the robot's config "
                                  "has {} (3 per signal group)",
                                  map_path, map.genome_dim, config.genome_dim()));
  }
}

}  // namespace

struct MjcfAdaptRobot::Impl {
  std::string condition;
  sim::mujoco::MjcfRobot damaged;
  mj::MjcfEvaluator evaluator;

  explicit Impl(const sim::mujoco::MjcfRobotConfig& config)
      : condition(damage_description(config)), damaged(config), evaluator(damaged) {}
};

MjcfAdaptRobot::MjcfAdaptRobot(const std::string& robot, const std::string& robot_config,
                               const std::vector<std::string>& damages, double slope_deg) {
  sim::mujoco::MjcfRobotConfig config = robot_config_of(robot, robot_config);
  apply_damages(config, damages, slope_deg);
  impl_ = std::make_unique<Impl>(config);
}

MjcfAdaptRobot::~MjcfAdaptRobot() = default;

void MjcfAdaptRobot::check_map(const io::MapFile& map, const std::string& map_path) const {
  const sim::mujoco::MjcfRobotConfig& config = impl_->damaged.config();
  check_map_genomes(map, map_path, config);
  if (!map.elites.empty()
      && static_cast<int>(map.elites.front().descriptor.size()) != config.num_feet()) {
    throw ConfigError(fmt::format("--map {}: descriptors of {} values, the robot's config has {} "
                                  "feet",
                                  map_path, map.elites.front().descriptor.size(),
                                  config.num_feet()));
  }
}

SimulatedTrial MjcfAdaptRobot::run(std::span<const double> genome) {
  const sim::mujoco::MjcfTrial t = impl_->evaluator.run(genome);
  return SimulatedTrial{.measured = t.valid ? t.fitness_m : 0.0, .behaviour = t.duty_factors};
}

const std::string& MjcfAdaptRobot::condition() const { return impl_->condition; }

#ifdef ITE_WITH_RENDER
void run_mjcf_render(const MjcfRenderOptions& opt) {
  sim::mujoco::MjcfRobotConfig config = robot_config_of(opt.robot, opt.robot_config);
  apply_damages(config, opt.damages, opt.slope_deg);
  if (opt.duration_s != 0.0) {
    if (!(opt.duration_s > 0.0 && opt.duration_s <= 60.0)) {
      throw ConfigError(fmt::format("--duration {}: expected 0..60 s", opt.duration_s));
    }
    config.duration_s = opt.duration_s;
  }
  if (!(std::isfinite(opt.fps) && opt.fps >= 1.0 && opt.fps <= 240.0)) {
    throw ConfigError(fmt::format("--fps {}: expected 1..240 frames per second", opt.fps));
  }
  const std::string condition = damage_description(config);
  const sim::mujoco::MjcfRobot robot(config);
  const int dim = robot.config().genome_dim();
  std::vector<double> genome;
  std::string what;
  if (opt.params.empty() == opt.map.empty()) {
    throw ConfigError("ite render --robot mjcf:...: give exactly one of --params or --map (with "
                      "--entry)");
  }
  if (!opt.params.empty()) {
    genome = parse_genome(opt.params, dim, "--params");
    what = "--params";
  } else {
    const io::MapFile map = io::read_map(opt.map);
    check_map_genomes(map, opt.map, robot.config());
    if (opt.entry < 0 || static_cast<std::size_t>(opt.entry) >= map.elites.size()) {
      throw ConfigError(fmt::format("--entry {}: expected an entry index of {} in 0..{}",
                                    opt.entry, opt.map, map.elites.size() - 1));
    }
    const qd::Elite& e = map.elites[static_cast<std::size_t>(opt.entry)];
    genome = e.genome;
    what = fmt::format("map entry {} (cell {}, {:.2f} m in the map)", opt.entry, e.cell_index,
                       e.fitness);
  }
  sim::render::RenderConfig rc;
  rc.width = opt.width;
  rc.height = opt.height;
  rc.validate();
  if (!opt.quiet) {
    fmt::print(stderr, "ite render: {} on {} ({}), {} x {} at {} fps -> {}\n", what, opt.robot,
               condition, opt.width, opt.height, opt.fps, opt.out);
  }
  mj::MjcfEvaluator evaluator(robot);
  std::vector<double> qpos;
  const sim::mujoco::MjcfTrial trial = evaluator.run(genome, &qpos);
  const auto nq = static_cast<std::size_t>(robot.num_qpos());
  const std::size_t num_samples = qpos.size() / nq;  // at 0, dt, 2 dt, ...
  if (num_samples == 0) {
    throw SimError(fmt::format("the trial produced no samples to render ({})", trial.reason));
  }
  sim::render::ModelRenderer renderer(robot.model().get(), rc);
  VideoWriter video(opt.out, rc.width, rc.height, opt.fps);
  const auto sample = [&](std::size_t k) {
    return std::span<const double>(qpos.data() + k * nq, nq);
  };
  const Eigen::Vector3d start = renderer.body_position(sample(0), robot.base_body());
  const Eigen::Vector3d forward(config.forward_axis[0], config.forward_axis[1],
                                config.forward_axis[2]);
  const double dt = config.control_dt_s;
  const auto num_frames = static_cast<int>(
      std::floor(static_cast<double>(num_samples - 1) * dt * opt.fps + 1e-9)) + 1;
  for (int f = 0; f < num_frames; ++f) {
    const double t = f / opt.fps;
    const auto k = std::min(static_cast<std::size_t>(std::lround(t / dt)), num_samples - 1);
    const Eigen::Vector3d base = renderer.body_position(sample(k), robot.base_body());
    // follow the robot on its floor, without its bobbing
    const Eigen::Vector3d look_at(base.x(), base.y(), start.z());
    const std::string caption =
        fmt::format("ite: {} ({}, {}, MuJoCo)\nt = {:.2f} s   forward {:+.2f} m", what,
                    opt.robot.substr(5), condition, static_cast<double>(k) * dt,
                    (base - start).dot(forward));
    video.add(renderer.render(sample(k), look_at, caption));
  }
  video.finish();
  fmt::print("ite render: {} frames -> {}; the trial: {:.3f} m{}\n", video.num_frames(), opt.out,
             trial.fitness_m, trial.valid ? "" : " (invalid: " + trial.reason + ")");
}
#endif

#else

struct MjcfAdaptRobot::Impl {};

MjcfAdaptRobot::MjcfAdaptRobot(const std::string& robot, const std::string&,
                               const std::vector<std::string>&, double) {
  throw ConfigError("--robot " + robot + ": this ite was built without MuJoCo");
}

MjcfAdaptRobot::~MjcfAdaptRobot() = default;

void MjcfAdaptRobot::check_map(const io::MapFile&, const std::string&) const {}

SimulatedTrial MjcfAdaptRobot::run(std::span<const double>) { return {}; }

const std::string& MjcfAdaptRobot::condition() const {
  static const std::string none;
  return none;
}

bool is_mjcf_robot(const std::string& robot) {
  return robot.rfind("mjcf:", 0) == 0;
}

void run_mjcf_eval(const std::string& robot,
                   const std::string&,
                   const std::string&,
                   const std::string&,
                   const std::vector<std::string>&,
                   double,
                   int,
                   bool) {
  throw ConfigError("--robot " + robot + ": this ite was built without MuJoCo");
}

void run_mjcf_map(const MjcfMapOptions& opt, Distributed&) {
  throw ConfigError("--robot " + opt.robot + ": this ite was built without MuJoCo");
}

#ifdef ITE_WITH_RENDER
void run_mjcf_render(const MjcfRenderOptions& opt) {
  throw ConfigError("--robot " + opt.robot + ": this ite was built without MuJoCo");
}
#endif

#endif

}  // namespace ite::app
