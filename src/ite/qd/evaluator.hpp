#pragma once

#include <span>
#include <string>
#include <vector>

namespace ite::qd {

/// The outcome of evaluating one genome (Cully et al. 2015, Methods: "evaluation").
struct Evaluation {
  double fitness{0.0};             ///< performance; meaningful only when `valid`
  std::vector<double> descriptor;  ///< raw behaviour descriptor (not binned)
  bool valid{false};               ///< false: discard (the robot died or the simulation failed)
  std::string reason;              ///< why it is not valid; empty when valid
};

/// Evaluates genomes; one instance per thread (it owns mutable simulation state).
class Evaluator {
 public:
  Evaluator() = default;
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;
  Evaluator(Evaluator&&) = delete;
  Evaluator& operator=(Evaluator&&) = delete;
  virtual ~Evaluator() = default;

  /// @param genome parameters in [0, 1], size `genome_dim()`
  /// @returns the evaluation; never throws for a genome that passed validation
  [[nodiscard]] virtual Evaluation evaluate(std::span<const double> genome) = 0;

  [[nodiscard]] virtual int genome_dim() const = 0;
  [[nodiscard]] virtual int descriptor_dim() const = 0;
};

}  // namespace ite::qd
