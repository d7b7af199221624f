#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include <cstdint>
#include <memory>

#include <fmt/core.h>

#include "ite/adapt/adapter.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/error.hpp"
#include "ite/core/inapplicable_flags.hpp"
#include "ite/core/rng.hpp"

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// The `--slope DEG` flag of eval and adapt, checked and converted.
/// @returns the slope in rad
/// @throws ite::ConfigError naming the value when it is not in [-20, 20] degrees
[[nodiscard]] double slope_flag_rad(double slope_deg);

/// A shipped map: $ITE_DATA_DIR/maps/NAME when ITE_DATA_DIR is set, else the source tree's
/// data/maps/NAME; "" for an empty name (no shipped map).
[[nodiscard]] std::string shipped_map(const std::string& name);

/// The shipped hexapod map, the default of `ite adapt` and `ite plot adapt`:
/// $ITE_DATA_DIR/maps/hexapod_duty when ITE_DATA_DIR is set, else the source tree's data/.
[[nodiscard]] std::string default_map_path();

/// The 2015 simulated-adaptation experiments' measurement noise: the value multiplied by a
/// N(0.95, 0.1^2) factor; values outside [0, 2.5] m become 0.
[[nodiscard]] double paper_noise(double value, Rng& rng);

/// Adds `ite render`.
void add_render_command(CLI::App& app);

/// Adds `ite plot` (map, adapt, progress).
void add_plot_command(CLI::App& app);

/// The numbers of a `--params`-like text, separated by whitespace (and commas when `commas`).
/// @param where names the source in the message (e.g. "--params" or "FILE:LINE")
/// @param accept whether a parsed value is acceptable; `what` says what is expected
/// @throws ite::ConfigError "WHERE: 'TOKEN' is not WHAT" for a token that is not a number or
///         not accepted
[[nodiscard]] std::vector<double> parse_number_list(const std::string& text,
                                                    const std::string& where, bool commas,
                                                    bool (*accept)(double), const char* what);

/// Adds `ite eval` to the application; the callback runs the command.
void add_eval_command(CLI::App& app);

/// Adds `ite adapt` (simulated damage).
void add_adapt_command(CLI::App& app);

/// Adds `ite map` (and `ite map info|import|export`).
void add_map_command(CLI::App& app, Distributed& dist);

}  // namespace ite::app
