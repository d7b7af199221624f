#include "apps/ite/map_config.hpp"

#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/sim/physics.hpp"

namespace ite::app {

namespace hx = ite::robots::hexapod;

MapRunConfig::MapRunConfig() {
  // the hexapod's displacement can be negative: the QD score counts from -1 m
  map_elites.archive.qd_score_offset = -1.0;
}

void MapRunConfig::validate() const {
  const auto fail = [](const std::string& field, const std::string& value,
                       const std::string& expected) {
    throw ConfigError(fmt::format("map config: {} = {}, expected {}", field, value, expected));
  };
  if (robot != "hexapod") {
    fail("robot", robot, "'hexapod' or 'arm'");
  }
  (void)sim::parse_physics(physics, "map config: physics");
  if (physics == "mujoco" && evaluation.dt_s != robots::hexapod::EvalConfig{}.dt_s) {
    fail("evaluation.dt_s", fmt::format("{}", evaluation.dt_s),
         "0.015 with physics mujoco (the control step; MuJoCo's own step is 5 ms)");
  }
  try {
    (void)hx::descriptor_spec(descriptor);
  } catch (const ConfigError& e) {
    fail("descriptor", descriptor, std::string("a known descriptor: ") + e.what());
  }
  if (checkpoint_every < 1) {
    fail("checkpoint_every", std::to_string(checkpoint_every), "an integer >= 1 (generations)");
  }
  if (cells != "grid" && cells != "cvt") {
    fail("map.cells", cells, "'grid' or 'cvt'");
  }
  if (cells == "cvt" && (cvt_cells < 1 || cvt_samples < cvt_cells)) {
    fail("map.cvt_samples", std::to_string(cvt_samples),
         fmt::format("at least map.cvt_cells = {} (and cvt_cells >= 1)", cvt_cells));
  }
  if (emitter != "sampled" && emitter != "polynomial" && emitter != "iso_line") {
    fail("emitter.type", emitter, "'sampled', 'polynomial' or 'iso_line'");
  }
  if (!std::isfinite(slope_deg) || slope_deg < -20.0 || slope_deg > 20.0) {
    fail("evaluation.slope_deg", fmt::format("{}", slope_deg), "degrees in [-20, 20]");
  }
  map_elites.validate();
  sampled.validate();
  polynomial.validate();
  iso_line.validate();
  evaluation.validate();
  (void)hx::parse_damages(damage);
}

std::string MapRunConfig::to_toml() const {
  toml::table t;
  t.insert("map", toml::table{{"robot", robot},
                              {"physics", physics},
                              {"descriptor", descriptor},
                              {"evaluations", static_cast<std::int64_t>(evaluations)},
                              {"seed", static_cast<std::int64_t>(seed)},
                              {"checkpoint_every", checkpoint_every},
                              {"cells", cells},
                              {"cvt_cells", cvt_cells},
                              {"cvt_samples", cvt_samples}});
  t.insert("map_elites",
           toml::table{{"num_random_init", static_cast<std::int64_t>(map_elites.num_random_init)},
                       {"batch_size", static_cast<std::int64_t>(map_elites.batch_size)}});
  t.insert("archive",
           toml::table{{"insertion_rule", map_elites.archive.insertion_rule ==
                                                  qd::InsertionRule::kPaper
                                              ? "paper"
                                              : "elitist"},
                       {"epsilon", map_elites.archive.epsilon},
                       {"qd_score_offset", map_elites.archive.qd_score_offset}});
  t.insert("emitter", toml::table{{"type", emitter},
                                  {"num_values", sampled.num_values},
                                  {"mutation_rate", sampled.mutation_rate},
                                  {"eta", polynomial.eta},
                                  {"polynomial_mutation_rate", polynomial.mutation_rate},
                                  {"iso_stddev", iso_line.iso_stddev},
                                  {"line_stddev", iso_line.line_stddev}});
  toml::array dmg;
  for (const auto& d : damage) {
    dmg.push_back(d);
  }
  t.insert("evaluation",
           toml::table{{"variant", evaluation.variant == hx::EvalConfig::Variant::kMapCreation
                                       ? "map"
                                       : "adaptation"},
                       {"duration_s", evaluation.duration_s},
                       {"dt_s", evaluation.dt_s},
                       {"slope_deg", slope_deg},
                       {"damage", dmg}});
  std::ostringstream s;
  s << "# ite map: resolved configuration (defaults = Cully et al. 2015)\n" << t << "\n";
  return s.str();
}

namespace {

class Loader {
 public:
  Loader(const toml::table& root, std::string path) : root_(root), path_(std::move(path)) {}

  /// checks that a section holds only known keys
  void allow(const char* section, const std::set<std::string>& keys) const {
    const toml::node* n = root_.get(section);
    if (n == nullptr) {
      return;
    }
    const toml::table* t = n->as_table();
    if (t == nullptr) {
      throw ConfigError(fmt::format("{}:{}: '{}' must be a table", path_,
                                    n->source().begin.line, section));
    }
    for (const auto& [k, v] : *t) {
      if (keys.count(std::string(k.str())) == 0) {
        std::string known;
        for (const auto& key : keys) {
          known += (known.empty() ? "" : ", ") + key;
        }
        throw ConfigError(fmt::format("{}:{}: unknown key '{}.{}' (known: {})", path_,
                                      v.source().begin.line, section, k.str(), known));
      }
    }
  }

  template <typename T>
  void get(const char* section, const char* key, T& out) const {
    const toml::node_view<const toml::node> n = root_[section][key];
    if (!n) {
      return;
    }
    const int line = static_cast<int>(n.node()->source().begin.line);
    if constexpr (std::is_same_v<T, std::string>) {
      const auto v = n.value<std::string>();
      if (!v) {
        throw ConfigError(fmt::format("{}:{}: {}.{} must be a string", path_, line, section, key));
      }
      out = *v;
    } else if constexpr (std::is_same_v<T, double>) {
      const auto v = n.value<double>();
      if (!v) {
        throw ConfigError(fmt::format("{}:{}: {}.{} must be a number", path_, line, section, key));
      }
      out = *v;
    } else {
      const auto v = n.value_exact<std::int64_t>();
      if (!v || *v < 0 || (std::is_same_v<T, int> && *v > std::numeric_limits<int>::max())) {
        throw ConfigError(fmt::format("{}:{}: {}.{} must be a non-negative integer", path_, line,
                                      section, key));
      }
      out = static_cast<T>(*v);
    }
  }

  void get_strings(const char* section, const char* key, std::vector<std::string>& out) const {
    const toml::node_view<const toml::node> n = root_[section][key];
    if (!n) {
      return;
    }
    const toml::array* a = n.as_array();
    const int line = static_cast<int>(n.node()->source().begin.line);
    if (a == nullptr) {
      throw ConfigError(fmt::format("{}:{}: {}.{} must be an array of strings", path_, line,
                                    section, key));
    }
    out.clear();
    for (const toml::node& e : *a) {
      const auto v = e.value<std::string>();
      if (!v) {
        throw ConfigError(fmt::format("{}:{}: {}.{} must be an array of strings", path_, line,
                                      section, key));
      }
      out.push_back(*v);
    }
  }

 private:
  const toml::table& root_;
  std::string path_;
};

}  // namespace

void load_map_config(const std::filesystem::path& path, MapRunConfig& c) {
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    if (!std::filesystem::exists(path)) {
      throw IoError(fmt::format("{}: cannot open the config file", path.string()));
    }
    throw ConfigError(fmt::format("{}:{}: {}", path.string(), e.source().begin.line,
                                  e.description()));
  }
  const std::string where = path.string();
  const Loader l(root, where);
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "map" && key != "map_elites" && key != "archive" && key != "emitter"
        && key != "evaluation") {
      throw ConfigError(fmt::format("{}:{}: unknown section '{}' (known: map, map_elites, "
                                    "archive, emitter, evaluation)",
                                    where, v.source().begin.line, key));
    }
  }
  l.allow("map", {"robot", "descriptor", "evaluations", "seed", "checkpoint_every", "cells",
                  "cvt_cells", "cvt_samples", "physics"});
  l.allow("map_elites", {"num_random_init", "batch_size"});
  l.allow("archive", {"insertion_rule", "epsilon", "qd_score_offset"});
  l.allow("emitter", {"type", "num_values", "mutation_rate", "eta", "polynomial_mutation_rate",
                      "iso_stddev", "line_stddev"});
  l.allow("evaluation", {"variant", "duration_s", "dt_s", "slope_deg", "damage"});
  l.get("map", "robot", c.robot);
  l.get("map", "physics", c.physics);
  l.get("map", "descriptor", c.descriptor);
  l.get("map", "evaluations", c.evaluations);
  l.get("map", "seed", c.seed);
  l.get("map", "checkpoint_every", c.checkpoint_every);
  l.get("map", "cells", c.cells);
  l.get("map", "cvt_cells", c.cvt_cells);
  l.get("map", "cvt_samples", c.cvt_samples);
  l.get("map_elites", "num_random_init", c.map_elites.num_random_init);
  l.get("map_elites", "batch_size", c.map_elites.batch_size);
  std::string rule;
  l.get("archive", "insertion_rule", rule);
  if (!rule.empty()) {
    if (rule != "paper" && rule != "elitist") {
      throw ConfigError(fmt::format("{}: archive.insertion_rule = '{}', expected 'paper' or "
                                    "'elitist'",
                                    where, rule));
    }
    c.map_elites.archive.insertion_rule =
        rule == "paper" ? qd::InsertionRule::kPaper : qd::InsertionRule::kElitist;
  }
  l.get("archive", "epsilon", c.map_elites.archive.epsilon);
  l.get("archive", "qd_score_offset", c.map_elites.archive.qd_score_offset);
  l.get("emitter", "type", c.emitter);
  l.get("emitter", "num_values", c.sampled.num_values);
  l.get("emitter", "mutation_rate", c.sampled.mutation_rate);
  l.get("emitter", "eta", c.polynomial.eta);
  l.get("emitter", "polynomial_mutation_rate", c.polynomial.mutation_rate);
  l.get("emitter", "iso_stddev", c.iso_line.iso_stddev);
  l.get("emitter", "line_stddev", c.iso_line.line_stddev);
  std::string variant;
  l.get("evaluation", "variant", variant);
  if (!variant.empty()) {
    if (variant != "map" && variant != "adaptation") {
      throw ConfigError(fmt::format("{}: evaluation.variant = '{}', expected 'map' or "
                                    "'adaptation'",
                                    where, variant));
    }
    c.evaluation.variant = variant == "map" ? hx::EvalConfig::Variant::kMapCreation
                                            : hx::EvalConfig::Variant::kAdaptation;
  }
  l.get("evaluation", "duration_s", c.evaluation.duration_s);
  double dt = c.evaluation.dt_s;
  l.get("evaluation", "dt_s", dt);
  if (dt != c.evaluation.dt_s) {
    c.evaluation = c.evaluation.with_time_step(dt);
  }
  l.get("evaluation", "slope_deg", c.slope_deg);
  l.get_strings("evaluation", "damage", c.damage);
  try {
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  }
}

}  // namespace ite::app
