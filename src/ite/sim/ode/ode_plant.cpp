#include "ite/sim/ode/ode_plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <ode/ode.h>

#include "ite/core/error.hpp"
#include "ite/sim/ode/engine_guard.hpp"

namespace ite::sim::ode {

namespace {

struct GeomInfo {
  int body_index{0};
  int limb_index{-1};
  bool is_foot{false};
  double friction{0.8};
};

/// What the 2015 clone copied of each body: position and orientation (velocities start at zero)
struct BodyState {
  std::array<dReal, 3> position{};
  std::array<dReal, 4> quaternion{};
};

Eigen::Vector3d to_eigen(const dReal* v) { return {v[0], v[1], v[2]}; }

/// a unit vector perpendicular to `axis`, for the Euler motor's third axis
Eigen::Vector3d perpendicular(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d helper =
      (std::abs(axis.z()) < 0.9) ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  return axis.cross(helper).normalized();
}

class OdePlant final : public Plant {
 public:
  OdePlant(const RobotModel& model, const WorldConfig& config) : model_(model), config_(config) {
    config_.validate();
    model_.validate();
    init_engine();
    const auto nb = model_.bodies.size();
    const auto nj = model_.joints.size();
    bodies_.resize(nb, nullptr);
    geoms_.resize(nb, nullptr);
    geom_info_.resize(nb);
    hinges_.resize(nj, nullptr);
    motors_.resize(nj, nullptr);
    offsets_.resize(nj, 0.0);
    angles_.resize(nj, 0.0);
    torques_.resize(nj, 0.0);
    motor_feedback_.resize(nj);
    targets_.assign(static_cast<std::size_t>(model_.num_channels), 0.0);
    record_.resize(model_.num_limbs);
    contacts_.resize(static_cast<std::size_t>(config_.max_contacts_per_pair));
    contact_feedback_.resize(nb * contacts_.size());
    feedback_body_.resize(contact_feedback_.size(), 0);
    feedback_is_first_.resize(contact_feedback_.size(), 0);
    try {
      build_world();
    } catch (...) {
      destroy_world();
      throw;
    }
  }

  ~OdePlant() override { destroy_world(); }

  OdePlant(const OdePlant&) = delete;
  OdePlant& operator=(const OdePlant&) = delete;
  OdePlant(OdePlant&&) = delete;
  OdePlant& operator=(OdePlant&&) = delete;

  void capture_initial_state() override {
    initial_.resize(bodies_.size());
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      BodyState& s = initial_[i];
      const dReal* p = dBodyGetPosition(bodies_[i]);
      const dReal* q = dBodyGetQuaternion(bodies_[i]);
      std::copy(p, p + 3, s.position.begin());
      std::copy(q, q + 4, s.quaternion.begin());
    }
    // the 2015 clone keeps each servo's zero at the construction pose: its offset is what the
    // servo reads now (the motor angle ODE computed in the last step, plus the current offset),
    // so that the copy, whose motors ODE measures from the captured pose, reads the same angles
    initial_offsets_.resize(motors_.size());
    for (std::size_t j = 0; j < motors_.size(); ++j) {
      initial_offsets_[j] = read_angle(j);
    }
  }

  void reset() override {
    // a fresh copy of the robot, as the 2015 code cloned it for every evaluation: new bodies,
    // geoms and joints in the captured state, so that nothing (geom order in the hash space,
    // stale motor angles, contact joints) carries over from the previous evaluation
    if (broken_) {
      destroy_world();
      build_world();
    } else {
      destroy_robot();
      build_robot();
    }
    set_gravity_scale(1.0);
    record_.clear();
    std::fill(targets_.begin(), targets_.end(), 0.0);
    std::fill(angles_.begin(), angles_.end(), 0.0);
    std::fill(torques_.begin(), torques_.end(), 0.0);
  }

  void set_targets(std::span<const double> targets_rad) override {
    const std::size_t n = std::min(targets_rad.size(), targets_.size());
    std::copy_n(targets_rad.begin(), n, targets_.begin());
  }

  StepResult step(double dt_s) override {
    if (broken_) {
      return {false, "the plant failed at an earlier step and needs reset()"};
    }
    // flags are cleared at the start of every robot step, then the servos read the angle ODE
    // computed at the previous step (single precision, as in the 2015 code)
    record_.start_step();
    update_servos();
    num_feedback_used_ = 0;

    step_dt_ = dt_s;
    const GuardResult guarded = run_guarded(
        [](void* self) {
          auto* p = static_cast<OdePlant*>(self);
          dSpaceCollide(p->space_, p, &OdePlant::near_callback);
          dWorldStep(p->world_, p->step_dt_);
        },
        this, &step_memory_);
    num_warnings_ += guarded.num_warnings;
    if (!guarded.ok) {
      broken_ = true;
      return {false, guarded.error};
    }
    if (record_forces_) {
      collect_forces();
    }
    dJointGroupEmpty(contact_group_);
    if (!to_eigen(dBodyGetPosition(bodies_[0])).allFinite()
        || !to_eigen(dBodyGetLinearVel(bodies_[0])).allFinite()) {
      broken_ = true;
      return {false, "the simulation became unstable (non-finite base state)"};
    }
    return {};
  }

  void set_gravity_scale(double scale) override {
    // the 2015 code passes gravity through a float: -9.81000042, -4.90500021 at half gravity
    const auto g = static_cast<float>(-config_.gravity_mps2 * scale);
    dWorldSetGravity(world_, 0.0, 0.0, static_cast<dReal>(g));
  }

  Eigen::Vector3d base_position() const override { return to_eigen(dBodyGetPosition(bodies_[0])); }

  Eigen::Quaterniond base_orientation() const override {
    const dReal* q = dBodyGetQuaternion(bodies_[0]);
    return {q[0], q[1], q[2], q[3]};
  }

  Eigen::Vector3d base_linear_velocity() const override {
    return to_eigen(dBodyGetLinearVel(bodies_[0]));
  }

  Eigen::Vector3d base_angular_velocity() const override {
    return to_eigen(dBodyGetAngularVel(bodies_[0]));
  }

  Eigen::Vector3d body_position(int body_index) const override {
    return to_eigen(dBodyGetPosition(bodies_.at(static_cast<std::size_t>(body_index))));
  }

  Eigen::Quaterniond body_orientation(int body_index) const override {
    const dReal* q = dBodyGetQuaternion(bodies_.at(static_cast<std::size_t>(body_index)));
    return {q[0], q[1], q[2], q[3]};
  }

  const ContactFlags& flags() const override { return record_.flags; }

  bool foot_in_contact(int limb_index) const override { return record_.in_contact(limb_index); }

  Eigen::Vector3d foot_force(int limb_index) const override { return record_.force(limb_index); }

  double joint_angle(int joint_index) const override {
    return angles_.at(static_cast<std::size_t>(joint_index));
  }

  double joint_velocity(int joint_index) const override {
    return dJointGetHingeAngleRate(hinges_.at(static_cast<std::size_t>(joint_index)));
  }

  double joint_torque(int joint_index) const override {
    return torques_.at(static_cast<std::size_t>(joint_index));
  }

  void set_record_forces(bool on) override {
    record_forces_ = on;
    for (std::size_t j = 0; j < motors_.size(); ++j) {
      dJointSetFeedback(motors_[j], on ? &motor_feedback_[j] : nullptr);
    }
  }

  int num_warnings() const override { return num_warnings_; }

 private:
  static void near_callback(void* data, dGeomID o1, dGeomID o2) {
    static_cast<OdePlant*>(data)->collide(o1, o2);
  }

  void collide(dGeomID o1, dGeomID o2) {
    const auto* i1 = static_cast<const GeomInfo*>(dGeomGetData(o1));
    const auto* i2 = static_cast<const GeomInfo*>(dGeomGetData(o2));
    if (i1 != nullptr && i2 != nullptr) {
      // robot against robot: nothing within a limb or between the base and a limb; limb
      // against limb creates no contact joint but raises the collision flag
      if (i1->limb_index < 0 || i2->limb_index < 0 || i1->limb_index == i2->limb_index
          || record_.flags.limbs_collided) {
        return;
      }
      if (dCollide(o1, o2, 1, &contacts_[0].geom, sizeof(dContact)) > 0) {
        record_.flags.limbs_collided = true;
      }
      return;
    }
    const GeomInfo* robot = (i1 != nullptr) ? i1 : i2;
    if (robot == nullptr) {
      return;
    }
    const int n = dCollide(o1, o2, static_cast<int>(contacts_.size()), &contacts_[0].geom,
                           sizeof(dContact));
    if (n <= 0) {
      return;
    }
    if (robot->limb_index < 0) {
      record_.flags.base_touched_ground = true;
    }
    if (robot->is_foot) {
      record_.set_contact(robot->limb_index);
    }
    const dBodyID b1 = dGeomGetBody(o1);
    const dBodyID b2 = dGeomGetBody(o2);
    for (int k = 0; k < n; ++k) {
      dContact& c = contacts_[static_cast<std::size_t>(k)];
      c.surface.mode =
          dContactSlip1 | dContactSlip2 | dContactSoftERP | dContactSoftCFM | dContactApprox1;
      c.surface.mu = robot->friction;
      c.surface.slip1 = config_.contact_slip;
      c.surface.slip2 = config_.contact_slip;
      c.surface.soft_erp = config_.contact_soft_erp;
      c.surface.soft_cfm = config_.contact_soft_cfm;
      const dJointID joint = dJointCreateContact(world_, contact_group_, &c);
      dJointAttach(joint, b1, b2);
      if (record_forces_ && robot->is_foot
          && num_feedback_used_ < static_cast<int>(contact_feedback_.size())) {
        const auto slot = static_cast<std::size_t>(num_feedback_used_++);
        feedback_body_[slot] = robot->limb_index;
        feedback_is_first_[slot] = (robot == i1) ? 1 : 0;
        dJointSetFeedback(joint, &contact_feedback_[slot]);
      }
    }
  }

  /// The servo's reading, as the 2015 code's `Servo::get_angle(0)`: the motor angle ODE computed at
  /// the last step plus the offset of the construction pose, in single precision.
  double read_angle(std::size_t j) const {
    return static_cast<double>(static_cast<float>(dJointGetAMotorAngle(motors_[j], 0) + offsets_[j]));
  }

  void update_servos() {
    const ServoConfig& servo = config_.servo;
    for (std::size_t j = 0; j < motors_.size(); ++j) {
      const Joint& joint = model_.joints[j];
      const double angle = read_angle(j);
      angles_[j] = angle;
      if (!joint.powered) {
        continue;
      }
      const double omega =
          servo.velocity_command(targets_[static_cast<std::size_t>(joint.channel)], angle);
      dJointSetAMotorParam(motors_[j], dParamVel, omega);
    }
  }

  void collect_forces() {
    record_.clear_forces();
    for (int k = 0; k < num_feedback_used_; ++k) {
      const auto slot = static_cast<std::size_t>(k);
      const dJointFeedback& fb = contact_feedback_[slot];
      const Eigen::Vector3d f = feedback_is_first_[slot] != 0 ? to_eigen(fb.f1) : to_eigen(fb.f2);
      record_.add_force(feedback_body_[slot], f);
    }
    for (std::size_t j = 0; j < motors_.size(); ++j) {
      dVector3 axis;
      dJointGetHingeAxis(hinges_[j], axis);
      // torque the motor applied to the child body about the joint axis
      torques_[j] = -(motor_feedback_[j].t1[0] * axis[0] + motor_feedback_[j].t1[1] * axis[1]
                      + motor_feedback_[j].t1[2] * axis[2]);
    }
  }

  void build_world() {
    world_ = dWorldCreate();
    step_memory_.attach(world_);
    // ODE's default threading implementation is shared by all worlds: give each its own
    threading_ = dThreadingAllocateSelfThreadedImplementation();
    dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                         threading_);
    dWorldSetContactMaxCorrectingVel(world_, config_.contact_max_correcting_velocity_m_s);
    contact_group_ = dJointGroupCreate(0);
    set_gravity_scale(1.0);
    build_robot();
    broken_ = false;
  }

  /// Creates the space, ground, bodies, geoms and joints, in the captured state if there is one.
  void build_robot() {
    const GuardResult guarded =
        run_guarded([](void* self) { static_cast<OdePlant*>(self)->create_robot(); }, this);
    num_warnings_ += guarded.num_warnings;
    if (!guarded.ok) {
      broken_ = true;
      throw SimError("ODE failed while building robot '" + model_.name + "': " + guarded.error);
    }
  }

  void create_robot() {
    space_ = (config_.space == WorldConfig::Space::kHash) ? dHashSpaceCreate(nullptr)
                                                          : dSimpleSpaceCreate(nullptr);
    joint_group_ = dJointGroupCreate(0);
    const double s = config_.slope_rad;
    ground_ = dCreatePlane(space_, 0.0, std::sin(-s), std::cos(-s), 0.0);
    for (std::size_t i = 0; i < model_.bodies.size(); ++i) {
      const Body& b = model_.bodies[i];
      const dBodyID body = dBodyCreate(world_);
      dMass mass;
      dGeomID geom = nullptr;
      if (b.shape.kind == Shape::Kind::kBox) {
        const Eigen::Vector3d& e = b.shape.box_size_m;
        dMassSetBoxTotal(&mass, b.mass_kg, e.x(), e.y(), e.z());
        geom = dCreateBox(space_, e.x(), e.y(), e.z());
      } else {
        // ODE's capsule length is the cylinder part: total length minus both caps
        const double cylinder = b.shape.total_length_m - 2.0 * b.shape.radius_m;
        dMassSetCapsuleTotal(&mass, b.mass_kg, 3, b.shape.radius_m, cylinder);
        geom = dCreateCapsule(space_, b.shape.radius_m, cylinder);
      }
      dBodySetMass(body, &mass);
      dBodySetPosition(body, b.position_m.x(), b.position_m.y(), b.position_m.z());
      const dQuaternion q = {b.orientation.w(), b.orientation.x(), b.orientation.y(),
                             b.orientation.z()};
      dBodySetQuaternion(body, q);
      dGeomSetBody(geom, body);
      geom_info_[i] = GeomInfo{static_cast<int>(i), b.limb_index, b.is_foot, b.friction};
      dGeomSetData(geom, &geom_info_[i]);
      bodies_[i] = body;
      geoms_[i] = geom;
    }
    if (!initial_.empty()) {
      restore_bodies();
      offsets_ = initial_offsets_;
    } else {
      std::fill(offsets_.begin(), offsets_.end(), 0.0);
    }
    build_joints();
  }

  void destroy_robot() {
    dJointGroupEmpty(contact_group_);
    dJointGroupDestroy(joint_group_);
    dSpaceDestroy(space_);  // destroys the geoms in it
    for (dBodyID& b : bodies_) {
      dBodyDestroy(b);
      b = nullptr;
    }
    joint_group_ = nullptr;
    space_ = nullptr;
  }

  /// Puts the fresh bodies in the captured pose, at rest (the 2015 clone copied positions,
  /// orientations and masses only).
  void restore_bodies() {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const BodyState& s = initial_[i];
      dBodySetPosition(bodies_[i], s.position[0], s.position[1], s.position[2]);
      dBodySetQuaternion(bodies_[i], s.quaternion.data());
      dBodySetLinearVel(bodies_[i], 0.0, 0.0, 0.0);
      dBodySetAngularVel(bodies_[i], 0.0, 0.0, 0.0);
      dBodySetForce(bodies_[i], 0.0, 0.0, 0.0);
      dBodySetTorque(bodies_[i], 0.0, 0.0, 0.0);
    }
  }

  /// Creates the hinges and servos in the bodies' current pose (a fresh copy of the robot).
  void build_joints() {
    for (std::size_t j = 0; j < model_.joints.size(); ++j) {
      const Joint& joint = model_.joints[j];
      const Body& parent = model_.bodies[static_cast<std::size_t>(joint.parent_index)];
      const dBodyID bp = bodies_[static_cast<std::size_t>(joint.parent_index)];
      const dBodyID bc = bodies_[static_cast<std::size_t>(joint.child_index)];
      // the joint frame moves with the parent body from its construction pose
      const dReal* q = dBodyGetQuaternion(bp);
      const Eigen::Quaterniond now(q[0], q[1], q[2], q[3]);
      const Eigen::Matrix3d rel = (now * parent.orientation.conjugate()).toRotationMatrix();
      const Eigen::Vector3d anchor =
          rel * (joint.anchor_m - parent.position_m) + to_eigen(dBodyGetPosition(bp));
      const Eigen::Vector3d axis = (rel * joint.axis).normalized();
      const Eigen::Vector3d third = perpendicular(axis);

      const dJointID hinge = dJointCreateHinge(world_, joint_group_);
      dJointAttach(hinge, bp, bc);
      dJointSetHingeAnchor(hinge, anchor.x(), anchor.y(), anchor.z());
      dJointSetHingeAxis(hinge, axis.x(), axis.y(), axis.z());

      // ODE 0.16: the mode must be set before the axes; axis 2 is relative to the second body
      const dJointID motor = dJointCreateAMotor(world_, joint_group_);
      dJointAttach(motor, bp, bc);
      dJointSetAMotorMode(motor, dAMotorEuler);
      dJointSetAMotorAxis(motor, 0, 1, axis.x(), axis.y(), axis.z());
      dJointSetAMotorAxis(motor, 2, 2, third.x(), third.y(), third.z());
      const double fmax = joint.powered ? config_.servo.max_torque_nm : 0.0;
      dJointSetAMotorParam(motor, dParamLoStop, joint.lower_rad);
      dJointSetAMotorParam(motor, dParamHiStop, joint.upper_rad);
      dJointSetAMotorParam(motor, dParamFMax, fmax);
      dJointSetAMotorParam(motor, dParamVel, 0.0);
      if (config_.servo.all_euler_axes) {
        // the 2015 servo: stops and the torque limit on axes 1 and 2 too, held at zero velocity
        // (rows the hinge already enforces; they change trajectories by ~1e-8 m and cost time)
        dJointSetAMotorParam(motor, dParamLoStop2, joint.lower_rad);
        dJointSetAMotorParam(motor, dParamHiStop2, joint.upper_rad);
        dJointSetAMotorParam(motor, dParamFMax2, fmax);
        dJointSetAMotorParam(motor, dParamVel2, 0.0);
        dJointSetAMotorParam(motor, dParamLoStop3, joint.lower_rad);
        dJointSetAMotorParam(motor, dParamHiStop3, joint.upper_rad);
        dJointSetAMotorParam(motor, dParamFMax3, fmax);
        dJointSetAMotorParam(motor, dParamVel3, 0.0);
      }
      hinges_[j] = hinge;
      motors_[j] = motor;
      if (record_forces_) {
        dJointSetFeedback(motor, &motor_feedback_[j]);
      }
    }
  }

  void destroy_world() {
    if (world_ == nullptr) {
      return;
    }
    // after a failed step ODE's internals may be mid-operation: the step arena the step held is
    // never returned to the world (StepMemory frees it below) and the threading
    // implementation's job list is stale, so freeing it asserts: it is leaked (about 600 bytes
    // per failed step, tests/lsan.supp). Everything is destroyed under the guard.
    const GuardResult guarded = run_guarded(
        [](void* self) {
          auto* p = static_cast<OdePlant*>(self);
          if (p->space_ != nullptr) {
            dSpaceDestroy(p->space_);
            p->space_ = nullptr;
          }
          dJointGroupDestroy(p->contact_group_);
          if (p->joint_group_ != nullptr) {
            dJointGroupDestroy(p->joint_group_);
            p->joint_group_ = nullptr;
          }
          dWorldSetStepThreadingImplementation(p->world_, nullptr, nullptr);
          dWorldDestroy(p->world_);  // destroys the bodies and the remaining joints
          p->world_ = nullptr;
          if (!p->broken_) {
            dThreadingFreeImplementation(p->threading_);
          }
          p->threading_ = nullptr;
        },
        this, &step_memory_);
    num_warnings_ += guarded.num_warnings;
    // what the world could not free: the step arenas a failed step never returned
    step_memory_.free_all();
    world_ = nullptr;
    space_ = nullptr;
    joint_group_ = nullptr;
    threading_ = nullptr;
    std::fill(bodies_.begin(), bodies_.end(), nullptr);
  }

  const RobotModel& model_;
  WorldConfig config_;
  StepMemory step_memory_;  // declared before the world: outlives it
  dWorldID world_{nullptr};
  dThreadingImplementationID threading_{nullptr};
  dSpaceID space_{nullptr};
  dJointGroupID contact_group_{nullptr};
  dJointGroupID joint_group_{nullptr};
  dGeomID ground_{nullptr};
  std::vector<dBodyID> bodies_;
  std::vector<dGeomID> geoms_;
  std::vector<GeomInfo> geom_info_;
  std::vector<dJointID> hinges_;
  std::vector<dJointID> motors_;
  std::vector<double> offsets_;  ///< per servo: its reading when ODE's motor angle is 0
  std::vector<double> initial_offsets_;  ///< the readings at `capture_initial_state()`
  std::vector<double> angles_;
  std::vector<double> torques_;
  std::vector<dJointFeedback> motor_feedback_;
  std::vector<double> targets_;
  std::vector<dContact> contacts_;
  std::vector<dJointFeedback> contact_feedback_;
  std::vector<int> feedback_body_;
  std::vector<char> feedback_is_first_;
  int num_feedback_used_{0};
  std::vector<BodyState> initial_;
  ContactRecord record_;
  bool record_forces_{false};
  bool broken_{false};
  int num_warnings_{0};
  double step_dt_{0.0};
};

}  // namespace

std::unique_ptr<Plant> make_ode_plant(const RobotModel& model, const WorldConfig& config) {
  return std::make_unique<OdePlant>(model, config);
}

std::string engine_version() {
  init_engine();
  return std::string("ODE ") + dODE_VERSION + " (" + dGetConfiguration() + ")";
}

}  // namespace ite::sim::ode
