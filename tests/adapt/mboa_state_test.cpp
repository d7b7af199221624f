#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "adapt/test_support.hpp"
#include "ite/adapt/mboa.hpp"
#include "ite/core/error.hpp"

namespace ite::adapt {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::ThrowsMessage;

double robot(const Repertoire& repertoire, std::int64_t entry) {
  const Eigen::VectorXd x = repertoire.descriptors().row(entry).transpose();
  return repertoire.prior(entry) * (0.5 + 0.5 * std::sin(4.0 * x(0) * x(1) + x(2)));
}

void expect_same_proposal(const Proposal& a, const Proposal& b) {
  EXPECT_EQ(a.entry_index, b.entry_index);
  EXPECT_EQ(a.cell_index, b.cell_index);
  EXPECT_EQ(a.genome, b.genome);
  EXPECT_EQ(a.descriptor, b.descriptor);
  EXPECT_EQ(a.prior, b.prior);
  EXPECT_EQ(a.mean, b.mean);  // bit for bit: the replay repeats the same operations
  EXPECT_EQ(a.stddev, b.stddev);
  EXPECT_EQ(a.ucb, b.ucb);
}

// a session of `num_trials` trials on a 2000-entry repertoire, stop criterion disabled
Mboa run_session(const Repertoire& repertoire, int num_trials) {
  Mboa mboa(repertoire, MboaConfig{.ucb_kappa = 0.2, .stop_ratio = 1.0, .max_trials = 20});
  for (int trial = 0; trial < num_trials; ++trial) {
    const Proposal proposal = mboa.propose();
    mboa.observe(robot(repertoire, proposal.entry_index));
  }
  return mboa;
}

TEST(MboaStateTest, ResumeFromJsonGivesTheIdenticalNextProposal) {
  const Repertoire repertoire = test_support::random_repertoire(2000, 6, 31);
  Mboa original = run_session(repertoire, 7);
  const std::string json = original.state().to_json();
  Mboa resumed = Mboa::restore(repertoire, MboaState::from_json(json));

  ASSERT_EQ(resumed.num_trials(), 7);
  for (std::size_t t = 0; t < 7; ++t) {
    expect_same_proposal(resumed.result().trace[t].proposal, original.result().trace[t].proposal);
    EXPECT_EQ(resumed.result().trace[t].observed, original.result().trace[t].observed);
    EXPECT_EQ(resumed.result().trace[t].max_mean, original.result().trace[t].max_mean);
  }
  EXPECT_EQ(resumed.mean(), original.mean());
  // and the two sessions continue alike to the end
  while (!original.should_stop()) {
    const Proposal a = original.propose();
    const Proposal b = resumed.propose();
    expect_same_proposal(a, b);
    original.observe(robot(repertoire, a.entry_index));
    resumed.observe(robot(repertoire, b.entry_index));
  }
  EXPECT_TRUE(resumed.should_stop());
  EXPECT_EQ(resumed.result().best_trial_index, original.result().best_trial_index);
}

TEST(MboaStateTest, JsonRoundTripKeepsEveryField) {
  MboaState state;
  state.config =
      MboaConfig{.ucb_kappa = 0.1234567890123,
                 .stop_ratio = 0.85,
                 .max_trials = 7,
                 .noise_variance = 1e-5,
                 .kernel = gp::SquaredExponential{.length_scale = 0.3, .signal_variance = 2.5}};
  state.num_entries = 15625;
  state.repertoire_fingerprint = 0x00ab00cd00ef0012ULL;
  state.observations = {{.entry_index = 3, .cell_index = 77, .value = 0.1 + 0.2},
                        {.entry_index = 15624, .cell_index = 15624, .value = -1e-300}};
  const std::string json = state.to_json();
  EXPECT_THAT(json, HasSubstr(R"("fingerprint":"00ab00cd00ef0012")"));
  EXPECT_THAT(json, HasSubstr(R"("type":"squared_exponential")"));
  const MboaState back = MboaState::from_json(json);
  EXPECT_EQ(back.config.ucb_kappa, state.config.ucb_kappa);
  EXPECT_EQ(back.config.stop_ratio, 0.85);
  EXPECT_EQ(back.config.max_trials, 7);
  EXPECT_EQ(back.config.noise_variance, 1e-5);
  ASSERT_TRUE(std::holds_alternative<gp::SquaredExponential>(back.config.kernel));
  EXPECT_EQ(std::get<gp::SquaredExponential>(back.config.kernel).length_scale, 0.3);
  EXPECT_EQ(std::get<gp::SquaredExponential>(back.config.kernel).signal_variance, 2.5);
  EXPECT_EQ(back.num_entries, 15625);
  EXPECT_EQ(back.repertoire_fingerprint, state.repertoire_fingerprint);
  ASSERT_EQ(back.observations.size(), 2U);
  EXPECT_EQ(back.observations[0].value, 0.1 + 0.2);  // exact: shortest round-trip text
  EXPECT_EQ(back.observations[1].value, -1e-300);
  EXPECT_EQ(back.observations[1].entry_index, 15624);
  EXPECT_EQ(back.observations[0].cell_index, 77);
}

TEST(MboaStateTest, StopValueIsWrittenOnlyWhenSetAndReadBack) {
  MboaState state;
  state.num_entries = 3;
  EXPECT_THAT(state.to_json(), Not(HasSubstr("stop_value")));
  EXPECT_FALSE(MboaState::from_json(state.to_json()).config.stop_value.has_value());
  state.config.stop_value = -0.05;
  EXPECT_THAT(state.to_json(), HasSubstr(R"("stop_value":-0.05)"));
  const MboaState back = MboaState::from_json(state.to_json());
  ASSERT_TRUE(back.config.stop_value.has_value());
  EXPECT_EQ(*back.config.stop_value, -0.05);
}

TEST(MboaStateTest, SaveAndLoadFile) {
  const Repertoire repertoire = test_support::random_repertoire(500, 6, 32);
  const Mboa original = run_session(repertoire, 4);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ite_adapt_state_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "mboa_state.json";
  save_state(path, original.state());
  Mboa resumed = Mboa::restore(repertoire, load_state(path));
  Mboa copy = original;
  expect_same_proposal(resumed.propose(), copy.propose());

  EXPECT_THAT([&] { static_cast<void>(load_state(dir / "missing.json")); },
              ThrowsMessage<IoError>(HasSubstr("missing.json")));
  std::ofstream(dir / "bad.json") << "{\"format\": 1";
  EXPECT_THAT([&] { static_cast<void>(load_state(dir / "bad.json")); },
              ThrowsMessage<IoError>(HasSubstr("bad.json: MboaState: not valid JSON")));
  std::filesystem::remove_all(dir);
}

// a valid state's JSON with one substitution applied
std::string edited(const std::string& from, const std::string& to) {
  MboaState state;
  state.num_entries = 10;
  state.repertoire_fingerprint = 1;
  state.observations = {{.entry_index = 2, .cell_index = 7, .value = 0.5},
                        {.entry_index = 4, .cell_index = 13, .value = 0.25}};
  std::string json = state.to_json();
  const std::size_t at = json.find(from);
  EXPECT_NE(at, std::string::npos) << from << " not in " << json;
  if (at != std::string::npos) {
    json.replace(at, from.size(), to);
  }
  return json;
}

TEST(MboaStateTest, MalformedStateNamesTheField) {
  const auto expect_io_error = [](const std::string& json, const std::string& text) {
    EXPECT_THAT([&] { static_cast<void>(MboaState::from_json(json)); },
                ThrowsMessage<IoError>(HasSubstr(text)))
        << json;
  };
  expect_io_error("", "not valid JSON");
  expect_io_error("[1, 2]", "expected an object, got array");
  expect_io_error(edited(R"("format":"ite.mboa_state")", R"("format":"other")"),
                  R"(field 'format': "other", expected "ite.mboa_state")");
  expect_io_error(edited(R"("format_version":1)", R"("format_version":2)"),
                  "field 'format_version': 2, this build reads version 1 (a newer format)");
  expect_io_error(edited(R"("format_version":1,)", ""), "field 'format_version': missing");
  expect_io_error(edited(R"("format_version":1)", R"("format_version":1,"extra":0)"),
                  "field 'extra': unknown key");
  expect_io_error(edited(R"("ucb_kappa":0.05)", R"("ucb_kappa":"0.05")"),
                  "field 'config.ucb_kappa': expected a number, got string");
  expect_io_error(edited(R"("max_trials":20)", R"("max_trials":2.5)"),
                  "field 'config.max_trials': expected an integer, got number 2.5");
  expect_io_error(edited(R"("max_trials":20)", R"("max_trials":0)"),
                  "field 'config.max_trials': 0, expected in [1,");
  expect_io_error(edited(R"("type":"matern52")", R"("type":"rbf")"),
                  R"(field 'config.kernel.type': "rbf", expected "matern52" or)");
  expect_io_error(edited(R"(,"signal_variance":1.0)", ""),
                  "field 'config.kernel.signal_variance': missing");
  expect_io_error(edited(R"("fingerprint":"0000000000000001")", R"("fingerprint":"xyz")"),
                  R"(field 'repertoire.fingerprint': "xyz", expected 16 hex digits)");
  expect_io_error(edited(R"("num_entries":10)", R"("num_entries":0)"),
                  "field 'repertoire.num_entries': 0, expected >= 1");
  expect_io_error(edited(R"("value":0.25)", R"("value":null)"),
                  "field 'observations[1].value': expected a number, got null");
  expect_io_error(edited(R"("entry_index":4)", R"("entry_index":10)"),
                  "field 'observations[1].entry_index': 10, expected in [0, 10)");
  expect_io_error(edited(R"("entry_index":4,)", ""),
                  "field 'observations[1].entry_index': missing");
  expect_io_error(edited(R"("observations":[{"entry_index":2,"cell_index":7,"value":0.5},)"
                         R"({"entry_index":4,"cell_index":13,"value":0.25}])",
                         R"("observations":3)"),
                  "field 'observations': expected an array, got number");
  expect_io_error(edited(R"("entry_index":2)", R"("entry_index":-99999999999999999999)"),
                  "observations[0].entry_index");

  EXPECT_THAT(
      [] {
        static_cast<void>(
            MboaState::from_json(edited(R"("ucb_kappa":0.05)", R"("ucb_kappa":-1.0)")));
      },
      ThrowsMessage<ConfigError>(HasSubstr("MboaState: config: adapt::MboaConfig: "
                                           "ucb_kappa = -1")));
}

TEST(MboaStateTest, RestoreRejectsAStateOfAnotherRepertoire) {
  const Repertoire repertoire = test_support::random_repertoire(100, 6, 33);
  const Repertoire other = test_support::random_repertoire(100, 6, 34);
  const Mboa session = run_session(repertoire, 3);
  const MboaState state = session.state();
  EXPECT_THAT([&] { static_cast<void>(Mboa::restore(other, state)); },
              ThrowsMessage<ConfigError>(HasSubstr("repertoire.fingerprint")));
  const Repertoire smaller = test_support::random_repertoire(99, 6, 33);
  EXPECT_THAT([&] { static_cast<void>(Mboa::restore(smaller, state)); },
              ThrowsMessage<ConfigError>(HasSubstr("repertoire.num_entries = 100")));

  MboaState wrong_cell = state;
  wrong_cell.observations[1].cell_index += 1;
  EXPECT_THAT([&] { static_cast<void>(Mboa::restore(repertoire, wrong_cell)); },
              ThrowsMessage<ConfigError>(HasSubstr("observations[1].cell_index")));
  MboaState out_of_range = state;
  out_of_range.observations[2].entry_index = 100;
  EXPECT_THAT([&] { static_cast<void>(Mboa::restore(repertoire, out_of_range)); },
              ThrowsMessage<ConfigError>(HasSubstr("observations[2].entry_index = 100")));
  MboaState too_many = state;
  too_many.config.max_trials = 2;
  EXPECT_THAT([&] { static_cast<void>(Mboa::restore(repertoire, too_many)); },
              ThrowsMessage<ConfigError>(HasSubstr("3 observations, expected at most")));
}

TEST(MboaStateTest, EmptyStateRestoresAFreshSession) {
  const Repertoire repertoire = test_support::random_repertoire(100, 6, 35);
  const Mboa fresh(repertoire);
  Mboa resumed = Mboa::restore(repertoire, MboaState::from_json(fresh.state().to_json()));
  EXPECT_EQ(resumed.num_trials(), 0);
  EXPECT_EQ(resumed.propose().entry_index, repertoire.best_entry());
}

}  // namespace
}  // namespace ite::adapt
