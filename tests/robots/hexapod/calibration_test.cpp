// Row-by-row and step-by-step comparison with the 2015 simulator's own evaluations
// (tests/data/ode2015_hexapod.tsv, ode2015_elites.tsv and ode2015_traces/, copies of
// ../shared/calibration/; see its README). The full comparison is in docs/calibration.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::robots::hexapod {
namespace {

// Thresholds below what docs/calibration.md measures on the full sets (random: 99.4 % same
// status, 96.7 % identical fitness, 99.6 % same cell; elites: 99.3 %, 97.2 %, 99.3 %), with room
// for the subsets' sampling; the targets are 99 %, 95 % and 98 %. Before the 2015 servo
// zero, the clone's zero velocities and the 2015 death-check order, the elites gave 79 %
// identical fitness and 93 % same cell.
constexpr double kMinSameStatus = 0.97;
constexpr double kMinIdenticalFitness = 0.93;
constexpr double kMinSameCell = 0.97;

struct Row {
  std::string set;
  std::string removed;
  std::string status;
  double fitness{0.0};
  std::array<double, kNumLegs> duty{};
  std::array<double, kNumParams> params{};
};

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream s(line);
  std::string field;
  while (std::getline(s, field, '\t')) {
    f.push_back(field);
  }
  return f;
}

std::vector<Row> read_rows(const std::string& file) {
  std::ifstream in(std::string(ITE_TEST_DATA_DIR) + "/" + file);
  EXPECT_TRUE(in.good()) << "cannot open " << file;
  std::vector<Row> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    if (header) {
      header = false;
      continue;
    }
    const std::vector<std::string> f = split_tabs(line);
    EXPECT_EQ(f.size(), 46u);
    Row r;
    r.set = f[0];
    r.removed = f[1];
    r.status = f[2];
    r.fitness = f[3] == "NA" ? 0.0 : std::stod(f[3]);
    for (std::size_t k = 0; k < kNumLegs; ++k) {
      r.duty[k] = f[4 + k] == "NA" ? 0.0 : std::stod(f[4 + k]);
    }
    for (std::size_t k = 0; k < kNumParams; ++k) {
      r.params[k] = std::stod(f[10 + k]);
    }
    rows.push_back(r);
  }
  return rows;
}

struct Agreement {
  int rows{0};
  int same_status{0};
  int both_alive{0};
  int identical_fitness{0};
  int same_cell{0};
};

/// Evaluates every `every`-th row of each (set, removed) group of `set` as the 2015 code did.
Agreement compare(const std::string& file, const std::string& set, int every) {
  std::map<std::string, std::vector<Row>> groups;
  std::map<std::string, int> seen;
  for (const Row& r : read_rows(file)) {
    if (r.set == set && seen[r.removed]++ % every == 0) {
      groups[r.removed].push_back(r);
    }
  }
  Agreement a;
  for (const auto& [removed, group] : groups) {
    const Damage damage = removed == "-" ? Damage{} : parse_damages({"missing:" + removed});
    const sim::RobotModel model = build_model(HexapodParams{}, damage);
    std::vector<std::array<double, kNumParams>> params;
    for (const Row& r : group) {
      params.push_back(r.params);
    }
    const auto results = evaluate_all(model, sim::WorldConfig{}, EvalConfig{}, params, 0);
    for (std::size_t i = 0; i < group.size(); ++i) {
      const TrialResult& ours = results[i];
      const Row& theirs = group[i];
      const std::string status = ours.alive()                                   ? "ok"
                                 : ours.status == TrialResult::Status::kDied ? "died"
                                                                               : "ode_error";
      ++a.rows;
      a.same_status += status == theirs.status ? 1 : 0;
      if (status == "ok" && theirs.status == "ok") {
        ++a.both_alive;
        a.identical_fitness += std::abs(ours.fitness_m - theirs.fitness) < 1e-9 ? 1 : 0;
        bool cell = true;
        for (std::size_t leg = 0; leg < kNumLegs; ++leg) {
          cell = cell && ours.cell[leg] == static_cast<int>(std::lround(4.0 * theirs.duty[leg]));
        }
        a.same_cell += cell ? 1 : 0;
      }
    }
  }
  return a;
}

void expect_agreement(const Agreement& a, int min_rows) {
  ASSERT_GT(a.rows, min_rows);
  EXPECT_GE(static_cast<double>(a.same_status) / a.rows, kMinSameStatus)
      << a.same_status << " of " << a.rows << " rows have the same status";
  ASSERT_GT(a.both_alive, min_rows / 2);
  EXPECT_GE(static_cast<double>(a.identical_fitness) / a.both_alive, kMinIdenticalFitness)
      << a.identical_fitness << " of " << a.both_alive << " rows have the same fitness";
  EXPECT_GE(static_cast<double>(a.same_cell) / a.both_alive, kMinSameCell)
      << a.same_cell << " of " << a.both_alive << " rows have the same cell";
}

TEST(HexapodCalibrationTest, AgreesRowByRowWithThe2015SimulatorOnRandomControllers) {
  // every third of the 300 intact and 2 x 100 damaged random controllers
  expect_agreement(compare("ode2015_hexapod.tsv", "random", 3), 150);
}

TEST(HexapodCalibrationTest, AgreesRowByRowWithThe2015SimulatorOnEliteGaits) {
  // every eighth of the 1,500 intact elites and of the 300 with leg 3 removed
  expect_agreement(compare("ode2015_elites.tsv", "elite", 8), 200);
}

// --- step by step, against the 2015 simulator's per-step traces ---

struct TraceStep {
  std::array<double, 3> position{};
  std::array<double, kNumJoints> angle{};  // NaN for a removed leg
};

/// Rows `init` and `trial` of a trace, indexed by physics step (0 = the clone before any step).
std::vector<TraceStep> read_trace(const std::string& name) {
  std::ifstream in(std::string(ITE_TEST_DATA_DIR) + "/ode2015_traces/" + name);
  EXPECT_TRUE(in.good()) << "cannot open " << name;
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split_tabs(line);
  const auto column = [&](const std::string& c) {
    const auto it = std::find(header.begin(), header.end(), c);
    EXPECT_NE(it, header.end()) << c;
    return static_cast<std::size_t>(it - header.begin());
  };
  std::vector<TraceStep> steps;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_tabs(line);
    if (f[column("phase")] == "settle") {
      break;
    }
    TraceStep s;
    for (std::size_t k = 0; k < 3; ++k) {
      s.position[k] = std::stod(f[column(std::string(1, "xyz"[k]))]);
    }
    for (int leg = 0; leg < kNumLegs; ++leg) {
      for (int j = 0; j < 3; ++j) {
        const std::string& v = f[column("ang" + std::to_string(leg) + "_" + std::to_string(j))];
        s.angle[static_cast<std::size_t>(3 * leg + j)] = v == "NA" ? std::nan("") : std::stod(v);
      }
    }
    steps.push_back(s);
  }
  return steps;
}

/// The parameters and removed legs of a trace, from index.tsv.
std::pair<std::array<double, kNumParams>, std::string> trace_controller(const std::string& name) {
  std::ifstream in(std::string(ITE_TEST_DATA_DIR) + "/ode2015_traces/index.tsv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split_tabs(line);
  const auto p0 = static_cast<std::size_t>(std::find(header.begin(), header.end(), "p0")
                                           - header.begin());
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_tabs(line);
    if (f[0] == name) {
      std::array<double, kNumParams> params{};
      for (std::size_t k = 0; k < kNumParams; ++k) {
        params[k] = std::stod(f[p0 + k]);
      }
      return {params, f[2]};
    }
  }
  ADD_FAILURE() << name << " is not in index.tsv";
  return {};
}

class TraceTest : public testing::TestWithParam<const char*> {};

TEST_P(TraceTest, FollowsThe2015SimulatorStepByStep) {
  const std::string name = GetParam();
  const auto [params, removed] = trace_controller(name);
  const std::vector<TraceStep> trace = read_trace(name);
  ASSERT_GT(trace.size(), 300u);
  const Damage damage = removed == "-" ? Damage{} : parse_damages({"missing:" + removed});
  const sim::RobotModel model = build_model(HexapodParams{}, damage);
  HexapodEvaluator evaluator(model, sim::WorldConfig{}, EvalConfig{});
  Telemetry telemetry;
  const TrialResult r = evaluator.run(params, &telemetry);
  ASSERT_TRUE(r.alive()) << r.reason;

  // the servo readings that command step 1 are the clone's: zero at the construction pose, so
  // the settled pose reads the construction-to-settle offsets (knees -0.0014027, ankles
  // +0.0012078 when intact); a zero at the settled pose would be off by ~1e-3 rad
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNumJoints); ++j) {
    if (!std::isnan(trace[0].angle[j])) {
      EXPECT_NEAR(telemetry.joint_angle_rad[0][j], trace[0].angle[j], 1e-8) << "joint " << j;
    }
  }
  // telemetry sample k - 1 is the state after physics step k; the clone starting at rest and the
  // right servo zero put step 1 within 1e-9 m (measured 2e-10..8e-10 m; with the settled
  // velocities and zero, 2e-5 m), and the whole trial within ~1e-6 m
  const auto distance = [&](std::size_t step) {
    double d = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      d = std::max(d, std::abs(telemetry.base_position_m[step - 1][static_cast<Eigen::Index>(k)]
                               - trace[step].position[k]));
    }
    return d;
  };
  EXPECT_LT(distance(1), 1e-8);
  EXPECT_LT(distance(100), 1e-5);
  const std::size_t last = std::min(trace.size() - 1, telemetry.base_position_m.size());
  EXPECT_LT(distance(last), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Traces, TraceTest,
                         testing::Values("ref_intact.tsv", "ref_leg1.tsv", "elite_0962.tsv",
                                         "elite_1272.tsv"));

}  // namespace
}  // namespace ite::robots::hexapod
