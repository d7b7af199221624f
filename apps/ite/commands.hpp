#pragma once

#include <CLI/CLI.hpp>

namespace ite::app {

/// Adds `ite eval` to the application; the callback runs the command.
void add_eval_command(CLI::App& app);

}  // namespace ite::app
