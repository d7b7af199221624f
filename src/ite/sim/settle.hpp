#pragma once

#include "ite/sim/plant.hpp"

namespace ite::sim {

/// A rest criterion of the 2015 simulator: step until the base moves less than `threshold_m` per
/// step for more than `num_still_steps` consecutive steps, or `max_steps` steps have been taken.
struct SettleConfig {
  double dt_s{0.001};
  double threshold_m{1e-5};
  int num_still_steps{100};
  int max_steps{1000};
};

struct SettleResult {
  StepResult step;       ///< the failed step, if any
  int num_steps{0};      ///< steps taken
  bool at_rest{false};   ///< the criterion was met within max_steps
};

/// Steps the plant with its current targets until it rests (see `SettleConfig`). Nothing else
/// is checked (the 2015 final settle checks no contact).
[[nodiscard]] SettleResult settle(Plant& plant, const SettleConfig& config);

}  // namespace ite::sim
