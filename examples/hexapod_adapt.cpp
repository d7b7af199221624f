// IT&E's second step from the library alone: the hexapod with leg 3 missing adapts with the
// shipped behaviour-performance map (M-BOA, the 2015 observation noise), one line per trial.
//   hexapod_adapt MAP_DIR [TRIALS]       (MAP_DIR: data/maps/hexapod_duty; default 20 trials)
#include <cstdio>
#include <exception>
#include <string>

#include "ite/core/rng.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/hexapod/noise.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/adaptation.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: hexapod_adapt MAP_DIR [TRIALS]\n");
    return 2;
  }
  const int trials = argc > 2 ? std::stoi(argv[2]) : 20;
  try {
    ite::run::RobotSpec spec;
    spec.name = "hexapod";
    spec.damages = {"missing:3"};
    spec.variant = "adaptation";
    const auto robot = ite::robots::make_robot(spec);
    const ite::io::MapFile map = ite::io::read_map(argv[1]);
    robot->check_map(map, argv[1]);
    const ite::adapt::Repertoire repertoire = robot->repertoire(map);
    const auto adapter = ite::run::make_adapter(ite::run::Method::kIte, repertoire, trials,
                                                /*seed=*/1, robot->adaptation_settings());
    ite::Rng noise_rng = ite::Rng::derive(1, 2);
    ite::run::AdaptationOptions options;
    options.noise = [&](double m) { return ite::robots::hexapod::paper_noise(m, noise_rng); };
    double best_observed = -1e300;
    double best_measured = 0.0;  // what the controller observed best really does (no noise)
    options.on_trial = [&](const ite::run::TrialRecord& r, const ite::adapt::Adapter& a) {
      if (r.trial.observed > best_observed) {
        best_observed = r.trial.observed;
        best_measured = r.measured;
      }
      std::printf("trial %2d: cell %6lld, predicted %.3f m, measured %.3f m, observed %.3f m\n",
                  a.num_trials(), static_cast<long long>(r.trial.proposal.cell_index),
                  r.trial.proposal.mean, r.measured, r.trial.observed);
    };
    const ite::run::TrialFn trial = ite::run::robot_trial(*robot);
    const ite::run::AdaptationRun run = ite::run::run_adaptation(*adapter, trial, options);
    ite::adapt::Proposal reference_gait;
    reference_gait.genome = robot->adaptation_settings().start;
    const double reference = trial(reference_gait).fitness;
    std::printf(
        "%s: %s after %zu trials; best %.3f m, the reference gait %.3f m: gain %.3f m\n",
        robot->description().c_str(),
        run.stop_reason == ite::adapt::StopReason::kCriterionMet ? "stopped" : "budget used",
        run.trials.size(), best_measured, reference, best_measured - reference);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
