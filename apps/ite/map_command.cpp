// `ite map`: build a behaviour-performance map with MAP-Elites (step 1 of IT&E), and the map
// file tools `ite map info | import | export`.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fmt/core.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/distributed.hpp"
#include "apps/ite/map_config.hpp"
#include "apps/ite/mjcf_commands.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/version.hpp"
#include "ite/io/map_io.hpp"
#include "ite/io/map_text.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/physics.hpp"

namespace ite::app {

namespace {

namespace hx = ite::robots::hexapod;

/// one worker thread's simulator and its telemetry buffer
struct Worker {
  Worker(const sim::RobotModel& model, const sim::WorldConfig& world, const hx::EvalConfig& c,
         const sim::PlantFactory& factory)
      : evaluator(model, world, c, factory) {}

  hx::HexapodEvaluator evaluator;
  hx::Telemetry telemetry;
};

// set by SIGINT/SIGTERM: the run checkpoints and stops
std::atomic<bool> g_stop_requested{false};

extern "C" void on_stop_signal(int /*signal*/) { g_stop_requested.store(true); }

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

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) {
    return "?";
  }
  const auto total = static_cast<long>(s);
  if (total >= 3600) {
    return fmt::format("{}h{:02d}m", total / 3600, static_cast<int>((total % 3600) / 60));
  }
  if (total >= 60) {
    return fmt::format("{}m{:02d}s", total / 60, static_cast<int>(total % 60));
  }
  return fmt::format("{}s", total);
}

std::unique_ptr<qd::Emitter> make_emitter(const MapRunConfig& c) {
  if (c.emitter == "polynomial") {
    return std::make_unique<qd::PolynomialMutationEmitter>(c.polynomial);
  }
  if (c.emitter == "iso_line") {
    return std::make_unique<qd::IsoLineEmitter>(c.iso_line);
  }
  return std::make_unique<qd::SampledEmitter>(c.sampled);
}

const char* kStatsHeader =
    "generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,qd_score,"
    "elapsed_s\n";

std::string stats_row(const qd::GenerationStats& g, double elapsed_s) {
  return fmt::format("{},{},{},{},{},{},{},{:.6f},{:.4f},{:.6f},{:.4f},{:.1f}\n", g.generation,
                     g.num_evaluations, g.batch_size, g.num_invalid, g.num_new, g.num_improved,
                     g.archive.num_elites, g.archive.coverage, g.archive.best_fitness,
                     g.archive.mean_fitness, g.archive.qd_score, elapsed_s);
}

/// the stats rows of a run directory up to (and including) `generations`
std::vector<std::string> read_stats_rows(const std::filesystem::path& path,
                                         std::uint64_t generations, double& elapsed_s) {
  std::vector<std::string> rows;
  std::ifstream in(path);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    if (rows.size() >= generations || line.empty()) {
      break;
    }
    const auto comma = line.rfind(',');
    elapsed_s = std::stod(line.substr(comma + 1));
    rows.push_back(line + "\n");
  }
  return rows;
}

sim::WorldConfig world_of(const MapRunConfig& c) {
  sim::WorldConfig world;
  world.slope_rad = c.slope_deg * std::numbers::pi / 180.0;
  const double dt_2015 = hx::EvalConfig{}.dt_s;
  if (c.evaluation.dt_s != dt_2015) {
    world = world.with_contact_time_step(dt_2015, c.evaluation.dt_s);
  }
  return world;
}

io::MapInfo info_of(const MapRunConfig& c) {
  io::MapInfo info;
  info.robot = c.robot;
  info.descriptor = c.descriptor;
  info.damage = hx::parse_damages(c.damage).to_string();
  info.emitter = c.emitter;
  info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  info.physics = c.physics;
  info.engine = sim::engine_version(sim::parse_physics(c.physics, "physics"));
  info.seed = c.seed;
  info.evaluation = {
      {"variant", c.evaluation.variant == hx::EvalConfig::Variant::kMapCreation ? "map"
                                                                                : "adaptation"},
      {"duration_s", fmt::format("{}", c.evaluation.duration_s)},
      {"dt_s", fmt::format("{}", c.evaluation.dt_s)},
      {"slope_deg", fmt::format("{}", c.slope_deg)}};
  return info;
}

void run_map(const MapOptions& opt, Distributed& dist) {
  if (is_mjcf_robot(opt.robot)) {
    run_mjcf_map(opt.robot, opt.robot_config, opt.evals, opt.seed_given ? opt.seed : 1, opt.out,
                 opt.threads, opt.quiet);
    return;
  }
  const std::filesystem::path dir = opt.resume.empty() ? opt.out : opt.resume;
  MapRunConfig config;
  std::optional<io::MapFile> checkpoint;
  if (!opt.resume.empty()) {
    // everything comes from the run directory; only the budget and the threads may change
    if (!opt.config.empty() || opt.seed_given || !opt.descriptor.empty() || !opt.out.empty()
        || !opt.physics.empty()) {
      throw ConfigError("ite map --resume DIR: the run's settings come from DIR/config.toml; "
                        "only --evals and --threads may be given");
    }
    load_map_config(dir / "config.toml", config);
    checkpoint = io::read_map(dir);
    if (!checkpoint->rng_state) {
      throw IoError(fmt::format("{}: the map has no checkpoint state (not written by ite map?)",
                                dir.string()));
    }
  } else {
    if (opt.out.empty()) {
      throw ConfigError("ite map: --out DIR is required (or --resume DIR)");
    }
    if (!opt.config.empty()) {
      load_map_config(opt.config, config);
    }
    if (!opt.robot.empty()) {
      config.robot = opt.robot;
    }
    if (!opt.descriptor.empty()) {
      config.descriptor = opt.descriptor;
    }
    if (opt.seed_given) {
      config.seed = opt.seed;
    }
    if (!opt.physics.empty()) {
      config.physics = opt.physics;
    }
    if (std::filesystem::exists(dir / "map.toml")) {
      throw ConfigError(fmt::format("--out {}: already holds a map; continue it with --resume {} "
                                    "or choose another directory",
                                    dir.string(), dir.string()));
    }
  }
  if (opt.evals > 0) {
    config.evaluations = opt.evals;
  }
  if (opt.checkpoint_every > 0) {
    config.checkpoint_every = opt.checkpoint_every;
  }
  if (config.evaluations == 0) {
    throw ConfigError("ite map: give the budget with --evals N (or map.evaluations in --config)");
  }
  config.map_elites.seed = config.seed;
  config.validate();

  const hx::Damage damage = hx::parse_damages(config.damage);
  const sim::RobotModel model = hx::build_model(hx::HexapodParams{}, damage);
  const sim::Physics physics = sim::parse_physics(config.physics, "--physics");
  const sim::WorldConfig world = physics == sim::Physics::kOde ? world_of(config) : [&] {
    sim::WorldConfig w;
    w.slope_rad = config.slope_deg * std::numbers::pi / 180.0;
    return w;
  }();
  const hx::EvalConfig evaluation = config.evaluation.for_physics(physics);
  const sim::PlantFactory factory = sim::plant_factory(physics);
  const hx::DescriptorSpec spec = hx::descriptor_spec(config.descriptor);
  const bool telemetry = hx::needs_telemetry(config.descriptor);
  WorkerPool<Worker> pool(opt.threads, [&] {
    return std::make_unique<Worker>(model, world, evaluation, factory);
  });

  // evaluation of one genome, used by every rank
  const auto evaluate_local = [&](const std::vector<std::vector<double>>& genomes,
                                  std::span<const std::size_t> indices,
                                  std::vector<qd::Evaluation>& out) {
    pool.run(
        indices.size(),
        [&](Worker& w, std::size_t k) {
          const std::vector<double>& genome = genomes[indices[k]];
          if (!telemetry) {
            out[k] = w.evaluator.evaluate(genome);
            return;
          }
          const hx::TrialResult r = w.evaluator.run(genome, &w.telemetry);
          qd::Evaluation e;
          e.fitness = r.fitness_m;
          e.valid = r.alive();
          e.reason = r.reason;
          e.descriptor = r.alive() ? hx::compute_descriptor(config.descriptor, w.telemetry, r,
                                                            config.evaluation)
                                   : std::vector<double>(static_cast<std::size_t>(spec.dims), 0.0);
          out[k] = std::move(e);
        },
        &g_stop_requested);
  };
  if (!dist.is_root()) {
    dist.serve(evaluate_local, g_stop_requested);
    return;
  }

  // the cells: the descriptor's grid, or a CVT over the same box (saved with the map)
  qd::CellSpace cells = qd::Grid(spec.grid);
  if (checkpoint) {
    cells = checkpoint->cells;
  } else if (config.cells == "cvt") {
    qd::CvtConfig cvt;
    cvt.num_centroids = config.cvt_cells;
    cvt.num_samples = config.cvt_samples;
    cvt.lower = spec.grid.lower;
    cvt.upper = spec.grid.upper;
    cvt.seed = config.seed;
    cells = qd::Cvt::build(cvt, pool.num_threads());
  }
  const std::size_t descriptor_dim = spec.grid.lower.size();
  qd::MapElites me(config.map_elites, cells, make_emitter(config));
  std::vector<std::string> rows;
  double elapsed_offset = 0.0;
  if (checkpoint) {
    qd::MapElitesState state;
    state.elites = checkpoint->elites;
    state.rng_state = *checkpoint->rng_state;
    state.num_evaluations = checkpoint->info.num_evaluations;
    state.num_generations = checkpoint->info.num_generations;
    me.restore_state(state);
    rows = read_stats_rows(dir / "stats.csv", state.num_generations, elapsed_offset);
  } else {
    std::filesystem::create_directories(dir);
    write_file_atomically(dir / "config.toml", config.to_toml());
  }
  const io::MapInfo base_info = info_of(config);

  const auto save = [&](const qd::MapElitesState& state) {
    io::MapInfo info = base_info;
    info.num_evaluations = state.num_evaluations;
    info.num_generations = state.num_generations;
    qd::Archive archive(cells, config.map_elites.archive);
    for (const qd::Elite& e : state.elites) {
      archive.restore(e);
    }
    io::MapFile map = io::map_from_archive(archive, info);
    map.genome_dim = hx::kNumParams;
    map.rng_state = state.rng_state;
    std::string csv = kStatsHeader;
    for (const auto& r : rows) {
      csv += r;
    }
    write_file_atomically(dir / "stats.csv", csv);
    io::write_map(dir, map);
  };

  const bool tty = isatty(fileno(stderr)) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t start_evals = me.num_evaluations();
  auto last_print = t0 - std::chrono::seconds(10);
  if (!opt.quiet) {
    fmt::print(stderr, "ite map: {} on {} ({}), {} threads x {} rank(s), seed {}, budget {} "
               "evaluations{}, writing {}\n",
               config.robot, sim::engine_version(physics), damage.to_string(), pool.num_threads(),
               dist.size(), config.seed, config.evaluations,
               checkpoint ? fmt::format(", resumed at {}", me.num_evaluations()) : "",
               dir.string());
  }
  std::vector<qd::Evaluation> evaluations;
  while (me.num_evaluations() < config.evaluations) {
    // the state before this generation: what a checkpoint holds if the batch is interrupted
    const std::string rng_before = me.rng().state();
    const qd::Batch batch = me.ask(config.evaluations - me.num_evaluations());
    evaluations.assign(batch.size(), qd::Evaluation{});
    const bool complete = dist.evaluate(batch.genomes, descriptor_dim, evaluations,
                                        evaluate_local, g_stop_requested);
    if (!complete || g_stop_requested.load()) {
      qd::MapElitesState state;
      state.rng_state = rng_before;
      state.num_evaluations = batch.first_evaluation_index;
      state.num_generations = me.num_generations();
      me.archive().for_each_elite([&](const qd::Elite& e) { state.elites.push_back(e); });
      save(state);
      dist.stop();
      if (!opt.quiet) {
        fmt::print(stderr, "\nite map: interrupted; checkpoint at {} evaluations in {}; continue "
                   "with: ite map --resume {}\n",
                   state.num_evaluations, dir.string(), dir.string());
      }
      throw Interrupted();
    }
    (void)me.tell(batch, evaluations);
    const qd::GenerationStats& g = me.history().back();
    rows.push_back(stats_row(g, elapsed_offset + g.elapsed_s));
    const bool last = me.num_evaluations() >= config.evaluations;
    if (me.num_generations() % static_cast<std::uint64_t>(config.checkpoint_every) == 0 || last) {
      save(me.state());
    }
    const auto now = std::chrono::steady_clock::now();
    if (!opt.quiet && (now - last_print > std::chrono::seconds(1) || last)) {
      last_print = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double rate = static_cast<double>(me.num_evaluations() - start_evals) / elapsed;
      const double eta = static_cast<double>(config.evaluations - me.num_evaluations()) / rate;
      fmt::print(stderr,
                 "{}{:>10}/{} evals ({:5.1f}%) | {:6.1f} evals/s | ETA {:>7} | coverage {:5.1f}% "
                 "| best {:.2f} | mean {:.2f} | QD {:.0f}{}",
                 tty ? "\r" : "", me.num_evaluations(), config.evaluations,
                 100.0 * static_cast<double>(me.num_evaluations())
                     / static_cast<double>(config.evaluations),
                 rate, format_duration(eta), 100.0 * g.archive.coverage, g.archive.best_fitness,
                 g.archive.mean_fitness, g.archive.qd_score, tty && !last ? "" : "\n");
      std::fflush(stderr);
    }
  }
  dist.stop();
  if (!opt.quiet) {
    const qd::ArchiveStats s = me.archive().stats();
    fmt::print(stderr,
               "ite map: done: {} evaluations, {} elites ({:.1f}% of {} cells), best {:.2f} m, "
               "median {:.2f} m; map in {}\n",
               me.num_evaluations(), s.num_elites, 100.0 * s.coverage,
               me.archive().num_cells(), s.best_fitness, s.median_fitness, dir.string());
  }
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
  cmd->add_option("--evals", opt->evals, "evaluation budget (total, also when resuming)");
  cmd->add_option("--threads", opt->threads, "worker threads per process (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", opt->seed, "random seed (default 1)")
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
                  "generations between checkpoints (default 10)");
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
    if (opt->robot == "arm" || (opt->robot.empty() && !opt->resume.empty()
                                && is_arm_run_dir(opt->resume))) {
      if (!opt->descriptor.empty()) {
        throw ConfigError("--descriptor: the arm's descriptor is its end effector (x, y)");
      }
      run_arm_map(ArmMapOptions{.evals = opt->evals, .threads = opt->threads, .seed = opt->seed,
                                .seed_given = opt->seed_given, .out = opt->out,
                                .config = opt->config, .resume = opt->resume,
                                .quiet = opt->quiet, .checkpoint_every = opt->checkpoint_every});
      return;
    }
    std::signal(SIGINT, &on_stop_signal);
    std::signal(SIGTERM, &on_stop_signal);
    run_map(*opt, dist);
  });
}

}  // namespace ite::app
