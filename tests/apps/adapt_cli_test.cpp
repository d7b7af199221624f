// End-to-end tests of `ite adapt` on simulated damage with the shipped map.
#include <sys/wait.h>
#include <unistd.h>

#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

using ite::test::CliRun;
using ite::test::run_cli;

std::string params_text(const nlohmann::json& params) {
  std::ostringstream s;
  s.precision(17);
  for (const auto& p : params) {
    s << p.get<double>() << ' ';
  }
  return s.str();
}

nlohmann::json adapt_json(const std::string& args) {
  const CliRun r = run_cli("adapt --quiet --json " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(AdaptCliTest, ReportsTheDocumentedFieldsAndTheReferenceGait) {
  const auto j = adapt_json("--damage missing:1 --seed 3");
  for (const char* key : {"method", "trials", "stopped", "best_performance", "best_params",
                          "best_descriptor", "reference_performance"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["method"], "ite");
  EXPECT_GE(j["trials"].get<int>(), 1);
  EXPECT_LE(j["trials"].get<int>(), 20);
  EXPECT_EQ(j["best_params"].size(), 36u);
  EXPECT_EQ(j["best_descriptor"].size(), 6u);
  // the reference gait under the same damage, as `ite eval` computes it (adaptation variant)
  const CliRun ref = run_cli("eval --reference --damage missing:1 --variant adaptation --json");
  ASSERT_EQ(ref.exit_code, 0) << ref.err;
  EXPECT_DOUBLE_EQ(j["reference_performance"].get<double>(),
                   nlohmann::json::parse(ref.out)["fitness"].get<double>());
}

TEST(AdaptCliTest, WithoutNoiseTheBestPerformanceIsWhatTheBestControllerDoes) {
  const auto j = adapt_json("--damage missing:4 --noise none");
  const CliRun check = run_cli("eval --damage missing:4 --variant adaptation --json --params '" +
                               params_text(j["best_params"]) + "'");
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_DOUBLE_EQ(j["best_performance"].get<double>(),
                   nlohmann::json::parse(check.out)["fitness"].get<double>());
  // the stop rule: stopped early, or used the whole budget
  EXPECT_TRUE(j["stopped"].get<bool>() || j["trials"].get<int>() == 20);
}

TEST(AdaptCliTest, TheSeedFixesTheRunAndTheTraceIsWritten) {
  const auto trace = fs::temp_directory_path() / ("ite_adapt_test_" + std::to_string(getpid()) + "_trace.csv");
  fs::remove(trace);
  const CliRun a = run_cli("adapt --quiet --json --damage shortened:2 --seed 7 --trace " +
                           trace.string());
  const CliRun b = run_cli("adapt --quiet --json --damage shortened:2 --seed 7");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  std::ifstream in(trace);
  std::string header;
  std::getline(in, header);
  EXPECT_THAT(header, testing::StartsWith("trial,entry,cell,prior,predicted_mean"));
  int rows = 0;
  std::string line;
  while (std::getline(in, line)) {
    ++rows;
  }
  EXPECT_EQ(rows, nlohmann::json::parse(a.out)["trials"].get<int>());
}

TEST(AdaptCliTest, BaselinesUseTheirWholeBudget) {
  for (const char* method : {"random", "bo-noprior", "bo-params", "policy-gradient"}) {
    const auto j = adapt_json(std::string("--damage missing:2 --trials 4 --method ") + method);
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["trials"], 4) << method;
    EXPECT_EQ(j["best_params"].size(), 36u) << method;
  }
}

TEST(AdaptCliTest, BadInputsGiveClearErrors) {
  const CliRun method = run_cli("adapt --method magic");
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_THAT(method.err, HasSubstr("--method 'magic'"));
  const CliRun noise = run_cli("adapt --noise loud");
  EXPECT_EQ(noise.exit_code, 2);
  EXPECT_THAT(noise.err, HasSubstr("--noise 'loud'"));
  const CliRun map = run_cli("adapt --map /nonexistent/map");
  EXPECT_EQ(map.exit_code, 1);
  EXPECT_THAT(map.err, HasSubstr("/nonexistent/map"));
  const CliRun damage = run_cli("adapt --damage missing:9");
  EXPECT_EQ(damage.exit_code, 2);
  EXPECT_THAT(damage.err, HasSubstr("leg '9'"));
}

}  // namespace
