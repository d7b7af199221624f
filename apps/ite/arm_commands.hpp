#pragma once
// `ite experiment arm` and the arm's shipped map (docs/arm.md). (`ite map`, `ite eval` and
// `ite adapt --robot arm` are the registry's robots::arm::ArmRobot.)

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/ite/distributed.hpp"
#include "ite/io/map_io.hpp"

namespace ite::app {

/// Adds `ite experiment arm` under the `ite experiment` command.
void add_arm_experiment(CLI::App& experiment);

/// The shipped arm map: $ITE_DATA_DIR/maps/arm, else the source tree's data/maps/arm.
[[nodiscard]] std::string default_arm_map();

}  // namespace ite::app
