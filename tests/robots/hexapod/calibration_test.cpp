// Row-by-row comparison with the 2015 simulator's own evaluations (tests/data/ode2015_hexapod.tsv,
// see ../shared/calibration/README.md). The full comparison is in docs/calibration.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

// acceptance thresholds of the issue: same status for >= 95 % of the rows, and fitness within
// 0.02 m for >= 80 % of the rows both call alive
constexpr double kMinSameStatus = 0.95;
constexpr double kMinFitnessAgreement = 0.80;
constexpr double kFitnessToleranceM = 0.02 + 1e-9;
// the subset: every n-th random row of each group
constexpr int kEvery = 3;

struct Row {
  std::string removed;
  std::string status;
  double fitness{0.0};
  std::array<double, kNumParams> params{};
};

std::vector<Row> read_rows() {
  std::ifstream in(std::string(ITE_TEST_DATA_DIR) + "/ode2015_hexapod.tsv");
  EXPECT_TRUE(in.good()) << "cannot open the calibration data";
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
    std::istringstream s(line);
    std::vector<std::string> f;
    std::string field;
    while (std::getline(s, field, '\t')) {
      f.push_back(field);
    }
    EXPECT_EQ(f.size(), 46u);
    Row r;
    r.removed = f[1];
    r.status = f[2];
    r.fitness = f[3] == "NA" ? 0.0 : std::stod(f[3]);
    for (std::size_t k = 0; k < 36; ++k) {
      r.params[k] = std::stod(f[10 + k]);
    }
    if (f[0] == "random") {
      rows.push_back(r);
    }
  }
  return rows;
}

TEST(HexapodCalibrationTest, AgreesRowByRowWithThe2015SimulatorOnASubset) {
  const std::vector<Row> all = read_rows();
  ASSERT_EQ(all.size(), 500u);
  std::map<std::string, std::vector<Row>> groups;
  std::map<std::string, int> seen;
  for (const Row& r : all) {
    if (seen[r.removed]++ % kEvery == 0) {
      groups[r.removed].push_back(r);
    }
  }
  int rows = 0;
  int same_status = 0;
  int both_alive = 0;
  int fitness_agrees = 0;
  for (const auto& [removed, group] : groups) {
    const Damage damage =
        removed == "-" ? Damage{} : parse_damages({"missing:" + removed});
    const sim::RobotModel model = build_model(HexapodParams{}, damage);
    std::vector<std::array<double, kNumParams>> params;
    for (const Row& r : group) {
      params.push_back(r.params);
    }
    const auto results = evaluate_all(model, sim::WorldConfig{}, EvalConfig{}, params, 0);
    for (std::size_t i = 0; i < group.size(); ++i) {
      const std::string ours = results[i].alive()                                   ? "ok"
                               : results[i].status == TrialResult::Status::kDied ? "died"
                                                                                   : "ode_error";
      ++rows;
      same_status += ours == group[i].status ? 1 : 0;
      if (ours == "ok" && group[i].status == "ok") {
        ++both_alive;
        fitness_agrees +=
            std::abs(results[i].fitness_m - group[i].fitness) <= kFitnessToleranceM ? 1 : 0;
      }
    }
  }
  ASSERT_GT(rows, 150);
  EXPECT_GE(static_cast<double>(same_status) / rows, kMinSameStatus)
      << same_status << " of " << rows << " rows have the same status";
  ASSERT_GT(both_alive, 100);
  EXPECT_GE(static_cast<double>(fitness_agrees) / both_alive, kMinFitnessAgreement)
      << fitness_agrees << " of " << both_alive << " rows agree within 0.02 m";
}

}  // namespace
}  // namespace ite::robots::hexapod
