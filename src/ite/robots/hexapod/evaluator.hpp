#pragma once

#include <array>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/evaluator.hpp"
#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/model.hpp"
#include "ite/sim/physics.hpp"
#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"
#include "ite/sim/settle.hpp"

namespace ite::robots::hexapod {

/// How one trial is run and scored. Defaults = the 2015 map-creation simulator (ITE_SPEC.md,
/// "One evaluation" and "The 2015 simulator in detail").
struct EvalConfig {
  enum class Variant {
    kMapCreation,  ///< death rules on, half-gravity final settle (the paper's maps)
    kAdaptation,   ///< the 2015 adaptation simulator: a fall or collision scores 0 m
  };
  Variant variant{Variant::kMapCreation};
  double duration_s{5.0};
  double dt_s{0.015};
  /// contacts are sampled every this many steps (every 0.03 s); the first sample precedes any step
  int contact_sample_period_steps{2};
  double max_body_height_m{0.5};
  /// map creation: moving more than this during the final settle is death
  double max_settle_motion_m{0.2};
  sim::SettleConfig initial_settle{0.001, 1e-5, 100, 1000};
  sim::SettleConfig final_settle{0.015, 1e-4, 30, 1000};
  double final_settle_gravity_scale{0.5};
  /// adaptation: a distance with |d| above this is scored 0
  double max_abs_distance_m{10.0};
  /// fitness and duty factors are rounded to these steps (0 = no rounding)
  double fitness_rounding_m{0.01};
  double duty_rounding{0.01};
  /// false: after a death rule fires (or the adaptation variant's fall) the trial is simulated
  /// to its end anyway, for videos of what the robot does; the status and fitness are the same,
  /// the duty factors count the whole trial

  bool stop_at_death{true};

  /// @throws ite::ConfigError naming the field, value and expected range
  void validate() const;

  /// The same protocol with another physics step: contacts still sampled every 0.03 s, the
  /// final settle's step, per-step threshold and still-step count scaled so that it tests the
  /// same rest speed over the same time. For convergence studies (the 2015 step is 0.015 s).
  /// @throws ite::ConfigError if dt_s is not positive or 0.03 s is not a multiple of it
  [[nodiscard]] EvalConfig with_time_step(double new_dt_s) const;

  /// This protocol on another engine: unchanged for ODE. MuJoCo steps at least one physics step
  /// (5 ms) per `step()`, so its initial settle uses the control step, 0.015 s, with the same
  /// rest speed (1 cm/s) held for the same 0.1 s (docs/mujoco.md).
  [[nodiscard]] EvalConfig for_physics(sim::Physics physics) const;
};

/// Everything recorded during one trial, for descriptors beyond the duty factor. One sample per
/// control step (every dt_s), taken after the step. Filled only when requested.
struct Telemetry {
  std::vector<double> time_s;
  std::vector<Eigen::Vector3d> base_position_m;
  std::vector<Eigen::Quaterniond> base_orientation;
  std::vector<Eigen::Vector3d> base_linear_velocity_m_s;
  std::vector<Eigen::Vector3d> base_angular_velocity_rad_s;
  /// per sample, kNumJoints values (channel order; 0 for joints of missing legs). These are the
  /// angles the servos read before the step, i.e. ODE's motor angles from the step before: with
  /// X_k the state after step k, `joint_angle_rad[k]` describes X_{k-2}, `foot_contact[k]`
  /// X_{k-1} (contacts found by the collision pass before step k), and the body fields X_k.
  /// descriptor.cpp pairs them accordingly (tested).
  std::vector<std::array<double, kNumJoints>> joint_angle_rad;
  std::vector<std::array<double, kNumJoints>> joint_velocity_rad_s;
  std::vector<std::array<double, kNumJoints>> joint_torque_nm;
  /// per sample and leg: foot on the ground, and the ground reaction force on it (world frame)
  std::vector<std::array<bool, kNumLegs>> foot_contact;
  std::vector<std::array<Eigen::Vector3d, kNumLegs>> foot_force_n;
  /// every body's pose per sample (RobotModel::bodies order), when `record_body_poses` is set
  /// before the trial (for rendering)
  bool record_body_poses{false};
  std::vector<std::vector<Eigen::Vector3d>> body_position_m;
  std::vector<std::vector<Eigen::Quaterniond>> body_orientation;

  /// Empties the samples (keeps `record_body_poses`).
  void clear();
};

/// The outcome of one trial of the hexapod.
struct TrialResult {
  enum class Status {
    kAlive,    ///< scored
    kDied,     ///< a death rule fired (map creation): the candidate is discarded
    kInvalid,  ///< the simulation failed (ODE assertion, non-finite state)
  };
  Status status{Status::kInvalid};
  std::string reason;  ///< why it died or is invalid (adaptation: why it scored 0); else empty
  double fitness_m{0.0};  ///< forward displacement over the trial, rounded
  std::array<double, kNumLegs> duty_factors{};  ///< rounded
  std::array<int, kNumLegs> cell{};             ///< round(4 d) per leg
  double raw_displacement_m{0.0};               ///< unrounded Delta y
  int num_steps{0};                             ///< physics steps taken (trial + final settle)

  [[nodiscard]] bool alive() const { return status == Status::kAlive; }
};

using PlantFactory = sim::PlantFactory;

/// The ODE backend (the 2015 simulator).
[[nodiscard]] PlantFactory ode_plant_factory();

/// Evaluates controllers on one (possibly damaged) hexapod. Owns one plant: one per thread.
/// The robot is settled once on construction; every trial starts from that settled state.
class HexapodEvaluator final : public qd::Evaluator {
 public:
  /// @param model built by `build_model`; kept by reference, must outlive the evaluator
  /// @throws ite::ConfigError on invalid configs, ite::SimError if the robot cannot settle
  HexapodEvaluator(const sim::RobotModel& model, const sim::WorldConfig& world,
                   const EvalConfig& config, const PlantFactory& factory = ode_plant_factory());

  /// Runs one trial.
  /// @param params 36 controller parameters in [0, 1]
  /// @param telemetry if not null, filled with the trial's samples
  /// @throws std::invalid_argument if the parameters are invalid (before simulating)
  [[nodiscard]] TrialResult run(std::span<const double> params, Telemetry* telemetry = nullptr);

  /// qd::Evaluator: fitness = displacement, descriptor = duty factors, valid = alive.
  [[nodiscard]] qd::Evaluation evaluate(std::span<const double> genome) override;

  [[nodiscard]] int genome_dim() const override { return kNumParams; }

  [[nodiscard]] int descriptor_dim() const override { return kNumLegs; }

  /// Physics steps the initial settle took.
  [[nodiscard]] int num_settle_steps() const { return num_settle_steps_; }

  [[nodiscard]] const sim::Plant& plant() const { return *plant_; }

 private:
  const sim::RobotModel& model_;
  sim::WorldConfig world_;
  EvalConfig config_;
  std::unique_ptr<sim::Plant> plant_;
  int num_settle_steps_{0};
  std::array<int, kNumJoints> joint_of_channel_{};
};

/// Evaluates many controllers in parallel, one evaluator per thread; results are in input order
/// and do not depend on the number of threads.
/// @param num_threads 0 = all hardware threads
/// @param on_done called (from the calling thread's pool, serialised) after each trial with the
///        number finished so far; may be empty
[[nodiscard]] std::vector<TrialResult> evaluate_all(
    const sim::RobotModel& model, const sim::WorldConfig& world, const EvalConfig& config,
    const std::vector<std::array<double, kNumParams>>& params, int num_threads,
    const std::function<void(std::size_t)>& on_done = {},
    const PlantFactory& factory = ode_plant_factory());

}  // namespace ite::robots::hexapod
