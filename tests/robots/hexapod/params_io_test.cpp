#include "ite/robots/hexapod/params_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite::robots::hexapod {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

std::string numbers(int n, double v) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    s += std::to_string(v) + " ";
  }
  return s;
}

std::filesystem::path write_temp(const std::string& name, const std::string& content) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_params_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << content;
  return path;
}

TEST(ParamsIoTest, ParsesThirtySixNumbersOrTheArchiveLayout) {
  const auto p = parse_params(numbers(36, 0.25), "test");
  for (double v : p) {
    EXPECT_DOUBLE_EQ(v, 0.25);
  }
  // 2015 archive line: 6 descriptor values, fitness (may be outside [0,1]), 36 parameters
  const auto q = parse_params("0.1 0.2 0.3 0.4 0.5 0.6 1.87 " + numbers(35, 0.5) + "1", "test");
  EXPECT_DOUBLE_EQ(q[0], 0.5);
  EXPECT_DOUBLE_EQ(q[35], 1.0);
}

TEST(ParamsIoTest, BadValuesNameTheSourceAndTheValue) {
  EXPECT_THAT([] { (void)parse_params(numbers(35, 0.5), "--params"); },
              ThrowsMessage<ConfigError>(HasSubstr("--params: found 35 numbers, expected 36")));
  EXPECT_THAT([] { (void)parse_params(numbers(35, 0.5) + "1.5", "f.txt:3"); },
              ThrowsMessage<ConfigError>(HasSubstr("f.txt:3: parameter p35 = '1.5'")));
  EXPECT_THAT([] { (void)parse_params(numbers(35, 0.5) + "nan", "x"); },
              ThrowsMessage<ConfigError>(HasSubstr("value 36 ('nan') is not a number")));
  EXPECT_THAT([] { (void)parse_params(numbers(35, 0.5) + "abc", "x"); },
              ThrowsMessage<ConfigError>(HasSubstr("('abc') is not a number")));
  EXPECT_THAT([] { (void)parse_params(numbers(35, 0.5) + "-0.1", "x"); },
              ThrowsMessage<ConfigError>(HasSubstr("expected a number in [0, 1]")));
}

TEST(ParamsIoTest, FileSkipsBlankLinesAndCommentsAndKeepsLineNumbers) {
  // '#' starts a comment anywhere on a line, as in the arm's and the MJCF robots' files
  const auto path = write_temp("ok.txt", "# header\n\n" + numbers(36, 0.5) + "\n   # indented\n"
                                             + numbers(36, 1.0) + " # the second\n");
  const auto lines = read_params_file(path);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].line, 3);
  EXPECT_EQ(lines[1].line, 5);
  EXPECT_DOUBLE_EQ(lines[1].params[0], 1.0);
  std::filesystem::remove(path);
}

TEST(ParamsIoTest, FileErrorsNameThePathAndLine) {
  const auto bad = write_temp("bad.txt", numbers(36, 0.5) + "\n" + numbers(36, 2.0) + "\n");
  EXPECT_THAT([&] { (void)read_params_file(bad); },
              ThrowsMessage<ConfigError>(HasSubstr(bad.string() + ":2: parameter p0 = '2.0")));
  std::filesystem::remove(bad);
  EXPECT_THAT([] { (void)read_params_file("/nonexistent/params.txt"); },
              ThrowsMessage<IoError>(HasSubstr("/nonexistent/params.txt: cannot open")));
  const auto empty = write_temp("empty.txt", "# nothing\n\n");
  EXPECT_THAT([&] { (void)read_params_file(empty); },
              ThrowsMessage<ConfigError>(HasSubstr("no controllers")));
  std::filesystem::remove(empty);
}

}  // namespace
}  // namespace ite::robots::hexapod
