#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "ite/adapt/adapter.hpp"
#include "ite/core/rng.hpp"
#include "ite/gp/gaussian_process.hpp"
#include "ite/gp/kernel.hpp"

namespace ite::adapt {

/// BoParams' parameters.
struct BoParamsConfig {
  int genome_dim{36};            ///< D, the controller's parameters, each in [0, 1]; ≥ 1
  int max_trials{20};            ///< the fixed trial budget; ≥ 1
  double ucb_kappa{0.05};        ///< κ, as M-BOA; finite, ≥ 0
  double noise_variance{0.001};  ///< σ_n², as M-BOA; finite, > 0
  /// Matérn 5/2 with ℓ = 1 (parameter units): two random controllers of [0,1]^36 are about
  /// √(36/6) ≈ 2.4 apart, so M-BOA's ℓ = 0.4 would leave almost no correlation between trials;
  /// ℓ = 1 keeps k ≈ 0.1 σ_f² at that distance and ≈ 0.96 σ_f² one 0.1 step away.
  gp::Kernel kernel{gp::Matern52{.length_scale = 1.0, .signal_variance = 1.0}};
  /// the constant prior mean (no map); finite. 0 for the hexapod: an unknown controller is
  /// expected not to walk, so every walking gait observed is above the prior and UCB refines
  /// around it (a prior above all observations would make UCB only explore)
  double prior_mean{0.0};
  /// inner optimiser: uniform random candidates in [0,1]^D per proposal; ≥ 1
  int num_random_candidates{1000};
  /// inner optimiser: candidates around the best observed controller, each coordinate perturbed
  /// by N(0, local_stddev²) and clipped to [0, 1]; ≥ 0 (none before the first observation)
  int num_local_candidates{1000};
  double local_stddev{0.1};          ///< > 0, finite
  double refine_initial_step{0.05};  ///< first coordinate step of the refinement; in (0, 1]
  int refine_num_steps{3};    ///< step sizes tried: initial, /2, /4, ...; ≥ 0 (0: no refinement)
  int refine_max_sweeps{20};  ///< moves per step size at most; ≥ 1
  /// When set, a stop rule (as `MboaConfig::stop_value`): stop once best observed ≥ this value
  /// (performance units; finite). Unset (the default, the paper's knock-out): a fixed budget.
  /// The arm uses −0.05: within 5 cm of the target (docs/arm.md).
  std::optional<double> stop_value{};

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// The "Bayesian optimisation in the controller space" knock-out of Cully et al. 2015 (Extended
/// Data Fig. 2; Lizotte et al. 2007, Calandra et al. 2014): GP-UCB directly over the D = 36
/// controller parameters in [0, 1]^D, no map. The GP (gp::GaussianProcess) has the constant
/// prior mean `prior_mean`, the configured kernel and noise; no hyper-parameter fitting.
///
/// Inner optimiser (maximises μ + κσ over [0, 1]^D, deterministic given `rng`):
///  1. candidates: `num_random_candidates` uniform points, then `num_local_candidates` points
///     around the best observed controller (Gaussian perturbation, clipped); all scored with one
///     batched `predict_all`; the best (lowest index on ties) is the start;
///  2. coordinate refinement: with step h = refine_initial_step, score the 2D neighbours x ± h eᵢ
///     (clipped to [0, 1]) in one batch and move to the best one while it improves the UCB
///     strictly (at most refine_max_sweeps moves), then halve h; refine_num_steps step sizes.
/// Before the first observation the UCB is flat, so the first trial is the first uniform
/// candidate (or `start` when given). Proposals are always in [0, 1]^D. Fixed budget: runs
/// max_trials trials, no early stop (unless `stop_value` is set: then it stops once best
/// observed ≥ stop_value, the trace's stop_threshold is stop_value, and `propose()` may still be
/// called until max_trials, as M-BOA's). `entry_index`/`cell_index` are kNoEntry, `descriptor`
/// is empty, `prior` is prior_mean; the trace's max_mean (and without stop_value its
/// stop_threshold) are NaN.
class BoParams final : public Adapter {
 public:
  /// @param config validated here
  /// @param rng the optimiser's stream
  /// @param start optional first controller to test (e.g. the reference gait), size D, in [0, 1]
  /// @throws ite::ConfigError if `config` is invalid
  /// @throws std::invalid_argument if `start` has the wrong size or a value outside [0, 1]
  BoParams(const BoParamsConfig& config,
           Rng rng,
           std::optional<std::vector<double>> start = std::nullopt);

  [[nodiscard]] Proposal propose() override;

  void observe(double value) override;

  /// @returns true after max_trials trials, or once best observed ≥ stop_value (when set)
  [[nodiscard]] bool should_stop() const override;

  [[nodiscard]] const AdaptationResult& result() const override { return result_; }

  [[nodiscard]] int num_trials() const override { return static_cast<int>(result_.trace.size()); }

  [[nodiscard]] int budget() const override { return config_.max_trials; }

  [[nodiscard]] const gp::GaussianProcess& gp() const { return gp_; }

  [[nodiscard]] const BoParamsConfig& config() const { return config_; }

 private:
  // scores rows of `points` by UCB; returns the best row (lowest index on ties) and its value
  [[nodiscard]] std::pair<Eigen::Index, double> best_ucb(const Eigen::MatrixXd& points);

  BoParamsConfig config_;
  Rng rng_;
  std::optional<std::vector<double>> start_;
  gp::GaussianProcess gp_;
  std::optional<Proposal> pending_;
  AdaptationResult result_;
  Eigen::VectorXd mean_work_;  // predict_all outputs
  Eigen::VectorXd variance_work_;
};

}  // namespace ite::adapt
