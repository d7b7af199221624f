// A robot of your own in run::MapRun: a toy run::Robot with a closed-form fitness. Genome
// (x, y, z) in [0, 1]^3, behaviour (x, y) on a 10 x 10 grid, fitness -(z - x*y)^2 (0 at best
// in every cell); a checkpointed map in DIR.  custom_robot_map DIR [EVALUATIONS] (default 20000)
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "ite/core/error.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/run/map_run.hpp"

using namespace ite;  // NOLINT(google-build-using-namespace): a short example

struct ToyEvaluator final : qd::Evaluator {
  qd::Evaluation evaluate(std::span<const double> g) override {
    const double miss = g[2] - g[0] * g[1];
    return {.fitness = -miss * miss, .descriptor = {g[0], g[1]}, .valid = true, .reason = {}};
  }
  int genome_dim() const override { return 3; }
  int descriptor_dim() const override { return 2; }
};

struct ToyRobot final : run::Robot {
  std::string name() const override { return "toy"; }
  std::string condition() const override { return "intact"; }
  std::string description() const override { return "toy (z = x*y)"; }
  std::size_t genome_dim() const override { return 3; }
  std::size_t descriptor_dim() const override { return 2; }
  std::unique_ptr<qd::Evaluator> make_evaluator() const override {
    return std::make_unique<ToyEvaluator>();
  }
  run::MapSettings map_settings() const override {
    run::MapSettings s;
    s.genome_dim = 3;
    s.descriptor_dim = 2;
    s.make_cells = [](int) { return qd::Grid({{10, 10}, {0, 0}, {1, 1}}); };
    s.make_emitter = [] {
      return std::make_unique<qd::SampledEmitter>(
          qd::SampledEmitterConfig{.genome_dim = 3, .mutation_rate = 0.3});
    };
    s.map_elites = {.num_random_init = 100, .batch_size = 100, .seed = 1};
    s.map_elites.archive.insertion_rule = qd::InsertionRule::kElitist;  // plain MAP-Elites
    s.info.robot = "toy";
    s.info.descriptor = "xy";
    s.config_toml = "# the toy robot of examples/custom_robot_map.cpp\n";
    return s;
  }
  void check_map(const io::MapFile& map, const std::string& where) const override {
    if (map.info.robot != "toy") {
      throw ConfigError(where + ": not a toy map");
    }
  }
  adapt::Repertoire repertoire(const io::MapFile& map) const override {
    return adapt::Repertoire::from_elites(map.elites);
  }
  run::AdaptationSettings adaptation_settings() const override { return {}; }
};

int main(int argc, char** argv) try {
  const ToyRobot robot;
  run::MapRun map_run = run::MapRun::create(argc > 1 ? argv[1] : "toy_map", robot);
  map_run.run(argc > 2 ? std::stoull(argv[2]) : 20000, run::thread_pool_evaluate(robot, 0));
  // the genes are k/20: each cell's best misses z = x*y by at most 0.025
  const double worst = std::ranges::min(map_run.map().elites, {}, &qd::Elite::fitness).fitness;
  std::printf("toy map: %llu evaluations, coverage %.1f%%, worst elite %.6f\n",
              static_cast<unsigned long long>(map_run.evaluations()),
              100.0 * map_run.map_elites().archive().stats().coverage, worst);
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 1;
}
