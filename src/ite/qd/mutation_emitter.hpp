#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "ite/qd/emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::qd {

/// The base of the emitters that vary elites of the archive (sampled, polynomial, iso_line):
/// it owns the parent selection and the one `ask()` loop, and the subclass says how many parents
/// an offspring has and how it is made from them (`vary_parents`).
///
/// Per offspring, `ask()` draws the parents in order with the selection (`ParentSelection::pick`,
/// uniform: one `uniform_int` draw each), credits the first one (curiosity), then calls
/// `vary_parents`, so the random stream is: parents, then the variation's own draws.
class MutationEmitter : public Emitter {
 public:
  [[nodiscard]] std::size_t genome_dim() const final { return genome_dim_; }

  /// Each gene `uniform01()` (the search space [0, 1]^genome_dim); subclasses may restrict it.
  [[nodiscard]] std::vector<double> random_genome(Rng& rng) const override;

  /// @throws std::invalid_argument when the archive is empty or holds genomes of another size
  [[nodiscard]] std::vector<std::vector<double>> ask(const Archive& archive,
                                                     Rng& rng,
                                                     std::size_t batch_size) final;

  /// Credits the parents (curiosity selection); nothing with uniform selection.
  void tell_results(const std::vector<std::vector<double>>& genomes,
                    std::span<const TellInfo> results) final;

  /// @returns the curiosity scores ("" with uniform selection)
  [[nodiscard]] std::string state() const final { return selection_.state(); }

  void restore_state(const std::string& text) final { selection_.restore_state(text); }

 protected:
  /// @param genome_dim the genes, >= 1 (checked by the subclass's config)
  /// @param selector the parent selection
  /// @param num_parents per offspring, >= 1
  /// @param name the class, for messages ("SampledEmitter")
  MutationEmitter(std::size_t genome_dim,
                  const SelectorConfig& selector,
                  std::size_t num_parents,
                  std::string name);

  /// One offspring of `parents` (`num_parents` genomes of `genome_dim()` genes, in draw order).
  [[nodiscard]] virtual std::vector<double> vary_parents(
      std::span<const std::span<const double>> parents, Rng& rng) const = 0;

 private:
  std::size_t genome_dim_;
  std::size_t num_parents_;
  std::string ask_name_;  ///< "NAME::ask"
  ParentSelection selection_;
};

}  // namespace ite::qd
