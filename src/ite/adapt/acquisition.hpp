#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace ite::adapt {

/// The entry the upper-confidence-bound acquisition picks and its value.
struct UcbChoice {
  std::int64_t index{0};  ///< the chosen row
  double ucb{0.0};        ///< μ + κσ there
};

/// M-BOA's acquisition (Cully et al. 2015, Methods, "M-BOA"): the argmax over all candidates of
/// the upper confidence bound μ(x) + κ σ(x), σ = √max(σ², 0). Ties go to the lowest index, so
/// the choice is deterministic (with no data and the map fitness as prior mean, σ is the same
/// everywhere and the first choice is the best map entry).
/// @param mean size m ≥ 1, μ at every candidate
/// @param variance size m, σ² at every candidate (slightly negative rounding is read as 0)
/// @param kappa κ ≥ 0, the exploration weight (0.05 in the paper)
/// @returns the chosen index and its UCB
/// @throws std::invalid_argument if the sizes differ or are 0
[[nodiscard]] UcbChoice ucb_argmax(const Eigen::Ref<const Eigen::VectorXd>& mean,
                                   const Eigen::Ref<const Eigen::VectorXd>& variance,
                                   double kappa);

}  // namespace ite::adapt
