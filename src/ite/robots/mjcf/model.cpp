#include "ite/robots/mjcf/model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::robots::mjcf {

namespace mj = ite::sim::mujoco;

namespace {

int require_id(const mj::CompiledModel& m, mj::MjcfObject type, const std::string& name,
               const char* what, const MjcfRobotConfig& c) {
  const int id = mj::find_object(m, type, name);
  if (id < 0) {
    throw ConfigError(fmt::format("{}: unknown {} '{}' (not in {})", c.source, what, name,
                                  c.model_path.string()));
  }
  return id;
}

}  // namespace

MjcfModel::MjcfModel(MjcfRobotConfig config) : config_(std::move(config)) {
  const MjcfRobotConfig& c = config_;
  if (c.signals.empty()) {
    throw ConfigError(
        fmt::format("{}: no [[signal]] groups: the controller drives nothing", c.source));
  }
  if (c.feet.empty()) {
    throw ConfigError(
        fmt::format("{}: feet = []: the duty-factor descriptor needs at least one "
                    "foot geom",
                    c.source));
  }
  model_ = mj::CompiledModel::from_file(c.model_path);
  if (!(std::isfinite(c.slope_rad) && std::abs(c.slope_rad) <= std::numbers::pi / 4)) {
    throw ConfigError(fmt::format("{}: slope {} rad, expected within +-pi/4", c.source,
                                  c.slope_rad));
  }
  if (!c.missing_bodies.empty() || !c.unpowered_actuators.empty() || c.slope_rad != 0.0) {
    model_ = mj::edited_copy(*model_, mj::ModelEdits{.missing_bodies = c.missing_bodies,
                                                     .unpowered_actuators = c.unpowered_actuators,
                                                     .slope_rad = c.slope_rad,
                                                     .forward_axis = c.forward_axis,
                                                     .source = c.source,
                                                     .model_path = c.model_path});
  }
  const mj::CompiledModel& m = *model_;
  base_body_ = require_id(m, mj::MjcfObject::kBody, c.base_body, "body", c);
  ground_geom_ = require_id(m, mj::MjcfObject::kGeom, c.ground_geom, "geom", c);
  for (const std::string& f : c.feet) {
    foot_geoms_.push_back(require_id(m, mj::MjcfObject::kGeom, f, "geom", c));
  }
  std::vector<int> driven;  // the actuators driven so far
  for (std::size_t g = 0; g < c.signals.size(); ++g) {
    const SignalGroup& s = c.signals[g];
    if (s.actuators.empty()) {
      throw ConfigError(fmt::format("{}: signal '{}' drives no actuators", c.source, s.name));
    }
    if (!s.signs.empty() && s.signs.size() != s.actuators.size()) {
      throw ConfigError(fmt::format("{}: signal '{}' has {} signs for {} actuators", c.source,
                                    s.name, s.signs.size(), s.actuators.size()));
    }
    for (std::size_t k = 0; k < s.actuators.size(); ++k) {
      const int a = require_id(m, mj::MjcfObject::kActuator, s.actuators[k], "actuator", c);
      if (std::find(driven.begin(), driven.end(), a) != driven.end()) {
        throw ConfigError(
            fmt::format("{}: actuator '{}' is driven by two signals", c.source, s.actuators[k]));
      }
      driven.push_back(a);
      double lo = s.ctrl_lower;
      double hi = s.ctrl_upper;
      if (!(lo < hi)) {
        const auto range = mj::actuator_ctrl_range(m, a);
        if (!range) {
          throw ConfigError(fmt::format(
              "{}: actuator '{}' has no ctrlrange in the MJCF: give ctrl_range = [lo, hi] in "
              "signal '{}'",
              c.source, s.actuators[k], s.name));
        }
        lo = (*range)[0];
        hi = (*range)[1];
      }
      const double sign = s.signs.empty() ? 1.0 : s.signs[k];
      if (sign != 1.0 && sign != -1.0) {
        throw ConfigError(fmt::format("{}: signal '{}': sign {} for '{}', expected 1 or -1",
                                      c.source, s.name, sign, s.actuators[k]));
      }
      drives_.push_back({a, static_cast<int>(g), 0.5 * (lo + hi), 0.5 * (hi - lo), sign});
    }
  }
  const double timestep = mj::timestep_s(m);
  const double ratio = c.control_dt_s / timestep;
  if (!(c.control_dt_s > 0.0) || std::abs(ratio - std::round(ratio)) > 1e-6 || ratio < 0.5) {
    throw ConfigError(
        fmt::format("{}: control_dt_s = {}, expected a multiple of the MJCF "
                    "timestep {}",
                    c.source, c.control_dt_s, timestep));
  }
  substeps_ = static_cast<int>(std::lround(ratio));
  if (!(c.duration_s > 0.0 && c.duration_s <= 600.0)) {
    throw ConfigError(
        fmt::format("{}: duration_s = {}, expected a value in (0, 600]", c.source, c.duration_s));
  }
  const double norm = std::hypot(c.forward_axis[0], c.forward_axis[1], c.forward_axis[2]);
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    throw ConfigError(fmt::format("{}: forward_axis is zero or not finite", c.source));
  }
  for (double& v : config_.forward_axis) {
    v /= norm;
  }
}

int MjcfModel::num_qpos() const { return mj::num_qpos(*model_); }

MjcfTrialRunner::MjcfTrialRunner(const MjcfModel& robot)
    : robot_(robot), sim_(robot.shared_model(), robot.config().source) {
  for (const MjcfModel::Drive& d : robot_.drives()) {
    sim_.set_control(d.actuator, d.mid);
  }
  const auto steps =
      static_cast<long>(std::lround(robot_.config().settle_s / mj::timestep_s(robot_.model())));
  std::string why;
  for (long k = 0; k < steps; ++k) {
    if (!sim_.step(why)) {
      throw SimError(
          fmt::format("{}: the robot failed to settle: {}", robot_.config().source, why));
    }
  }
  sim_.set_time(0.0);
  sim_.save();
}

qd::Evaluation MjcfTrialRunner::run(std::span<const Signal> signals, std::vector<double>* qpos_trace) {
  const MjcfRobotConfig& c = robot_.config();
  ITE_CHECK(signals.size() == c.signals.size(),
            fmt::format("MjcfTrialRunner::run: {} signals, expected {} (one per signal group)",
                        signals.size(), c.signals.size()));
  sim_.restore();
  const std::array<double, 3> p0 = sim_.body_position(robot_.base_body());
  const auto num_steps = static_cast<long>(std::lround(c.duration_s / c.control_dt_s));
  const std::vector<int>& feet = robot_.foot_geoms();
  const std::size_t num_feet = feet.size();
  std::vector<int> touching(num_feet, 0);
  qd::Evaluation trial;
  std::vector<double> steps_touching(num_feet, 0.0);
  const auto record = [&] {
    if (qpos_trace != nullptr) {
      const std::span<const double> q = sim_.qpos();
      qpos_trace->insert(qpos_trace->end(), q.begin(), q.end());
    }
  };
  record();
  for (long k = 0; k < num_steps; ++k) {
    const double t = static_cast<double>(k) * c.control_dt_s;
    const auto index = static_cast<std::size_t>(static_cast<long>(std::floor(100.0 * t)) % 100);
    for (const MjcfModel::Drive& d : robot_.drives()) {
      sim_.set_control(d.actuator, d.mid + d.sign * d.half_range
                                               * signals[static_cast<std::size_t>(d.group)][index]);
    }
    for (int s = 0; s < robot_.substeps(); ++s) {
      if (!sim_.step(trial.reason)) {
        trial.descriptor.assign(num_feet, 0.0);
        return trial;
      }
      if (s == 0) {
        // the contacts of the state at the start of the control step
        sim_.contacts_with(robot_.ground_geom(), touching_geoms_);
        for (const int other : touching_geoms_) {
          for (std::size_t f = 0; f < num_feet; ++f) {
            if (feet[f] == other) {
              touching[f] = 1;
            }
          }
        }
        for (std::size_t f = 0; f < num_feet; ++f) {
          steps_touching[f] += touching[f];
          touching[f] = 0;
        }
      }
    }
    record();
  }
  const std::array<double, 3> end = sim_.body_position(robot_.base_body());
  trial.fitness = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    trial.fitness += (end[i] - p0[i]) * c.forward_axis[i];
  }
  for (double& d : steps_touching) {
    d /= static_cast<double>(num_steps);
  }
  trial.descriptor = std::move(steps_touching);
  trial.valid = true;
  return trial;
}

}  // namespace ite::robots::mjcf
