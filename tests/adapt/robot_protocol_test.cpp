// The robot protocol's reply parser (docs/robot_protocol.md): what it accepts, and that every
// refusal names the trial, the field and what was expected.
#include "ite/adapt/robot_protocol.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "ite/core/error.hpp"

namespace ite::adapt {
namespace {

using testing::HasSubstr;

std::string refusal(const std::string& line, std::int64_t trial = 3) {
  try {
    (void)parse_robot_reply(line, trial, "; the session is saved in s.json");
  } catch (const IoError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << line;
  return "";
}

TEST(RobotProtocolTest, AMeasurementOrARetryIsAccepted) {
  const RobotReply m = parse_robot_reply(R"({"trial": 3, "performance": 0.75})", 3);
  EXPECT_FALSE(m.retry);
  EXPECT_EQ(m.performance, 0.75);
  const RobotReply negative = parse_robot_reply(R"({"performance": -1e-3, "trial": 3})", 3);
  EXPECT_EQ(negative.performance, -1e-3);
  const RobotReply integer = parse_robot_reply(R"({"trial": 3, "performance": 2})", 3);
  EXPECT_EQ(integer.performance, 2.0);
  EXPECT_TRUE(parse_robot_reply(R"({"trial": 3, "retry": true})", 3).retry);
  const RobotReply not_retry = parse_robot_reply(R"({"trial": 3, "retry": false, "performance": 1.5})", 3);
  EXPECT_FALSE(not_retry.retry);
  EXPECT_EQ(not_retry.performance, 1.5);
}

TEST(RobotProtocolTest, EveryRefusalNamesTheTrialTheFieldAndTheExpectation) {
  const std::string not_json = refusal("performance = 1");
  EXPECT_THAT(not_json, HasSubstr("robot reply to trial 3"));
  EXPECT_THAT(not_json, HasSubstr("not JSON"));
  EXPECT_THAT(not_json, HasSubstr("; the session is saved in s.json"));
  EXPECT_THAT(refusal("[3, 1.0]"), HasSubstr("not a JSON object"));
  EXPECT_THAT(refusal(R"({"performance": 1.0})"), HasSubstr("missing integer field 'trial'"));
  EXPECT_THAT(refusal(R"({"trial": "3", "performance": 1.0})"),
              HasSubstr("'trial' is \"3\", expected the integer 3"));
  EXPECT_THAT(refusal(R"({"trial": 4, "performance": 1.0})"),
              HasSubstr("answers trial 4, expected trial 3"));
  // 2^63 must not wrap around to a negative trial number
  EXPECT_THAT(refusal(R"({"trial": 9223372036854775808, "performance": 1.0})"),
              HasSubstr("answers trial 9223372036854775808"));
  EXPECT_THAT(refusal(R"({"trial": 3, "retry": "yes"})"),
              HasSubstr("'retry' is \"yes\", expected true or false"));
  EXPECT_THAT(refusal(R"({"trial": 3, "retry": true, "performance": 0.5})"),
              HasSubstr("a retry records nothing"));
  EXPECT_THAT(refusal(R"({"trial": 3, "retry": true, "performance": null})"),
              HasSubstr("a retry records nothing"));
  EXPECT_THAT(refusal(R"({"trial": 3})"), HasSubstr("got none"));
  EXPECT_THAT(refusal(R"({"trial": 3, "performance": null})"),
              HasSubstr("expected a finite number in 'performance'"));
  EXPECT_THAT(refusal(R"({"trial": 3, "performance": "fast"})"), HasSubstr("got \"fast\""));
  // a number beyond double's range is not JSON to the parser (nlohmann: out of range)
  EXPECT_THAT(refusal(R"({"trial": 3, "performance": 1e999})"), HasSubstr("not JSON"));
}

TEST(RobotProtocolTest, LongLinesAndValuesAreCutInMessages) {
  const std::string long_value(5000, 'x');
  const std::string message =
      refusal(R"({"trial": 3, "performance": ")" + long_value + R"("})");
  EXPECT_LT(message.size(), 400u) << message;
  EXPECT_THAT(message, HasSubstr("..."));
}

}  // namespace
}  // namespace ite::adapt
