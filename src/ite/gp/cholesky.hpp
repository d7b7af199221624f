#pragma once

#include <vector>

#include <Eigen/Core>

namespace ite::gp {

/// Cholesky factor L (lower triangular, A = L Lᵀ) of a symmetric positive-definite matrix A that
/// grows by one row and column at a time, as the GP's K + σ_n² I does with each observation.
/// Appending row n costs O(n²): one forward substitution L l = a and the new pivot
/// √(a_nn − ‖l‖²). Every pivot is checked; a failed append throws and leaves the factor unchanged.
///
/// L is stored packed by rows (row i holds L(i, 0..i)) in a std::vector: an append copies the
/// factor only when the reserved capacity is exceeded, and the capacity then grows geometrically.
class IncrementalCholesky {
 public:
  /// A new pivot² (a_nn − ‖l‖²) must exceed this fraction of the new diagonal entry a_nn: below
  /// it the factor would have lost about 12 of its 16 significant digits (e.g. an exact duplicate
  /// point without noise gives a pivot² of rounding size, ~1e-16 a_nn, or a negative one).
  static constexpr double kMinRelativePivotSquared = 1e-12;

  IncrementalCholesky() = default;

  /// @param capacity number of rows to reserve storage for (e.g. the maximum number of trials)
  /// @throws std::invalid_argument if `capacity` < 0
  explicit IncrementalCholesky(int capacity);

  /// Reserves storage for `capacity` rows; never shrinks.
  /// @throws std::invalid_argument if `capacity` < 0
  void reserve(int capacity);

  /// Appends a row and column to A.
  /// @param cross A(n, 0..n−1), the new row left of the diagonal, size `size()`
  /// @param diagonal A(n, n), e.g. k(x_n, x_n) + σ_n²
  /// @throws std::invalid_argument if `cross` has the wrong size
  /// @throws ite::NumericalError if `cross` or `diagonal` is not finite, or if the new pivot² is
  ///         not finite or ≤ kMinRelativePivotSquared × diagonal (A is then not numerically
  ///         positive definite); the message names the row index and the values. The factor is
  ///         left unchanged.
  void add_row(const Eigen::Ref<const Eigen::VectorXd>& cross, double diagonal);

  /// Removes every row; keeps the reserved storage.
  void clear() {
    packed_.clear();
    size_ = 0;
  }

  /// @returns n, the number of rows of A (and L)
  [[nodiscard]] int size() const { return size_; }

  /// @returns the number of rows that fit in the storage reserved so far (≥ `size()`)
  [[nodiscard]] int capacity() const;

  /// @returns L as a dense n × n lower-triangular matrix (zeros above the diagonal); a copy
  [[nodiscard]] Eigen::MatrixXd factor() const;

  /// @returns L(row, col) for 0 ≤ col ≤ row < n (no bounds check beyond an assert)
  [[nodiscard]] double at(int row, int col) const;

  /// @param b right-hand side, size n
  /// @returns L⁻¹ b (forward substitution), size n
  /// @throws std::invalid_argument if `b` has the wrong size
  [[nodiscard]] Eigen::VectorXd solve_lower(const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// @param b right-hand side, size n
  /// @returns A⁻¹ b = (L Lᵀ)⁻¹ b, size n
  /// @throws std::invalid_argument if `b` has the wrong size
  [[nodiscard]] Eigen::VectorXd solve(const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// Batched forward substitution with one right-hand side per column: B ← L⁻¹ B.
  /// @param b n × m, overwritten
  /// @throws std::invalid_argument if `b` does not have n rows
  void solve_lower_in_place(Eigen::Ref<Eigen::MatrixXd> b) const;

  /// Batched forward substitution with one right-hand side per row: B ← B L⁻ᵀ, i.e. every row
  /// bᵢᵀ becomes (L⁻¹ bᵢ)ᵀ. This is the layout of a cross-covariance block with one query point
  /// per row; the rows are vectorised (AVX2 when available, else SSE2), each entry computed as
  /// (b − Σᵢ L(j,i) wᵢ, summed in order) · (1 / L(j,j)) on every path, so the result does not
  /// depend on the machine.
  /// @param b m × n, overwritten
  /// @throws std::invalid_argument if `b` does not have n columns
  void solve_lower_rows_in_place(Eigen::Ref<Eigen::MatrixXd> b) const;

 private:
  // start of row i in packed_
  [[nodiscard]] static std::size_t row_offset(int row) {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(row + 1) / 2;
  }

  std::vector<double> packed_;  // rows of L, row i = L(i, 0..i)
  int size_{0};
};

}  // namespace ite::gp
