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

}  // namespace ite::qd::detail
