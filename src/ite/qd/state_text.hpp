#pragma once

// The exact text form of emitter state (checkpoints): space-separated tokens, doubles as C99
// hexadecimal floating point (`std::to_chars(..., std::chars_format::hex)`), so that a value
// read back is the same double bit for bit. Nested states are length-prefixed strings.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ite::qd::detail {

/// Builds a state text token by token.
class StateWriter {
 public:
  /// a keyword, e.g. the object's name (no spaces)
  void tag(std::string_view word);

  void u64(std::uint64_t value);

  /// exact: hexadecimal floating point (also inf and nan)
  void real(double value);

  /// a count, then the values
  void reals(const std::vector<double>& values);

  /// a nested text of any bytes: its length, one space, then the bytes
  void text(std::string_view value);

  [[nodiscard]] const std::string& str() const { return out_; }

 private:
  void separate();

  std::string out_;
};

/// Reads a state text written by `StateWriter`; every failure throws std::invalid_argument
/// naming `where`, the token's position and what was expected.
class StateReader {
 public:
  StateReader(std::string_view text, std::string where);

  /// @throws std::invalid_argument unless the next token is `word`
  void expect(std::string_view word);

  [[nodiscard]] std::uint64_t u64();

  [[nodiscard]] double real();

  /// @param expected_size the count must be this (unless it is SIZE_MAX)
  [[nodiscard]] std::vector<double> reals(std::size_t expected_size = SIZE_MAX);

  [[nodiscard]] std::string text();

  /// @throws std::invalid_argument when anything but white space is left
  void finish() const;

 private:
  [[nodiscard]] std::string_view token(const char* what);

  [[noreturn]] void fail(const std::string& message) const;

  std::string_view text_;
  std::string where_;
  std::size_t pos_{0};
};

}  // namespace ite::qd::detail
