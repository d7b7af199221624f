#pragma once

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

namespace ite::qd::detail {

/// @returns `value` with 17 significant digits (enough to identify any double), for messages
[[nodiscard]] inline std::string to_text(double value) {
  std::array<char, 32> buffer{};
  const int written = std::snprintf(buffer.data(), buffer.size(), "%.17g", value);
  return {buffer.data(), static_cast<std::size_t>(std::clamp(written, 0, 31))};
}

/// @returns "[k]", for naming an element of a config vector in messages
[[nodiscard]] inline std::string subscript(std::size_t k) {
  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&
  std::string text(1, '[');
  text += std::to_string(k);
  text += ']';
  return text;
}

/// @returns "<section>.lower[k] = <lower>, <section>.upper[k] = <upper>: expected finite bounds
///          with lower < upper", the message for a bad pair of bounds
[[nodiscard]] inline std::string bounds_message(const std::string& section,
                                                std::size_t k,
                                                double lower,
                                                double upper) {
  const std::string at = subscript(k);
  return section + ".lower" + at + " = " + to_text(lower) + ", " + section + ".upper" + at + " = "
         + to_text(upper) + ": expected finite bounds with lower < upper";
}

}  // namespace ite::qd::detail
