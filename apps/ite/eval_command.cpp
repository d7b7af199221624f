// `ite eval`: evaluate hexapod controllers on the simulated robot (intact, damaged, on a slope).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <sstream>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/mjcf_commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/parallel.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/robots/hexapod/params_io.hpp"
#include "ite/sim/physics.hpp"

namespace ite::app {

namespace {

namespace hx = ite::robots::hexapod;

struct EvalOptions {
  std::string robot{"hexapod"};
  bool reference{false};
  std::string params;
  std::string params_file;
  std::vector<std::string> damages;
  double slope_deg{0.0};
  int threads{0};
  bool json{false};
  bool quiet{false};
  bool bench{false};
  std::string variant{"map"};
  double dt_s{0.0};
  std::string telemetry;
  int euler_axes{1};
  std::string physics{"ode"};
  std::string robot_config;
};

/// The telemetry of one trial as CSV, one row per physics step.
std::string telemetry_csv(const hx::Telemetry& t) {
  std::string out = "time_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,wz_rad_s";
  for (int leg = 0; leg < hx::kNumLegs; ++leg) {
    out += fmt::format(",contact{}", leg);
  }
  for (int leg = 0; leg < hx::kNumLegs; ++leg) {
    out += fmt::format(",fx{0}_n,fy{0}_n,fz{0}_n", leg);
  }
  for (int j = 0; j < hx::kNumJoints; ++j) {
    out += fmt::format(",angle{}_rad", j);
  }
  for (int j = 0; j < hx::kNumJoints; ++j) {
    out += fmt::format(",torque{}_nm", j);
  }
  out += "\n";
  for (std::size_t k = 0; k < t.time_s.size(); ++k) {
    const Eigen::Vector3d& p = t.base_position_m[k];
    const Eigen::Quaterniond& q = t.base_orientation[k];
    const Eigen::Vector3d& v = t.base_linear_velocity_m_s[k];
    const Eigen::Vector3d& w = t.base_angular_velocity_rad_s[k];
    // full precision (the shortest text that reads back as the same double), so that traces
    // can be compared where departures start (1e-9 m and below)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                       t.time_s[k], p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), v.x(), v.y(),
                       v.z(), w.x(), w.y(), w.z());
    for (bool c : t.foot_contact[k]) {
      out += c ? ",1" : ",0";
    }
    for (const Eigen::Vector3d& f : t.foot_force_n[k]) {
      out += fmt::format(",{},{},{}", f.x(), f.y(), f.z());
    }
    for (double a : t.joint_angle_rad[k]) {
      out += fmt::format(",{}", a);
    }
    for (double tq : t.joint_torque_nm[k]) {
      out += fmt::format(",{}", tq);
    }
    out += "\n";
  }
  return out;
}

const char* status_name(hx::TrialResult::Status s) {
  switch (s) {
    case hx::TrialResult::Status::kAlive:
      return "alive";
    case hx::TrialResult::Status::kDied:
      return "died";
    case hx::TrialResult::Status::kInvalid:
      return "invalid";
  }
  return "?";
}

nlohmann::ordered_json to_json(int line, const hx::TrialResult& r) {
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

std::string fixed_list(const std::array<double, hx::kNumLegs>& v) {
  std::string s;
  for (double x : v) {
    s += fmt::format("{}{:.2f}", s.empty() ? "" : " ", x);
  }
  return s;
}

std::string int_list(const std::array<int, hx::kNumLegs>& v) {
  std::string s;
  for (int x : v) {
    s += fmt::format("{}{}", s.empty() ? "" : " ", x);
  }
  return s;
}

void run_eval(const EvalOptions& opt) {
  if (is_mjcf_robot(opt.robot)) {
    InapplicableFlags refused;
    refused.check(opt.reference, "--reference");
    refused.check(opt.variant != "map", "--variant");
    refused.check(opt.dt_s != 0.0, "--dt");
    refused.check(!opt.telemetry.empty(), "--telemetry");
    refused.check(opt.euler_axes != 1, "--euler-axes");
    refused.check(opt.physics != "ode" && opt.physics != "mujoco", "--physics");
    refused.throw_if_any("--robot " + opt.robot,
                         "an MJCF robot (its trial comes from its robot config, on MuJoCo)");
    run_mjcf_eval(opt.robot, opt.robot_config, opt.params, opt.params_file, opt.damages,
                  opt.slope_deg, opt.threads, opt.json);
    return;
  }
  if (opt.robot != "hexapod") {
    throw ConfigError(
        fmt::format("--robot '{}': expected hexapod, arm or mjcf:FILE.xml", opt.robot));
  }
  // inputs
  std::vector<hx::ParamsLine> inputs;
  std::string label;
  const int num_sources = (opt.reference ? 1 : 0) + (opt.params.empty() ? 0 : 1)
                          + (opt.params_file.empty() ? 0 : 1);
  if (num_sources != 1) {
    throw ConfigError("ite eval: give exactly one of --reference, --params or --params-file");
  }
  if (opt.reference) {
    inputs.push_back({1, hx::reference_gait()});
    label = "reference";
  } else if (!opt.params.empty()) {
    inputs.push_back({1, hx::parse_params(opt.params, "--params")});
    label = "--params";
  } else {
    inputs = hx::read_params_file(opt.params_file);
    label = opt.params_file;
  }
  const double slope_rad = slope_flag_rad(opt.slope_deg);
  const hx::Damage damage = hx::parse_damages(opt.damages);
  hx::EvalConfig config;
  if (opt.variant == "map") {
    config.variant = hx::EvalConfig::Variant::kMapCreation;
  } else if (opt.variant == "adaptation") {
    config.variant = hx::EvalConfig::Variant::kAdaptation;
  } else {
    throw ConfigError(fmt::format("--variant '{}': expected 'map' or 'adaptation'", opt.variant));
  }
  PhysicsChoice physics = resolve_physics(opt.physics);
  sim::WorldConfig world;
  if (opt.euler_axes != 1 && opt.euler_axes != 3) {
    throw ConfigError(fmt::format("--euler-axes {}: expected 1 or 3", opt.euler_axes));
  }
  if (opt.euler_axes == 3 && physics.physics != sim::Physics::kOde) {
    throw ConfigError("--euler-axes 3: the 2015 servo's motor rows exist on ODE only");
  }
  world.servo.all_euler_axes = opt.euler_axes == 3;
  if (opt.dt_s != 0.0 && physics.physics == sim::Physics::kMujoco) {
    // MuJoCo: the physics step under the unchanged 0.015 s control step
    physics.mujoco.timestep_s = mujoco_dt_flag_s(opt.dt_s);
  } else if (opt.dt_s != 0.0) {
    // the same protocol and the same contact spring and damper at another step
    world = world.with_contact_time_step(config.dt_s, opt.dt_s);
    config = config.with_time_step(opt.dt_s);
  }
  config = config.for_physics(physics.physics);
  world.slope_rad = slope_rad;
  const sim::PlantFactory factory = physics.factory();
  const sim::RobotModel model = hx::build_model(hx::HexapodParams{}, damage);

  std::vector<std::array<double, hx::kNumParams>> params;
  params.reserve(inputs.size());
  for (const auto& in : inputs) {
    params.push_back(in.params);
  }
  const int num_threads =
      std::min<int>(resolve_num_threads(opt.threads), static_cast<int>(params.size()));

  // progress on stderr for long batches
  const bool tty = isatty(fileno(stderr)) != 0;
  const bool show_progress = !opt.quiet && params.size() > 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  const auto on_done = [&](std::size_t done) {
    if (!show_progress) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (done != params.size() && now - last < std::chrono::seconds(1)) {
      return;
    }
    last = now;
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const double rate = static_cast<double>(done) / std::max(elapsed, 1e-9);
    const double eta = static_cast<double>(params.size() - done) / std::max(rate, 1e-9);
    fmt::print(stderr, "{}evaluated {}/{} ({:.1f}/s, ETA {:.0f} s){}", tty ? "\r" : "", done,
               params.size(), rate, eta, (tty && done != params.size()) ? "" : "\n");
    std::fflush(stderr);
  };
  if (!opt.telemetry.empty() && params.size() != 1) {
    throw ConfigError(fmt::format("--telemetry {}: records one trial, but {} controllers were given",
                                  opt.telemetry, params.size()));
  }
  std::vector<hx::TrialResult> results;
  if (!opt.telemetry.empty()) {
    refuse_overwriting_inputs(opt.telemetry, "--telemetry",
                              opt.params_file.empty()
                                  ? std::vector<std::filesystem::path>{}
                                  : std::vector<std::filesystem::path>{opt.params_file});
    hx::HexapodEvaluator evaluator(model, world, config, factory);
    hx::Telemetry telemetry;
    results.push_back(evaluator.run(params[0], &telemetry));
    write_file_atomically(opt.telemetry, telemetry_csv(telemetry));
  } else {
    results = hx::evaluate_all(model, world, config, params, num_threads, on_done, factory);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (opt.json) {
    for (std::size_t i = 0; i < results.size(); ++i) {
      fmt::print("{}\n", to_json(inputs[i].line, results[i]).dump());
    }
  } else {
    fmt::print("hexapod on {}, {}, damage: {}, slope {} deg\n",
               sim::engine_version(physics.physics),
               config.variant == hx::EvalConfig::Variant::kMapCreation
                   ? "map-creation trial (the 2015 death rules)"
                   : "adaptation trial (2015: a fall scores 0 m)",
               damage.to_string(), opt.slope_deg);
    fmt::print("{:>6}  {:<8} {:>10}  {:<29}  {:<11}  {}\n", "line", "status", "distance",
               "duty factors (legs 0..5)", "cell", "reason");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const hx::TrialResult& r = results[i];
      if (r.alive()) {
        fmt::print("{:>6}  {:<8} {:>8.2f} m  {:<29}  {:<11}  {}\n", inputs[i].line,
                   status_name(r.status), r.fitness_m, fixed_list(r.duty_factors),
                   int_list(r.cell), r.reason);
      } else {
        fmt::print("{:>6}  {:<8} {:>10}  {:<29}  {:<11}  {}\n", inputs[i].line,
                   status_name(r.status), "-", "-", "-", r.reason);
      }
    }
  }
  if (opt.bench) {
    long steps = 0;
    for (const auto& r : results) {
      steps += r.num_steps;
    }
    const double per_eval_ms = 1e3 * wall_s * num_threads / static_cast<double>(results.size());
    fmt::print(stderr,
               "bench: {} evaluations in {:.3f} s on {} thread(s): {:.2f} evaluations/s, "
               "{:.2f} evaluations/s per thread ({:.1f} ms each), {:.1f} physics steps each\n",
               results.size(), wall_s, num_threads, static_cast<double>(results.size()) / wall_s,
               static_cast<double>(results.size()) / wall_s / num_threads, per_eval_ms,
               static_cast<double>(steps) / static_cast<double>(results.size()));
  }
}

}  // namespace

std::string default_map_path() {
  if (const char* dir = std::getenv("ITE_DATA_DIR")) {
    return std::string(dir) + "/maps/hexapod_duty";
  }
  return std::string(ITE_SOURCE_DATA_DIR) + "/maps/hexapod_duty";
}

std::vector<double> parse_number_list(const std::string& text, const std::string& where,
                                      bool commas, bool (*accept)(double), const char* what) {
  std::string s = text;
  if (commas) {
    std::replace(s.begin(), s.end(), ',', ' ');
  }
  std::istringstream in(s);
  std::vector<double> out;
  std::string token;
  while (in >> token) {
    const std::optional<double> parsed = parse_real(token);  // the one number grammar (README)
    const double v = parsed.value_or(0.0);
    if (!parsed || !accept(v)) {
      throw ConfigError(fmt::format("{}: '{}' is not {}", where, quote_for_message(token), what));
    }
    out.push_back(v);
  }
  return out;
}

double slope_flag_rad(double slope_deg) {
  if (!std::isfinite(slope_deg) || slope_deg < -20.0 || slope_deg > 20.0) {
    throw ConfigError(fmt::format("--slope {}: expected degrees in [-20, 20]", slope_deg));
  }
  return slope_deg * std::numbers::pi / 180.0;
}

void add_eval_command(CLI::App& app) {
  auto opt = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Evaluate hexapod controllers (5 s trials on the 2015 ODE simulator)");
  cmd->add_flag("--reference", opt->reference, "the reference tripod gait");
  cmd->add_option("--params", opt->params, "one controller: 36 numbers in [0, 1] (quoted)");
  cmd->add_option("--params-file", opt->params_file,
                  "one controller per line: 36 numbers, or 43 in the 2015 archive layout "
                  "(6 descriptor values, fitness, 36 parameters); '#' comments");
  cmd->add_option("--damage", opt->damages,
                  "missing:L | shortened:L[:FACTOR] | unpowered:L | repaired:L (L in 0..5); "
                  "repeatable, or comma-separated")
      ->take_all();
  cmd->add_option("--slope", opt->slope_deg, "ground slope in degrees, -20..20 (uphill > 0)")
      ->check(real_flag(-20.0, 20.0, false, "degrees"));
  cmd->add_option("--threads", opt->threads, "worker threads (default: all cores)")
      ->check(threads_validator());
  cmd->add_option("--variant", opt->variant,
                  "map (2015 map creation: death rules) or adaptation (2015 adaptation "
                  "simulator: a fall scores 0)");
  cmd->add_option("--dt", opt->dt_s,
                  "physics step in s (default: the 2015 simulator's 0.015; for convergence "
                  "studies: it must divide 0.03; contacts stay sampled every 0.03 s and the "
                  "contact's spring and damper constants are kept). With --physics mujoco: "
                  "MuJoCo's step (default 0.005) under the 0.015 s control step")
      ->check(real_flag(0.0, 1.0, true, "a step in s"));
  cmd->add_option("--telemetry", opt->telemetry,
                  "write the trial's signals (body pose and velocity, foot contacts and forces, "
                  "joint angles and torques, every step) to this CSV file; one controller only");
  cmd->add_option("--euler-axes", opt->euler_axes,
                  "ODE servo motor rows: 1 (default: the hinge axis, torque-limited) or 3 (also "
                  "the 2015 servo's redundant rows on the other two Euler axes: about 1e-8 m over "
                  "a trial, nearly twice the cost of a step; docs/calibration.md)");
  add_physics_option(*cmd, opt->physics);
  cmd->add_option("--robot", opt->robot,
                  "hexapod (default), arm (8 joint values in [0, 1]) or mjcf:FILE.xml, a legged "
                  "robot of your own on MuJoCo (docs/mujoco.md)");
  cmd->add_option("--robot-config", opt->robot_config,
                  "with --robot mjcf:FILE.xml: its TOML robot config (default FILE.toml)");
  cmd->add_flag("--json", opt->json, "one JSON object per controller and line");
  cmd->add_flag("--quiet", opt->quiet, "no progress on stderr");
  cmd->add_flag("--bench", opt->bench, "report timing (evaluations per second) on stderr");
  cmd->callback([opt] {
    if (opt->robot == "arm") {
      if (opt->reference || opt->slope_deg != 0.0 || !opt->telemetry.empty() || opt->dt_s != 0.0
          || opt->euler_axes != 1) {
        throw ConfigError("--robot arm: --reference, --slope, --telemetry, --dt and --euler-axes "
                          "are the hexapod's");
      }
      run_arm_eval(ArmEvalOptions{.params = opt->params, .params_file = opt->params_file,
                                  .damages = opt->damages, .json = opt->json});
      return;
    }
    run_eval(*opt);
  });
}

}  // namespace ite::app
