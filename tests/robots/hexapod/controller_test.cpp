#include "ite/robots/hexapod/controller.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace ite::robots::hexapod {
namespace {

// the weights are printed to 4 decimals in ITE_SPEC.md
constexpr double kPrintedTolerance = 5e-5;
constexpr double kTight = 1e-12;

TEST(ControllerTest, SmoothingWeightsMatchThePaperAndSumToOne) {
  const std::vector<double> printed = {0.1330, 0.1258, 0.1065, 0.0807, 0.0547, 0.0332,
                                       0.0180, 0.0087, 0.0038, 0.0015, 0.0005};
  const auto w = smoothing_weights();
  ASSERT_EQ(w.size(), printed.size());
  double sum = w[0];
  for (std::size_t d = 0; d < w.size(); ++d) {
    EXPECT_NEAR(w[d], printed[d], kPrintedTolerance) << "offset " << d;
    if (d > 0) {
      sum += 2.0 * w[d];
    }
  }
  EXPECT_NEAR(sum, 1.0, kTight);
  // the unnormalised kernel is exp(-d^2 / (2 * 3^2))
  EXPECT_NEAR(w[3] / w[0], std::exp(-9.0 / 18.0), kTight);
}

TEST(ControllerTest, SmoothedPeaksMatchHandComputedValues) {
  const auto peak = [](double tau) {
    const Signal s = make_signal(1.0, 0.0, tau);
    return *std::max_element(s.begin(), s.end());
  };
  EXPECT_NEAR(peak(0.5), 1.0, 1e-3);
  EXPECT_NEAR(peak(0.1), 0.80, 5e-3);
  EXPECT_NEAR(peak(0.05), 0.20, 5e-3);
  // tau = 0.1: 10 samples up; the middle one sees offsets -4..+5 up, the rest down
  const auto w = smoothing_weights();
  double inside = w[0] + w[5];
  for (std::size_t d = 1; d <= 4; ++d) {
    inside += 2.0 * w[d];
  }
  EXPECT_NEAR(peak(0.1), inside - (1.0 - inside), kTight);
}

TEST(ControllerTest, SquareWaveAmplitudeAndMeanArePreservedBySmoothing) {
  // circular smoothing with normalised weights keeps the mean: alpha (2 tau - 1)
  for (const double tau : {0.0, 0.2, 0.35, 0.5, 0.8, 1.0}) {
    const Signal s = make_signal(0.6, 0.3, tau);
    double mean = 0.0;
    for (double x : s) {
      mean += x / kSignalSamples;
      EXPECT_LE(std::abs(x), 0.6 + kTight);
    }
    EXPECT_NEAR(mean, 0.6 * (2.0 * std::round(100.0 * tau) / 100.0 - 1.0), 1e-9) << tau;
  }
  // duty 1 is +alpha everywhere, duty 0 is -alpha everywhere
  for (double x : make_signal(0.4, 0.0, 1.0)) {
    EXPECT_NEAR(x, 0.4, kTight);
  }
  for (double x : make_signal(0.4, 0.0, 0.0)) {
    EXPECT_NEAR(x, -0.4, kTight);
  }
}

TEST(ControllerTest, PhaseShiftsTheSmoothedSignalByFloorOfHundredPhiSamples) {
  const Signal base = make_signal(1.0, 0.0, 0.3);
  const Signal shifted = make_signal(1.0, 0.25, 0.3);
  for (int k = 0; k < kSignalSamples; ++k) {
    EXPECT_DOUBLE_EQ(shifted[static_cast<std::size_t>(k)],
                     base[static_cast<std::size_t>((k + 25) % kSignalSamples)]);
  }
}

TEST(ControllerTest, SampleIndexIsZeroOrderHoldAtOneHundredHertz) {
  EXPECT_EQ(HexapodController::sample_index(0.0f), 0);
  EXPECT_EQ(HexapodController::sample_index(0.0149f), 1);
  EXPECT_EQ(HexapodController::sample_index(0.999f), 99);
  EXPECT_EQ(HexapodController::sample_index(1.0f), 0);
  EXPECT_EQ(HexapodController::sample_index(2.345f), 34);
}

TEST(ControllerTest, JointTargetsFollowThePapersMapping) {
  const auto params = reference_gait();
  const HexapodController c(params);
  std::array<double, kNumJoints> t{};
  for (int k : {0, 13, 50, 99}) {
    c.targets(k, t);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const auto l = static_cast<std::size_t>(leg);
      const double a = c.signal_a(leg)[static_cast<std::size_t>(k)];
      const double b = c.signal_b(leg)[static_cast<std::size_t>(k)];
      EXPECT_DOUBLE_EQ(t[3 * l], std::numbers::pi / 8.0 * a);
      EXPECT_DOUBLE_EQ(t[3 * l + 1], std::numbers::pi / 4.0 * b);
      EXPECT_DOUBLE_EQ(t[3 * l + 2], -std::numbers::pi / 4.0 * b) << "the tibia stays vertical";
    }
  }
  // leg 0 of the reference gait: hip A = (1, 0, 0.5): +1 at sample 25, -1 at sample 75
  c.targets(25, t);
  EXPECT_NEAR(t[0], std::numbers::pi / 8.0, 1e-3);
  c.targets(75, t);
  EXPECT_NEAR(t[0], -std::numbers::pi / 8.0, 1e-3);
}

TEST(ControllerTest, RejectsBadParameters) {
  std::vector<double> p(36, 0.5);
  p[7] = 1.5;
  EXPECT_THAT([&] { HexapodController c(p); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("p7")));
  p[7] = std::nan("");
  EXPECT_THROW(HexapodController c(p), std::invalid_argument);
  const std::vector<double> short_params(35, 0.5);
  EXPECT_THAT([&] { HexapodController c(short_params); },
              testing::ThrowsMessage<std::invalid_argument>(testing::HasSubstr("expected 36")));
  EXPECT_THROW((void)make_signal(-0.1, 0.0, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace ite::robots::hexapod
