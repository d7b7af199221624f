// The AVX2 cross-covariance, four doubles at a time. Compiled with -mavx2 (never with -mfma:
// fused multiply-adds would change the rounding). It includes no standard or Eigen header, only
// the intrinsics and constants, so that no inline function compiled for AVX2 can leak into the
// rest of the program; it runs only after avx2_available() said yes.

#include <immintrin.h>

#include "ite/gp/simd.hpp"

namespace ite::gp::detail {
namespace {

__m256d broadcast(double value) {
  return _mm256_set1_pd(value);
}

// the same operations, in the same order, as exp_negative(double) in kernel.cpp
__m256d exp_negative(__m256d s) {
  const __m256d shift = broadcast(kRoundShift);
  const __m256d too_far = _mm256_cmp_pd(s, broadcast(kExpMaxArgument), _CMP_GT_OQ);
  // min(max, s) returns s when s is NaN, so NaN propagates
  const __m256d x =
      _mm256_sub_pd(_mm256_setzero_pd(), _mm256_min_pd(broadcast(kExpMaxArgument), s));
  const __m256d shifted = _mm256_add_pd(_mm256_mul_pd(x, broadcast(kLog2e)), shift);
  const __m256d k = _mm256_sub_pd(shifted, shift);
  const __m256d r = _mm256_sub_pd(_mm256_sub_pd(x, _mm256_mul_pd(k, broadcast(kLn2High))),
                                  _mm256_mul_pd(k, broadcast(kLn2Low)));
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d r4 = _mm256_mul_pd(r2, r2);
  const __m256d p =
      _mm256_mul_pd(r, _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(broadcast(kExpP0), r4),
                                                   _mm256_mul_pd(broadcast(kExpP1), r2)),
                                     broadcast(kExpP2)));
  const __m256d q = _mm256_add_pd(
      _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(broadcast(kExpQ0), r2), broadcast(kExpQ1)), r4),
      _mm256_add_pd(_mm256_mul_pd(broadcast(kExpQ2), r2), broadcast(kExpQ3)));
  const __m256d e_r = _mm256_add_pd(
      broadcast(1.0), _mm256_mul_pd(broadcast(2.0), _mm256_div_pd(p, _mm256_sub_pd(q, p))));
  // 2^k from the integer k held in the low mantissa bits of `shifted`
  const __m256i k_int = _mm256_sub_epi64(_mm256_castpd_si256(shifted), _mm256_castpd_si256(shift));
  const __m256i two_k = _mm256_slli_epi64(_mm256_add_epi64(k_int, _mm256_set1_epi64x(1023)), 52);
  return _mm256_andnot_pd(too_far, _mm256_mul_pd(e_r, _mm256_castsi256_pd(two_k)));
}

template <KernelForm kForm>
__m256d covariance_of(__m256d squared_distance, double scale, double signal_variance) {
  if constexpr (kForm == KernelForm::kMatern52) {
    const __m256d s = _mm256_sqrt_pd(_mm256_mul_pd(broadcast(scale), squared_distance));
    const __m256d too_far = _mm256_cmp_pd(s, broadcast(kExpMaxArgument), _CMP_GT_OQ);
    const __m256d polynomial = _mm256_add_pd(
        _mm256_add_pd(broadcast(1.0), s), _mm256_mul_pd(_mm256_mul_pd(s, s), broadcast(1.0 / 3.0)));
    return _mm256_andnot_pd(too_far, _mm256_mul_pd(broadcast(signal_variance),
                                                   _mm256_mul_pd(polynomial, exp_negative(s))));
  } else {
    return _mm256_mul_pd(broadcast(signal_variance),
                         exp_negative(_mm256_mul_pd(broadcast(scale), squared_distance)));
  }
}

// kDim > 0 fixes the dimension at compile time; 0 means args.dim
template <KernelForm kForm, int kDim>
std::ptrdiff_t fill(const CrossCovarianceArgs& args) {
  const std::ptrdiff_t dim = kDim > 0 ? kDim : args.dim;
  const std::ptrdiff_t num_full = args.num_rows - args.num_rows % 4;
  for (std::ptrdiff_t j = 0; j < args.num_columns; ++j) {
    double* const column = args.out + j * args.out_stride;
    for (std::ptrdiff_t i = 0; i < num_full; i += 4) {
      __m256d squared_distance = _mm256_setzero_pd();
      for (std::ptrdiff_t k = 0; k < dim; ++k) {
        const __m256d difference = _mm256_sub_pd(_mm256_loadu_pd(args.a + k * args.a_stride + i),
                                                 broadcast(args.b[j + k * args.b_stride]));
        squared_distance = _mm256_add_pd(squared_distance, _mm256_mul_pd(difference, difference));
      }
      _mm256_storeu_pd(column + i,
                       covariance_of<kForm>(squared_distance, args.scale, args.signal_variance));
    }
  }
  return num_full;
}

template <KernelForm kForm>
std::ptrdiff_t fill_for_dim(const CrossCovarianceArgs& args) {
  switch (args.dim) {
    case 2:
      return fill<kForm, 2>(args);
    case 6:
      return fill<kForm, 6>(args);
    default:
      return fill<kForm, 0>(args);
  }
}

}  // namespace

std::ptrdiff_t solve_lower_rows_avx2(const LowerRowsSolveArgs& args) {
  const std::ptrdiff_t num_full = args.num_rows - args.num_rows % 4;
  for (std::ptrdiff_t j = 0; j < args.size; ++j) {
    const double* const row_j = args.packed_factor + j * (j + 1) / 2;
    const __m256d inverse_pivot = broadcast(1.0 / row_j[j]);
    double* const column_j = args.b + j * args.b_stride;
    std::ptrdiff_t r = 0;
    // 16 rows at a time: four independent accumulators
    for (; r + 16 <= num_full; r += 16) {
      __m256d acc0 = _mm256_loadu_pd(column_j + r);
      __m256d acc1 = _mm256_loadu_pd(column_j + r + 4);
      __m256d acc2 = _mm256_loadu_pd(column_j + r + 8);
      __m256d acc3 = _mm256_loadu_pd(column_j + r + 12);
      for (std::ptrdiff_t i = 0; i < j; ++i) {
        const __m256d l = broadcast(row_j[i]);
        const double* const column_i = args.b + i * args.b_stride + r;
        acc0 = _mm256_sub_pd(acc0, _mm256_mul_pd(l, _mm256_loadu_pd(column_i)));
        acc1 = _mm256_sub_pd(acc1, _mm256_mul_pd(l, _mm256_loadu_pd(column_i + 4)));
        acc2 = _mm256_sub_pd(acc2, _mm256_mul_pd(l, _mm256_loadu_pd(column_i + 8)));
        acc3 = _mm256_sub_pd(acc3, _mm256_mul_pd(l, _mm256_loadu_pd(column_i + 12)));
      }
      _mm256_storeu_pd(column_j + r, _mm256_mul_pd(acc0, inverse_pivot));
      _mm256_storeu_pd(column_j + r + 4, _mm256_mul_pd(acc1, inverse_pivot));
      _mm256_storeu_pd(column_j + r + 8, _mm256_mul_pd(acc2, inverse_pivot));
      _mm256_storeu_pd(column_j + r + 12, _mm256_mul_pd(acc3, inverse_pivot));
    }
    for (; r < num_full; r += 4) {
      __m256d acc = _mm256_loadu_pd(column_j + r);
      for (std::ptrdiff_t i = 0; i < j; ++i) {
        acc = _mm256_sub_pd(acc, _mm256_mul_pd(broadcast(row_j[i]),
                                               _mm256_loadu_pd(args.b + i * args.b_stride + r)));
      }
      _mm256_storeu_pd(column_j + r, _mm256_mul_pd(acc, inverse_pivot));
    }
  }
  return num_full;
}

std::ptrdiff_t fill_cross_covariance_avx2(const CrossCovarianceArgs& args) {
  if (args.form == KernelForm::kMatern52) {
    return fill_for_dim<KernelForm::kMatern52>(args);
  }
  return fill_for_dim<KernelForm::kSquaredExponential>(args);
}

}  // namespace ite::gp::detail
