#include "ite/robots/mjcf/robot_config.hpp"

#include <set>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "ite/core/error.hpp"

namespace ite::robots::mjcf {

namespace {

class Reader {
 public:
  Reader(const toml::table& table, std::string source) : t_(table), source_(std::move(source)) {}

  [[noreturn]] void fail(std::string_view key, std::string_view expected) const {
    throw ConfigError(fmt::format("{}: {}: expected {}", source_, key, expected));
  }

  void allow(const toml::table& t,
             std::string_view where,
             const std::set<std::string>& keys) const {
    for (const auto& [k, v] : t) {
      if (keys.count(std::string(k.str())) == 0) {
        throw ConfigError(fmt::format("{}: unknown key '{}{}'", source_, where, k.str()));
      }
    }
  }

  std::string string(const toml::table& t,
                     std::string_view key,
                     bool required,
                     std::string fallback = {}) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        fail(key, "a string (required)");
      }
      return fallback;
    }
    const auto v = n->value<std::string>();
    if (!v) {
      fail(key, "a string");
    }
    return *v;
  }

  double number(const toml::table& t, std::string_view key, double fallback) const {
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      return fallback;
    }
    const auto v = n->value<double>();
    if (!v) {
      fail(key, "a number");
    }
    return *v;
  }

  std::vector<std::string> strings(const toml::table& t,
                                   std::string_view key,
                                   bool required) const {
    std::vector<std::string> out;
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      if (required) {
        fail(key, "an array of names (required)");
      }
      return out;
    }
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      fail(key, "an array of names");
    }
    for (const toml::node& e : *a) {
      const auto v = e.value<std::string>();
      if (!v) {
        fail(key, "an array of names (strings)");
      }
      out.push_back(*v);
    }
    return out;
  }

  std::vector<double> numbers(const toml::table& t, std::string_view key, std::size_t count) const {
    std::vector<double> out;
    const toml::node* n = t.get(key);
    if (n == nullptr) {
      return out;
    }
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      fail(key, "an array of numbers");
    }
    for (const toml::node& e : *a) {
      const auto v = e.value<double>();
      if (!v) {
        fail(key, "an array of numbers");
      }
      out.push_back(*v);
    }
    if (count > 0 && out.size() != count) {
      fail(key, fmt::format("{} numbers, got {}", count, out.size()));
    }
    return out;
  }

  const toml::table& root() const { return t_; }

 private:
  const toml::table& t_;
  std::string source_;
};

}  // namespace

std::filesystem::path parse_robot_flag(std::string_view value) {
  constexpr std::string_view kPrefix = "mjcf:";
  if (value.substr(0, kPrefix.size()) != kPrefix || value.size() == kPrefix.size()) {
    throw ConfigError(fmt::format("--robot '{}': expected hexapod or mjcf:FILE.xml", value));
  }
  return std::filesystem::path(std::string(value.substr(kPrefix.size())));
}

sim::mujoco::MjcfRobotConfig load_robot_config(const std::filesystem::path& path,
                                               const std::filesystem::path& model_override) {
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw ConfigError(fmt::format("{}:{}: {}", path.string(), where.line, e.description()));
  }
  const Reader r(table, path.string());
  r.allow(table, "",
          {"model", "base_body", "forward_axis", "feet", "ground_geom", "duration_s",
           "control_dt_s", "settle_s", "signal"});
  sim::mujoco::MjcfRobotConfig c;
  c.source = path.string();
  const std::string model = r.string(table, "model", model_override.empty());
  c.model_path = !model_override.empty() ? model_override : path.parent_path() / model;
  c.base_body = r.string(table, "base_body", true);
  const std::vector<double> axis = r.numbers(table, "forward_axis", 3);
  if (!axis.empty()) {
    c.forward_axis = {axis[0], axis[1], axis[2]};
  }
  c.feet = r.strings(table, "feet", true);
  c.ground_geom = r.string(table, "ground_geom", false, c.ground_geom);
  c.duration_s = r.number(table, "duration_s", c.duration_s);
  c.control_dt_s = r.number(table, "control_dt_s", c.control_dt_s);
  c.settle_s = r.number(table, "settle_s", c.settle_s);
  const toml::array* signals = table["signal"].as_array();
  if (signals == nullptr) {
    r.fail("signal", "an array of tables [[signal]] (required)");
  }
  for (const toml::node& n : *signals) {
    const toml::table* s = n.as_table();
    if (s == nullptr) {
      r.fail("signal", "an array of tables [[signal]]");
    }
    r.allow(*s, "signal.", {"name", "actuators", "signs", "ctrl_range"});
    sim::mujoco::SignalGroup g;
    g.name = r.string(*s, "name", false, fmt::format("signal {}", c.signals.size()));
    g.actuators = r.strings(*s, "actuators", true);
    g.signs = r.numbers(*s, "signs", 0);
    const std::vector<double> range = r.numbers(*s, "ctrl_range", 2);
    if (!range.empty()) {
      if (!(range[0] < range[1])) {
        r.fail("signal.ctrl_range", "[lower, upper] with lower < upper");
      }
      g.ctrl_lower = range[0];
      g.ctrl_upper = range[1];
    }
    c.signals.push_back(std::move(g));
  }
  return c;
}

}  // namespace ite::robots::mjcf
