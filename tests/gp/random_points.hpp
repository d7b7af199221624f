#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace ite::gp::test_util {

/// Uniform doubles in [0, 1) from a fixed-seed mt19937_64, with our own transform (53 random bits),
/// so the test data are the same on every standard library.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}

  double next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  double next(double low, double high) { return low + (high - low) * next(); }

  /// @returns rows × cols, entries uniform in [low, high)
  Eigen::MatrixXd matrix(Eigen::Index rows, Eigen::Index cols, double low, double high) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) {
        m(i, j) = next(low, high);
      }
    }
    return m;
  }

  Eigen::VectorXd vector(Eigen::Index size, double low, double high) {
    return matrix(size, 1, low, high);
  }

  /// @returns a uniformly random permutation of 0..size−1 (Fisher–Yates)
  std::vector<int> permutation(int size) {
    std::vector<int> p(static_cast<std::size_t>(size));
    for (int i = 0; i < size; ++i) {
      p[static_cast<std::size_t>(i)] = i;
    }
    for (int i = size - 1; i > 0; --i) {
      const auto j = static_cast<int>(next() * (i + 1));
      std::swap(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(j)]);
    }
    return p;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace ite::gp::test_util
