#pragma once

#include <span>
#include <string>

#include "ite/qd/evaluator.hpp"
#include "ite/robots/hexapod/evaluator.hpp"

namespace ite::robots::hexapod {

/// A hexapod trial scored with a named behaviour descriptor (descriptor.hpp): what `ite map`
/// evaluates. For "duty" (and random subsets of duty components) it is exactly
/// `HexapodEvaluator::evaluate`; otherwise the trial records its telemetry and the descriptor is
/// computed from it (zeros when the trial is not valid). One per thread.
class DescriptorEvaluator final : public qd::Evaluator {
 public:
  /// @param model, world, config, factory as `HexapodEvaluator`'s (`model` must outlive this)
  /// @param descriptor a descriptor name (`descriptor_names()`, or "random:SEED")
  /// @throws ite::ConfigError on an unknown descriptor or invalid configs; ite::SimError if the
  ///         robot cannot settle
  DescriptorEvaluator(const sim::RobotModel& model, const sim::WorldConfig& world,
                      const EvalConfig& config, const PlantFactory& factory,
                      std::string descriptor);

  /// fitness = the trial's displacement (m), descriptor = the named descriptor, valid = alive
  [[nodiscard]] qd::Evaluation evaluate(std::span<const double> genome) override;

  [[nodiscard]] int genome_dim() const override { return kNumParams; }

  [[nodiscard]] int descriptor_dim() const override { return descriptor_dim_; }

 private:
  HexapodEvaluator evaluator_;
  EvalConfig config_;
  std::string descriptor_;
  int descriptor_dim_{0};
  bool telemetry_needed_{false};
  Telemetry telemetry_;
};

}  // namespace ite::robots::hexapod
