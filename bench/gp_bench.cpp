// Google Benchmark for ite::gp (M-BOA's Gaussian process). Not part of ctest; run e.g.
//   build/release/bench/gp_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only]
#include <algorithm>
#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "ite/gp/gaussian_process.hpp"

namespace {

constexpr int kInputDim = 6;        // the hexapod's duty-factor descriptor
constexpr int kCellsPerDim = 5;     // round(4 d) in {0..4}
constexpr int kNumEntries = 15625;  // 5^6 map entries
constexpr int kMaxTrials = 20;      // M-BOA's trial budget

// uniform doubles in [0, 1) from a fixed seed (53 random bits)
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}

  double next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

// a full 6-D duty-factor map: one entry per cell, its raw descriptor jittered around the cell
// centre, its fitness (the prior) in [0, 2.5) m
struct Map {
  Eigen::MatrixXd descriptors{kNumEntries, kInputDim};
  Eigen::VectorXd fitness{kNumEntries};
};

Map make_map() {
  Uniform uniform(20150527);
  Map map;
  for (int cell = 0; cell < kNumEntries; ++cell) {
    int rest = cell;
    for (int d = 0; d < kInputDim; ++d) {
      const double centre = 0.25 * (rest % kCellsPerDim);
      rest /= kCellsPerDim;
      map.descriptors(cell, d) = std::clamp(centre + 0.25 * (uniform.next() - 0.5), 0.0, 1.0);
    }
    map.fitness(cell) = 2.5 * uniform.next();
  }
  return map;
}

const Map& shared_map() {
  static const Map map = make_map();
  return map;
}

// a damaged robot: every tested entry performs at 40–100 % of its map fitness
double observe(const Map& map, int cell, Uniform& uniform) {
  return map.fitness(cell) * (0.4 + 0.6 * uniform.next());
}

// BM_GpAddSample/n: build a GP of n samples by n add_sample calls (O(n²) each)
void BM_GpAddSample(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Map& map = shared_map();
  for (auto _ : state) {
    ite::gp::GaussianProcess gp(ite::gp::GaussianProcessConfig{}, kInputDim);
    gp.reserve(n);
    for (int i = 0; i < n; ++i) {
      // distinct cells spread over the map
      const int cell = static_cast<int>((static_cast<std::int64_t>(i) * 7919) % kNumEntries);
      gp.add_sample(map.descriptors.row(cell).transpose(), 0.9 * map.fitness(cell),
                    map.fitness(cell));
    }
    benchmark::DoNotOptimize(gp.alpha().data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["samples"] = n;
}

BENCHMARK(BM_GpAddSample)
    ->RangeMultiplier(2)
    ->Range(8, 512)
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMicrosecond);

// BM_GpPredictAll/n: posterior mean and variance at all 15,625 entries with n observations
void BM_GpPredictAll(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Map& map = shared_map();
  ite::gp::GaussianProcess gp(ite::gp::GaussianProcessConfig{}, kInputDim);
  Uniform uniform(1);
  for (int i = 0; i < n; ++i) {
    const int cell = static_cast<int>((static_cast<std::int64_t>(i) * 7919) % kNumEntries);
    gp.add_sample(map.descriptors.row(cell).transpose(), observe(map, cell, uniform),
                  map.fitness(cell));
  }
  Eigen::VectorXd mean(kNumEntries);
  Eigen::VectorXd variance(kNumEntries);
  for (auto _ : state) {
    gp.predict_all(map.descriptors, map.fitness, mean, variance);
    benchmark::DoNotOptimize(mean.data());
    benchmark::DoNotOptimize(variance.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kNumEntries);
  state.counters["observations"] = n;
}

BENCHMARK(BM_GpPredictAll)
    ->Arg(1)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMicrosecond);

// BM_GpAdaptationSequence: 20 M-BOA trials on the full map, each = predict_all over all entries,
// UCB argmax (κ = 0.05), add_sample of the observation; one iteration = the whole sequence
void BM_GpAdaptationSequence(benchmark::State& state) {
  const Map& map = shared_map();
  constexpr double kUcbKappa = 0.05;
  Eigen::VectorXd mean(kNumEntries);
  Eigen::VectorXd variance(kNumEntries);
  for (auto _ : state) {
    Uniform uniform(2);
    ite::gp::GaussianProcess gp(ite::gp::GaussianProcessConfig{}, kInputDim);
    gp.reserve(kMaxTrials);
    for (int trial = 0; trial < kMaxTrials; ++trial) {
      gp.predict_all(map.descriptors, map.fitness, mean, variance);
      Eigen::Index best = 0;
      (mean.array() + kUcbKappa * variance.array().sqrt()).maxCoeff(&best);
      const int cell = static_cast<int>(best);
      gp.add_sample(map.descriptors.row(cell).transpose(), observe(map, cell, uniform),
                    map.fitness(cell));
    }
    benchmark::DoNotOptimize(gp.alpha().data());
  }
  state.SetItemsProcessed(state.iterations() * kMaxTrials);
  state.counters["trials"] = kMaxTrials;
}

BENCHMARK(BM_GpAdaptationSequence)->MinWarmUpTime(0.1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
