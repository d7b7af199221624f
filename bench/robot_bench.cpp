// The C++ side of the Python bindings' overheads (issue 16, "Speed"; the Python side is
// bench/robot_python.py, the same work through `import ite`):
//   evaluate N REPS  the library's batch evaluation (run::thread_pool_evaluate, one thread) of
//                    the shipped map's first N controllers on the hexapod with leg 3 missing
//                    (adaptation trial), after one warm-up batch; the median of REPS batches
//   adapt REPS       a 20-trial M-BOA over the shipped map (no early stop: stop_value 1e9):
//                    (a) with a cheap trial, 0.5 x the mean gene; (b) on the simulated
//                    hexapod with leg 3 missing (run::robot_trial), no noise
//
//   build/release/bench/robot_bench evaluate 16 3
//   build/release/bench/robot_bench adapt 3
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/registry.hpp"
#include "ite/run/adaptation.hpp"
#include "ite/run/map_run.hpp"

namespace {

const char* kMap = ITE_SOURCE_DIR "/data/maps/hexapod_duty";

double seconds_of(const std::function<void()>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::unique_ptr<ite::run::Robot> damaged_hexapod() {
  ite::run::RobotSpec spec;
  spec.name = "hexapod";
  spec.damages = {"missing:3"};
  spec.variant = "adaptation";
  return ite::robots::make_robot(spec);
}

void bench_evaluate(std::size_t n, int reps) {
  const ite::io::MapFile map = ite::io::read_map(kMap);
  std::vector<std::vector<double>> genomes;
  for (std::size_t i = 0; i < n; ++i) {
    genomes.push_back(map.elites[i].genome);
  }
  const auto robot = damaged_hexapod();
  const ite::run::BatchEvaluate evaluate = ite::run::thread_pool_evaluate(*robot, 1);
  std::vector<ite::qd::Evaluation> out;
  evaluate(genomes, out);  // warm-up
  std::vector<double> times;
  for (int k = 0; k < reps; ++k) {
    times.push_back(seconds_of([&] { evaluate(genomes, out); }));
    std::printf("C++ evaluate %zu: %.4f s\n", n, times.back());
  }
  std::printf("C++ evaluate median of %d: %.4f s (%.2f ms per controller)\n", reps,
              median(times), 1e3 * median(times) / static_cast<double>(n));
}

void bench_adapt(int reps) {
  const ite::io::MapFile map = ite::io::read_map(kMap);
  ite::adapt::MboaConfig config;
  config.max_trials = 20;
  config.stop_value = 1e9;  // never: all 20 trials
  const auto robot = damaged_hexapod();
  for (const bool simulated : {false, true}) {
    std::vector<double> times;
    for (int k = 0; k < reps; ++k) {
      times.push_back(seconds_of([&] {
        // as ite.Mboa(map) does: the repertoire from the map's elites, then M-BOA on it
        const ite::adapt::Repertoire repertoire = ite::adapt::Repertoire::from_elites(map.elites);
        ite::adapt::Mboa mboa(repertoire, config);
        const ite::run::TrialFn trial =
            simulated ? ite::run::robot_trial(*robot) : [](const ite::adapt::Proposal& p) {
              const double mean =
                  std::accumulate(p.genome.begin(), p.genome.end(), 0.0) /
                  static_cast<double>(p.genome.size());
              return ite::qd::Evaluation{.fitness = 0.5 * mean, .descriptor = {}, .valid = true,
                                         .reason = {}};
            };
        const ite::run::AdaptationRun run = ite::run::run_adaptation(mboa, trial);
        if (run.trials.size() != 20) {
          std::fprintf(stderr, "expected 20 trials, got %zu\n", run.trials.size());
          std::exit(1);
        }
      }));
    }
    std::printf("C++ M-BOA 20 trials (%s): median of %d: %.4f s\n",
                simulated ? "simulated hexapod, missing:3" : "cheap trial", reps, median(times));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "evaluate" && argc > 3) {
    bench_evaluate(std::strtoul(argv[2], nullptr, 10), std::atoi(argv[3]));
  } else if (mode == "adapt" && argc > 2) {
    bench_adapt(std::atoi(argv[2]));
  } else {
    std::fprintf(stderr, "usage: robot_bench evaluate N REPS | adapt REPS\n");
    return 2;
  }
  return 0;
}
