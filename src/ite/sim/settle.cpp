#include "ite/sim/settle.hpp"

namespace ite::sim {

SettleResult settle(Plant& plant, const SettleConfig& config) {
  SettleResult result;
  int still = 0;
  for (int s = 0; s < config.max_steps; ++s) {
    const Eigen::Vector3d before = plant.base_position();
    result.step = plant.step(config.dt_s);
    ++result.num_steps;
    if (!result.step.ok) {
      return result;
    }
    const Eigen::Vector3d moved = plant.base_position() - before;
    still = (moved.norm() < config.threshold_m) ? still + 1 : 0;
    if (still > config.num_still_steps) {
      result.at_rest = true;
      return result;
    }
  }
  return result;
}

}  // namespace ite::sim
