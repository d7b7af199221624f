// A map of the planar arm with MAP-Elites, from the library alone: the registry makes the robot,
// run::MapRun runs it in a folder (checkpointed: run it again with a larger budget to continue).
//   arm_map DIR [EVALUATIONS]       (default 20000)
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "ite/robots/registry.hpp"
#include "ite/run/map_run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: arm_map DIR [EVALUATIONS]\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const std::uint64_t evaluations = argc > 2 ? std::stoull(argv[2]) : 20000;
  try {
    // a new run of the intact arm, or the run DIR holds (to the new budget)
    const bool resume = std::filesystem::exists(dir / "map.toml");
    ite::run::RobotSpec spec;
    if (resume) {
      spec = ite::run::robot_spec_of_run(dir);
    } else {
      spec.name = "arm";
      spec.seed = 1;
    }
    spec.evaluations = evaluations;
    const auto robot = ite::robots::make_robot(spec);
    ite::run::MapRun run =
        resume ? ite::run::MapRun::resume(dir, *robot) : ite::run::MapRun::create(dir, *robot);
    const auto progress = [](const ite::run::MapProgress& p) {
      if (p.generation % 10 == 0) {
        std::printf("%8llu evaluations, coverage %5.1f%%\n",
                    static_cast<unsigned long long>(p.evaluations), 100.0 * p.stats.coverage);
      }
    };
    run.run(0, ite::run::thread_pool_evaluate(*robot, /*threads=*/0), progress);

    const ite::qd::ArchiveStats s = run.map_elites().archive().stats();
    std::printf("%s: %llu evaluations, %lld elites (coverage %.1f%%), best %.4f rad^2\n",
                robot->description().c_str(), static_cast<unsigned long long>(run.evaluations()),
                static_cast<long long>(s.num_elites), 100.0 * s.coverage, s.best_fitness);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
