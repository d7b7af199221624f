#pragma once

#include <CLI/CLI.hpp>

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// The `--slope DEG` flag of eval and adapt, checked and converted.
/// @returns the slope in rad
/// @throws ite::ConfigError naming the value when it is not in [-20, 20] degrees
[[nodiscard]] double slope_flag_rad(double slope_deg);

/// Adds `ite eval` to the application; the callback runs the command.
void add_eval_command(CLI::App& app);

/// Adds `ite adapt` (simulated damage).
void add_adapt_command(CLI::App& app);

/// Adds `ite map` (and `ite map info|import|export`).
void add_map_command(CLI::App& app, Distributed& dist);

}  // namespace ite::app
