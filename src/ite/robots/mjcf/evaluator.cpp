#include "ite/robots/mjcf/evaluator.hpp"

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/robots/hexapod/controller.hpp"

namespace ite::robots::mjcf {

MjcfEvaluator::MjcfEvaluator(const MjcfModel& robot)
    : robot_(robot), runner_(robot), signals_(robot.config().signals.size()) {}

qd::Evaluation MjcfEvaluator::run(std::span<const double> genome,
                                  std::vector<double>* qpos_trace) {
  ITE_CHECK(static_cast<int>(genome.size()) == genome_dim(),
            fmt::format("MjcfEvaluator::run: {} values, expected {} (3 per signal group)",
                        genome.size(), genome_dim()));
  for (std::size_t g = 0; g < signals_.size(); ++g) {
    // the paper's signal (validates the values): the same 100-sample period as the hexapod's
    signals_[g] = hexapod::make_signal(genome[3 * g], genome[3 * g + 1], genome[3 * g + 2]);
  }
  return runner_.run(signals_, qpos_trace);
}

qd::Evaluation MjcfEvaluator::evaluate(std::span<const double> genome) {
  return run(genome);
}

}  // namespace ite::robots::mjcf
