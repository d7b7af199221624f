// libFuzzer target: the robot protocol's reply parser (adapt/robot_protocol). Any input is either
// a reply (a retry, or a finite performance) or an ite::IoError; nothing else may escape.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "ite/adapt/robot_protocol.hpp"
#include "ite/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  try {
    const ite::adapt::RobotReply reply = ite::adapt::parse_robot_reply(line, 7, "");
    if (!reply.retry && !std::isfinite(reply.performance)) {
      std::abort();  // a measurement is always finite
    }
  } catch (const ite::IoError&) {
    // a refusal, with its message
  }
  return 0;
}
