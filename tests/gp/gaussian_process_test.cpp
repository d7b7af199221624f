#include "ite/gp/gaussian_process.hpp"

#include <cmath>
#include <limits>
#include <ranges>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gp/random_points.hpp"
#include "ite/core/error.hpp"

namespace ite::gp {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// GP against an independent dense solve (condition number of K + 0.001 I up to ~1e4)
constexpr double kDenseTolerance = 1e-9;
// two computations of the same quantity in a different order (rounding only)
constexpr double kReorderTolerance = 1e-9;
// closed-form values with one or two observations
constexpr double kClosedFormTolerance = 1e-13;

constexpr int kInputDim = 6;

// the test's own Matérn 5/2, written from the formula (not the library's kernel)
double matern52(const Eigen::VectorXd& a,
                const Eigen::VectorXd& b,
                double length_scale,
                double signal_variance) {
  const double s = std::sqrt(5.0) * (a - b).norm() / length_scale;
  return signal_variance * (1.0 + s + s * s / 3.0) * std::exp(-s);
}

struct RandomData {
  Eigen::MatrixXd x;       // n × d
  Eigen::VectorXd y;       // n
  Eigen::VectorXd priors;  // n
};

RandomData random_data(int n, std::uint64_t seed) {
  test_util::Uniform uniform(seed);
  RandomData data;
  data.x = uniform.matrix(n, kInputDim, 0.0, 1.0);
  data.y = uniform.vector(n, 0.0, 2.5);
  data.priors = uniform.vector(n, 0.0, 2.5);
  return data;
}

GaussianProcess fitted(const GaussianProcessConfig& config, const RandomData& data) {
  GaussianProcess gp(config, static_cast<int>(data.x.cols()));
  for (Eigen::Index i = 0; i < data.x.rows(); ++i) {
    gp.add_sample(data.x.row(i).transpose(), data.y(i), data.priors(i));
  }
  return gp;
}

TEST(GaussianProcessTest, DefaultConfigIsThePaperSetting) {
  const GaussianProcessConfig config;
  ASSERT_TRUE(std::holds_alternative<Matern52>(config.kernel));
  EXPECT_EQ(std::get<Matern52>(config.kernel).length_scale, 0.4);
  EXPECT_EQ(std::get<Matern52>(config.kernel).signal_variance, 1.0);
  EXPECT_EQ(config.noise_variance, 0.001);
}

TEST(GaussianProcessTest, PosteriorMeanEqualsPriorWithoutData) {
  const GaussianProcessConfig config{
      .kernel = Matern52{.length_scale = 0.4, .signal_variance = 1.7}, .noise_variance = 0.001};
  const GaussianProcess gp(config, kInputDim);
  EXPECT_EQ(gp.num_samples(), 0);
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(kInputDim, 0.3);
  const Prediction p = gp.predict(x, 1.25);
  EXPECT_EQ(p.mean, 1.25);
  EXPECT_EQ(p.variance, 1.7) << "k(x, x) = signal variance";

  test_util::Uniform uniform(1);
  const Eigen::MatrixXd points = uniform.matrix(300, kInputDim, 0.0, 1.0);
  const Eigen::VectorXd priors = uniform.vector(300, 0.0, 2.5);
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  gp.predict_all(points, priors, mean, variance);
  EXPECT_EQ(mean, priors);
  EXPECT_EQ(variance, Eigen::VectorXd::Constant(300, 1.7));
}

TEST(GaussianProcessTest, OneObservationMatchesTheClosedForm) {
  const double signal_variance = 1.3;
  const double noise_variance = 0.05;
  const double length_scale = 0.4;
  const GaussianProcessConfig config{
      .kernel = Matern52{.length_scale = length_scale, .signal_variance = signal_variance},
      .noise_variance = noise_variance};
  GaussianProcess gp(config, kInputDim);
  test_util::Uniform uniform(2);
  const Eigen::VectorXd x1 = uniform.vector(kInputDim, 0.0, 1.0);
  const double y1 = 2.0;
  const double p1 = 1.2;
  gp.add_sample(x1, y1, p1);
  ASSERT_EQ(gp.num_samples(), 1);

  for (int trial = 0; trial < 20; ++trial) {
    // queries from far away down to x1 itself
    const Eigen::VectorXd x = x1 + (1.0 - trial / 19.0) * uniform.vector(kInputDim, -0.5, 0.5);
    const double prior = uniform.next(0.0, 2.5);
    const double k = matern52(x, x1, length_scale, signal_variance);
    const double expected_mean = prior + k * (y1 - p1) / (signal_variance + noise_variance);
    const double expected_variance = signal_variance - k * k / (signal_variance + noise_variance);
    const Prediction p = gp.predict(x, prior);
    EXPECT_NEAR(p.mean, expected_mean, kClosedFormTolerance) << "trial " << trial;
    EXPECT_NEAR(p.variance, expected_variance, kClosedFormTolerance) << "trial " << trial;
  }
}

TEST(GaussianProcessTest, MatchesADenseSolveOnRandomData) {
  const double length_scale = 0.4;
  const double signal_variance = 1.0;
  const double noise_variance = 0.001;
  const GaussianProcessConfig config;  // the paper's values above
  for (const int n : {1, 5, 20, 60}) {
    const RandomData data = random_data(n, 30 + static_cast<std::uint64_t>(n));
    const GaussianProcess gp = fitted(config, data);

    // the dense reference, factored with full-pivoting LU (independent of any Cholesky)
    Eigen::MatrixXd a(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        a(i, j) = matern52(data.x.row(i).transpose(), data.x.row(j).transpose(), length_scale,
                           signal_variance)
                  + (i == j ? noise_variance : 0.0);
      }
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
    const Eigen::VectorXd alpha = lu.solve(data.y - data.priors);

    test_util::Uniform uniform(40 + static_cast<std::uint64_t>(n));
    const int num_queries = 200;
    Eigen::MatrixXd queries = uniform.matrix(num_queries, kInputDim, 0.0, 1.0);
    queries.topRows(std::min(n, 10)) = data.x.topRows(std::min(n, 10));  // also at the data
    const Eigen::VectorXd priors = uniform.vector(num_queries, 0.0, 2.5);
    Eigen::VectorXd means;
    Eigen::VectorXd variances;
    gp.predict_all(queries, priors, means, variances);
    for (int q = 0; q < num_queries; ++q) {
      Eigen::VectorXd k(n);
      for (int i = 0; i < n; ++i) {
        k(i) = matern52(queries.row(q).transpose(), data.x.row(i).transpose(), length_scale,
                        signal_variance);
      }
      const double expected_mean = priors(q) + k.dot(alpha);
      const double expected_variance = signal_variance - k.dot(lu.solve(k));
      const Prediction p = gp.predict(queries.row(q).transpose(), priors(q));
      EXPECT_NEAR(p.mean, expected_mean, kDenseTolerance) << "n = " << n << ", query " << q;
      EXPECT_NEAR(p.variance, expected_variance, kDenseTolerance) << "n = " << n << ", query " << q;
      EXPECT_NEAR(means(q), expected_mean, kDenseTolerance) << "n = " << n << ", query " << q;
      EXPECT_NEAR(variances(q), expected_variance, kDenseTolerance)
          << "n = " << n << ", query " << q;
    }
    EXPECT_LT((gp.alpha() - alpha).norm(), kDenseTolerance * alpha.norm()) << "n = " << n;
  }
}

TEST(GaussianProcessTest, BatchedPredictAllEqualsPerPointPredict) {
  for (const Kernel& kernel :
       {Kernel{Matern52{}}, Kernel{SquaredExponential{.length_scale = 0.3}}}) {
    const GaussianProcess gp = fitted(
        GaussianProcessConfig{.kernel = kernel, .noise_variance = 0.001}, random_data(20, 3));
    // more rows than one internal block, and not a multiple of it; read through a strided view
    test_util::Uniform uniform(4);
    const Eigen::MatrixXd storage = uniform.matrix(1037, kInputDim + 2, 0.0, 1.0);
    const Eigen::Ref<const Eigen::MatrixXd> points = storage.middleCols(1, kInputDim);
    const Eigen::VectorXd priors = uniform.vector(1037, 0.0, 2.5);
    Eigen::VectorXd means;
    Eigen::VectorXd variances;
    gp.predict_all(points, priors, means, variances);
    ASSERT_EQ(means.size(), 1037);
    ASSERT_EQ(variances.size(), 1037);
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
      const Prediction p = gp.predict(points.row(i).transpose(), priors(i));
      EXPECT_NEAR(means(i), p.mean, kReorderTolerance) << "row " << i;
      EXPECT_NEAR(variances(i), p.variance, kReorderTolerance) << "row " << i;
      EXPECT_GE(variances(i), 0.0);
      EXPECT_LE(variances(i), prior_variance(kernel));
    }
    // output vectors of the right size are reused, not reallocated
    const double* const mean_data = means.data();
    gp.predict_all(points, priors, means, variances);
    EXPECT_EQ(means.data(), mean_data);
  }
}

TEST(GaussianProcessTest, InsertionOrderDoesNotMatter) {
  const RandomData data = random_data(20, 5);
  const GaussianProcessConfig config;
  const GaussianProcess in_order = fitted(config, data);

  test_util::Uniform uniform(6);
  const std::vector<int> order = uniform.permutation(20);
  GaussianProcess shuffled(config, kInputDim);
  for (const int i : order) {
    shuffled.add_sample(data.x.row(i).transpose(), data.y(i), data.priors(i));
  }

  const Eigen::MatrixXd queries = uniform.matrix(500, kInputDim, 0.0, 1.0);
  const Eigen::VectorXd priors = uniform.vector(500, 0.0, 2.5);
  Eigen::VectorXd mean_a;
  Eigen::VectorXd variance_a;
  Eigen::VectorXd mean_b;
  Eigen::VectorXd variance_b;
  in_order.predict_all(queries, priors, mean_a, variance_a);
  shuffled.predict_all(queries, priors, mean_b, variance_b);
  EXPECT_LT((mean_a - mean_b).cwiseAbs().maxCoeff(), kReorderTolerance);
  EXPECT_LT((variance_a - variance_b).cwiseAbs().maxCoeff(), kReorderTolerance);
  // the same data were really fitted: the posterior differs from the prior
  EXPECT_GT((mean_a - priors).cwiseAbs().maxCoeff(), 0.1);
}

TEST(GaussianProcessTest, RebuildingFromSamplesInAnotherOrderGivesTheSamePredictions) {
  const GaussianProcess original = fitted(GaussianProcessConfig{}, random_data(15, 7));
  const std::vector<Sample>& samples = original.samples();
  ASSERT_EQ(samples.size(), 15U);

  // the serialisable state is the sample list; re-add it in reverse order
  GaussianProcess rebuilt(original.config(), original.input_dim());
  for (const Sample& sample : std::views::reverse(samples)) {
    rebuilt.add_sample(sample.x, sample.y, sample.prior);
  }
  ASSERT_EQ(rebuilt.num_samples(), 15);
  EXPECT_EQ(rebuilt.samples().front().x, samples.back().x);

  test_util::Uniform uniform(8);
  for (int q = 0; q < 100; ++q) {
    const Eigen::VectorXd x = uniform.vector(kInputDim, 0.0, 1.0);
    const double prior = uniform.next(0.0, 2.5);
    const Prediction a = original.predict(x, prior);
    const Prediction b = rebuilt.predict(x, prior);
    EXPECT_NEAR(a.mean, b.mean, kReorderTolerance);
    EXPECT_NEAR(a.variance, b.variance, kReorderTolerance);
  }
}

TEST(GaussianProcessTest, DuplicateSamplesActAsOneSampleWithHalfTheNoise) {
  // documented behaviour: with σ_n² > 0 the same x may be observed twice
  const double signal_variance = 1.0;
  const double noise_variance = 0.001;
  const GaussianProcessConfig config{
      .kernel = Matern52{.length_scale = 0.4, .signal_variance = signal_variance},
      .noise_variance = noise_variance};
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(kInputDim, 0.5);
  GaussianProcess twice(config, kInputDim);
  twice.add_sample(x, 1.0, 0.8);
  twice.add_sample(x, 1.4, 0.8);
  ASSERT_EQ(twice.num_samples(), 2);

  // closed form at x: μ = P + σ_f² (r1 + r2) / (2σ_f² + σ_n²), σ² = σ_f² σ_n² / (2σ_f² + σ_n²)
  const Prediction at_x = twice.predict(x, 0.8);
  EXPECT_NEAR(at_x.mean,
              0.8 + signal_variance * (0.2 + 0.6) / (2 * signal_variance + noise_variance),
              kClosedFormTolerance);
  EXPECT_NEAR(at_x.variance,
              signal_variance * noise_variance / (2 * signal_variance + noise_variance),
              kClosedFormTolerance);

  // everywhere: the same as one sample of the mean value with noise σ_n² / 2
  GaussianProcess once(
      GaussianProcessConfig{.kernel = config.kernel, .noise_variance = noise_variance / 2},
      kInputDim);
  once.add_sample(x, 1.2, 0.8);
  test_util::Uniform uniform(9);
  for (int q = 0; q < 50; ++q) {
    const Eigen::VectorXd query = uniform.vector(kInputDim, 0.0, 1.0);
    const Prediction a = twice.predict(query, 1.0);
    const Prediction b = once.predict(query, 1.0);
    EXPECT_NEAR(a.mean, b.mean, kClosedFormTolerance);
    EXPECT_NEAR(a.variance, b.variance, kClosedFormTolerance);
  }
}

TEST(GaussianProcessTest, DuplicateWithoutNoiseThrowsAndLeavesTheGpUnchanged) {
  const GaussianProcessConfig config{.kernel = Matern52{}, .noise_variance = 0.0};
  GaussianProcess gp(config, 2);
  const Eigen::VectorXd x = (Eigen::VectorXd(2) << 0.25, 0.75).finished();
  gp.add_sample(x, 1.0, 0.5);
  const Prediction before = gp.predict(Eigen::VectorXd::Constant(2, 0.4), 0.3);
  EXPECT_THAT([&] { gp.add_sample(x, 1.1, 0.5); },
              ThrowsMessage<NumericalError>(
                  AllOf(HasSubstr("observation 1"), HasSubstr("at (0.25, 0.75)"),
                        HasSubstr("noise_variance = 0"), HasSubstr("not positive definite"))));
  EXPECT_EQ(gp.num_samples(), 1);
  const Prediction after = gp.predict(Eigen::VectorXd::Constant(2, 0.4), 0.3);
  EXPECT_EQ(after.mean, before.mean);
  EXPECT_EQ(after.variance, before.variance);
  // a distinct point is still accepted
  gp.add_sample(Eigen::VectorXd::Constant(2, 0.9), 0.2, 0.1);
  EXPECT_EQ(gp.num_samples(), 2);
}

TEST(GaussianProcessTest, VarianceIsClampedAtZeroAndNeverNan) {
  // without noise, the posterior variance at an observed point is 0 up to rounding
  const GaussianProcess gp = fitted(
      GaussianProcessConfig{.kernel = Matern52{}, .noise_variance = 0.0}, random_data(10, 11));
  const RandomData data = random_data(10, 11);
  Eigen::VectorXd means;
  Eigen::VectorXd variances;
  gp.predict_all(data.x, data.priors, means, variances);
  for (Eigen::Index i = 0; i < data.x.rows(); ++i) {
    EXPECT_GE(variances(i), 0.0);
    EXPECT_LT(variances(i), 1e-9);
    EXPECT_NEAR(means(i), data.y(i), 1e-9) << "interpolates the data";
    const Prediction p = gp.predict(data.x.row(i).transpose(), data.priors(i));
    EXPECT_GE(p.variance, 0.0);
  }
}

TEST(GaussianProcessTest, ClearRemovesEverySample) {
  GaussianProcess gp = fitted(GaussianProcessConfig{}, random_data(5, 12));
  gp.clear();
  EXPECT_EQ(gp.num_samples(), 0);
  EXPECT_TRUE(gp.samples().empty());
  const Prediction p = gp.predict(Eigen::VectorXd::Constant(kInputDim, 0.5), 0.7);
  EXPECT_EQ(p.mean, 0.7);
  EXPECT_EQ(p.variance, 1.0);
  // and it can be refitted afterwards, beyond the previous size
  const RandomData data = random_data(12, 13);
  for (Eigen::Index i = 0; i < 12; ++i) {
    gp.add_sample(data.x.row(i).transpose(), data.y(i), data.priors(i));
  }
  const GaussianProcess fresh = fitted(GaussianProcessConfig{}, data);
  const Eigen::VectorXd query = Eigen::VectorXd::Constant(kInputDim, 0.4);
  EXPECT_NEAR(gp.predict(query, 1.0).mean, fresh.predict(query, 1.0).mean, kReorderTolerance);
}

TEST(GaussianProcessTest, ReserveDoesNotChangePredictions) {
  const RandomData data = random_data(30, 14);
  GaussianProcess reserved(GaussianProcessConfig{}, kInputDim);
  reserved.reserve(20);  // and then grows past it
  for (Eigen::Index i = 0; i < 30; ++i) {
    reserved.add_sample(data.x.row(i).transpose(), data.y(i), data.priors(i));
  }
  const GaussianProcess plain = fitted(GaussianProcessConfig{}, data);
  const Eigen::VectorXd query = Eigen::VectorXd::Constant(kInputDim, 0.6);
  EXPECT_EQ(reserved.predict(query, 1.0).mean, plain.predict(query, 1.0).mean);
  EXPECT_EQ(reserved.predict(query, 1.0).variance, plain.predict(query, 1.0).variance);
}

TEST(GaussianProcessTest, InvalidInputsAreRejected) {
  GaussianProcess gp(GaussianProcessConfig{}, 3);
  EXPECT_THAT([&] { gp.add_sample(Eigen::VectorXd::Zero(2), 1.0, 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("point of size 2, expected 3")));
  EXPECT_THAT([&] { gp.add_sample(Eigen::VectorXd::Zero(3), std::nan(""), 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("y = nan")));
  EXPECT_THAT(
      [&] {
        gp.add_sample(Eigen::VectorXd::Constant(3, std::numeric_limits<double>::infinity()), 1.0,
                      1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("is not finite")));
  EXPECT_EQ(gp.num_samples(), 0);
  EXPECT_THAT([&] { (void)gp.predict(Eigen::VectorXd::Zero(4), 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("point of size 4, expected 3")));
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  EXPECT_THAT(
      [&] {
        gp.predict_all(Eigen::MatrixXd::Zero(5, 3), Eigen::VectorXd::Zero(4), mean, variance);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("4 priors for 5 points")));
  EXPECT_THAT(
      [&] {
        gp.predict_all(Eigen::MatrixXd::Zero(5, 2), Eigen::VectorXd::Zero(5), mean, variance);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("2 columns, expected 3")));
  EXPECT_THROW(GaussianProcess(GaussianProcessConfig{}, 0), std::invalid_argument);
  EXPECT_THAT([&] { (void)gp.predict(Eigen::VectorXd::Constant(3, std::nan("")), 1.0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("expected finite values")));
}

TEST(GaussianProcessTest, NonFiniteQueryPointsAreRejectedWithTheirRow) {
  GaussianProcess gp(GaussianProcessConfig{}, 2);
  gp.add_sample(Eigen::VectorXd::Constant(2, 0.5), 1.0, 0.5);
  Eigen::MatrixXd points = Eigen::MatrixXd::Constant(400, 2, 0.25);
  Eigen::VectorXd priors = Eigen::VectorXd::Zero(400);
  Eigen::VectorXd mean;
  Eigen::VectorXd variance;
  points(300, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THAT(
      [&] { gp.predict_all(points, priors, mean, variance); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("row 300"), HasSubstr("(0.25, inf)"))));
  points(300, 1) = 0.25;
  priors(7) = std::nan("");
  EXPECT_THAT(
      [&] { gp.predict_all(points, priors, mean, variance); },
      ThrowsMessage<std::invalid_argument>(AllOf(HasSubstr("row 7"), HasSubstr("prior = nan"))));
}

TEST(GaussianProcessTest, ConfigValidationNamesFieldValueAndConstraint) {
  EXPECT_NO_THROW(GaussianProcessConfig{}.validate());
  EXPECT_NO_THROW((GaussianProcessConfig{.kernel = Matern52{}, .noise_variance = 0.0}.validate()));
  EXPECT_THAT(
      ([] { GaussianProcessConfig{.kernel = Matern52{}, .noise_variance = -0.5}.validate(); }),
      ThrowsMessage<ConfigError>(
          AllOf(HasSubstr("noise_variance = -0.5"), HasSubstr("expected a finite value >= 0"))));
  EXPECT_THAT(([] {
                GaussianProcessConfig{.kernel = Matern52{},
                                      .noise_variance = std::numeric_limits<double>::infinity()}
                    .validate();
              }),
              ThrowsMessage<ConfigError>(HasSubstr("noise_variance = inf")));
  // the kernel is validated too, and the constructor validates
  EXPECT_THAT(
      ([] {
        const GaussianProcess gp(
            GaussianProcessConfig{.kernel = Matern52{.length_scale = -0.4, .signal_variance = 1.0}},
            6);
      }),
      ThrowsMessage<ConfigError>(AllOf(HasSubstr("Matern52"), HasSubstr("length_scale = -0.4"))));
}

}  // namespace
}  // namespace ite::gp
