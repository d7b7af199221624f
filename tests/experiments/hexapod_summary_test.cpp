// The hexapod experiments' summaries against brute-force computations on hand-made results:
// quartiles by their definition (R's type 7), the rank-sum p-value by enumerating every
// assignment of the pooled ranks, and the claims' verdicts.
#include "ite/experiments/hexapod_summary.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace ite::experiments {
namespace {

using Json = nlohmann::ordered_json;
using ::testing::HasSubstr;

// R's type 7 by its definition: h = (n - 1) q, x[floor h] + (h - floor h)(x[floor h + 1] - ...)
double brute_quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - std::floor(h)) * (v[hi] - v[lo]);
}

// the exact two-sided Wilcoxon rank-sum p-value (no ties): the share of the C(n, n1) ways of
// giving n1 of the pooled ranks to the first sample whose rank sum is as far from its mean
double brute_rank_sum_p(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  std::vector<double> sorted = pooled;
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&](double v) {
    return static_cast<double>(std::lower_bound(sorted.begin(), sorted.end(), v) - sorted.begin()
                               + 1);
  };
  double observed = 0.0;
  for (double v : x) {
    observed += rank(v);
  }
  const int n = static_cast<int>(pooled.size());
  const int n1 = static_cast<int>(x.size());
  const double mean = n1 * (n + 1) / 2.0;
  long total = 0;
  long extreme = 0;
  // every subset of n1 ranks out of 1..n
  std::function<void(int, int, double)> walk = [&](int next, int left, double sum) {
    if (left == 0) {
      ++total;
      extreme += std::abs(sum - mean) >= std::abs(observed - mean) - 1e-9 ? 1 : 0;
      return;
    }
    for (int r = next; r <= n - left + 1; ++r) {
      walk(r + 1, left - 1, sum + r);
    }
  };
  walk(1, n1, 0.0);
  return static_cast<double>(extreme) / static_cast<double>(total);
}

CellResult row(const std::string& condition, const std::string& method, int replicate,
               std::vector<double> curve, double reference, double compute_s = 0.5) {
  CellResult r;
  r.condition = condition;
  r.method = method;
  r.replicate = replicate;
  r.trials = static_cast<int>(curve.size());
  r.best_measured = curve.back();
  r.best_observed = curve.back();
  r.reference = reference;
  r.compute_s = compute_s;
  r.curve = std::move(curve);
  return r;
}

// knock-outs on two conditions, two methods, five replicates, budget 4, checkpoints 2 and 4
struct Knockouts {
  Plan plan;
  std::vector<CellResult> rows;

  Knockouts() : plan(make_plan("knockouts", "small")) {
    select_conditions(plan, {"leg1", "leg4"});
    select_methods(plan, {"ite", "random"});
    plan.replicates = 5;
    plan.budget = 4;
    plan.checkpoints = {2, 4};
    for (int r = 0; r < 5; ++r) {
      const double d = 0.01 * r;
      // IT&E well above random, with distinct values (no ties: the exact test applies)
      rows.push_back(row("leg1", "ite", r, {0.5 + d, 0.8 + d, 0.9 + d, 1.0 + d}, 0.3));
      rows.push_back(row("leg4", "ite", r, {0.45 + d, 0.75 + d, 0.85 + d, 0.95 + d}, 0.2));
      rows.push_back(row("leg1", "random", r, {0.1 + d, 0.2 + d, 0.205 + d, 0.31 + d}, 0.3));
      rows.push_back(row("leg4", "random", r, {0.052 + d, 0.152 + d, 0.253 + d, 0.354 + d},
                         0.2));
    }
  }

  [[nodiscard]] std::vector<double> after(const std::string& method, int k) const {
    std::vector<double> out;
    for (const CellResult& r : rows) {
      if (r.method == method) {
        out.push_back(r.curve[static_cast<std::size_t>(k - 1)]);
      }
    }
    return out;
  }
};

TEST(HexapodSummaryTest, PerConditionQuartilesAreTheBruteForceOnes) {
  const Knockouts k;
  const HexapodSummary s = summarise(k.plan, k.rows, {"map/a"});
  EXPECT_EQ(s.json["experiment"], "knockouts");
  EXPECT_EQ(s.json["adaptations"], 20);
  EXPECT_EQ(s.json["maps"], Json::array({"map/a"}));
  ASSERT_EQ(s.json["conditions"].size(), 2U);
  for (const Json& c : s.json["conditions"]) {
    for (const std::string m : {"ite", "random"}) {
      std::vector<double> perf;
      std::vector<double> time;
      int beats = 0;
      for (const CellResult& r : k.rows) {
        if (r.condition == c["condition"] && r.method == m) {
          perf.push_back(r.best_measured);
          time.push_back(5.0 * r.trials + r.compute_s);
          beats += r.best_measured > r.reference ? 1 : 0;
        }
      }
      const Json& jm = c["methods"][m];
      EXPECT_EQ(jm["n"], 5);
      EXPECT_DOUBLE_EQ(jm["performance"]["median"].get<double>(), brute_quantile(perf, 0.5));
      EXPECT_DOUBLE_EQ(jm["performance"]["q25"].get<double>(), brute_quantile(perf, 0.25));
      EXPECT_DOUBLE_EQ(jm["performance"]["q75"].get<double>(), brute_quantile(perf, 0.75));
      EXPECT_DOUBLE_EQ(jm["speed_m_s"].get<double>(), brute_quantile(perf, 0.5) / 5.0);
      EXPECT_DOUBLE_EQ(jm["adaptation_time_s"].get<double>(), brute_quantile(time, 0.5));
      EXPECT_EQ(jm["beats_reference"], beats);
      EXPECT_EQ(jm["trials"]["median"], 4.0);
    }
  }
  // summary.csv: a header and one row per condition and method
  EXPECT_EQ(std::count(s.csv.begin(), s.csv.end(), '\n'), 5);
  EXPECT_THAT(s.csv, HasSubstr("leg1,\"leg 1 removed\",0,ite,5,4,4,4,"));
}

TEST(HexapodSummaryTest, PooledMediansAndPValuesAreTheBruteForceOnes) {
  const Knockouts k;
  const HexapodSummary s = summarise(k.plan, k.rows, {"map/a"});
  const Json& methods = s.json["methods"];
  for (const int t : {2, 4}) {
    for (const std::string m : {"ite", "random"}) {
      const std::vector<double> v = k.after(m, t);
      EXPECT_DOUBLE_EQ(methods[m][fmt::format("median_after_{}", t)].get<double>(),
                       brute_quantile(v, 0.5));
      EXPECT_DOUBLE_EQ(methods[m][fmt::format("q25_after_{}", t)].get<double>(),
                       brute_quantile(v, 0.25));
    }
    EXPECT_FALSE(methods["ite"].contains(fmt::format("p_vs_ite_after_{}", t)));
    const double p = methods["random"][fmt::format("p_vs_ite_after_{}", t)].get<double>();
    EXPECT_NEAR(p, brute_rank_sum_p(k.after("ite", t), k.after("random", t)), 1e-12);
    EXPECT_LT(p, 0.05);
  }
  EXPECT_EQ(methods["random"]["n"], 10);
  EXPECT_EQ(s.json["baseline"], "ite");
  // the reference, pooled over the first method's runs
  EXPECT_DOUBLE_EQ(s.json["reference_median"].get<double>(), 0.25);
}

TEST(HexapodSummaryTest, PerformanceAfterATrialCountIsTheCurveThere) {
  const CellResult r = row("leg0", "ite", 0, {0.1, 0.3, 0.4}, 0.0);
  EXPECT_EQ(performance_after(r, 1), 0.1);
  EXPECT_EQ(performance_after(r, 2), 0.3);
  EXPECT_EQ(performance_after(r, 17), 0.4);  // a run that stopped early keeps its best
  EXPECT_EQ(performance_after(row("leg0", "ite", 0, {0.0}, 0.0), 1), 0.0);
}

TEST(HexapodSummaryTest, KnockoutClaimsAgreeWhenIteIsSignificantlyBetter) {
  Knockouts k;
  Json claims = summarise(k.plan, k.rows, {}).json["claims"];
  ASSERT_EQ(claims.size(), 2U);  // one baseline x two checkpoints
  for (const Json& c : claims) {
    EXPECT_TRUE(c["agrees"].get<bool>()) << c.dump();
    EXPECT_THAT(c["paper"].get<std::string>(), HasSubstr("IT&E performs better than random"));
  }
  // random as good as IT&E: the claims differ
  for (CellResult& r : k.rows) {
    if (r.method == "random") {
      for (double& v : r.curve) {
        v += 1.0;
      }
    }
  }
  claims = summarise(k.plan, k.rows, {}).json["claims"];
  for (const Json& c : claims) {
    EXPECT_FALSE(c["agrees"].get<bool>()) << c.dump();
  }
}

TEST(HexapodSummaryTest, DamageClaimsCountTheConditionsBeatingTheReference) {
  Plan plan = make_plan("damage", "small");
  select_conditions(plan, {"C1", "leg3"});
  std::vector<CellResult> rows;
  for (int r = 0; r < 3; ++r) {
    rows.push_back(row("C1", "ite", r, {1.0, 1.2}, 1.27));  // below the intact reference gait
    rows.push_back(row("leg3", "ite", r, {0.2, 0.5, 0.6}, 0.1));
  }
  const Json claims = summarise(plan, rows, {}).json["claims"];
  ASSERT_EQ(claims.size(), 2U);
  EXPECT_TRUE(claims[0]["agrees"].get<bool>());  // median trials <= 15 everywhere
  EXPECT_THAT(claims[0]["ours"].get<std::string>(), HasSubstr("under 2 of 2 conditions"));
  EXPECT_FALSE(claims[1]["agrees"].get<bool>());
  EXPECT_THAT(claims[1]["ours"].get<std::string>(),
              HasSubstr("under 1 of 2 conditions (not: C1: intact)"));
}

}  // namespace
}  // namespace ite::experiments
