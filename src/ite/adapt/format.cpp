#include "ite/adapt/format.hpp"

#include <array>
#include <charconv>
#include <system_error>

namespace ite::adapt::detail {

std::string format_hex64(std::uint64_t value) {
  constexpr std::size_t kDigits = 16;
  std::array<char, kDigits> buffer{};
  const std::to_chars_result result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, 16);
  const auto length = static_cast<std::size_t>(result.ptr - buffer.data());
  return std::string(kDigits - length, '0') + std::string(buffer.data(), length);
}

std::optional<std::uint64_t> parse_hex64(std::string_view text) {
  constexpr std::size_t kDigits = 16;
  if (text.size() != kDigits) {
    return std::nullopt;
  }
  std::uint64_t value = 0;
  const std::from_chars_result result =
      std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (result.ec != std::errc{} || result.ptr != text.data() + text.size()) {
    return std::nullopt;
  }
  return value;
}

}  // namespace ite::adapt::detail
