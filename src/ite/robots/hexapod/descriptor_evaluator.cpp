#include "ite/robots/hexapod/descriptor_evaluator.hpp"

#include <utility>
#include <vector>

#include "ite/robots/hexapod/descriptor.hpp"

namespace ite::robots::hexapod {

DescriptorEvaluator::DescriptorEvaluator(const sim::RobotModel& model,
                                         const sim::WorldConfig& world, const EvalConfig& config,
                                         const PlantFactory& factory, std::string descriptor)
    : evaluator_(model, world, config, factory),
      config_(config),
      descriptor_(std::move(descriptor)),
      descriptor_dim_(descriptor_spec(descriptor_).dims),
      telemetry_needed_(needs_telemetry(descriptor_)) {}

qd::Evaluation DescriptorEvaluator::evaluate(std::span<const double> genome) {
  if (!telemetry_needed_) {
    return evaluator_.evaluate(genome);
  }
  const TrialResult r = evaluator_.run(genome, &telemetry_);
  qd::Evaluation e;
  e.fitness = r.fitness_m;
  e.valid = r.alive();
  e.reason = r.reason;
  e.descriptor = r.alive() ? compute_descriptor(descriptor_, telemetry_, r, config_)
                           : std::vector<double>(static_cast<std::size_t>(descriptor_dim_), 0.0);
  return e;
}

}  // namespace ite::robots::hexapod
