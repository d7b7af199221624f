#include "ite/sim/mujoco/bare_loop.hpp"

#include <mujoco/mujoco.h>

#include "ite/core/error.hpp"

namespace ite::sim::mujoco {

BareStepLoop::BareStepLoop(std::shared_ptr<const CompiledModel> model)
    : model_(std::move(model)), data_(mj_makeData(model_->get())) {
  if (data_ == nullptr) {
    throw SimError("MuJoCo could not allocate its data");
  }
}

BareStepLoop::~BareStepLoop() {
  mj_deleteData(data_);
}

void BareStepLoop::reset() {
  mj_resetData(model_->get(), data_);
}

void BareStepLoop::step(int num_steps) {
  for (int k = 0; k < num_steps; ++k) {
    mj_step(model_->get(), data_);
  }
}

double BareStepLoop::base_height() const {
  return data_->qpos[2];
}

}  // namespace ite::sim::mujoco
