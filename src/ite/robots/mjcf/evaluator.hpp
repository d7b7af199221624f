#pragma once

#include <span>
#include <vector>

#include "ite/qd/evaluator.hpp"
#include "ite/robots/mjcf/model.hpp"

namespace ite::robots::mjcf {

/// Evaluates the paper's periodic controller on a user's MJCF robot: genome = (alpha, phi, tau)
/// per signal group, each a smoothed square wave (hexapod::make_signal); fitness = base
/// displacement along the forward axis; descriptor = duty factor per foot. One per thread.
class MjcfEvaluator final : public qd::Evaluator {
 public:
  /// @param robot kept by reference: it must outlive the evaluator
  /// @throws ite::SimError if the robot cannot settle
  explicit MjcfEvaluator(const MjcfModel& robot);

  /// @throws std::invalid_argument on a wrong count or a value outside [0, 1]
  /// @param qpos_trace as MjcfTrialRunner::run's
  /// @returns as MjcfTrialRunner::run: fitness and duty factors; invalid trials: fitness 0,
  ///          the descriptor is zeros
  [[nodiscard]] qd::Evaluation run(std::span<const double> genome,
                                   std::vector<double>* qpos_trace = nullptr);

  /// run(genome)
  [[nodiscard]] qd::Evaluation evaluate(std::span<const double> genome) override;

  [[nodiscard]] int genome_dim() const override { return robot_.config().genome_dim(); }

  [[nodiscard]] int descriptor_dim() const override { return robot_.config().num_feet(); }

 private:
  const MjcfModel& robot_;
  MjcfTrialRunner runner_;
  std::vector<MjcfTrialRunner::Signal> signals_;
};

}  // namespace ite::robots::mjcf
