#pragma once

#include <CLI/CLI.hpp>

#include "apps/ite/distributed.hpp"

namespace ite::app {

/// Adds `ite eval` to the application; the callback runs the command.
void add_eval_command(CLI::App& app);

/// Adds `ite adapt` (simulated damage).
void add_adapt_command(CLI::App& app);

/// Adds `ite map` (and `ite map info|import|export`).
void add_map_command(CLI::App& app, Distributed& dist);

}  // namespace ite::app
