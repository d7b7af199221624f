#pragma once

namespace ite::adapt {

/// M-BOA's stop criterion (Cully et al. 2015, Methods, "M-BOA"): the adaptation stops as soon as
/// a tested behaviour reaches `stop_ratio` (0.9) of the best predicted performance,
/// best_observed ≥ stop_ratio · max over all entries of μ. (The other stop, the trial budget, is
/// the adapter's.) Taken literally also when max μ < 0.
/// @param best_observed the best value observed so far
/// @param max_mean max over all entries of the posterior mean after the last observation
/// @param stop_ratio the ratio, in (0, 1]
/// @returns true when the adaptation should stop
[[nodiscard]] inline bool stop_criterion_met(double best_observed,
                                             double max_mean,
                                             double stop_ratio) {
  return best_observed >= stop_ratio * max_mean;
}

}  // namespace ite::adapt
