#pragma once

// Internal to ite::gp: the vectorised cross-covariance kernels and their instruction-set
// dispatch. This header is included by kernel_avx2.cpp, which is compiled with -mavx2, so it must
// declare no inline function (an inline function emitted there with AVX2 instructions could be
// the copy the linker keeps for every translation unit): constants and declarations only.

#include <cstddef>

namespace ite::gp::detail {

// e^(−s) for s ≥ 0 (Cephes' Padé form on the reduced range): s = k ln 2 − r with k = round(s/ln 2)
// and |r| ≤ ln 2 / 2, e^(−s) = 2^(−k) e^(−r). Every implementation (scalar, SSE2, AVX2) performs
// the same IEEE operations in the same order, without fused multiply-adds, so all give
// bit-identical results. Arguments above kExpMaxArgument give 0 (the true value is below
// 1e-307); NaN stays NaN.
inline constexpr double kExpMaxArgument = 708.0;
inline constexpr double kLog2e = 1.4426950408889634074;
inline constexpr double kLn2High = 6.93145751953125e-1;  // ln 2 in two parts: k ln 2 is exact
inline constexpr double kLn2Low = 1.42860682030941723212e-6;
inline constexpr double kRoundShift = 0x1.8p52;  // x + 1.5·2^52 − 1.5·2^52 rounds x to an integer
// p(r) = r ((P0 r⁴ + P1 r²) + P2), q(r) = (Q0 r² + Q1) r⁴ + (Q2 r² + Q3), e^r = 1 + 2p/(q − p)
inline constexpr double kExpP0 = 1.26177193074810590878e-4;
inline constexpr double kExpP1 = 3.02994407707441961300e-2;
inline constexpr double kExpP2 = 9.99999999999999999910e-1;
inline constexpr double kExpQ0 = 3.00198505138664455042e-6;
inline constexpr double kExpQ1 = 2.52448340349684104192e-3;
inline constexpr double kExpQ2 = 2.27265548208155028766e-1;
inline constexpr double kExpQ3 = 2.00000000000000000009e0;

/// Which covariance function a vectorised kernel evaluates, as a function of r².
enum class KernelForm {
  kMatern52,            ///< σ_f² ((1 + s) + s²/3) e^(−s), s = √(scale r²), scale = 5/ℓ²
  kSquaredExponential,  ///< σ_f² e^(−scale r²), scale = 1/(2ℓ²)
};

/// The instruction sets a cross-covariance can be computed with; all give identical results.
enum class Isa {
  kBaseline,  ///< SSE2 two doubles at a time on x86-64, scalar code elsewhere
  kAvx2,      ///< four doubles at a time (x86-64 with AVX2); falls back to kBaseline if absent
};

/// @returns true if this build contains the AVX2 code and the processor supports it
[[nodiscard]] bool avx2_available();

/// Column-major views as raw pointers: a(i, k) = a[i + k * a_stride] and so on.
struct CrossCovarianceArgs {
  KernelForm form{KernelForm::kMatern52};
  double scale{0.0};
  double signal_variance{0.0};
  const double* a{nullptr};  ///< num_rows × dim query points
  std::ptrdiff_t num_rows{0};
  std::ptrdiff_t a_stride{0};
  std::ptrdiff_t dim{0};
  const double* b{nullptr};  ///< num_columns × dim reference points
  std::ptrdiff_t num_columns{0};
  std::ptrdiff_t b_stride{0};
  double* out{nullptr};  ///< num_rows × num_columns
  std::ptrdiff_t out_stride{0};
};

/// Fills out(i, j) = k(a_i, b_j) for every i and j with the given instruction set.
void fill_cross_covariance(const CrossCovarianceArgs& args, Isa isa);

/// The AVX2 part (kernel_avx2.cpp): fills the rows [0, 4 ⌊num_rows / 4⌋) and returns that count;
/// the caller does the remaining rows.
std::ptrdiff_t fill_cross_covariance_avx2(const CrossCovarianceArgs& args);

/// B ← B L⁻ᵀ for a lower-triangular L stored packed by rows (row j = L(j, 0..j) starts at
/// j (j + 1) / 2) and a column-major B with one right-hand side per row: b(r, j) = b[r + j *
/// b_stride]. Every entry is computed as ((b − L(j,0) w_0) − L(j,1) w_1 − …) · (1 / L(j,j)), in
/// that order, by every implementation.
struct LowerRowsSolveArgs {
  const double* packed_factor{nullptr};
  std::ptrdiff_t size{0};  ///< n, the order of L and the number of columns of B
  double* b{nullptr};
  std::ptrdiff_t num_rows{0};
  std::ptrdiff_t b_stride{0};
};

/// Solves every row of B with the given instruction set.
void solve_lower_rows(const LowerRowsSolveArgs& args, Isa isa);

/// The AVX2 part (kernel_avx2.cpp): solves the rows [0, 4 ⌊num_rows / 4⌋) and returns that count.
std::ptrdiff_t solve_lower_rows_avx2(const LowerRowsSolveArgs& args);

}  // namespace ite::gp::detail
