#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ite/adapt/adapter.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/core/rng.hpp"

namespace ite::adapt {

/// RandomSearch's parameters.
struct RandomSearchConfig {
  int max_trials{20};  ///< the fixed trial budget; ≥ 1

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// The "map + random search" knock-out of Cully et al. 2015 (Extended Data Fig. 2): the map
/// defines the search space, but there is no model and no prior. Each trial tests an entry drawn
/// uniformly among those not tested yet (a lazily drawn Fisher–Yates permutation: trial k swaps
/// entry k with a uniform one of k..n−1, one `Rng::uniform_int` per trial), so no entry is
/// tested twice. Fixed budget, no early stop: it stops after min(max_trials, num_entries)
/// trials. Proposals carry the entry's map fitness as `prior`; mean, stddev and ucb are NaN.
/// The repertoire is borrowed and must outlive the adapter.
class RandomSearch final : public Adapter {
 public:
  /// @param repertoire the search space (borrowed)
  /// @param config validated here
  /// @param rng the adapter's own stream (e.g. `Rng::derive(seed, replicate)`)
  /// @throws ite::ConfigError if `config` is invalid
  RandomSearch(const Repertoire& repertoire, const RandomSearchConfig& config, Rng rng);

  RandomSearch(const Repertoire&& repertoire, const RandomSearchConfig& config, Rng rng) = delete;

  [[nodiscard]] Proposal propose() override;

  void observe(double value) override;

  /// @returns true after min(max_trials, num_entries) trials
  [[nodiscard]] bool should_stop() const override;

  [[nodiscard]] const AdaptationResult& result() const override { return result_; }

  [[nodiscard]] int num_trials() const override { return static_cast<int>(result_.trace.size()); }

  /// @returns min(max_trials, num_entries), the number of trials it runs
  [[nodiscard]] int budget() const override;

 private:
  const Repertoire* repertoire_;
  RandomSearchConfig config_;
  Rng rng_;
  std::vector<std::int64_t> order_;  // entries; the first num_trials() are the tested ones
  std::optional<Proposal> pending_;
  AdaptationResult result_;
};

}  // namespace ite::adapt
