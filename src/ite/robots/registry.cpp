// The robot registry: one line per robot, the only place that branches on a robot's name.
#include "ite/robots/registry.hpp"

#include <string_view>

#include <fmt/core.h>

#include "ite/core/error.hpp"
#include "ite/robots/arm/robot.hpp"
#ifdef ITE_WITH_ODE
#include "ite/robots/hexapod/robot.hpp"
#endif
#ifdef ITE_WITH_MUJOCO
#include "ite/robots/mjcf/robot.hpp"
#endif

namespace ite::robots {

namespace {

/// a robot kind: the name users write, whether a name is this robot's, and its factory
struct Entry {
  const char* name;
  bool (*matches)(std::string_view name);
  std::unique_ptr<run::Robot> (*make)(const run::RobotSpec& spec);
};

template <typename R>
std::unique_ptr<run::Robot> make(const run::RobotSpec& spec) {
  return std::make_unique<R>(spec);
}

[[maybe_unused]] std::unique_ptr<run::Robot> without_mujoco(const run::RobotSpec& spec) {
  throw ConfigError("--robot " + spec.name + ": this ite was built without MuJoCo");
}

// clang-format off
constexpr Entry kRobots[] = {
#ifdef ITE_WITH_ODE
    {"hexapod", [](std::string_view n) { return n == "hexapod"; }, &make<hexapod::HexapodRobot>},
#endif
    {"arm", [](std::string_view n) { return n == "arm"; }, &make<arm::ArmRobot>},
#ifdef ITE_WITH_MUJOCO
    {"mjcf:FILE.xml", [](std::string_view n) { return n.starts_with("mjcf:"); },
     &make<mjcf::MjcfRobot>},
#else
    // known, to say why it cannot be made; not in robot_names()
    {"", [](std::string_view n) { return n.starts_with("mjcf:"); }, &without_mujoco},
#endif
};

// clang-format on

const Entry* find(const std::string& name) {
  for (const Entry& e : kRobots) {
    if (e.matches(name)) {
      return &e;
    }
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<run::Robot> make_robot(const run::RobotSpec& spec) {
  const Entry* entry = find(spec.name);
  if (entry == nullptr) {
    std::string names;
    for (const std::string& n : robot_names()) {
      names += (names.empty() ? "" : ", ") + n;
    }
    throw ConfigError(
        fmt::format("--robot {}: unknown robot (this build has: {})", spec.name, names));
  }
  return entry->make(spec);
}

bool knows_robot(const std::string& name) {
  return find(name) != nullptr;
}

std::vector<std::string> robot_names() {
  std::vector<std::string> names;
  for (const Entry& e : kRobots) {
    if (*e.name != '\0') {
      names.emplace_back(e.name);
    }
  }
  return names;
}

}  // namespace ite::robots
