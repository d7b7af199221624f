#pragma once

#include <variant>

#include <Eigen/Core>

namespace ite::gp {

/// Matérn 5/2 covariance, the kernel of M-BOA (Cully et al. 2015, Methods, "M-BOA"):
/// k(r) = σ_f² (1 + √5 r/ℓ + 5r²/(3ℓ²)) exp(−√5 r/ℓ), with r = ‖x − x'‖ (Euclidean).
struct Matern52 {
  double length_scale{0.4};     ///< ℓ, in the units of the input space (descriptor units); > 0
  double signal_variance{1.0};  ///< σ_f² = k(x, x), in squared performance units; > 0

  /// @throws ite::ConfigError naming the field, its value and the constraint (finite, > 0)
  void validate() const;

  /// @param squared_distance r² = ‖x − x'‖² ≥ 0
  /// @returns k(x, x')
  [[nodiscard]] double value(double squared_distance) const;

  /// The factor g(r²) with ∂k(x, x')/∂x = g(r²) (x − x') (Matérn 5/2 is differentiable at r = 0).
  /// @param squared_distance r² = ‖x − x'‖² ≥ 0
  /// @returns g(r²) = −σ_f² 5/(3ℓ²) (1 + √5 r/ℓ) exp(−√5 r/ℓ)
  [[nodiscard]] double gradient_factor(double squared_distance) const;
};

/// Squared-exponential covariance k(r) = σ_f² exp(−r²/(2ℓ²)), with r = ‖x − x'‖.
struct SquaredExponential {
  double length_scale{0.4};     ///< ℓ, in the units of the input space; > 0
  double signal_variance{1.0};  ///< σ_f² = k(x, x); > 0

  /// @throws ite::ConfigError naming the field, its value and the constraint (finite, > 0)
  void validate() const;

  /// @param squared_distance r² = ‖x − x'‖² ≥ 0
  /// @returns k(x, x')
  [[nodiscard]] double value(double squared_distance) const;

  /// @param squared_distance r² = ‖x − x'‖² ≥ 0
  /// @returns g(r²) with ∂k(x, x')/∂x = g(r²) (x − x'), i.e. −k/ℓ²
  [[nodiscard]] double gradient_factor(double squared_distance) const;
};

/// The closed, configuration-chosen set of kernels. Both are stationary: k depends on ‖x − x'‖
/// only.
using Kernel = std::variant<Matern52, SquaredExponential>;

/// @param kernel the kernel to check
/// @throws ite::ConfigError if the active kernel's parameters are invalid (see its `validate()`)
void validate(const Kernel& kernel);

/// k(x, x) for every x (the kernels are stationary): the signal variance σ_f².
/// @param kernel the covariance function
/// @returns σ_f², in squared performance units
[[nodiscard]] double prior_variance(const Kernel& kernel);

/// @param kernel the covariance function
/// @param a a point, size d
/// @param b a point, size d
/// @returns k(a, b)
/// @throws std::invalid_argument if the sizes differ
[[nodiscard]] double covariance(const Kernel& kernel,
                                const Eigen::Ref<const Eigen::VectorXd>& a,
                                const Eigen::Ref<const Eigen::VectorXd>& b);

/// The gradient of k(a, b) with respect to its first argument.
/// @param kernel the covariance function
/// @param a the point at which to differentiate, size d
/// @param b the other point, size d
/// @returns ∂k(a, b)/∂a, size d
/// @throws std::invalid_argument if the sizes differ
[[nodiscard]] Eigen::VectorXd covariance_gradient(const Kernel& kernel,
                                                  const Eigen::Ref<const Eigen::VectorXd>& a,
                                                  const Eigen::Ref<const Eigen::VectorXd>& b);

/// Squared Euclidean distances between the rows of `a` and the rows of `b`, computed from the
/// coordinate differences (exact up to rounding even far from the origin; no ‖a‖² + ‖b‖² − 2abᵀ
/// cancellation). Vectorised over the rows of `a`; does not allocate.
/// @param a query points, m × d (one point per row)
/// @param b reference points, n × d (one point per row)
/// @param out m × n, out(i, j) = ‖a_i − b_j‖²
/// @throws std::invalid_argument if the column counts differ or `out` is not m × n
void squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& a,
                       const Eigen::Ref<const Eigen::MatrixXd>& b,
                       Eigen::Ref<Eigen::MatrixXd> out);

/// Cross-covariance between two point sets, e.g. the 15,625 map entries and the observations.
/// Squared distances come from coordinate differences (as in `squared_distances`) and are turned
/// into covariances in the same pass, four rows at a time with AVX2 when the processor has it,
/// else two at a time with SSE2 (scalar code on other architectures). All paths perform the same
/// IEEE operations in the same order, so the result does not depend on the machine; e^−s is an own
/// implementation within 2 ulps of the exact value. Entries whose exponent s (√5 r/ℓ or r²/(2ℓ²))
/// exceeds 708 are 0 (the true value is below 1e-300 σ_f²); NaN coordinates give NaN entries.
/// Does not allocate.
/// @param kernel the covariance function
/// @param a query points, m × d (one point per row)
/// @param b reference points, n × d (one point per row)
/// @param out m × n, out(i, j) = k(a_i, b_j)
/// @throws std::invalid_argument if the column counts differ or `out` is not m × n
void cross_covariance(const Kernel& kernel,
                      const Eigen::Ref<const Eigen::MatrixXd>& a,
                      const Eigen::Ref<const Eigen::MatrixXd>& b,
                      Eigen::Ref<Eigen::MatrixXd> out);

/// Allocating convenience form of `cross_covariance` (same parameters and exceptions).
/// @returns the m × n matrix k(a_i, b_j)
[[nodiscard]] Eigen::MatrixXd cross_covariance(const Kernel& kernel,
                                               const Eigen::Ref<const Eigen::MatrixXd>& a,
                                               const Eigen::Ref<const Eigen::MatrixXd>& b);

}  // namespace ite::gp
