#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ite/sim/mujoco/mujoco_plant.hpp"

struct mjData_;

namespace ite::sim::mujoco {

/// One periodic signal of a user's robot: its (alpha, phi, tau) drive the listed actuators, each
/// as ctrl = mid + sign * half_range * s(t), with [mid - half_range, mid + half_range] the
/// actuator's control range (or `ctrl_range`) and s in [-alpha, alpha] the paper's smoothed
/// square wave (docs/mujoco.md, "Your own robot").
struct SignalGroup {
  std::string name;
  std::vector<std::string> actuators;
  std::vector<double> signs;  ///< one per actuator (+1 or -1: mirrored signals); empty = all +1
  /// overrides the actuators' ctrlrange when lower < upper
  double ctrl_lower{0.0};
  double ctrl_upper{0.0};
};

/// A legged robot from the user's MJCF: which actuators the periodic controller drives, which
/// geoms are feet (one duty-factor dimension each), the trial and the fitness.
struct MjcfRobotConfig {
  std::filesystem::path model_path;                   ///< the MJCF file
  std::string source;                                 ///< where the config came from, for messages
  std::string base_body;                              ///< its displacement is the fitness
  std::array<double, 3> forward_axis{1.0, 0.0, 0.0};  ///< fitness = base displacement . axis
  std::vector<SignalGroup> signals;
  std::vector<std::string> feet;  ///< geom names
  std::string ground_geom{"floor"};
  double duration_s{5.0};
  double control_dt_s{0.01};  ///< targets and contact samples; a multiple of the MJCF timestep
  double settle_s{0.5};       ///< before the first trial, at mid control, once
  /// damage: these bodies and everything below them are removed (made massless ghosts that
  /// touch nothing; their actuators exert nothing; their feet give duty factor 0)
  std::vector<std::string> missing_bodies;
  /// damage: these actuators exert nothing (their joints go limp)
  std::vector<std::string> unpowered_actuators;
  /// the ground's slope along `forward_axis` (positive: uphill), simulated by tilting gravity
  /// (the MJCF's gravity must point along -z); in [-pi/4, pi/4]
  double slope_rad{0.0};

  /// genome = (alpha, phi, tau) per signal group
  [[nodiscard]] int genome_dim() const { return 3 * static_cast<int>(signals.size()); }

  [[nodiscard]] int num_feet() const { return static_cast<int>(feet.size()); }
};

/// The outcome of one trial of a user's robot.
struct MjcfTrial {
  bool valid{false};
  std::string reason;                ///< why it is invalid
  double fitness_m{0.0};             ///< base displacement along the forward axis
  std::vector<double> duty_factors;  ///< per foot, fraction of control steps touching the ground
};

/// A user's robot compiled once (shared read-only) with its names resolved.
class MjcfRobot {
 public:
  /// @throws ite::ConfigError naming the unknown body, actuator or geom (and the config source),
  ///         a wrong count of signs, or a control range that is not set; ite::IoError /
  ///         ite::SimError if the MJCF cannot be read or compiled
  explicit MjcfRobot(MjcfRobotConfig config);

  [[nodiscard]] const MjcfRobotConfig& config() const { return config_; }

  [[nodiscard]] const CompiledModel& model() const { return *model_; }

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

  [[nodiscard]] int substeps() const { return substeps_; }

  /// the model's nq: the size of one configuration in a trial's qpos trace
  [[nodiscard]] int num_qpos() const;

 private:
  MjcfRobotConfig config_;
  std::shared_ptr<const CompiledModel> model_;
  std::vector<Drive> drives_;
  std::vector<int> foot_geoms_;
  int base_body_{0};
  int ground_geom_{0};
  int substeps_{1};
};

/// Runs trials of an `MjcfRobot`: one per thread (it owns its mjData). The robot settles once
/// on construction; every trial starts from that state.
class MjcfTrialRunner {
 public:
  /// @param robot kept by reference: it must outlive the runner
  /// @throws ite::SimError if MuJoCo fails while settling
  explicit MjcfTrialRunner(const MjcfRobot& robot);
  MjcfTrialRunner(const MjcfTrialRunner&) = delete;
  MjcfTrialRunner& operator=(const MjcfTrialRunner&) = delete;
  MjcfTrialRunner(MjcfTrialRunner&&) = delete;
  MjcfTrialRunner& operator=(MjcfTrialRunner&&) = delete;
  ~MjcfTrialRunner();

  /// One period (100 samples, 1 s) of a signal; sample floor(100 t) mod 100 plays at time t.
  using Signal = std::array<double, 100>;

  /// @param signals one per signal group, values in [-1, 1] (robots/mjcf makes them from the
  ///        genome with the paper's smoothed square waves)
  /// @param qpos_trace if not null, receives the robot's configuration (nq values each) at the
  ///        start and after every control step, one after another: what `ite render` draws
  /// @throws std::invalid_argument on a wrong count
  [[nodiscard]] MjcfTrial run(std::span<const Signal> signals,
                              std::vector<double>* qpos_trace = nullptr);

 private:
  [[nodiscard]] bool step_ok(std::string& why);
  const MjcfRobot& robot_;
  mjData_* data_{nullptr};
  mjData_* settled_{nullptr};
};

}  // namespace ite::sim::mujoco
