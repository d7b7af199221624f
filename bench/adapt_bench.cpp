// Google Benchmark for ite::adapt (M-BOA, step 2 of IT&E). Not part of ctest; run e.g.
//   build/release/bench/adapt_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
// Targets (brief): one proposal on a 15,625-entry 6-D map with up to 20 observations ≤ 1 ms;
// a whole 20-trial adaptation's computation ≤ 20 ms.
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <benchmark/benchmark.h>

#include "ite/adapt/acquisition.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/gp/gaussian_process.hpp"

namespace {

constexpr int kInputDim = 6;        // the hexapod's duty-factor descriptor
constexpr int kGenomeDim = 36;      // its controller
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

// a full 6-D duty-factor map (as gp_bench's): one entry per cell, the raw descriptor jittered
// around the cell centre, fitness (the prior) in [0, 2.5) m, random genomes
ite::adapt::Repertoire make_map() {
  Uniform uniform(20150527);
  Eigen::MatrixXd descriptors(kNumEntries, kInputDim);
  Eigen::VectorXd fitness(kNumEntries);
  ite::adapt::Repertoire::GenomeMatrix genomes(kNumEntries, kGenomeDim);
  std::vector<std::int64_t> cells(kNumEntries);
  for (int cell = 0; cell < kNumEntries; ++cell) {
    int rest = cell;
    for (int d = 0; d < kInputDim; ++d) {
      const double centre = 0.25 * (rest % kCellsPerDim);
      rest /= kCellsPerDim;
      descriptors(cell, d) = std::clamp(centre + 0.25 * (uniform.next() - 0.5), 0.0, 1.0);
    }
    fitness(cell) = 2.5 * uniform.next();
    for (int g = 0; g < kGenomeDim; ++g) {
      genomes(cell, g) = uniform.next();
    }
    cells[static_cast<std::size_t>(cell)] = cell;
  }
  return {descriptors, fitness, genomes, cells};
}

const ite::adapt::Repertoire& shared_map() {
  static const ite::adapt::Repertoire map = make_map();
  return map;
}

// a damaged robot: every tested entry performs at 40–100 % of its map fitness (deterministic
// per entry, so repeated runs make the same trials)
double observe_value(const ite::adapt::Repertoire& map, std::int64_t entry) {
  Uniform uniform(static_cast<std::uint64_t>(entry) + 1);
  return map.prior(entry) * (0.4 + 0.6 * uniform.next());
}

// M-BOA without its stop criterion (stop_ratio 1 is still a stop test; the loops below ignore
// should_stop and run a fixed number of trials) and room for 21 trials
ite::adapt::MboaConfig bench_config() {
  return ite::adapt::MboaConfig{.max_trials = kMaxTrials + 1};
}

// an M-BOA session after `num_observations` trials
ite::adapt::Mboa session_after(int num_observations) {
  const ite::adapt::Repertoire& map = shared_map();
  ite::adapt::Mboa mboa(map, bench_config());
  for (int t = 0; t < num_observations; ++t) {
    const ite::adapt::Proposal proposal = mboa.propose();
    mboa.observe(observe_value(map, proposal.entry_index));
  }
  return mboa;
}

// BM_MboaTrial/n: one trial's computation at n observations: observe the n-th value (the
// incremental posterior update of all 15,625 entries) and propose the next entry (the UCB
// argmax over all entries); for n = 0 the first proposal only. The session is copied outside
// the timed region.
void BM_MboaTrial(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ite::adapt::Repertoire& map = shared_map();
  ite::adapt::Mboa before = session_after(std::max(0, n - 1));
  std::int64_t pending_entry = -1;
  if (n > 0) {
    pending_entry = before.propose().entry_index;
  }
  const double value = n > 0 ? observe_value(map, pending_entry) : 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    ite::adapt::Mboa mboa = before;
    state.ResumeTiming();
    if (n > 0) {
      mboa.observe(value);
    }
    const ite::adapt::Proposal proposal = mboa.propose();
    benchmark::DoNotOptimize(proposal.entry_index);
  }
  state.counters["observations"] = n;
  state.counters["entries"] = kNumEntries;
}

// BM_MboaPropose/n: propose() alone (argmax over the maintained posterior + the proposal copy)
void BM_MboaPropose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ite::adapt::Mboa before = session_after(n);
  for (auto _ : state) {
    state.PauseTiming();
    ite::adapt::Mboa mboa = before;
    state.ResumeTiming();
    const ite::adapt::Proposal proposal = mboa.propose();
    benchmark::DoNotOptimize(proposal.entry_index);
  }
  state.counters["observations"] = n;
}

// BM_PredictAllPropose/n: the non-incremental alternative for comparison: one batched
// GaussianProcess::predict_all over all entries with n samples, then the UCB argmax
void BM_PredictAllPropose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ite::adapt::Repertoire& map = shared_map();
  const ite::adapt::Mboa session = session_after(n);
  ite::gp::GaussianProcess gp(bench_config().gp_config(), kInputDim);
  for (const ite::adapt::Trial& trial : session.result().trace) {
    const std::int64_t entry = trial.proposal.entry_index;
    gp.add_sample(map.descriptors().row(entry).transpose(), trial.observed, map.prior(entry));
  }
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  for (auto _ : state) {
    gp.predict_all(map.descriptors(), map.priors(), mean, variance);
    const ite::adapt::UcbChoice choice = ite::adapt::ucb_argmax(mean, variance, 0.05);
    benchmark::DoNotOptimize(choice.index);
  }
  state.counters["observations"] = n;
}

// BM_MboaAdaptation: a whole 20-trial adaptation's computation: construct M-BOA on the map
// (copies descriptors and priors, reserves the posterior) and run 20 propose/observe trials
// (past the stop criterion; the robot's answer is a cheap function)
void BM_MboaAdaptation(benchmark::State& state) {
  const ite::adapt::Repertoire& map = shared_map();
  for (auto _ : state) {
    ite::adapt::Mboa mboa(map, bench_config());
    for (int t = 0; t < kMaxTrials; ++t) {
      const ite::adapt::Proposal proposal = mboa.propose();
      mboa.observe(observe_value(map, proposal.entry_index));
    }
    benchmark::DoNotOptimize(mboa.result().best_trial_index);
  }
  state.counters["trials"] = kMaxTrials;
}

// BM_MboaResume/n: restoring a session of n observations from its JSON state
void BM_MboaResume(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ite::adapt::Repertoire& map = shared_map();
  const std::string json = session_after(n).state().to_json();
  for (auto _ : state) {
    const ite::adapt::Mboa mboa =
        ite::adapt::Mboa::restore(map, ite::adapt::MboaState::from_json(json));
    benchmark::DoNotOptimize(mboa.num_trials());
  }
  state.counters["observations"] = n;
}

}  // namespace

BENCHMARK(BM_MboaTrial)->Arg(0)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MboaPropose)->Arg(0)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PredictAllPropose)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MboaAdaptation)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MboaResume)->Arg(20)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
