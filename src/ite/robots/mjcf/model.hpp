#pragma once

// A user's MJCF robot as a trial sees it: the compiled model with its names resolved (which
// actuators the periodic controller drives and how, which geoms are feet), and the trial
// itself: the fitness (the base's displacement along the forward axis) and the duty factors.
// MuJoCo is reached through sim/mujoco/mjcf_simulation.hpp.
#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/evaluator.hpp"
#include "ite/robots/mjcf/robot_config.hpp"
#include "ite/sim/mujoco/mjcf_simulation.hpp"

namespace ite::robots::mjcf {

/// A user's robot compiled once (shared read-only by the threads' runners), damaged and on its
/// slope as its config says, with its names resolved.
class MjcfModel {
 public:
  /// @throws ite::ConfigError naming the unknown body, actuator or geom (and the config source),
  ///         a wrong count of signs, or a control range that is not set; ite::IoError /
  ///         ite::SimError if the MJCF cannot be read or compiled
  explicit MjcfModel(MjcfRobotConfig config);

  /// the config, its forward axis normalised
  [[nodiscard]] const MjcfRobotConfig& config() const { return config_; }

  [[nodiscard]] const sim::mujoco::CompiledModel& model() const { return *model_; }
  [[nodiscard]] const std::shared_ptr<const sim::mujoco::CompiledModel>& shared_model() const {
    return model_;
  }

  /// how one actuator follows its signal group: ctrl = mid + sign * half_range * s(t)
  struct Drive {
    int actuator{0};
    int group{0};
    double mid{0.0};
    double half_range{0.0};
    double sign{1.0};
  };

  [[nodiscard]] const std::vector<Drive>& drives() const { return drives_; }

  [[nodiscard]] const std::vector<int>& foot_geoms() const { return foot_geoms_; }

  [[nodiscard]] int base_body() const { return base_body_; }

  [[nodiscard]] int ground_geom() const { return ground_geom_; }

  /// MuJoCo steps per control step
  [[nodiscard]] int substeps() const { return substeps_; }

  /// the model's nq: the size of one configuration in a trial's qpos trace
  [[nodiscard]] int num_qpos() const;

 private:
  MjcfRobotConfig config_;
  std::shared_ptr<const sim::mujoco::CompiledModel> model_;
  std::vector<Drive> drives_;
  std::vector<int> foot_geoms_;
  int base_body_{0};
  int ground_geom_{0};
  int substeps_{1};
};

/// Runs trials of an `MjcfModel`: one per thread (it owns its simulation). The robot settles
/// once on construction (`settle_s` at mid control); every trial starts from that state.
class MjcfTrialRunner {
 public:
  /// @param robot kept by reference: it must outlive the runner
  /// @throws ite::SimError if MuJoCo fails while settling
  explicit MjcfTrialRunner(const MjcfModel& robot);

  /// One period (100 samples, 1 s) of a signal; sample floor(100 t) mod 100 plays at time t.
  using Signal = std::array<double, 100>;

  /// @param signals one per signal group, values in [-1, 1] (MjcfEvaluator makes them from the
  ///        genome with the paper's smoothed square waves)
  /// @param qpos_trace if not null, receives the robot's configuration (nq values each) at the
  ///        start and after every control step, one after another: what `ite render` draws
  /// @returns the trial as a map sees it: fitness = the base's displacement along the forward
  ///          axis (m), descriptor = per foot, the fraction of control steps touching the
  ///          ground; an invalid trial (MuJoCo failed: `reason` says why) has fitness 0 and
  ///          a descriptor of zeros
  /// @throws std::invalid_argument on a wrong count
  [[nodiscard]] qd::Evaluation run(std::span<const Signal> signals,
                              std::vector<double>* qpos_trace = nullptr);

 private:
  const MjcfModel& robot_;
  sim::mujoco::MjcfSimulation sim_;
  std::vector<int> touching_geoms_;
};

}  // namespace ite::robots::mjcf
