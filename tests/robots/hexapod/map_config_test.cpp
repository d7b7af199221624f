// The hexapod's map config through its one field list (io/toml_config): the resolved
// config.toml that ite map wrote before the move reads back and is written again byte for byte.
#include "ite/robots/hexapod/map_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "ite/core/error.hpp"

namespace ite::robots::hexapod {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

const std::filesystem::path kGolden =
    std::filesystem::path(ITE_TEST_DATA_DIR) / ".." / "golden" / "expected";

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_hexapod_map_config_" + name);
  std::ofstream(path) << text;
  return path;
}

TEST(HexapodMapConfigTest, ResolvedConfigsOfBeforeTheMoveReadBackAndAreWrittenTheSame) {
  for (const char* run : {"map_hexapod", "map_hexapod_bandit"}) {
    const std::string text = read(kGolden / run / "run" / "config.toml.out");
    ASSERT_FALSE(text.empty()) << run;
    const auto path = write_temp(std::string(run) + ".toml", text);
    MapRunConfig c;
    load_map_config(path, c);
    EXPECT_EQ(c.to_toml(), text) << run;
    std::filesystem::remove(path);
  }
  // the defaults, written and read back
  const auto path = write_temp("defaults.toml", MapRunConfig{}.to_toml());
  MapRunConfig c;
  load_map_config(path, c);
  EXPECT_EQ(c.to_toml(), MapRunConfig{}.to_toml());
  std::filesystem::remove(path);
}

TEST(HexapodMapConfigTest, BadKeysAndValuesNameTheFileLineKeyAndExpectation) {
  const auto expect_error = [](const std::string& text, const std::string& message) {
    const auto path = write_temp("bad.toml", text);
    MapRunConfig c;
    EXPECT_THAT([&] { load_map_config(path, c); },
                ThrowsMessage<ConfigError>(HasSubstr(path.string() + message)))
        << text;
    std::filesystem::remove(path);
  };
  expect_error("[map_elites]\nbatchsize = 3\n", ":2: unknown key 'map_elites.batchsize'");
  expect_error("[emitter]\ntype = 'multi'\n[[emitter.children]]\ntype = 'iso_line'\nsigma = 1\n",
               ":5: unknown key 'emitter.children[0].sigma'");
  expect_error("[map]\ncvt_samples = 1000000000000\n",
               ":2: map.cvt_samples = 1000000000000, expected an integer in 0..2147483647");
  expect_error("[archive]\ninsertion_rule = 'best'\n",
               ":2: archive.insertion_rule = 'best', expected 'paper' or 'elitist'");
  expect_error("[emitter]\nselector = 'tournament'\n",
               ":2: emitter.selector = 'tournament', expected 'uniform' or 'curiosity'");
  expect_error("[evaluation]\ndamage = 'leg:1'\n",
               ":2: evaluation.damage = 'leg:1', expected an array of strings");
  expect_error("[maps]\n", ":1: unknown section 'maps'");
  // the checks across fields name the file too
  expect_error("[map]\nrobot = 'arm'\n", ": map config: [map] robot = 'arm'");
}

}  // namespace
}  // namespace ite::robots::hexapod
