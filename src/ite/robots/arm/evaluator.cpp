#include "ite/robots/arm/evaluator.hpp"

#include <utility>

#include <fmt/format.h>

#include "ite/core/error.hpp"

namespace ite::robots::arm {

qd::GridConfig grid_config(int cells_per_dim) {
  if (cells_per_dim < 1) {
    throw ConfigError(fmt::format("arm map: cells_per_dim = {}, expected >= 1", cells_per_dim));
  }
  return qd::GridConfig{.cells_per_dim = {cells_per_dim, cells_per_dim},
                        .lower = {-kTotalLengthM, -kTotalLengthM},
                        .upper = {kTotalLengthM, kTotalLengthM},
                        .binning = qd::BinningMode::kUniform};
}

ArmEvaluator::ArmEvaluator(Damage damage) : damage_(std::move(damage)) {
  damage_.validate();
}

qd::Evaluation ArmEvaluator::evaluate(std::span<const double> genome) {
  const JointAngles actual = damage_.apply(angles_of_genome(genome));
  const Point p = end_effector(actual);
  return qd::Evaluation{.fitness = -angle_variance(actual),
                        .descriptor = {p.x_m, p.y_m},
                        .valid = true,
                        .reason = {}};
}

}  // namespace ite::robots::arm
