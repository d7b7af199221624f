#pragma once

// The arm experiment of Cully et al. 2015 (Extended Data Fig. 7, docs/arm.md): IT&E (M-BOA on
// the arm's map) against plain Bayesian optimisation in the joint space on the 14 damage
// conditions, a number of replicates each, every run for the whole trial budget. Resumable:
// each finished (condition, replicate) cell is saved in DIR/cells/ as it finishes and skipped
// when the experiment is opened again. Outputs in DIR: experiment.json (the settings a resumed
// run must share), cells/, raw.csv, summary.csv (per condition) and summary.json.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ite/io/map_io.hpp"
#include "ite/robots/arm/adaptation.hpp"
#include "ite/robots/arm/arm.hpp"

namespace ite::experiments {

/// The settings of an arm experiment.
struct ArmExperimentOptions {
  std::filesystem::path dir;  ///< the experiment's folder (created; a folder of the same settings
                              ///< is resumed)
  std::filesystem::path map;  ///< the arm map (data/maps/arm)
  int replicates{15};         ///< per condition (the paper's 15); may grow on a resume
  int trials{robots::arm::kDefaultMaxTrials};  ///< per run, >= 1
  std::uint64_t seed{1};      ///< the experiment's seed; each cell derives its own (`arm_cell_seed`)
};

/// One method's run in one cell, as in raw.csv.
struct ArmCellRow {
  std::string method;             ///< "ite" or "bo"
  robots::arm::Point target;      ///< the cell's target
  int trials_to_success{0};       ///< the first trial within 5 cm (1-based); 0: none
  double final_distance_m{0.0};   ///< the best distance after all trials
};

/// The seed of cell (condition, replicate): results do not depend on the order or the threads.
[[nodiscard]] std::uint64_t arm_cell_seed(std::uint64_t seed, int condition, int replicate);

/// Runs one cell: the target `experiment_target(damage, cell seed)`, then IT&E (on the map's
/// `target_repertoire`) and BO for `trials` trials each, without an early stop.
/// @returns the two rows, IT&E first
[[nodiscard]] std::vector<ArmCellRow> run_arm_cell(const io::MapFile& map,
                                                   const robots::arm::Damage& damage,
                                                   std::uint64_t cell_seed, int trials);

/// What `ArmExperiment::summarise` found.
struct ArmSummary {
  /// summary.json's object: conditions, replicates, ite_/bo_success_rate, _median_trials (a
  /// failure counts as trials + 1), _median_distance_m, trials, seed, map, out, code_version
  nlohmann::ordered_json json;
  int ite_successes{0};  ///< runs of IT&E that ended within 5 cm
  int bo_successes{0};
  std::size_t num_runs{0};  ///< runs per method (cells)
};

/// An arm experiment in its folder.
class ArmExperiment {
 public:
  /// Reads the map, then creates DIR (experiment.json, cells/) or checks that the experiment in
  /// DIR has the same trials, seed and map, and finds the cells already done.
  /// @throws ite::ConfigError "--map PATH: ..." when the map is not an arm map;
  ///         "--out DIR: holds an experiment with KEY = ..., this run has ..." when DIR holds
  ///         another experiment; ite::IoError when experiment.json is not JSON
  [[nodiscard]] static ArmExperiment open(const ArmExperimentOptions& options);

  ArmExperiment(ArmExperiment&&) noexcept;
  ArmExperiment& operator=(ArmExperiment&&) noexcept;
  ~ArmExperiment();

  [[nodiscard]] const ArmExperimentOptions& options() const;
  [[nodiscard]] const io::MapFile& map() const;
  [[nodiscard]] const std::vector<robots::arm::DamageCondition>& conditions() const;
  [[nodiscard]] std::size_t num_cells() const;    ///< conditions x replicates
  [[nodiscard]] std::size_t num_pending() const;  ///< the cells still to run

  /// Runs the pending cells on `threads` threads (0: all hardware threads), saving each in
  /// DIR/cells/ as it finishes (atomically). Results do not depend on `threads`.
  /// @param progress called after each cell, from the worker threads (serialised): cells done in
  ///        this call, cells this call runs
  /// @param stop checked before each cell: the call returns early once it is set (the cells
  ///        done are kept)
  void run(int threads, const std::function<void(std::size_t done, std::size_t total)>& progress = {},
           const std::atomic<bool>* stop = nullptr);

  /// Gathers every cell into raw.csv (in condition, replicate order), summary.csv (per
  /// condition: success rates, median trials to success — a failure counts as trials + 1 — and
  /// median final distances) and summary.json, written atomically.
  /// @throws ite::IoError when a cell is missing or malformed (naming its file)
  [[nodiscard]] ArmSummary summarise() const;

 private:
  struct Impl;
  explicit ArmExperiment(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ite::experiments
