#include "ite/gp/cholesky.hpp"

#include <limits>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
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

// relative Frobenius-norm agreement with Eigen's dense LLT / triangular solves
constexpr double kRelativeTolerance = 1e-12;

// a well-conditioned random symmetric positive-definite n × n matrix
Eigen::MatrixXd random_spd(int n, std::uint64_t seed) {
  test_util::Uniform uniform(seed);
  const Eigen::MatrixXd m = uniform.matrix(n, n, -1.0, 1.0);
  return m * m.transpose() + n * Eigen::MatrixXd::Identity(n, n);
}

IncrementalCholesky factor_row_by_row(const Eigen::MatrixXd& a) {
  IncrementalCholesky cholesky;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    cholesky.add_row(a.row(i).head(i).transpose(), a(i, i));
  }
  return cholesky;
}

double relative_error(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected) {
  return (actual - expected).norm() / expected.norm();
}

TEST(IncrementalCholeskyTest, EqualsEigenLltOfTheFullMatrix) {
  for (const int n : {1, 2, 7, 40}) {
    const Eigen::MatrixXd a = random_spd(n, 100 + static_cast<std::uint64_t>(n));
    const IncrementalCholesky cholesky = factor_row_by_row(a);
    ASSERT_EQ(cholesky.size(), n);
    const Eigen::LLT<Eigen::MatrixXd> llt(a);
    ASSERT_EQ(llt.info(), Eigen::Success);
    const Eigen::MatrixXd expected = llt.matrixL();
    EXPECT_LT(relative_error(cholesky.factor(), expected), kRelativeTolerance) << "n = " << n;
    EXPECT_EQ(cholesky.at(n - 1, 0), cholesky.factor()(n - 1, 0));
  }
}

TEST(IncrementalCholeskyTest, EqualsEigenLltOfAKernelMatrixWithNoise) {
  // the GP's actual use: Matérn 5/2 (ℓ = 0.4) on 20 random 6-D points plus 0.001 I
  test_util::Uniform uniform(2015);
  const Eigen::MatrixXd x = uniform.matrix(20, 6, 0.0, 1.0);
  Eigen::MatrixXd a(20, 20);
  for (Eigen::Index i = 0; i < 20; ++i) {
    for (Eigen::Index j = 0; j < 20; ++j) {
      const double s = std::sqrt(5.0) * (x.row(i) - x.row(j)).norm() / 0.4;
      a(i, j) = (1.0 + s + s * s / 3.0) * std::exp(-s) + (i == j ? 0.001 : 0.0);
    }
  }
  const Eigen::MatrixXd expected = Eigen::LLT<Eigen::MatrixXd>(a).matrixL();
  EXPECT_LT(relative_error(factor_row_by_row(a).factor(), expected), kRelativeTolerance);
}

TEST(IncrementalCholeskyTest, SolvesMatchDenseSolves) {
  const int n = 12;
  const Eigen::MatrixXd a = random_spd(n, 5);
  const IncrementalCholesky cholesky = factor_row_by_row(a);
  const Eigen::LLT<Eigen::MatrixXd> llt(a);
  const Eigen::MatrixXd L = llt.matrixL();
  test_util::Uniform uniform(6);

  const Eigen::VectorXd b = uniform.vector(n, -1.0, 1.0);
  const Eigen::VectorXd expected_solve = llt.solve(b);
  EXPECT_LT(relative_error(cholesky.solve(b), expected_solve), kRelativeTolerance);
  EXPECT_LT((a * cholesky.solve(b) - b).norm() / b.norm(), kRelativeTolerance) << "residual";
  const Eigen::VectorXd expected_lower = L.triangularView<Eigen::Lower>().solve(b);
  EXPECT_LT(relative_error(cholesky.solve_lower(b), expected_lower), kRelativeTolerance);

  // one right-hand side per column
  const Eigen::MatrixXd columns = uniform.matrix(n, 9, -1.0, 1.0);
  Eigen::MatrixXd solved_columns = columns;
  cholesky.solve_lower_in_place(solved_columns);
  const Eigen::MatrixXd expected_columns = L.triangularView<Eigen::Lower>().solve(columns);
  EXPECT_LT(relative_error(solved_columns, expected_columns), kRelativeTolerance);

  // one right-hand side per row
  const Eigen::MatrixXd rows = uniform.matrix(300, n, -1.0, 1.0);
  Eigen::MatrixXd solved_rows = rows;
  cholesky.solve_lower_rows_in_place(solved_rows);
  const Eigen::MatrixXd expected_rows =
      L.triangularView<Eigen::Lower>().solve(rows.transpose()).transpose();
  EXPECT_LT(relative_error(solved_rows, expected_rows), kRelativeTolerance);
}

TEST(IncrementalCholeskyTest, RowSolveIsBitIdenticalAcrossInstructionSets) {
  const int n = 23;
  const IncrementalCholesky cholesky = factor_row_by_row(random_spd(n, 12));
  test_util::Uniform uniform(13);
  const Eigen::MatrixXd rows = uniform.matrix(1003, n, -1.0, 1.0);
  Eigen::MatrixXd best = rows;
  cholesky.solve_lower_rows_in_place(best);  // AVX2 where available
  // the packed factor, as IncrementalCholesky stores it
  std::vector<double> packed;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      packed.push_back(cholesky.at(i, j));
    }
  }
  Eigen::MatrixXd baseline = rows;
  detail::solve_lower_rows({.packed_factor = packed.data(),
                            .size = n,
                            .b = baseline.data(),
                            .num_rows = baseline.rows(),
                            .b_stride = baseline.outerStride()},
                           detail::Isa::kBaseline);
  Eigen::MatrixXd scalar = rows;
  for (Eigen::Index r = 0; r < scalar.rows(); ++r) {  // one row at a time: the scalar tail
    detail::solve_lower_rows({.packed_factor = packed.data(),
                              .size = n,
                              .b = scalar.data() + r,
                              .num_rows = 1,
                              .b_stride = scalar.outerStride()},
                             detail::Isa::kBaseline);
  }
  EXPECT_TRUE((best.array() == baseline.array()).all());
  EXPECT_TRUE((scalar.array() == baseline.array()).all());
  if (!detail::avx2_available()) {
    GTEST_SKIP() << "no AVX2 on this processor or in this build: only SSE2 and scalar compared";
  }
}

TEST(IncrementalCholeskyTest, NonPositiveDefiniteRowThrowsAndLeavesTheFactorUnchanged) {
  IncrementalCholesky cholesky;
  cholesky.add_row(Eigen::VectorXd(0), 1.0);
  // [[1, 2], [2, 1]] has eigenvalues 3 and −1: pivot² = 1 − 4 = −3
  EXPECT_THAT([&] { cholesky.add_row(Eigen::VectorXd::Constant(1, 2.0), 1.0); },
              ThrowsMessage<NumericalError>(AllOf(HasSubstr("row 1"), HasSubstr("pivot^2 = -3"),
                                                  HasSubstr("not positive definite"))));
  EXPECT_EQ(cholesky.size(), 1);
  // the factor still works: [[1, 0.5], [0.5, 1]] is positive definite
  cholesky.add_row(Eigen::VectorXd::Constant(1, 0.5), 1.0);
  ASSERT_EQ(cholesky.size(), 2);
  EXPECT_DOUBLE_EQ(cholesky.at(1, 0), 0.5);
  EXPECT_DOUBLE_EQ(cholesky.at(1, 1), std::sqrt(0.75));
}

TEST(IncrementalCholeskyTest, SingularRowWithARoundingSizedPivotThrows) {
  // an exact duplicate row of a unit-diagonal matrix: pivot² = 1 − 0.6² − 0.8² = 0 up to rounding
  IncrementalCholesky cholesky;
  cholesky.add_row(Eigen::VectorXd(0), 1.0);
  cholesky.add_row((Eigen::VectorXd(1) << 0.6).finished(), 1.0);
  const double l21 = cholesky.at(1, 0);
  const double l22 = cholesky.at(1, 1);
  // row 2 equals row 1 of L·Lᵀ, so A is singular
  const Eigen::VectorXd cross = (Eigen::VectorXd(2) << l21, l21 * l21 + l22 * l22).finished();
  EXPECT_THAT(
      [&] { cholesky.add_row(cross, 1.0); },
      ThrowsMessage<NumericalError>(AllOf(HasSubstr("row 2"), HasSubstr("expected > 1e-12"))));
  EXPECT_EQ(cholesky.size(), 2);
}

TEST(IncrementalCholeskyTest, NonFiniteInputsThrowInsteadOfProducingNans) {
  IncrementalCholesky cholesky;
  EXPECT_THAT(
      [&] { cholesky.add_row(Eigen::VectorXd(0), std::numeric_limits<double>::quiet_NaN()); },
      ThrowsMessage<NumericalError>(AllOf(HasSubstr("row 0"), HasSubstr("diagonal entry = nan"))));
  cholesky.add_row(Eigen::VectorXd(0), 2.0);
  EXPECT_THAT(
      [&] {
        cholesky.add_row(Eigen::VectorXd::Constant(1, std::numeric_limits<double>::infinity()),
                         2.0);
      },
      ThrowsMessage<NumericalError>(AllOf(HasSubstr("row 1"), HasSubstr("entry 0 = inf"))));
  EXPECT_THAT([&] { cholesky.add_row(Eigen::VectorXd::Constant(1, 0.0), 0.0); },
              ThrowsMessage<NumericalError>(HasSubstr("pivot^2 = 0")));
  EXPECT_EQ(cholesky.size(), 1);
  EXPECT_TRUE(cholesky.factor().allFinite());
}

TEST(IncrementalCholeskyTest, WrongSizesAreRejected) {
  IncrementalCholesky cholesky;
  cholesky.add_row(Eigen::VectorXd(0), 1.0);
  EXPECT_THAT(
      [&] { cholesky.add_row(Eigen::VectorXd::Zero(3), 1.0); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("3 off-diagonal entries, expected 1")));
  EXPECT_THAT([&] { (void)cholesky.solve(Eigen::VectorXd::Zero(2)); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("size 2, expected 1")));
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(4, 2);
  EXPECT_THAT([&] { cholesky.solve_lower_rows_in_place(rows); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("2 columns, expected 1")));
  EXPECT_THROW(cholesky.reserve(-1), std::invalid_argument);
}

TEST(IncrementalCholeskyTest, ReservedCapacityIsKeptWhileGrowingAndAfterClear) {
  IncrementalCholesky cholesky(20);
  const int reserved = cholesky.capacity();
  EXPECT_GE(reserved, 20);
  const Eigen::MatrixXd a = random_spd(20, 9);
  for (Eigen::Index i = 0; i < 20; ++i) {
    cholesky.add_row(a.row(i).head(i).transpose(), a(i, i));
    EXPECT_EQ(cholesky.capacity(), reserved) << "no reallocation within the reserve";
  }
  // growing past the reserve keeps working (geometric growth)
  const Eigen::MatrixXd bigger = random_spd(64, 10);
  cholesky.clear();
  EXPECT_EQ(cholesky.size(), 0);
  EXPECT_EQ(cholesky.capacity(), reserved);
  for (Eigen::Index i = 0; i < 64; ++i) {
    cholesky.add_row(bigger.row(i).head(i).transpose(), bigger(i, i));
    EXPECT_GE(cholesky.capacity(), cholesky.size());
  }
  const Eigen::MatrixXd expected = Eigen::LLT<Eigen::MatrixXd>(bigger).matrixL();
  EXPECT_LT(relative_error(cholesky.factor(), expected), kRelativeTolerance);
}

}  // namespace
}  // namespace ite::gp
