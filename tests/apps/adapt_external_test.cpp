// `ite adapt --external` end to end: the test plays the robot's driver over the JSON-lines
// protocol (docs/robot_protocol.md) with the simulator, including retries, malformed replies and
// a resumed session.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/cli_runner.hpp"

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

/// `ite adapt --external --quiet ARGS`, connected to the test
class Session : public ite::test::PipedCli {
 public:
  explicit Session(const std::string& args)
      : PipedCli("adapt --external --quiet " + args) {}
};

/// the simulated damaged robot: `ite eval` in the 2015 adaptation variant
double measure(const nlohmann::json& params) {
  std::ostringstream p;
  p.precision(17);
  for (const auto& v : params) {
    p << v.get<double>() << ' ';
  }
  const std::string cmd = std::string(ITE_CLI_PATH) +
                          " eval --variant adaptation --json --damage missing:1 --params '" +
                          p.str() + "'";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) {
    out.append(buf.data(), n);
  }
  pclose(pipe);
  return nlohmann::json::parse(out)["fitness"].get<double>();
}

/// the robot's answer: the first trial "fails" (0 m) so that every session has a second trial
/// whatever the map; the others are measured on the simulated damaged robot
double answer(const nlohmann::json& m) {
  return m["trial"].get<int>() == 1 ? 0.0 : measure(m["params"]);
}

/// plays the robot until ite is done; returns ite's final message
nlohmann::json play(Session& s) {
  while (true) {
    const nlohmann::json m = s.read();
    if (m.is_null() || m.contains("done")) {
      return m;
    }
    s.write(nlohmann::json{{"trial", m["trial"]}, {"performance", answer(m)}}.dump());
  }
}

fs::path log_path(const std::string& name) {
  const auto p = fs::temp_directory_path() / ("ite_external_" + std::to_string(::getpid()) + "_" + name + ".json");
  fs::remove(p);
  return p;
}

TEST(AdaptExternalTest, ASessionRunsOverTheProtocolAndRetriesAreHonoured) {
  const auto log = log_path("plain");
  Session s("--log " + log.string());
  const nlohmann::json first = s.read();
  ASSERT_EQ(first["trial"], 1);
  EXPECT_EQ(first["params"].size(), 36u);
  EXPECT_EQ(first["descriptor"].size(), 6u);
  EXPECT_TRUE(first["predicted"].is_number());
  // the robot could not run it: ite sends the same trial again
  s.write(R"({"trial": 1, "retry": true})");
  const nlohmann::json again = s.read();
  EXPECT_EQ(again, first);
  s.write(nlohmann::json{{"trial", 1}, {"performance", answer(again)}}.dump());
  const nlohmann::json done = play(s);
  ASSERT_FALSE(done.is_null());
  EXPECT_EQ(done["done"], true);
  EXPECT_GE(done["trials"].get<int>(), 1);
  EXPECT_EQ(done["best_params"].size(), 36u);
  EXPECT_EQ(s.finish().first, 0);
  // the log holds every trial
  std::ifstream in(log);
  const auto state = nlohmann::json::parse(in);
  EXPECT_EQ(state["observations"].size(), done["trials"].get<std::size_t>());
}

TEST(AdaptExternalTest, MalformedRepliesGiveAClearErrorAndTheSessionResumes) {
  const auto reference = log_path("reference");
  Session straight("--log " + reference.string());
  const nlohmann::json expected = play(straight);
  ASSERT_EQ(straight.finish().first, 0);

  const auto log = log_path("broken");
  {
    Session s("--log " + log.string());
    const nlohmann::json m = s.read();
    s.write(nlohmann::json{{"trial", 1}, {"performance", answer(m)}}.dump());
    const nlohmann::json second = s.read();
    ASSERT_EQ(second["trial"], 2);
    s.write("this is not json");
    const auto [code, err] = s.finish();
    EXPECT_EQ(code, 1);
    EXPECT_THAT(err, HasSubstr("robot reply to trial 2"));
    EXPECT_THAT(err, HasSubstr("not JSON"));
    EXPECT_THAT(err, HasSubstr("--resume " + log.string()));
  }
  {
    Session s("--resume " + log.string());
    const nlohmann::json m = s.read();
    EXPECT_EQ(m["trial"], 2) << "the saved session continues with the unanswered trial";
    s.write(R"({"trial": 7, "performance": 0.3})");
    const auto [code, err] = s.finish();
    EXPECT_EQ(code, 1);
    EXPECT_THAT(err, HasSubstr("answers trial 7, expected trial 2"));
  }
  {
    Session s("--resume " + log.string());
    (void)s.read();
    s.write(R"({"trial": 2, "performance": "fast"})");
    EXPECT_THAT(s.finish().second, HasSubstr("expected a finite number in 'performance'"));
  }
  {
    Session s("--resume " + log.string());
    (void)s.read();
    const auto [code, err] = s.finish();  // the driver hangs up
    EXPECT_EQ(code, 1);
    EXPECT_THAT(err, HasSubstr("closed the connection before answering trial 2"));
  }
  Session s("--resume " + log.string());
  // the first message is trial 2 again: play from there
  const nlohmann::json resumed = play(s);
  ASSERT_EQ(s.finish().first, 0);
  EXPECT_EQ(resumed, expected) << "the interrupted session ends as the uninterrupted one";
}

}  // namespace
