#pragma once

// The plans of the paper's hexapod adaptation experiments (Cully et al. 2015: Fig. 3, Extended
// Data Figs. 2, 3 and 4; ITE_SPEC.md "Damage and environments" and "What the paper reports"):
// which conditions, methods, replicates, trial budgets and checkpoints each runs, the cells
// (one adaptation each) and their seeds. No robot and no engine: plain data.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ite::experiments {

/// One damage condition of the hexapod (and the slope it walks on).
struct Condition {
  std::string name;                  ///< short key (raw.csv, --only): "C2", "leg3", "leg3@+10"
  std::string label;                 ///< for people: "C2: leg 5 shortened by half"
  std::vector<std::string> damages;  ///< in the hexapod's damage grammar ("missing:3")
  double slope_deg{0.0};
};

/// What an experiment runs: conditions x methods x maps x replicates adaptations.
struct Plan {
  std::string name;   ///< damage | knockouts | slopes | descriptors
  std::string scale;  ///< small | paper
  std::vector<Condition> conditions;
  std::vector<std::string> methods;  ///< run::Method names (descriptors: descriptor names)
  int replicates{1};
  int budget{20};       ///< trials per adaptation
  bool use_stop{true};  ///< M-BOA stops at its criterion (else every method runs the budget)
  std::vector<int> checkpoints;  ///< report the performance after this many trials
  /// descriptors: the "methods" are descriptors, each adapted with M-BOA over its own map
  bool methods_are_descriptors{false};
  std::uint64_t map_evaluations{0};  ///< descriptors: each map's budget
  std::string baseline{"ite"};       ///< the method the others are tested against
};

/// The names `make_plan` knows, in the CLI's order.
[[nodiscard]] std::vector<std::string> experiment_names();

/// The plan of experiment `name` at `scale`:
/// - damage (Fig. 3): C1 intact, C2 leg 5 shortened by half, C3 leg 2 unpowered, the six leg
///   removals (C4 = leg 3), C5 legs 1 and 4 removed, C6 leg 0 repaired; IT&E with its stop
///   rule, 20 trials; 10 replicates (paper) or 3 (small);
/// - knockouts (ED Fig. 2): the six leg removals; ite, random, bo-noprior, bo-params,
///   policy-gradient for 150 trials each (no stop), reported after 17 and 150; 10 or 1
///   replicates;
/// - slopes (ED Fig. 3): intact and each leg removed on -20..+20 degrees (every 5 degrees at
///   paper scale, every 10 at small); IT&E, 20 trials with its stop rule; 10 or 1 replicates;
/// - descriptors (ED Fig. 4): the six leg removals, IT&E over a map of each of 12 behaviour
///   descriptors (duty the baseline), 150 trials without stop, reported after 17 and 150; maps
///   of 200,000 (paper) or 600 (small) evaluations; 10 or 1 replicates.
/// @param scale "small" or "paper"
/// @throws ite::ConfigError "ite experiment NAME: unknown experiment"; "--scale 'S': expected
///         'small' or 'paper'"
[[nodiscard]] Plan make_plan(const std::string& name, const std::string& scale);

/// Keeps only the conditions named in `only` (in the plan's order); empty: all.
/// @throws ite::ConfigError "--only KEY: not a condition of NAME (expected one of ...)"
void select_conditions(Plan& plan, const std::vector<std::string>& only);

/// Keeps only `methods` (in the order given); empty: all.
/// @throws ite::ConfigError "--method M: not a method of ite experiment NAME"
void select_methods(Plan& plan, const std::vector<std::string>& methods);

/// One adaptation of the plan.
struct Cell {
  std::size_t condition{0};  ///< index into plan.conditions
  std::size_t method{0};     ///< index into plan.methods
  std::size_t map_index{0};  ///< which map (descriptors: the method's own)
  int replicate{0};
};

/// Every cell of the plan on `num_maps` maps, in plan order (condition, method, map,
/// replicate); with methods_are_descriptors each method adapts with its own map only (map m).
[[nodiscard]] std::vector<Cell> plan_cells(const Plan& plan, std::size_t num_maps);

/// The seed of the adaptation at `index` in `plan_cells`: its own stream of the experiment's
/// seed, so a cell gives the same adaptation whatever ran before or beside it.
[[nodiscard]] std::uint64_t cell_seed(std::uint64_t seed, std::size_t index);

/// "condition|method|map|replicate": a cell's identity in raw.csv
[[nodiscard]] std::string cell_key(const std::string& condition, const std::string& method,
                                   std::size_t map_index, int replicate);

}  // namespace ite::experiments
