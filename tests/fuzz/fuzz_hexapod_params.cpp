// libFuzzer target: the hexapod's controller parser (robots/hexapod/params_io: --params and each
// line of --params-file). Any input is either 36 finite parameters in [0, 1] or an
// ite::ConfigError; nothing else may escape.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/params_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    for (const double p : ite::robots::hexapod::parse_params(text, "fuzz")) {
      if (!std::isfinite(p) || p < 0.0 || p > 1.0) {
        std::abort();  // a controller's parameters are finite and in [0, 1]
      }
    }
  } catch (const ite::ConfigError&) {
    // a refusal, with its message
  }
  return 0;
}
