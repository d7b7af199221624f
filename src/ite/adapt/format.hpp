#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ite::adapt::detail {

/// @param value any 64-bit word
/// @returns exactly 16 lower-case hex digits, zero-padded
[[nodiscard]] std::string format_hex64(std::uint64_t value);

/// @param text exactly 16 hex digits (either case)
/// @returns the value, or std::nullopt if `text` is not such a string
[[nodiscard]] std::optional<std::uint64_t> parse_hex64(std::string_view text);

}  // namespace ite::adapt::detail
