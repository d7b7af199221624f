#include "ite/robots/arm/map_config.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "ite/core/error.hpp"

namespace ite::robots::arm {

namespace {

/// the largest budget or seed of a map run: maps store them as TOML (signed 64-bit) integers
constexpr auto kMaxStoredInteger =
    static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

toml::table parse_toml(const std::filesystem::path& path) {
  try {
    return toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) {
      throw IoError(fmt::format("{}: cannot open the config file", path.string()));
    }
    throw ConfigError(
        fmt::format("{}:{}: {}", path.string(), e.source().begin.line, e.description()));
  }
}

}  // namespace

ArmMapConfig::ArmMapConfig() {
  map_elites.num_random_init = 400;
  map_elites.batch_size = 400;
  map_elites.archive.qd_score_offset = -3.0;  // fitness >= -(pi/2)^2: rad^2
}

void ArmMapConfig::validate() const {
  (void)grid_config(cells_per_dim);
  if (checkpoint_every < 1) {
    throw ConfigError(
        fmt::format("arm map config: map.checkpoint_every = {}, expected an "
                    "integer >= 1 (generations)",
                    checkpoint_every));
  }
  map_elites.validate();
  polynomial.validate();
}

std::string ArmMapConfig::to_toml() const {
  toml::table t;
  t.insert("map", toml::table{{"robot", "arm"},
                              {"evaluations", static_cast<std::int64_t>(evaluations)},
                              {"seed", static_cast<std::int64_t>(seed)},
                              {"cells_per_dim", cells_per_dim},
                              {"checkpoint_every", checkpoint_every}});
  t.insert("map_elites",
           toml::table{{"num_random_init", static_cast<std::int64_t>(map_elites.num_random_init)},
                       {"batch_size", static_cast<std::int64_t>(map_elites.batch_size)}});
  t.insert("emitter",
           toml::table{{"eta", polynomial.eta}, {"mutation_rate", polynomial.mutation_rate}});
  std::ostringstream s;
  s << "# ite map --robot arm: resolved configuration (docs/arm.md)\n" << t << "\n";
  return s.str();
}

void load_arm_map_config(const std::filesystem::path& path, ArmMapConfig& c) {
  const toml::table root = parse_toml(path);
  const std::string where = path.string();
  const std::map<std::string, std::set<std::string>> known{
      {"map", {"robot", "evaluations", "seed", "cells_per_dim", "checkpoint_every"}},
      {"map_elites", {"num_random_init", "batch_size"}},
      {"emitter", {"eta", "mutation_rate"}}};
  for (const auto& [section, node] : root) {
    const auto it = known.find(std::string(section.str()));
    if (it == known.end() || !node.is_table()) {
      throw ConfigError(
          fmt::format("{}:{}: unknown section '{}' (known: map, map_elites, "
                      "emitter)",
                      where, node.source().begin.line, section.str()));
    }
    for (const auto& [key, value] : *node.as_table()) {
      if (it->second.count(std::string(key.str())) == 0) {
        throw ConfigError(fmt::format("{}:{}: unknown key '{}.{}'", where,
                                      value.source().begin.line, section.str(), key.str()));
      }
    }
  }
  const auto integer = [&](const char* section, const char* key, auto& out) {
    const auto node = root[section][key];
    if (!node) {
      return;
    }
    using T = std::remove_reference_t<decltype(out)>;
    const auto v = node.template value_exact<std::int64_t>();
    const auto max = static_cast<std::int64_t>(std::min<std::uint64_t>(
        static_cast<std::uint64_t>(std::numeric_limits<T>::max()), kMaxStoredInteger));
    if (!v || *v < 0 || *v > max) {
      throw ConfigError(fmt::format("{}:{}: {}.{} must be an integer in 0..{}", where,
                                    node.node()->source().begin.line, section, key, max));
    }
    out = static_cast<T>(*v);
  };
  const auto number = [&](const char* section, const char* key, double& out) {
    const auto node = root[section][key];
    if (!node) {
      return;
    }
    const auto v = node.template value<double>();
    if (!v) {
      throw ConfigError(fmt::format("{}:{}: {}.{} must be a number", where,
                                    node.node()->source().begin.line, section, key));
    }
    out = *v;
  };
  if (const auto robot = root["map"]["robot"].value<std::string>(); robot && *robot != "arm") {
    throw ConfigError(
        fmt::format("{}: map.robot = '{}', expected 'arm' (this is ite map --robot "
                    "arm)",
                    where, *robot));
  }
  integer("map", "evaluations", c.evaluations);
  integer("map", "seed", c.seed);
  integer("map", "cells_per_dim", c.cells_per_dim);
  integer("map", "checkpoint_every", c.checkpoint_every);
  integer("map_elites", "num_random_init", c.map_elites.num_random_init);
  integer("map_elites", "batch_size", c.map_elites.batch_size);
  number("emitter", "eta", c.polynomial.eta);
  number("emitter", "mutation_rate", c.polynomial.mutation_rate);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  }
}

}  // namespace ite::robots::arm
