// `ite eval`, `ite adapt` and `ite render` on a user's own robot: --robot mjcf:FILE.xml
// (docs/mujoco.md). The robot is the library's (robots/mjcf, through robots::make_robot).
#include "apps/ite/mjcf_commands.hpp"

#include "apps/ite/commands.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "ite/core/error.hpp"
#include "ite/core/genome_text.hpp"
#include "ite/core/parallel.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/registry.hpp"
#include "ite/sim/physics.hpp"
#ifdef ITE_WITH_RENDER
#include "apps/ite/video.hpp"
#include "ite/robots/mjcf/evaluator.hpp"
#include "ite/robots/mjcf/robot.hpp"
#include "ite/sim/render/scene_renderer.hpp"
#endif

namespace ite::app {

namespace {

/// an MJCF robot's genome text (--params, --params-file): the reader of every robot
/// (core/genome_text)
GenomeText genome_text(int dim) {
  return GenomeText{.genome_dim = static_cast<std::size_t>(dim),
                    .prefixed_dim = 0,
                    .what = "parameters in [0, 1] (3 per signal group)"};
}

std::vector<double> parse_genome(const std::string& text, int dim, const std::string& where) {
  return parse_genome_text(text, where, genome_text(dim));
}

run::RobotSpec spec_of(const std::string& robot, const std::string& robot_config,
                       const std::vector<std::string>& damages, double slope_deg) {
  run::RobotSpec spec;
  spec.name = robot;
  spec.config = robot_config;
  spec.damages = damages;
  (void)slope_flag_rad(slope_deg);
  if (slope_deg != 0.0) {
    spec.slope_deg = slope_deg;
  }
  return spec;
}

}  // namespace

bool is_mjcf_robot(const std::string& robot) {
  return robot.rfind("mjcf:", 0) == 0;
}

#ifdef ITE_WITH_RENDER

namespace {

namespace mj = ite::robots::mjcf;

/// @throws ite::ConfigError if the map's controllers are not `config`'s (3 per signal group)
void check_map_genomes(const io::MapFile& map, const std::string& map_path,
                       const mj::MjcfRobotConfig& config) {
  if (static_cast<int>(map.genome_dim) != config.genome_dim()) {
    throw ConfigError(fmt::format("--map {}: {} parameters per controller, the robot's config "
                                  "has {} (3 per signal group)",
                                  map_path, map.genome_dim, config.genome_dim()));
  }
}

}  // namespace

void run_mjcf_render(const MjcfRenderOptions& opt) {
  mj::MjcfRobotConfig config = mj::load_robot_config_of(opt.robot, opt.robot_config);
  mj::apply_damages(config, opt.damages);
  config.slope_rad = slope_flag_rad(opt.slope_deg);
  if (opt.duration_s != 0.0) {
    if (!(opt.duration_s > 0.0 && opt.duration_s <= 60.0)) {
      throw ConfigError(fmt::format("--duration {}: expected 0..60 s", opt.duration_s));
    }
    config.duration_s = opt.duration_s;
  }
  if (!(std::isfinite(opt.fps) && opt.fps >= 1.0 && opt.fps <= 240.0)) {
    throw ConfigError(fmt::format("--fps {}: expected 1..240 frames per second", opt.fps));
  }
  const std::string condition = mj::condition_of(config);
  const mj::MjcfModel robot(config);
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
  const mj::MjcfTrial trial = evaluator.run(genome, &qpos);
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

}  // namespace ite::app
