#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/emitter.hpp"

namespace ite::qd {

/// How a mutation emitter (sampled, polynomial, iso_line) picks its parents.
enum class ParentSelector {
  kUniform,    ///< uniform among the filled cells (MAP-Elites; the default)
  kCuriosity,  ///< by curiosity score (Cully & Demiris 2018, "Quality and Diversity
               ///< Optimization: A Unifying Modular Framework", IEEE TEVC, Sec. IV-B)
};

/// Parent selection settings. Curiosity: every cell carries a score; when an offspring enters
/// the archive (new cell or improvement) its parent's cell gains `reward`, otherwise it loses
/// `penalty`. A new elite (in an empty cell or replacing one) starts at 0: the score is reset
/// first, then the parent is credited, so an offspring that replaces its own parent starts at
/// +reward. Scores belong to cells. A parent is the most curious of `tournament_size` elites
/// drawn uniformly (the first drawn wins ties); a tournament keeps the selection defined with
/// negative scores and needs no normalisation.
struct SelectorConfig {
  ParentSelector kind{ParentSelector::kUniform};
  std::size_t tournament_size{2};  ///< curiosity: candidates per parent, >= 1
  double reward{1.0};              ///< curiosity: added to the parent's score, finite
  double penalty{0.5};             ///< curiosity: subtracted when the offspring is rejected

  /// @throws ite::ConfigError naming the field, its value and the expectation
  void validate() const;
};

/// The parent selection of one emitter: picks parents for a batch and, with curiosity, keeps
/// the scores (its state). With kUniform, `pick()` draws exactly as `ParentSampler::sample`
/// (one `uniform_int(num_elites)`), so emitters keep their offspring byte for byte.
class ParentSelection {
 public:
  /// @throws ite::ConfigError when the config is invalid
  explicit ParentSelection(SelectorConfig config);

  [[nodiscard]] const SelectorConfig& config() const { return config_; }

  /// Starts a batch: a snapshot of the archive's filled cells (which must not change until
  /// `tell()`); forgets the parents of an untold batch.
  /// @throws std::invalid_argument when the archive is empty
  void begin(const Archive& archive);

  /// @returns a parent (uniform: one `uniform_int` draw; curiosity: tournament_size draws)
  /// @throws std::invalid_argument before `begin()`
  [[nodiscard]] const Elite& pick(Rng& rng);

  /// Marks the parent of offspring k as the last `pick()`; an emitter that picks several
  /// parents per offspring calls it once per offspring (curiosity credits that parent).
  void credit_last_pick();

  /// Credits the parents (curiosity) with what became of their offspring; nothing when the
  /// results do not belong to the batch begun (e.g. random initialisation).
  void tell(std::span<const TellInfo> results);

  /// @returns the curiosity score of a cell (0 when never set)
  [[nodiscard]] double score(std::int64_t cell_index) const;

  /// @returns "" for kUniform; the scores for kCuriosity
  [[nodiscard]] std::string state() const;

  /// @throws std::invalid_argument when the text is not a `state()` of this kind
  void restore_state(const std::string& text);

 private:
  SelectorConfig config_;
  std::optional<ParentSampler> sampler_;
  const Elite* last_pick_{nullptr};
  std::vector<std::int64_t> parent_cells_;  // per offspring of the batch begun
  std::map<std::int64_t, double> scores_;   // cell -> curiosity (ordered: exact state text)
};

/// @returns "uniform" or "curiosity"
[[nodiscard]] const char* to_string(ParentSelector selector);

}  // namespace ite::qd
