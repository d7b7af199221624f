#pragma once

// The paper's hexapod adaptation experiments (damage, knockouts, slopes, descriptors;
// hexapod_plan.hpp) on the simulated robot: each cell is one adaptation of the damaged hexapod
// (robots::make_robot, adaptation variant) with the 2015 observation noise, through
// run::run_adaptation. Resumable: raw.csv is rewritten after every adaptation and a restart
// skips the cells it holds; settings.json holds the settings a restart must share. Under MPI
// (a `RankShare`), rank r runs the cells i with i mod size == r into raw.rank-r.csv and rank 0
// merges them. Outputs in DIR: settings.json, raw.csv, summary.csv, summary.json (and, for the
// descriptors experiment, one map per descriptor in DIR/maps/NAME).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ite/adapt/repertoire.hpp"
#include "ite/experiments/hexapod_plan.hpp"
#include "ite/experiments/hexapod_results.hpp"
#include "ite/experiments/hexapod_summary.hpp"
#include "ite/io/map_io.hpp"

namespace ite::experiments {

/// The settings of a hexapod experiment.
struct HexapodExperimentOptions {
  std::string name;            ///< damage | knockouts | slopes | descriptors
  std::string scale{"small"};  ///< small | paper
  std::filesystem::path dir;   ///< the experiment's folder (created)
  /// the maps to adapt with (at least one; ignored by descriptors, which builds its own)
  std::vector<std::filesystem::path> maps;
  int replicates{0};              ///< 0: the plan's
  int trials{0};                  ///< 0: the plan's budget
  std::vector<std::string> only;  ///< conditions to keep (select_conditions)
  std::vector<std::string> methods;  ///< methods to keep (select_methods)
  std::uint64_t seed{1};
  std::uint64_t map_evaluations{0};  ///< descriptors: 0 = the plan's
  std::string physics{"ode"};        ///< the simulated damaged robot's engine: ode | mujoco
  int threads{0};                    ///< worker threads (0: all hardware threads)
};

/// This process's share of the work under MPI: the cells i with i mod num_ranks == rank.
struct RankShare {
  int rank{0};
  int num_ranks{1};
  std::function<void()> barrier;  ///< waits for every rank (required when num_ranks > 1)
};

/// A line for people (a warning, a step being done); the library does not print.
using LogFn = std::function<void(const std::string& line)>;

/// Builds (or resumes to `evaluations`, or leaves as it is when it has them) the hexapod's map
/// of `descriptor` in `dir` with run::MapRun (as `ite map --descriptor D --evals N --seed S
/// --physics P --out DIR` does, or `ite map --resume DIR --evals N`).
/// @param log told "  building the D map (N evaluations) in DIR" when there is work to do
/// @throws ite::ConfigError "DIR: a map of descriptor 'X', expected 'D'" when DIR holds
///         another descriptor's map; what make_robot and MapRun throw
void build_descriptor_map(const std::string& descriptor, const std::filesystem::path& dir,
                          std::uint64_t evaluations, std::uint64_t seed,
                          const std::string& physics, int threads, const LogFn& log = {});

/// "random:1" -> "random_1": a descriptor's folder name
[[nodiscard]] std::string descriptor_folder(const std::string& descriptor);

/// The reference gait's performance under `condition` (the hexapod's adaptation variant).
[[nodiscard]] double reference_performance(const Condition& condition,
                                           const std::string& physics);

/// One adaptation: `method` (descriptors: M-BOA) on `repertoire`, the damaged hexapod of
/// `condition` with the 2015 observation noise (`robots::hexapod::paper_noise`, its stream
/// Rng::derive(seed, 2)), for the plan's budget (with its stop rule when plan.use_stop).
[[nodiscard]] CellResult run_cell(const Plan& plan, const Cell& cell,
                                  const adapt::Repertoire& repertoire, std::uint64_t seed,
                                  double reference, const std::string& physics);

/// A hexapod experiment in its folder.
class HexapodExperiment {
 public:
  /// Makes the plan (make_plan, the replicates/trials overrides, select_conditions,
  /// select_methods), reads the maps (descriptors: builds them on rank 0 first), writes or
  /// checks settings.json and finds the cells already done (raw.csv and the rank files an
  /// interrupted MPI run left).
  /// @param log reality-gap warnings and the maps being built
  /// @throws ite::ConfigError for a bad plan, filter or physics (before anything is written),
  ///         "--map PATH: expected a non-empty hexapod map", "DIR holds a run of other
  ///         settings (...)"; ite::IoError on files
  [[nodiscard]] static HexapodExperiment open(const HexapodExperimentOptions& options,
                                              const RankShare& share = {},
                                              const LogFn& log = {});

  HexapodExperiment(HexapodExperiment&&) noexcept;
  HexapodExperiment& operator=(HexapodExperiment&&) noexcept;
  ~HexapodExperiment();

  [[nodiscard]] const Plan& plan() const;
  [[nodiscard]] const HexapodExperimentOptions& options() const;
  [[nodiscard]] const std::vector<std::string>& map_paths() const;
  [[nodiscard]] std::size_t num_cells() const;        ///< all cells of the plan
  [[nodiscard]] std::size_t num_pending_all() const;  ///< not done yet, all ranks
  [[nodiscard]] std::size_t num_pending() const;      ///< this rank's share of them

  /// Called after each adaptation (serialised): its result, adaptations finished in this call,
  /// this rank's pending count.
  using CellFn = std::function<void(const CellResult& result, std::size_t finished,
                                    std::size_t total)>;

  /// Runs the reference gait under every condition, then this rank's pending cells on the
  /// threads, rewriting raw.csv (alone) or raw.rank-R.csv (under MPI) in plan order after each.
  /// Results do not depend on the thread count or the restarts.
  /// @param stop checked before each cell: the call returns once it is set (what finished is
  ///        kept)
  void run(const CellFn& on_cell = {}, const std::atomic<bool>* stop = nullptr);

  /// Rank 0 (after the others, under MPI): merges every rank's rows into raw.csv (removing
  /// the rank files), summarises (summary.csv, summary.json, with the claims) and returns the
  /// summary. The other ranks wait at the barrier and get nothing.
  /// @throws ite::ConfigError "ite experiment: nothing to run" when there are no rows
  [[nodiscard]] std::optional<HexapodSummary> finish();

 private:
  struct Impl;
  explicit HexapodExperiment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ite::experiments
