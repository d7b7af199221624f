#pragma once

// A checkpointed, resumable MAP-Elites run of a robot in a run directory: the map (map.toml +
// payload, with the generator's and the emitter's state), stats.csv (one row per generation),
// the resolved config.toml, and the folder's lock (.ite.lock). A run stopped at any point
// (a stop flag, SIGKILL) and resumed ends with the same map as an uninterrupted one.
// How the evaluations are done (a thread pool, MPI ranks) is the caller's: `run` takes a
// batch evaluator.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "ite/io/map_io.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/qd/map_elites.hpp"
#include "ite/run/robot.hpp"

namespace ite::run {

/// Evaluates a batch: `out[i]` for `genomes[i]`, all of them (in any order, in parallel).
/// May return early, leaving results unset, once `stop` is set; the run then writes a
/// checkpoint of the generations that are complete and returns.
using BatchEvaluate = std::function<void(const std::vector<std::vector<double>>& genomes,
                                         std::vector<qd::Evaluation>& out)>;

/// A batch evaluator over `threads` evaluators of `robot` (0: all hardware threads); results do
/// not depend on the number of threads. Stops between genomes once `*stop` is set.
[[nodiscard]] BatchEvaluate thread_pool_evaluate(const Robot& robot, int threads,
                                                 const std::atomic<bool>* stop = nullptr);

/// Where a run is, after each generation (for a progress line).
struct MapProgress {
  std::uint64_t evaluations{0};
  std::uint64_t budget{0};
  std::uint64_t generation{0};
  qd::ArchiveStats stats{};   ///< coverage, best, QD score, ...
  double wall_s{0.0};         ///< since this process started the run
  double evals_per_s{0.0};    ///< this process's rate
  double eta_s{0.0};          ///< at this rate
  bool checkpoint{false};     ///< a checkpoint was written after this generation
};
using MapProgressFn = std::function<void(const MapProgress&)>;

class MapRun {
 public:
  /// Starts a new run of `robot` in `dir` (created if needed; locked for this process).
  /// @throws ite::ConfigError when `dir` already holds a map or a run; ite::IoError on files
  [[nodiscard]] static MapRun create(const std::filesystem::path& dir, const Robot& robot);

  /// Continues the run in `dir`: locks the folder, removes the temporaries killed runs left
  /// in it, reads the checkpoint and checks that it is a run of `robot` (build the robot from
  /// `robot_spec_of_run(dir)`).
  /// @throws ite::IoError naming the other process when it holds the folder, or when there is no
  ///         checkpoint; ite::ConfigError when the run is another robot's
  [[nodiscard]] static MapRun resume(const std::filesystem::path& dir, const Robot& robot);

  MapRun(MapRun&&) noexcept;
  MapRun& operator=(MapRun&&) noexcept;
  ~MapRun();

  /// Runs until `budget` evaluations in all (counting those before a resume): writes the map
  /// and stats.csv every `checkpoint_every` generations and at the end, atomically.
  /// @param budget total evaluations; 0: the robot's configured budget
  /// @returns true when the budget is reached, false when `*stop` was set (a checkpoint of the
  ///          complete generations is written first)
  /// @throws ite::ConfigError when there is no budget
  bool run(std::uint64_t budget, const BatchEvaluate& evaluate,
           const MapProgressFn& progress = {}, const std::atomic<bool>* stop = nullptr);

  [[nodiscard]] const std::filesystem::path& dir() const;
  [[nodiscard]] const qd::MapElites& map_elites() const;
  [[nodiscard]] std::uint64_t evaluations() const;
  /// the map as it would be written now
  [[nodiscard]] io::MapFile map() const;

 private:
  struct Impl;
  explicit MapRun(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The robot a run directory holds: `[map] robot` of DIR/config.toml, with `config` =
/// DIR/config.toml, so that `make_robot` rebuilds the robot the run started with.
/// @throws ite::IoError when `dir` is not a run directory (no config.toml)
[[nodiscard]] RobotSpec robot_spec_of_run(const std::filesystem::path& dir);

}  // namespace ite::run
