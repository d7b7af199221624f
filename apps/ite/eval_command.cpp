// `ite eval`: evaluate hexapod controllers on the simulated robot (intact, damaged, on a slope).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <sstream>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/parallel.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/robot.hpp"

namespace ite::app {

namespace {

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

/// A progress line on stderr for long batches: at most once a second, and at the end.
std::function<void(std::size_t, std::size_t)> progress_line(
    bool quiet, std::chrono::steady_clock::time_point t0) {
  const bool tty = isatty(fileno(stderr)) != 0;
  auto last = std::make_shared<std::chrono::steady_clock::time_point>(t0);
  return [quiet, t0, tty, last](std::size_t done, std::size_t total) {
    if (quiet || total <= 1) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (done != total && now - *last < std::chrono::seconds(1)) {
      return;
    }
    *last = now;
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    const double rate = static_cast<double>(done) / std::max(elapsed, 1e-9);
    const double eta = static_cast<double>(total - done) / std::max(rate, 1e-9);
    fmt::print(stderr, "{}evaluated {}/{} ({:.1f}/s, ETA {:.0f} s){}", tty ? "\r" : "", done,
               total, rate, eta, (tty && done != total) ? "" : "\n");
    std::fflush(stderr);
  };
}

/// `--bench`: the evaluations' timing on stderr
void print_bench(const run::EvalReport& r, double wall_s) {
  const auto n = static_cast<double>(r.evaluations);
  const double per_eval_ms = 1e3 * wall_s * r.threads / n;
  fmt::print(stderr,
             "bench: {} evaluations in {:.3f} s on {} thread(s): {:.2f} evaluations/s, "
             "{:.2f} evaluations/s per thread ({:.1f} ms each), {:.1f} physics steps each\n",
             r.evaluations, wall_s, r.threads, n / wall_s, n / wall_s / r.threads, per_eval_ms,
             static_cast<double>(*r.physics_steps) / n);
}

/// flags -> robot -> its `ite eval` report -> stdout
void run_eval(const EvalOptions& opt) {
  if (!robots::knows_robot(opt.robot)) {
    throw ConfigError(
        fmt::format("--robot '{}': expected hexapod, arm or mjcf:FILE.xml", opt.robot));
  }
  run::RobotSpec spec;
  spec.name = opt.robot;
  spec.config = opt.robot_config;
  const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  if (!opt.telemetry.empty()) {
    refuse_overwriting_inputs(opt.telemetry, "--telemetry",
                              opt.params_file.empty()
                                  ? std::vector<std::filesystem::path>{}
                                  : std::vector<std::filesystem::path>{opt.params_file});
  }
  const auto t0 = std::chrono::steady_clock::now();
  const run::EvalReport report = robot->evaluate_controllers(run::EvalRequest{
      .reference = opt.reference, .params = opt.params, .params_file = opt.params_file,
      .damages = opt.damages, .slope_deg = opt.slope_deg, .variant = opt.variant,
      .physics = opt.physics, .dt_s = opt.dt_s, .euler_axes = opt.euler_axes,
      .telemetry = opt.telemetry, .threads = opt.threads, .json = opt.json,
      .on_done = progress_line(opt.quiet, t0)});
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fmt::print("{}", report.text);
  if (opt.bench && report.physics_steps) {
    print_bench(report, wall_s);
  }
}

}  // namespace

std::string shipped_map(const std::string& name) {
  if (name.empty()) {
    return {};
  }
  const char* dir = std::getenv("ITE_DATA_DIR");
  return (dir != nullptr ? std::string(dir) : std::string(ITE_SOURCE_DATA_DIR)) + "/maps/" + name;
}

std::string default_map_path() { return shipped_map("hexapod_duty"); }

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
    run_eval(*opt);
  });
}

}  // namespace ite::app
