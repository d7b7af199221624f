#include "ite/core/number.hpp"

#include <array>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <system_error>

namespace ite {

namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

std::optional<double> parse_real(std::string_view token) {
  // the grammar first: from_chars alone would take "inf", "nan" and leave a sign to us
  std::size_t i = 0;
  const std::size_t n = token.size();
  if (i < n && (token[i] == '+' || token[i] == '-')) {
    ++i;
  }
  const std::size_t mantissa = i;
  std::size_t digits = 0;
  while (i < n && is_digit(token[i])) {
    ++i;
    ++digits;
  }
  if (i < n && token[i] == '.') {
    ++i;
    while (i < n && is_digit(token[i])) {
      ++i;
      ++digits;
    }
  }
  if (digits == 0) {
    return std::nullopt;
  }
  if (i < n && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < n && (token[i] == '+' || token[i] == '-')) {
      ++i;
    }
    std::size_t exponent_digits = 0;
    while (i < n && is_digit(token[i])) {
      ++i;
      ++exponent_digits;
    }
    if (exponent_digits == 0) {
      return std::nullopt;
    }
  }
  if (i != n) {
    return std::nullopt;
  }
  double value = 0.0;
  const char* first = token.data() + mantissa;
  const char* last = token.data() + n;
  const std::from_chars_result r = std::from_chars(first, last, value);
  if (r.ptr != last) {
    return std::nullopt;
  }
  if (r.ec == std::errc::result_out_of_range) {
    return std::nullopt;  // beyond a double, or below its smallest denormal
  }
  if (r.ec != std::errc()) {
    return std::nullopt;
  }
  return token[0] == '-' ? -value : value;
}

std::optional<std::uint64_t> parse_unsigned(std::string_view token) {
  if (token.empty()) {
    return std::nullopt;
  }
  for (const char c : token) {
    if (!is_digit(c)) {
      return std::nullopt;
    }
  }
  std::uint64_t value = 0;
  const std::from_chars_result r =
      std::from_chars(token.data(), token.data() + token.size(), value);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size()) {
    return std::nullopt;
  }
  return value;
}

std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

std::string format_number(double value) {
  // 32 characters hold the longest shortest-round-trip double ("-2.2250738585072014e-308")
  std::array<char, 32> buffer{};
  const std::to_chars_result result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return {buffer.data(), result.ptr};
}

std::string quote_for_message(std::string_view text, std::size_t max_chars) {
  std::string out;
  const std::size_t shown = text.size() > max_chars ? max_chars : text.size();
  for (std::size_t k = 0; k < shown; ++k) {
    const auto c = static_cast<unsigned char>(text[k]);
    if (c < 0x20 || c == 0x7f) {
      std::array<char, 8> buf{};
      std::snprintf(buf.data(), buf.size(), "\\x%02x", c);
      out += buf.data();
    } else {
      out += static_cast<char>(c);
    }
  }
  if (shown < text.size()) {
    out.append("... (").append(std::to_string(text.size())).append(" bytes)");
  }
  return out;
}

}  // namespace ite
