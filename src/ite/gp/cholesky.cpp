#include "ite/gp/cholesky.hpp"

#include <cassert>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <string>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/gp/simd.hpp"

namespace ite::gp {

IncrementalCholesky::IncrementalCholesky(int capacity) {
  reserve(capacity);
}

void IncrementalCholesky::reserve(int capacity) {
  ITE_CHECK(capacity >= 0, "IncrementalCholesky::reserve: capacity = " + std::to_string(capacity)
                               + ", expected >= 0");
  packed_.reserve(row_offset(capacity));
}

int IncrementalCholesky::capacity() const {
  // largest r with r (r + 1) / 2 <= storage capacity
  const auto storage = static_cast<double>(packed_.capacity());
  auto rows = static_cast<int>((std::sqrt(8.0 * storage + 1.0) - 1.0) / 2.0);
  while (row_offset(rows + 1) <= packed_.capacity()) {
    ++rows;
  }
  while (rows > 0 && row_offset(rows) > packed_.capacity()) {
    --rows;
  }
  return rows;
}

void IncrementalCholesky::add_row(const Eigen::Ref<const Eigen::VectorXd>& cross, double diagonal) {
  const int n = size_;
  ITE_CHECK(cross.size() == n, "IncrementalCholesky::add_row: row " + std::to_string(n) + " has "
                                   + std::to_string(cross.size())
                                   + " off-diagonal entries, expected " + std::to_string(n));
  if (!std::isfinite(diagonal)) {
    throw NumericalError("IncrementalCholesky::add_row: row " + std::to_string(n)
                         + ": diagonal entry = " + format_number(diagonal) + ", expected finite");
  }
  for (Eigen::Index j = 0; j < cross.size(); ++j) {
    if (!std::isfinite(cross(j))) {
      throw NumericalError("IncrementalCholesky::add_row: row " + std::to_string(n) + ": entry "
                           + std::to_string(j) + " = " + format_number(cross(j))
                           + ", expected finite");
    }
  }

  // forward substitution L l = cross, written straight into the new packed row
  const std::size_t offset = row_offset(n);
  packed_.resize(offset + static_cast<std::size_t>(n) + 1);
  double* const row = packed_.data() + offset;
  double squared_norm = 0.0;
  for (int j = 0; j < n; ++j) {
    const double* const row_j = packed_.data() + row_offset(j);
    const Eigen::Map<const Eigen::VectorXd> head_j(row_j, j);
    const Eigen::Map<const Eigen::VectorXd> solved(row, j);
    const double value = (cross(j) - head_j.dot(solved)) / row_j[j];
    row[j] = value;
    squared_norm += value * value;
  }

  // the new pivot, checked before it is taken: rounding must not turn into NaNs downstream
  const double pivot_squared = diagonal - squared_norm;
  const double min_pivot_squared = kMinRelativePivotSquared * diagonal;
  if (!std::isfinite(pivot_squared) || pivot_squared <= min_pivot_squared) {
    packed_.resize(offset);
    throw NumericalError("IncrementalCholesky::add_row: row " + std::to_string(n) + ": pivot^2 = "
                         + format_number(pivot_squared) + " (diagonal " + format_number(diagonal)
                         + " minus squared norm " + format_number(squared_norm) + "), expected > "
                         + format_number(min_pivot_squared) + " ("
                         + format_number(kMinRelativePivotSquared)
                         + " x diagonal): the matrix is not positive definite");
  }
  row[n] = std::sqrt(pivot_squared);
  ++size_;
}

Eigen::MatrixXd IncrementalCholesky::factor() const {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(size_, size_);
  for (int i = 0; i < size_; ++i) {
    const double* const row_i = packed_.data() + row_offset(i);
    for (int j = 0; j <= i; ++j) {
      L(i, j) = row_i[j];
    }
  }
  return L;
}

double IncrementalCholesky::at(int row, int col) const {
  assert(0 <= col && col <= row && row < size_);
  return packed_[row_offset(row) + static_cast<std::size_t>(col)];
}

Eigen::VectorXd IncrementalCholesky::solve_lower(const Eigen::Ref<const Eigen::VectorXd>& b) const {
  ITE_CHECK(b.size() == size_, "IncrementalCholesky::solve_lower: right-hand side of size "
                                   + std::to_string(b.size()) + ", expected "
                                   + std::to_string(size_));
  Eigen::VectorXd x(size_);
  for (int i = 0; i < size_; ++i) {
    const double* const row_i = packed_.data() + row_offset(i);
    const Eigen::Map<const Eigen::VectorXd> head_i(row_i, i);
    x(i) = (b(i) - head_i.dot(x.head(i))) / row_i[i];
  }
  return x;
}

Eigen::VectorXd IncrementalCholesky::solve(const Eigen::Ref<const Eigen::VectorXd>& b) const {
  ITE_CHECK(b.size() == size_, "IncrementalCholesky::solve: right-hand side of size "
                                   + std::to_string(b.size()) + ", expected "
                                   + std::to_string(size_));
  Eigen::VectorXd x = solve_lower(b);
  // back substitution Lᵀ x = z, row by row from the bottom
  for (int i = size_ - 1; i >= 0; --i) {
    const double* const row_i = packed_.data() + row_offset(i);
    x(i) /= row_i[i];
    const Eigen::Map<const Eigen::VectorXd> head_i(row_i, i);
    x.head(i) -= x(i) * head_i;
  }
  return x;
}

void IncrementalCholesky::solve_lower_in_place(Eigen::Ref<Eigen::MatrixXd> b) const {
  ITE_CHECK(b.rows() == size_, "IncrementalCholesky::solve_lower_in_place: right-hand sides have "
                                   + std::to_string(b.rows()) + " rows, expected "
                                   + std::to_string(size_));
  for (int i = 0; i < size_; ++i) {
    const double* const row_i = packed_.data() + row_offset(i);
    if (i > 0) {
      const Eigen::Map<const Eigen::RowVectorXd> head_i(row_i, i);
      b.row(i).noalias() -= head_i * b.topRows(i);
    }
    b.row(i) *= 1.0 / row_i[i];
  }
}

void IncrementalCholesky::solve_lower_rows_in_place(Eigen::Ref<Eigen::MatrixXd> b) const {
  ITE_CHECK(b.cols() == size_,
            "IncrementalCholesky::solve_lower_rows_in_place: right-hand sides "
            "have "
                + std::to_string(b.cols()) + " columns, expected " + std::to_string(size_));
  detail::solve_lower_rows({.packed_factor = packed_.data(),
                            .size = size_,
                            .b = b.data(),
                            .num_rows = b.rows(),
                            .b_stride = b.outerStride()},
                           detail::Isa::kAvx2);
}

namespace detail {

void solve_lower_rows(const LowerRowsSolveArgs& args, Isa isa) {
  std::ptrdiff_t first_row = 0;
#if defined(ITE_GP_HAVE_AVX2)
  if (isa == Isa::kAvx2 && avx2_available()) {
    first_row = solve_lower_rows_avx2(args);
  }
#else
  (void)isa;
#endif
  // column by column, each entry accumulated in a register in the documented order; the loop
  // over rows is innermost-but-one so that the compiler can vectorise it (two rows with SSE2)
  for (std::ptrdiff_t j = 0; j < args.size; ++j) {
    const double* const row_j = args.packed_factor + j * (j + 1) / 2;
    const double inverse_pivot = 1.0 / row_j[j];
    double* const column_j = args.b + j * args.b_stride;
    std::ptrdiff_t r = first_row;
#if defined(__SSE2__)
    for (; r + 2 <= args.num_rows; r += 2) {
      __m128d acc = _mm_loadu_pd(column_j + r);
      for (std::ptrdiff_t i = 0; i < j; ++i) {
        acc = _mm_sub_pd(
            acc, _mm_mul_pd(_mm_set1_pd(row_j[i]), _mm_loadu_pd(args.b + i * args.b_stride + r)));
      }
      _mm_storeu_pd(column_j + r, _mm_mul_pd(acc, _mm_set1_pd(inverse_pivot)));
    }
#endif
    for (; r < args.num_rows; ++r) {
      double acc = column_j[r];
      for (std::ptrdiff_t i = 0; i < j; ++i) {
        acc -= row_j[i] * args.b[i * args.b_stride + r];
      }
      column_j[r] = acc * inverse_pivot;
    }
  }
}

}  // namespace detail

}  // namespace ite::gp
