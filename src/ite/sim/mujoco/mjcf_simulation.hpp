#pragma once

// A user's own MJCF model as MuJoCo simulates it: the model compiled once (with a damaged and
// tilted copy when asked), name lookups, and one simulation per thread (its mjData) that is
// stepped, saved and restored. What a trial is (the controller, the fitness, the descriptor) is
// the robot's: robots/mjcf.
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/sim/mujoco/mujoco_plant.hpp"

struct mjData_;

namespace ite::sim::mujoco {

/// The kinds of named MJCF elements a robot refers to.
enum class MjcfObject { kBody, kGeom, kActuator };

/// @returns the id of the element named `name`, or -1 when the model has none
[[nodiscard]] int find_object(const CompiledModel& model, MjcfObject type,
                              const std::string& name);

/// @returns the actuator's control range [lower, upper] when the MJCF limits it (ctrlrange),
///          else nothing
[[nodiscard]] std::optional<std::array<double, 2>> actuator_ctrl_range(const CompiledModel& model,
                                                                      int actuator);

/// the model's time step (s)
[[nodiscard]] double timestep_s(const CompiledModel& model);

/// the model's nq: the size of one configuration
[[nodiscard]] int num_qpos(const CompiledModel& model);

/// Damage and slope, applied to a copy of a model (`edited_copy`).
struct ModelEdits {
  /// these bodies and everything below them become massless ghosts that touch nothing (and are
  /// not drawn); the actuators of their joints exert nothing
  std::vector<std::string> missing_bodies;
  /// these actuators exert nothing (no gain, no bias)
  std::vector<std::string> unpowered_actuators;
  /// the ground's slope along `forward_axis` (uphill > 0), made by tilting gravity (which must
  /// point along -z in the MJCF)
  double slope_rad{0.0};
  std::array<double, 3> forward_axis{1.0, 0.0, 0.0};  ///< needs a horizontal component
  std::string source;                 ///< what the edits come from, for messages (a config)
  std::filesystem::path model_path;   ///< the MJCF, for messages
};

/// @returns a copy of `original` with `edits` applied (its derived constants recomputed)
/// @throws ite::ConfigError "SOURCE: unknown body 'NAME' (not in MODEL_PATH)", a missing body
///         that is the world or a root body, a slope with gravity not along -z or a forward
///         axis without a horizontal component; ite::SimError if MuJoCo cannot copy the model
[[nodiscard]] std::shared_ptr<const CompiledModel> edited_copy(const CompiledModel& original,
                                                               const ModelEdits& edits);

/// One simulation of a compiled model (its mjData, and a saved state): one per thread.
class MjcfSimulation {
 public:
  /// Starts at the model's reset state (`reset()`).
  /// @param what names the robot in messages
  /// @throws ite::SimError if MuJoCo cannot allocate its data
  MjcfSimulation(std::shared_ptr<const CompiledModel> model, const std::string& what);
  MjcfSimulation(const MjcfSimulation&) = delete;
  MjcfSimulation& operator=(const MjcfSimulation&) = delete;
  MjcfSimulation(MjcfSimulation&&) = delete;
  MjcfSimulation& operator=(MjcfSimulation&&) = delete;
  ~MjcfSimulation();

  /// MuJoCo's reset state, then the model's first keyframe when it has one
  void reset();

  /// sets an actuator's control (held until set again)
  void set_control(int actuator, double value);

  /// One MuJoCo step (mj_step).
  /// @returns false, with `why` set, when MuJoCo raised a warning (d->warning) or the state is
  ///          not finite
  [[nodiscard]] bool step(std::string& why);

  void set_time(double time_s);

  /// saves the whole state (mj_copyData); `restore()` goes back to it
  void save();
  void restore();

  /// the body's position in the world (forward kinematics of the current state), m
  [[nodiscard]] std::array<double, 3> body_position(int body);

  /// The geoms in contact with `geom` in the current contacts (those found by the last step's
  /// collision pass), one per contact, in MuJoCo's contact order.
  /// @param others cleared and filled
  void contacts_with(int geom, std::vector<int>& others) const;

  /// the current configuration (nq values)
  [[nodiscard]] std::span<const double> qpos() const;

 private:
  std::shared_ptr<const CompiledModel> model_;
  mjData_* data_{nullptr};
  mjData_* saved_{nullptr};
};

}  // namespace ite::sim::mujoco
