// End-to-end tests of `ite plot`: the figures are real image files, the adaptation replay is the
// adaptation that made the trace, and bad inputs get clear errors.
#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace {

using testing::HasSubstr;
using testing::Not;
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

/// The fields of one CSV line (double-quoted fields may hold commas).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (const char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

/// A CSV file as rows of column name -> field.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::istringstream in(read_file(p));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = csv_fields(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) {
      continue;
    }
    const std::vector<std::string> f = csv_fields(line);
    EXPECT_EQ(f.size(), header.size()) << p << ": " << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) {
      row[header[i]] = f[i];
    }
    rows.push_back(row);
  }
  return rows;
}

/// A small arm map run (no physics engine: well under a second).
fs::path arm_run(const fs::path& dir, const std::string& name, int seed) {
  const fs::path run = dir / name;
  const CliRun r = run_cli("map --robot arm --evals 2000 --seed " + std::to_string(seed) +
                           " --threads 1 --quiet --checkpoint-every 1 --out " + run.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return run;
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
  // the first of these damages under which M-BOA needs more than one trial with the shipped map
  // (the edited trace below needs a second trial; how many a damage needs depends on the map)
  std::string damage;
  for (const char* d : {"missing:3", "unpowered:2", "missing:1 --damage missing:4", "missing:2"}) {
    const CliRun a = run_cli("adapt --damage " + std::string(d) + " --seed 3 --quiet --trace " +
                             trace);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const std::string written = read_file(trace);
    if (std::count(written.begin(), written.end(), '\n') > 2) {  // the header and two trials
      damage = d;
      break;
    }
  }
  ASSERT_FALSE(damage.empty()) << "no damage needed more than one trial";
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
  ASSERT_FALSE(rest.empty()) << damage << " needs more than one trial";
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

// the table's numbers are each run's last stats row, the fitness sum QD-score + elites x offset
TEST(PlotCliTest, CompareDrawsRunsAndTabulatesTheirLastStatsRows) {
  constexpr double kArmQdScoreOffset = -3.0;  // the arm's archive: fitness >= -(pi/2)^2 rad^2
  constexpr double kTolerance = 1e-3;         // the table's 4-6 decimals
  const fs::path dir = scratch("compare");
  const fs::path a1 = arm_run(dir, "poly_s1", 1);
  const fs::path a2 = arm_run(dir, "poly_s2", 2);
  const fs::path b1 = arm_run(dir, "other_s1", 3);
  const fs::path out = dir / "figs" / "cmp.png";
  const CliRun r = run_cli("plot compare " + a1.string() + " " + a2.string() + " " +
                           b1.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_png(out, 1200, 700);
  expect_svg(dir / "figs" / "cmp.svg");
  EXPECT_THAT(r.out, HasSubstr("poly_s2"));
  const auto table = read_csv(dir / "figs" / "cmp.csv");
  ASSERT_EQ(table.size(), 3U);
  const std::vector<std::pair<fs::path, std::string>> expected{
      {a1, "poly"}, {a2, "poly"}, {b1, "other"}};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const auto& [run, group] = expected[k];
    const auto stats = read_csv(run / "stats.csv");
    ASSERT_FALSE(stats.empty());
    const auto& last = stats.back();
    const auto& row = table[k];
    EXPECT_EQ(row.at("run"), run.filename().string());
    EXPECT_EQ(row.at("group"), group);
    EXPECT_EQ(row.at("emitter"), "polynomial");
    EXPECT_EQ(row.at("evaluations"), last.at("evaluations"));
    EXPECT_EQ(std::stoll(row.at("evaluations")), 2000);
    EXPECT_EQ(row.at("elites"), last.at("elites"));
    EXPECT_NEAR(std::stod(row.at("coverage_pct")), 100.0 * std::stod(last.at("coverage")),
                kTolerance);
    EXPECT_NEAR(std::stod(row.at("fitness_sum")),
                std::stod(last.at("qd_score")) +
                    kArmQdScoreOffset * std::stod(last.at("elites")),
                kTolerance);
    EXPECT_NEAR(std::stod(row.at("best")), std::stod(last.at("best")), kTolerance);
    EXPECT_NEAR(std::stod(row.at("cpu_h")), std::stod(last.at("cpu_s")) / 3600.0, kTolerance);
  }
  // --group emitter puts all three in one group; --label renames one run's group
  const CliRun g = run_cli("plot compare " + a1.string() + " " + b1.string() +
                           " --group emitter --label solo=" + b1.string() + " --out " +
                           (dir / "figs" / "g.svg").string());
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const auto grouped = read_csv(dir / "figs" / "g.csv");
  ASSERT_EQ(grouped.size(), 2U);
  EXPECT_EQ(grouped[0].at("group"), "polynomial");
  EXPECT_EQ(grouped[1].at("group"), "solo");
  expect_png(dir / "figs" / "g.png", 1200, 700);
  fs::remove_all(dir);
}

// --at N: each run's last stats row at or before N (equal budgets), runs short of N left out
TEST(PlotCliTest, CompareTabulatesRunsAtEqualBudgets) {
  const fs::path dir = scratch("compare_at");
  const fs::path a = arm_run(dir, "a_s1", 1);
  const fs::path b = arm_run(dir, "b_s1", 2);
  const CliRun r = run_cli("plot compare " + a.string() + " " + b.string() +
                           " --at 1000 --at 5000 --out " + (dir / "figs" / "cmp.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto table = read_csv(dir / "figs" / "cmp.csv");
  ASSERT_EQ(table.size(), 2U);  // 5000 is beyond both runs' 2000
  for (std::size_t k = 0; k < 2; ++k) {
    const fs::path run = k == 0 ? a : b;
    // the expected row, found independently: the last with evaluations <= 1000
    std::map<std::string, std::string> expected;
    for (const auto& row : read_csv(run / "stats.csv")) {
      if (std::stoll(row.at("evaluations")) <= 1000) {
        expected = row;
      }
    }
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(table[k].at("at_evaluations"), "1000");
    EXPECT_EQ(table[k].at("run"), run.filename().string());
    EXPECT_EQ(table[k].at("evaluations"), expected.at("evaluations"));
    EXPECT_EQ(table[k].at("elites"), expected.at("elites"));
    EXPECT_LT(std::stoll(expected.at("evaluations")), 2000);
  }
  EXPECT_THAT(r.out, HasSubstr("a_s1: has not reached 5000 evaluations (its last stats row: "
                               "2000)"));
  const CliRun bad = run_cli("plot compare " + a.string() + " --at 0 --out " +
                             (dir / "figs" / "bad.png").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--at 0: expected a number of evaluations >= 1"));
  fs::remove_all(dir);
}

// a copy of the shipped map whose stats.csv has no cpu_s column, as the runs before the column
fs::path run_without_cpu_time(const fs::path& dir) {
  const fs::path old = dir / "hexapod_duty";
  fs::create_directories(old);
  for (const auto& entry : fs::directory_iterator(kShippedMap)) {
    if (entry.path().filename() != "stats.csv") {
      fs::copy_file(entry.path(), old / entry.path().filename());
    }
  }
  std::istringstream lines(read_file(fs::path(kShippedMap) / "stats.csv"));
  std::ofstream out(old / "stats.csv");
  std::ptrdiff_t cpu_column = -1;
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string f; std::getline(split, f, ',');) {
      fields.push_back(f);
    }
    if (cpu_column < 0) {
      const auto at = std::find(fields.begin(), fields.end(), "cpu_s");
      cpu_column = at == fields.end() ? static_cast<std::ptrdiff_t>(fields.size())
                                      : at - fields.begin();
    }
    std::string kept;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (static_cast<std::ptrdiff_t>(k) != cpu_column) {
        kept += (kept.empty() ? "" : ",") + fields[k];
      }
    }
    out << kept << '\n';
  }
  return old;
}

// a run from before the cpu_s column: against wall time, with a note
TEST(PlotCliTest, CompareTakesRunsWithoutCpuTime) {
  constexpr double kHexapodQdScoreOffset = -1.0;
  constexpr double kTolerance = 1e-3;
  const fs::path dir = scratch("compare_old");
  const fs::path arm = arm_run(dir, "arm_s1", 1);
  const std::string old = run_without_cpu_time(dir).string();
  ASSERT_THAT(read_file(fs::path(old) / "stats.csv"), Not(HasSubstr("cpu_s")));
  CliRun r = run_cli("plot compare " + old + " --paper --out " + (dir / "old.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("hexapod_duty: no cpu_s column"));
  EXPECT_THAT(r.out, HasSubstr("wall-clock time"));
  expect_png(dir / "old.png", 1200, 700);
  const auto table = read_csv(dir / "old.csv");
  ASSERT_EQ(table.size(), 1U);
  const auto last = read_csv(fs::path(old) / "stats.csv").back();
  EXPECT_EQ(table[0].at("evaluations"), last.at("evaluations"));
  EXPECT_NEAR(std::stod(table[0].at("fitness_sum")),
              std::stod(last.at("qd_score")) + kHexapodQdScoreOffset * std::stod(last.at("elites")),
              kTolerance);
  EXPECT_EQ(table[0].at("cpu_h"), "");
  EXPECT_NEAR(std::stod(table[0].at("wall_h")), std::stod(last.at("elapsed_s")) / 3600.0,
              kTolerance);
  // beside a run with cpu_s, the old run is left out of the CPU-time row
  r = run_cli("plot compare " + old + " " + arm.string() + " --out " +
              (dir / "mixed.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("not in the CPU-time row"));
  // the paper's reference lines are the hexapod's
  r = run_cli("plot compare " + arm.string() + " --paper --out " + (dir / "arm.png").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("is a map of the arm"));
  fs::remove_all(dir);
}

TEST(PlotCliTest, CompareBadInputsNameTheFile) {
  const fs::path dir = scratch("compare_errors");
  const fs::path run = arm_run(dir, "arm_s1", 1);
  const std::string out = " --out " + (dir / "cmp.png").string();
  // a folder without stats.csv
  fs::create_directories(dir / "empty");
  CliRun r = run_cli("plot compare " + run.string() + " " + (dir / "empty").string() + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr((dir / "empty").string() + ": no stats.csv"));
  // a stats.csv without the best column
  fs::create_directories(dir / "nobest");
  std::string stats = read_file(run / "stats.csv");
  stats.replace(stats.find(",best,"), 6, ",top,");
  std::ofstream(dir / "nobest" / "stats.csv") << stats;
  r = run_cli("plot compare " + (dir / "nobest").string() + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr((dir / "nobest" / "stats.csv").string() + ": no 'best' column"));
  // a damaged row (a data file, not the command, is wrong: exit code 1)
  fs::create_directories(dir / "nan");
  std::ofstream(dir / "nan" / "stats.csv")
      << "generation,evaluations,batch_size,invalid,new,improved,elites,coverage,best,mean,"
         "qd_score,elapsed_s,cpu_s\n1,400,400,0,10,0,10,0.001,x,0.1,20,1.0,2.0\n";
  r = run_cli("plot compare " + (dir / "nan").string() + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("stats.csv:2: column 'best' is 'x', expected a number"));
  // a figure (or its table) inside a run directory would sit among the run's files
  r = run_cli("plot compare " + run.string() + " --out " + (run / "stats.png").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("inside the run directory"));
  EXPECT_TRUE(fs::exists(run / "stats.csv"));
  r = run_cli("plot compare " + run.string() + " --out " + (dir / "cmp.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cmp.txt: expected a file ending in .png, .svg or .pdf"));
  r = run_cli("plot compare " + run.string() + " --label x=" + (dir / "empty").string() + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("is not one of the runs compared"));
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
