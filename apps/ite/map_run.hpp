#pragma once

// The robot-independent part of `ite map`: MAP-Elites over a cell space with periodic and
// on-signal checkpoints, `--resume`, per-generation stats, a live progress line and MPI
// evaluation. Each robot (hexapod, arm, MJCF robots) supplies its cells, emitter, map header
// and an evaluation callback.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "apps/ite/distributed.hpp"
#include "ite/core/file_lock.hpp"
#include "ite/core/parallel.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/map_elites.hpp"

namespace ite::app {

struct MapRunSetup {
  std::filesystem::path dir;         ///< the run directory
  std::uint64_t budget{0};           ///< total evaluations
  int checkpoint_every{10};          ///< generations between checkpoints
  qd::MapElitesConfig map_elites{};  ///< seed included
  std::unique_ptr<qd::Emitter> emitter;
  /// the cells of a new run (called on rank 0 only; a resumed run takes the checkpoint's)
  std::function<qd::CellSpace()> make_cells;
  std::size_t genome_dim{0};
  std::size_t descriptor_dim{0};
  io::MapInfo info;                     ///< the header; the counters are filled in
  std::optional<io::MapFile> checkpoint;  ///< resume from it (`--resume`)
  std::string config_toml;              ///< written to DIR/config.toml by a new run
  std::string banner;                   ///< what runs, e.g. "hexapod on ODE 0.16 (intact), 2 threads"
  std::string fitness_unit{"m"};
  int fitness_decimals{2};  ///< of best and mean in the progress line
  bool quiet{false};
  /// the run folder's lock (`lock_run_dir`), taken before a resumed run reads its checkpoint;
  /// `drive_map` takes it for a new run
  FileLock lock;
};

/// Locks the run folder `dir` for this process (`DIR/.ite.lock`; on rank 0 only, the other
/// ranks get no lock), so that two runs (two `--resume`s) never write one folder, and then
/// removes the temporaries that killed runs left in it (`.map.toml.tmp.PID` etc. of dead PIDs).
/// A folder that does not exist is not locked (nothing can be resumed from it).
/// @throws ite::IoError naming the other process when it holds the lock
[[nodiscard]] FileLock lock_run_dir(const std::filesystem::path& dir, const Distributed& dist);

/// Runs MAP-Elites until `setup.budget` evaluations: rank 0 owns the archive, the other ranks
/// serve evaluations. Writes DIR/config.toml (new runs), the map and stats.csv every
/// `checkpoint_every` generations and at the end, all atomically.
/// @throws Interrupted after writing a checkpoint when `stop` was set (SIGINT/SIGTERM)
void drive_map(MapRunSetup setup, Distributed& dist, const Distributed::LocalEvaluate& evaluate,
               const std::atomic<bool>& stop);

/// Set by SIGINT/SIGTERM once `install_map_stop_handlers()` ran.
std::atomic<bool>& map_stop_flag();

/// The evaluation callback of `drive_map` for a pool of evaluators with
/// `qd::Evaluation evaluate(const std::vector<double>&)` (it stops on the map's stop flag).
template <typename Evaluator>
Distributed::LocalEvaluate pool_evaluate(WorkerPool<Evaluator>& pool) {
  return [&pool](const std::vector<std::vector<double>>& genomes,
                 std::span<const std::size_t> indices, std::vector<qd::Evaluation>& out) {
    pool.run(
        indices.size(),
        [&](Evaluator& e, std::size_t k) { out[k] = e.evaluate(genomes[indices[k]]); },
        &map_stop_flag());
  };
}

/// Installs the SIGINT/SIGTERM handlers that set `map_stop_flag()`.
void install_map_stop_handlers();

/// The `[map] robot` of DIR/config.toml, or "" when there is none (not a run directory).
[[nodiscard]] std::string run_dir_robot(const std::filesystem::path& dir);

/// @throws ite::IoError when `map` (read from the run in `dir`) holds no checkpoint state
void require_checkpoint(const io::MapFile& map, const std::filesystem::path& dir);

/// @throws ite::IoError, saying to start the run again, when `dir` holds a run stopped before
///         its first checkpoint (config.toml without map.toml)
void require_first_checkpoint(const std::filesystem::path& dir);

/// Reads the checkpoint of the run in `dir`.
/// @throws ite::IoError when there is no map or it holds no checkpoint state
[[nodiscard]] io::MapFile read_checkpoint(const std::filesystem::path& dir);

/// @throws ite::ConfigError when `dir` already holds a map
void require_new_run_dir(const std::filesystem::path& dir);

/// Refuses to write a new map into `dir` (`ite map import`) when it holds a map or payloads
/// (map.toml, map.*.bin): they would be replaced or deleted.
/// @param command names the command in the message (e.g. "import")
/// @throws ite::ConfigError naming the folder and the file found
void require_no_map(const std::filesystem::path& dir, const std::string& command);

}  // namespace ite::app
