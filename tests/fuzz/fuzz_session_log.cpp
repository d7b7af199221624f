// libFuzzer target: the M-BOA session log reader (adapt::MboaState::from_json, what
// `ite adapt --external --resume LOG` reads). Any input is a state or an ite::Error; a state
// written back with to_json reads back to the same JSON text.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "ite/adapt/mboa.hpp"
#include "ite/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const ite::adapt::MboaState state = ite::adapt::MboaState::from_json(text);
    const std::string json = state.to_json();
    if (ite::adapt::MboaState::from_json(json).to_json() != json) {
      std::abort();  // the log format round-trips
    }
  } catch (const ite::Error&) {
    // a refusal naming the field (IoError) or the config's field (ConfigError)
  }
  return 0;
}
