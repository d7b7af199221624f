// The robot registry: one line per robot, the only place that branches on a robot's name.
#include "ite/robots/registry.hpp"

#include <string_view>

#include <fmt/core.h>

#include "ite/core/error.hpp"
#include "ite/robots/arm/robot.hpp"
#ifdef ITE_WITH_ODE
#include "ite/robots/hexapod/robot.hpp"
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

// clang-format off
constexpr Entry kRobots[] = {
#ifdef ITE_WITH_ODE
    {"hexapod", [](std::string_view n) { return n == "hexapod"; }, &make<hexapod::HexapodRobot>},
#endif
    {"arm", [](std::string_view n) { return n == "arm"; }, &make<arm::ArmRobot>},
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
    names.emplace_back(e.name);
  }
  return names;
}

}  // namespace ite::robots
