#include "ite/adapt/robot_protocol.hpp"

#include <cmath>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "ite/core/error.hpp"

namespace ite::adapt {

RobotReply parse_robot_reply(std::string_view line_view, std::int64_t trial,
                             std::string_view saved) {
  const std::string line(line_view);
  const std::string where = fmt::format(
      "robot reply to trial {} ('{}')", trial, line.size() > 80 ? line.substr(0, 80) + "..." : line);
  const auto fail = [&](const std::string& what) {
    return IoError(fmt::format("{}: {}{}", where, what, saved));
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception&) {
    throw fail(fmt::format("not JSON, expected {{\"trial\": {}, \"performance\": x}}", trial));
  }
  if (!j.is_object()) {
    throw fail(fmt::format("not a JSON object, expected {{\"trial\": {}, \"performance\": x}}",
                           trial));
  }
  const auto field = [&](const char* key) {
    const std::string text = j[key].dump();
    return text.size() > 40 ? text.substr(0, 40) + "..." : text;
  };
  if (!j.contains("trial") || !j["trial"].is_number_integer()) {
    throw fail(j.contains("trial")
                   ? fmt::format("'trial' is {}, expected the integer {}", field("trial"), trial)
                   : fmt::format("missing integer field 'trial' (expected {})", trial));
  }
  // compared as the number it is (an unsigned above 2^63 must not wrap around)
  const bool same_trial = j["trial"].is_number_unsigned()
                              ? trial >= 0 && j["trial"].get<std::uint64_t>()
                                                   == static_cast<std::uint64_t>(trial)
                              : j["trial"].get<std::int64_t>() == trial;
  if (!same_trial) {
    throw fail(fmt::format("answers trial {}, expected trial {}", field("trial"), trial));
  }
  RobotReply reply;
  if (j.contains("retry")) {
    if (!j["retry"].is_boolean()) {
      throw fail(fmt::format("'retry' is {}, expected true or false", field("retry")));
    }
    reply.retry = j["retry"].get<bool>();
  }
  const bool has_performance = j.contains("performance");
  if (reply.retry) {
    if (has_performance) {
      // a retry records nothing: an answer that also measures is ambiguous
      throw fail(fmt::format("'retry': true with 'performance' {}: a retry records nothing; "
                             "send either {{\"trial\": {}, \"retry\": true}} or a performance",
                             field("performance"), trial));
    }
    return reply;
  }
  if (!has_performance || !j["performance"].is_number()
      || !std::isfinite(j["performance"].get<double>())) {
    throw fail(fmt::format("expected a finite number in 'performance' (or \"retry\": true), "
                           "got {}",
                           has_performance ? field("performance") : std::string("none")));
  }
  reply.performance = j["performance"].get<double>();
  return reply;
}

}  // namespace ite::adapt
