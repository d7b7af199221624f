// End-to-end tests of `ite experiment damage|knockouts|slopes` at a tiny scale: the summary's
// fields against the raw rows, figures and report written, and a restart redoing only what is
// missing and ending with the same results.
#include "apps/cli_runner.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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

fs::path scratch(const std::string& name) { return ite::test::scratch_dir("experiment_test", name); }

std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_file(p));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) {
      f.push_back(v);
    }
    rows.push_back(f);
  }
  return rows;
}

void expect_png(const fs::path& p) {
  const std::string s = read_file(p);
  ASSERT_GT(s.size(), 1000U) << p;
  EXPECT_EQ(s.substr(1, 3), "PNG") << p;
}

TEST(ExperimentCliTest, KnockoutsSummaryFollowsTheRawRowsAndResumeRedoesOnlyWhatIsMissing) {
  const fs::path dir = scratch("knockouts");
  const std::string args = "experiment knockouts --trials 3 --replicates 1 --only leg1 --only "
                           "leg4 --threads 2 --quiet --json --out " + dir.string();
  const CliRun r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["experiment"], "knockouts");
  EXPECT_EQ(s["adaptations"], 10);  // 2 conditions x 5 methods
  const auto rows = csv_rows(dir / "raw.csv");
  ASSERT_EQ(rows.size(), 10U);
  for (const char* m : {"ite", "random", "bo-noprior", "bo-params", "policy-gradient"}) {
    const nlohmann::json& jm = s["methods"][m];
    EXPECT_EQ(jm["n"], 2) << m;
    // median of the two rows' best measured performance (the curve ends there)
    std::vector<double> v;
    for (const auto& row : rows) {
      if (row[1] == m) {
        v.push_back(std::stod(row[8]));
        EXPECT_EQ(row[5], "3") << "every method runs the whole budget";
      }
    }
    ASSERT_EQ(v.size(), 2U);
    EXPECT_NEAR(jm["median_after_150"].get<double>(), (v[0] + v[1]) / 2.0, 1e-4) << m;
    EXPECT_NEAR(jm["median_after_17"].get<double>(), (v[0] + v[1]) / 2.0, 1e-4) << m;
    if (std::string(m) != "ite") {
      const double p = jm["p_vs_ite_after_17"].get<double>();
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0);
    }
  }
  for (const char* f : {"knockouts_progress.png", "knockouts_box.png"}) {
    expect_png(dir / f);
  }
  EXPECT_TRUE(fs::exists(dir / "knockouts_box.svg"));
  EXPECT_THAT(read_file(dir / "report.md"), HasSubstr("## The paper's claims and ours"));
  EXPECT_THAT(read_file(dir / "report.html"), HasSubstr("<img src=\"knockouts_box.png\""));

  // an interrupted run: the last three adaptations lost
  const std::string full = read_file(dir / "raw.csv");
  std::istringstream in(full);
  std::string kept;
  std::string line;
  for (int k = 0; k < 8 && std::getline(in, line); ++k) {  // header + 7 rows
    kept += line + "\n";
  }
  std::ofstream(dir / "raw.csv") << kept;
  const CliRun again = run_cli("experiment knockouts --trials 3 --replicates 1 --only leg1 "
                               "--only leg4 --threads 1 --out " + dir.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("7 already done"));
  EXPECT_THAT(again.err, HasSubstr("[   3/3]"));
  // the same results as the uninterrupted run, except the measured computation times
  const auto before = rows;
  const auto after = csv_rows(dir / "raw.csv");
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) {
    for (std::size_t c = 0; c < before[i].size(); ++c) {
      if (c != 10) {  // compute_s
        EXPECT_EQ(after[i][c], before[i][c]) << "row " << i << " column " << c;
      }
    }
  }
  // other settings in the same folder are refused
  const CliRun other = run_cli("experiment knockouts --trials 4 --replicates 1 --only leg1 "
                               "--quiet --out " + dir.string());
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("holds a run of other settings"));
  fs::remove_all(dir);
}

TEST(ExperimentCliTest, DamageExperimentBeatsTheFallingReferenceGait) {
  const fs::path dir = scratch("damage");
  const CliRun r = run_cli("experiment damage --replicates 2 --only leg3 --only C2 --quiet "
                           "--json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  ASSERT_EQ(s["conditions"].size(), 2U);
  for (const auto& c : s["conditions"]) {
    const auto& m = c["methods"]["ite"];
    EXPECT_EQ(m["n"], 2);
    EXPECT_GE(m["trials"]["median"].get<double>(), 1.0);
    EXPECT_LE(m["trials"]["median"].get<double>(), 20.0);
    EXPECT_NEAR(m["speed_m_s"].get<double>(), m["performance"]["median"].get<double>() / 5.0,
                1e-12);
    // at least the simulated trial time: 5 s per trial
    EXPECT_GE(m["adaptation_time_s"].get<double>(), 5.0 * m["trials"]["q25"].get<double>());
  }
  // without leg 3 the reference gait falls on its body (0 m); IT&E walks
  const auto& leg3 = s["conditions"][1]["methods"]["ite"];
  EXPECT_EQ(s["conditions"][1]["condition"], "leg3");
  EXPECT_EQ(leg3["reference"].get<double>(), 0.0);
  EXPECT_GT(leg3["performance"]["q25"].get<double>(), 0.2);
  EXPECT_EQ(leg3["beats_reference"], 2);
  EXPECT_EQ(s["claims"].size(), 2U);
  expect_png(dir / "damage.png");
  fs::remove_all(dir);
}

TEST(ExperimentCliTest, SlopesExperimentWritesItsFigure) {
  const fs::path dir = scratch("slopes");
  const CliRun r = run_cli("experiment slopes --only leg1@-10 --only leg1@+10 --trials 5 --quiet "
                           "--json --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  ASSERT_EQ(s["conditions"].size(), 2U);
  EXPECT_EQ(s["conditions"][0]["slope_deg"], -10.0);
  EXPECT_EQ(s["conditions"][1]["slope_deg"], 10.0);
  expect_png(dir / "slopes.png");
  fs::remove_all(dir);
}

TEST(ExperimentCliTest, DescriptorsExperimentBuildsOneMapPerDescriptor) {
  const fs::path dir = scratch("descriptors");
  const CliRun r = run_cli("experiment descriptors --map-evals 200 --trials 2 --only leg1 "
                           "--method duty --method leg_pitch --quiet --json --out " +
                           dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(r.out);
  EXPECT_EQ(s["baseline"], "duty");
  ASSERT_TRUE(s["methods"].contains("leg_pitch"));
  const double p = s["methods"]["leg_pitch"]["p_vs_duty_after_150"].get<double>();
  EXPECT_GE(p, 0.0);
  EXPECT_LE(p, 1.0);
  for (const char* d : {"duty", "leg_pitch"}) {
    const CliRun info = run_cli("map info --json " + (dir / "maps" / d).string());
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const nlohmann::json j = nlohmann::json::parse(info.out);
    EXPECT_EQ(j["descriptor"], d);
    EXPECT_EQ(j["evaluations"], 200);
  }
  expect_png(dir / "descriptors_box.png");
  fs::remove_all(dir);
}

TEST(ExperimentCliTest, BadInputsGiveClearErrors) {
  const fs::path dir = scratch("errors");
  CliRun r = run_cli("experiment damage --only leg9 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--only leg9: not a condition of damage (expected one of C1, C2"));
  r = run_cli("experiment knockouts --scale huge --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--scale 'huge': expected 'small' or 'paper'"));
  r = run_cli("experiment damage --method random --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--method random: not a method of ite experiment damage"));
  fs::remove_all(dir);
}

}  // namespace
