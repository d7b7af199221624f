#include "ite/gp/kernel.hpp"

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <string>
#include <string_view>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/gp/format.hpp"

namespace ite::gp {
namespace {

constexpr double kSqrt5 = 2.23606797749978969641;

void validate_positive(std::string_view kernel_name, std::string_view field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw ConfigError(std::string(kernel_name) + ": " + std::string(field) + " = "
                      + detail::format_number(value) + ", expected a finite value > 0");
  }
}

// e^(−s) for s ≥ 0, to within a few ulps of std::exp (Cephes' Padé form on the reduced range):
// s = k ln 2 − r with k = round(s / ln 2) and |r| ≤ ln 2 / 2, e^(−s) = 2^(−k) e^(−r).
// Arguments above kExpMaxArgument give 0 (the true value is below 1e-307); NaN stays NaN.
constexpr double kExpMaxArgument = 708.0;
constexpr double kLog2e = 1.4426950408889634074;
constexpr double kLn2High = 6.93145751953125e-1;  // ln 2 split in two for an exact k ln 2
constexpr double kLn2Low = 1.42860682030941723212e-6;
constexpr double kRoundShift = 0x1.8p52;  // x + 1.5·2^52 − 1.5·2^52 rounds x to an integer
constexpr double kPade[7] = {1.26177193074810590878e-4, 3.02994407707441961300e-2,
                             9.99999999999999999910e-1, 3.00198505138664455042e-6,
                             2.52448340349684104192e-3, 2.27265548208155028766e-1,
                             2.00000000000000000009e0};

double exp_negative(double s) {
  if (!(s <= kExpMaxArgument)) {
    return std::isnan(s) ? s : 0.0;
  }
  const double x = -s;
  const double shifted = x * kLog2e + kRoundShift;
  const double k = shifted - kRoundShift;
  const double r = (x - k * kLn2High) - k * kLn2Low;
  const double r2 = r * r;
  const double p = r * ((kPade[0] * r2 + kPade[1]) * r2 + kPade[2]);
  const double q = ((kPade[3] * r2 + kPade[4]) * r2 + kPade[5]) * r2 + kPade[6];
  return std::ldexp(1.0 + 2.0 * p / (q - p), static_cast<int>(k));
}

#if defined(__SSE2__)
// the same computation on two doubles at once (SSE2 is part of x86-64)
__m128d exp_negative(__m128d s) {
  const __m128d shift = _mm_set1_pd(kRoundShift);
  const __m128d too_far = _mm_cmpgt_pd(s, _mm_set1_pd(kExpMaxArgument));
  // min(max, s) returns s when s is NaN, so NaN propagates
  const __m128d x = _mm_sub_pd(_mm_setzero_pd(), _mm_min_pd(_mm_set1_pd(kExpMaxArgument), s));
  const __m128d shifted = _mm_add_pd(_mm_mul_pd(x, _mm_set1_pd(kLog2e)), shift);
  const __m128d k = _mm_sub_pd(shifted, shift);
  const __m128d r = _mm_sub_pd(_mm_sub_pd(x, _mm_mul_pd(k, _mm_set1_pd(kLn2High))),
                               _mm_mul_pd(k, _mm_set1_pd(kLn2Low)));
  const __m128d r2 = _mm_mul_pd(r, r);
  const __m128d r4 = _mm_mul_pd(r2, r2);
  const __m128d p = _mm_mul_pd(r, _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_set1_pd(kPade[0]), r4),
                                                        _mm_mul_pd(_mm_set1_pd(kPade[1]), r2)),
                                             _mm_set1_pd(kPade[2])));
  const __m128d q = _mm_add_pd(
      _mm_mul_pd(_mm_add_pd(_mm_mul_pd(_mm_set1_pd(kPade[3]), r2), _mm_set1_pd(kPade[4])), r4),
      _mm_add_pd(_mm_mul_pd(_mm_set1_pd(kPade[5]), r2), _mm_set1_pd(kPade[6])));
  const __m128d e_r =
      _mm_add_pd(_mm_set1_pd(1.0), _mm_mul_pd(_mm_set1_pd(2.0), _mm_div_pd(p, _mm_sub_pd(q, p))));
  // 2^k from the integer k held in the low mantissa bits of `shifted`
  const __m128i k_int = _mm_sub_epi64(_mm_castpd_si128(shifted), _mm_castpd_si128(shift));
  const __m128i two_k = _mm_slli_epi64(_mm_add_epi64(k_int, _mm_set1_epi64x(1023)), 52);
  return _mm_andnot_pd(too_far, _mm_mul_pd(e_r, _mm_castsi128_pd(two_k)));
}
#endif

// k as a function of r², in the scalar and (with SSE2) the two-wide form
struct Matern52Op {
  double scale{0.0};  // 5 / ℓ², so that s = √(scale r²) = √5 r / ℓ
  double signal_variance{0.0};

  // beyond kExpMaxArgument the value is 0 (also for an infinite distance, where the polynomial
  // would be ∞ · 0)
  [[nodiscard]] double operator()(double squared_distance) const {
    const double s = std::sqrt(scale * squared_distance);
    if (s > kExpMaxArgument) {
      return 0.0;
    }
    return signal_variance * (1.0 + s + s * s * (1.0 / 3.0)) * exp_negative(s);
  }

#if defined(__SSE2__)
  [[nodiscard]] __m128d operator()(__m128d squared_distance) const {
    const __m128d s = _mm_sqrt_pd(_mm_mul_pd(_mm_set1_pd(scale), squared_distance));
    const __m128d too_far = _mm_cmpgt_pd(s, _mm_set1_pd(kExpMaxArgument));
    const __m128d polynomial = _mm_add_pd(_mm_add_pd(_mm_set1_pd(1.0), s),
                                          _mm_mul_pd(_mm_mul_pd(s, s), _mm_set1_pd(1.0 / 3.0)));
    return _mm_andnot_pd(
        too_far, _mm_mul_pd(_mm_set1_pd(signal_variance), _mm_mul_pd(polynomial, exp_negative(s))));
  }
#endif
};

struct SquaredExponentialOp {
  double scale{0.0};  // 1 / (2ℓ²)
  double signal_variance{0.0};

  [[nodiscard]] double operator()(double squared_distance) const {
    return signal_variance * exp_negative(scale * squared_distance);
  }

#if defined(__SSE2__)
  [[nodiscard]] __m128d operator()(__m128d squared_distance) const {
    return _mm_mul_pd(_mm_set1_pd(signal_variance),
                      exp_negative(_mm_mul_pd(_mm_set1_pd(scale), squared_distance)));
  }
#endif
};

Matern52Op op_of(const Matern52& kernel) {
  return {.scale = 5.0 / (kernel.length_scale * kernel.length_scale),
          .signal_variance = kernel.signal_variance};
}

SquaredExponentialOp op_of(const SquaredExponential& kernel) {
  return {.scale = 0.5 / (kernel.length_scale * kernel.length_scale),
          .signal_variance = kernel.signal_variance};
}

// out(i, j) = op(‖a_i − b_j‖²), one pass per output column: the squared distance of a pair of
// rows is accumulated in registers and turned into a covariance straight away. `kDim` > 0 fixes
// the dimension at compile time (fully unrolled coordinate loop); 0 means `a.cols()`.
template <int kDim, typename Op>
void fill_cross_covariance(const Op& op,
                           const Eigen::Ref<const Eigen::MatrixXd>& a,
                           const Eigen::Ref<const Eigen::MatrixXd>& b,
                           Eigen::Ref<Eigen::MatrixXd> out) {
  const Eigen::Index num_rows = a.rows();
  const Eigen::Index dim = kDim > 0 ? kDim : a.cols();
  const double* const a_data = a.data();
  const Eigen::Index a_stride = a.outerStride();
  for (Eigen::Index j = 0; j < b.rows(); ++j) {
    double* const column = out.col(j).data();
    Eigen::Index i = 0;
#if defined(__SSE2__)
    for (; i + 2 <= num_rows; i += 2) {
      __m128d squared_distance = _mm_setzero_pd();
      for (Eigen::Index k = 0; k < dim; ++k) {
        const __m128d difference =
            _mm_sub_pd(_mm_loadu_pd(a_data + k * a_stride + i), _mm_set1_pd(b(j, k)));
        squared_distance = _mm_add_pd(squared_distance, _mm_mul_pd(difference, difference));
      }
      _mm_storeu_pd(column + i, op(squared_distance));
    }
#endif
    for (; i < num_rows; ++i) {
      double squared_distance = 0.0;
      for (Eigen::Index k = 0; k < dim; ++k) {
        const double difference = a_data[k * a_stride + i] - b(j, k);
        squared_distance += difference * difference;
      }
      column[i] = op(squared_distance);
    }
  }
}

template <typename Op>
void fill_cross_covariance(const Op& op,
                           const Eigen::Ref<const Eigen::MatrixXd>& a,
                           const Eigen::Ref<const Eigen::MatrixXd>& b,
                           Eigen::Ref<Eigen::MatrixXd> out) {
  // the dimensions of the paper's descriptors (2-D arm, 6-D hexapod) and their neighbours
  switch (a.cols()) {
    case 2:
      fill_cross_covariance<2>(op, a, b, out);
      break;
    case 6:
      fill_cross_covariance<6>(op, a, b, out);
      break;
    default:
      fill_cross_covariance<0>(op, a, b, out);
      break;
  }
}

}  // namespace

void Matern52::validate() const {
  validate_positive("gp::Matern52", "length_scale", length_scale);
  validate_positive("gp::Matern52", "signal_variance", signal_variance);
}

double Matern52::value(double squared_distance) const {
  const double s = kSqrt5 * std::sqrt(squared_distance) / length_scale;
  if (std::isinf(s)) {
    return 0.0;  // the limit; the formula would give ∞ · 0
  }
  return signal_variance * (1.0 + s + s * s / 3.0) * std::exp(-s);
}

double Matern52::gradient_factor(double squared_distance) const {
  const double s = kSqrt5 * std::sqrt(squared_distance) / length_scale;
  if (std::isinf(s)) {
    return 0.0;
  }
  return -signal_variance * 5.0 / (3.0 * length_scale * length_scale) * (1.0 + s) * std::exp(-s);
}

void SquaredExponential::validate() const {
  validate_positive("gp::SquaredExponential", "length_scale", length_scale);
  validate_positive("gp::SquaredExponential", "signal_variance", signal_variance);
}

double SquaredExponential::value(double squared_distance) const {
  return signal_variance * std::exp(-0.5 * squared_distance / (length_scale * length_scale));
}

double SquaredExponential::gradient_factor(double squared_distance) const {
  return -value(squared_distance) / (length_scale * length_scale);
}

void validate(const Kernel& kernel) {
  std::visit([](const auto& k) { k.validate(); }, kernel);
}

double prior_variance(const Kernel& kernel) {
  return std::visit([](const auto& k) { return k.signal_variance; }, kernel);
}

double covariance(const Kernel& kernel,
                  const Eigen::Ref<const Eigen::VectorXd>& a,
                  const Eigen::Ref<const Eigen::VectorXd>& b) {
  ITE_CHECK(a.size() == b.size(), "gp::covariance: points of size " + std::to_string(a.size())
                                      + " and " + std::to_string(b.size()) + ", expected equal");
  const double squared_distance = (a - b).squaredNorm();
  return std::visit([squared_distance](const auto& k) { return k.value(squared_distance); },
                    kernel);
}

Eigen::VectorXd covariance_gradient(const Kernel& kernel,
                                    const Eigen::Ref<const Eigen::VectorXd>& a,
                                    const Eigen::Ref<const Eigen::VectorXd>& b) {
  ITE_CHECK(a.size() == b.size(), "gp::covariance_gradient: points of size "
                                      + std::to_string(a.size()) + " and "
                                      + std::to_string(b.size()) + ", expected equal");
  const Eigen::VectorXd difference = a - b;
  const double squared_distance = difference.squaredNorm();
  const double factor = std::visit(
      [squared_distance](const auto& k) { return k.gradient_factor(squared_distance); }, kernel);
  return factor * difference;
}

void squared_distances(const Eigen::Ref<const Eigen::MatrixXd>& a,
                       const Eigen::Ref<const Eigen::MatrixXd>& b,
                       Eigen::Ref<Eigen::MatrixXd> out) {
  ITE_CHECK(a.cols() == b.cols(), "gp::squared_distances: points of dimension "
                                      + std::to_string(a.cols()) + " and "
                                      + std::to_string(b.cols()) + ", expected equal");
  ITE_CHECK(out.rows() == a.rows() && out.cols() == b.rows(),
            "gp::squared_distances: output is " + std::to_string(out.rows()) + " x "
                + std::to_string(out.cols()) + ", expected " + std::to_string(a.rows()) + " x "
                + std::to_string(b.rows()));
  // column j = distances to b_j, accumulated one coordinate at a time over contiguous columns
  out.setZero();
  for (Eigen::Index j = 0; j < b.rows(); ++j) {
    for (Eigen::Index k = 0; k < a.cols(); ++k) {
      out.col(j).array() += (a.col(k).array() - b(j, k)).square();
    }
  }
}

void cross_covariance(const Kernel& kernel,
                      const Eigen::Ref<const Eigen::MatrixXd>& a,
                      const Eigen::Ref<const Eigen::MatrixXd>& b,
                      Eigen::Ref<Eigen::MatrixXd> out) {
  ITE_CHECK(a.cols() == b.cols(), "gp::cross_covariance: points of dimension "
                                      + std::to_string(a.cols()) + " and "
                                      + std::to_string(b.cols()) + ", expected equal");
  ITE_CHECK(out.rows() == a.rows() && out.cols() == b.rows(),
            "gp::cross_covariance: output is " + std::to_string(out.rows()) + " x "
                + std::to_string(out.cols()) + ", expected " + std::to_string(a.rows()) + " x "
                + std::to_string(b.rows()));
  std::visit([&](const auto& k) { fill_cross_covariance(op_of(k), a, b, out); }, kernel);
}

Eigen::MatrixXd cross_covariance(const Kernel& kernel,
                                 const Eigen::Ref<const Eigen::MatrixXd>& a,
                                 const Eigen::Ref<const Eigen::MatrixXd>& b) {
  Eigen::MatrixXd out(a.rows(), b.rows());
  cross_covariance(kernel, a, b, out);
  return out;
}

}  // namespace ite::gp
