// End-to-end tests of `ite plot`: the figures are real image files, the adaptation replay is the
// adaptation that made the trace, and bad inputs get clear errors.
#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

using ite::test::CliRun;
using ite::test::read_file;
using ite::test::run_cli;

const std::string kShippedMap = std::string(ITE_SOURCE_DATA_DIR) + "/maps/hexapod_duty";

fs::path scratch(const std::string& name) { return ite::test::scratch_dir("plot_test", name); }

std::uint32_t be32(const std::string& s, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at])) << 24U) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 1])) << 16U) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 2])) << 8U) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[at + 3]));
}

/// A PNG: the signature, an IHDR chunk first with the image size, an IEND chunk last.
void expect_png(const fs::path& p, std::uint32_t min_width, std::uint32_t min_height) {
  const std::string s = read_file(p);
  ASSERT_GT(s.size(), 33U) << p;
  EXPECT_EQ(s.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
  EXPECT_EQ(s.substr(12, 4), "IHDR") << p;
  EXPECT_GE(be32(s, 16), min_width) << p;
  EXPECT_GE(be32(s, 20), min_height) << p;
  EXPECT_EQ(s.substr(s.size() - 8, 4), "IEND") << p;
}

void expect_svg(const fs::path& p) {
  const std::string s = read_file(p);
  EXPECT_THAT(s, HasSubstr("<svg")) << p;
  EXPECT_THAT(s, HasSubstr("</svg>")) << p;
}

TEST(PlotCliTest, MapFigureIsAPngOrSvgOfTheMap) {
  const fs::path dir = scratch("map");
  const CliRun r = run_cli("plot map " + kShippedMap + " --out " + (dir / "map.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("entries"));
  expect_png(dir / "map.png", 600, 600);
  const CliRun s = run_cli("plot map " + kShippedMap + " --out " + (dir / "map.svg").string());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  expect_svg(dir / "map.svg");
  fs::remove_all(dir);
}

TEST(PlotCliTest, AdaptFiguresReplayTheTraceExactly) {
  const fs::path dir = scratch("adapt");
  const std::string trace = (dir / "trace.csv").string();
  const CliRun a = run_cli("adapt --damage missing:3 --seed 3 --quiet --trace " + trace);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  // the replay checks every trial's recorded prediction against M-BOA's: success means exact
  const CliRun r = run_cli("plot adapt " + trace + " --out " + (dir / "figs").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"predicted", "predicted_normalised"}) {
    expect_png(dir / "figs" / (std::string(name) + ".png"), 400, 300);
    expect_svg(dir / "figs" / (std::string(name) + ".svg"));
  }
  // a trace whose first observation was edited: trial 2's recorded prediction no longer follows
  std::istringstream lines(read_file(trace));
  std::string header;
  std::getline(lines, header);
  std::string first;
  std::string rest;
  std::getline(lines, first);
  std::getline(lines, rest, '\0');
  ASSERT_FALSE(rest.empty()) << "missing:3 needs more than one trial";
  std::vector<std::string> fields;
  std::stringstream fs_first(first);
  for (std::string f; std::getline(fs_first, f, ',');) {
    fields.push_back(f);
  }
  ASSERT_EQ(header.rfind("trial,entry,cell,prior,predicted_mean,predicted_stddev,ucb,measured,"
                         "observed,", 0), 0U) << header;
  fields[8] = "0.987";  // observed
  std::string edited;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    edited += (i > 0 ? "," : "") + fields[i];
  }
  const std::string text = header + "\n" + edited + "\n" + rest;
  std::ofstream(dir / "edited.csv") << text;
  const CliRun bad = run_cli("plot adapt " + (dir / "edited.csv").string() + " --out " +
                             (dir / "figs2").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("edited.csv: trial 2 recorded a predicted mean of"));
  fs::remove_all(dir);
}

TEST(PlotCliTest, ArmMapAndAdaptationFigures) {
  const fs::path dir = scratch("arm");
  const std::string arm_map = std::string(ITE_SOURCE_DATA_DIR) + "/maps/arm";
  CliRun r = run_cli("plot map " + arm_map + " --out " + (dir / "arm.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir / "arm.png", 500, 500);
  const std::string trace = (dir / "arm_trace.csv").string();
  r = run_cli("adapt --robot arm --damage stuck:3 --quiet --trace " + trace);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // the arm's M-BOA (its prior: -distance to the target) replays every recorded prediction
  r = run_cli("plot adapt " + trace + " --out " + (dir / "figs").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir / "figs" / "predicted.png", 400, 300);
  // an arm trace over the hexapod's map is refused
  r = run_cli("plot adapt " + trace + " --map " + kShippedMap + " --out " +
              (dir / "figs2").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("a trace of the arm with a map of the hexapod"));
  fs::remove_all(dir);
}

TEST(PlotCliTest, ProgressFigureFromTheRunsStats) {
  const fs::path dir = scratch("progress");
  const CliRun r = run_cli("plot progress " + kShippedMap + " --out " +
                           (dir / "progress.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(dir / "progress.png", 1000, 300);
  fs::remove_all(dir);
}

TEST(PlotCliTest, BadInputsGiveClearErrors) {
  const fs::path dir = scratch("errors");
  CliRun r = run_cli("plot map " + kShippedMap + " --out " + (dir / "map.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("map.txt: expected a file ending in .png, .svg or .pdf"));

  r = run_cli("plot progress " + dir.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no stats.csv"));

  std::ofstream(dir / "notrace.csv") << "a,b,c\n1,2,3\n";
  r = run_cli("plot adapt " + (dir / "notrace.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no 'trial' column"));

  std::ofstream(dir / "far.csv") << "trial,entry,cell,observed\n1,99999999,5,0.3\n";
  r = run_cli("plot adapt " + (dir / "far.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("entry 99999999 in cell 5, which is not an entry of the map"));

  std::ofstream(dir / "order.csv") << "trial,entry,cell,observed\n2,0,0,0.3\n";
  r = run_cli("plot adapt " + (dir / "order.csv").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("trial 2, expected 1"));
  fs::remove_all(dir);
}

}  // namespace
