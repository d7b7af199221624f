// `ite eval` and `ite map` on a user's own robot: --robot mjcf:FILE.xml (docs/mujoco.md).
#include "apps/ite/mjcf_commands.hpp"

#include "apps/ite/commands.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "ite/core/error.hpp"
#ifdef ITE_WITH_MUJOCO
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/parallel.hpp"
#include "ite/core/version.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/robots/mjcf/evaluator.hpp"
#include "ite/robots/mjcf/robot_config.hpp"
#include "ite/sim/physics.hpp"
#endif

namespace ite::app {

#ifdef ITE_WITH_MUJOCO

namespace {

namespace mj = ite::robots::mjcf;

sim::mujoco::MjcfRobotConfig robot_config_of(const std::string& robot,
                                             const std::string& robot_config) {
  const std::filesystem::path model = mj::parse_robot_flag(robot);
  std::filesystem::path config = robot_config;
  if (config.empty()) {
    config = model;
    config.replace_extension(".toml");
  }
  if (!std::filesystem::exists(config)) {
    throw ConfigError(fmt::format("--robot {}: no robot config {} (give --robot-config FILE.toml)",
                                  robot, config.string()));
  }
  return mj::load_robot_config(config, model);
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
                   int threads,
                   bool json) {
  const sim::mujoco::MjcfRobot model(robot_config_of(robot, robot_config));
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
    fmt::print("{} on {}: {} signal groups, {} feet\n", robot,
               sim::engine_version(sim::Physics::kMujoco), model.config().signals.size(),
               model.config().num_feet());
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

void run_mjcf_map(const std::string& robot,
                  const std::string& robot_config,
                  std::uint64_t evals,
                  std::uint64_t seed,
                  const std::string& out,
                  int threads,
                  bool quiet) {
  if (evals == 0) {
    throw ConfigError("ite map --robot mjcf:...: give the budget with --evals N");
  }
  if (out.empty()) {
    throw ConfigError("ite map --robot mjcf:...: --out DIR is required");
  }
  if (std::filesystem::exists(std::filesystem::path(out) / "map.toml")) {
    throw ConfigError(fmt::format("--out {}: already holds a map; choose another directory", out));
  }
  const sim::mujoco::MjcfRobot model(robot_config_of(robot, robot_config));
  const int dim = model.config().genome_dim();
  const auto num_feet = static_cast<std::size_t>(model.config().num_feet());
  qd::GridConfig grid;
  grid.cells_per_dim.assign(num_feet, 5);
  grid.lower.assign(num_feet, 0.0);
  grid.upper.assign(num_feet, 1.0);
  grid.binning = qd::BinningMode::kRound;
  qd::MapElitesConfig me_config;
  me_config.seed = seed;
  qd::SampledEmitterConfig emitter;
  emitter.genome_dim = static_cast<std::size_t>(dim);
  qd::MapElites me(me_config, qd::Grid(grid), std::make_unique<qd::SampledEmitter>(emitter));
  WorkerPool<mj::MjcfEvaluator> pool(threads,
                                     [&] { return std::make_unique<mj::MjcfEvaluator>(model); });
  std::vector<qd::Evaluation> evaluations;
  while (me.num_evaluations() < evals) {
    const qd::Batch batch = me.ask(evals - me.num_evaluations());
    evaluations.assign(batch.size(), qd::Evaluation{});
    pool.run(batch.size(), [&](mj::MjcfEvaluator& e, std::size_t k) {
      evaluations[k] = e.evaluate(batch.genomes[k]);
    });
    (void)me.tell(batch, evaluations);
    if (!quiet) {
      const auto& g = me.history().back();
      fmt::print(stderr, "ite map {}: {} evaluations, {} cells, best {:.3f} m\n", robot,
                 me.num_evaluations(), g.archive.num_elites, g.archive.best_fitness);
    }
  }
  io::MapInfo info;
  info.robot = robot;
  info.descriptor = "duty";
  info.emitter = "sampled";
  info.physics = "mujoco";
  info.engine = sim::engine_version(sim::Physics::kMujoco);
  info.code_version = fmt::format("ite {} ({})", ite::version(), ite::git_revision());
  info.seed = seed;
  info.num_evaluations = me.num_evaluations();
  info.num_generations = me.num_generations();
  info.evaluation = {{"duration_s", fmt::format("{}", model.config().duration_s)},
                     {"control_dt_s", fmt::format("{}", model.config().control_dt_s)},
                     {"robot_config", model.config().source}};
  io::MapFile map = io::map_from_archive(me.archive(), info);
  map.genome_dim = static_cast<std::size_t>(dim);
  std::filesystem::create_directories(out);
  io::write_map(out, map);
  if (!quiet) {
    fmt::print(stderr, "ite map {}: wrote {}\n", robot, out);
  }
}

void run_mjcf_adapt(const std::string& robot,
                    const std::string& robot_config,
                    const std::string& map_path,
                    const std::vector<std::string>& damages,
                    int trials,
                    bool quiet) {
  if (map_path.empty()) {
    throw ConfigError("ite adapt --robot mjcf:...: --map DIR (a map of this robot) is required");
  }
  sim::mujoco::MjcfRobotConfig config = robot_config_of(robot, robot_config);
  for (const std::string& d : damages) {
    std::size_t start = 0;
    while (start <= d.size()) {
      const std::size_t comma = std::min(d.find(',', start), d.size());
      const std::string one = d.substr(start, comma - start);
      if (one.rfind("missing:", 0) != 0 || one.size() == 8) {
        throw ConfigError(
            fmt::format("--damage '{}': expected missing:BODY for an MJCF robot "
                        "(the body and everything below it are removed)",
                        one));
      }
      config.missing_bodies.push_back(one.substr(8));
      start = comma + 1;
    }
  }
  const io::MapFile map = io::read_map(map_path);
  if (static_cast<int>(map.genome_dim) != config.genome_dim()) {
    throw ConfigError(
        fmt::format("--map {}: {} parameters per controller, the robot's config "
                    "has {} (3 per signal group)",
                    map_path, map.genome_dim, config.genome_dim()));
  }
  if (map.elites.empty()) {
    throw ConfigError(fmt::format("--map {}: the map has no entries", map_path));
  }
  std::string damage_text;
  for (const std::string& b : config.missing_bodies) {
    damage_text += (damage_text.empty() ? "missing " : ", ") + b;
  }
  const sim::mujoco::MjcfRobot damaged(config);
  mj::MjcfEvaluator robot_sim(damaged);
  const adapt::Repertoire repertoire = adapt::Repertoire::from_elites(map.elites);
  adapt::MboaConfig mboa;
  if (trials > 0) {
    mboa.max_trials = trials;
  }
  adapt::Mboa adapter(repertoire, mboa);
  if (!quiet) {
    fmt::print("ite adapt: M-BOA on {} ({}), map {} ({} entries)\n", robot,
               damage_text.empty() ? "intact" : damage_text, map_path, map.elites.size());
    fmt::print("{:>5} {:>9} {:>9}  {}\n", "trial", "predicted", "measured", "duty factors");
  }
  while (!adapter.should_stop()) {
    const adapt::Proposal p = adapter.propose();
    const sim::mujoco::MjcfTrial t = robot_sim.run(p.genome);
    const double measured = t.valid ? t.fitness_m : 0.0;
    adapter.observe(measured);
    if (!quiet) {
      std::string duty;
      for (double d : t.duty_factors) {
        duty += fmt::format(" {:.2f}", d);
      }
      fmt::print("{:>5} {:>9.3f} {:>9.3f} {}\n", adapter.num_trials(), p.mean, measured, duty);
    }
  }
  const adapt::Trial& best = adapter.result().best();
  fmt::print("best: {:.3f} m after {} trials (the map's best entry does {:.3f} m intact)\n",
             best.observed, adapter.num_trials(), adapter.result().trace.front().proposal.prior);
}

#else

void run_mjcf_adapt(const std::string& robot,
                    const std::string&,
                    const std::string&,
                    const std::vector<std::string>&,
                    int,
                    bool) {
  throw ConfigError("--robot " + robot + ": this ite was built without MuJoCo");
}

bool is_mjcf_robot(const std::string& robot) {
  return robot.rfind("mjcf:", 0) == 0;
}

void run_mjcf_eval(const std::string& robot,
                   const std::string&,
                   const std::string&,
                   const std::string&,
                   int,
                   bool) {
  throw ConfigError("--robot " + robot + ": this ite was built without MuJoCo");
}

void run_mjcf_map(const std::string& robot,
                  const std::string&,
                  std::uint64_t,
                  std::uint64_t,
                  const std::string&,
                  int,
                  bool) {
  throw ConfigError("--robot " + robot + ": this ite was built without MuJoCo");
}

#endif

}  // namespace ite::app
