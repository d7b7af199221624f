#include "ite/robots/hexapod/controller.hpp"

#include <cmath>
#include <string>

#include "ite/core/check.hpp"

namespace ite::robots::hexapod {

namespace {

void check_unit(double value, const char* what) {
  ITE_CHECK(std::isfinite(value) && value >= 0.0 && value <= 1.0,
            std::string("make_signal: ") + what + " is " + std::to_string(value)
                + ", expected a number in [0, 1]");
}

}  // namespace

std::array<double, kKernelHalfWidth + 1> smoothing_weights() {
  std::array<double, kKernelHalfWidth + 1> w{};
  double sum = 0.0;
  for (int d = 0; d <= kKernelHalfWidth; ++d) {
    const double e = std::exp(-static_cast<double>(d * d) / (2.0 * kKernelStddev * kKernelStddev));
    w[static_cast<std::size_t>(d)] = e;
    sum += (d == 0) ? e : 2.0 * e;
  }
  for (double& x : w) {
    x /= sum;
  }
  return w;
}

Signal make_signal(double amplitude, double phase, double duty_cycle) {
  check_unit(amplitude, "amplitude");
  check_unit(phase, "phase");
  check_unit(duty_cycle, "duty cycle");
  // 1. square wave
  Signal square{};
  const long up = std::lround(kSignalSamples * duty_cycle);
  for (int i = 0; i < kSignalSamples; ++i) {
    square[static_cast<std::size_t>(i)] = (i < up) ? amplitude : -amplitude;
  }
  // 2. circular Gaussian smoothing
  const auto w = smoothing_weights();
  Signal smooth{};
  for (int i = 0; i < kSignalSamples; ++i) {
    double acc = w[0] * square[static_cast<std::size_t>(i)];
    for (int d = 1; d <= kKernelHalfWidth; ++d) {
      const int before = (i - d + kSignalSamples) % kSignalSamples;
      const int after = (i + d) % kSignalSamples;
      acc += w[static_cast<std::size_t>(d)]
             * (square[static_cast<std::size_t>(before)] + square[static_cast<std::size_t>(after)]);
    }
    smooth[static_cast<std::size_t>(i)] = acc;
  }
  // 3. phase shift
  const int shift = static_cast<int>(std::floor(kSignalSamples * phase)) % kSignalSamples;
  Signal out{};
  for (int k = 0; k < kSignalSamples; ++k) {
    out[static_cast<std::size_t>(k)] = smooth[static_cast<std::size_t>((k + shift) % kSignalSamples)];
  }
  return out;
}

HexapodController::HexapodController(std::span<const double> params) {
  ITE_CHECK(params.size() == static_cast<std::size_t>(kNumParams),
            "HexapodController: got " + std::to_string(params.size()) + " parameters, expected "
                + std::to_string(kNumParams));
  for (std::size_t i = 0; i < params.size(); ++i) {
    ITE_CHECK(std::isfinite(params[i]) && params[i] >= 0.0 && params[i] <= 1.0,
              "HexapodController: parameter p" + std::to_string(i) + " is "
                  + std::to_string(params[i]) + ", expected a number in [0, 1]");
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const auto p = params.subspan(static_cast<std::size_t>(leg * kParamsPerLeg), kParamsPerLeg);
    signal_a_[static_cast<std::size_t>(leg)] = make_signal(p[0], p[1], p[2]);
    signal_b_[static_cast<std::size_t>(leg)] = make_signal(p[3], p[4], p[5]);
  }
}

int HexapodController::sample_index(float time_s) {
  // the 2015 code keeps time in single precision and takes floor(t * 100) mod 100
  const int k = static_cast<int>(std::floor(time_s * 100.0f));
  return ((k % kSignalSamples) + kSignalSamples) % kSignalSamples;
}

void HexapodController::targets(int sample_index, std::span<double, kNumJoints> out_rad) const {
  const auto k = static_cast<std::size_t>(sample_index);
  for (std::size_t leg = 0; leg < static_cast<std::size_t>(kNumLegs); ++leg) {
    const double b = signal_b_[leg][k];
    out_rad[leg * 3 + 0] = kHipScaleRad * signal_a_[leg][k];
    out_rad[leg * 3 + 1] = kKneeScaleRad * b;
    out_rad[leg * 3 + 2] = -kKneeScaleRad * b;
  }
}

std::array<double, kNumParams> reference_gait() {
  // per leg: hip (alpha, phi, tau), knee (alpha, phi, tau)
  return {1, 0,   0.5, 0.25, 0.25, 0.5,   // leg 0
          1, 0.5, 0.5, 0.25, 0.75, 0.5,   // leg 1
          1, 0,   0.5, 0.25, 0.25, 0.5,   // leg 2
          1, 0,   0.5, 0.25, 0.75, 0.5,   // leg 3
          1, 0.5, 0.5, 0.25, 0.25, 0.5,   // leg 4
          1, 0,   0.5, 0.25, 0.75, 0.5};  // leg 5
}

}  // namespace ite::robots::hexapod
