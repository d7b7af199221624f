#include "ite/robots/hexapod/map_config.hpp"

#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/descriptor.hpp"
#include "ite/sim/physics.hpp"

namespace ite::robots::hexapod {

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
    throw ConfigError(fmt::format("map config: [map] robot = '{}', but this is a run of the "
                                  "hexapod (ite map without --robot, or --robot hexapod); run "
                                  "that config with --robot {}",
                                  quote_for_message(robot), quote_for_message(robot)));
  }
  (void)sim::parse_physics(physics, "map config: physics");
  if (physics == "mujoco" && evaluation.dt_s != EvalConfig{}.dt_s) {
    fail("evaluation.dt_s", fmt::format("{}", evaluation.dt_s),
         "0.015 with physics mujoco (the control step; MuJoCo's own step is 5 ms)");
  }
  try {
    (void)descriptor_spec(descriptor);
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
  emitter.validate();
  if (!std::isfinite(slope_deg) || slope_deg < -20.0 || slope_deg > 20.0) {
    fail("evaluation.slope_deg", fmt::format("{}", slope_deg), "degrees in [-20, 20]");
  }
  map_elites.validate();
  evaluation.validate();
  (void)parse_damages(damage);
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
  const auto emitter_table = [](const qd::EmitterSpec& e) {
    return toml::table{{"type", e.type},
                       {"num_values", e.sampled.num_values},
                       {"mutation_rate", e.sampled.mutation_rate},
                       {"eta", e.polynomial.eta},
                       {"polynomial_mutation_rate", e.polynomial.mutation_rate},
                       {"iso_stddev", e.iso_line.iso_stddev},
                       {"line_stddev", e.iso_line.line_stddev},
                       {"selector", qd::to_string(e.selector.kind)},
                       {"tournament_size", static_cast<std::int64_t>(e.selector.tournament_size)},
                       {"sigma0", e.cma_me.sigma0},
                       {"lambda", static_cast<std::int64_t>(e.cma_me.lambda)},
                       {"max_resamples", static_cast<std::int64_t>(e.cma_me.max_resamples)},
                       {"num_emitters", static_cast<std::int64_t>(e.num_emitters)}};
  };
  toml::table em = emitter_table(emitter.spec);
  em.insert("allocation", qd::to_string(emitter.multi.allocation));
  toml::array shares;
  for (double w : emitter.multi.shares) {
    shares.push_back(w);
  }
  em.insert("shares", shares);
  em.insert("num_active", static_cast<std::int64_t>(emitter.multi.num_active));
  em.insert("exploration", emitter.multi.exploration);
  if (!emitter.children.empty()) {
    toml::array kids;
    for (const qd::EmitterSpec& c : emitter.children) {
      kids.push_back(emitter_table(c));
    }
    em.insert("children", kids);
  }
  t.insert("emitter", em);
  toml::array dmg;
  for (const auto& d : damage) {
    dmg.push_back(d);
  }
  t.insert("evaluation",
           toml::table{{"variant", evaluation.variant == EvalConfig::Variant::kMapCreation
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

/// a TOML value as the file writes it, for messages
std::string toml_text(const toml::node& node) {
  std::ostringstream out;
  node.visit([&](const auto& v) { out << v; });
  return out.str();
}

}  // namespace

namespace {

class Loader {
 public:
  Loader(const toml::table& root, std::string path) : root_(root), path_(std::move(path)) {}

  /// a loader whose only section is `table`, named `section` in messages (array elements)
  Loader(const toml::table& root, std::string path, std::string section, const toml::table* table)
      : root_(root), path_(std::move(path)), section_name_(std::move(section)), section_(table) {}

  /// checks that a section holds only known keys
  void allow(const char* section, const std::set<std::string>& keys) const {
    const toml::node* n = section_ != nullptr && section == section_name_ ? section_
                                                                          : root_.get(section);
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
    const toml::node_view<const toml::node> n = lookup(section, key);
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
      const std::int64_t max = std::is_same_v<T, int> ? std::numeric_limits<int>::max()
                                                      : std::numeric_limits<std::int64_t>::max();
      if (!v || *v < 0 || *v > max) {
        throw ConfigError(fmt::format("{}:{}: {}.{} = {}, expected an integer in 0..{}", path_,
                                      line, section, key,
                                      quote_for_message(toml_text(*n.node())), max));
      }
      out = static_cast<T>(*v);
    }
  }

  void get_reals(const char* section, const char* key, std::vector<double>& out) const {
    get_array(section, key, out, "numbers");
  }

  void get_strings(const char* section, const char* key, std::vector<std::string>& out) const {
    get_array(section, key, out, "strings");
  }

 private:
  /// an array whose every element is a T (`what` names them in the message)
  template <typename T>
  void get_array(const char* section, const char* key, std::vector<T>& out,
                 const char* what) const {
    const toml::node_view<const toml::node> n = lookup(section, key);
    if (!n) {
      return;
    }
    const toml::array* a = n.as_array();
    const int line = static_cast<int>(n.node()->source().begin.line);
    const auto fail = [&] {
      return ConfigError(fmt::format("{}:{}: {}.{} must be an array of {}", path_, line, section,
                                     key, what));
    };
    if (a == nullptr) {
      throw fail();
    }
    out.clear();
    for (const toml::node& e : *a) {
      const auto v = e.value<T>();
      if (!v) {
        throw fail();
      }
      out.push_back(*v);
    }
  }

  [[nodiscard]] toml::node_view<const toml::node> lookup(const char* section,
                                                         const char* key) const {
    if (section_ != nullptr && section == section_name_) {
      return (*section_)[key];
    }
    return root_[section][key];
  }

  const toml::table& root_;
  std::string path_;
  std::string section_name_;
  const toml::table* section_{nullptr};
};

const std::set<std::string> kEmitterKeys{
    "type",         "num_values", "mutation_rate", "eta",           "polynomial_mutation_rate",
    "iso_stddev",   "line_stddev", "selector",     "tournament_size", "sigma0",
    "lambda",       "max_resamples", "num_emitters"};

/// one emitter's keys from `section` of `l`'s table
void load_emitter(const Loader& l, const char* section, const std::string& where,
                  qd::EmitterSpec& e) {
  l.get(section, "type", e.type);
  l.get(section, "num_values", e.sampled.num_values);
  l.get(section, "mutation_rate", e.sampled.mutation_rate);
  l.get(section, "eta", e.polynomial.eta);
  l.get(section, "polynomial_mutation_rate", e.polynomial.mutation_rate);
  l.get(section, "iso_stddev", e.iso_line.iso_stddev);
  l.get(section, "line_stddev", e.iso_line.line_stddev);
  std::string selector;
  l.get(section, "selector", selector);
  if (!selector.empty()) {
    if (selector != "uniform" && selector != "curiosity") {
      throw ConfigError(fmt::format("{}: {}.selector = '{}', expected 'uniform' or 'curiosity'",
                                    where, section, selector));
    }
    e.selector.kind =
        selector == "uniform" ? qd::ParentSelector::kUniform : qd::ParentSelector::kCuriosity;
  }
  l.get(section, "tournament_size", e.selector.tournament_size);
  l.get(section, "sigma0", e.cma_me.sigma0);
  l.get(section, "lambda", e.cma_me.lambda);
  l.get(section, "max_resamples", e.cma_me.max_resamples);
  l.get(section, "num_emitters", e.num_emitters);
}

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
  std::set<std::string> top_emitter_keys = kEmitterKeys;
  top_emitter_keys.insert({"allocation", "shares", "num_active", "exploration", "children"});
  l.allow("emitter", top_emitter_keys);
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
  load_emitter(l, "emitter", where, c.emitter.spec);
  std::string allocation;
  l.get("emitter", "allocation", allocation);
  if (!allocation.empty()) {
    if (allocation != "fixed" && allocation != "bandit") {
      throw ConfigError(fmt::format("{}: emitter.allocation = '{}', expected 'fixed' or 'bandit'",
                                    where, allocation));
    }
    c.emitter.multi.allocation = allocation == "fixed" ? qd::Allocation::kFixed : qd::Allocation::kBandit;
  }
  l.get_reals("emitter", "shares", c.emitter.multi.shares);
  l.get("emitter", "num_active", c.emitter.multi.num_active);
  l.get("emitter", "exploration", c.emitter.multi.exploration);
  if (const toml::node* kids = root["emitter"]["children"].node()) {
    const toml::array* a = kids->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      throw ConfigError(fmt::format("{}:{}: emitter.children must be an array of tables "
                                    "([[emitter.children]])",
                                    where, kids->source().begin.line));
    }
    c.emitter.children.clear();
    for (std::size_t k = 0; k < a->size(); ++k) {
      const std::string section = fmt::format("emitter.children[{}]", k);
      const Loader child(root, where, section, a->get(k)->as_table());
      child.allow(section.c_str(), kEmitterKeys);
      qd::EmitterSpec spec;
      load_emitter(child, section.c_str(), where, spec);
      c.emitter.children.push_back(spec);
    }
  }
  std::string variant;
  l.get("evaluation", "variant", variant);
  if (!variant.empty()) {
    if (variant != "map" && variant != "adaptation") {
      throw ConfigError(fmt::format("{}: evaluation.variant = '{}', expected 'map' or "
                                    "'adaptation'",
                                    where, variant));
    }
    c.evaluation.variant = variant == "map" ? EvalConfig::Variant::kMapCreation
                                            : EvalConfig::Variant::kAdaptation;
  }
  l.get("evaluation", "duration_s", c.evaluation.duration_s);
  double dt = c.evaluation.dt_s;
  l.get("evaluation", "dt_s", dt);
  l.get("evaluation", "slope_deg", c.slope_deg);
  l.get_strings("evaluation", "damage", c.damage);
  // every check of the settings names the file they come from
  try {
    if (dt != c.evaluation.dt_s) {
      c.evaluation = c.evaluation.with_time_step(dt);
    }
    c.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", where, e.what()));
  }
}

}  // namespace ite::robots::hexapod
