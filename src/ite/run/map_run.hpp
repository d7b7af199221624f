#pragma once

// A checkpointed, resumable MAP-Elites run of a robot in a run directory: the map (map.toml +
// payload, with the generator's and the emitter's state), stats.csv (one row per generation),
// the resolved config.toml, and the folder's lock (.ite.lock). A run stopped at any point
// (a stop flag, SIGKILL) and resumed ends with the same map as an uninterrupted one.
// How the evaluations are done (a thread pool, MPI ranks) is the caller's: `run` takes a
// batch evaluator.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ite/io/map_io.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/run/robot.hpp"

namespace ite::run {

/// Evaluates a batch: `out[i]` for `genomes[i]`, all of them (in any order, in parallel);
/// `out` has the batch's size on entry. May return early, leaving results unset, once the run's
/// stop flag is set; the run then writes a checkpoint of the generations that are complete and
/// returns. An evaluator that cannot complete a batch for another reason it does not throw for
/// (another MPI rank was stopped) sets the stop flag itself.
using BatchEvaluate = std::function<void(const std::vector<std::vector<double>>& genomes,
                                         std::vector<qd::Evaluation>& out)>;

/// A batch evaluator over `threads` evaluators of `robot` (0: all hardware threads); results do
/// not depend on the number of threads. Stops between genomes once `*stop` is set.
[[nodiscard]] BatchEvaluate thread_pool_evaluate(const Robot& robot, int threads,
                                                 const std::atomic<bool>* stop = nullptr);

/// How many generations the progress rate looks back over: the rate and ETA follow the load of
/// the last minutes rather than the whole run's average.
inline constexpr std::size_t kProgressRateWindow = 20;

/// Where a run is, after each generation (for a progress line).
struct MapProgress {
  std::uint64_t evaluations{0};
  std::uint64_t budget{0};
  std::uint64_t generation{0};
  qd::ArchiveStats stats{};   ///< coverage, best, QD score, ...
  double wall_s{0.0};         ///< since this process started the run
  /// this process's rate over its last kProgressRateWindow generations (over all of them
  /// before it has run that many): evaluations / wall seconds
  double evals_per_s{0.0};
  double eta_s{0.0};          ///< the budget's remaining evaluations at this rate
  bool checkpoint{false};     ///< a checkpoint was written after this generation
};
using MapProgressFn = std::function<void(const MapProgress&)>;

/// A run holds the folder's lock for its life. It keeps `robot.map_settings()` (whose emitter
/// factory may refer to the robot): the robot must outlive the run.
class MapRun {
 public:
  /// Starts a new run of `robot` in `dir` (created if needed; locked for this process): builds
  /// the cells and writes DIR/config.toml (the robot's resolved configuration).
  /// @param threads threads to build the cells with (a CVT; the cells do not depend on it),
  ///        0: all hardware threads
  /// @throws ite::ConfigError when `dir` already holds a map (`require_new_run_dir`) or the
  ///         robot was built for adaptation only; ite::IoError on files and when another process
  ///         holds the folder
  [[nodiscard]] static MapRun create(const std::filesystem::path& dir, const Robot& robot,
                                     int threads = 0);

  /// Continues the run in `dir`: locks the folder, removes the temporaries killed runs left
  /// in it, reads the checkpoint (map.toml and payload, stats.csv) and checks that it is a run
  /// of `robot` (build the robot from `robot_spec_of_run(dir)`).
  /// @throws ite::IoError naming the other process when it holds the folder, when there is no
  ///         checkpoint (and saying to start again when the run stopped before its first one), or
  ///         when stats.csv is malformed; ite::ConfigError when the run is another robot's
  [[nodiscard]] static MapRun resume(const std::filesystem::path& dir, const Robot& robot);

  MapRun(MapRun&&) noexcept;
  MapRun& operator=(MapRun&&) noexcept;
  ~MapRun();

  /// Runs until `budget` evaluations in all (counting those before a resume): writes the map
  /// and stats.csv every `checkpoint_every` generations and at the end, atomically. Checks the
  /// stop flag after each batch.
  /// @param budget total evaluations; 0: the robot's configured budget
  /// @param progress called after every generation (and after its checkpoint, if any)
  /// @returns true when the budget is reached, false when `*stop` was set: a checkpoint of the
  ///          complete generations is written first, and the run is then as `resume` would
  ///          make it from that checkpoint (`run` may be called again)
  /// @throws ite::ConfigError when there is no budget; whatever `evaluate` and `progress` throw
  ///         (the files then hold the last checkpoint)
  bool run(std::uint64_t budget, const BatchEvaluate& evaluate,
           const MapProgressFn& progress = {}, const std::atomic<bool>* stop = nullptr);

  [[nodiscard]] const std::filesystem::path& dir() const;
  [[nodiscard]] const qd::MapElites& map_elites() const;
  /// the settings the run was made with (the robot's, with the checkpoint's cells on resume)
  [[nodiscard]] const MapSettings& settings() const;
  /// evaluations done in all (those before a resume included)
  [[nodiscard]] std::uint64_t evaluations() const;
  /// whether the run continues a checkpoint (`resume`)
  [[nodiscard]] bool resumed() const;
  /// the map as it would be written now (with the checkpoint state)
  [[nodiscard]] io::MapFile map() const;

 private:
  struct Impl;
  explicit MapRun(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The robot a run directory holds: `[map] robot` of DIR/config.toml ("hexapod" when absent, as
/// in runs written before the field), with `config` = DIR/config.toml, so that `make_robot`
/// rebuilds the robot the run started with.
/// @throws ite::IoError "DIR/config.toml: cannot open the config file" when `dir` is not a run
///         directory; ite::ConfigError "FILE:LINE: ..." when it is not TOML
[[nodiscard]] RobotSpec robot_spec_of_run(const std::filesystem::path& dir);

/// @throws ite::ConfigError "--out DIR: already holds a map; continue it with --resume DIR or
///         choose another directory" when `dir` holds a map (map.toml)
void require_new_run_dir(const std::filesystem::path& dir);

/// Refuses to write a new map into `dir` (`ite map import`) when it holds a map or payloads
/// (map.toml, map.*.bin): they would be replaced or deleted.
/// @param command names the command in the message (e.g. "import")
/// @throws ite::ConfigError naming the folder and the file found
void require_no_map(const std::filesystem::path& dir, const std::string& command);

/// Reads the checkpoint of the run in `dir` (without locking it).
/// @throws ite::IoError when the run stopped before its first checkpoint (saying to start it
///         again), when there is no map or when it holds no checkpoint state
[[nodiscard]] io::MapFile read_checkpoint(const std::filesystem::path& dir);

}  // namespace ite::run
