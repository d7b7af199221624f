// End-to-end tests of `ite eval`: output formats, determinism across thread counts, and every
// bad-input path (one clear `error:` line, non-zero exit, never a crash).
#include <sys/wait.h>

#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>

namespace {

using testing::HasSubstr;

using ite::test::CliRun;
using ite::test::run_cli;

std::filesystem::path write_file(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_cli_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << content;
  return path;
}

std::string controller(double v) {
  std::string s;
  for (int i = 0; i < 36; ++i) {
    if (i > 0) {
      s += ' ';
    }
    s += std::to_string(v);
  }
  return s;
}

void expect_one_error_line(const CliRun& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, -1) << "must exit, not crash";
  EXPECT_THAT(r.err, testing::StartsWith("error: "));
  EXPECT_THAT(r.err, HasSubstr(needle));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(EvalCliTest, ReferenceGaitPrintsAReadableTable) {
  const CliRun r = run_cli("eval --reference");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("damage: intact"));
  EXPECT_THAT(r.out, HasSubstr("alive"));
  EXPECT_THAT(r.out, HasSubstr("1.27 m"));
  EXPECT_THAT(r.out, HasSubstr("0.40 0.50 0.43 0.45 0.50 0.36"));
  const CliRun d = run_cli("eval --reference --damage missing:1");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_THAT(d.out, HasSubstr("damage: missing:1"));
}

TEST(EvalCliTest, JsonHasTheDocumentedFieldsOnePerLine) {
  const CliRun r = run_cli("eval --reference --json --damage missing:0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["line"], 1);
  EXPECT_EQ(j["alive"], false);
  EXPECT_THAT(j["reason"].get<std::string>(), HasSubstr("body touched the ground"));
  const CliRun ok = run_cli("eval --reference --json");
  const auto k = nlohmann::json::parse(ok.out);
  EXPECT_EQ(k["alive"], true);
  EXPECT_EQ(k["descriptor"].size(), 6u);
  EXPECT_EQ(k["cell"].size(), 6u);
  EXPECT_NEAR(k["fitness"].get<double>(), 1.27, 0.05);
}

TEST(EvalCliTest, ParamsFileIsEvaluatedInInputOrderAndIndependentOfThreads) {
  std::string content = "# three controllers and the 2015 archive layout\n";
  content += controller(0.25) + "\n\n" + controller(0.5) + "\n";
  content += "0.1 0.2 0.3 0.4 0.5 0.6 1.0 " + controller(0.75) + "\n";
  const auto path = write_file("three.txt", content);
  const CliRun one = run_cli("eval --params-file " + path.string() + " --json --threads 1");
  const CliRun two = run_cli("eval --params-file " + path.string() + " --json --threads 2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(one.out, two.out) << "byte-identical";
  std::istringstream lines(one.out);
  std::string line;
  std::vector<int> numbers;
  while (std::getline(lines, line)) {
    numbers.push_back(nlohmann::json::parse(line)["line"].get<int>());
  }
  EXPECT_EQ(numbers, (std::vector<int>{2, 4, 5}));
  std::filesystem::remove(path);
}

TEST(EvalCliTest, BadInputsGiveOneClearErrorLine) {
  const auto bad_value = write_file("bad_value.txt", controller(0.5) + "\n" +
                                                         controller(0.5).replace(0, 8, "1.500000") +
                                                         "\n");
  expect_one_error_line(run_cli("eval --params-file " + bad_value.string()),
                        bad_value.string() + ":2: parameter p0 = '1.500000'");
  const auto bad_count = write_file("bad_count.txt", "0.5 0.5 0.5\n");
  expect_one_error_line(run_cli("eval --params-file " + bad_count.string()),
                        ":1: found 3 numbers, expected 36");
  expect_one_error_line(run_cli("eval --params \"" + controller(0.5) + " nan\""),
                        "found 37 numbers");
  expect_one_error_line(run_cli("eval --reference --damage missing:7"), "leg '7'");
  expect_one_error_line(run_cli("eval --reference --damage shortened:1:-1"), "factor '-1'");
  expect_one_error_line(run_cli("eval --reference --damage exploded:1"),
                        "unknown damage kind 'exploded'");
  expect_one_error_line(run_cli("eval --reference --slope 45"),
                        "--slope: '45': expected degrees in [-20, 20]");
  expect_one_error_line(run_cli("eval --params-file /nonexistent.txt"), "/nonexistent.txt");
  expect_one_error_line(run_cli("eval"), "exactly one of --reference, --params or --params-file");
  expect_one_error_line(run_cli("eval --reference --variant fast"), "--variant 'fast'");
  expect_one_error_line(run_cli("eval --reference --threads -2"), "--threads");
  std::filesystem::remove(bad_value);
  std::filesystem::remove(bad_count);
}

TEST(EvalCliTest, HelpListsTheSubcommandsAndFlags) {
  const CliRun r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("eval"));
  const CliRun e = run_cli("eval --help");
  EXPECT_EQ(e.exit_code, 0);
  for (const char* flag : {"--reference", "--params-file", "--damage", "--slope", "--threads",
                           "--json"}) {
    EXPECT_THAT(e.out, HasSubstr(flag));
  }
}

}  // namespace
