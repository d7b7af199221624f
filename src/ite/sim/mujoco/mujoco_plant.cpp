#include "ite/sim/mujoco/mujoco_plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::sim::mujoco {

namespace {

/// MuJoCo's XML compiler keeps a process-wide "last model": compile one model at a time
std::mutex& compile_mutex() {
  static std::mutex m;
  return m;
}

const char* warning_name(int w) {
  switch (w) {
    case mjWARN_INERTIA:
      return "(near) singular inertia matrix";
    case mjWARN_CONTACTFULL:
      return "too many contacts";
    case mjWARN_CNSTRFULL:
      return "too many constraints";
    case mjWARN_VGEOMFULL:
      return "too many visual geoms";
    case mjWARN_BADQPOS:
      return "bad number in qpos";
    case mjWARN_BADQVEL:
      return "bad number in qvel";
    case mjWARN_BADQACC:
      return "bad number in qacc";
    case mjWARN_BADCTRL:
      return "bad number in ctrl";
    default:
      return "warning";
  }
}

bool bad(mjtNum x) {
  return !std::isfinite(x) || std::abs(x) > mjMAXVAL;
}

struct GeomInfo {
  int limb_index{-1};  // -1 base, >= 0 limb
  bool robot{false};
  bool is_foot{false};
};

class MujocoPlant final : public Plant {
 public:
  MujocoPlant(const RobotModel& model,
              const WorldConfig& world,
              const MujocoConfig& config,
              std::shared_ptr<const CompiledModel> compiled)
      : model_(model), world_(world), config_(config), compiled_(std::move(compiled)) {
    m_ = compiled_->get();
    ITE_CHECK(m_->nbody == static_cast<int>(model_.bodies.size()) + 1,
              "make_mujoco_plant: the compiled model has " + std::to_string(m_->nbody - 1)
                  + " bodies, the robot model " + std::to_string(model_.bodies.size()));
    d_ = mj_makeData(m_);
    initial_ = mj_makeData(m_);
    if (d_ == nullptr || initial_ == nullptr) {
      free_data();
      throw SimError("MuJoCo could not allocate its data for robot '" + model_.name + "'");
    }
    const auto nj = model_.joints.size();
    qpos_adr_.resize(nj);
    dof_adr_.resize(nj);
    actuator_.resize(nj, -1);
    for (std::size_t j = 0; j < nj; ++j) {
      const Joint& joint = model_.joints[j];
      const int id = mj_name2id(m_, mjOBJ_JOINT, joint.name.c_str());
      ITE_CHECK(id >= 0, "make_mujoco_plant: no joint '" + joint.name + "' in the MuJoCo model");
      qpos_adr_[j] = m_->jnt_qposadr[id];
      dof_adr_[j] = m_->jnt_dofadr[id];
      if (joint.powered) {
        actuator_[j] = mj_name2id(m_, mjOBJ_ACTUATOR, actuator_name(joint).c_str());
        ITE_CHECK(actuator_[j] >= 0, "make_mujoco_plant: no actuator '" + actuator_name(joint)
                                         + "' in the MuJoCo model");
      }
    }
    geoms_.resize(static_cast<std::size_t>(m_->ngeom));
    body_ids_.resize(model_.bodies.size());
    for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
      const Body& body = model_.bodies[b];
      body_ids_[b] = mj_name2id(m_, mjOBJ_BODY, body.name.c_str());
      const int g = mj_name2id(m_, mjOBJ_GEOM, geom_name(body).c_str());
      ITE_CHECK(body_ids_[b] >= 0 && g >= 0,
                "make_mujoco_plant: no body or geom for '" + body.name + "' in the MuJoCo model");
      geoms_[static_cast<std::size_t>(g)] = GeomInfo{body.limb_index, true, body.is_foot};
    }
    base_id_ = body_ids_[0];
    base_qpos_ = m_->jnt_qposadr[m_->body_jntadr[base_id_]];
    base_dof_ = m_->jnt_dofadr[m_->body_jntadr[base_id_]];
    ground_ = mj_name2id(m_, mjOBJ_GEOM, kGroundGeomName);
    ITE_CHECK(ground_ >= 0, "make_mujoco_plant: no ground geom in the MuJoCo model");
    targets_.assign(static_cast<std::size_t>(model_.num_channels), 0.0);
    angles_.assign(nj, 0.0);
    torques_.assign(nj, 0.0);
    applied_.assign(nj, 0.0);
    omega_.assign(nj, 0.0);
    pending_angles_.assign(nj, 0.0);
    record_.resize(model_.num_limbs);
    mj_resetData(m_, d_);
    mj_forward(m_, d_);
    mj_copyData(initial_, m_, d_);
  }

  ~MujocoPlant() override { free_data(); }

  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;
  MujocoPlant(MujocoPlant&&) = delete;
  MujocoPlant& operator=(MujocoPlant&&) = delete;

  void capture_initial_state() override {
    mj_copyData(initial_, m_, d_);
    // a fresh copy: no applied forces, no warnings carried over
    std::fill_n(initial_->xfrc_applied, 6 * m_->nbody, 0.0);
    std::fill_n(initial_->ctrl, m_->nu, 0.0);
    for (int w = 0; w < mjNWARNING; ++w) {
      initial_->warning[w] = mjWarningStat{};
    }
  }

  void reset() override {
    mj_copyData(d_, m_, initial_);
    broken_ = false;
    record_.clear();
    gravity_scale_ = 1.0;
    std::fill(targets_.begin(), targets_.end(), 0.0);
    std::fill(torques_.begin(), torques_.end(), 0.0);
    read_angles();
  }

  void set_targets(std::span<const double> targets_rad) override {
    const std::size_t n = std::min(targets_rad.size(), targets_.size());
    std::copy_n(targets_rad.begin(), n, targets_.begin());
  }

  StepResult step(double dt_s) override {
    if (broken_) {
      return {false, "the plant failed at an earlier step and needs reset()"};
    }
    record_.start_step();
    const long n = std::max(1L, std::lround(dt_s / m_->opt.timestep));
    update_servo_velocities();
    for (long s = 0; s < n; ++s) {
      if (!state_finite()) {
        return fail("the simulation became unstable (non-finite state)");
      }
      mj_step1(m_, d_);
      scan_contacts(s == 0);
      update_servo_torques();
      mj_step2(m_, d_);
      for (int w = 0; w < mjNWARNING; ++w) {
        if (d_->warning[w].number > 0) {
          ++num_warnings_;
          return fail(fmt::format("MuJoCo warning: {} (info {}) at t = {} s", warning_name(w),
                                  d_->warning[w].lastinfo, d_->time));
        }
      }
      collect_torques();
    }
    if (!state_finite()) {
      return fail("the simulation became unstable (non-finite state)");
    }
    if (record_forces_) {
      collect_forces();
    }
    return {};
  }

  void set_gravity_scale(double scale) override {
    // the shared model's gravity is read-only: the difference is an applied force on each body
    gravity_scale_ = scale;
    for (int b = 1; b < m_->nbody; ++b) {
      d_->xfrc_applied[6 * b + 2] = (1.0 - scale) * m_->body_mass[b] * world_.gravity_mps2;
    }
  }

  Eigen::Vector3d base_position() const override {
    const mjtNum* q = d_->qpos + base_qpos_;
    return {q[0], q[1], q[2]};
  }

  Eigen::Quaterniond base_orientation() const override {
    const mjtNum* q = d_->qpos + base_qpos_ + 3;
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }

  // the base from the state; the other bodies as MuJoCo's kinematics placed them in the last
  // step (one physics step, 5 ms, behind the state: fine for drawing)
  Eigen::Vector3d body_position(int body_index) const override {
    if (body_index == 0) {
      return base_position();
    }
    const mjtNum* p = d_->xpos + 3 * body_ids_.at(static_cast<std::size_t>(body_index));
    return {p[0], p[1], p[2]};
  }

  Eigen::Quaterniond body_orientation(int body_index) const override {
    if (body_index == 0) {
      return base_orientation();
    }
    const mjtNum* q = d_->xquat + 4 * body_ids_.at(static_cast<std::size_t>(body_index));
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  }

  Eigen::Vector3d base_linear_velocity() const override {
    const mjtNum* v = d_->qvel + base_dof_;
    return {v[0], v[1], v[2]};
  }

  Eigen::Vector3d base_angular_velocity() const override {
    // a free joint's angular velocity is in the body frame
    const mjtNum* v = d_->qvel + base_dof_ + 3;
    return base_orientation() * Eigen::Vector3d(v[0], v[1], v[2]);
  }

  const ContactFlags& flags() const override { return record_.flags; }

  bool foot_in_contact(int limb_index) const override { return record_.in_contact(limb_index); }

  Eigen::Vector3d foot_force(int limb_index) const override { return record_.force(limb_index); }

  double joint_angle(int joint_index) const override {
    return angles_.at(static_cast<std::size_t>(joint_index));
  }

  double joint_velocity(int joint_index) const override {
    return d_->qvel[dof_adr_.at(static_cast<std::size_t>(joint_index))];
  }

  double joint_torque(int joint_index) const override {
    return torques_.at(static_cast<std::size_t>(joint_index));
  }

  void set_record_forces(bool on) override { record_forces_ = on; }

  int num_warnings() const override { return num_warnings_; }

 private:
  void read_angles() {
    for (std::size_t j = 0; j < qpos_adr_.size(); ++j) {
      angles_[j] = d_->qpos[qpos_adr_[j]];
      pending_angles_[j] = angles_[j];
    }
  }

  StepResult fail(std::string why) {
    broken_ = true;
    return {false, std::move(why)};
  }

  bool state_finite() const {
    for (int i = 0; i < m_->nq; ++i) {
      if (bad(d_->qpos[i])) {
        return false;
      }
    }
    for (int i = 0; i < m_->nv; ++i) {
      if (bad(d_->qvel[i])) {
        return false;
      }
    }
    return true;
  }

  /// contacts found by mj_step1's collision pass (the state before this MuJoCo step)
  void scan_contacts(bool mark_feet) {
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& con = d_->contact[c];
      if (con.exclude != 0) {
        continue;
      }
      const GeomInfo& g1 = geoms_[static_cast<std::size_t>(con.geom1)];
      const GeomInfo& g2 = geoms_[static_cast<std::size_t>(con.geom2)];
      if (g1.robot && g2.robot) {
        if (g1.limb_index >= 0 && g2.limb_index >= 0 && g1.limb_index != g2.limb_index) {
          record_.flags.limbs_collided = true;
        }
        continue;
      }
      const GeomInfo& robot = g1.robot ? g1 : g2;
      if (!robot.robot || (con.geom1 != ground_ && con.geom2 != ground_)) {
        continue;
      }
      if (robot.limb_index < 0) {
        record_.flags.base_touched_ground = true;
      } else if (robot.is_foot && mark_feet) {
        record_.set_contact(robot.limb_index);
      }
    }
  }

  /// The position loop runs once per `step()` on the angle read at the start of the previous
  /// step, as the 2015 simulator's servo read ODE's angle from the previous step:
  /// omega = clip(gain (target - angle), +-max velocity) (`ServoConfig::velocity_command`, the
  /// ODE plant's law), held over the MuJoCo steps.
  void update_servo_velocities() {
    const ServoConfig& servo = world_.servo;
    for (std::size_t j = 0; j < qpos_adr_.size(); ++j) {
      angles_[j] = pending_angles_[j];
      pending_angles_[j] = d_->qpos[qpos_adr_[j]];
      if (actuator_[j] < 0) {
        continue;
      }
      const Joint& joint = model_.joints[j];
      omega_[j] =
          servo.velocity_command(targets_[static_cast<std::size_t>(joint.channel)], angles_[j]);
    }
  }

  /// The velocity loop, every MuJoCo step: tau = clip(kv (omega - v), +-limit). The joint's
  /// damping kv is integrated implicitly by MuJoCo (-kv v_next). Unsaturated, the motor adds
  /// kv omega: tau = kv (omega - v_next). Saturated, it adds the limit plus the damping the
  /// step is predicted to apply (v_next ~ v + dt limit / M_jj), so that tau ~ the limit.
  void update_servo_torques() {
    const ServoConfig& servo = world_.servo;
    const double kv = config_.servo_kv_nm_s;
    const double h = m_->opt.timestep;
    for (std::size_t j = 0; j < qpos_adr_.size(); ++j) {
      if (actuator_[j] < 0) {
        continue;
      }
      const int dof = dof_adr_[j];
      const double v = d_->qvel[dof];
      const double tau = kv * (omega_[j] - v);
      if (std::abs(tau) <= servo.max_torque_nm) {
        applied_[j] = kv * omega_[j];
      } else {
        const double limit = std::copysign(servo.max_torque_nm, tau);
        applied_[j] = limit + kv * (v + h * limit / d_->qM[m_->dof_Madr[dof]]);
      }
      d_->ctrl[actuator_[j]] = applied_[j];
    }
  }

  void collect_torques() {
    const double kv = config_.servo_kv_nm_s;
    for (std::size_t j = 0; j < qpos_adr_.size(); ++j) {
      torques_[j] = actuator_[j] < 0 ? 0.0 : applied_[j] - kv * d_->qvel[dof_adr_[j]];
    }
  }

  void collect_forces() {
    record_.clear_forces();
    for (int c = 0; c < d_->ncon; ++c) {
      const mjContact& con = d_->contact[c];
      if (con.exclude != 0 || (con.geom1 != ground_ && con.geom2 != ground_)) {
        continue;
      }
      const int other = con.geom1 == ground_ ? con.geom2 : con.geom1;
      const GeomInfo& g = geoms_[static_cast<std::size_t>(other)];
      if (!g.robot || !g.is_foot) {
        continue;
      }
      std::array<mjtNum, 6> f{};
      mj_contactForce(m_, d_, c, f.data());
      // contact frame rows: normal (from geom1 to geom2), two tangents; the force acts on geom2
      Eigen::Vector3d world = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        world += f[static_cast<std::size_t>(k)]
                 * Eigen::Vector3d(con.frame[3 * k], con.frame[3 * k + 1], con.frame[3 * k + 2]);
      }
      record_.add_force(g.limb_index, (other == con.geom2) ? world : -world);
    }
  }

  void free_data() {
    if (d_ != nullptr) {
      mj_deleteData(d_);
      d_ = nullptr;
    }
    if (initial_ != nullptr) {
      mj_deleteData(initial_);
      initial_ = nullptr;
    }
  }

  const RobotModel& model_;
  WorldConfig world_;
  MujocoConfig config_;
  std::shared_ptr<const CompiledModel> compiled_;
  const mjModel* m_{nullptr};
  mjData* d_{nullptr};
  mjData* initial_{nullptr};
  std::vector<int> qpos_adr_;
  std::vector<int> dof_adr_;
  std::vector<int> actuator_;
  std::vector<int> body_ids_;
  std::vector<GeomInfo> geoms_;
  int base_id_{0};
  int base_qpos_{0};
  int base_dof_{0};
  int ground_{-1};
  std::vector<double> targets_;
  std::vector<double> angles_;
  std::vector<double> torques_;
  std::vector<double> applied_;
  std::vector<double> omega_;           // the position loop's velocity, per joint
  std::vector<double> pending_angles_;  // read at this step's start, used at the next
  ContactRecord record_;
  double gravity_scale_{1.0};
  bool record_forces_{false};
  bool broken_{false};
  int num_warnings_{0};
};

}  // namespace

CompiledModel::~CompiledModel() {
  if (model_ != nullptr) {
    mj_deleteModel(model_);
  }
}

std::shared_ptr<const CompiledModel> CompiledModel::from_xml(const std::string& xml) {
  constexpr const char* kName = "ite_model.xml";
  auto vfs = std::make_unique<mjVFS>();
  std::array<char, 1024> error{};
  mjModel* model = nullptr;
  {
    const std::lock_guard<std::mutex> lock(compile_mutex());
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0) {
      throw SimError("MuJoCo: could not make a virtual file for the model");
    }
    const int index = mj_findFileVFS(vfs.get(), kName);
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    model = mj_loadXML(kName, vfs.get(), error.data(), static_cast<int>(error.size()));
    mj_deleteVFS(vfs.get());
  }
  if (model == nullptr) {
    throw SimError(std::string("MuJoCo could not compile the model: ") + error.data());
  }
  return std::shared_ptr<const CompiledModel>(new CompiledModel(model, xml));
}

std::shared_ptr<const CompiledModel> CompiledModel::adopt(mjModel* model, std::string xml) {
  ITE_CHECK(model != nullptr, "CompiledModel::adopt: null model");
  return std::shared_ptr<const CompiledModel>(new CompiledModel(model, std::move(xml)));
}

std::shared_ptr<const CompiledModel> CompiledModel::from_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw IoError("cannot read MJCF file " + path.string());
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return from_xml(text.str());
  } catch (const SimError& e) {
    throw SimError(path.string() + ": " + e.what());
  }
}

std::unique_ptr<Plant> make_mujoco_plant(const RobotModel& model,
                                         const WorldConfig& world,
                                         const MujocoConfig& config,
                                         std::shared_ptr<const CompiledModel> compiled) {
  world.validate();
  config.validate();
  model.validate();
  if (!compiled) {
    compiled = CompiledModel::from_xml(to_mjcf(model, world, config));
  }
  return std::make_unique<MujocoPlant>(model, world, config, std::move(compiled));
}

std::string engine_version() {
  return std::string("MuJoCo ") + mj_versionString();
}

}  // namespace ite::sim::mujoco
