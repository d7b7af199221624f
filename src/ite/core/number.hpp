#pragma once

// The one number grammar of every text input of ite (parameter files, 2015 archives, command-line
// numbers): README.md, "Numbers and comments in text inputs".
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace ite {

/// Parses a whole token as a decimal real number: an optional sign, digits with an optional
/// fraction (`1`, `1.`, `.5`, `1.5`), an optional exponent (`e-3`, `E+7`). Not accepted: hex
/// floats (`0x1p-1`), `inf`, `nan`, spaces, any other character (a NUL byte included), and
/// values a double cannot hold (|x| > 1.8e308, or a non-zero literal below the smallest
/// denormal, 4.9e-324, which is itself accepted).
/// @returns the nearest double, or nothing
[[nodiscard]] std::optional<double> parse_real(std::string_view token);

/// Parses a whole token as a non-negative decimal integer (digits only: no sign, no spaces, no
/// hex) that fits in 64 bits.
[[nodiscard]] std::optional<std::uint64_t> parse_unsigned(std::string_view token);

/// The part of a text line before its comment: `#` starts a comment that runs to the end of the
/// line, wherever it is (every line-based text input of ite).
[[nodiscard]] std::string_view strip_comment(std::string_view line);

/// The number text of every message of ite: the shortest text that reads back as the same double
/// ("0.4", "1e-12", "-3", "-0.1", "nan", "inf").
[[nodiscard]] std::string format_number(double value);

/// `text` for an error message: at most `max_chars` characters (then "... (N bytes)"), with
/// control characters (a NUL byte, a newline) shown as \xNN.
[[nodiscard]] std::string quote_for_message(std::string_view text, std::size_t max_chars = 60);

}  // namespace ite
