#include "ite/sim/physics.hpp"

#include <mutex>

#include "ite/core/error.hpp"
#include "ite/sim/ode/ode_plant.hpp"
#ifdef ITE_WITH_MUJOCO
#include "ite/sim/mujoco/mujoco_plant.hpp"
#endif

namespace ite::sim {

namespace {

#ifdef ITE_WITH_MUJOCO
/// the model compiled for the last robot and world a factory was called with, shared by the
/// plants of all threads
struct MujocoCache {
  std::mutex mutex;
  std::string xml;
  std::shared_ptr<const mujoco::CompiledModel> compiled;
};

PlantFactory mujoco_factory(const mujoco::MujocoConfig& config) {
  auto cache = std::make_shared<MujocoCache>();
  return [cache, config](const RobotModel& model, const WorldConfig& world) {
    std::string xml = mujoco::to_mjcf(model, world, config);
    std::shared_ptr<const mujoco::CompiledModel> compiled;
    {
      const std::lock_guard<std::mutex> lock(cache->mutex);
      if (!cache->compiled || cache->xml != xml) {
        cache->compiled = mujoco::CompiledModel::from_xml(xml);
        cache->xml = std::move(xml);
      }
      compiled = cache->compiled;
    }
    return mujoco::make_mujoco_plant(model, world, config, std::move(compiled));
  };
}
#endif

}  // namespace

std::string_view physics_name(Physics physics) {
  return physics == Physics::kMujoco ? "mujoco" : "ode";
}

bool has_mujoco() {
#ifdef ITE_WITH_MUJOCO
  return true;
#else
  return false;
#endif
}

Physics parse_physics(std::string_view value, std::string_view source) {
  if (value == "ode") {
    return Physics::kOde;
  }
  if (value == "mujoco") {
    if (!has_mujoco()) {
      throw ConfigError(std::string(source)
                        + " mujoco: this ite was built without MuJoCo (CMake option "
                          "ITE_WITH_MUJOCO=OFF)");
    }
    return Physics::kMujoco;
  }
  throw ConfigError(std::string(source) + " '" + std::string(value)
                    + "': expected 'ode' or 'mujoco'");
}

PlantFactory plant_factory(Physics physics, const mujoco::MujocoConfig& mujoco) {
  if (physics == Physics::kOde) {
    return [](const RobotModel& model, const WorldConfig& world) {
      return ode::make_ode_plant(model, world);
    };
  }
#ifdef ITE_WITH_MUJOCO
  mujoco.validate();
  return mujoco_factory(mujoco);
#else
  (void)mujoco;
  throw ConfigError("physics mujoco: this ite was built without MuJoCo");
#endif
}

std::string engine_version(Physics physics) {
  if (physics == Physics::kOde) {
    return ode::engine_version();
  }
#ifdef ITE_WITH_MUJOCO
  return mujoco::engine_version();
#else
  return "MuJoCo (not built)";
#endif
}

}  // namespace ite::sim
