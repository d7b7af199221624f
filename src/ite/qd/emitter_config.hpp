#pragma once

// Which emitter a map run uses, with its settings: the `[emitter]` table of a map config
// (configs/map_hexapod.toml, docs/map_building.md), for any robot. The TOML is read by the
// robot's map config; this is the robot-independent part: the settings, their checks, the
// emitter they make and the name the map header records.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ite/qd/cma_mae_emitter.hpp"
#include "ite/qd/cma_me_emitter.hpp"
#include "ite/qd/emitter.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/multi_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"
#include "ite/qd/selection.hpp"

namespace ite::qd {

/// One emitter: the `[emitter]` table, or one of its `[[emitter.children]]`. Only the settings
/// of `type` are used; `genome_dim` and `selector` of the per-type configs are set by
/// `make_emitter`.
struct EmitterSpec {
  std::string type{"sampled"};  ///< sampled | polynomial | iso_line | cma_me (| multi: top only)
  SampledEmitterConfig sampled{};
  PolynomialEmitterConfig polynomial{};
  IsoLineEmitterConfig iso_line{};
  CmaMeEmitterConfig cma_me{};
  /// cma_me: independent CMA-ME emitters sharing each batch equally (pyribs runs several);
  /// 0: batch_size / lambda (at least 1) in [emitter], 1 in a child
  std::size_t num_emitters{0};
  /// parent selection of sampled, polynomial and iso_line (copied into their configs)
  SelectorConfig selector{};
};

/// The emitter of a map run: one emitter (`spec`), or, with `spec.type` = "multi", the
/// `children` side by side (`MultiEmitter` with `multi`). Defaults: the paper's sampled
/// emitter (Cully et al. 2015).
struct EmitterConfig {
  EmitterSpec spec{};                 ///< the `[emitter]` table's own keys
  MultiEmitterConfig multi{};         ///< type multi: how the children share the batches
  std::vector<EmitterSpec> children;  ///< type multi: `[[emitter.children]]`, at least one

  /// @throws ite::ConfigError "map config: emitter.KEY = VALUE, expected ..." (or
  ///         emitter.children[K].KEY) naming the field, its value and the expectation
  void validate() const;
};

/// The one field list of an `[emitter]` table (or of one `[[emitter.children]]`), for
/// io::TomlReader / io::TomlWriter (any archive with `field`/`choice`): defaults, load and
/// to_toml of every map config. The keys of every emitter type are always allowed (and
/// written); `validate()` checks them.
template <typename Archive>
void visit_fields(Archive& a, EmitterSpec& s) {
  a.field("type", s.type);
  a.field("num_values", s.sampled.num_values);
  a.field("mutation_rate", s.sampled.mutation_rate);
  a.field("eta", s.polynomial.eta);
  a.field("polynomial_mutation_rate", s.polynomial.mutation_rate);
  a.field("iso_stddev", s.iso_line.iso_stddev);
  a.field("line_stddev", s.iso_line.line_stddev);
  a.choice("selector", s.selector.kind,
           {{"uniform", ParentSelector::kUniform}, {"curiosity", ParentSelector::kCuriosity}});
  a.field("tournament_size", s.selector.tournament_size);
  a.field("sigma0", s.cma_me.sigma0);
  a.field("lambda", s.cma_me.lambda);
  a.field("max_resamples", s.cma_me.max_resamples);
  a.choice("ranker", s.cma_me.ranker,
           {{to_string(CmaMeRanker::kImprovement), CmaMeRanker::kImprovement},
            {to_string(CmaMeRanker::kObjective), CmaMeRanker::kObjective},
            {to_string(CmaMeRanker::kThreshold), CmaMeRanker::kThreshold}});
  a.field("learning_rate", s.cma_me.learning_rate);
  a.field("threshold_min", s.cma_me.threshold_min);
  a.choice("start", s.cma_me.start,
           {{to_string(CmaMeStart::kRandomElite), CmaMeStart::kRandomElite},
            {to_string(CmaMeStart::kBestElite), CmaMeStart::kBestElite}});
  a.field("num_emitters", s.num_emitters);
}

/// The `[emitter]` table: its own emitter, the multi-emitter's sharing and the children.
template <typename Archive>
void visit_fields(Archive& a, EmitterConfig& c) {
  visit_fields(a, c.spec);
  a.choice("allocation", c.multi.allocation,
           {{"fixed", Allocation::kFixed}, {"bandit", Allocation::kBandit}});
  a.field("shares", c.multi.shares);
  a.field("num_active", c.multi.num_active);
  a.field("exploration", c.multi.exploration);
  a.tables("children", c.children,
           [](Archive& child, EmitterSpec& s, std::size_t /*index*/) { visit_fields(child, s); });
}

/// Builds the configured emitter.
/// @param genome_dim the robot's genes (36 for the hexapod)
/// @param batch_size the MAP-Elites batch (cma_me without num_emitters: batch_size / lambda
///        emitters)
/// @throws ite::ConfigError when the settings are invalid
[[nodiscard]] std::unique_ptr<Emitter> make_emitter(const EmitterConfig& config,
                                                    std::size_t genome_dim,
                                                    std::size_t batch_size);

/// @returns the emitter as the map header records it: "sampled" (the paper's, with its default
///          settings), e.g. "cma_me(sigma0=0.1, lambda=14) x 28" or
///          "multi(bandit num_active=1 exploration=1: iso_line(...), cma_me(...))"
[[nodiscard]] std::string describe_emitter(const EmitterConfig& config, std::size_t batch_size);

/// The pieces of describe_emitter, for callers that assemble emitters one by one (the Python
/// bindings), so that a map records the same text for the same settings however it was made.
/// @returns one emitter's text; a cma_me spec with num_emitters = N > 1 ends in " x N" (0 counts
///          as 1); a spec of type "multi" is not one emitter (std::invalid_argument)
[[nodiscard]] std::string describe_emitter_spec(const EmitterSpec& spec);
/// @returns a multi-emitter's text from its sharing and its children's texts, in order
[[nodiscard]] std::string describe_multi_emitter(const MultiEmitterConfig& multi,
                                                 const std::vector<std::string>& children);

}  // namespace ite::qd
