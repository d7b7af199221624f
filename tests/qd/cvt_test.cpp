#include "ite/qd/cvt.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/qd/kd_tree.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

// relative slack for "non-increasing" energies (round-off in sums of squares)
constexpr double kEnergyRelativeSlack = 1e-12;
// a centroid equals the mean of its samples up to round-off
constexpr double kMeanTolerance = 1e-12;

std::vector<double> uniform_points(
    std::size_t num_points, std::size_t dims, double lower, double upper, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> points(num_points * dims);
  for (double& x : points) {
    x = rng.uniform(lower, upper);
  }
  return points;
}

// the reference: scan every point, keep the first of equal distances
std::size_t brute_force_nearest(const std::vector<double>& points,
                                std::size_t dims,
                                std::span<const double> query) {
  std::size_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size() / dims; ++i) {
    double sum = 0.0;
    for (std::size_t k = 0; k < dims; ++k) {
      const double diff = query[k] - points[i * dims + k];
      sum += diff * diff;
    }
    if (sum < best_distance) {
      best_distance = sum;
      best = i;
    }
  }
  return best;
}

TEST(KdTreeTest, NearestMatchesBruteForceOnRandomPoints) {
  for (const std::size_t dims : {1U, 2U, 3U, 6U, 10U}) {
    const std::vector<double> points = uniform_points(1500, dims, 0.0, 1.0, 100 + dims);
    const KdTree tree(points, dims);
    ASSERT_EQ(tree.size(), 1500U);
    // queries inside and around the box
    const std::vector<double> queries = uniform_points(3000, dims, -0.2, 1.2, 200 + dims);
    for (std::size_t q = 0; q < 3000; ++q) {
      const std::span<const double> query(queries.data() + q * dims, dims);
      ASSERT_EQ(tree.nearest(query), brute_force_nearest(points, dims, query))
          << "dims " << dims << ", query " << q;
    }
  }
}

TEST(KdTreeTest, AHintNeverChangesTheAnswer) {
  constexpr std::size_t kDims = 4;
  const std::vector<double> points = uniform_points(800, kDims, 0.0, 1.0, 7);
  const KdTree tree(points, kDims);
  const std::vector<double> queries = uniform_points(2000, kDims, -0.1, 1.1, 8);
  Rng rng(9);
  for (std::size_t q = 0; q < 2000; ++q) {
    const std::span<const double> query(queries.data() + q * kDims, kDims);
    const auto hint = static_cast<std::size_t>(rng.uniform_int(800));
    ASSERT_EQ(tree.nearest(query, hint), brute_force_nearest(points, kDims, query));
  }
  EXPECT_THAT([&] { (void)tree.nearest(std::span<const double>(queries.data(), kDims), 800); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("hint 800 out of range")));
}

TEST(KdTreeTest, TiesGoToTheLowestIndexLikeABruteForceScan) {
  // a 2-D integer lattice, each point present three times, queried on and between lattice points
  std::vector<double> points;
  for (int copy = 0; copy < 3; ++copy) {
    for (int x = 0; x < 7; ++x) {
      for (int y = 0; y < 7; ++y) {
        points.push_back(x);
        points.push_back(y);
      }
    }
  }
  const KdTree tree(points, 2);
  for (int i = -2; i <= 16; ++i) {
    for (int j = -2; j <= 16; ++j) {
      const std::vector<double> query{0.5 * i, 0.5 * j};
      const std::size_t expected = brute_force_nearest(points, 2, query);
      ASSERT_EQ(tree.nearest(query), expected) << "query (" << query[0] << ", " << query[1] << ")";
      // a hint at a duplicate with a higher index must not win the tie
      ASSERT_EQ(tree.nearest(query, expected + 49 <= 146 ? expected + 49 : expected), expected);
    }
  }
}

TEST(KdTreeTest, RejectsBadInput) {
  const std::vector<double> three{1.0, 2.0, 3.0};
  EXPECT_THAT([&] { const KdTree tree(three, 2); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("not a multiple of 2")));
  const std::vector<double> nan{1.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THAT([&] { const KdTree tree(nan, 2); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("not finite")));
  const KdTree empty;
  const std::vector<double> query{0.0};
  EXPECT_THAT([&] { (void)empty.nearest(query); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("empty")));
}

CvtConfig small_config() {
  return CvtConfig{.num_centroids = 64,
                   .lower = {0.0, -1.0, 2.0},
                   .upper = {1.0, 1.0, 3.0},
                   .num_samples = 4000,
                   .num_iterations = 30,
                   .seed = 5};
}

TEST(CvtTest, IndexOfIsTheNearestCentroidOfTheClippedDescriptor) {
  const Cvt cvt = Cvt::build(small_config());
  ASSERT_EQ(cvt.num_cells(), 64);
  ASSERT_EQ(cvt.num_dims(), 3U);
  const std::vector<double> queries = uniform_points(2000, 3, -2.0, 4.0, 9);
  for (std::size_t q = 0; q < 2000; ++q) {
    std::vector<double> query(queries.begin() + static_cast<std::ptrdiff_t>(q * 3),
                              queries.begin() + static_cast<std::ptrdiff_t>(q * 3 + 3));
    std::vector<double> clipped(3);
    for (std::size_t k = 0; k < 3; ++k) {
      clipped[k] = std::clamp(query[k], cvt.lower()[k], cvt.upper()[k]);
    }
    ASSERT_EQ(cvt.index_of(query),
              static_cast<std::int64_t>(brute_force_nearest(cvt.centroids(), 3, clipped)));
  }
}

TEST(CvtTest, NonFiniteDescriptorsHaveNoCellAndWrongSizesThrow) {
  const Cvt cvt = Cvt::build(small_config());
  const std::vector<double> nan{0.5, std::numeric_limits<double>::quiet_NaN(), 2.5};
  const std::vector<double> inf{std::numeric_limits<double>::infinity(), 0.0, 2.5};
  EXPECT_FALSE(cvt.index_of(nan).has_value());
  EXPECT_FALSE(cvt.index_of(inf).has_value());
  const std::vector<double> short_descriptor{0.5, 0.0};
  EXPECT_THAT([&] { (void)cvt.index_of(short_descriptor); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("2 entries, expected 3")));
}

TEST(CvtTest, CentroidsLieInTheBoxAndEveryCellIsItsOwnCentroidsCell) {
  const Cvt cvt = Cvt::build(small_config());
  for (std::int64_t c = 0; c < cvt.num_cells(); ++c) {
    const std::span<const double> centroid = cvt.centroid(c);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_GE(centroid[k], cvt.lower()[k]);
      EXPECT_LE(centroid[k], cvt.upper()[k]);
    }
    EXPECT_EQ(cvt.index_of(centroid), c);
    EXPECT_DOUBLE_EQ(cvt.squared_distance_to_centre(c, cvt.cell_centre(c)), 0.0);
  }
}

TEST(CvtTest, BuildIsDeterministicBySeedAndIndependentOfThreads) {
  const Cvt a = Cvt::build(small_config(), 1);
  const Cvt b = Cvt::build(small_config(), 1);
  const Cvt threaded = Cvt::build(small_config(), 3);
  CvtConfig other_seed = small_config();
  other_seed.seed = 6;
  const Cvt c = Cvt::build(other_seed);
  EXPECT_EQ(a.centroids(), b.centroids());
  EXPECT_EQ(a.centroids(), threaded.centroids());
  EXPECT_NE(a.centroids(), c.centroids());
}

TEST(CvtTest, SavedCentroidsRebuildTheSameTessellation) {
  const Cvt built = Cvt::build(small_config());
  const Cvt loaded(built.centroids(), built.lower(), built.upper());
  EXPECT_EQ(loaded.centroids(), built.centroids());
  const std::vector<double> queries = uniform_points(500, 3, -1.0, 3.5, 10);
  for (std::size_t q = 0; q < 500; ++q) {
    const std::span<const double> query(queries.data() + q * 3, 3);
    ASSERT_EQ(loaded.index_of(query), built.index_of(query));
  }
  EXPECT_THAT(
      [] {
        const Cvt bad({0.0, 1.0, 2.0}, {0.0, 0.0}, {1.0, 1.0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("multiple of 2 dimensions")));
  EXPECT_THAT(
      [] {
        const Cvt bad({0.0, 1.0}, {0.0, 1.0}, {1.0, 1.0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("expected finite bounds with lower < upper")));
}

TEST(LloydTest, EnergyNeverIncreases) {
  const std::vector<double> samples = uniform_points(3000, 2, 0.0, 1.0, 21);
  std::vector<double> initial(samples.begin(), samples.begin() + 2 * 50);
  const LloydResult result = lloyd(samples, 2, initial, 40);
  ASSERT_GE(result.energy.size(), 10U);
  for (std::size_t i = 1; i < result.energy.size(); ++i) {
    EXPECT_LE(result.energy[i], result.energy[i - 1] * (1.0 + kEnergyRelativeSlack))
        << "iteration " << i;
  }
  // Lloyd must actually improve on random initial centroids
  EXPECT_LT(result.energy.back(), 0.8 * result.energy.front());
}

TEST(LloydTest, AtConvergenceEveryCentroidIsTheMeanOfItsSamples) {
  constexpr std::size_t kDims = 2;
  constexpr std::size_t kCentroids = 20;
  const std::vector<double> samples = uniform_points(1500, kDims, 0.0, 1.0, 33);
  std::vector<double> initial(samples.begin(), samples.begin() + kDims * kCentroids);
  const LloydResult result = lloyd(samples, kDims, initial, 1000);
  ASSERT_TRUE(result.converged) << "after " << result.num_updates << " updates";
  std::vector<double> sums(kDims * kCentroids, 0.0);
  std::vector<int> counts(kCentroids, 0);
  for (std::size_t j = 0; j < samples.size() / kDims; ++j) {
    const std::span<const double> x(samples.data() + j * kDims, kDims);
    const std::size_t c = brute_force_nearest(result.centroids, kDims, x);
    ++counts[c];
    for (std::size_t k = 0; k < kDims; ++k) {
      sums[c * kDims + k] += x[k];
    }
  }
  for (std::size_t c = 0; c < kCentroids; ++c) {
    ASSERT_GT(counts[c], 0) << "centroid " << c;
    for (std::size_t k = 0; k < kDims; ++k) {
      EXPECT_NEAR(result.centroids[c * kDims + k], sums[c * kDims + k] / counts[c], kMeanTolerance)
          << "centroid " << c << ", dimension " << k;
    }
  }
}

TEST(LloydTest, ZeroIterationsKeepsTheInitialCentroids) {
  const std::vector<double> samples = uniform_points(100, 2, 0.0, 1.0, 1);
  const std::vector<double> initial(samples.begin(), samples.begin() + 10);
  const LloydResult result = lloyd(samples, 2, initial, 0);
  EXPECT_EQ(result.centroids, initial);
  EXPECT_EQ(result.num_updates, 0);
  EXPECT_EQ(result.energy.size(), 1U);
}

TEST(CvtConfigTest, InvalidConfigurationsNameTheFieldValueAndExpectation) {
  const auto message = [](const CvtConfig& config) {
    try {
      config.validate();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no ConfigError");
  };
  CvtConfig c = small_config();
  EXPECT_EQ(message(c), "no ConfigError");
  c.num_centroids = 0;
  EXPECT_THAT(message(c), HasSubstr("cvt.num_centroids = 0, expected >= 1"));
  c = small_config();
  c.num_samples = 10;
  EXPECT_THAT(message(c), HasSubstr("cvt.num_samples = 10, expected >= cvt.num_centroids = 64"));
  c = small_config();
  c.num_iterations = -1;
  EXPECT_THAT(message(c), HasSubstr("cvt.num_iterations = -1"));
  c = small_config();
  c.upper = {1.0};
  EXPECT_THAT(message(c), HasSubstr("lower has 3 entries and upper 1"));
  c = small_config();
  c.upper[2] = 2.0;
  EXPECT_THAT(message(c), HasSubstr("cvt.lower[2] = 2, cvt.upper[2] = 2"));
  EXPECT_THROW((void)Cvt::build(c), ConfigError);
}

}  // namespace
}  // namespace ite::qd
