// libFuzzer target: the number grammar and comment rule of every text input (core/number).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ite/core/number.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (const auto x = ite::parse_real(text); x && !std::isfinite(*x)) {
    std::abort();  // the grammar has no inf or nan
  }
  if (const auto n = ite::parse_unsigned(text); n && text.empty()) {
    std::abort();
  }
  if (ite::strip_comment(text).find('#') != std::string_view::npos) {
    std::abort();
  }
  const std::string quoted = ite::quote_for_message(text, 60);
  if (quoted.size() > 60 * 4 + 40) {
    std::abort();  // cut, whatever the input
  }
  return 0;
}
