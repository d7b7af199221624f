#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "ite/sim/mujoco/mjcf.hpp"
#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"

struct mjModel_;

namespace ite::sim::mujoco {

/// A compiled MuJoCo model (the Model of the Model/Data split): immutable, shared read-only by
/// the plants of all threads.
class CompiledModel {
 public:
  /// Compiles an MJCF document (from memory, through a MuJoCo virtual file system).
  /// @throws ite::SimError with MuJoCo's own message if it does not compile
  [[nodiscard]] static std::shared_ptr<const CompiledModel> from_xml(const std::string& xml);
  /// @throws ite::IoError if the file cannot be read, ite::SimError if it does not compile
  [[nodiscard]] static std::shared_ptr<const CompiledModel> from_file(
      const std::filesystem::path& path);

  /// Takes ownership of a model made by MuJoCo (e.g. a modified copy); `xml` is what it was
  /// compiled from, for the record.
  [[nodiscard]] static std::shared_ptr<const CompiledModel> adopt(mjModel_* model,
                                                                  std::string xml);

  CompiledModel(const CompiledModel&) = delete;
  CompiledModel& operator=(const CompiledModel&) = delete;
  CompiledModel(CompiledModel&&) = delete;
  CompiledModel& operator=(CompiledModel&&) = delete;
  ~CompiledModel();

  [[nodiscard]] const mjModel_* get() const { return model_; }

  /// the MJCF it was compiled from
  [[nodiscard]] const std::string& xml() const { return xml_; }

 private:
  CompiledModel(mjModel_* model, std::string xml) : model_(model), xml_(std::move(xml)) {}

  mjModel_* model_{nullptr};
  std::string xml_;
};

/// Builds a plant on MuJoCo from a robot model: the MJCF of `to_mjcf`, stepped with MuJoCo's
/// Euler integrator in steps of `config.timestep_s` (`step(dt)` takes round(dt / timestep)
/// of them, at least one). Each joint's servo is the WorldConfig's velocity servo with the
/// force limit: its position loop runs once per `step()` on the angle of the previous step (the
/// 2015 simulator's timing), its velocity loop every MuJoCo step (docs/mujoco.md, "Servo").
/// Contacts are scanned after each MuJoCo step: base-ground raises `base_touched_ground`, limb-limb
/// raises `limbs_collided` (for any of the steps), foot-ground marks the foot (contacts of the
/// state at the start of `step()`, as in ODE). A MuJoCo warning (d->warning) or a non-finite state
/// fails the step.
/// @param compiled the shared model; if null, it is compiled here from `to_mjcf`. If given, it
///        must have been compiled from to_mjcf(model, world, config)
/// @param model kept by reference: it must outlive the plant
/// @throws ite::ConfigError / std::invalid_argument on invalid configs or models,
///         ite::SimError if MuJoCo cannot compile the model
[[nodiscard]] std::unique_ptr<Plant> make_mujoco_plant(
    const RobotModel& model,
    const WorldConfig& world,
    const MujocoConfig& config,
    std::shared_ptr<const CompiledModel> compiled = nullptr);

/// "MuJoCo 2.2.2".
[[nodiscard]] std::string engine_version();

}  // namespace ite::sim::mujoco
