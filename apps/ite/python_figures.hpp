#pragma once

#include <string>
#include <vector>

namespace ite::app {

/// Runs one of the figure scripts of python/ite_plot/ with Debian's python3 and matplotlib
/// (installed by scripts/install_deps.sh): `python3 python/ite_plot/<script> args...`.
/// The scripts are looked up in $ITE_PYTHON_DIR when set, else in the source tree's python/.
/// The interpreter is $ITE_PYTHON when set, else /usr/bin/python3 (Debian's, which has
/// python3-matplotlib), else python3 on the PATH.
/// @throws ite::IoError naming the script when it is missing, the interpreter cannot be run, or
///         the script fails (its exit code; its own message went to stderr)
void run_figure_script(const std::string& script, const std::vector<std::string>& args);

/// The interpreter run_figure_script() uses.
[[nodiscard]] std::string python_interpreter();

/// The folder that holds the figure scripts (the one with ite_plot/ in it).
[[nodiscard]] std::string python_dir();

}  // namespace ite::app
