// `ite map`: build a behaviour-performance map with MAP-Elites (step 1 of IT&E), and the map
// file tools `ite map info | import | export`.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fmt/core.h>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/ite/cli_checks.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/distributed.hpp"
#include "apps/ite/map_run.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/io/map_io.hpp"
#include "ite/io/map_text.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/map_run.hpp"
#include "ite/sim/physics.hpp"

namespace ite::app {

namespace {

namespace hx = ite::robots::hexapod;

struct MapOptions {
  std::string robot;
  std::uint64_t evals{0};
  int threads{0};
  std::uint64_t seed{0};
  bool seed_given{false};
  std::string out;
  std::string descriptor;
  std::string config;
  std::string resume;
  bool quiet{false};
  int checkpoint_every{0};
  std::string physics;
  std::string robot_config;
};

/// `ite map` for a robot of the registry: flags -> RobotSpec -> make_robot -> MapRun
void run_robot_map(const MapOptions& opt, const std::string& name, Distributed& dist) {
  const bool resume = !opt.resume.empty();
  const std::filesystem::path dir = resume ? opt.resume : opt.out;
  run::RobotSpec spec;
  if (resume) {
    // everything comes from the run directory; only the budget and the threads may change
    if (!opt.config.empty() || opt.seed_given || !opt.descriptor.empty() || !opt.out.empty()
        || !opt.physics.empty() || !opt.robot_config.empty()) {
      throw ConfigError("ite map --resume DIR: the run's settings come from DIR/config.toml; "
                        "only --evals and --threads may be given");
    }
    spec = run::robot_spec_of_run(dir);
    spec.name = name;  // --robot, if given, must be the run's (its config loader says so)
  } else {
    if (opt.out.empty()) {
      throw ConfigError("ite map: --out DIR is required (or --resume DIR)");
    }
    if (!opt.config.empty() && !opt.robot_config.empty()) {
      throw ConfigError("--config and --robot-config both name the robot's config: give one");
    }
    spec.name = name;
    spec.config = opt.robot_config.empty() ? opt.config : opt.robot_config;
    spec.descriptor = opt.descriptor;
    spec.physics = opt.physics;
    if (opt.seed_given) {
      spec.seed = opt.seed;
    }
  }
  if (opt.evals > 0) {
    spec.evaluations = opt.evals;
  }
  if (opt.checkpoint_every > 0) {
    spec.checkpoint_every = opt.checkpoint_every;
  }
  const std::unique_ptr<run::Robot> robot = robots::make_robot(spec);
  if (!resume) {
    run::require_new_run_dir(dir);
  }
  execute_map_run(*robot, {.dir = dir, .resume = resume, .threads = opt.threads,
                           .quiet = opt.quiet},
                  dist);
}

void run_info(const std::string& path, bool json, const std::string& robot) {
  const io::MapFile map = io::read_map(path);
  if (!robot.empty() && robot != map.info.robot) {
    throw ConfigError(fmt::format("--robot {}: {} is a map of the {} robot", robot, path, map.info.robot));
  }
  const qd::Archive archive = map.to_archive();
  const qd::ArchiveStats s = archive.stats();
  if (json) {
    nlohmann::ordered_json j;
    j["entries"] = s.num_elites;
    j["cells"] = archive.num_cells();
    j["coverage"] = s.coverage;
    j["evaluations"] = map.info.num_evaluations;
    j["best"] = s.num_elites > 0 ? nlohmann::json(s.best_fitness) : nlohmann::json(nullptr);
    j["median"] = s.num_elites > 0 ? nlohmann::json(s.median_fitness) : nlohmann::json(nullptr);
    j["descriptor"] = map.info.descriptor;
    j["robot"] = map.info.robot;
    j["damage"] = map.info.damage;
    j["seed"] = map.info.seed;
    j["generations"] = map.info.num_generations;
    j["code_version"] = map.info.code_version;
    j["engine"] = map.info.engine;
    j["physics"] = map.info.physics;
    j["emitter"] = map.info.emitter;
    fmt::print("{}\n", j.dump());
    return;
  }
  fmt::print("map {}\n", io::map_header_path(path).string());
  fmt::print("  robot       {} ({}), descriptor {}, {} cells\n", map.info.robot, map.info.damage,
             map.info.descriptor, archive.num_cells());
  fmt::print("  entries     {} ({:.1f}% coverage)\n", s.num_elites, 100.0 * s.coverage);
  fmt::print("  fitness     best {:.2f}, median {:.2f}, mean {:.2f}\n", s.best_fitness,
             s.median_fitness, s.mean_fitness);
  fmt::print("  made with   {} evaluations in {} generations, seed {}, {} emitter\n",
             map.info.num_evaluations, map.info.num_generations, map.info.seed, map.info.emitter);
  fmt::print("  code        {}; {} (physics: {})\n", map.info.code_version, map.info.engine,
             map.info.physics);
  fmt::print("  created     {}\n", map.info.created_utc);
}

void run_import(const std::string& format, const std::string& file, const std::string& out) {
  if (format != "ite2015") {
    throw ConfigError(fmt::format("--format '{}': import reads 'ite2015'", format));
  }
  if (out.empty()) {
    throw ConfigError("ite map import: --out DIR is required");
  }
  run::require_no_map(out, "import");
  io::MapInfo info;
  info.code_version = "imported from the 2015 text archive " + file;
  info.emitter = "unknown";
  io::MapFile map = io::read_ite2015_text(file, qd::Grid::hexapod_duty(), hx::kNumParams, info);
  map.archive_config.qd_score_offset = -1.0;
  map.info.num_evaluations = 0;
  io::write_map(out, map);
  fmt::print(stderr, "ite map import: {} elites from {} into {}\n", map.elites.size(), file, out);
}

void run_export(const std::string& format, const std::string& path, const std::string& out) {
  const io::MapFile map = io::read_map(path);
  std::string text;
  if (format == "ite2015") {
    text = io::to_ite2015_text(map);
  } else if (format == "csv") {
    text = io::to_csv(map);
  } else {
    throw ConfigError(fmt::format("--format '{}': export writes 'ite2015' or 'csv'", format));
  }
  if (out.empty() || out == "-") {
    fmt::print("{}", text);
  } else {
    refuse_overwriting_inputs(out, "--out", {path});
    write_file_atomically(out, text);
  }
}

}  // namespace

void add_map_command(CLI::App& app, Distributed& dist) {
  auto opt = std::make_shared<MapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map", "Build a behaviour-performance map with MAP-Elites (or: map info|import|export)");
  cmd->add_option("--robot", opt->robot,
                  "robot: hexapod (default), arm (docs/arm.md) or mjcf:FILE.xml (docs/mujoco.md)");
  cmd->add_option("--evals", opt->evals, "evaluation budget (total, also when resuming)")
      ->check(unsigned_flag(1, kMaxStoredInteger));
  cmd->add_option("--threads", opt->threads, "worker threads per process (default: all cores)")
      ->check(threads_validator());
  cmd->add_option("--seed", opt->seed, "random seed (default 1)")
      ->check(unsigned_flag(0, kMaxStoredInteger))
      ->each([opt](const std::string&) { opt->seed_given = true; });
  cmd->add_option("--out", opt->out, "run directory (map, checkpoints, stats.csv, config)");
  cmd->add_option("--descriptor", opt->descriptor, "behaviour descriptor (default: duty)");
  add_physics_option(*cmd, opt->physics);
  cmd->add_option("--robot-config", opt->robot_config,
                  "with --robot mjcf:FILE.xml: its TOML robot config (default FILE.toml)");
  cmd->add_option("--config", opt->config, "TOML file overlaying the defaults "
                                           "(configs/map_hexapod.toml lists every key)");
  cmd->add_option("--resume", opt->resume, "continue the run in this directory");
  cmd->add_option("--checkpoint-every", opt->checkpoint_every,
                  "generations between checkpoints (default 10)")
      ->check(unsigned_flag(1, std::numeric_limits<int>::max()));
  cmd->add_flag("--quiet", opt->quiet, "no progress on stderr");

  auto info_path = std::make_shared<std::string>();
  auto info_json = std::make_shared<bool>(false);
  CLI::App* info = cmd->add_subcommand("info", "Summarise a map file");
  info->add_option("MAP", *info_path, "map directory or map.toml")->required();
  info->add_flag("--json", *info_json, "one JSON object");
  auto info_robot = std::make_shared<std::string>();
  info->add_option("--robot", *info_robot, "check that the map is this robot's (hexapod, arm)");
  info->callback([info_path, info_json, info_robot] {
    run_info(*info_path, *info_json, *info_robot);
  });

  auto io_format = std::make_shared<std::string>();
  auto io_in = std::make_shared<std::string>();
  auto io_out = std::make_shared<std::string>();
  CLI::App* imp = cmd->add_subcommand("import", "Read a map in another format into an ite map");
  imp->add_option("--format", *io_format, "ite2015 (the 2015 text archive layout)")->required();
  imp->add_option("FILE", *io_in, "the file to import")->required();
  imp->add_option("--out", *io_out, "directory of the new map")->required();
  imp->callback([=] { run_import(*io_format, *io_in, *io_out); });
  CLI::App* exp = cmd->add_subcommand("export", "Write a map as ite2015 text or CSV");
  exp->add_option("--format", *io_format, "ite2015 | csv")->required();
  exp->add_option("MAP", *io_in, "map directory or map.toml")->required();
  exp->add_option("--out", *io_out, "output file (default: stdout)");
  exp->callback([=] { run_export(*io_format, *io_in, *io_out); });

  cmd->callback([cmd, opt, &dist] {
    if (!cmd->get_subcommands().empty()) {
      return;
    }
    install_map_stop_handlers();
    // a resumed run is the robot's its directory says
    const std::string robot =
        !opt->robot.empty() || opt->resume.empty() ? opt->robot : run_dir_robot(opt->resume);
    // no --robot: the default robot (RobotSpec's)
    run_robot_map(*opt, robot.empty() ? run::RobotSpec{}.name : robot, dist);
  });
}

}  // namespace ite::app
