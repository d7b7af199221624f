#include "ite/gp/kernel.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gp/random_points.hpp"
#include "ite/core/error.hpp"
#include "ite/gp/simd.hpp"

namespace ite::gp {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// closed-form values, computed with mpmath at 30 digits; allow a few ulps
constexpr double kHandValueTolerance = 1e-14;
// central differences with step h have truncation error O(h²) and rounding error O(eps/h)
constexpr double kFiniteDifferenceStep = 1e-5;
constexpr double kFiniteDifferenceTolerance = 1e-8;
// batched (vectorised exp) against scalar (std::exp) evaluation: absolute for k ≤ σ_f² ~ 1, and
// relative (per unit of the exponent s in e^−s, see below) over the whole range
constexpr double kBatchedTolerance = 1e-14;
constexpr double kBatchedRelativeTolerance = 1e-15;

Eigen::VectorXd point(std::initializer_list<double> values) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const double v : values) {
    x(i++) = v;
  }
  return x;
}

TEST(KernelTest, DefaultsAreThePaperValues) {
  const Matern52 kernel;
  EXPECT_EQ(kernel.length_scale, 0.4);
  EXPECT_EQ(kernel.signal_variance, 1.0);
}

TEST(KernelTest, Matern52AtZeroDistanceIsTheSignalVariance) {
  const Kernel kernel = Matern52{.length_scale = 0.25, .signal_variance = 2.5};
  const Eigen::VectorXd x = point({0.1, 0.7, 0.3});
  EXPECT_DOUBLE_EQ(covariance(kernel, x, x), 2.5);
  EXPECT_DOUBLE_EQ(prior_variance(kernel), 2.5);
}

TEST(KernelTest, Matern52MatchesTheHandFormulaAtKnownDistances) {
  // r = 0.5 (a 3-4-5 triangle), ℓ = 0.4, σ_f² = 1: s = √5·0.5/0.4, (1 + s + s²/3) e^−s
  const Kernel paper = Matern52{};
  EXPECT_NEAR(covariance(paper, point({0.0, 0.0}), point({0.3, 0.4})),
              0.391056229519322232015525049314, kHandValueTolerance);
  // r = 0.3 in 3-D, ℓ = 0.25, σ_f² = 2.5
  const Kernel other = Matern52{.length_scale = 0.25, .signal_variance = 2.5};
  EXPECT_NEAR(covariance(other, point({0.5, 0.5, 0.5}), point({0.6, 0.3, 0.7})),
              1.03930626911639061217634726189, kHandValueTolerance);
}

TEST(KernelTest, SquaredExponentialMatchesTheHandFormula) {
  const Kernel kernel = SquaredExponential{.length_scale = 0.4, .signal_variance = 1.5};
  EXPECT_NEAR(covariance(kernel, point({0.0, 0.0}), point({0.3, 0.4})),
              0.686750042657421391353220260981, kHandValueTolerance);
  EXPECT_DOUBLE_EQ(covariance(kernel, point({0.2, 0.2}), point({0.2, 0.2})), 1.5);
}

TEST(KernelTest, CovarianceIsSymmetricAndDecreasesWithDistance) {
  const Kernel kernel = Matern52{};
  const Eigen::VectorXd origin = point({0.0, 0.0});
  double previous = covariance(kernel, origin, origin);
  for (int i = 1; i <= 20; ++i) {
    const Eigen::VectorXd x = point({0.05 * i, 0.0});
    const double value = covariance(kernel, origin, x);
    EXPECT_EQ(value, covariance(kernel, x, origin));
    EXPECT_LT(value, previous) << "r = " << 0.05 * i;
    EXPECT_GT(value, 0.0);
    previous = value;
  }
}

class KernelGradientTest : public ::testing::TestWithParam<Kernel> {};

TEST_P(KernelGradientTest, GradientMatchesCentralFiniteDifferences) {
  const Kernel& kernel = GetParam();
  test_util::Uniform uniform(20150527);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd a = uniform.vector(6, 0.0, 1.0);
    const Eigen::VectorXd b = uniform.vector(6, 0.0, 1.0);
    const Eigen::VectorXd gradient = covariance_gradient(kernel, a, b);
    ASSERT_EQ(gradient.size(), 6);
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      Eigen::VectorXd forward = a;
      Eigen::VectorXd backward = a;
      forward(i) += kFiniteDifferenceStep;
      backward(i) -= kFiniteDifferenceStep;
      const double numeric = (covariance(kernel, forward, b) - covariance(kernel, backward, b))
                             / (2.0 * kFiniteDifferenceStep);
      EXPECT_NEAR(gradient(i), numeric, kFiniteDifferenceTolerance)
          << "trial " << trial << ", coordinate " << i;
    }
  }
}

TEST_P(KernelGradientTest, GradientVanishesAtTheSamePoint) {
  const Eigen::VectorXd x = point({0.3, 0.6});
  const Eigen::VectorXd gradient = covariance_gradient(GetParam(), x, x);
  EXPECT_EQ(gradient(0), 0.0);
  EXPECT_EQ(gradient(1), 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Kernels,
    KernelGradientTest,
    ::testing::Values(Kernel{Matern52{}},
                      Kernel{Matern52{.length_scale = 1.3, .signal_variance = 0.7}},
                      Kernel{SquaredExponential{.length_scale = 0.3, .signal_variance = 2.0}}));

TEST(KernelTest, CrossCovarianceEqualsPairwiseCovariance) {
  test_util::Uniform uniform(7);
  const Eigen::MatrixXd a = uniform.matrix(37, 6, 0.0, 1.0);
  const Eigen::MatrixXd b = uniform.matrix(5, 6, 0.0, 1.0);
  for (const Kernel& kernel : {Kernel{Matern52{}}, Kernel{SquaredExponential{}}}) {
    const Eigen::MatrixXd k = cross_covariance(kernel, a, b);
    ASSERT_EQ(k.rows(), 37);
    ASSERT_EQ(k.cols(), 5);
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      for (Eigen::Index j = 0; j < b.rows(); ++j) {
        EXPECT_NEAR(k(i, j), covariance(kernel, a.row(i).transpose(), b.row(j).transpose()),
                    kBatchedTolerance)
            << "(" << i << ", " << j << ")";
      }
    }
  }
}

TEST(KernelTest, CrossCovarianceMatchesScalarValuesOverTheWholeRange) {
  // distances from 0 up to where e^−s underflows, through the vectorised path and (odd number of
  // rows) the scalar tail; batched entries agree with std::exp-based values to a few ulps
  const int num_rows = 1001;
  for (const Kernel& kernel :
       {Kernel{Matern52{.length_scale = 0.4, .signal_variance = 1.5}},
        Kernel{SquaredExponential{.length_scale = 0.4, .signal_variance = 1.5}}}) {
    const double max_distance =
        std::holds_alternative<Matern52>(kernel) ? 125.0 : 15.0;  // s up to ~700
    Eigen::MatrixXd a(num_rows, 2);
    for (int i = 0; i < num_rows; ++i) {
      const double r = max_distance * i / (num_rows - 1);
      a(i, 0) = 0.6 * r;
      a(i, 1) = -0.8 * r;
    }
    const Eigen::MatrixXd b = Eigen::MatrixXd::Zero(1, 2);
    const Eigen::MatrixXd k = cross_covariance(kernel, a, b);
    // one query row: every entry takes the scalar path (the one used without SSE2)
    const Eigen::MatrixXd k_scalar_path = cross_covariance(kernel, b, a);
    for (int i = 0; i < num_rows; ++i) {
      const double expected = covariance(kernel, a.row(i).transpose(), b.row(0).transpose());
      ASSERT_GT(expected, 0.0) << "row " << i;
      // e^−s turns a rounding error of s (≈ s·eps, computed differently in the two paths) into a
      // relative error of the same size: allow it in proportion to the exponent s
      const double r = a.row(i).norm();
      const double exponent =
          std::holds_alternative<Matern52>(kernel) ? std::sqrt(5.0) * r / 0.4 : r * r / (2 * 0.16);
      EXPECT_NEAR(k(i, 0), expected, kBatchedRelativeTolerance * (1.0 + exponent) * expected)
          << "row " << i << ", exponent " << exponent;
      EXPECT_NEAR(k_scalar_path(0, i), expected,
                  kBatchedRelativeTolerance * (1.0 + exponent) * expected)
          << "row " << i << ", exponent " << exponent;
    }
  }
}

// the SSE2, AVX2 and scalar code paths perform the same IEEE operations in the same order
TEST(KernelTest, InstructionSetsGiveBitIdenticalCovariances) {
  test_util::Uniform uniform(11);
  for (const int dim : {1, 2, 6, 7}) {
    const Eigen::MatrixXd a = uniform.matrix(1001, dim, 0.0, 2.0);
    const Eigen::MatrixXd b = uniform.matrix(13, dim, 0.0, 2.0);
    for (const Kernel& kernel : {Kernel{Matern52{.length_scale = 0.3, .signal_variance = 1.7}},
                                 Kernel{SquaredExponential{.length_scale = 0.5}}}) {
      const Eigen::MatrixXd best = cross_covariance(kernel, a, b);  // AVX2 where available
      Eigen::MatrixXd baseline(a.rows(), b.rows());
      Eigen::MatrixXd scalar(a.rows(), b.rows());
      detail::CrossCovarianceArgs args{.a = a.data(),
                                       .num_rows = a.rows(),
                                       .a_stride = a.outerStride(),
                                       .dim = dim,
                                       .b = b.data(),
                                       .num_columns = b.rows(),
                                       .b_stride = b.outerStride(),
                                       .out = baseline.data(),
                                       .out_stride = baseline.outerStride()};
      if (std::holds_alternative<Matern52>(kernel)) {
        args.form = detail::KernelForm::kMatern52;
        args.scale = 5.0 / (0.3 * 0.3);
        args.signal_variance = 1.7;
      } else {
        args.form = detail::KernelForm::kSquaredExponential;
        args.scale = 0.5 / (0.5 * 0.5);
        args.signal_variance = 1.0;
      }
      detail::fill_cross_covariance(args, detail::Isa::kBaseline);
      // one query row at a time: every entry takes the scalar tail
      for (Eigen::Index i = 0; i < a.rows(); ++i) {
        detail::CrossCovarianceArgs one = args;
        one.a = a.data() + i;
        one.num_rows = 1;
        one.out = scalar.data() + i;
        one.out_stride = scalar.outerStride();
        detail::fill_cross_covariance(one, detail::Isa::kBaseline);
      }
      EXPECT_TRUE((best.array() == baseline.array()).all()) << "dim " << dim;
      EXPECT_TRUE((scalar.array() == baseline.array()).all()) << "dim " << dim;
      EXPECT_NEAR(baseline(5, 3), covariance(kernel, a.row(5).transpose(), b.row(3).transpose()),
                  kBatchedTolerance);
    }
  }
  if (!detail::avx2_available()) {
    GTEST_SKIP() << "no AVX2 on this processor or in this build: only SSE2 and scalar compared";
  }
}

TEST(KernelTest, CrossCovarianceBeyondUnderflowIsZeroAndNanPropagates) {
  const Kernel kernel = Matern52{};
  // s = √5 r / ℓ > 708: the true value is below 1e-300
  const Eigen::MatrixXd far = (Eigen::MatrixXd(3, 1) << 200.0, 300.0, 1e300).finished();
  const Eigen::MatrixXd k = cross_covariance(kernel, far, Eigen::MatrixXd::Zero(1, 1));
  EXPECT_EQ(k(0, 0), 0.0);
  EXPECT_EQ(k(1, 0), 0.0);
  EXPECT_EQ(k(2, 0), 0.0);
  EXPECT_LT(covariance(kernel, far.row(0).transpose(), Eigen::VectorXd::Zero(1)), 1e-300);
  // r² overflows to ∞ here: the limit 0, not ∞ · 0 = NaN
  EXPECT_EQ(covariance(kernel, far.row(2).transpose(), Eigen::VectorXd::Zero(1)), 0.0);
  const Eigen::MatrixXd nan_rows =
      (Eigen::MatrixXd(3, 1) << 0.1, std::numeric_limits<double>::quiet_NaN(), 0.2).finished();
  for (const Kernel& each : {Kernel{Matern52{}}, Kernel{SquaredExponential{}}}) {
    const Eigen::MatrixXd with_nan = cross_covariance(each, nan_rows, Eigen::MatrixXd::Zero(1, 1));
    EXPECT_TRUE(std::isnan(with_nan(1, 0)));
    EXPECT_TRUE(std::isfinite(with_nan(0, 0)));
    EXPECT_TRUE(std::isfinite(with_nan(2, 0)));
  }
}

TEST(KernelTest, CrossCovarianceWritesIntoAStridedBlock) {
  test_util::Uniform uniform(8);
  const Eigen::MatrixXd big = uniform.matrix(10, 8, 0.0, 1.0);
  // rows 2..6, columns 1..3 of `big`: a view with an outer stride
  const Eigen::Ref<const Eigen::MatrixXd> a = big.block(2, 1, 5, 3);
  const Eigen::MatrixXd b = uniform.matrix(4, 3, 0.0, 1.0);
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(9, 6, -1.0);
  cross_covariance(Kernel{Matern52{}}, a, b, out.block(1, 1, 5, 4));
  for (Eigen::Index i = 0; i < 5; ++i) {
    for (Eigen::Index j = 0; j < 4; ++j) {
      EXPECT_NEAR(out(1 + i, 1 + j),
                  covariance(Kernel{Matern52{}}, a.row(i).transpose(), b.row(j).transpose()),
                  kBatchedTolerance);
    }
  }
  EXPECT_EQ(out(0, 0), -1.0) << "entries outside the block are untouched";
  EXPECT_EQ(out(6, 5), -1.0);
}

TEST(KernelTest, SquaredDistancesAreAccurateFarFromTheOrigin) {
  // ‖a‖² + ‖b‖² − 2abᵀ would lose every digit here; coordinate differences do not
  const Eigen::MatrixXd a = (Eigen::MatrixXd(1, 2) << 1e8 + 0.3, 1e8).finished();
  const Eigen::MatrixXd b = (Eigen::MatrixXd(1, 2) << 1e8, 1e8 + 0.4).finished();
  Eigen::MatrixXd d2(1, 1);
  squared_distances(a, b, d2);
  EXPECT_NEAR(d2(0, 0), 0.25, 1e-8);
}

TEST(KernelTest, MismatchedShapesAreRejected) {
  const Kernel kernel = Matern52{};
  EXPECT_THAT(
      [&] {
        (void)covariance(kernel, point({0.0, 0.0}), point({0.0, 0.0, 0.0}));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("points of size 2 and 3")));
  Eigen::MatrixXd out(3, 3);
  EXPECT_THAT(
      [&] {
        cross_covariance(kernel, Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(2, 2), out);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("output is 3 x 3, expected 3 x 2")));
  EXPECT_THAT(
      [&] {
        (void)cross_covariance(kernel, Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(2, 4));
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("dimension 2 and 4")));
}

TEST(KernelTest, ValidationNamesFieldValueAndConstraint) {
  EXPECT_NO_THROW(validate(Kernel{Matern52{}}));
  EXPECT_NO_THROW(validate(Kernel{SquaredExponential{}}));
  EXPECT_THAT(([] { Matern52{.length_scale = 0.0, .signal_variance = 1.0}.validate(); }),
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("Matern52"), HasSubstr("length_scale = 0"),
                                               HasSubstr("expected a finite value > 0"))));
  EXPECT_THAT(
      ([] { Matern52{.length_scale = 0.4, .signal_variance = -2.0}.validate(); }),
      ThrowsMessage<ConfigError>(AllOf(HasSubstr("signal_variance = -2"), HasSubstr("> 0"))));
  EXPECT_THAT(
      [] {
        validate(Kernel{SquaredExponential{.length_scale = std::numeric_limits<double>::infinity(),
                                           .signal_variance = 1.0}});
      },
      ThrowsMessage<ConfigError>(
          AllOf(HasSubstr("SquaredExponential"), HasSubstr("length_scale = inf"))));
  EXPECT_THAT(
      [] {
        validate(Kernel{Matern52{.length_scale = 0.4,
                                 .signal_variance = std::numeric_limits<double>::quiet_NaN()}});
      },
      ThrowsMessage<ConfigError>(HasSubstr("signal_variance = nan")));
}

}  // namespace
}  // namespace ite::gp
