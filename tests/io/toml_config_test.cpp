#include "ite/io/toml_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite::io {
namespace {

using testing::AllOf;
using testing::HasSubstr;
using testing::Not;
using testing::ThrowsMessage;

enum class Rule { kPaper, kElitist };

struct Child {
  std::string type{"sampled"};
  double eta{10.0};
  bool operator==(const Child&) const = default;
};

/// every kind of field the reader knows, with defaults
struct Sample {
  std::string name{"ant"};
  std::uint64_t evaluations{0};
  int every{10};
  double rate{0.5};
  bool quiet{false};
  Rule rule{Rule::kPaper};
  std::string cells{"grid"};
  std::vector<double> shares;
  std::vector<std::string> damage;
  std::array<double, 3> axis{1.0, 0.0, 0.0};
  std::optional<std::array<double, 2>> range;
  std::vector<Child> children;
  bool operator==(const Sample&) const = default;
};

template <typename Archive>
void visit_fields(Archive& a, Sample& s) {
  a.table("map", [&](Archive& m) {
    m.field("name", s.name, {.required = true});
    m.field("evaluations", s.evaluations);
    m.field("every", s.every, {.min = 1, .note = "generations"});
    m.field("rate", s.rate, {.min = 0.0, .max = 1.0});
    m.field("quiet", s.quiet);
    m.choice("rule", s.rule, {{"paper", Rule::kPaper}, {"elitist", Rule::kElitist}});
    m.field("cells", s.cells, {.choices = {"grid", "cvt"}});
  });
  a.table("emitter", [&](Archive& e) {
    e.field("shares", s.shares);
    e.field("damage", s.damage);
    e.field("axis", s.axis);
    e.field("range", s.range);
    e.tables("children", s.children, [](Archive& c, Child& child, std::size_t) {
      c.field("type", child.type, {.choices = {"sampled", "iso_line"}});
      c.field("eta", child.eta);
    });
  });
}

std::filesystem::path write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("ite_toml_config_test_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

Sample load(const std::string& name, const std::string& text) {
  Sample s;
  read_toml_file(write_file(name, text), s, [](TomlReader& r, Sample& c) { visit_fields(r, c); });
  return s;
}

/// the message of the ConfigError that loading `text` throws
std::string error_of(const std::string& text) {
  try {
    (void)load("error.toml", text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TomlConfigTest, OverlaysTheDefaults) {
  const Sample s = load("overlay.toml",
                        "[map]\nname = \"dog\"\nevery = 3\nrule = \"elitist\"\n"
                        "[emitter]\nshares = [1, 2.5]\n[[emitter.children]]\ntype = \"iso_line\"\n");
  Sample expected;
  expected.name = "dog";
  expected.every = 3;
  expected.rule = Rule::kElitist;
  expected.shares = {1.0, 2.5};
  expected.children = {Child{.type = "iso_line", .eta = 10.0}};
  EXPECT_EQ(s, expected);
}

TEST(TomlConfigTest, WrongTypesNameFileLineKeyValueAndExpectation) {
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n\nevaluations = \"many\"\n"),
              AllOf(HasSubstr("error.toml:4: map.evaluations = 'many', expected an integer in "
                              "0..9223372036854775807")));
  EXPECT_THAT(error_of("[map]\nname = 3\n"),
              HasSubstr("error.toml:2: map.name = 3, expected a string"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nrate = \"high\"\n"),
              HasSubstr("error.toml:3: map.rate = 'high', expected a number in [0, 1]"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nquiet = 1\n"),
              HasSubstr("error.toml:3: map.quiet = 1, expected true or false"));
  EXPECT_THAT(error_of("map = 3\n"), HasSubstr("error.toml:1: map = 3, expected a table ([map])"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[emitter]\nshares = [1, \"a\"]\n"),
              HasSubstr("error.toml:4: emitter.shares = [ 1, 'a' ], expected an array of "
                        "numbers"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[emitter]\naxis = [1, 0]\n"),
              HasSubstr("error.toml:4: emitter.axis = [ 1, 0 ], expected an array of 3 numbers "
                        "(got 2)"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[emitter]\nchildren = 1\n"),
              HasSubstr("error.toml:4: emitter.children = 1, expected an array of tables "
                        "([[emitter.children]])"));
  // an integer is a number, a number is not an integer
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevery = 2.5\n"),
              HasSubstr("map.every = 2.5, expected an integer"));
  EXPECT_EQ(load("int.toml", "[map]\nname = \"x\"\nrate = 1\n").rate, 1.0);
}

TEST(TomlConfigTest, RangesAndChoicesAreChecked) {
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevery = 0\n"),
              HasSubstr("error.toml:3: map.every = 0, expected an integer >= 1 (generations)"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevaluations = -1\n"),
              HasSubstr("map.evaluations = -1, expected an integer in 0..9223372036854775807"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nrate = 1.5\n"),
              HasSubstr("map.rate = 1.5, expected a number in [0, 1]"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nrule = \"best\"\n"),
              HasSubstr("error.toml:3: map.rule = 'best', expected 'paper' or 'elitist'"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\ncells = \"hex\"\n"),
              HasSubstr("map.cells = 'hex', expected 'grid' or 'cvt'"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[[emitter.children]]\n[[emitter.children]]\n"
                       "type = \"cma\"\n"),
              HasSubstr("error.toml:5: emitter.children[1].type = 'cma', expected 'sampled' or "
                        "'iso_line'"));
  // an int field refuses what an int cannot hold
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevery = 3000000000\n"),
              HasSubstr("map.every = 3000000000, expected an integer in 1..2147483647"));
}

TEST(TomlConfigTest, UnknownKeysAndMissingRequiredOnesAreRefused) {
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevrey = 3\n"),
              HasSubstr("error.toml:3: unknown key 'map.evrey' (known: cells, evaluations, every, "
                        "name, quiet, rate, rule)"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[emitters]\n"),
              HasSubstr("error.toml:3: unknown section 'emitters' (known: emitter, map)"));
  EXPECT_THAT(error_of("[map]\nname = \"x\"\n[[emitter.children]]\nsigma = 1\n"),
              HasSubstr("error.toml:4: unknown key 'emitter.children[0].sigma'"));
  EXPECT_THAT(error_of("[map]\nevery = 2\n"),
              HasSubstr("error.toml: map.name: expected a string (required)"));
  // an absent section still reports its required keys
  EXPECT_THAT(error_of(""), HasSubstr("map.name: expected a string (required)"));
}

TEST(TomlConfigTest, SyntaxErrorsNameTheLineAndMissingFilesAreIoErrors) {
  EXPECT_THAT(error_of("[map]\nname = \"x\"\nevery = = 3\n"), HasSubstr("error.toml:3: "));
  Sample s;
  EXPECT_THAT(
      [&] {
        read_toml_file("/nonexistent/ite.toml", s, [](TomlReader& r, Sample& c) {
          visit_fields(r, c);
        });
      },
      ThrowsMessage<IoError>(HasSubstr("/nonexistent/ite.toml: cannot open the config file")));
}

TEST(TomlConfigTest, WritingThenReadingGivesTheSameConfig) {
  Sample s;
  s.name = "hexapod \"six\"";
  s.evaluations = 40000000;
  s.every = 7;
  s.rate = 0.1 + 0.2;  // not a short decimal: the text must hold every bit
  s.quiet = true;
  s.rule = Rule::kElitist;
  s.cells = "cvt";
  s.shares = {0.25, 1e-300, 3.0};
  s.damage = {"leg:1", "leg:4"};
  s.axis = {0.0, -1.0, 0.5};
  s.range = std::array<double, 2>{-0.5, 0.75};
  s.children = {Child{.type = "iso_line", .eta = 2.5}, Child{}};
  const std::string text =
      write_toml(s, [](TomlWriter& w, Sample& c) { visit_fields(w, c); }, "# sample\n");
  EXPECT_EQ(text.rfind("# sample\n", 0), 0U);
  EXPECT_EQ(load("round.toml", text), s);
  // and the defaults, whose optional range is not written
  const std::string defaults =
      write_toml(Sample{}, [](TomlWriter& w, Sample& c) { visit_fields(w, c); });
  EXPECT_THAT(defaults, Not(HasSubstr("range")));
  EXPECT_EQ(load("defaults.toml", defaults), Sample{});
}

}  // namespace
}  // namespace ite::io
