#include "ite/gp/format.hpp"

#include <array>
#include <charconv>

namespace ite::gp::detail {

std::string format_number(double value) {
  // 32 characters hold the longest shortest-round-trip double ("-2.2250738585072014e-308")
  std::array<char, 32> buffer{};
  const std::to_chars_result result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return {buffer.data(), result.ptr};
}

}  // namespace ite::gp::detail
