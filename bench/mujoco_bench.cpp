// Hexapod evaluation speed, MuJoCo against ODE on the same controllers, in one run.
//   build/release/bench/mujoco_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
// BM_Evaluation/{ode,mujoco}: whole trials of 32 fixed random grid controllers (one evaluator
// per benchmark thread; ->Threads(2) gives the 2-thread scaling).
// BM_MujocoBareStepLoop: as many bare mj_step calls as an average MuJoCo trial takes, on the same
// compiled model, with zero controls: the ratio to BM_Evaluation/mujoco is ite's overhead over
// MuJoCo (servo, contact scan, checks, controller, settling logic).
#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/cpu_spin_control.hpp"
#include "bench/hexapod_inputs.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/mujoco/bare_loop.hpp"
#include "ite/sim/mujoco/mujoco_plant.hpp"
#include "ite/sim/physics.hpp"

namespace hx = ite::robots::hexapod;
using ite::sim::Physics;

namespace {

const ite::sim::PlantFactory& factory(Physics physics) {
  // one factory per engine: the MuJoCo one shares its compiled model between the threads
  static const ite::sim::PlantFactory ode = ite::sim::plant_factory(Physics::kOde);
  static const ite::sim::PlantFactory mujoco = ite::sim::plant_factory(Physics::kMujoco);
  return physics == Physics::kOde ? ode : mujoco;
}

/// one evaluator per engine and benchmark thread, built outside the timed region
hx::HexapodEvaluator& evaluator_for(Physics physics, int thread_index) {
  static std::mutex mutex;
  static std::array<std::array<std::unique_ptr<hx::HexapodEvaluator>, 8>, 2> evaluators;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& e =
      evaluators.at(physics == Physics::kOde ? 0 : 1).at(static_cast<std::size_t>(thread_index));
  if (!e) {
    e = std::make_unique<hx::HexapodEvaluator>(
        ite::bench::intact_hexapod(), ite::sim::WorldConfig{},
        hx::EvalConfig{}.for_physics(physics), factory(physics));
  }
  return *e;
}

void run_evaluations(benchmark::State& state, Physics physics) {
  hx::HexapodEvaluator& e = evaluator_for(physics, state.thread_index());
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

void BM_EvaluationOde(benchmark::State& state) {
  run_evaluations(state, Physics::kOde);
}

BENCHMARK(BM_EvaluationOde)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EvaluationMujoco(benchmark::State& state) {
  run_evaluations(state, Physics::kMujoco);
}

BENCHMARK(BM_EvaluationMujoco)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EvaluationMujoco)->Unit(benchmark::kMillisecond)->UseRealTime()->Threads(2);

void BM_MujocoBareStepLoop(benchmark::State& state) {
  // the MuJoCo steps of an average trial of the same controllers: plant steps x substeps
  static const auto controllers = ite::bench::grid_controllers();
  hx::HexapodEvaluator& e = evaluator_for(Physics::kMujoco, 0);
  long plant_steps = 0;
  for (const auto& c : controllers) {
    plant_steps += e.run(c).num_steps;
  }
  const ite::sim::mujoco::MujocoConfig config;
  const int substeps = static_cast<int>(std::lround(hx::EvalConfig{}.dt_s / config.timestep_s));
  const int steps =
      static_cast<int>(plant_steps / static_cast<long>(controllers.size())) * substeps;
  ite::sim::mujoco::BareStepLoop loop(ite::sim::mujoco::CompiledModel::from_xml(
      ite::sim::mujoco::to_mjcf(ite::bench::intact_hexapod(), ite::sim::WorldConfig{}, config)));
  for (auto _ : state) {
    loop.reset();
    loop.step(steps);
    benchmark::DoNotOptimize(loop.base_height());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["mj_steps"] = steps;
}

BENCHMARK(BM_MujocoBareStepLoop)->Unit(benchmark::kMillisecond)->UseRealTime();

// BM_CpuSpinControl: bench/cpu_spin_control.hpp

}  // namespace

BENCHMARK_MAIN();
