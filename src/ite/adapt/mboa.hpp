#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ite/adapt/adapter.hpp"
#include "ite/adapt/posterior.hpp"
#include "ite/adapt/repertoire.hpp"
#include "ite/gp/kernel.hpp"

namespace ite::adapt {

/// M-BOA's parameters; the defaults are Cully et al. 2015 (Methods, "M-BOA").
struct MboaConfig {
  double ucb_kappa{0.05};  ///< κ in UCB = μ + κσ; finite, ≥ 0
  double stop_ratio{0.9};  ///< stop when best observed ≥ ratio · max μ; in (0, 1]
  int max_trials{20};      ///< the trial budget; ≥ 1
  /// σ_n², the observation noise (squared performance units); finite and > 0, because M-BOA can
  /// test the same entry twice and without noise a repeat makes K singular
  double noise_variance{0.001};
  /// Matérn 5/2 with ℓ = 0.4 (descriptor units) and σ_f² = 1; no hyper-parameter fitting
  gp::Kernel kernel{gp::Matern52{.length_scale = 0.4, .signal_variance = 1.0}};
  /// When set, replaces the ratio rule by an absolute one: stop when best observed ≥ this value
  /// (performance units; finite). The arm uses −0.05: within 5 cm of the target (docs/arm.md).
  std::optional<double> stop_value{};

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;

  /// @returns the GP part (kernel and noise)
  [[nodiscard]] gp::GaussianProcessConfig gp_config() const {
    return {.kernel = kernel, .noise_variance = noise_variance};
  }
};

/// One observed trial of an M-BOA session, as saved.
struct MboaObservation {
  std::int64_t entry_index{0};  ///< the tested repertoire entry
  std::int64_t cell_index{0};   ///< its map cell (a consistency check on resume)
  double value{0.0};            ///< what the robot did
};

/// The serialisable state of an M-BOA session: everything needed to resume it after an
/// interruption. The posterior is a deterministic function of the observations, so replaying
/// them on the same repertoire with the same config reproduces the same next proposal, bit for
/// bit (a pending, unobserved proposal is not saved: `propose()` gives it again).
///
/// JSON form (`to_json`), all keys required, no others allowed:
/// ```
/// {"format": "ite.mboa_state", "format_version": 1,
///  "config": {"ucb_kappa": 0.05, "stop_ratio": 0.9, "max_trials": 20, "noise_variance": 0.001,
///             "kernel": {"type": "matern52", "length_scale": 0.4, "signal_variance": 1.0}},
///             (plus "stop_value": -0.05 only when `MboaConfig::stop_value` is set)
///  "repertoire": {"num_entries": 15625, "fingerprint": "0123456789abcdef"},
///  "observations": [{"entry_index": 3, "cell_index": 77, "value": 1.23}, ...]}
/// ```
/// `kernel.type` is "matern52" or "squared_exponential"; numbers are written with the shortest
/// text that reads back as the same double; the fingerprint is `Repertoire::fingerprint()` as 16
/// lower-case hex digits.
struct MboaState {
  /// The state format version this build writes and reads.
  static constexpr int kFormatVersion = 1;

  MboaConfig config;
  std::int64_t num_entries{0};              ///< of the repertoire the session ran on
  std::uint64_t repertoire_fingerprint{0};  ///< its `Repertoire::fingerprint()`
  std::vector<MboaObservation> observations;

  /// @returns the JSON text (see above), one line
  [[nodiscard]] std::string to_json() const;

  /// Parses the JSON form. Checks the structure and `config.validate()`; whether the state fits
  /// a repertoire is checked by `Mboa`'s restoring constructor.
  /// @param text the JSON text
  /// @returns the state
  /// @throws ite::IoError if the text is not JSON or a field is missing, unknown, of the wrong
  ///         type or out of range (the message names the field, e.g. "observations[3].value")
  /// @throws ite::ConfigError if the config is invalid (naming the field)
  [[nodiscard]] static MboaState from_json(std::string_view text);
};

/// Writes `state.to_json()` to `path` atomically (ite::write_file_atomically).
/// @throws ite::IoError naming the path
void save_state(const std::filesystem::path& path, const MboaState& state);

/// Reads a state written by `save_state`.
/// @throws ite::IoError naming the path when it cannot be read or is malformed
/// @throws ite::ConfigError (naming the path) when its config is invalid
[[nodiscard]] MboaState load_state(const std::filesystem::path& path);

/// M-BOA, the Map-based Bayesian Optimisation Algorithm (Cully et al. 2015, Methods), as an
/// ask/tell adapter over the entries of a Repertoire.
///
/// A GP with the entries' priors (the map's fitness) as prior mean models the damaged robot: it
/// models y − P, so with no data μ = P and σ² = σ_f² everywhere. Each `propose()` picks the entry
/// maximising μ + κσ over **all** entries (`ucb_argmax`; ties → lowest index), so the first
/// trial is the best map entry; `observe()` adds the result to the posterior, which is kept for
/// every entry incrementally (`CandidatePosterior`: 15,625 new kernel values and O(n_entries ·
/// n_trials) work per trial, no per-proposal prediction). The session stops (`should_stop()`)
/// once best observed ≥ stop_ratio · max μ (over all entries, after the last observation) — or,
/// when `stop_value` is set, once best observed ≥ stop_value — or after max_trials trials.
/// `result().best()` is the best tested entry.
///
/// Repeats: if the UCB argmax is an entry already tested, it is proposed and tested again; each
/// observation is an independent noisy measurement (two observations y₁, y₂ at one entry act
/// like one of their mean with noise σ_n²/2), and the best tested is the single highest
/// observation. `propose()` may be called after the stop criterion is met (to keep searching, as
/// a fixed-budget comparison does) until max_trials trials are done.
///
/// The repertoire is borrowed: it must outlive the Mboa. Not synchronised.
class Mboa final : public Adapter {
 public:
  /// @param repertoire the search space and priors (borrowed)
  /// @param config validated here
  /// @throws ite::ConfigError if `config` is invalid
  explicit Mboa(const Repertoire& repertoire, const MboaConfig& config = {});

  /// A temporary repertoire would dangle.
  explicit Mboa(const Repertoire&& repertoire, const MboaConfig& config = {}) = delete;

  /// Resumes a session: a new Mboa with `state.config` on which `state.observations` are
  /// replayed in order (as `propose_entry` + `observe`), so the trace, the posterior and the
  /// next proposal are those of the interrupted session.
  /// @param repertoire the repertoire the session ran on (borrowed)
  /// @param state a saved state
  /// @returns the resumed session
  /// @throws ite::ConfigError if the config is invalid, `num_entries` or the fingerprint differ
  ///         from the repertoire's, there are more observations than max_trials, or an
  ///         observation's entry is out of range or its cell index is not the entry's (the
  ///         message names the field)
  /// @throws ite::NumericalError if replaying breaks positive definiteness (as `observe`)
  [[nodiscard]] static Mboa restore(const Repertoire& repertoire, const MboaState& state);

  static Mboa restore(const Repertoire&& repertoire, const MboaState& state) = delete;

  /// @returns the UCB argmax over all entries, with its μ, σ and μ + κσ
  /// @throws std::invalid_argument if a proposal is waiting for its observation or max_trials
  ///         trials are done
  [[nodiscard]] Proposal propose() override;

  /// Proposes a chosen entry instead of the UCB argmax (e.g. BoNoPrior's random first trial, or
  /// testing a known gait first). Same protocol as `propose()`.
  /// @param entry_index in [0, num_entries)
  /// @returns the proposal, with the entry's current μ, σ and UCB
  /// @throws std::invalid_argument as `propose()`, or if the index is out of range
  [[nodiscard]] Proposal propose_entry(std::int64_t entry_index);

  /// Adds the observation of the last proposal to the posterior, records the trial and
  /// evaluates the stop test.
  /// @param value the measured performance (m for the hexapod), finite
  /// @throws std::invalid_argument if no proposal is waiting or `value` is not finite
  /// @throws ite::NumericalError if the GP update fails (then nothing changes and the proposal
  ///         is still waiting)
  void observe(double value) override;

  /// @returns true once the stop criterion held after the last observation, or max_trials
  ///          trials are done
  [[nodiscard]] bool should_stop() const override;

  [[nodiscard]] const AdaptationResult& result() const override { return result_; }

  [[nodiscard]] int num_trials() const override { return static_cast<int>(result_.trace.size()); }

  [[nodiscard]] int budget() const override { return config_.max_trials; }

  /// @returns the state to save for resuming (config, repertoire identity, observations)
  [[nodiscard]] MboaState state() const;

  /// @returns size num_entries: the posterior mean μ of every entry
  [[nodiscard]] const Eigen::VectorXd& mean() const { return posterior_.mean(); }

  /// @returns size num_entries: the posterior variance σ² ≥ 0 of every entry (a copy)
  [[nodiscard]] Eigen::VectorXd variance() const { return posterior_.variance(); }

  [[nodiscard]] const CandidatePosterior& posterior() const { return posterior_; }

  [[nodiscard]] const MboaConfig& config() const { return config_; }

  [[nodiscard]] const Repertoire& repertoire() const { return *repertoire_; }

  /// @returns true if a proposal is waiting for its observation
  [[nodiscard]] bool has_pending_proposal() const { return pending_.has_value(); }

 private:
  [[nodiscard]] Proposal make_proposal(std::int64_t entry_index, double ucb) const;

  const Repertoire* repertoire_;
  MboaConfig config_;
  CandidatePosterior posterior_;
  std::optional<Proposal> pending_;
  AdaptationResult result_;
};

}  // namespace ite::adapt
