#include "ite/core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace ite {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr int kNumDraws = 1'000'000;
// 5 standard errors: a correct generator fails one of these with probability ~1e-6
constexpr double kStandardErrors = 5.0;

using Algorithm = Rng::Algorithm;

TEST(RngTest, DefaultEngineIsXoshiro256PlusPlus) {
  // from the state {1, 2, 3, 4}: the first two outputs worked by hand from the definition
  // (rotl(s0 + s3, 23) + s0 = 5 * 2^23 + 1; after one update s0 = 7, s3 = 6 * 2^45), the next
  // two as the reference implementation prints them
  Rng rng(0);
  EXPECT_EQ(rng.algorithm(), Algorithm::kXoshiro256pp);
  rng.set_state("xoshiro256++ 1 2 3 4");
  EXPECT_EQ(rng.next_u64(), 41943041ULL);
  EXPECT_EQ(rng.next_u64(), 58720359ULL);
  EXPECT_EQ(rng.next_u64(), 3588806011781223ULL);
  EXPECT_EQ(rng.next_u64(), 3591011842654386ULL);
}

TEST(RngTest, SeedingFillsTheStateWithTheSplitMix64Sequence) {
  // the first four outputs of SplitMix64 seeded with 0, as the reference splitmix64.c prints them
  const std::string expected = "xoshiro256++ " + std::to_string(0xE220A8397B1DCDAFULL) + " "
                               + std::to_string(0x6E789E6AA1B965F4ULL) + " "
                               + std::to_string(0x06C45D188009454FULL) + " "
                               + std::to_string(0xF88BB8A8724C81ECULL);
  EXPECT_EQ(Rng(0).state(), expected);
}

TEST(RngTest, LegacyEngineIsTheStandardMt19937_64) {
  // the C++ standard fixes the 10000th output of a default-seeded mt19937_64 ([rand.predef])
  constexpr std::uint64_t kDefaultSeed = 5489;
  constexpr std::uint64_t kTenThousandthOutput = 9981545732273789042ULL;
  Rng rng(kDefaultSeed, Algorithm::kMt19937_64);
  EXPECT_EQ(rng.algorithm(), Algorithm::kMt19937_64);
  std::uint64_t word = 0;
  for (int i = 0; i < 10000; ++i) {
    word = rng.next_u64();
  }
  EXPECT_EQ(word, kTenThousandthOutput);
}

TEST(RngTest, Uniform01UsesTheTop53BitsOfOneWord) {
  std::mt19937_64 reference(42);
  Rng legacy(42, Algorithm::kMt19937_64);
  Rng rng(42);
  Rng words = rng;
  for (int i = 0; i < 1000; ++i) {
    const double expected = std::ldexp(static_cast<double>(reference() >> 11U), -53);
    ASSERT_EQ(legacy.uniform01(), expected) << "draw " << i;
    ASSERT_EQ(rng.uniform01(), std::ldexp(static_cast<double>(words.next_u64() >> 11U), -53))
        << "draw " << i;
  }
}

TEST(RngTest, LegacyNormalIsThePolarMethodOnMt19937_64) {
  // an independent polar method on the standard engine: pairs (u, v) in the unit disc
  std::mt19937_64 reference(2015);
  Rng legacy(2015, Algorithm::kMt19937_64);
  for (int i = 0; i < 1000; ++i) {
    double expected = 0.0;
    for (;;) {
      const double u = 2.0 * std::ldexp(static_cast<double>(reference() >> 11U), -53) - 1.0;
      const double v = 2.0 * std::ldexp(static_cast<double>(reference() >> 11U), -53) - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) {
        expected = u * std::sqrt(-2.0 * std::log(s) / s);
        break;
      }
    }
    ASSERT_EQ(legacy.normal(), expected) << "draw " << i;
  }
}

TEST(RngTest, SameSeedGivesSameSequenceAndOtherSeedDiffers) {
  Rng a(7);
  Rng b(7);
  Rng c(8);
  int num_equal_to_other_seed = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    ASSERT_EQ(x, b.normal());
    ASSERT_EQ(a.uniform_int(1000), b.uniform_int(1000));
    ASSERT_EQ(a.uniform01(), b.uniform01());
    num_equal_to_other_seed += static_cast<int>(x == c.normal());
  }
  EXPECT_EQ(num_equal_to_other_seed, 0);
}

TEST(RngTest, DerivedStreamsAreReproducibleAndDistinct) {
  constexpr std::uint64_t kSeed = 2015;
  constexpr int kNumStreams = 64;
  std::vector<std::uint64_t> first_words;
  for (std::uint64_t stream = 0; stream < kNumStreams; ++stream) {
    Rng once = Rng::derive(kSeed, stream);
    Rng again = Rng::derive(kSeed, stream);
    EXPECT_TRUE(once == again);
    first_words.push_back(once.next_u64());
  }
  Rng plain(kSeed);
  first_words.push_back(plain.next_u64());
  Rng other_seed = Rng::derive(kSeed + 1, 0);
  first_words.push_back(other_seed.next_u64());
  for (std::size_t i = 0; i < first_words.size(); ++i) {
    for (std::size_t j = i + 1; j < first_words.size(); ++j) {
      EXPECT_NE(first_words[i], first_words[j]) << "streams " << i << " and " << j;
    }
  }
}

TEST(RngTest, SplitMix64MatchesTheReferenceOutput) {
  // first output of Vigna's splitmix64.c seeded with 0 (state += golden gamma, then mix)
  EXPECT_EQ(Rng::splitmix64(0), 0xE220A8397B1DCDAFULL);
}

class RngAlgorithmTest : public testing::TestWithParam<Algorithm> {};

INSTANTIATE_TEST_SUITE_P(BothAlgorithms, RngAlgorithmTest,
                         testing::Values(Algorithm::kXoshiro256pp, Algorithm::kMt19937_64),
                         [](const testing::TestParamInfo<Algorithm>& p) {
                           return p.param == Algorithm::kMt19937_64 ? std::string("Legacy")
                                                                       : std::string("Default");
                         });

TEST_P(RngAlgorithmTest, StateRoundTripContinuesTheSameSequenceAndAlgorithm) {
  Rng rng(99, GetParam());
  for (int i = 0; i < 500; ++i) {
    (void)rng.normal();
  }
  const std::string saved = rng.state();
  std::vector<double> continuation;
  for (int i = 0; i < 1000; ++i) {
    continuation.push_back(i % 2 == 0 ? rng.uniform01() : rng.normal());
  }
  // restored into a generator of the other algorithm: the text decides (old checkpoints)
  const Algorithm other = GetParam() == Algorithm::kMt19937_64 ? Algorithm::kXoshiro256pp
                                                               : Algorithm::kMt19937_64;
  Rng restored(0, other);
  EXPECT_FALSE(restored == rng);
  restored.set_state(saved);
  EXPECT_EQ(restored.algorithm(), GetParam());
  EXPECT_EQ(restored.state(), saved);
  for (int i = 0; i < 1000; ++i) {
    const double x = i % 2 == 0 ? restored.uniform01() : restored.normal();
    ASSERT_EQ(x, continuation[static_cast<std::size_t>(i)]) << "draw " << i;
  }
  EXPECT_TRUE(restored == rng);
}

TEST(RngTest, MalformedStateIsRejectedAndLeavesTheGeneratorUnchanged) {
  for (const Algorithm algorithm : {Algorithm::kXoshiro256pp, Algorithm::kMt19937_64}) {
    Rng rng(5, algorithm);
    const std::string before = rng.state();
    EXPECT_THAT([&] { rng.set_state("xoshiro 1 2 3"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("does not start with")));
    EXPECT_THAT([&] { rng.set_state("mt19937_64 1 2 3"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("malformed mt19937_64 state")));
    EXPECT_THAT([&] { rng.set_state("xoshiro256++ 1 2 3"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("malformed xoshiro256++ state")));
    EXPECT_THAT([&] { rng.set_state("xoshiro256++ 0 0 0 0"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("not all zero")));
    EXPECT_THAT([&] { rng.set_state("xoshiro256++ 1 2 3 -4"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("malformed xoshiro256++ state")));
    EXPECT_THAT([&] { rng.set_state(before + " extra"); },
                ThrowsMessage<std::invalid_argument>(HasSubstr("trailing characters")));
    EXPECT_EQ(rng.state(), before);
    EXPECT_EQ(rng.algorithm(), algorithm);
  }
}

TEST(RngTest, Uniform01HasTheMomentsOfU01) {
  Rng rng(1);
  double sum = 0.0;
  double sum_sq = 0.0;
  double lowest = 1.0;
  double highest = 0.0;
  for (int i = 0; i < kNumDraws; ++i) {
    const double x = rng.uniform01();
    lowest = std::min(lowest, x);
    highest = std::max(highest, x);
    sum += x;
    sum_sq += (x - 0.5) * (x - 0.5);
  }
  const double n = kNumDraws;
  // U(0,1): mean 1/2, variance 1/12; Var[(U - 1/2)^2] = 1/80 - 1/144
  const double mean_tolerance = kStandardErrors * std::sqrt(1.0 / 12.0 / n);
  const double variance_tolerance = kStandardErrors * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / n);
  EXPECT_NEAR(sum / n, 0.5, mean_tolerance);
  EXPECT_NEAR(sum_sq / n, 1.0 / 12.0, variance_tolerance);
  EXPECT_GE(lowest, 0.0);
  EXPECT_LT(highest, 1.0);
}

TEST(RngTest, UniformIntCoversTheRangeUniformly) {
  // chi-square with 9 degrees of freedom: P(X > 40) ~ 7e-6
  constexpr std::uint64_t kNumValues = 10;
  constexpr double kChiSquareBound = 40.0;
  constexpr int kDraws = 200'000;
  Rng rng(3);
  std::vector<int> counts(kNumValues, 0);
  for (int i = 0; i < kDraws; ++i) {
    const std::uint64_t v = rng.uniform_int(kNumValues);
    ASSERT_LT(v, kNumValues);
    ++counts[v];
  }
  const double expected = static_cast<double>(kDraws) / static_cast<double>(kNumValues);
  double chi_square = 0.0;
  for (const int c : counts) {
    chi_square += (c - expected) * (c - expected) / expected;
  }
  EXPECT_LT(chi_square, kChiSquareBound);
}

TEST(RngTest, UniformIntRejectionHandlesHugeRanges) {
  // n = 2^63 + 1: almost half of the words are rejected; values must stay below n and both
  // halves of the range must be hit
  constexpr std::uint64_t kN = (std::uint64_t{1} << 63U) + 1U;
  Rng rng(11);
  int upper_half = 0;
  constexpr int kDraws = 10'000;
  for (int i = 0; i < kDraws; ++i) {
    const std::uint64_t v = rng.uniform_int(kN);
    ASSERT_LT(v, kN);
    upper_half += static_cast<int>(v >= kN / 2);
  }
  // binomial(10000, 1/2): sd 50
  EXPECT_NEAR(upper_half, kDraws / 2, 5 * 50);
  Rng one(1);
  for (int i = 0; i < 100; ++i) {
    ASSERT_EQ(one.uniform_int(1), 0U);
  }
  EXPECT_THAT([&] { (void)one.uniform_int(0); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("n = 0")));
}

TEST_P(RngAlgorithmTest, NormalHasStandardMoments) {
  Rng rng(17, GetParam());
  double sum = 0.0;
  double sum_sq = 0.0;
  double sum_4 = 0.0;
  int within_one_sd = 0;
  for (int i = 0; i < kNumDraws; ++i) {
    const double x = rng.normal();
    sum += x;
    sum_sq += x * x;
    sum_4 += x * x * x * x;
    within_one_sd += static_cast<int>(std::abs(x) < 1.0);
  }
  const double n = kNumDraws;
  // N(0,1): Var[X] = 1, Var[X^2] = 2, Var[X^4] = 105 - 9 = 96, P(|X| < 1) = erf(1/sqrt 2)
  EXPECT_NEAR(sum / n, 0.0, kStandardErrors * std::sqrt(1.0 / n));
  EXPECT_NEAR(sum_sq / n, 1.0, kStandardErrors * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum_4 / n, 3.0, kStandardErrors * std::sqrt(96.0 / n));
  const double p_one_sd = std::erf(1.0 / std::sqrt(2.0));
  EXPECT_NEAR(within_one_sd / n, p_one_sd,
              kStandardErrors * std::sqrt(p_one_sd * (1.0 - p_one_sd) / n));
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST_P(RngAlgorithmTest, NormalFollowsTheNormalCdfIncludingTheTails) {
  // Kolmogorov-Smirnov against Phi over 1 M draws: sqrt(n) D > 2.7 has probability ~1e-6.
  // Then the tails, where the ziggurat switches to its tail method (beyond r = 3.654) and the
  // wedges of its outer layers: the counts beyond 3, 3.654, 4 and 4.5 in 4 M draws, each
  // within 5 binomial standard errors of n P(|X| > t).
  Rng rng(23, GetParam());
  std::vector<double> draws(static_cast<std::size_t>(kNumDraws));
  for (double& x : draws) {
    x = rng.normal();
  }
  std::sort(draws.begin(), draws.end());
  double d = 0.0;
  const double n = kNumDraws;
  for (std::size_t i = 0; i < draws.size(); ++i) {
    const double f = normal_cdf(draws[i]);
    d = std::max({d, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
  }
  EXPECT_LT(std::sqrt(n) * d, 2.7);

  constexpr int kTailDraws = 4'000'000;
  const std::vector<double> thresholds{3.0, 3.6541528853610088, 4.0, 4.5};
  std::vector<int> beyond(thresholds.size(), 0);
  int positive_tail = 0;
  for (int i = 0; i < kTailDraws; ++i) {
    const double x = rng.normal();
    for (std::size_t k = 0; k < thresholds.size(); ++k) {
      beyond[k] += static_cast<int>(std::abs(x) > thresholds[k]);
    }
    positive_tail += static_cast<int>(x > thresholds[1]);
  }
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    const double p = std::erfc(thresholds[k] / std::sqrt(2.0));
    const double expected = kTailDraws * p;
    EXPECT_NEAR(beyond[k], expected, kStandardErrors * std::sqrt(expected * (1.0 - p)))
        << "|x| > " << thresholds[k];
  }
  // both tails alike: binomial(beyond r, 1/2)
  EXPECT_NEAR(positive_tail, beyond[1] / 2.0, kStandardErrors * std::sqrt(beyond[1] / 4.0));
}

}  // namespace
}  // namespace ite
