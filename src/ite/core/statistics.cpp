#include "ite/core/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace ite {

namespace {

void check_sample(std::span<const double> v, const char* what) {
  if (v.empty()) {
    throw std::invalid_argument(std::string(what) + ": empty sample");
  }
  for (double x : v) {
    if (std::isnan(x)) {
      throw std::invalid_argument(std::string(what) + ": the sample holds a NaN");
    }
  }
}

/// Number of ways, for each u, that m values of one sample and n of the other give U = u
/// (no ties): f(m, n, u) = f(m - 1, n, u - n) + f(m, n - 1, u), as doubles (exact up to 2^53;
/// probabilities stay accurate beyond).
std::vector<double> u_counts(int m, int n) {
  // table[j][u] for the current i (m rows processed one at a time)
  std::vector<std::vector<double>> prev(static_cast<std::size_t>(n) + 1);
  for (int j = 0; j <= n; ++j) {
    prev[static_cast<std::size_t>(j)] = {1.0};  // i = 0: U = 0 only
  }
  for (int i = 1; i <= m; ++i) {
    std::vector<std::vector<double>> cur(static_cast<std::size_t>(n) + 1);
    cur[0] = {1.0};  // j = 0: U = 0 only
    for (int j = 1; j <= n; ++j) {
      std::vector<double> f(static_cast<std::size_t>(i * j) + 1, 0.0);
      // the largest value belongs to sample one (beats all j of the other) or to sample two
      const std::vector<double>& a = prev[static_cast<std::size_t>(j)];  // f(i - 1, j, u - j)
      for (std::size_t u = 0; u < a.size(); ++u) {
        f[u + static_cast<std::size_t>(j)] += a[u];
      }
      const std::vector<double>& b = cur[static_cast<std::size_t>(j) - 1];  // f(i, j - 1, u)
      for (std::size_t u = 0; u < b.size(); ++u) {
        f[u] += b[u];
      }
      cur[static_cast<std::size_t>(j)] = std::move(f);
    }
    prev = std::move(cur);
  }
  return prev[static_cast<std::size_t>(n)];
}

}  // namespace

double quantile(std::span<const double> values, double q) {
  check_sample(values, "quantile");
  if (!(q >= 0.0 && q <= 1.0)) {
    throw std::invalid_argument("quantile: q = " + std::to_string(q) + ", expected in [0, 1]");
  }
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double median(std::span<const double> values) { return quantile(values, 0.5); }

RankSumResult rank_sum_test(std::span<const double> x, std::span<const double> y) {
  check_sample(x, "rank_sum_test (first sample)");
  check_sample(y, "rank_sum_test (second sample)");
  const std::size_t n1 = x.size();
  const std::size_t n2 = y.size();
  const std::size_t n = n1 + n2;
  // mid-ranks of the pooled sample
  std::vector<std::pair<double, int>> pooled;
  pooled.reserve(n);
  for (double v : x) {
    pooled.emplace_back(v, 0);
  }
  for (double v : y) {
    pooled.emplace_back(v, 1);
  }
  std::sort(pooled.begin(), pooled.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  double rank_sum_x = 0.0;
  double tie_term = 0.0;  // sum of t^3 - t over groups of ties
  bool ties = false;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && pooled[j].first == pooled[i].first) {
      ++j;
    }
    const double t = static_cast<double>(j - i);
    const double mid_rank = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0;
    for (std::size_t k = i; k < j; ++k) {
      if (pooled[k].second == 0) {
        rank_sum_x += mid_rank;
      }
    }
    if (t > 1.0) {
      ties = true;
      tie_term += t * t * t - t;
    }
    i = j;
  }
  const double dn1 = static_cast<double>(n1);
  const double dn2 = static_cast<double>(n2);
  RankSumResult r;
  r.u = rank_sum_x - dn1 * (dn1 + 1.0) / 2.0;
  if (!ties && n1 <= 50 && n2 <= 50) {
    r.exact = true;
    const std::vector<double> counts = u_counts(static_cast<int>(n1), static_cast<int>(n2));
    const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
    const auto u = static_cast<std::size_t>(std::llround(r.u));
    double below = 0.0;  // P(U <= u)
    for (std::size_t k = 0; k <= u && k < counts.size(); ++k) {
      below += counts[k];
    }
    double above = 0.0;  // P(U >= u)
    for (std::size_t k = u; k < counts.size(); ++k) {
      above += counts[k];
    }
    r.p_value = std::min(1.0, 2.0 * std::min(below, above) / total);
    return r;
  }
  const double mean = dn1 * dn2 / 2.0;
  const double dn = static_cast<double>(n);
  const double variance = dn1 * dn2 / 12.0 * ((dn + 1.0) - tie_term / (dn * (dn - 1.0)));
  if (variance <= 0.0) {  // every value equal: no evidence either way
    r.p_value = 1.0;
    return r;
  }
  const double d = r.u - mean;
  const double correction = d > 0.0 ? 0.5 : (d < 0.0 ? -0.5 : 0.0);
  r.z = (d - correction) / std::sqrt(variance);
  r.p_value = std::min(1.0, std::erfc(std::abs(r.z) / std::sqrt(2.0)));
  return r;
}

}  // namespace ite
