// `ite render`: a video of a hexapod trial, rendered offscreen (MuJoCo's renderer on OSMesa)
// from the simulated bodies' poses, with a camera following the robot, encoded by ffmpeg.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/core.h>
#include <memory>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/mjcf_commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "apps/ite/video.hpp"
#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/robots/hexapod/params_io.hpp"
#include "ite/sim/render/scene_renderer.hpp"

namespace ite::app {

namespace {

namespace hx = ite::robots::hexapod;

struct RenderOptions {
  bool reference{false};
  std::string params;
  std::string map;
  long long entry{-1};
  std::vector<std::string> damages;
  double slope_deg{0.0};
  std::string out;
  std::string variant{"adaptation"};
  int width{640};
  int height{480};
  double fps{30.0};
  double duration_s{5.0};
  bool quiet{false};
  std::string physics{"ode"};
  std::string robot{"hexapod"};
  std::string robot_config;
};

}  // namespace

RenderedTrial render_trial(const RenderRequest& request) {
  const hx::Damage damage = hx::parse_damages(request.damages);
  const sim::RobotModel model = hx::build_model(hx::HexapodParams{}, damage);
  sim::WorldConfig world;
  world.slope_rad = request.slope_rad;
  hx::EvalConfig config;
  config.variant = request.map_variant ? hx::EvalConfig::Variant::kMapCreation
                                       : hx::EvalConfig::Variant::kAdaptation;
  config.duration_s = request.duration_s;
  config.stop_at_death = false;  // show the whole trial
  const PhysicsChoice physics = resolve_physics(request.physics);
  config = config.for_physics(physics.physics);
  config.validate();
  hx::HexapodEvaluator robot(model, world, config, physics.factory());
  hx::Telemetry telemetry;
  telemetry.record_body_poses = true;
  RenderedTrial out;
  out.result = robot.run(request.params, &telemetry);
  if (telemetry.time_s.empty()) {
    throw SimError(fmt::format("the trial produced no samples to render ({})", out.result.reason));
  }

  sim::render::RenderConfig rc;
  rc.width = request.width;
  rc.height = request.height;
  sim::render::SceneRenderer renderer(model, world, rc);
  VideoWriter video(request.out, rc.width, rc.height, request.fps);
  const Eigen::Vector3d start = telemetry.base_position_m.front();
  const double dt = config.dt_s;
  const auto num_frames =
      static_cast<int>(std::floor(telemetry.time_s.back() * request.fps + 1e-9)) + 1;
  std::vector<sim::render::BodyPose> poses(model.bodies.size());
  for (int f = 0; f < num_frames; ++f) {
    // the sample nearest to the frame's time (samples are taken after each step, at k dt)
    const double t = f / request.fps;
    const long nearest = std::lround(t / dt) - 1;  // sample k is at (k + 1) dt
    const auto k = static_cast<std::size_t>(
        std::clamp(nearest, 0L, static_cast<long>(telemetry.time_s.size()) - 1));
    for (std::size_t b = 0; b < poses.size(); ++b) {
      poses[b].position_m = telemetry.body_position_m[k][b];
      poses[b].orientation = telemetry.body_orientation[k][b];
    }
    const Eigen::Vector3d base = telemetry.base_position_m[k];
    // follow the robot on the ground's plane, without its bobbing
    const Eigen::Vector3d look_at(base.x(), base.y(), start.z());
    const std::string caption = fmt::format("{}\nt = {:.2f} s   forward {:+.2f} m",
                                            request.caption, telemetry.time_s[k],
                                            base.y() - start.y());
    video.add(renderer.render(poses, look_at, caption));
  }
  video.finish();
  out.num_frames = video.num_frames();
  return out;
}

namespace {

void run_render(const RenderOptions& opt) {
  const int num_sources = (opt.reference ? 1 : 0) + (opt.params.empty() ? 0 : 1) +
                          (opt.map.empty() ? 0 : 1);
  if (num_sources != 1) {
    throw ConfigError("ite render: give exactly one of --reference, --params or --map (with "
                      "--entry)");
  }
  if (opt.variant != "map" && opt.variant != "adaptation") {
    throw ConfigError(fmt::format("--variant '{}': expected 'map' or 'adaptation'", opt.variant));
  }
  if (!(opt.duration_s > 0.0 && opt.duration_s <= 60.0)) {
    throw ConfigError(fmt::format("--duration {}: expected 0..60 s", opt.duration_s));
  }
  RenderRequest req;
  std::string what;
  if (opt.reference) {
    const auto ref = hx::reference_gait();
    req.params.assign(ref.begin(), ref.end());
    what = "the reference tripod gait";
  } else if (!opt.params.empty()) {
    const auto p = hx::parse_params(opt.params, "--params");
    req.params.assign(p.begin(), p.end());
    what = "--params";
  } else {
    const io::MapFile map = io::read_map(opt.map);
    if (map.info.robot != "hexapod" || map.genome_dim != hx::kNumParams) {
      throw ConfigError(fmt::format("--map {}: a {} map with {} parameters; ite render draws the "
                                    "hexapod (36 parameters)",
                                    opt.map, map.info.robot, map.genome_dim));
    }
    if (opt.entry < 0 || static_cast<std::size_t>(opt.entry) >= map.elites.size()) {
      throw ConfigError(fmt::format("--entry {}: expected an entry index of {} in 0..{}",
                                    opt.entry, opt.map, map.elites.size() - 1));
    }
    const qd::Elite& e = map.elites[static_cast<std::size_t>(opt.entry)];
    req.params = e.genome;
    what = fmt::format("map entry {} (cell {}, {:.2f} m in the map)", opt.entry, e.cell_index,
                       e.fitness);
  }
  req.damages = opt.damages;
  req.slope_rad = slope_flag_rad(opt.slope_deg);
  req.map_variant = opt.variant == "map";
  req.duration_s = opt.duration_s;
  req.width = opt.width;
  req.height = opt.height;
  req.fps = opt.fps;
  req.out = opt.out;
  req.physics = opt.physics;
  const hx::Damage damage = hx::parse_damages(opt.damages);
  req.caption = fmt::format("ite: {} ({}, slope {} deg, {})", what, damage.to_string(),
                            opt.slope_deg, opt.physics == "mujoco" ? "MuJoCo" : "ODE");
  if (!opt.quiet) {
    fmt::print(stderr, "ite render: {} on the hexapod ({}), {} x {} at {} fps -> {}\n", what,
               damage.to_string(), opt.width, opt.height, opt.fps, opt.out);
  }
  const RenderedTrial r = render_trial(req);
  fmt::print("ite render: {} frames -> {}; the trial: {:.2f} m{}\n", r.num_frames, opt.out,
             r.result.fitness_m, r.result.reason.empty() ? "" : " (" + r.result.reason + ")");
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto opt = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "A video of a trial of the hexapod or of your MJCF robot (offscreen: no display or "
                "GPU needed; ffmpeg)");
  cmd->add_flag("--reference", opt->reference, "the paper's reference tripod gait");
  cmd->add_option("--params", opt->params, "36 numbers in [0, 1] (an MJCF robot: 3 per signal group)");
  cmd->add_option("--map", opt->map, "a map directory: render one of its entries (--entry)");
  cmd->add_option("--entry", opt->entry, "entry index in the map (0-based, cell order)");
  cmd->add_option("--damage", opt->damages, "damage, as for ite eval (repeatable)");
  cmd->add_option("--slope", opt->slope_deg, "ground slope in degrees (uphill > 0)")
      ->check(real_flag(-20.0, 20.0, false, "degrees"));
  cmd->add_option("--out", opt->out, "video file: .mp4 (H.264) or .gif")->required();
  cmd->add_option("--variant", opt->variant,
                  "simulator variant: adaptation (default; falls score 0) or map")
      ->capture_default_str();
  cmd->add_option("--width", opt->width, "pixels")->capture_default_str();
  cmd->add_option("--height", opt->height, "pixels")->capture_default_str();
  cmd->add_option("--fps", opt->fps, "frames per second")->capture_default_str();
  cmd->add_option("--duration", opt->duration_s, "trial length, s")->capture_default_str();
  add_physics_option(*cmd, opt->physics);
  cmd->add_flag("--quiet", opt->quiet, "no progress on stderr");
  cmd->add_option("--robot", opt->robot,
                  "hexapod (default) or mjcf:FILE.xml (a legged robot of your own, drawn as its "
                  "MJCF; --damage missing:BODY | unpowered:ACTUATOR; docs/mujoco.md)");
  cmd->add_option("--robot-config", opt->robot_config,
                  "with --robot mjcf:FILE.xml: its TOML robot config (default FILE.toml)");
  cmd->callback([opt, cmd] {
    if (is_mjcf_robot(opt->robot)) {
      InapplicableFlags refused;
      refused.check(opt->reference, "--reference");
      refused.check(cmd->count("--variant") > 0, "--variant");
      refused.check(cmd->count("--physics") > 0 && opt->physics != "mujoco", "--physics");
      refused.throw_if_any("ite render --robot " + opt->robot,
                           "an MJCF robot (MuJoCo runs its own trial: the robot config's)");
      run_mjcf_render(MjcfRenderOptions{
          .robot = opt->robot, .robot_config = opt->robot_config, .params = opt->params,
          .map = opt->map, .entry = opt->entry, .damages = opt->damages,
          .slope_deg = opt->slope_deg,
          .duration_s = cmd->count("--duration") > 0 ? opt->duration_s : 0.0, .out = opt->out,
          .width = opt->width, .height = opt->height, .fps = opt->fps, .quiet = opt->quiet});
      return;
    }
    if (opt->robot != "hexapod") {
      throw ConfigError(fmt::format("--robot '{}': ite render draws the hexapod or an MJCF robot "
                                    "(mjcf:FILE.xml)",
                                    opt->robot));
    }
    if (!opt->robot_config.empty()) {
      throw ConfigError("--robot-config is for --robot mjcf:FILE.xml");
    }
    run_render(*opt);
  });
}

}  // namespace ite::app
