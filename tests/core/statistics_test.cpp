// quantile() and the Wilcoxon rank-sum test against closed forms and brute-force enumeration.
#include "ite/core/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

using ite::quantile;
using ite::rank_sum_test;

TEST(QuantileTest, LinearInterpolationBetweenOrderStatistics) {
  const std::vector<double> v{7.0, 1.0, 3.0, 5.0};  // sorted: 1 3 5 7
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 7.0);
  EXPECT_DOUBLE_EQ(ite::median(v), 4.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.25), 2.5);  // position 0.75: 1 + 0.75 (3 - 1)
  EXPECT_DOUBLE_EQ(quantile(v, 0.75), 5.5);
  EXPECT_DOUBLE_EQ(ite::median(std::vector<double>{2.0}), 2.0);
  EXPECT_THROW((void)quantile(std::vector<double>{}, 0.5), std::invalid_argument);
  EXPECT_THROW((void)quantile(v, 1.5), std::invalid_argument);
  EXPECT_THROW((void)quantile(std::vector<double>{1.0, std::nan("")}, 0.5),
               std::invalid_argument);
}

/// The exact two-sided p by enumerating every split of the pooled values (mid-ranks): the
/// fraction of splits with |U - mean| at least the observed one.
double brute_force_p(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const int n = static_cast<int>(pooled.size());
  const int n1 = static_cast<int>(x.size());
  auto u_of = [&](unsigned mask) {
    double u = 0.0;
    for (int i = 0; i < n; ++i) {
      if ((mask >> i & 1U) == 0U) {
        continue;
      }
      for (int j = 0; j < n; ++j) {
        if ((mask >> j & 1U) == 0U) {
          u += pooled[i] > pooled[j] ? 1.0 : (pooled[i] == pooled[j] ? 0.5 : 0.0);
        }
      }
    }
    return u;
  };
  const double mean = n1 * (n - n1) / 2.0;
  const double observed = std::abs(u_of((1U << n1) - 1U) - mean);
  int extreme = 0;
  int total = 0;
  for (unsigned mask = 0; mask < (1U << n); ++mask) {
    if (__builtin_popcount(mask) != n1) {
      continue;
    }
    ++total;
    extreme += std::abs(u_of(mask) - mean) >= observed - 1e-12 ? 1 : 0;
  }
  return static_cast<double>(extreme) / total;
}

TEST(RankSumTest, UCountsPairsWhereTheFirstSampleWins) {
  const ite::RankSumResult r = rank_sum_test(std::vector<double>{1.0, 5.0, 9.0},
                                             std::vector<double>{2.0, 3.0, 4.0, 10.0});
  // pairs x > y: 1 beats none, 5 beats 2,3,4, 9 beats 2,3,4
  EXPECT_DOUBLE_EQ(r.u, 6.0);
  EXPECT_TRUE(r.exact);
}

TEST(RankSumTest, FullySeparatedSamplesHaveTheClosedFormExactP) {
  std::vector<double> x;
  std::vector<double> y;
  for (int i = 1; i <= 10; ++i) {
    x.push_back(i);
    y.push_back(10 + i);
  }
  const ite::RankSumResult r = rank_sum_test(x, y);
  EXPECT_TRUE(r.exact);
  EXPECT_DOUBLE_EQ(r.u, 0.0);
  // only 2 of the C(20, 10) = 184756 splits are as extreme: p = 2 / 184756
  EXPECT_NEAR(r.p_value, 2.0 / 184756.0, 1e-15);
  EXPECT_NEAR(rank_sum_test(y, x).p_value, r.p_value, 1e-15);
}

TEST(RankSumTest, ExactPEqualsBruteForceEnumeration) {
  const std::vector<std::vector<double>> xs{{0.3, 1.2, 2.5}, {4.0, 0.1, 2.2, 3.3}, {1.5, 1.7}};
  const std::vector<std::vector<double>> ys{{0.7, 1.9, 3.1, 0.2}, {1.0, 2.9, 0.5, 3.8, 2.6},
                                            {0.4, 2.0, 2.1, 0.9, 3.0, 1.1}};
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const ite::RankSumResult r = rank_sum_test(xs[k], ys[k]);
    EXPECT_TRUE(r.exact);
    EXPECT_NEAR(r.p_value, brute_force_p(xs[k], ys[k]), 1e-12) << "case " << k;
  }
}

TEST(RankSumTest, WithTiesTheNormalApproximationIsCloseToThePermutationP) {
  const std::vector<double> x{1, 2, 2, 3, 4, 4, 5, 6};
  const std::vector<double> y{3, 4, 5, 5, 6, 7, 7, 8};
  const ite::RankSumResult r = rank_sum_test(x, y);
  EXPECT_FALSE(r.exact);
  // by hand: x = 3 ties one y (0.5); each 4 beats 3 and ties 4 (1.5, twice); 5 beats 3, 4 and
  // ties both 5s (3); 6 beats 3, 4, 5, 5 and ties 6 (4.5): U = 0.5 + 3 + 3 + 4.5
  EXPECT_DOUBLE_EQ(r.u, 11.0);
  EXPECT_NEAR(r.p_value, brute_force_p(x, y), 0.01);
  EXPECT_LT(r.z, 0.0);
}

TEST(RankSumTest, LargeSamplesUseTheNormalApproximation) {
  std::vector<double> x;
  std::vector<double> y;
  for (int i = 0; i < 60; ++i) {
    x.push_back(2 * i);      // 0, 2, 4, ...
    y.push_back(2 * i + 1);  // 1, 3, 5, ...: y wins slightly more pairs
  }
  const ite::RankSumResult r = rank_sum_test(x, y);
  EXPECT_FALSE(r.exact);
  // U = sum over x_i = 2i of the y below it (i of them) = 0 + 1 + ... + 59 = 1770
  EXPECT_DOUBLE_EQ(r.u, 1770.0);
  const double mean = 60.0 * 60.0 / 2.0;
  const double sd = std::sqrt(60.0 * 60.0 * 121.0 / 12.0);
  EXPECT_NEAR(r.z, (1770.0 - mean + 0.5) / sd, 1e-12);
  EXPECT_NEAR(r.p_value, std::erfc(std::abs(r.z) / std::sqrt(2.0)), 1e-12);
  EXPECT_GT(r.p_value, 0.8);  // no real difference
}

TEST(RankSumTest, BadSamplesAreRefused) {
  EXPECT_THROW((void)rank_sum_test(std::vector<double>{}, std::vector<double>{1.0}),
               std::invalid_argument);
  EXPECT_THROW((void)rank_sum_test(std::vector<double>{1.0}, std::vector<double>{std::nan("")}),
               std::invalid_argument);
  const ite::RankSumResult same = rank_sum_test(std::vector<double>{1, 1}, std::vector<double>{1});
  EXPECT_DOUBLE_EQ(same.p_value, 1.0);
}

}  // namespace
