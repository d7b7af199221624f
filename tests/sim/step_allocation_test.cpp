// The step loop allocates nothing once warmed up: the contact joint group and ODE's step arena
// keep their memory, and the plant preallocates everything it touches. This binary interposes
// malloc/calloc/realloc (glibc resolves ODE's calls to ours) to count them; it is not built
// under the sanitizers, which interpose malloc themselves.
#include <malloc.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <vector>

#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/mujoco/mujoco_plant.hpp"
#include "ite/sim/ode/ode_plant.hpp"
#include "ite/sim/settle.hpp"

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t n, std::size_t size);
extern "C" void* __libc_realloc(void* p, std::size_t size);

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

extern "C" void* calloc(std::size_t n, std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}

extern "C" void* realloc(void* p, std::size_t size) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}

namespace ite::sim::ode {
namespace {

namespace hx = robots::hexapod;

TEST(StepAllocationTest, NoAllocationInTheStepLoopAfterWarmUp) {
  const RobotModel model = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  auto plant = make_ode_plant(model, WorldConfig{});
  ASSERT_TRUE(settle(*plant, SettleConfig{}).step.ok);
  plant->capture_initial_state();
  const hx::HexapodController controller(hx::reference_gait());
  std::array<double, hx::kNumJoints> targets{};
  const auto trial = [&](int steps) {
    plant->reset();
    for (int k = 0; k < steps; ++k) {
      controller.targets(hx::HexapodController::sample_index(0.015f * static_cast<float>(k)),
                         targets);
      plant->set_targets(targets);
      ASSERT_TRUE(plant->step(0.015).ok);
    }
  };
  trial(334);  // warm-up: the arenas reach their size
  plant->reset();
  const long before = g_allocations.load();
  for (int k = 0; k < 334; ++k) {
    controller.targets(hx::HexapodController::sample_index(0.015f * static_cast<float>(k)),
                       targets);
    plant->set_targets(targets);
    ASSERT_TRUE(plant->step(0.015).ok);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations during 334 steps";
  EXPECT_GT(before, 0) << "the counter works";
}


}  // namespace
}  // namespace ite::sim::ode


#include "ite/robots/hexapod/evaluator.hpp"

namespace ite::sim::ode {
namespace {

// per failed trial ODE leaks the self-threaded implementation's few job records (LeakSanitizer:
// about 600 bytes; the allocator's in-use count grows by about 6 KB with its bookkeeping): its
// destructor asserts on their stale list. The 1.1 MB step arena the failed step held is
// reclaimed (StepMemory); without that, 100 failures would leak over 100 MB.
constexpr double kMaxLeakPerFailureBytes = 16384.0;

TEST(StepAllocationTest, FailedTrialsDoNotLeakTheStepArena) {
  hx::HexapodParams p;
  p.coxa.mass_kg = 1e-8;
  p.femur.mass_kg = 1e-8;
  p.tibia.mass_kg = 1e-8;
  const RobotModel model = hx::build_model(p, hx::Damage{});
  hx::EvalConfig config;
  config.initial_settle.max_steps = 0;
  hx::HexapodEvaluator evaluator(model, WorldConfig{}, config);
  ASSERT_EQ(evaluator.run(hx::reference_gait()).status, hx::TrialResult::Status::kInvalid);
  const auto in_use = [] { return static_cast<double>(mallinfo2().uordblks); };
  const double before = in_use();
  constexpr int kFailures = 100;
  for (int i = 0; i < kFailures; ++i) {
    ASSERT_EQ(evaluator.run(hx::reference_gait()).status, hx::TrialResult::Status::kInvalid);
  }
  const double leaked = in_use() - before;
  EXPECT_LT(leaked / kFailures, kMaxLeakPerFailureBytes) << leaked << " bytes in total";
}

#ifdef ITE_WITH_MUJOCO
TEST(StepAllocationTest, MujocoStepLoopAndResetAllocateNothing) {
  const RobotModel model = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  auto plant = mujoco::make_mujoco_plant(model, WorldConfig{}, mujoco::MujocoConfig{});
  ASSERT_TRUE(settle(*plant, SettleConfig{0.015, 1.5e-4, 7, 1000}).step.ok);
  plant->capture_initial_state();
  const hx::HexapodController controller(hx::reference_gait());
  std::array<double, hx::kNumJoints> targets{};
  const long before = g_allocations.load();
  for (int trial = 0; trial < 2; ++trial) {
    plant->reset();
    for (int k = 0; k < 334; ++k) {
      controller.targets(hx::HexapodController::sample_index(0.015f * static_cast<float>(k)),
                         targets);
      plant->set_targets(targets);
      ASSERT_TRUE(plant->step(0.015).ok);
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "allocations during 2 x 334 steps and resets";
}
#endif

}  // namespace
}  // namespace ite::sim::ode
