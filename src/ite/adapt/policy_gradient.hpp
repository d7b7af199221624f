#pragma once

#include <optional>
#include <vector>

#include "ite/adapt/adapter.hpp"
#include "ite/core/rng.hpp"

namespace ite::adapt {

/// PolicyGradient's parameters (Kohl & Stone 2004, in [0, 1] parameter units).
struct PolicyGradientConfig {
  int max_trials{20};                  ///< the fixed trial budget; ≥ 1
  double epsilon{0.05};                ///< ε, the perturbation of each parameter; in (0, 1]
  double step_size{0.1};               ///< η, the length of each policy step; finite, > 0
  int num_policies_per_iteration{15};  ///< t, perturbed policies evaluated per step; ≥ 2

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// The "policy gradient in the controller space" knock-out of Cully et al. 2015 (Extended Data
/// Fig. 2): Kohl & Stone's (2004) finite-difference policy gradient over the D = 36 controller
/// parameters, from a start policy π (e.g. the reference tripod gait).
///
/// Each iteration draws t policies Rₖ = clip(π + ε δₖ, 0, 1), every δₖⱼ uniform in {−1, 0, +1}
/// (one `Rng::uniform_int(3)` per parameter, drawn when the iteration starts), and evaluates them
/// (one trial each). Then, per parameter j, with Avg₊ⱼ, Avg₀ⱼ, Avg₋ⱼ the mean score of the
/// policies whose δⱼ was +1, 0, −1:
///   Aⱼ = 0 if Avg₀ⱼ > Avg₊ⱼ and Avg₀ⱼ > Avg₋ⱼ, else Aⱼ = Avg₊ⱼ − Avg₋ⱼ
/// (Aⱼ = 0 also when the +1 or the −1 group is empty; a missing 0 group does not veto), and the
/// policy steps π ← clip(π + η A/‖A‖, 0, 1) (no step if A = 0). π itself is never evaluated; the
/// best tested is the best perturbed policy. A last, incomplete iteration (budget not a multiple
/// of t) only evaluates. Fixed budget: max_trials trials, no early stop. Proposals have
/// kNoEntry, an empty descriptor and NaN model fields.
class PolicyGradient final : public Adapter {
 public:
  /// @param config validated here
  /// @param start_policy π₀, size D ≥ 1, values in [0, 1]
  /// @param rng the perturbations' stream
  /// @throws ite::ConfigError if `config` is invalid
  /// @throws std::invalid_argument if `start_policy` is empty or has a value outside [0, 1]
  PolicyGradient(const PolicyGradientConfig& config, std::vector<double> start_policy, Rng rng);

  [[nodiscard]] Proposal propose() override;

  void observe(double value) override;

  /// @returns true after max_trials trials
  [[nodiscard]] bool should_stop() const override;

  [[nodiscard]] const AdaptationResult& result() const override { return result_; }

  [[nodiscard]] int num_trials() const override { return static_cast<int>(result_.trace.size()); }

  [[nodiscard]] int budget() const override { return config_.max_trials; }

  /// @returns the current policy π (after the completed iterations)
  [[nodiscard]] const std::vector<double>& policy() const { return policy_; }

  /// @returns the number of completed iterations (policy steps taken or vetoed)
  [[nodiscard]] int num_iterations() const { return num_iterations_; }

  [[nodiscard]] const PolicyGradientConfig& config() const { return config_; }

 private:
  void start_iteration();
  void finish_iteration();

  PolicyGradientConfig config_;
  std::vector<double> policy_;
  Rng rng_;
  int num_iterations_{0};
  std::vector<std::vector<int>> signs_;  // t × D perturbation signs of this iteration
  std::vector<double> scores_;           // observed scores of this iteration
  std::optional<Proposal> pending_;
  AdaptationResult result_;
};

}  // namespace ite::adapt
