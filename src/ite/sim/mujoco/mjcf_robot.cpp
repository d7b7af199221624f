#include "ite/sim/mujoco/mjcf_robot.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::sim::mujoco {

namespace {

int require_id(const mjModel* m,
               mjtObj type,
               const std::string& name,
               const char* what,
               const MjcfRobotConfig& c) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) {
    throw ConfigError(fmt::format("{}: unknown {} '{}' (not in {})", c.source, what, name,
                                  c.model_path.string()));
  }
  return id;
}

/// a copy of the model with the config's damages (the named bodies' subtrees massless,
/// collision-free and unactuated; the unpowered actuators without gain and bias) and its slope
/// (gravity tilted towards -forward_axis)
std::shared_ptr<const CompiledModel> damaged_copy(const CompiledModel& original,
                                                  const MjcfRobotConfig& c) {
  mjModel* m = mj_copyModel(nullptr, original.get());
  if (m == nullptr) {
    throw SimError("MuJoCo could not copy the model of " + c.model_path.string());
  }
  std::vector<char> gone(static_cast<std::size_t>(m->nbody), 0);
  std::vector<int> unpowered;
  try {
    for (const std::string& name : c.missing_bodies) {
      const int id = require_id(m, mjOBJ_BODY, name, "body", c);
      if (id == 0 || m->body_parentid[id] == 0) {
        throw ConfigError(
            fmt::format("{}: missing body '{}' is the world or a root body", c.source, name));
      }
      gone[static_cast<std::size_t>(id)] = 1;
    }
    for (const std::string& name : c.unpowered_actuators) {
      unpowered.push_back(require_id(m, mjOBJ_ACTUATOR, name, "actuator", c));
    }
    if (c.slope_rad != 0.0) {
      const double g = std::sqrt(m->opt.gravity[0] * m->opt.gravity[0]
                                 + m->opt.gravity[1] * m->opt.gravity[1]
                                 + m->opt.gravity[2] * m->opt.gravity[2]);
      if (!(g > 0.0) || std::abs(m->opt.gravity[2] + g) > 1e-9 * g) {
        throw ConfigError(fmt::format(
            "{}: a slope needs the MJCF's gravity along -z (it is {} {} {})", c.source,
            m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]));
      }
      // uphill along f: in the slope's frame gravity pulls back along f by g sin(slope)
      const double fx = c.forward_axis[0];
      const double fy = c.forward_axis[1];
      const double fn = std::hypot(fx, fy);
      if (!(fn > 0.0)) {
        throw ConfigError(fmt::format(
            "{}: a slope needs a horizontal component in forward_axis", c.source));
      }
      m->opt.gravity[0] = -g * std::sin(c.slope_rad) * fx / fn;
      m->opt.gravity[1] = -g * std::sin(c.slope_rad) * fy / fn;
      m->opt.gravity[2] = -g * std::cos(c.slope_rad);
    }
  } catch (...) {
    mj_deleteModel(m);
    throw;
  }
  // bodies are ordered parents first
  for (int b = 1; b < m->nbody; ++b) {
    if (gone[static_cast<std::size_t>(m->body_parentid[b])] != 0) {
      gone[static_cast<std::size_t>(b)] = 1;
    }
  }
  for (int b = 1; b < m->nbody; ++b) {
    if (gone[static_cast<std::size_t>(b)] != 0) {
      m->body_mass[b] = 1e-5;
      for (int k = 0; k < 3; ++k) {
        m->body_inertia[3 * b + k] = 1e-9;
      }
    }
  }
  for (int g = 0; g < m->ngeom; ++g) {
    if (gone[static_cast<std::size_t>(m->geom_bodyid[g])] != 0) {
      m->geom_contype[g] = 0;
      m->geom_conaffinity[g] = 0;
      // nor is drawn (ite render): group 5 is hidden by MuJoCo's default visual options
      m->geom_group[g] = 5;
      m->geom_matid[g] = -1;
      m->geom_rgba[4 * g + 3] = 0.0F;
    }
  }
  for (int a = 0; a < m->nu; ++a) {
    const bool off = std::find(unpowered.begin(), unpowered.end(), a) != unpowered.end();
    if (off
        || (m->actuator_trntype[a] == mjTRN_JOINT
            && gone[static_cast<std::size_t>(m->jnt_bodyid[m->actuator_trnid[2 * a]])] != 0)) {
      for (int k = 0; k < mjNGAIN; ++k) {
        m->actuator_gainprm[mjNGAIN * a + k] = 0.0;
      }
      for (int k = 0; k < mjNBIAS; ++k) {
        m->actuator_biasprm[mjNBIAS * a + k] = 0.0;
      }
    }
  }
  mjData* d = mj_makeData(m);
  if (d != nullptr) {
    mj_setConst(m, d);  // the derived masses and constants of the damaged model
    mj_deleteData(d);
  }
  return CompiledModel::adopt(m, original.xml());
}

}  // namespace

MjcfRobot::MjcfRobot(MjcfRobotConfig config) : config_(std::move(config)) {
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
  model_ = CompiledModel::from_file(c.model_path);
  if (!(std::isfinite(c.slope_rad) && std::abs(c.slope_rad) <= std::numbers::pi / 4)) {
    throw ConfigError(fmt::format("{}: slope {} rad, expected within +-pi/4", c.source,
                                  c.slope_rad));
  }
  if (!c.missing_bodies.empty() || !c.unpowered_actuators.empty() || c.slope_rad != 0.0) {
    model_ = damaged_copy(*model_, c);
  }
  const mjModel* m = model_->get();
  base_body_ = require_id(m, mjOBJ_BODY, c.base_body, "body", c);
  ground_geom_ = require_id(m, mjOBJ_GEOM, c.ground_geom, "geom", c);
  for (const std::string& f : c.feet) {
    foot_geoms_.push_back(require_id(m, mjOBJ_GEOM, f, "geom", c));
  }
  std::vector<char> driven(static_cast<std::size_t>(m->nu), 0);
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
      const int a = require_id(m, mjOBJ_ACTUATOR, s.actuators[k], "actuator", c);
      if (driven[static_cast<std::size_t>(a)] != 0) {
        throw ConfigError(
            fmt::format("{}: actuator '{}' is driven by two signals", c.source, s.actuators[k]));
      }
      driven[static_cast<std::size_t>(a)] = 1;
      double lo = s.ctrl_lower;
      double hi = s.ctrl_upper;
      if (!(lo < hi)) {
        if (m->actuator_ctrllimited[a] == 0) {
          throw ConfigError(fmt::format(
              "{}: actuator '{}' has no ctrlrange in the MJCF: give ctrl_range = [lo, hi] in "
              "signal '{}'",
              c.source, s.actuators[k], s.name));
        }
        lo = m->actuator_ctrlrange[2 * a];
        hi = m->actuator_ctrlrange[2 * a + 1];
      }
      const double sign = s.signs.empty() ? 1.0 : s.signs[k];
      if (sign != 1.0 && sign != -1.0) {
        throw ConfigError(fmt::format("{}: signal '{}': sign {} for '{}', expected 1 or -1",
                                      c.source, s.name, sign, s.actuators[k]));
      }
      drives_.push_back({a, static_cast<int>(g), 0.5 * (lo + hi), 0.5 * (hi - lo), sign});
    }
  }
  const double ratio = c.control_dt_s / m->opt.timestep;
  if (!(c.control_dt_s > 0.0) || std::abs(ratio - std::round(ratio)) > 1e-6 || ratio < 0.5) {
    throw ConfigError(
        fmt::format("{}: control_dt_s = {}, expected a multiple of the MJCF "
                    "timestep {}",
                    c.source, c.control_dt_s, m->opt.timestep));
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

MjcfTrialRunner::MjcfTrialRunner(const MjcfRobot& robot)
    : robot_(robot),
      data_(mj_makeData(robot.model().get())),
      settled_(mj_makeData(robot.model().get())) {
  const mjModel* m = robot_.model().get();
  if (data_ == nullptr || settled_ == nullptr) {
    mj_deleteData(data_);
    mj_deleteData(settled_);
    throw SimError("MuJoCo could not allocate its data for " + robot_.config().source);
  }
  mj_resetData(m, data_);
  if (m->nkey > 0) {
    mj_resetDataKeyframe(m, data_, 0);
  }
  for (const MjcfRobot::Drive& d : robot_.drives()) {
    data_->ctrl[d.actuator] = d.mid;
  }
  const auto steps = static_cast<long>(std::lround(robot_.config().settle_s / m->opt.timestep));
  std::string why;
  for (long k = 0; k < steps; ++k) {
    if (!step_ok(why)) {
      throw SimError(
          fmt::format("{}: the robot failed to settle: {}", robot_.config().source, why));
    }
  }
  data_->time = 0.0;
  mj_copyData(settled_, m, data_);
}

MjcfTrialRunner::~MjcfTrialRunner() {
  mj_deleteData(data_);
  mj_deleteData(settled_);
}

bool MjcfTrialRunner::step_ok(std::string& why) {
  const mjModel* m = robot_.model().get();
  mj_step(m, data_);
  for (int w = 0; w < mjNWARNING; ++w) {
    if (data_->warning[w].number > 0) {
      why = fmt::format("MuJoCo warning {} at t = {} s", w, data_->time);
      return false;
    }
  }
  for (int i = 0; i < m->nq; ++i) {
    if (!std::isfinite(data_->qpos[i]) || std::abs(data_->qpos[i]) > mjMAXVAL) {
      why = "the simulation became unstable (non-finite state)";
      return false;
    }
  }
  return true;
}

int MjcfRobot::num_qpos() const { return model_->get()->nq; }

MjcfTrial MjcfTrialRunner::run(std::span<const Signal> signals, std::vector<double>* qpos_trace) {
  const MjcfRobotConfig& c = robot_.config();
  ITE_CHECK(signals.size() == c.signals.size(),
            fmt::format("MjcfTrialRunner::run: {} signals, expected {} (one per signal group)",
                        signals.size(), c.signals.size()));
  const mjModel* m = robot_.model().get();
  mj_copyData(data_, m, settled_);
  mj_kinematics(m, data_);
  const mjtNum* start = data_->xpos + 3 * robot_.base_body();
  const std::array<double, 3> p0 = {start[0], start[1], start[2]};
  const auto num_steps = static_cast<long>(std::lround(c.duration_s / c.control_dt_s));
  const std::size_t num_feet = robot_.foot_geoms().size();
  std::vector<int> touching(num_feet, 0);
  MjcfTrial trial;
  const auto record = [&] {
    if (qpos_trace != nullptr) {
      qpos_trace->insert(qpos_trace->end(), data_->qpos, data_->qpos + m->nq);
    }
  };
  record();
  for (long k = 0; k < num_steps; ++k) {
    const double t = static_cast<double>(k) * c.control_dt_s;
    const auto index = static_cast<std::size_t>(static_cast<long>(std::floor(100.0 * t)) % 100);
    for (const MjcfRobot::Drive& d : robot_.drives()) {
      data_->ctrl[d.actuator] =
          d.mid + d.sign * d.half_range * signals[static_cast<std::size_t>(d.group)][index];
    }
    for (int s = 0; s < robot_.substeps(); ++s) {
      if (!step_ok(trial.reason)) {
        return trial;
      }
      if (s == 0) {
        // the contacts of the state at the start of the control step
        for (int i = 0; i < data_->ncon; ++i) {
          const mjContact& con = data_->contact[i];
          const int other = con.geom1 == robot_.ground_geom()   ? con.geom2
                            : con.geom2 == robot_.ground_geom() ? con.geom1
                                                                : -1;
          for (std::size_t f = 0; f < num_feet && other >= 0; ++f) {
            if (robot_.foot_geoms()[f] == other) {
              touching[f] = 1;
            }
          }
        }
        for (std::size_t f = 0; f < num_feet; ++f) {
          trial.duty_factors.resize(num_feet, 0.0);
          trial.duty_factors[f] += touching[f];
          touching[f] = 0;
        }
      }
    }
    record();
  }
  mj_kinematics(m, data_);
  const mjtNum* end = data_->xpos + 3 * robot_.base_body();
  trial.fitness_m = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    trial.fitness_m += (end[i] - p0[i]) * c.forward_axis[i];
  }
  for (double& d : trial.duty_factors) {
    d /= static_cast<double>(num_steps);
  }
  trial.duty_factors.resize(num_feet, 0.0);
  trial.valid = true;
  return trial;
}

}  // namespace ite::sim::mujoco
