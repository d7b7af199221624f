#pragma once

#include <memory>

#include "ite/sim/mujoco/mujoco_plant.hpp"

struct mjData_;

namespace ite::sim::mujoco {

/// The baseline of the overhead benchmark (bench/mujoco_bench.cpp): `mj_step` on a compiled
/// model with zero controls and nothing else — no servo, no contact scan, no checks.
class BareStepLoop {
 public:
  /// @throws ite::SimError if MuJoCo cannot allocate its data
  explicit BareStepLoop(std::shared_ptr<const CompiledModel> model);
  BareStepLoop(const BareStepLoop&) = delete;
  BareStepLoop& operator=(const BareStepLoop&) = delete;
  BareStepLoop(BareStepLoop&&) = delete;
  BareStepLoop& operator=(BareStepLoop&&) = delete;
  ~BareStepLoop();

  /// Back to the model's construction pose.
  void reset();
  /// `num_steps` calls of mj_step.
  void step(int num_steps);
  /// the base's height, so that the work cannot be optimised away
  [[nodiscard]] double base_height() const;

 private:
  std::shared_ptr<const CompiledModel> model_;
  mjData_* data_{nullptr};
};

}  // namespace ite::sim::mujoco
