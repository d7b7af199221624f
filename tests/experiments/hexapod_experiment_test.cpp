// The hexapod experiments in the library (ODE): on a tiny plan, an interrupted experiment resumed
// in a new "process" gives the rows of an uninterrupted one; a row is its cell computed again;
// the reference gait is the 2015 adaptation simulator's; a folder of other settings is refused;
// the descriptor maps built through run::MapRun are the maps `ite map` builds with the same flags.
#include "ite/experiments/hexapod_experiment.hpp"

#include <atomic>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "apps/cli_runner.hpp"
#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/evaluator.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/physics.hpp"

namespace ite::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path shipped_map() {
  return fs::path(ITE_TEST_DATA_DIR) / ".." / ".." / "data" / "maps" / "hexapod_duty";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path()
                       / ("ite_hexapod_experiment_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  return dir;
}

/// damage on two conditions, 2 replicates of 3 trials: 4 adaptations
HexapodExperimentOptions tiny(const fs::path& dir) {
  HexapodExperimentOptions o;
  o.name = "damage";
  o.dir = dir;
  o.maps = {shipped_map()};
  o.replicates = 2;
  o.trials = 3;
  o.only = {"leg3", "C2"};
  o.seed = 7;
  o.threads = 2;
  return o;
}

/// the rows without the timing (compute_s), as text
std::vector<std::string> rows_of(const std::vector<CellResult>& rows) {
  std::vector<std::string> out;
  for (CellResult r : rows) {
    r.compute_s = 0.0;
    out.push_back(raw_row(r));
  }
  return out;
}

TEST(HexapodExperimentTest, AnInterruptedExperimentResumesToTheRowsOfAnUninterruptedOne) {
  const fs::path whole = fresh_dir("whole");
  HexapodExperiment w = HexapodExperiment::open(tiny(whole));
  ASSERT_EQ(w.num_cells(), 4U);
  w.run();
  const std::optional<HexapodSummary> ws = w.finish();
  ASSERT_TRUE(ws.has_value());
  const std::vector<CellResult> expected = read_raw(whole / "raw.csv");
  ASSERT_EQ(expected.size(), 4U);

  const fs::path dir = fresh_dir("resumed");
  {
    HexapodExperimentOptions o = tiny(dir);
    o.threads = 1;  // and another thread count
    HexapodExperiment e = HexapodExperiment::open(o);
    std::atomic<bool> stop{false};
    e.run([&](const CellResult&, std::size_t finished, std::size_t) { stop = finished >= 1; },
          &stop);
    EXPECT_EQ(e.num_pending(), 3U);
    EXPECT_EQ(read_raw(dir / "raw.csv").size(), 1U);  // written after the adaptation
  }
  HexapodExperiment again = HexapodExperiment::open(tiny(dir));
  EXPECT_EQ(again.num_pending_all(), 3U);
  std::size_t ran = 0;
  again.run([&](const CellResult&, std::size_t finished, std::size_t) { ran = finished; });
  EXPECT_EQ(ran, 3U);
  EXPECT_EQ(again.num_pending(), 0U);
  const std::optional<HexapodSummary> s = again.finish();
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(rows_of(read_raw(dir / "raw.csv")), rows_of(expected));
  EXPECT_EQ(s->json["adaptations"], ws->json["adaptations"]);
  EXPECT_EQ(s->json["claims"], ws->json["claims"]);
  for (const char* f : {"settings.json", "summary.csv", "summary.json"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }

  // a row is its cell's adaptation run again on its own
  const Plan& plan = again.plan();
  const std::vector<Cell> cells = plan_cells(plan, 1);
  const adapt::Repertoire repertoire =
      adapt::Repertoire::from_elites(io::read_map(shipped_map()).elites);
  const std::size_t last = cells.size() - 1;
  const Cell& c = cells[last];
  const CellResult r =
      run_cell(plan, c, repertoire, cell_seed(7, last), expected[last].reference, "ode");
  EXPECT_EQ(rows_of({r}), rows_of({expected[last]}));
  EXPECT_EQ(r.curve.size(), static_cast<std::size_t>(r.trials));
  fs::remove_all(whole);
  fs::remove_all(dir);
}

TEST(HexapodExperimentTest, TheReferenceIsTheReferenceGaitInThe2015AdaptationSimulator) {
  namespace hx = robots::hexapod;
  // computed as the CLI did before the experiments moved into the library
  const auto reference_gait_m = [](const Condition& cond) {
    const sim::RobotModel model =
        hx::build_model(hx::HexapodParams{}, hx::parse_damages(cond.damages));
    sim::WorldConfig world;
    world.slope_rad = cond.slope_deg * std::numbers::pi / 180.0;
    hx::EvalConfig config;
    config.variant = hx::EvalConfig::Variant::kAdaptation;
    config = config.for_physics(sim::Physics::kOde);
    hx::HexapodEvaluator robot(model, world, config, sim::plant_factory(sim::Physics::kOde));
    return robot.run(hx::reference_gait()).fitness_m;
  };
  const Condition intact{"C1", "C1: intact", {}, 0.0};
  const Condition shortened{"C2@+10", "leg 5 shortened, slope +10", {"shortened:5"}, 10.0};
  EXPECT_EQ(reference_performance(intact, "ode"), reference_gait_m(intact));
  EXPECT_GT(reference_performance(intact, "ode"), 0.5);  // the tripod gait walks
  EXPECT_EQ(reference_performance(shortened, "ode"), reference_gait_m(shortened));
  EXPECT_NE(reference_performance(shortened, "ode"), reference_performance(intact, "ode"));
}

TEST(HexapodExperimentTest, AFolderOfOtherSettingsOrABadMapIsRefused) {
  const fs::path dir = fresh_dir("settings");
  (void)HexapodExperiment::open(tiny(dir));  // writes settings.json
  HexapodExperimentOptions other = tiny(dir);
  other.seed = 8;
  try {
    (void)HexapodExperiment::open(other);
    FAIL() << "a folder of other settings was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds a run of other settings"));
    EXPECT_THAT(e.what(), HasSubstr(dir.string()));
  }
  HexapodExperimentOptions bad = tiny(fresh_dir("physics"));
  bad.physics = "bullet";
  EXPECT_THROW((void)HexapodExperiment::open(bad), ConfigError);
  EXPECT_FALSE(fs::exists(bad.dir / "settings.json"));
  HexapodExperimentOptions arm = tiny(fresh_dir("arm"));
  arm.maps = {fs::path(ITE_TEST_DATA_DIR) / ".." / ".." / "data" / "maps" / "arm"};
  try {
    (void)HexapodExperiment::open(arm);
    FAIL() << "an arm map was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected a non-empty hexapod map"));
  }
  fs::remove_all(dir);
  fs::remove_all(bad.dir);
  fs::remove_all(arm.dir);
}

/// what a map says, without its date and code version
struct MapContent {
  std::vector<qd::Elite> elites;
  std::uint64_t evaluations{0};
  std::string descriptor;
  std::optional<std::string> rng_state;
  std::optional<std::string> emitter_state;
  bool operator==(const MapContent&) const = default;
};

MapContent content(const fs::path& dir) {
  const io::MapFile m = io::read_map(dir);
  return {m.elites, m.info.num_evaluations, m.info.descriptor, m.rng_state, m.emitter_state};
}

TEST(HexapodExperimentTest, ADescriptorMapIsTheMapOfIteMap) {
  const fs::path dir = fresh_dir("descriptor");
  const fs::path lib = dir / "maps" / descriptor_folder("random:1");
  EXPECT_EQ(descriptor_folder("random:1"), "random_1");
  std::vector<std::string> log;
  build_descriptor_map("random:1", lib, 20, 5, "ode", 2,
                       [&](const std::string& line) { log.push_back(line); });
  ASSERT_EQ(log.size(), 1U);
  EXPECT_THAT(log[0], HasSubstr("building the random:1 map (20 evaluations)"));
  const std::string config = test::read_file(lib / "config.toml");
  // a resume to a larger budget, as `ite map --resume DIR --evals N` (config.toml is kept)
  build_descriptor_map("random:1", lib, 40, 5, "ode", 1);
  EXPECT_EQ(test::read_file(lib / "config.toml"), config);

  const fs::path cli = dir / "cli";
  const test::CliRun r = test::run_cli(fmt::format(
      "map --descriptor random:1 --evals 40 --seed 5 --physics ode --threads 2 --quiet --out {}",
      cli.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MapContent m = content(lib);
  EXPECT_EQ(m.evaluations, 40U);
  EXPECT_FALSE(m.elites.empty());
  EXPECT_TRUE(m == content(cli));
  std::string cli_config = test::read_file(cli / "config.toml");
  const std::string budget = "\nevaluations = 40\n";
  ASSERT_NE(cli_config.find(budget), std::string::npos) << cli_config;
  cli_config.replace(cli_config.find(budget), budget.size(), "\nevaluations = 20\n");
  EXPECT_EQ(config, cli_config);

  // a map with its evaluations is left as it is; a map of another descriptor is refused
  const std::string before = test::read_file(lib / "map.toml");
  log.clear();
  build_descriptor_map("random:1", lib, 30, 5, "ode", 1,
                       [&](const std::string& line) { log.push_back(line); });
  EXPECT_TRUE(log.empty());
  EXPECT_EQ(test::read_file(lib / "map.toml"), before);
  try {
    build_descriptor_map("duty", lib, 40, 5, "ode", 1);
    FAIL() << "a map of another descriptor was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a map of descriptor 'random:1', expected 'duty'"));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ite::experiments
