// The arm experiment in the library (no physics engine): the paper's 14 conditions, resume of an
// interrupted experiment to the same files as an uninterrupted one, refusals, thread counts, and
// the summary statistics against a brute-force computation from raw.csv.
#include "ite/experiments/arm_experiment.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kTrials = 6;
constexpr int kReplicates = 2;

fs::path arm_map() { return fs::path(ITE_TEST_DATA_DIR) / ".." / ".." / "data" / "maps" / "arm"; }

fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("ite_arm_experiment_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ArmExperimentOptions options(const fs::path& dir, int replicates = kReplicates) {
  return {.dir = dir, .map = arm_map(), .replicates = replicates, .trials = kTrials, .seed = 3};
}

/// a folder removed at exit
struct TempDir {
  explicit TempDir(fs::path p) : path(std::move(p)) {}
  fs::path path;
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() { fs::remove_all(path); }
};

/// the uninterrupted experiment, run once per test process for the tests that compare with it
const fs::path& whole_dir() {
  static const TempDir dir([] {
    const fs::path d = fresh_dir("whole");
    ArmExperiment e = ArmExperiment::open(options(d));
    e.run(2);
    (void)e.summarise();
    return d;
  }());
  return dir.path;
}

TEST(ArmExperimentTest, RunsThePapersFourteenConditions) {
  const fs::path dir = fresh_dir("conditions");
  const ArmExperiment e = ArmExperiment::open(options(dir, 1));
  ASSERT_EQ(e.conditions().size(), 14U);  // ITE_SPEC.md, "Robotic arm"
  EXPECT_EQ(e.num_cells(), 14U);
  EXPECT_EQ(e.num_pending(), 14U);
  // 45 degrees stuck or offset, single and combined (Extended Data Fig. 7b)
  for (const auto& c : e.conditions()) {
    ASSERT_FALSE(c.damage.joints.empty()) << c.name;
    EXPECT_LE(c.damage.joints.size(), 2U);
    for (const auto& j : c.damage.joints) {
      EXPECT_EQ(j.angle_deg, 45.0) << c.name;
    }
  }
  EXPECT_EQ(e.conditions().front().name, "stuck:5");
  EXPECT_EQ(e.conditions().back().name, "stuck:3,offset:2");
  EXPECT_TRUE(fs::exists(dir / "experiment.json"));
  EXPECT_TRUE(fs::is_directory(dir / "cells"));
  fs::remove_all(dir);
}

TEST(ArmExperimentTest, AnInterruptedExperimentResumesToTheSameFiles) {
  const fs::path dir = fresh_dir("resumed");
  {
    ArmExperiment e = ArmExperiment::open(options(dir));
    std::atomic<bool> stop{false};
    e.run(2, [&](std::size_t done, std::size_t) { stop = done >= 9; }, &stop);
    EXPECT_GE(e.num_pending(), 1U);
    EXPECT_LE(e.num_pending(), 28U - 9U);
  }
  // a new process: the cells on disk are kept, the others run
  ArmExperiment again = ArmExperiment::open(options(dir));
  EXPECT_LE(again.num_pending(), 28U - 9U);
  std::size_t ran = 0;
  again.run(1, [&](std::size_t done, std::size_t total) {
    ran = done;
    EXPECT_EQ(total, again.num_pending());
  });
  EXPECT_EQ(again.num_pending(), 0U);
  (void)again.summarise();
  for (const char* f : {"raw.csv", "summary.csv", "experiment.json"}) {
    EXPECT_EQ(read(dir / f), read(whole_dir() / f)) << f;
  }
  EXPECT_GT(ran, 0U);
  fs::remove_all(dir);
}

TEST(ArmExperimentTest, ResultsDoNotDependOnTheThreadCount) {
  const fs::path dir = fresh_dir("threads");
  ArmExperiment e = ArmExperiment::open(options(dir));
  e.run(1);
  (void)e.summarise();
  EXPECT_EQ(read(dir / "raw.csv"), read(whole_dir() / "raw.csv"));
  fs::remove_all(dir);
}

TEST(ArmExperimentTest, MoreReplicatesKeepTheCellsDone) {
  const fs::path dir = fresh_dir("grow");
  {
    ArmExperiment e = ArmExperiment::open(options(dir, 1));
    e.run(2);
  }
  ArmExperiment more = ArmExperiment::open(options(dir, kReplicates));
  EXPECT_EQ(more.num_pending(), 14U);
  more.run(2);
  (void)more.summarise();
  EXPECT_EQ(read(dir / "raw.csv"), read(whole_dir() / "raw.csv"));
  fs::remove_all(dir);
}

TEST(ArmExperimentTest, AFolderOfOtherSettingsIsRefused) {
  ArmExperimentOptions other = options(whole_dir());
  other.trials = kTrials + 1;
  EXPECT_THAT([&] { (void)ArmExperiment::open(other); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr(
                  "holds an experiment with trials = 6, this run has 7; choose another "
                  "directory")));
  other = options(whole_dir());
  other.seed = 4;
  EXPECT_THAT([&] { (void)ArmExperiment::open(other); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("with seed = 3, this run has 4")));
}

TEST(ArmExperimentTest, AMapOfAnotherRobotIsRefused) {
  ArmExperimentOptions bad = options(fresh_dir("bad_map"));
  bad.map = fs::path(ITE_TEST_DATA_DIR) / ".." / ".." / "data" / "maps" / "hexapod_duty";
  EXPECT_THAT([&] { (void)ArmExperiment::open(bad); },
              ::testing::ThrowsMessage<ConfigError>(HasSubstr("expected an arm map")));
}

TEST(ArmExperimentTest, ARowOfACellEqualsItsRunComputedAgain) {
  const ArmExperiment e = ArmExperiment::open(options(whole_dir()));
  const std::string cell = read(whole_dir() / "cells" / "c03_r0001.csv");
  const std::vector<ArmCellRow> rows =
      run_arm_cell(e.map(), e.conditions()[3].damage, arm_cell_seed(3, 3, 1), kTrials);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].method, "ite");
  EXPECT_EQ(rows[1].method, "bo");
  for (const ArmCellRow& r : rows) {
    EXPECT_THAT(cell, HasSubstr(fmt::format(",{},{},{},", r.method, r.target.x_m, r.target.y_m)));
    EXPECT_THAT(cell, HasSubstr(fmt::format(",{},{},{}\n", r.trials_to_success,
                                            r.final_distance_m, kTrials)));
  }
}

// ---- the summary against a brute-force computation from raw.csv ---------------------------------

struct RawRow {
  int condition{0};
  std::string method;
  bool success{false};
  int trials_to_success{0};
  double distance{0.0};
};

std::vector<RawRow> raw_rows(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<RawRow> rows;
  while (std::getline(in, line)) {
    // condition_index,"name",replicate,method,tx,ty,success,trials_to_success,distance,trials
    std::vector<std::string> f;
    std::string field;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        f.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    f.push_back(field);
    EXPECT_EQ(f.size(), 10U) << line;
    rows.push_back({std::stoi(f[0]), f[3], f[6] == "1", std::stoi(f[7]), std::stod(f[8])});
  }
  return rows;
}

// the median by its definition: the middle value, or the mean of the middle two
double brute_median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[(n - 1) / 2] : (v[n / 2 - 1] + v[n / 2]) / 2.0;
}

TEST(ArmExperimentTest, TheSummaryIsTheBruteForceStatisticsOfRawCsv) {
  const ArmExperiment e = ArmExperiment::open(options(whole_dir()));
  const ArmSummary s = e.summarise();
  const std::vector<RawRow> rows = raw_rows(whole_dir() / "raw.csv");
  ASSERT_EQ(rows.size(), 14U * kReplicates * 2);
  std::map<std::string, std::vector<double>> trials;
  std::map<std::string, std::vector<double>> distance;
  std::map<std::string, int> successes;
  for (const RawRow& r : rows) {
    EXPECT_EQ(r.success, r.trials_to_success > 0);
    trials[r.method].push_back(r.success ? r.trials_to_success : kTrials + 1);
    distance[r.method].push_back(r.distance);
    successes[r.method] += r.success ? 1 : 0;
  }
  EXPECT_EQ(s.num_runs, 28U);
  EXPECT_EQ(s.ite_successes, successes["ite"]);
  EXPECT_EQ(s.bo_successes, successes["bo"]);
  EXPECT_DOUBLE_EQ(s.json["ite_success_rate"].get<double>(), successes["ite"] / 28.0);
  EXPECT_DOUBLE_EQ(s.json["bo_success_rate"].get<double>(), successes["bo"] / 28.0);
  EXPECT_DOUBLE_EQ(s.json["ite_median_trials"].get<double>(), brute_median(trials["ite"]));
  EXPECT_DOUBLE_EQ(s.json["bo_median_trials"].get<double>(), brute_median(trials["bo"]));
  EXPECT_DOUBLE_EQ(s.json["ite_median_distance_m"].get<double>(), brute_median(distance["ite"]));
  EXPECT_DOUBLE_EQ(s.json["bo_median_distance_m"].get<double>(), brute_median(distance["bo"]));
  EXPECT_EQ(s.json["trials"], kTrials);
  EXPECT_EQ(s.json["replicates"], kReplicates);
  // per condition: summary.csv's row c
  std::istringstream csv(read(whole_dir() / "summary.csv"));
  std::string line;
  std::getline(csv, line);
  for (int c = 0; c < 14; ++c) {
    ASSERT_TRUE(std::getline(csv, line));
    std::vector<double> t[2];
    std::vector<double> d[2];
    int ok[2] = {0, 0};
    for (const RawRow& r : rows) {
      if (r.condition == c) {
        const int m = r.method == "ite" ? 0 : 1;
        t[m].push_back(r.success ? r.trials_to_success : kTrials + 1);
        d[m].push_back(r.distance);
        ok[m] += r.success ? 1 : 0;
      }
    }
    const std::string expected = fmt::format(
        "{},\"{}\",{},{},{},{},{},{},{}", c, e.conditions()[static_cast<std::size_t>(c)].name,
        kReplicates, ok[0] / double{kReplicates}, ok[1] / double{kReplicates},
        brute_median(t[0]), brute_median(t[1]), brute_median(d[0]), brute_median(d[1]));
    EXPECT_EQ(line, expected);
  }
}

}  // namespace
}  // namespace ite::experiments
