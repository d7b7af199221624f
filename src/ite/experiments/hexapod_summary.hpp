#pragma once

// The summaries of the hexapod experiments and the paper's claims set beside ours: per
// condition and method the quartiles of the trials and of the performance found, the adaptation
// time, the reference gait and how often it is beaten; pooled over conditions the performance
// after the plan's checkpoints (17 and 150 trials) with Wilcoxon rank-sum tests against the
// baseline method.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ite/experiments/hexapod_plan.hpp"
#include "ite/experiments/hexapod_results.hpp"

namespace ite::experiments {

/// summary.json's object and summary.csv's text.
struct HexapodSummary {
  /// experiment, scale, maps, replicates, budget, stop_criterion, adaptations, conditions[]
  /// (condition, label, slope_deg, methods{METHOD: n, trials, performance, speed_m_s,
  /// adaptation_time_s, reference, beats_reference, after_K}), and with checkpoints the pooled
  /// methods{METHOD: median_after_K, q25_after_K, q75_after_K, p_vs_BASELINE_after_K, n},
  /// reference_median and baseline; `claims` (see `claims`)
  nlohmann::ordered_json json;
  std::string csv;  ///< one row per condition and method
};

/// The best performance after `trials` trials of a result (its whole curve when shorter; 0
/// without trials).
[[nodiscard]] double performance_after(const CellResult& result, int trials);

/// Summarises `rows` (of `plan`, adapted on the maps `map_paths`) and adds the claims.
/// Quartiles are R's type 7 (`ite::quantile`); the adaptation time of a run is 5 s per trial
/// plus its compute time.
[[nodiscard]] HexapodSummary summarise(const Plan& plan, const std::vector<CellResult>& rows,
                                       const std::vector<std::string>& map_paths);

/// Each of the paper's claims for this experiment with ours beside it: an array of
/// {paper, ours, agrees}.
/// - damage, slopes: median trials <= 15 under every condition; the median performance beats
///   the reference gait's under every condition;
/// - knockouts: after each checkpoint IT&E's median beats each other method's with p < 0.05;
/// - descriptors: after the last checkpoint every descriptor's median beats the reference gait.
/// @param summary `summarise`'s json (without claims)
[[nodiscard]] nlohmann::ordered_json claims(const Plan& plan,
                                            const nlohmann::ordered_json& summary);

}  // namespace ite::experiments
