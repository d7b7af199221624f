// The QD core on the task of hucebot/fast_map-elites (issue 16, "Speed"), as
// BM_ArmTaskOneMillionEvaluations (qd_bench.cpp) runs it: a 10-joint planar arm of unit length,
// fitness = -variance of the joint angles, descriptor = the end effector scaled to [0, 1]^2, a
// 64 x 64 grid, batches of 128 after 1,000 random genomes, Iso+LineDD (0.01, 0.2), elitist
// insertion, 1 M evaluations from an empty archive, one thread: ask / evaluate / tell. A plain
// program (each run's time, the median, the archive) to run beside its twin through Python,
// bench/arm10_python.py.
//
//   build/release/bench/arm10_bench [EVALUATIONS [REPETITIONS [SEED]]]
//
// Prints one line per repetition and the median; the last line is the archive's summary.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <vector>

#include "ite/qd/grid.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/map_elites.hpp"

namespace {

constexpr std::size_t kJoints = 10;
constexpr double kNumJoints = 10.0;
constexpr std::size_t kBatch = 128;
constexpr std::uint64_t kRandomInit = 1000;

// the arm: angle_j = (g_j - 0.5) pi, links of 1 / 10
void evaluate_arm(const std::vector<double>& g, ite::qd::Evaluation& out) {
  double heading = 0.0;
  double x = 0.0;
  double y = 0.0;
  double mean = 0.0;
  std::array<double, kJoints> a{};
  for (std::size_t j = 0; j < kJoints; ++j) {
    a[j] = (g[j] - 0.5) * std::numbers::pi;
    mean += a[j];
    heading += a[j];
    x += std::cos(heading) / kNumJoints;
    y += std::sin(heading) / kNumJoints;
  }
  mean /= kNumJoints;
  double var = 0.0;
  for (double v : a) {
    var += (v - mean) * (v - mean);
  }
  out.fitness = -var / kNumJoints;
  out.descriptor.assign({0.5 * (x + 1.0), 0.5 * (y + 1.0)});
  out.valid = true;
}

struct Result {
  double seconds{0.0};
  std::int64_t elites{0};
  double qd_score{0.0};
  double coverage{0.0};
};

Result run_once(std::uint64_t evaluations, std::uint64_t seed) {
  ite::qd::MapElitesConfig config;
  config.batch_size = kBatch;
  config.num_random_init = kRandomInit;
  config.seed = seed;
  config.archive.insertion_rule = ite::qd::InsertionRule::kElitist;
  config.archive.qd_score_offset = -3.0;
  ite::qd::Grid grid(ite::qd::GridConfig{{64, 64}, {0.0, 0.0}, {1.0, 1.0},
                                         ite::qd::BinningMode::kUniform});
  ite::qd::MapElites me(config, grid,
                        std::make_unique<ite::qd::IsoLineEmitter>(ite::qd::IsoLineEmitterConfig{
                            .genome_dim = kJoints, .iso_stddev = 0.01, .line_stddev = 0.2}));
  std::vector<ite::qd::Evaluation> out;
  const auto t0 = std::chrono::steady_clock::now();
  while (me.num_evaluations() < evaluations) {
    const ite::qd::Batch batch = me.ask(evaluations - me.num_evaluations());
    out.resize(batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      evaluate_arm(batch.genomes[i], out[i]);
    }
    (void)me.tell(batch, out);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const ite::qd::ArchiveStats stats = me.archive().stats();
  return {s, stats.num_elites, stats.qd_score, stats.coverage};
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t evaluations = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1'000'000;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 3;
  const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
  std::vector<double> times;
  Result r;
  for (int k = 0; k < reps; ++k) {
    r = run_once(evaluations, seed);
    times.push_back(r.seconds);
    std::printf("C++ run %d: %.3f s\n", k + 1, r.seconds);
  }
  std::sort(times.begin(), times.end());
  std::printf("C++ median of %d: %.3f s for %llu evaluations\n", reps, times[times.size() / 2],
              static_cast<unsigned long long>(evaluations));
  std::printf("archive: %lld elites, coverage %.4f, qd_score %.6f\n",
              static_cast<long long>(r.elites), r.coverage, r.qd_score);
  return 0;
}
