#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/core/rng.hpp"

namespace ite::qd {

/// Settings of `CmaEs`. The strategy parameters (weights, c_sigma, d_sigma, c_c, c_1, c_mu) are
/// not settings: they are the defaults of Hansen's tutorial ("The CMA Evolution Strategy: A
/// Tutorial", 2016, Table 1, with positive recombination weights only: the classic
/// (mu/mu_w, lambda)-CMA-ES, no active update).
struct CmaEsConfig {
  std::size_t dim{1};  ///< search-space dimension n, >= 1
  /// offspring per generation; 0: the default 4 + floor(3 ln n)
  std::size_t lambda{0};
  double sigma0{0.3};  ///< initial step size (Hansen's sigma^(0)), finite, > 0
  // stopping criteria (Hansen's names; `stop_reason()`); 0 switches one off
  double tol_x{1e-12};         ///< TolX: every sigma * sqrt(C_ii) and sigma * |p_c,i| below
  double tol_fun{1e-12};       ///< TolFun: range of recent objective values below
  double max_condition{1e14};  ///< ConditionCov: condition number of C above
  /// NoImprovement: the best objective value did not improve for this many generations;
  /// 0: 120 + 30 n / lambda (Hansen's stagnation window)
  std::size_t stall_generations{0};

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// Why `CmaEs` stops (see `CmaEsConfig`).
enum class CmaEsStop {
  kTolX,           ///< the distribution is narrower than tol_x
  kTolFun,         ///< objective values flat within tol_fun (over 10 + 30 n / lambda generations)
  kConditionCov,   ///< C too ill-conditioned
  kNoEffectCoord,  ///< adding 0.2 sigma sqrt(C_ii) to a mean coordinate does not change it
  kNoImprovement,  ///< no better objective value for stall_generations generations
  kNumerical,      ///< C lost positive definiteness or a value is not finite
};

/// @returns "tol_x", "tol_fun", ... for messages and logs
[[nodiscard]] const char* to_string(CmaEsStop stop);

/// The (mu/mu_w, lambda)-CMA-ES (Hansen & Ostermeier 2001; Hansen's 2016 tutorial), as ask/tell.
/// Samples x_k = m + sigma B D z_k, z_k ~ N(0, I) from the caller's `Rng` (n `normal()` draws
/// per sample, in coordinate order). `tell()` takes the parents ranked best first (any number
/// >= 1: the standard update passes the mu = floor(lambda / 2) best of lambda; CMA-ME passes
/// the offspring that entered the archive) and updates m, p_sigma, sigma, p_c and C with
/// the tutorial's equations; the eigendecomposition C = B D^2 B^T (Eigen's
/// SelfAdjointEigenSolver) is refreshed when more than lambda / (c_1 + c_mu) / n / 10
/// generations have passed since the last one.
///
/// The whole state (mean, sigma, C, B, D, paths, counters and the stopping histories) has an
/// exact text form: an object given `state()` of another with the same config continues with
/// bit-identical samples.
class CmaEs {
 public:
  /// @param config validated here
  /// @param mean the initial mean, size config.dim
  /// @throws ite::ConfigError when the config is invalid; std::invalid_argument when the mean
  ///         has the wrong size or is not finite
  CmaEs(CmaEsConfig config, const Eigen::Ref<const Eigen::VectorXd>& mean);

  /// Starts again from `mean`, with sigma0, C = I, zero paths and fresh counters.
  /// @throws std::invalid_argument when the mean has the wrong size or is not finite
  void reset(const Eigen::Ref<const Eigen::VectorXd>& mean);

  [[nodiscard]] const CmaEsConfig& config() const { return config_; }

  [[nodiscard]] std::size_t dim() const { return config_.dim; }

  /// @returns the offspring per generation (config or default)
  [[nodiscard]] std::size_t lambda() const { return lambda_; }

  /// @returns the default number of parents, floor(lambda / 2)
  [[nodiscard]] std::size_t mu() const { return lambda_ / 2; }

  /// One sample m + sigma B D z (n `normal()` draws).
  [[nodiscard]] Eigen::VectorXd sample(Rng& rng) const;

  /// @returns lambda samples (`sample()` lambda times)
  [[nodiscard]] std::vector<Eigen::VectorXd> ask(Rng& rng) const;

  /// Updates the distribution from the parents of one generation, best first.
  /// @param parents at least one point (samples, possibly repaired), size dim() each
  /// @param values the objective value of each parent (lower is better), for the TolFun and
  ///        NoImprovement criteria; empty when there is no objective (those criteria then
  ///        ignore the generation)
  /// @throws std::invalid_argument when the counts or sizes are wrong or a value is not finite
  void tell(const std::vector<Eigen::VectorXd>& parents, std::span<const double> values = {});

  /// The standard generation: ranks `samples` by `values` (lower first, ties by index) and
  /// tells the mu best.
  /// @param samples lambda points from `ask()`
  /// @param values one objective value per sample
  void tell_ranked(const std::vector<Eigen::VectorXd>& samples, std::span<const double> values);

  /// @returns the first criterion that holds, or nullopt (checked in the order of `CmaEsStop`)
  [[nodiscard]] std::optional<CmaEsStop> stop_reason() const;

  [[nodiscard]] const Eigen::VectorXd& mean() const { return mean_; }

  [[nodiscard]] double sigma() const { return sigma_; }

  [[nodiscard]] const Eigen::MatrixXd& covariance() const { return C_; }

  /// @returns max(D)^2 / min(D)^2 of the last eigendecomposition
  [[nodiscard]] double condition_number() const;

  [[nodiscard]] std::uint64_t num_generations() const { return generation_; }

  /// @returns the best objective value told since the last reset (+inf before any)
  [[nodiscard]] double best_value() const { return best_value_; }

  /// @returns the whole state as text (exact; see the class comment)
  [[nodiscard]] std::string state() const;

  /// Replaces the state by `state()` of a CmaEs with the same dim and lambda. All or nothing.
  /// @throws std::invalid_argument when the text is malformed or of another dimension
  void restore_state(const std::string& text);

 private:
  struct Weights {
    std::vector<double> w;
    double mu_eff{0.0};
    double c_sigma{0.0};
    double d_sigma{0.0};
    double c_c{0.0};
    double c_1{0.0};
    double c_mu{0.0};
  };

  /// the tutorial's strategy parameters for k parents (k = mu: the defaults exactly; other k:
  /// w'_i = ln(k + 1/2) - ln i)
  [[nodiscard]] Weights weights(std::size_t k) const;

  void update_eigen();

  [[nodiscard]] std::size_t tol_fun_window() const;

  [[nodiscard]] std::size_t stall_window() const;

  CmaEsConfig config_;
  std::size_t lambda_{0};
  double expected_norm_{0.0};  // E||N(0, I)||
  // the state
  Eigen::VectorXd mean_;
  double sigma_{0.0};
  Eigen::MatrixXd C_;
  Eigen::MatrixXd B_;
  Eigen::VectorXd D_;
  Eigen::VectorXd p_sigma_;
  Eigen::VectorXd p_c_;
  std::uint64_t generation_{0};
  std::uint64_t eigen_generation_{0};
  double best_value_{0.0};
  std::uint64_t best_generation_{0};
  bool numerical_failure_{false};
  std::vector<double> recent_best_;   // best value of each of the last generations told values
  std::vector<double> last_values_;   // the values of the last generation
};

}  // namespace ite::qd
