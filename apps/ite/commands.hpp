#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// The `--slope DEG` flag of eval and adapt, checked and converted.
/// @returns the slope in rad
/// @throws ite::ConfigError naming the value when it is not in [-20, 20] degrees
[[nodiscard]] double slope_flag_rad(double slope_deg);

/// The shipped hexapod map, the default of `ite adapt` and `ite plot adapt`:
/// $ITE_DATA_DIR/maps/hexapod_duty when ITE_DATA_DIR is set, else the source tree's data/.
[[nodiscard]] std::string default_map_path();

/// Adds `ite plot` (map, adapt, progress).
void add_plot_command(CLI::App& app);

/// Adds `ite eval` to the application; the callback runs the command.
void add_eval_command(CLI::App& app);

/// Adds `ite adapt` (simulated damage).
void add_adapt_command(CLI::App& app);

/// Adds `ite map` (and `ite map info|import|export`).
void add_map_command(CLI::App& app, Distributed& dist);

}  // namespace ite::app
