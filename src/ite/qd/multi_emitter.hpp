#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/emitter.hpp"

namespace ite::qd {

/// How `MultiEmitter` shares a batch between its children.
enum class Allocation {
  /// every batch is split by fixed shares (largest remainder; ties to the lower index)
  kFixed,
  /// a bandit (Cully 2021, "Multi-Emitter MAP-Elites", GECCO; as pyribs' BanditScheduler): each
  /// batch goes, in `num_active` equal parts, to the children with the highest UCB1 value
  /// mean_reward + exploration * sqrt(2 ln N / n_k), where a child's reward for a part is the
  /// fraction of its offspring that entered the archive, n_k the parts it got and N all parts
  /// so far; a child never chosen comes first (lowest index first); ties go to the lower index
  kBandit,
};

/// Settings of `MultiEmitter`.
struct MultiEmitterConfig {
  Allocation allocation{Allocation::kFixed};
  /// kFixed: one non-negative weight per child, not all 0 (empty: equal shares)
  std::vector<double> shares;
  /// kBandit: children chosen per batch, >= 1 (at most the number of children)
  std::size_t num_active{1};
  double exploration{1.0};  ///< kBandit: the UCB1 exploration factor, finite, >= 0

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate(std::size_t num_children) const;
};

/// An emitter made of several (a scheduler): each `ask` shares the batch between the children,
/// asks each for its part (in child order) and concatenates; `tell_results` hands each child
/// the results of its own offspring. Random genomes come from the first child. Deterministic
/// for a seed: every draw comes from the caller's generator, in child order.
///
/// State: the bandit's counts and every child's own state.
class MultiEmitter final : public Emitter {
 public:
  /// @param children at least one; all with the same genome_dim
  /// @throws ite::ConfigError when the config is invalid; std::invalid_argument when a child is
  ///         null or the genome sizes differ
  MultiEmitter(MultiEmitterConfig config, std::vector<std::unique_ptr<Emitter>> children);

  [[nodiscard]] const MultiEmitterConfig& config() const { return config_; }

  [[nodiscard]] std::size_t genome_dim() const override { return children_.front()->genome_dim(); }

  [[nodiscard]] std::size_t num_children() const { return children_.size(); }

  [[nodiscard]] const Emitter& child(std::size_t k) const { return *children_.at(k); }

  /// First child's random genome.
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// @returns the parts of a batch of `batch_size` for the next ask (one per child; 0: not
  ///          asked), without drawing anything
  [[nodiscard]] std::vector<std::size_t> allocate(std::size_t batch_size) const;

  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) override;

  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) override;

  [[nodiscard]] std::string state() const override;

  void restore_state(const std::string& text) override;

  /// @returns per child: parts received so far (kBandit) / offspring added (kBandit)
  [[nodiscard]] const std::vector<std::uint64_t>& num_pulls() const { return pulls_; }

  [[nodiscard]] const std::vector<double>& total_reward() const { return reward_; }

 private:
  MultiEmitterConfig config_;
  std::vector<std::unique_ptr<Emitter>> children_;
  std::vector<std::uint64_t> pulls_;
  std::vector<double> reward_;
  std::optional<std::vector<std::size_t>> pending_;  // the parts of the last ask, until told
};

/// @returns "fixed" or "bandit"
[[nodiscard]] const char* to_string(Allocation allocation);

}  // namespace ite::qd
