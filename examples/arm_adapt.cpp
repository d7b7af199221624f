// IT&E's two steps on the planar arm, from the library alone: a map of the intact arm with
// MAP-Elites (run::MapRun in DIR), then M-BOA adapting the arm with its last joint (5) stuck at
// 45 degrees until it reaches the default target within 5 cm or its trials run out
// (run::run_adaptation). No engine.
//   arm_adapt DIR [EVALUATIONS] [TRIALS]       (defaults 60000 and 30)
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "ite/robots/registry.hpp"
#include "ite/run/adaptation.hpp"
#include "ite/run/map_run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: arm_adapt DIR [EVALUATIONS] [TRIALS]\n");
    return 2;
  }
  const std::uint64_t evaluations = argc > 2 ? std::stoull(argv[2]) : 60000;
  const int trials = argc > 3 ? std::stoi(argv[3]) : 30;
  try {
    // step 1: the map of the intact arm (reaching every point it can, with straight joints)
    ite::run::RobotSpec intact;
    intact.name = "arm";
    intact.seed = 1;
    intact.evaluations = evaluations;
    const auto arm = ite::robots::make_robot(intact);
    ite::run::MapRun map_run = ite::run::MapRun::create(argv[1], *arm);
    map_run.run(0, ite::run::thread_pool_evaluate(*arm, /*threads=*/0));
    const ite::io::MapFile map = map_run.map();
    std::printf("map: %zu entries after %llu evaluations\n", map.elites.size(),
                static_cast<unsigned long long>(map_run.evaluations()));

    // step 2: the damaged arm reaches the target with the map as its prior
    ite::run::RobotSpec damaged;
    damaged.name = "arm";
    damaged.variant = "adaptation";
    damaged.damages = {"stuck:5:45"};
    const auto robot = ite::robots::make_robot(damaged);
    robot->check_map(map, argv[1]);
    const ite::adapt::Repertoire repertoire = robot->repertoire(map);
    const auto adapter = ite::run::make_adapter(ite::run::Method::kIte, repertoire, trials,
                                                /*seed=*/1, robot->adaptation_settings());
    ite::run::AdaptationOptions options;
    options.on_trial = [](const ite::run::TrialRecord& r, const ite::adapt::Adapter& a) {
      std::printf("trial %2d: %.4f m from the target (predicted %.4f)\n", a.num_trials(),
                  -r.measured, -r.trial.proposal.mean);
    };
    const ite::run::AdaptationRun run =
        ite::run::run_adaptation(*adapter, ite::run::robot_trial(*robot), options);
    std::printf("%s: %zu trials, best %.4f m from the target\n", robot->description().c_str(),
                run.trials.size(), -adapter->result().best().observed);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
