#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>

#include "ite/core/check.hpp"

namespace ite {

/// The only source of randomness in `ite`, with our own transforms.
///
/// Two algorithms, chosen when the generator is made and named by its state text:
/// - `Rng::Algorithm::kXoshiro256pp` (the default): the xoshiro256++ engine (Blackman & Vigna,
///   "Scrambled linear pseudorandom number generators", 2021), seeded by four SplitMix64 outputs,
///   and normal variates by a 256-layer ziggurat (Marsaglia & Tsang 2000). About twice as fast
///   as the legacy pair where normals dominate (bench/arm10_bench, docs/benchmarks.md).
/// - `Rng::Algorithm::kMt19937_64` (ite before 2026-12-21): `std::mt19937_64` and Marsaglia's
///   polar method. Kept so that checkpoints written then resume with the same numbers (the
///   state text says which algorithm wrote it), and for definitions that must never change with
///   the library (the `random:SEED` descriptors, the arm's reach search).
///
/// `std::mt19937_64`'s bit stream is fixed by the C++ standard, but the standard distributions
/// (`std::uniform_real_distribution`, `std::normal_distribution`, ...) are not: their output
/// differs between standard libraries. Every transform here is written out so that a seed gives
/// the same numbers with any conforming library (up to the last bit of `std::log`, `std::exp`
/// and `std::sqrt`, which `normal()` and the ziggurat's tables use).
///
/// Not thread-safe; give each stream of work its own `Rng` (see `derive()`).
class Rng {
 public:
  /// The engine and normal transform of a generator.
  enum class Algorithm : std::uint8_t {
    kXoshiro256pp,  ///< xoshiro256++ and a 256-layer ziggurat (the default)
    kMt19937_64,    ///< std::mt19937_64 and the polar method (the legacy pair)
  };

  /// @param seed for kXoshiro256pp the four state words are `splitmix64(seed + k * gamma)`,
  ///        k = 0..3 (the SplitMix64 sequence from `seed`); for kMt19937_64 the engine is
  ///        `std::mt19937_64(seed)` (the standard's seeding procedure)
  /// @param algorithm the engine and normal transform
  explicit Rng(std::uint64_t seed, Algorithm algorithm = Algorithm::kXoshiro256pp) {
    if (algorithm == Algorithm::kMt19937_64) {
      legacy_.emplace(seed);
    } else {
      for (std::size_t k = 0; k < 4; ++k) {
        state_[k] = splitmix64(seed + k * kGoldenGamma);
      }
    }
  }

  /// SplitMix64's output function (Steele, Lea & Flood 2014): a bijection on 64-bit words with
  /// good avalanche, used to turn related integers (seed, stream) into unrelated seeds.
  /// @param x any 64-bit word
  /// @returns the mixed word
  [[nodiscard]] static constexpr std::uint64_t splitmix64(std::uint64_t x) {
    x += kGoldenGamma;
    x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31U);
  }

  /// An independent stream for (seed, stream), e.g. one per offspring or per replicate: the
  /// generator is seeded with `splitmix64(splitmix64(seed) ^ stream)`. For a fixed seed, distinct
  /// streams give distinct seeds (splitmix64 is a bijection).
  /// @param seed the run's seed
  /// @param stream the stream number
  /// @param algorithm the engine and normal transform
  /// @returns a generator for that stream
  [[nodiscard]] static Rng derive(std::uint64_t seed, std::uint64_t stream,
                                  Algorithm algorithm = Algorithm::kXoshiro256pp) {
    return Rng(splitmix64(splitmix64(seed) ^ stream), algorithm);
  }

  /// @returns the generator's algorithm
  [[nodiscard]] Algorithm algorithm() const {
    return legacy_ ? Algorithm::kMt19937_64 : Algorithm::kXoshiro256pp;
  }

  /// @returns the next raw 64-bit word of the engine
  [[nodiscard]] std::uint64_t next_u64() {
    if (legacy_) [[unlikely]] {
      return (*legacy_)();
    }
    return next_xoshiro();
  }

  /// @returns a double uniform in [0, 1): the top 53 bits of one engine word times 2^-53, so
  ///          every value is a multiple of 2^-53
  [[nodiscard]] double uniform01() {
    return static_cast<double>(next_u64() >> 11U) * kTwoToMinus53;
  }

  /// @param lower the lower bound (included)
  /// @param upper the upper bound (excluded), `upper >= lower`
  /// @returns `lower + (upper - lower) * uniform01()`
  [[nodiscard]] double uniform(double lower, double upper) {
    return lower + (upper - lower) * uniform01();
  }

  /// An unbiased integer in [0, n) by rejection: words below 2^64 mod n are redrawn, so each
  /// of the n values is hit by exactly the same number of accepted words.
  /// @param n the number of values, n >= 1
  /// @returns an integer uniform in [0, n)
  /// @throws std::invalid_argument when n == 0
  [[nodiscard]] std::uint64_t uniform_int(std::uint64_t n) {
    ITE_CHECK(n > 0, "Rng::uniform_int: n = 0, expected n >= 1");
    // 2^64 mod n, computed in 64-bit arithmetic
    const std::uint64_t threshold = (std::uint64_t{0} - n) % n;
    for (;;) {
      const std::uint64_t word = next_u64();
      if (word >= threshold) {
        return word % n;
      }
    }
  }

  /// @param probability of true, in [0, 1]
  /// @returns true with the given probability (`uniform01() < probability`, one engine word)
  [[nodiscard]] bool bernoulli(double probability) { return uniform01() < probability; }

  /// A standard normal variate. kXoshiro256pp: the ziggurat — one word gives the layer (its
  /// low 8 bits) and a signed uniform (its top 53 bits); about 99 % of the draws take that one
  /// word and a multiplication, the rest a wedge test or a tail draw. kMt19937_64: Marsaglia's
  /// polar method, the second variate of each pair discarded so that the generator's whole state
  /// is the engine's state.
  /// @returns a N(0, 1) draw
  [[nodiscard]] double normal() {
    if (legacy_) [[unlikely]] {
      return polar_normal();
    }
    const std::uint64_t word = next_xoshiro();
    const Ziggurat& z = ziggurat();
    const std::size_t layer = word & 0xFFU;
    // u uniform in [-1, 1): the top 53 bits over 2^52, minus one
    const double u = static_cast<double>(word >> 11U) * kTwoToMinus52 - 1.0;
    if (std::abs(u) < z.ratio[layer]) [[likely]] {
      return u * z.x[layer];  // inside the layer's core rectangle, under the density everywhere
    }
    return ziggurat_edge(z, layer, u);
  }

  /// The state as text, e.g. for a checkpoint. kXoshiro256pp: "xoshiro256++ " and the four
  /// state words in decimal; kMt19937_64: "mt19937_64 " and the standard library's textual
  /// representation of the engine. It round-trips with `set_state()` (built with the same
  /// standard library, for the legacy engine).
  /// @returns the state string
  [[nodiscard]] std::string state() const {
    std::ostringstream out;
    if (legacy_) {
      out << kLegacyPrefix << *legacy_;
    } else {
      out << kPrefix << state_[0] << ' ' << state_[1] << ' ' << state_[2] << ' ' << state_[3];
    }
    return out.str();
  }

  /// Restores a state written by `state()`, of either algorithm (the text names it); the
  /// sequence then continues exactly as it did.
  /// @param text a string returned by `state()`
  /// @throws std::invalid_argument when the text is not such a state (the generator is then
  ///         unchanged)
  void set_state(const std::string& text) {
    const std::string_view view(text);
    if (view.substr(0, kLegacyPrefix.size()) == kLegacyPrefix) {
      std::istringstream in(text.substr(kLegacyPrefix.size()));
      std::mt19937_64 engine;
      in >> engine;
      ITE_CHECK(!in.fail(), "Rng::set_state: malformed mt19937_64 state ("
                                + std::to_string(text.size())
                                + " characters); expected the text written by Rng::state()");
      expect_end(in, "mt19937_64");
      legacy_.emplace(engine);
      return;
    }
    ITE_CHECK(view.substr(0, kPrefix.size()) == kPrefix,
              "Rng::set_state: state does not start with \"" + std::string(kPrefix)
                  + "\" or \"" + std::string(kLegacyPrefix) + "\" (got \"" + text.substr(0, 32)
                  + "\")");
    // four decimal words separated by single spaces (from_chars: no sign, no overflow)
    const std::string_view rest = view.substr(kPrefix.size());
    const char* p = rest.data();
    const char* const end = p + rest.size();
    std::array<std::uint64_t, 4> words{};
    bool ok = true;
    for (std::size_t k = 0; k < words.size() && ok; ++k) {
      if (k > 0) {
        ok = p != end && *p == ' ';
        p += ok ? 1 : 0;
      }
      const auto [next, ec] = std::from_chars(p, end, words[k]);
      ok = ok && ec == std::errc{} && next != p;
      p = next;
    }
    ITE_CHECK(ok && (words[0] | words[1] | words[2] | words[3]) != 0,
              "Rng::set_state: malformed xoshiro256++ state (\"" + text.substr(0, 96)
                  + "\"); expected four 64-bit words, not all zero, as written by Rng::state()");
    ITE_CHECK(std::all_of(p, end, [](char c) { return c == ' ' || c == '\n' || c == '\t'; }),
              "Rng::set_state: trailing characters after the xoshiro256++ state; "
              "expected the text written by Rng::state()");
    state_ = words;
    legacy_.reset();
  }

  /// @returns true when both generators will produce the same sequence
  [[nodiscard]] friend bool operator==(const Rng& a, const Rng& b) {
    return a.legacy_ == b.legacy_ && (a.legacy_ || a.state_ == b.state_);
  }

 private:
  static constexpr std::string_view kPrefix = "xoshiro256++ ";
  static constexpr std::string_view kLegacyPrefix = "mt19937_64 ";
  static constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;
  static constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  static constexpr double kTwoToMinus52 = 1.0 / 4503599627370496.0;
  static constexpr std::size_t kLayers = 256;

  /// The ziggurat of the unnormalised density f(x) = exp(-x^2 / 2) on x >= 0: kLayers regions
  /// of equal area v; region 0 is the base strip [0, x[0]) x [0, f(r)) with the tail beyond
  /// r = x[1], region i >= 1 the rectangle [0, x[i]) x [f(x[i]), f(x[i+1])), x[kLayers] = 0.
  struct Ziggurat {
    std::array<double, kLayers + 1> x{};
    std::array<double, kLayers + 1> f{};      ///< exp(-x[i]^2 / 2)
    std::array<double, kLayers> ratio{};      ///< x[i+1] / x[i]: |u| below it is accepted
    double r{0.0};
  };

  static const Ziggurat& ziggurat() {
    static const Ziggurat table = [] {
      // r solves x[kLayers] = 0 for kLayers = 256 (Marsaglia & Tsang 2000); v is the area
      // r f(r) + the tail's integral sqrt(pi / 2) erfc(r / sqrt 2)
      constexpr double kR = 3.6541528853610088;
      const double f_r = std::exp(-0.5 * kR * kR);
      const double v = kR * f_r + std::sqrt(std::acos(-1.0) / 2.0) * std::erfc(kR / std::sqrt(2.0));
      Ziggurat t;
      t.r = kR;
      t.x[0] = v / f_r;
      t.x[1] = kR;
      for (std::size_t i = 1; i + 1 < kLayers; ++i) {
        t.x[i + 1] = std::sqrt(-2.0 * std::log(v / t.x[i] + std::exp(-0.5 * t.x[i] * t.x[i])));
      }
      t.x[kLayers] = 0.0;
      for (std::size_t i = 0; i <= kLayers; ++i) {
        t.f[i] = std::exp(-0.5 * t.x[i] * t.x[i]);
      }
      for (std::size_t i = 0; i < kLayers; ++i) {
        t.ratio[i] = t.x[i + 1] / t.x[i];
      }
      return t;
    }();
    return table;
  }

  /// xoshiro256++: the output rotl(s0 + s3, 23) + s0, then the linear state update
  std::uint64_t next_xoshiro() {
    const std::uint64_t result = std::rotl(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17U;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = std::rotl(state_[3], 45);
    return result;
  }

  /// The rare draws of the ziggurat, outside the layer's core rectangle: the tail beyond r for
  /// the base strip (Marsaglia's method: x = r + a with a = -log(u1) / r, accepted when
  /// -2 log(u2) > a^2), else the wedge test, and a fresh `normal()` when it fails.
  [[gnu::noinline]] double ziggurat_edge(const Ziggurat& z, std::size_t layer, double u) {
    if (layer == 0) {
      for (;;) {
        // 1 - uniform01() is in (0, 1]: its logarithm is finite
        const double a = -std::log(1.0 - uniform01()) / z.r;
        const double b = -std::log(1.0 - uniform01());
        if (2.0 * b > a * a) {
          return u < 0.0 ? -(z.r + a) : z.r + a;
        }
      }
    }
    const double x = u * z.x[layer];
    const double y = z.f[layer] + uniform01() * (z.f[layer + 1] - z.f[layer]);
    return y < std::exp(-0.5 * x * x) ? x : normal();
  }

  double polar_normal() {
    for (;;) {
      const double u = 2.0 * uniform01() - 1.0;
      const double v = 2.0 * uniform01() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) {
        return u * std::sqrt(-2.0 * std::log(s) / s);
      }
    }
  }

  static void expect_end(std::istringstream& in, const char* name) {
    in >> std::ws;
    ITE_CHECK(in.eof(), std::string("Rng::set_state: trailing characters after the ") + name
                            + " state; expected the text written by Rng::state()");
  }

  std::array<std::uint64_t, 4> state_{};
  std::optional<std::mt19937_64> legacy_;
};

}  // namespace ite
