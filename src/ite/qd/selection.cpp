#include "ite/qd/selection.hpp"

#include <cmath>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"
#include "ite/qd/state_text.hpp"

namespace ite::qd {

void SelectorConfig::validate() const {
  if (tournament_size < 1) {
    throw ConfigError("selector.tournament_size = 0, expected >= 1");
  }
  if (!std::isfinite(reward) || !std::isfinite(penalty)) {
    throw ConfigError("selector.reward = " + format_number(reward) + ", selector.penalty = "
                      + format_number(penalty) + ": expected finite values");
  }
}

const char* to_string(ParentSelector selector) {
  return selector == ParentSelector::kUniform ? "uniform" : "curiosity";
}

ParentSelection::ParentSelection(SelectorConfig config) : config_(config) {
  config_.validate();
}

void ParentSelection::begin(const Archive& archive) {
  sampler_.emplace(archive);
  last_pick_ = nullptr;
  parent_cells_.clear();
}

const Elite& ParentSelection::pick(Rng& rng) {
  ITE_CHECK(sampler_.has_value(), "ParentSelection::pick: no batch begun");
  const Elite* best = &sampler_->sample(rng);
  if (config_.kind == ParentSelector::kCuriosity) {
    double best_score = score(best->cell_index);
    for (std::size_t k = 1; k < config_.tournament_size; ++k) {
      const Elite* candidate = &sampler_->sample(rng);
      const double s = score(candidate->cell_index);
      if (s > best_score) {
        best = candidate;
        best_score = s;
      }
    }
  }
  last_pick_ = best;
  return *best;
}

void ParentSelection::credit_last_pick() {
  if (config_.kind == ParentSelector::kCuriosity && last_pick_ != nullptr) {
    parent_cells_.push_back(last_pick_->cell_index);
  }
}

void ParentSelection::tell(std::span<const TellInfo> results) {
  if (config_.kind == ParentSelector::kCuriosity && !parent_cells_.empty()
      && parent_cells_.size() == results.size()) {
    for (std::size_t k = 0; k < results.size(); ++k) {
      const TellInfo& r = results[k];
      const bool added = r.status != AddStatus::kNotAdded;
      if (added && r.cell_index) {
        scores_[*r.cell_index] = 0.0;  // a new elite starts afresh
      }
      scores_[parent_cells_[k]] += added ? config_.reward : -config_.penalty;
    }
  }
  sampler_.reset();
  last_pick_ = nullptr;
  parent_cells_.clear();
}

double ParentSelection::score(std::int64_t cell_index) const {
  const auto it = scores_.find(cell_index);
  return it == scores_.end() ? 0.0 : it->second;
}

std::string ParentSelection::state() const {
  if (config_.kind == ParentSelector::kUniform) {
    return {};
  }
  detail::StateWriter w;
  w.tag("curiosity");
  w.u64(scores_.size());
  for (const auto& [cell, s] : scores_) {
    w.u64(static_cast<std::uint64_t>(cell));
    w.real(s);
  }
  return w.str();
}

void ParentSelection::restore_state(const std::string& text) {
  if (config_.kind == ParentSelector::kUniform) {
    ITE_CHECK(text.empty(), "ParentSelection::restore_state: uniform selection has no state, got "
                                + std::to_string(text.size()) + " characters");
    return;
  }
  detail::StateReader r(text, "ParentSelection::restore_state");
  r.expect("curiosity");
  const std::uint64_t n = r.u64();
  std::map<std::int64_t, double> scores;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto cell = static_cast<std::int64_t>(r.u64());
    scores[cell] = r.real();
  }
  r.finish();
  scores_ = std::move(scores);
}

}  // namespace ite::qd
