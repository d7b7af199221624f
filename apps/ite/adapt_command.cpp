// `ite adapt`: step 2 of IT&E -- M-BOA (or one of the paper's baselines) finds a compensating
// behaviour for a damaged robot in a few trials, guided by the behaviour-performance map.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <span>
#include <algorithm>
#include <iostream>
#include <limits>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/adapt/bo_no_prior.hpp"
#include "ite/adapt/bo_params.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/policy_gradient.hpp"
#include "ite/adapt/random_search.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/adapt/robot_protocol.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/file_lock.hpp"
#include "ite/core/rng.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/hexapod/noise.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/adaptation.hpp"
#include "ite/run/robot.hpp"
#include "ite/sim/physics.hpp"

namespace ite::app {

namespace {

struct AdaptOptions {
  std::string robot{"hexapod"};
  std::string target;
  std::string damage_set;
  std::string map;
  std::vector<std::string> damages;
  double slope_deg{0.0};
  std::uint64_t seed{1};
  std::string noise;  ///< empty: "paper" for the hexapod, "none" for MJCF robots
  std::string method{"ite"};
  int trials{0};
  bool json{false};
  bool quiet{false};
  std::string trace;
  bool external{false};
  std::string log{"ite_adapt_session.json"};
  std::string resume;
  std::string physics;  ///< empty: the map's
  std::string robot_config;
};



std::string fmt_num(double x) { return std::isfinite(x) ? fmt::format("{:.3f}", x) : "-"; }

/// One trial of a physical robot: the proposal goes to its driver as a JSON line on stdout, its
/// measurement comes back on stdin (docs/robot_protocol.md); a retry asks again.
run::TrialFn ask_driver(const adapt::Adapter& adapter, const bool& logged, const std::string& log,
                        bool quiet) {
  return [&adapter, &logged, log, quiet](const adapt::Proposal& p) {
    const int trial = adapter.num_trials() + 1;
    nlohmann::ordered_json request;
    request["trial"] = trial;
    request["params"] = p.genome;
    request["descriptor"] = p.descriptor;
    request["predicted"] = p.mean;
    request["stddev"] = p.stddev;
    request["cell"] = p.cell_index;
    // the truth about the log: it holds the session once a trial was answered (or on resume)
    const std::string saved =
        logged
            ? fmt::format("; the session is saved in {}: continue with --resume {}", log, log)
            : std::string("; no trial was answered, so nothing was saved: start the session "
                          "again");
    std::string line;
    while (true) {
      fmt::print("{}\n", request.dump());
      std::fflush(stdout);
      if (!std::getline(std::cin, line)) {
        throw IoError(fmt::format("the robot driver closed the connection before answering "
                                  "trial {}{}",
                                  trial, saved));
      }
      const adapt::RobotReply reply = adapt::parse_robot_reply(line, trial, saved);
      if (!reply.retry) {
        return qd::Evaluation{.fitness = reply.performance, .descriptor = {}, .valid = true,
                              .reason = {}};
      }
      if (!quiet) {
        fmt::print(stderr, "trial {}: the robot asks to retry\n", trial);
      }
    }
  };
}

/// A physical robot: M-BOA through run_adaptation, the trials asked of the robot's driver
/// (ask_driver). The session is saved after every trial.
void run_external(const AdaptOptions& opt, const adapt::Repertoire& repertoire, int trials,
                  const std::string& map_path) {
  if (opt.method != "ite") {
    throw ConfigError(fmt::format("--external runs M-BOA (--method ite), not '{}'", opt.method));
  }
  adapt::MboaConfig config;
  config.max_trials = trials;
  const std::string log = opt.resume.empty() ? opt.log : opt.resume;
  // one session per log: a second ite on the same log would overwrite the first one's trials
  const std::filesystem::path log_dir =
      std::filesystem::path(log).has_parent_path() ? std::filesystem::path(log).parent_path()
                                                   : std::filesystem::path(".");
  if (!std::filesystem::is_directory(log_dir)) {
    throw IoError(fmt::format("{}: the folder of the session log does not exist", log));
  }
  const FileLock lock = FileLock::acquire(lock_path_of(log), "the session log " + log);
  adapt::Mboa mboa = opt.resume.empty()
                         ? adapt::Mboa(repertoire, config)
                         : adapt::Mboa::restore(repertoire, adapt::load_state(opt.resume));
  if (!opt.quiet) {
    fmt::print(stderr, "ite adapt --external: M-BOA on map {} ({} entries), up to {} trials, "
               "session log {}{}\n",
               map_path, repertoire.num_entries(), trials, log,
               opt.resume.empty() ? "" : fmt::format(" (resumed after {} trials)",
                                                     mboa.num_trials()));
  }
  bool logged = !opt.resume.empty();  // whether the log holds this session
  run::AdaptationOptions options;
  options.on_trial = [&](const run::TrialRecord& r, const adapt::Adapter&) {
    adapt::save_state(log, mboa.state());
    logged = true;
    const adapt::Trial& t = r.trial;
    if (!opt.quiet) {
      fmt::print(stderr, "trial {:>3}: cell {:>6}, predicted {:.3f} +- {:.3f}, observed {:.3f}, "
                 "best {:.3f}, stop test {:.3f} {} {:.3f}\n",
                 mboa.num_trials(), t.proposal.cell_index, t.proposal.mean, t.proposal.stddev,
                 t.observed, t.best_observed, t.best_observed, t.stop_met ? ">=" : "<",
                 t.stop_threshold);
    }
  };
  (void)run::run_adaptation(mboa, ask_driver(mboa, logged, log, opt.quiet), options);
  const adapt::AdaptationResult& result = mboa.result();
  const adapt::Trial& best = result.best();
  nlohmann::ordered_json done;
  done["done"] = true;
  done["trials"] = mboa.num_trials();
  done["stopped"] = result.stop_reason == adapt::StopReason::kCriterionMet;
  done["best_trial"] = result.best_trial_index + 1;
  done["best_performance"] = best.observed;
  done["best_params"] = best.proposal.genome;
  done["best_descriptor"] = best.proposal.descriptor;
  fmt::print("{}\n", done.dump());
  std::fflush(stdout);
}

void print_trial_line(int k, const run::TrialRecord& r) {
  const adapt::Proposal& p = r.trial.proposal;
  const adapt::Trial& t = r.trial;
  const std::string stop =
      std::isfinite(t.stop_threshold)
          ? fmt::format("{:.3f} {} 0.9 x max mu = {:.3f}{}", t.best_observed,
                        t.stop_met ? ">=" : "<", t.stop_threshold, t.stop_met ? "  -> stop" : "")
          : "(fixed budget)";
  fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9.3f} {:>9.3f} {:>9.3f}  {}\n", k,
             p.cell_index >= 0 ? std::to_string(p.cell_index) : "-", fmt_num(p.mean),
             fmt_num(p.stddev), r.measured, t.observed, t.best_observed, stop);
}

/// Checks the flags of `ite adapt` on a simulated robot (or, with `external`, a physical one)
/// adapted by the common loop; `settings` are the robot's.
void check_adapt_flags(AdaptOptions& opt, const run::AdaptationSettings& settings, bool external) {
  if (!opt.target.empty() || !opt.damage_set.empty()) {
    throw ConfigError("--target and --damage-set are for --robot arm");
  }
  if (external) {
    // a physical robot: it is damaged as it is, on the ground it stands on, and it measures
    InapplicableFlags refused;
    refused.check(!opt.damages.empty(), "--damage");
    refused.check(opt.slope_deg != 0.0, "--slope");
    refused.check(!opt.noise.empty(), "--noise");
    refused.check(!opt.physics.empty(), "--physics");
    refused.check(!opt.trace.empty(), "--trace");
    refused.check(opt.json, "--json");
    refused.throw_if_any("ite adapt --external",
                         "a physical robot (it is damaged as it is, on its own ground, and "
                         "reports what it did; the session is saved in --log)");
  }
  if (opt.noise.empty()) {
    // the 2015 experiments' noise belongs to the paper's hexapod (its 2.5 m clamp included)
    opt.noise = settings.default_noise;
  }
  if (opt.noise != "paper" && opt.noise != "none") {
    throw ConfigError(fmt::format("--noise '{}': expected 'paper' or 'none'", opt.noise));
  }
  (void)slope_flag_rad(opt.slope_deg);
  if (opt.trials < 0 || opt.trials > 100000) {
    throw ConfigError(fmt::format("--trials {}: expected a number of trials in 1..100000",
                                  opt.trials));
  }
  check_trials_for_method(opt.trials > 0 ? opt.trials : 20, opt.method);
  if (settings.default_map.empty() && opt.map.empty()) {
    throw ConfigError(fmt::format("ite adapt --robot {}: --map DIR (a map of this robot) is "
                                  "required",
                                  opt.robot));
  }
}

/// The map's entries as the adapters' search space on `robot`.
adapt::Repertoire map_repertoire(const run::Robot& robot, const io::MapFile& map,
                                 const std::string& map_path) {
  try {
    return robot.repertoire(map);
  } catch (const std::invalid_argument& e) {
    throw IoError(fmt::format("--map {}: {}", map_path, e.what()));
  }
}

/// The simulated robot adapted: `robot` in the flags' condition (damage, slope, physics: the
/// map's unless --physics says otherwise, a reality gap), on its adaptation trial.
std::unique_ptr<run::Robot> damaged_robot(const AdaptOptions& opt, const io::MapFile& map) {
  run::RobotSpec spec;
  spec.name = opt.robot;
  spec.config = opt.robot_config;
  spec.damages = opt.damages;
  if (opt.slope_deg != 0.0) {
    spec.slope_deg = opt.slope_deg;
  }
  spec.physics = opt.physics.empty() ? map.info.physics : opt.physics;
  spec.variant = "adaptation";
  const std::string physics(sim::physics_name(resolve_physics(spec.physics).physics));
  std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  if (physics != map.info.physics) {
    fmt::print(stderr, "warning: reality gap: the map was made with {} physics, the damaged "
               "robot is simulated with {} (docs/mujoco.md)\n", map.info.physics, physics);
  }
  return robot;
}

/// The robot adapted in simulation, with what the reports say of it.
struct SimulatedRobot {
  std::unique_ptr<run::Robot> robot;
  run::AdaptationSettings settings;
  std::optional<double> reference;  ///< its reference controller's performance here, if any
};

/// `--json`: the adaptation's outcome.
void print_json(const AdaptOptions& opt, const SimulatedRobot& robot, const adapt::Adapter& adapter,
                const run::AdaptationRun& run, double map_best, const std::string& map_path) {
  const adapt::AdaptationResult& result = adapter.result();
  const adapt::Trial& best = result.best();
  // the best trial's behaviour: the map entry's descriptor, or the measured one without an entry
  const std::vector<double> best_descriptor =
      !best.proposal.descriptor.empty()
          ? best.proposal.descriptor
          : run.trials[static_cast<std::size_t>(result.best_trial_index)].behaviour;
  nlohmann::ordered_json j;
  j["robot"] = opt.robot;
  j["method"] = opt.method;
  j["trials"] = adapter.num_trials();
  j["stopped"] = result.stop_reason == adapt::StopReason::kCriterionMet;
  j["best_performance"] = best.observed;
  j["best_params"] = best.proposal.genome;
  j["best_descriptor"] = best_descriptor;
  j["best_trial"] = result.best_trial_index + 1;
  if (robot.reference) {
    j["reference_performance"] = *robot.reference;
  }
  j["map_best_performance"] = map_best;
  j["damage"] = robot.robot->condition();
  j["slope_deg"] = opt.slope_deg;
  j["noise"] = opt.noise;
  j["seed"] = opt.seed;
  j["map"] = map_path;
  fmt::print("{}\n", j.dump());
}

/// the header line and the columns of the per-trial lines
void print_header(const AdaptOptions& opt, const SimulatedRobot& robot, const io::MapFile& map,
                  int trials, double map_best, const std::string& map_path) {
  fmt::print(stderr, "ite adapt: {} on {}, map {} ({} entries), noise {}, seed {}, up to {} "
             "trials; {}\n",
             opt.method, robot.settings.subject, map_path, map.elites.size(), opt.noise, opt.seed,
             trials,
             robot.reference ? fmt::format("the reference gait does {:.2f} m here",
                                           *robot.reference)
                             : fmt::format("the map's best entry does {:.2f} m intact", map_best));
  fmt::print(stderr, "{:>5} {:>6} {:>9} {:>8} {:>9} {:>9} {:>9}  {}\n", "trial", "cell",
             "predicted", "stddev", "measured", "observed", "best", "stop test");
}

/// the last line: how it ended, against the reference (or the map's best)
void print_outcome(const AdaptOptions& opt, const SimulatedRobot& robot,
                   const adapt::Adapter& adapter, const run::AdaptationRun& run, double map_best) {
  const adapt::AdaptationResult& result = adapter.result();
  const adapt::Trial& best = result.best();
  const std::string compared =
      robot.reference ? fmt::format("the reference gait: {:.3f} m", *robot.reference)
                      : fmt::format("the map's best entry: {:.3f} m intact", map_best);
  fmt::print(stderr, "ite adapt: {} after {} trials; best: trial {} with {:.3f} m (cell {}), "
             "{}{}\n",
             run.stop_reason == adapt::StopReason::kCriterionMet ? "stopped" : "budget used",
             adapter.num_trials(), result.best_trial_index + 1, best.observed,
             best.proposal.cell_index >= 0 ? std::to_string(best.proposal.cell_index) : "-",
             compared, opt.trace.empty() ? "" : "; trace in " + opt.trace);
}

/// Simulated damage: the adapter on the simulated robot through run_adaptation, with the
/// observation noise, a per-trial line, the trace and the JSON summary.
void adapt_simulated(const AdaptOptions& opt, run::Method method, const SimulatedRobot& robot,
                     const io::MapFile& map, const adapt::Repertoire& repertoire, int trials,
                     const std::string& map_path) {
  // the map's best entry: the policy gradient's start on a robot without a reference gait
  const double map_best = std::max_element(map.elites.begin(), map.elites.end(),
                                           [](const qd::Elite& a, const qd::Elite& b) {
                                             return a.fitness < b.fitness;
                                           })->fitness;
  const std::unique_ptr<adapt::Adapter> adapter =
      run::make_adapter(method, repertoire, trials, opt.seed, robot.settings);
  if (!opt.quiet) {
    print_header(opt, robot, map, trials, map_best, map_path);
  }
  Rng noise_rng = Rng::derive(opt.seed, 2);
  run::AdaptationTrace trace(map.elites.front().descriptor.size());
  run::AdaptationOptions options;
  if (opt.noise == "paper") {
    options.noise = [&noise_rng](double measured) { return paper_noise(measured, noise_rng); };
  }
  options.on_trial = [&](const run::TrialRecord& r, const adapt::Adapter& a) {
    if (!opt.quiet) {
      print_trial_line(a.num_trials(), r);
    }
    trace.add(a.num_trials(), r);
    if (!opt.trace.empty()) {
      write_file_atomically(opt.trace, trace.csv());  // after every trial: nothing is lost
    }
  };
  const run::AdaptationRun run =
      run::run_adaptation(*adapter, run::robot_trial(*robot.robot), options);
  if (opt.json) {
    print_json(opt, robot, *adapter, run, map_best, map_path);
  }
  if (!opt.quiet) {
    print_outcome(opt, robot, *adapter, run, map_best);
  }
}

/// A robot with an adaptation session of its own (the arm) runs it.
/// @returns whether it had one
bool own_session(const AdaptOptions& opt, const run::Robot& kind, const std::string& map_path) {
  if (!opt.trace.empty()) {
    refuse_overwriting_inputs(opt.trace, "--trace", {map_path});
  }
  const std::optional<std::string> out = kind.adaptation_session(run::AdaptationRequest{
      .map = map_path, .damages = opt.damages, .damage_set = opt.damage_set,
      .target = opt.target, .method = opt.method, .trials = opt.trials, .seed = opt.seed,
      .json = opt.json, .trace = opt.trace, .slope_deg = opt.slope_deg,
      .external = opt.external || !opt.resume.empty(), .noise = opt.noise,
      .log = opt.quiet ? std::function<void(const std::string&)>{}
                       : [](const std::string& line) { fmt::print(stderr, "{}", line); }});
  if (out) {
    fmt::print("{}", *out);
  }
  return out.has_value();
}

/// flags -> robot -> its own session, or run_adaptation (simulated) / the driver (external)
void run_adapt(const AdaptOptions& options) {
  AdaptOptions opt = options;
  if (!robots::knows_robot(opt.robot)) {
    throw ConfigError("--robot '" + opt.robot + "': expected hexapod, arm or mjcf:FILE.xml");
  }
  run::RobotSpec spec;
  spec.name = opt.robot;
  spec.config = opt.robot_config;
  const std::unique_ptr<run::Robot> kind = robots::make_robot(spec);  // which robot, intact
  const run::AdaptationSettings settings = kind->adaptation_settings();
  const std::string map_path = opt.map.empty() ? shipped_map(settings.default_map) : opt.map;
  if (own_session(opt, *kind, map_path)) {
    return;
  }
  const bool external = opt.external || !opt.resume.empty();
  check_adapt_flags(opt, settings, external);
  const int trials = opt.trials > 0 ? opt.trials : 20;
  if (external) {
    refuse_overwriting_inputs(opt.resume.empty() ? opt.log : opt.resume,
                              opt.resume.empty() ? "--log" : "--resume", {map_path});
  }
  const io::MapFile map = io::read_map(map_path);
  kind->check_map(map, "--map " + map_path);
  SimulatedRobot robot{.robot = damaged_robot(opt, map), .settings = {}, .reference = {}};
  robot.robot->check_map(map, "--map " + map_path);
  const adapt::Repertoire repertoire = map_repertoire(*robot.robot, map, map_path);
  if (external) {
    run_external(opt, repertoire, trials, map_path);
    return;
  }
  const run::Method method = run::parse_method(opt.method);
  robot.settings = robot.robot->adaptation_settings();
  robot.reference = robot.robot->reference_performance();
  adapt_simulated(opt, method, robot, map, repertoire, trials, map_path);
}

}  // namespace

double paper_noise(double value, Rng& rng) {
  return robots::hexapod::paper_noise(value, rng);  // moved to the library (robots/hexapod/noise)
}

void add_adapt_command(CLI::App& app) {
  auto opt = std::make_shared<AdaptOptions>();
  CLI::App* cmd = app.add_subcommand(
      "adapt", "Adapt to damage with M-BOA (or a baseline) on the simulated hexapod");
  cmd->add_option("--target", opt->target, "arm: the point to reach, X,Y in m (default -0.2,0.4)")
      ->check(non_empty_flag());
  cmd->add_option("--damage-set", opt->damage_set,
                  "arm: 'paper' runs the 14 damage conditions of Extended Data Fig. 7b");
  cmd->add_option("--map", opt->map, "the behaviour-performance map (default: the shipped map)");
  cmd->add_option("--damage", opt->damages,
                  "missing:L | shortened:L[:FACTOR] | unpowered:L | repaired:L; repeatable")
      ->take_all();
  cmd->add_option("--slope", opt->slope_deg, "ground slope in degrees, -20..20")
      ->check(real_flag(-20.0, 20.0, false, "degrees"));
  cmd->add_option("--robot", opt->robot,
                  "hexapod (default), arm (docs/arm.md) or mjcf:FILE.xml (a legged robot of your "
                  "own on MuJoCo; --damage missing:BODY; docs/mujoco.md)");
  cmd->add_option("--robot-config", opt->robot_config,
                  "with --robot mjcf:FILE.xml: its TOML robot config (default FILE.toml)");
  cmd->add_option("--physics", opt->physics,
                  "physics of the simulated robot: ode or mujoco (default: the map's; another "
                  "engine than the map's is a reality gap, reported as a warning)");
  cmd->add_option("--seed", opt->seed, "seed of the noise and of the random baselines")
      ->check(unsigned_flag(0, std::numeric_limits<std::uint64_t>::max()));
  cmd->add_option("--noise", opt->noise,
                  "paper (each observation x N(0.95, 0.1^2), outside [0, 2.5] m -> 0; the "
                  "hexapod's default) or none (the default for MJCF robots)");
  cmd->add_option("--method", opt->method,
                  "ite (M-BOA, default) | random | bo-noprior | bo-params | policy-gradient");
  cmd->add_option("--trials", opt->trials,
                  "trial budget, 1..100000 (1..2000 for the methods with a Gaussian process: ite, "
                  "bo-noprior, bo-params; default 20; the baselines always use all of it)")
      ->check(unsigned_flag(1, 100000));
  cmd->add_option("--trace", opt->trace, "write every trial to this CSV file as it happens");
  cmd->add_flag("--external", opt->external,
                "a physical robot: JSON lines with its driver on stdin/stdout "
                "(docs/robot_protocol.md)");
  cmd->add_option("--log", opt->log, "--external: the session log, written after every trial");
  cmd->add_option("--resume", opt->resume, "--external: continue the session in this log");
  cmd->add_flag("--json", opt->json, "end with one JSON object on stdout");
  cmd->add_flag("--quiet", opt->quiet, "no per-trial lines on stderr");
  cmd->callback([opt] {
    run_adapt(*opt);
  });
}

}  // namespace ite::app
