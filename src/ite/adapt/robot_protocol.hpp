#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ite::adapt {

/// One answer of a physical robot's driver to a proposal (docs/robot_protocol.md): a
/// measurement, or a request to run the trial again.
struct RobotReply {
  bool retry{false};
  double performance{0.0};  ///< when not a retry
};

/// Parses the driver's JSON line answering `trial`: `{"trial": k, "performance": x}` with a
/// finite x, or `{"trial": k, "retry": true}` (a retry records nothing, so a retry that also
/// sends a performance is refused as ambiguous).
/// @param saved appended to every message: where the session is saved, or that nothing is
/// @throws ite::IoError naming the trial, the field, the value received (cut) and what was
///         expected
[[nodiscard]] RobotReply parse_robot_reply(std::string_view line, std::int64_t trial,
                                           std::string_view saved = "");

}  // namespace ite::adapt
