#pragma once

// The control for the benchmarks' 2-thread scaling figures: pure arithmetic, nothing shared. If
// two of these do not run twice as fast as one, the machine (not ite) limits the scaling.
// Include it in one source file of a benchmark program: it registers the benchmark.
#include <benchmark/benchmark.h>

namespace ite::bench {

inline void BM_CpuSpinControl(benchmark::State& state) {
  for (auto _ : state) {
    double x = 0.0;
    for (int i = 0; i < 20000000; ++i) {
      x += static_cast<double>(i) * 1e-9;
      benchmark::DoNotOptimize(x);
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CpuSpinControl)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CpuSpinControl)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

}  // namespace ite::bench
