#pragma once

// The CLI side of `ite map` runs (the run itself is the library's run::MapRun): MPI (rank 0 runs
// the MapRun with its batches spread over the ranks, the other ranks serve), the SIGINT/SIGTERM
// stop flag, and what is printed (banner, live progress line, end).
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "apps/ite/distributed.hpp"
#include "ite/run/map_run.hpp"
#include "ite/run/robot.hpp"

namespace ite::app {

/// Set by SIGINT/SIGTERM once `install_map_stop_handlers()` ran.
std::atomic<bool>& map_stop_flag();

/// Installs the SIGINT/SIGTERM handlers that set `map_stop_flag()`.
void install_map_stop_handlers();

/// The `[map] robot` of DIR/config.toml, or "" when there is none (not a run directory).
[[nodiscard]] std::string run_dir_robot(const std::filesystem::path& dir);

/// The flags of `ite map` that are not the robot's.
struct MapCliRun {
  std::filesystem::path dir;  ///< --out, or --resume
  bool resume{false};
  int threads{0};
  bool quiet{false};
};

/// Runs (or resumes) the map run of `robot` in `run.dir` until the robot's budget
/// (`map_settings().evaluations`): rank 0 runs `run::MapRun`, evaluating each batch over all
/// ranks with `run.threads` threads each; the other ranks serve. Prints the banner, the
/// progress line and the end on stderr (unless quiet).
/// @throws ite::ConfigError "ite map: give the budget ..." when there is none; Interrupted
///         after writing the checkpoint when `map_stop_flag()` was set
void execute_map_run(const run::Robot& robot, const MapCliRun& run, Distributed& dist);

}  // namespace ite::app
