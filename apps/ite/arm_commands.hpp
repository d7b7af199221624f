#pragma once
// `--robot arm` for `ite adapt` (docs/arm.md): the command parses its flags and dispatches
// here; the arm has no physics engine. And `ite experiment arm`. (`ite map` and `ite eval
// --robot arm` are the registry's robots::arm::ArmRobot.)

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/ite/distributed.hpp"
#include "ite/io/map_io.hpp"

namespace ite::app {

/// `ite adapt --robot arm`.
struct ArmAdaptOptions {
  std::string map;
  std::vector<std::string> damages;
  std::string damage_set;
  std::string target;
  std::string method{"ite"};
  int trials{0};
  std::uint64_t seed{1};
  bool json{false};
  bool quiet{false};
  std::string trace;
};

/// Adapts the damaged arm to reach a target with M-BOA (or plain BO).
void run_arm_adapt(const ArmAdaptOptions& options);

/// Adds `ite experiment arm` under the `ite experiment` command.
void add_arm_experiment(CLI::App& experiment);

/// The shipped arm map: $ITE_DATA_DIR/maps/arm, else the source tree's data/maps/arm.
[[nodiscard]] std::string default_arm_map();

/// Reads a map and checks that it is an arm map.
/// @param flag the flag that named it (for the error message)
/// @throws ite::ConfigError naming the path when it is another robot's map or has no entries
[[nodiscard]] io::MapFile read_arm_map(const std::string& path, const char* flag = "--map");

}  // namespace ite::app
