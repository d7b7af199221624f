#pragma once

#include <string>

namespace ite::gp::detail {

/// Formats a double for error messages (internal to ite::gp): the shortest text that reads back
/// as the same value ("0.4", "1e-12", "-3", "nan", "inf").
/// @param value any double, including non-finite values
/// @returns the text
[[nodiscard]] std::string format_number(double value);

}  // namespace ite::gp::detail
