#pragma once

#include <span>
#include <vector>

namespace ite {

/// The q-quantile of the values with linear interpolation between order statistics (R's type 7,
/// numpy's default): position q (n - 1) in the sorted values.
/// @throws std::invalid_argument if values is empty, q is not in [0, 1] or a value is NaN
[[nodiscard]] double quantile(std::span<const double> values, double q);

/// quantile(values, 0.5).
[[nodiscard]] double median(std::span<const double> values);

/// The Wilcoxon rank-sum (Mann-Whitney U) test of two independent samples.
struct RankSumResult {
  double u{0.0};        ///< U of the first sample: pairs (x, y) with x > y, ties counting 1/2
  double z{0.0};        ///< the normal approximation's statistic (0 when exact)
  double p_value{1.0};  ///< two-sided
  bool exact{false};    ///< exact null distribution (no ties, both samples ≤ 50), else normal
};

/// Two-sided Wilcoxon rank-sum test, as R's wilcox.test(x, y): the exact null distribution of U
/// when there are no ties and both samples have at most 50 values, otherwise the normal
/// approximation with the tie correction of the variance and a continuity correction of 1/2.
/// @throws std::invalid_argument if a sample is empty or holds a NaN
[[nodiscard]] RankSumResult rank_sum_test(std::span<const double> x, std::span<const double> y);

}  // namespace ite
