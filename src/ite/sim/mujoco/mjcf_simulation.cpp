#include "ite/sim/mujoco/mjcf_simulation.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::sim::mujoco {

namespace {

mjtObj mj_type(MjcfObject type) {
  switch (type) {
    case MjcfObject::kBody:
      return mjOBJ_BODY;
    case MjcfObject::kGeom:
      return mjOBJ_GEOM;
    case MjcfObject::kActuator:
      return mjOBJ_ACTUATOR;
  }
  return mjOBJ_UNKNOWN;
}

int require_id(const mjModel* m, mjtObj type, const std::string& name, const char* what,
               const ModelEdits& e) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) {
    throw ConfigError(fmt::format("{}: unknown {} '{}' (not in {})", e.source, what, name,
                                  e.model_path.string()));
  }
  return id;
}

}  // namespace

int find_object(const CompiledModel& model, MjcfObject type, const std::string& name) {
  return mj_name2id(model.get(), mj_type(type), name.c_str());
}

std::optional<std::array<double, 2>> actuator_ctrl_range(const CompiledModel& model,
                                                        int actuator) {
  const mjModel* m = model.get();
  ITE_CHECK(actuator >= 0 && actuator < m->nu,
            fmt::format("actuator_ctrl_range: actuator {} of {}", actuator, m->nu));
  if (m->actuator_ctrllimited[actuator] == 0) {
    return std::nullopt;
  }
  return std::array<double, 2>{m->actuator_ctrlrange[2 * actuator],
                               m->actuator_ctrlrange[2 * actuator + 1]};
}

double timestep_s(const CompiledModel& model) { return model.get()->opt.timestep; }

int num_qpos(const CompiledModel& model) { return model.get()->nq; }

std::shared_ptr<const CompiledModel> edited_copy(const CompiledModel& original,
                                                 const ModelEdits& e) {
  mjModel* m = mj_copyModel(nullptr, original.get());
  if (m == nullptr) {
    throw SimError("MuJoCo could not copy the model of " + e.model_path.string());
  }
  std::vector<char> gone(static_cast<std::size_t>(m->nbody), 0);
  std::vector<int> unpowered;
  try {
    for (const std::string& name : e.missing_bodies) {
      const int id = require_id(m, mjOBJ_BODY, name, "body", e);
      if (id == 0 || m->body_parentid[id] == 0) {
        throw ConfigError(
            fmt::format("{}: missing body '{}' is the world or a root body", e.source, name));
      }
      gone[static_cast<std::size_t>(id)] = 1;
    }
    for (const std::string& name : e.unpowered_actuators) {
      unpowered.push_back(require_id(m, mjOBJ_ACTUATOR, name, "actuator", e));
    }
    if (e.slope_rad != 0.0) {
      const double g = std::sqrt(m->opt.gravity[0] * m->opt.gravity[0]
                                 + m->opt.gravity[1] * m->opt.gravity[1]
                                 + m->opt.gravity[2] * m->opt.gravity[2]);
      if (!(g > 0.0) || std::abs(m->opt.gravity[2] + g) > 1e-9 * g) {
        throw ConfigError(fmt::format(
            "{}: a slope needs the MJCF's gravity along -z (it is {} {} {})", e.source,
            m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]));
      }
      // uphill along f: in the slope's frame gravity pulls back along f by g sin(slope)
      const double fx = e.forward_axis[0];
      const double fy = e.forward_axis[1];
      const double fn = std::hypot(fx, fy);
      if (!(fn > 0.0)) {
        throw ConfigError(fmt::format(
            "{}: a slope needs a horizontal component in forward_axis", e.source));
      }
      m->opt.gravity[0] = -g * std::sin(e.slope_rad) * fx / fn;
      m->opt.gravity[1] = -g * std::sin(e.slope_rad) * fy / fn;
      m->opt.gravity[2] = -g * std::cos(e.slope_rad);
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

MjcfSimulation::MjcfSimulation(std::shared_ptr<const CompiledModel> model,
                               const std::string& what)
    : model_(std::move(model)) {
  ITE_CHECK(model_ != nullptr, "MjcfSimulation: null model");
  data_ = mj_makeData(model_->get());
  saved_ = mj_makeData(model_->get());
  if (data_ == nullptr || saved_ == nullptr) {
    mj_deleteData(data_);
    mj_deleteData(saved_);
    throw SimError("MuJoCo could not allocate its data for " + what);
  }
  reset();
}

MjcfSimulation::~MjcfSimulation() {
  mj_deleteData(data_);
  mj_deleteData(saved_);
}

void MjcfSimulation::reset() {
  const mjModel* m = model_->get();
  mj_resetData(m, data_);
  if (m->nkey > 0) {
    mj_resetDataKeyframe(m, data_, 0);
  }
}

void MjcfSimulation::set_control(int actuator, double value) { data_->ctrl[actuator] = value; }

bool MjcfSimulation::step(std::string& why) {
  const mjModel* m = model_->get();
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

void MjcfSimulation::set_time(double time_s) { data_->time = time_s; }

void MjcfSimulation::save() { mj_copyData(saved_, model_->get(), data_); }

void MjcfSimulation::restore() { mj_copyData(data_, model_->get(), saved_); }

std::array<double, 3> MjcfSimulation::body_position(int body) {
  mj_kinematics(model_->get(), data_);
  const mjtNum* p = data_->xpos + 3 * body;
  return {p[0], p[1], p[2]};
}

void MjcfSimulation::contacts_with(int geom, std::vector<int>& others) const {
  others.clear();
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& con = data_->contact[i];
    if (con.geom1 == geom) {
      others.push_back(con.geom2);
    } else if (con.geom2 == geom) {
      others.push_back(con.geom1);
    }
  }
}

std::span<const double> MjcfSimulation::qpos() const {
  return {data_->qpos, static_cast<std::size_t>(model_->get()->nq)};
}

}  // namespace ite::sim::mujoco
