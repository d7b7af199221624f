#pragma once

#include <span>

#include "ite/qd/evaluator.hpp"
#include "ite/qd/grid.hpp"
#include "ite/robots/arm/arm.hpp"

namespace ite::robots::arm {

/// The arm map's default resolution: 100 x 100 cells of 1.24 cm over the square.
inline constexpr int kDefaultCellsPerDim = 100;

/// The arm map's grid: the square [-0.62, 0.62]^2 m around the base (the disk of radius 0.62 m,
/// which bounds every reachable point, fits in it; docs/arm.md), `cells_per_dim` equal bins per
/// axis (kUniform). Descriptor = raw end-effector (x, y) in m.
/// @param cells_per_dim >= 1
/// @throws ite::ConfigError when cells_per_dim < 1
[[nodiscard]] qd::GridConfig grid_config(int cells_per_dim = kDefaultCellsPerDim);

/// The arm as a MAP-Elites evaluator (Cully et al. 2015, Extended Data Fig. 7): genome = the 8
/// commanded joint angles normalised to [0, 1] (`angles_of_genome`); the damage, if any, is
/// applied; descriptor = the end effector (x, y) in m; fitness = -(variance of the actual joint
/// angles) in rad^2. Always valid. Cheap and stateless apart from its damage: one per thread.
class ArmEvaluator final : public qd::Evaluator {
 public:
  /// @throws ite::ConfigError when the damage is invalid
  explicit ArmEvaluator(Damage damage = {});

  /// @throws std::invalid_argument on a wrong-size genome or a gene outside [0, 1]
  [[nodiscard]] qd::Evaluation evaluate(std::span<const double> genome) override;

  [[nodiscard]] int genome_dim() const override { return kNumJoints; }

  [[nodiscard]] int descriptor_dim() const override { return 2; }

  [[nodiscard]] const Damage& damage() const { return damage_; }

 private:
  Damage damage_;
};

}  // namespace ite::robots::arm
