#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ite::sim {

/// Servo model of a powered joint (Dynamixel MX-28, as in the 2015 simulator): a velocity
/// servo, omega = clip(gain * (target - angle), +-max_velocity), torque limited.
struct ServoConfig {
  double gain_per_s{16.0};
  double max_velocity_rad_s{6.28};
  double max_torque_nm{1.5};
  /// |omega| below this is written as 0
  double dead_band_rad_s{1e-5};
  /// ODE: also put the stops and the torque limit on the Euler motor's axes 1 and 2 at zero
  /// velocity, as the 2015 servo did. Those rows are redundant with the hinge (about 1e-8 m over
  /// a trial) and nearly double a step's cost; off by default (docs/calibration.md)
  bool all_euler_axes{false};

  /// The position loop of every backend's servo (ODE sets it as the motor's velocity, MuJoCo
  /// tracks it with a velocity loop): omega = clip(gain (target - angle), +-max velocity), and 0
  /// in the dead band or when the angle is NaN.
  /// @param target_rad the controller's target; @param angle_rad the servo's reading
  /// @returns omega in rad/s
  [[nodiscard]] double velocity_command(double target_rad, double angle_rad) const {
    const double omega =
        std::clamp(gain_per_s * (target_rad - angle_rad), -max_velocity_rad_s, max_velocity_rad_s);
    return std::isnan(omega) || std::abs(omega) < dead_band_rad_s ? 0.0 : omega;
  }
};

/// The world a robot lives in. Defaults are the 2015 simulator's (ITE_SPEC.md).
struct WorldConfig {
  double gravity_mps2{9.81};
  /// ground tilted about x; positive = uphill towards +y
  double slope_rad{0.0};
  double contact_slip{0.01};
  double contact_soft_erp{0.1};
  double contact_soft_cfm{0.001};
  int max_contacts_per_pair{10};
  /// collision space. The 2015 simulator used a hash space; for this robot a simple space finds
  /// the same pairs in the same order (byte-identical results on the calibration controllers)
  /// without the hash space's allocation in every collision pass (docs/hexapod.md)
  enum class Space { kSimple, kHash };
  Space space{Space::kSimple};
  double contact_max_correcting_velocity_m_s{100.0};
  ServoConfig servo;

  /// @throws ite::ConfigError naming the field, value and expected range
  void validate() const;

  /// ODE's soft contact is a spring and damper whose constants depend on the step:
  /// kp = ERP / (dt CFM), kd = (1 - ERP) / CFM. Returns this config with the contact ERP and CFM
  /// that give the same kp and kd at `to_dt_s` as this config has at `from_dt_s`.
  [[nodiscard]] WorldConfig with_contact_time_step(double from_dt_s, double to_dt_s) const;
};

/// Outcome of one physics step. A failed step leaves the plant unusable until `reset()`.
struct StepResult {
  bool ok{true};
  std::string error;  ///< the engine's own message, or what went non-finite
};

/// Flags and contacts collected during the last `step()` (cleared at the start of each step).
struct ContactFlags {
  bool base_touched_ground{false};
  bool limbs_collided{false};
};

/// What a plant's last `step()` found about contacts, as the ODE and MuJoCo plants keep it: the
/// flags, whether each limb's foot touched the ground and the force on each foot.
class ContactRecord {
 public:
  /// one slot per limb (at least one), all clear
  void resize(int num_limbs) {
    contact_.assign(static_cast<std::size_t>(std::max(num_limbs, 1)), 0);
    force_.assign(contact_.size(), Eigen::Vector3d::Zero());
    flags = {};
  }
  /// the start of a step: flags and foot contacts cleared (forces are cleared when collected)
  void start_step() {
    flags = {};
    std::fill(contact_.begin(), contact_.end(), 0);
  }
  void clear_forces() { std::fill(force_.begin(), force_.end(), Eigen::Vector3d::Zero()); }
  /// everything cleared (a reset)
  void clear() {
    start_step();
    clear_forces();
  }
  void set_contact(int limb_index) { contact_[static_cast<std::size_t>(limb_index)] = 1; }
  void add_force(int limb_index, const Eigen::Vector3d& f) {
    force_[static_cast<std::size_t>(limb_index)] += f;
  }
  /// @returns false for a limb index out of range
  [[nodiscard]] bool in_contact(int limb_index) const {
    return limb_index >= 0 && static_cast<std::size_t>(limb_index) < contact_.size()
           && contact_[static_cast<std::size_t>(limb_index)] != 0;
  }
  /// @returns zero for a limb index out of range
  [[nodiscard]] Eigen::Vector3d force(int limb_index) const {
    if (limb_index < 0 || static_cast<std::size_t>(limb_index) >= force_.size()) {
      return Eigen::Vector3d::Zero();
    }
    return force_[static_cast<std::size_t>(limb_index)];
  }

  ContactFlags flags;

 private:
  std::vector<char> contact_;
  std::vector<Eigen::Vector3d> force_;
};

/// The mutable simulation of one robot (the Data of the Model/Data split): one per thread.
/// The controller writes targets with `set_targets()` before each `step()`.
class Plant {
 public:
  Plant() = default;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;
  Plant(Plant&&) = delete;
  Plant& operator=(Plant&&) = delete;
  virtual ~Plant() = default;

  /// Makes the current state (the bodies' poses) the one `reset()` returns to.
  virtual void capture_initial_state() = 0;

  /// Returns to the captured initial state (or the construction pose): a fresh copy of the robot
  /// with fresh contact flags, also after a failed step. As in the 2015 clone, the copy starts at
  /// rest (the captured poses, zero velocities) and joint angles stay relative to the
  /// construction pose.
  virtual void reset() = 0;

  /// @param targets_rad one target angle per channel, relative to the construction pose
  virtual void set_targets(std::span<const double> targets_rad) = 0;

  /// Advances the simulation by dt_s seconds.
  [[nodiscard]] virtual StepResult step(double dt_s) = 0;

  /// Scales gravity (1 = the configured value).
  virtual void set_gravity_scale(double scale) = 0;

  [[nodiscard]] virtual Eigen::Vector3d base_position() const = 0;
  [[nodiscard]] virtual Eigen::Quaterniond base_orientation() const = 0;
  [[nodiscard]] virtual Eigen::Vector3d base_linear_velocity() const = 0;
  [[nodiscard]] virtual Eigen::Vector3d base_angular_velocity() const = 0;

  /// Position of a body's centre (RobotModel::bodies order), world frame, m.
  [[nodiscard]] virtual Eigen::Vector3d body_position(int body_index) const = 0;
  /// Orientation of a body (body frame -> world frame).
  [[nodiscard]] virtual Eigen::Quaterniond body_orientation(int body_index) const = 0;
  [[nodiscard]] virtual const ContactFlags& flags() const = 0;
  /// Whether the foot of a limb touched the ground during the last step.
  [[nodiscard]] virtual bool foot_in_contact(int limb_index) const = 0;

  /// Total ground reaction force on a limb's foot during the last step, world frame, in N.
  /// Zero unless `set_record_forces(true)`.
  [[nodiscard]] virtual Eigen::Vector3d foot_force(int limb_index) const = 0;
  /// Joint angle as the servo read it at the last step, rad (one per model joint).
  [[nodiscard]] virtual double joint_angle(int joint_index) const = 0;
  /// Relative angular velocity of a joint, rad/s.
  [[nodiscard]] virtual double joint_velocity(int joint_index) const = 0;
  /// Motor torque applied at a joint during the last step, N m. Zero unless recording forces.
  [[nodiscard]] virtual double joint_torque(int joint_index) const = 0;

  /// Enables force feedback (foot forces and joint torques); off by default, it costs time.
  virtual void set_record_forces(bool on) = 0;

  /// Number of engine warnings (non-fatal messages) since construction.
  [[nodiscard]] virtual int num_warnings() const = 0;
};

}  // namespace ite::sim
