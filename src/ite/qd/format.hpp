#pragma once

#include <string>

#include "ite/core/number.hpp"

namespace ite::qd::detail {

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
  return section + ".lower" + at + " = " + format_number(lower) + ", " + section + ".upper" + at
         + " = " + format_number(upper) + ": expected finite bounds with lower < upper";
}

}  // namespace ite::qd::detail
