#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <string_view>

#include "ite/core/check.hpp"

namespace ite {

/// The only source of randomness in `ite`: a `std::mt19937_64` engine with our own transforms.
///
/// `std::mt19937_64`'s bit stream is fixed by the C++ standard, but the standard distributions
/// (`std::uniform_real_distribution`, `std::normal_distribution`, ...) are not: their output
/// differs between standard libraries. Every transform here is written out so that a seed gives
/// the same numbers with any conforming library (up to the last bit of `std::log` in `normal()`).
///
/// Not thread-safe; give each stream of work its own `Rng` (see `derive()`).
class Rng {
 public:
  /// @param seed seeds the engine as `std::mt19937_64(seed)` (the standard's seeding procedure)
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// SplitMix64's output function (Steele, Lea & Flood 2014): a bijection on 64-bit words with
  /// good avalanche, used to turn related integers (seed, stream) into unrelated seeds.
  /// @param x any 64-bit word
  /// @returns the mixed word
  [[nodiscard]] static constexpr std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27U)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31U);
  }

  /// An independent stream for (seed, stream), e.g. one per offspring or per replicate: the
  /// engine is seeded with `splitmix64(splitmix64(seed) ^ stream)`. For a fixed seed, distinct
  /// streams give distinct engine seeds (splitmix64 is a bijection).
  /// @param seed the run's seed
  /// @param stream the stream number
  /// @returns a generator for that stream
  [[nodiscard]] static Rng derive(std::uint64_t seed, std::uint64_t stream) {
    return Rng(splitmix64(splitmix64(seed) ^ stream));
  }

  /// @returns the next raw 64-bit word of the engine
  [[nodiscard]] std::uint64_t next_u64() { return engine_(); }

  /// @returns a double uniform in [0, 1): the top 53 bits of one engine word times 2^-53, so
  ///          every value is a multiple of 2^-53
  [[nodiscard]] double uniform01() {
    constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
    return static_cast<double>(engine_() >> 11U) * kTwoToMinus53;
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
      const std::uint64_t word = engine_();
      if (word >= threshold) {
        return word % n;
      }
    }
  }

  /// @param probability of true, in [0, 1]
  /// @returns true with the given probability (`uniform01() < probability`, one engine word)
  [[nodiscard]] bool bernoulli(double probability) { return uniform01() < probability; }

  /// A standard normal variate by Marsaglia's polar method. The second variate of each pair is
  /// discarded so that the generator's whole state is the engine's state.
  /// @returns a N(0, 1) draw
  [[nodiscard]] double normal() {
    for (;;) {
      const double u = 2.0 * uniform01() - 1.0;
      const double v = 2.0 * uniform01() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) {
        return u * std::sqrt(-2.0 * std::log(s) / s);
      }
    }
  }

  /// The engine's state as text, e.g. for a checkpoint: the prefix "mt19937_64 " followed by the
  /// standard library's textual representation of the engine. It round-trips with `set_state()`
  /// built with the same standard library.
  /// @returns the state string
  [[nodiscard]] std::string state() const {
    std::ostringstream out;
    out << kStatePrefix << engine_;
    return out.str();
  }

  /// Restores a state written by `state()`; the sequence then continues exactly as it did.
  /// @param text a string returned by `state()`
  /// @throws std::invalid_argument when the text is not such a state (the generator is then
  ///         unchanged)
  void set_state(const std::string& text) {
    ITE_CHECK(std::string_view(text).substr(0, kStatePrefix.size()) == kStatePrefix,
              "Rng::set_state: state does not start with \"" + std::string(kStatePrefix)
                  + "\" (got \"" + text.substr(0, 32) + "\")");
    std::istringstream in(text.substr(kStatePrefix.size()));
    std::mt19937_64 engine;
    in >> engine;
    ITE_CHECK(!in.fail(), "Rng::set_state: malformed mt19937_64 state ("
                              + std::to_string(text.size())
                              + " characters); expected the text written by Rng::state()");
    in >> std::ws;
    ITE_CHECK(in.eof(),
              "Rng::set_state: trailing characters after the mt19937_64 state; "
              "expected the text written by Rng::state()");
    engine_ = engine;
  }

  /// @returns true when both generators will produce the same sequence
  [[nodiscard]] friend bool operator==(const Rng& a, const Rng& b) {
    return a.engine_ == b.engine_;
  }

 private:
  static constexpr std::string_view kStatePrefix = "mt19937_64 ";

  std::mt19937_64 engine_;
};

}  // namespace ite
