#include "ite/gp/kernel.hpp"

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/gp/simd.hpp"

namespace ite::gp {
namespace {

using detail::CrossCovarianceArgs;
using detail::KernelForm;
using detail::kExpMaxArgument;
using detail::kExpP0;
using detail::kExpP1;
using detail::kExpP2;
using detail::kExpQ0;
using detail::kExpQ1;
using detail::kExpQ2;
using detail::kExpQ3;
using detail::kLn2High;
using detail::kLn2Low;
using detail::kLog2e;
using detail::kRoundShift;

constexpr double kSqrt5 = 2.23606797749978969641;

void validate_positive(std::string_view kernel_name, std::string_view field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw ConfigError(std::string(kernel_name) + ": " + std::string(field) + " = "
                      + format_number(value) + ", expected a finite value > 0");
  }
}

// e^(−s): see simd.hpp; the operations and their order match the SSE2 and AVX2 versions
double exp_negative(double s) {
  if (!(s <= kExpMaxArgument)) {
    return std::isnan(s) ? s : 0.0;
  }
  const double x = 0.0 - s;
  const double shifted = x * kLog2e + kRoundShift;
  const double k = shifted - kRoundShift;
  const double r = (x - k * kLn2High) - k * kLn2Low;
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double p = r * ((kExpP0 * r4 + kExpP1 * r2) + kExpP2);
  const double q = (kExpQ0 * r2 + kExpQ1) * r4 + (kExpQ2 * r2 + kExpQ3);
  return std::ldexp(1.0 + 2.0 * (p / (q - p)), static_cast<int>(k));
}

double covariance_of(KernelForm form,
                     double squared_distance,
                     double scale,
                     double signal_variance) {
  if (form == KernelForm::kMatern52) {
    const double s = std::sqrt(scale * squared_distance);
    // 0 beyond the cut-off, also for an infinite distance (the formula would give ∞ · 0)
    if (s > kExpMaxArgument) {
      return 0.0;
    }
    const double polynomial = (1.0 + s) + s * s * (1.0 / 3.0);
    return signal_variance * (polynomial * exp_negative(s));
  }
  return signal_variance * exp_negative(scale * squared_distance);
}

#if defined(__SSE2__)
// the same computations on two doubles at once (SSE2 is part of x86-64)
__m128d broadcast(double value) {
  return _mm_set1_pd(value);
}

__m128d exp_negative(__m128d s) {
  const __m128d shift = broadcast(kRoundShift);
  const __m128d too_far = _mm_cmpgt_pd(s, broadcast(kExpMaxArgument));
  // min(max, s) returns s when s is NaN, so NaN propagates
  const __m128d x = _mm_sub_pd(_mm_setzero_pd(), _mm_min_pd(broadcast(kExpMaxArgument), s));
  const __m128d shifted = _mm_add_pd(_mm_mul_pd(x, broadcast(kLog2e)), shift);
  const __m128d k = _mm_sub_pd(shifted, shift);
  const __m128d r = _mm_sub_pd(_mm_sub_pd(x, _mm_mul_pd(k, broadcast(kLn2High))),
                               _mm_mul_pd(k, broadcast(kLn2Low)));
  const __m128d r2 = _mm_mul_pd(r, r);
  const __m128d r4 = _mm_mul_pd(r2, r2);
  const __m128d p = _mm_mul_pd(r, _mm_add_pd(_mm_add_pd(_mm_mul_pd(broadcast(kExpP0), r4),
                                                        _mm_mul_pd(broadcast(kExpP1), r2)),
                                             broadcast(kExpP2)));
  const __m128d q =
      _mm_add_pd(_mm_mul_pd(_mm_add_pd(_mm_mul_pd(broadcast(kExpQ0), r2), broadcast(kExpQ1)), r4),
                 _mm_add_pd(_mm_mul_pd(broadcast(kExpQ2), r2), broadcast(kExpQ3)));
  const __m128d e_r =
      _mm_add_pd(broadcast(1.0), _mm_mul_pd(broadcast(2.0), _mm_div_pd(p, _mm_sub_pd(q, p))));
  // 2^k from the integer k held in the low mantissa bits of `shifted`
  const __m128i k_int = _mm_sub_epi64(_mm_castpd_si128(shifted), _mm_castpd_si128(shift));
  const __m128i two_k = _mm_slli_epi64(_mm_add_epi64(k_int, _mm_set1_epi64x(1023)), 52);
  return _mm_andnot_pd(too_far, _mm_mul_pd(e_r, _mm_castsi128_pd(two_k)));
}

__m128d covariance_of(KernelForm form,
                      __m128d squared_distance,
                      double scale,
                      double signal_variance) {
  if (form == KernelForm::kMatern52) {
    const __m128d s = _mm_sqrt_pd(_mm_mul_pd(broadcast(scale), squared_distance));
    const __m128d too_far = _mm_cmpgt_pd(s, broadcast(kExpMaxArgument));
    const __m128d polynomial = _mm_add_pd(_mm_add_pd(broadcast(1.0), s),
                                          _mm_mul_pd(_mm_mul_pd(s, s), broadcast(1.0 / 3.0)));
    return _mm_andnot_pd(
        too_far, _mm_mul_pd(broadcast(signal_variance), _mm_mul_pd(polynomial, exp_negative(s))));
  }
  return _mm_mul_pd(broadcast(signal_variance),
                    exp_negative(_mm_mul_pd(broadcast(scale), squared_distance)));
}
#endif

// rows [first_row, num_rows) of out(i, j) = k(a_i, b_j): the squared distance of a pair of rows is
// accumulated in registers and turned into a covariance straight away. `kDim` > 0 fixes the
// dimension at compile time (unrolled coordinate loop); 0 means args.dim.
template <int kDim>
void fill_baseline(const CrossCovarianceArgs& args, std::ptrdiff_t first_row) {
  const std::ptrdiff_t dim = kDim > 0 ? kDim : args.dim;
  for (std::ptrdiff_t j = 0; j < args.num_columns; ++j) {
    double* const column = args.out + j * args.out_stride;
    std::ptrdiff_t i = first_row;
#if defined(__SSE2__)
    for (; i + 2 <= args.num_rows; i += 2) {
      __m128d squared_distance = _mm_setzero_pd();
      for (std::ptrdiff_t k = 0; k < dim; ++k) {
        const __m128d difference = _mm_sub_pd(_mm_loadu_pd(args.a + k * args.a_stride + i),
                                              broadcast(args.b[j + k * args.b_stride]));
        squared_distance = _mm_add_pd(squared_distance, _mm_mul_pd(difference, difference));
      }
      _mm_storeu_pd(column + i,
                    covariance_of(args.form, squared_distance, args.scale, args.signal_variance));
    }
#endif
    for (; i < args.num_rows; ++i) {
      double squared_distance = 0.0;
      for (std::ptrdiff_t k = 0; k < dim; ++k) {
        const double difference = args.a[k * args.a_stride + i] - args.b[j + k * args.b_stride];
        squared_distance += difference * difference;
      }
      column[i] = covariance_of(args.form, squared_distance, args.scale, args.signal_variance);
    }
  }
}

CrossCovarianceArgs args_of(const Kernel& kernel,
                            const Eigen::Ref<const Eigen::MatrixXd>& a,
                            const Eigen::Ref<const Eigen::MatrixXd>& b,
                            Eigen::Ref<Eigen::MatrixXd>& out) {
  CrossCovarianceArgs args{.a = a.data(),
                           .num_rows = a.rows(),
                           .a_stride = a.outerStride(),
                           .dim = a.cols(),
                           .b = b.data(),
                           .num_columns = b.rows(),
                           .b_stride = b.outerStride(),
                           .out = out.data(),
                           .out_stride = out.outerStride()};
  std::visit(
      [&args](const auto& k) {
        using K = std::decay_t<decltype(k)>;
        const double squared_length = k.length_scale * k.length_scale;
        if constexpr (std::is_same_v<K, Matern52>) {
          args.form = KernelForm::kMatern52;
          args.scale = 5.0 / squared_length;  // s = √(scale r²) = √5 r / ℓ
        } else {
          static_assert(std::is_same_v<K, SquaredExponential>, "a kernel without a batched form");
          args.form = KernelForm::kSquaredExponential;
          args.scale = 0.5 / squared_length;
        }
        args.signal_variance = k.signal_variance;
      },
      kernel);
  return args;
}

void check_shapes(const char* function,
                  const Eigen::Ref<const Eigen::MatrixXd>& a,
                  const Eigen::Ref<const Eigen::MatrixXd>& b,
                  const Eigen::Ref<const Eigen::MatrixXd>& out) {
  ITE_CHECK(a.cols() == b.cols(), std::string(function) + ": points of dimension "
                                      + std::to_string(a.cols()) + " and "
                                      + std::to_string(b.cols()) + ", expected equal");
  ITE_CHECK(out.rows() == a.rows() && out.cols() == b.rows(),
            std::string(function) + ": output is " + std::to_string(out.rows()) + " x "
                + std::to_string(out.cols()) + ", expected " + std::to_string(a.rows()) + " x "
                + std::to_string(b.rows()));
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
  check_shapes("gp::squared_distances", a, b, out);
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
  check_shapes("gp::cross_covariance", a, b, out);
  detail::fill_cross_covariance(args_of(kernel, a, b, out), detail::Isa::kAvx2);
}

namespace detail {

bool avx2_available() {
#if defined(ITE_GP_HAVE_AVX2)
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

void fill_cross_covariance(const CrossCovarianceArgs& args, Isa isa) {
  std::ptrdiff_t first_row = 0;
#if defined(ITE_GP_HAVE_AVX2)
  if (isa == Isa::kAvx2 && avx2_available()) {
    first_row = fill_cross_covariance_avx2(args);
  }
#else
  (void)isa;
#endif
  // the dimensions of the paper's descriptors (2-D arm, 6-D hexapod)
  switch (args.dim) {
    case 2:
      fill_baseline<2>(args, first_row);
      break;
    case 6:
      fill_baseline<6>(args, first_row);
      break;
    default:
      fill_baseline<0>(args, first_row);
      break;
  }
}

}  // namespace detail

Eigen::MatrixXd cross_covariance(const Kernel& kernel,
                                 const Eigen::Ref<const Eigen::MatrixXd>& a,
                                 const Eigen::Ref<const Eigen::MatrixXd>& b) {
  Eigen::MatrixXd out(a.rows(), b.rows());
  cross_covariance(kernel, a, b, out);
  return out;
}

}  // namespace ite::gp
