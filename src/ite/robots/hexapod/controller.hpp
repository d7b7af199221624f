#pragma once

#include <array>
#include <numbers>
#include <span>

namespace ite::robots::hexapod {

inline constexpr int kNumLegs = 6;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kNumJoints = kNumLegs * kJointsPerLeg;
inline constexpr int kParamsPerLeg = 6;
inline constexpr int kNumParams = kNumLegs * kParamsPerLeg;  // 36
/// samples in one period of a control signal (the period is 1 s, so one sample is 10 ms)
inline constexpr int kSignalSamples = 100;
/// half-width of the smoothing kernel, in samples (Cully et al. 2015, Methods)
inline constexpr int kKernelHalfWidth = 10;
/// standard deviation of the smoothing kernel, in samples
inline constexpr double kKernelStddev = 3.0;

inline constexpr double kHipScaleRad = std::numbers::pi / 8.0;
inline constexpr double kKneeScaleRad = std::numbers::pi / 4.0;

using Signal = std::array<double, kSignalSamples>;

/// Normalised smoothing weights for offsets 0, 1, ..., kKernelHalfWidth (symmetric).
/// @returns w[d] = exp(-d^2 / (2 sigma^2)) / sum over -10..10
[[nodiscard]] std::array<double, kKernelHalfWidth + 1> smoothing_weights();

/// One periodic control signal (Cully et al. 2015, Methods, "controller"):
/// a square wave (+amplitude for the first round(100 duty) samples, -amplitude after),
/// circularly smoothed by a Gaussian kernel, then shifted by floor(100 phase) samples.
/// @param amplitude in [0, 1]
/// @param phase fraction of the period in [0, 1]
/// @param duty_cycle fraction of the period in [0, 1]
/// @throws std::invalid_argument if a value is outside [0, 1] or not finite
[[nodiscard]] Signal make_signal(double amplitude, double phase, double duty_cycle);

/// The paper's open-loop controller: per leg, signal A drives the hip, signal B the knee and
/// (negated) the ankle, so that the tibia stays vertical.
class HexapodController {
 public:
  /// @param params 36 values in [0, 1]; for leg l, params[6l..6l+5] = (alpha, phi, tau) of A then B
  /// @throws std::invalid_argument on a wrong count or a value outside [0, 1]
  explicit HexapodController(std::span<const double> params);

  /// Index of the sample played at time t (zero-order hold): floor(100 t) mod 100.
  [[nodiscard]] static int sample_index(float time_s);

  /// Joint targets at a sample index, in rad, ordered leg by leg (hip, knee, ankle).
  /// Missing legs still get targets; the plant ignores them.
  void targets(int sample_index, std::span<double, kNumJoints> out_rad) const;

  [[nodiscard]] const Signal& signal_a(int leg) const { return signal_a_[static_cast<std::size_t>(leg)]; }

  [[nodiscard]] const Signal& signal_b(int leg) const { return signal_b_[static_cast<std::size_t>(leg)]; }

 private:
  std::array<Signal, kNumLegs> signal_a_{};
  std::array<Signal, kNumLegs> signal_b_{};
};

/// The reference tripod gait of ITE_SPEC.md (36 parameters).
[[nodiscard]] std::array<double, kNumParams> reference_gait();

}  // namespace ite::robots::hexapod
