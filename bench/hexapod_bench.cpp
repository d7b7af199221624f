// Hexapod evaluation speed on the ODE backend (the 2015 simulator).
//   build/release/bench/hexapod_bench --benchmark_min_time=2
// BM_Evaluation: whole trials (reference gait, and a fixed set of random grid controllers);
// BM_PhysicsOnly: the same number of plant steps with constant targets and no controller,
// sensing or bookkeeping: the ratio of the two is our overhead on top of the physics.
// The ->Threads(2) variants give the 2-thread scaling (one evaluator per thread).
#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/cpu_spin_control.hpp"
#include "bench/hexapod_inputs.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/ode/ode_plant.hpp"

namespace hx = ite::robots::hexapod;

namespace {

/// one evaluator per benchmark thread, built outside the timed region
hx::HexapodEvaluator& evaluator_for(int thread_index) {
  static std::mutex mutex;
  static std::array<std::unique_ptr<hx::HexapodEvaluator>, 16> evaluators;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& e = evaluators.at(static_cast<std::size_t>(thread_index));
  if (!e) {
    e = std::make_unique<hx::HexapodEvaluator>(ite::bench::intact_hexapod(),
                                               ite::sim::WorldConfig{}, hx::EvalConfig{});
  }
  return *e;
}

void BM_EvaluationReference(benchmark::State& state) {
  hx::HexapodEvaluator& e = evaluator_for(state.thread_index());
  const auto params = hx::reference_gait();
  for (auto _ : state) {
    benchmark::DoNotOptimize(e.run(params));
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_EvaluationReference)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EvaluationRandom(benchmark::State& state) {
  hx::HexapodEvaluator& e = evaluator_for(state.thread_index());
  static const auto controllers = ite::bench::grid_controllers();
  std::size_t i = static_cast<std::size_t>(state.thread_index()) * 7;
  long steps = 0;
  for (auto _ : state) {
    const hx::TrialResult r = e.run(controllers[i++ % controllers.size()]);
    steps += r.num_steps;
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_eval"] =
      benchmark::Counter(static_cast<double>(steps) / static_cast<double>(state.iterations()),
                         benchmark::Counter::kAvgThreads);
}

BENCHMARK(BM_EvaluationRandom)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EvaluationRandom)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

void BM_EvaluationReferenceThreads(benchmark::State& state) {
  BM_EvaluationReference(state);
}

BENCHMARK(BM_EvaluationReferenceThreads)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

void BM_PhysicsOnlyReferenceSteps(benchmark::State& state) {
  // as many steps as a reference-gait trial takes, with its first targets held: the physics
  // (collision + dWorldStep) without controller, sensing, death checks or settling logic
  hx::HexapodEvaluator& e = evaluator_for(state.thread_index());
  const int steps = e.run(hx::reference_gait()).num_steps;
  auto plant = ite::sim::ode::make_ode_plant(ite::bench::intact_hexapod(), ite::sim::WorldConfig{});
  (void)ite::sim::settle(*plant, hx::EvalConfig{}.initial_settle);
  plant->capture_initial_state();
  std::array<double, hx::kNumJoints> targets{};
  const hx::HexapodController controller(hx::reference_gait());
  for (auto _ : state) {
    plant->reset();
    for (int k = 0; k < steps; ++k) {
      controller.targets(hx::HexapodController::sample_index(0.015f * static_cast<float>(k)),
                         targets);
      plant->set_targets(targets);
      benchmark::DoNotOptimize(plant->step(0.015));
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps"] = steps;
}

BENCHMARK(BM_PhysicsOnlyReferenceSteps)->Unit(benchmark::kMillisecond)->UseRealTime();

// BM_CpuSpinControl: bench/cpu_spin_control.hpp

}  // namespace

BENCHMARK_MAIN();
