// `--physics ode|mujoco` for every command, and `ite model export` (the MJCF that is simulated).
#include "apps/ite/physics_option.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <fmt/core.h>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::app {

namespace {

namespace hx = ite::robots::hexapod;

struct ModelExportOptions {
  std::string physics{"mujoco"};
  std::string out;
  std::vector<std::string> damages;
  double slope_deg{0.0};
  double dt_s{0.0};
};

void run_model_export(const ModelExportOptions& opt) {
  const PhysicsChoice choice = resolve_physics(opt.physics);
  if (choice.physics != sim::Physics::kMujoco) {
    throw ConfigError(
        fmt::format("ite model export --physics {}: only mujoco models can be exported (as MJCF)",
                    opt.physics));
  }
  if (opt.out.empty()) {
    throw ConfigError("ite model export: --out FILE.xml is required");
  }
  refuse_overwriting_inputs(opt.out, "--out");
  sim::mujoco::MujocoConfig mujoco = choice.mujoco;
  if (opt.dt_s != 0.0) {
    mujoco.timestep_s = mujoco_dt_flag_s(opt.dt_s);
  }
  sim::WorldConfig world;
  world.slope_rad = slope_flag_rad(opt.slope_deg);
  const hx::Damage damage = hx::parse_damages(opt.damages);
  const sim::RobotModel model = hx::build_model(hx::HexapodParams{}, damage);
  write_file_atomically(opt.out, sim::mujoco::to_mjcf(model, world, mujoco));
  fmt::print("wrote {} (hexapod, damage: {}, slope {} deg, MuJoCo step {} s)\n", opt.out,
             damage.to_string(), opt.slope_deg, mujoco.timestep_s);
}

}  // namespace

void add_physics_option(CLI::App& cmd, std::string& value) {
  cmd.add_option("--physics", value,
                 "ode (default: the 2015 simulator, reproduced) or mujoco (faster, soft "
                 "contacts: its own maps; docs/mujoco.md)");
}

PhysicsChoice resolve_physics(const std::string& value) {
  PhysicsChoice c;
  c.physics = sim::parse_physics(value, "--physics");
  return c;
}

double mujoco_dt_flag_s(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || dt_s > 0.015) {
    throw ConfigError(fmt::format("--dt {}: expected a MuJoCo physics step in (0, 0.015] s", dt_s));
  }
  return dt_s;
}

void add_model_command(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "The simulated robot's model");
  model->require_subcommand(1);
  auto opt = std::make_shared<ModelExportOptions>();
  CLI::App* cmd = model->add_subcommand(
      "export", "Write the MJCF that ite simulates for the hexapod (damage and slope applied)");
  cmd->add_option("--physics", opt->physics, "mujoco (the only engine with a model file)");
  cmd->add_option("--out", opt->out, "output MJCF file (written atomically)")->required();
  cmd->add_option("--damage", opt->damages,
                  "missing:L | shortened:L[:FACTOR] | unpowered:L | repaired:L (L in 0..5); "
                  "repeatable, or comma-separated")
      ->take_all();
  cmd->add_option("--slope", opt->slope_deg, "ground slope in degrees, -20..20 (uphill > 0)")
      ->check(real_flag(-20.0, 20.0, false, "degrees"));
  cmd->add_option("--dt", opt->dt_s, "MuJoCo physics step in s (default 0.005)")
      ->check(real_flag(0.0, 1.0, true, "a step in s"));
  cmd->callback([opt] { run_model_export(*opt); });
}

}  // namespace ite::app
