// `ite render`: a video of a hexapod trial, rendered offscreen (MuJoCo's renderer on OSMesa)
// from the simulated bodies' poses, with a camera following the robot, encoded by ffmpeg.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/core.h>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "apps/ite/video.hpp"
#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/robot.hpp"
#include "ite/sim/render/scene_renderer.hpp"

namespace ite::app {

namespace {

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

/// flags -> robot -> its trial, frame by frame -> the video
void run_render(const RenderOptions& opt, const CLI::App& cmd) {
  if (!robots::knows_robot(opt.robot)) {
    throw ConfigError(fmt::format("--robot '{}': ite render draws the hexapod or an MJCF robot "
                                  "(mjcf:FILE.xml)",
                                  opt.robot));
  }
  run::RobotSpec spec;
  spec.name = opt.robot;
  spec.config = opt.robot_config;
  const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  std::optional<VideoWriter> video;  // opened with the first frame
  const std::string trial = robot->render_trial(
      run::RenderRequest{
          .reference = opt.reference, .params = opt.params, .map = opt.map, .entry = opt.entry,
          .damages = opt.damages, .slope_deg = opt.slope_deg,
          .variant = cmd.count("--variant") > 0 ? opt.variant : std::string{},
          .physics = cmd.count("--physics") > 0 ? opt.physics : std::string{},
          .duration_s = cmd.count("--duration") > 0 ? std::optional<double>(opt.duration_s)
                                                    : std::nullopt,
          .width = opt.width, .height = opt.height, .fps = opt.fps, .out = opt.out,
          .log = opt.quiet ? std::function<void(const std::string&)>{}
                           : [](const std::string& line) { fmt::print(stderr, "{}", line); }},
      [&](run::Image frame) {
        if (!video) {
          video.emplace(opt.out, frame.width, frame.height, opt.fps);
        }
        video->add(sim::render::Image{.width = frame.width, .height = frame.height,
                                      .rgb = std::move(frame.rgb)});
      });
  if (!video) {
    throw SimError(fmt::format("ite render: the trial gave no frames to write to {}", opt.out));
  }
  video->finish();
  fmt::print("ite render: {} frames -> {}; the trial: {}\n", video->num_frames(), opt.out, trial);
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
  cmd->callback([opt, cmd] { run_render(*opt, *cmd); });
}

}  // namespace ite::app
