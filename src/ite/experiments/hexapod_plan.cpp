#include "ite/experiments/hexapod_plan.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"

namespace ite::experiments {

namespace {

constexpr int kNumLegs = 6;  // the hexapod's

std::vector<Condition> leg_removals() {
  std::vector<Condition> c;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    c.push_back({fmt::format("leg{}", leg),
                 fmt::format("leg {} removed{}", leg, leg == 3 ? " (C4)" : ""),
                 {fmt::format("missing:{}", leg)}, 0.0});
  }
  return c;
}

}  // namespace

std::vector<std::string> experiment_names() {
  return {"damage", "knockouts", "slopes", "descriptors"};
}

Plan make_plan(const std::string& name, const std::string& scale) {
  if (scale != "small" && scale != "paper") {
    throw ConfigError(fmt::format("--scale '{}': expected 'small' or 'paper'", scale));
  }
  const bool paper = scale == "paper";
  Plan p;
  p.name = name;
  p.scale = scale;
  if (name == "damage") {
    p.conditions = {{"C1", "C1: intact", {}, 0.0},
                    {"C2", "C2: leg 5 shortened by half", {"shortened:5"}, 0.0},
                    {"C3", "C3: leg 2 unpowered", {"unpowered:2"}, 0.0}};
    for (const Condition& c : leg_removals()) {
      p.conditions.push_back(c);
    }
    p.conditions.push_back({"C5", "C5: legs 1 and 4 removed", {"missing:1", "missing:4"}, 0.0});
    p.conditions.push_back({"C6", "C6: leg 0 repaired", {"repaired:0"}, 0.0});
    p.methods = {"ite"};
    p.replicates = paper ? 10 : 3;
    p.budget = 20;
    p.use_stop = true;
    p.checkpoints = {};
  } else if (name == "knockouts") {
    p.conditions = leg_removals();
    p.methods = {"ite", "random", "bo-noprior", "bo-params", "policy-gradient"};
    p.replicates = paper ? 10 : 1;
    p.budget = 150;
    p.use_stop = false;
    p.checkpoints = {17, 150};
  } else if (name == "slopes") {
    std::vector<Condition> base = {{"intact", "intact", {}, 0.0}};
    for (const Condition& c : leg_removals()) {
      base.push_back(c);
    }
    const std::vector<double> slopes =
        paper ? std::vector<double>{-20, -15, -10, -5, 0, 5, 10, 15, 20}
              : std::vector<double>{-20, -10, 0, 10, 20};
    for (double s : slopes) {
      for (const Condition& c : base) {
        p.conditions.push_back({fmt::format("{}@{:+g}", c.name, s),
                                fmt::format("{}, slope {:+g} deg", c.label, s), c.damages, s});
      }
    }
    p.methods = {"ite"};
    p.replicates = paper ? 10 : 1;
    p.budget = 20;
    p.use_stop = true;
  } else if (name == "descriptors") {
    p.conditions = leg_removals();
    p.methods = {"duty",       "orientation",  "displacement", "energy_total",
                 "energy_relative", "deviation", "grf_total",  "grf_relative",
                 "leg_pitch",  "leg_roll",     "leg_yaw",      "random:1"};
    p.methods_are_descriptors = true;
    p.baseline = "duty";
    p.replicates = paper ? 10 : 1;
    p.budget = 150;
    p.use_stop = false;
    p.checkpoints = {17, 150};
    p.map_evaluations = paper ? 200000 : 600;
  } else {
    throw ConfigError(fmt::format("ite experiment {}: unknown experiment", name));
  }
  return p;
}

// ---- raw results on disk -----------------------------------------------------------------------

void select_conditions(Plan& plan, const std::vector<std::string>& only) {
  if (only.empty()) {
    return;
  }
  for (const std::string& key : only) {
    const bool found = std::any_of(plan.conditions.begin(), plan.conditions.end(),
                                   [&](const Condition& c) { return c.name == key; });
    if (!found) {
      std::string names;
      for (const Condition& c : plan.conditions) {
        names += fmt::format("{}{}", names.empty() ? "" : ", ", c.name);
      }
      throw ConfigError(fmt::format("--only {}: not a condition of {} (expected one of {})", key,
                                    plan.name, names));
    }
  }
  std::vector<Condition> kept;  // in the plan's order
  for (const Condition& c : plan.conditions) {
    if (std::find(only.begin(), only.end(), c.name) != only.end()) {
      kept.push_back(c);
    }
  }
  plan.conditions = std::move(kept);
}

void select_methods(Plan& plan, const std::vector<std::string>& methods) {
  if (methods.empty()) {
    return;
  }
  for (const std::string& m : methods) {
    if (std::find(plan.methods.begin(), plan.methods.end(), m) == plan.methods.end()) {
      throw ConfigError(
          fmt::format("--method {}: not a method of ite experiment {}", m, plan.name));
    }
  }
  plan.methods = methods;
}

std::vector<Cell> plan_cells(const Plan& plan, std::size_t num_maps) {
  std::vector<Cell> cells;
  for (std::size_t c = 0; c < plan.conditions.size(); ++c) {
    for (std::size_t m = 0; m < plan.methods.size(); ++m) {
      for (std::size_t k = 0; k < num_maps; ++k) {
        if (plan.methods_are_descriptors && k != m) {
          continue;  // each descriptor adapts with its own map
        }
        for (int r = 0; r < plan.replicates; ++r) {
          cells.push_back({c, m, k, r});
        }
      }
    }
  }
  return cells;
}

std::uint64_t cell_seed(std::uint64_t seed, std::size_t index) {
  return Rng::derive(seed, 1000 + index).uniform_int(1ULL << 62);
}

std::string cell_key(const std::string& condition, const std::string& method,
                     std::size_t map_index, int replicate) {
  return fmt::format("{}|{}|{}|{}", condition, method, map_index, replicate);
}

}  // namespace ite::experiments
