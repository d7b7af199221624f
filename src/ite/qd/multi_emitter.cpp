#include "ite/qd/multi_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"
#include "ite/qd/state_text.hpp"

namespace ite::qd {

namespace {

/// splits n into parts proportional to the weights: floors, then the largest remainders (ties
/// to the lower index)
std::vector<std::size_t> split(std::size_t n, const std::vector<double>& weights) {
  const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
  std::vector<std::size_t> parts(weights.size(), 0);
  std::vector<double> remainder(weights.size(), 0.0);
  std::size_t given = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const double exact = static_cast<double>(n) * weights[k] / total;
    parts[k] = static_cast<std::size_t>(std::floor(exact));
    remainder[k] = exact - static_cast<double>(parts[k]);
    given += parts[k];
  }
  std::vector<std::size_t> order(weights.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
  for (std::size_t i = 0; given < n; i = (i + 1) % order.size()) {
    if (weights[order[i]] > 0.0) {
      ++parts[order[i]];
      ++given;
    }
  }
  return parts;
}

}  // namespace

const char* to_string(Allocation allocation) {
  return allocation == Allocation::kFixed ? "fixed" : "bandit";
}

void MultiEmitterConfig::validate(std::size_t num_children) const {
  if (num_children < 1) {
    throw ConfigError("multi_emitter: no child emitters, expected at least one");
  }
  if (allocation == Allocation::kFixed && !shares.empty()) {
    if (shares.size() != num_children) {
      throw ConfigError("multi_emitter.shares has " + std::to_string(shares.size())
                        + " entries, expected one per child emitter ("
                        + std::to_string(num_children) + ")");
    }
    double total = 0.0;
    for (std::size_t k = 0; k < shares.size(); ++k) {
      if (!std::isfinite(shares[k]) || shares[k] < 0.0) {
        throw ConfigError("multi_emitter.shares" + detail::subscript(k) + " = "
                          + format_number(shares[k]) + ", expected a finite weight >= 0");
      }
      total += shares[k];
    }
    if (!(total > 0.0)) {
      throw ConfigError("multi_emitter.shares are all 0, expected a positive weight");
    }
  }
  if (allocation == Allocation::kBandit) {
    if (num_active < 1 || num_active > num_children) {
      throw ConfigError("multi_emitter.num_active = " + std::to_string(num_active)
                        + ", expected 1 to the number of child emitters ("
                        + std::to_string(num_children) + ")");
    }
    if (!std::isfinite(exploration) || exploration < 0.0) {
      throw ConfigError("multi_emitter.exploration = " + format_number(exploration)
                        + ", expected a finite value >= 0");
    }
  }
}

MultiEmitter::MultiEmitter(MultiEmitterConfig config,
                           std::vector<std::unique_ptr<Emitter>> children)
    : config_(std::move(config)), children_(std::move(children)) {
  config_.validate(children_.size());
  for (std::size_t k = 0; k < children_.size(); ++k) {
    ITE_CHECK(children_[k] != nullptr, "MultiEmitter: child " + std::to_string(k) + " is null");
    ITE_CHECK(children_[k]->genome_dim() == children_.front()->genome_dim(),
              "MultiEmitter: child " + std::to_string(k) + " makes genomes of "
                  + std::to_string(children_[k]->genome_dim()) + " genes, child 0 of "
                  + std::to_string(children_.front()->genome_dim()));
  }
  pulls_.assign(children_.size(), 0);
  reward_.assign(children_.size(), 0.0);
}

std::vector<double> MultiEmitter::random_genome(Rng& rng) const {
  return children_.front()->random_genome(rng);
}

std::vector<std::size_t> MultiEmitter::allocate(std::size_t batch_size) const {
  const std::size_t n = children_.size();
  if (config_.allocation == Allocation::kFixed) {
    return split(batch_size, config_.shares.empty() ? std::vector<double>(n, 1.0)
                                                    : config_.shares);
  }
  // UCB1: untried children first, then the highest upper confidence bounds
  const double total = static_cast<double>(
      std::accumulate(pulls_.begin(), pulls_.end(), std::uint64_t{0}));
  std::vector<double> ucb(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (pulls_[k] == 0) {
      ucb[k] = std::numeric_limits<double>::infinity();
      continue;
    }
    const auto pulls = static_cast<double>(pulls_[k]);
    ucb[k] = reward_[k] / pulls + config_.exploration * std::sqrt(2.0 * std::log(total) / pulls);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return ucb[a] > ucb[b]; });
  std::vector<double> weights(n, 0.0);
  for (std::size_t i = 0; i < config_.num_active; ++i) {
    weights[order[i]] = 1.0;
  }
  return split(batch_size, weights);
}

std::vector<std::vector<double>> MultiEmitter::ask(const Archive& archive,
                                                   Rng& rng,
                                                   std::size_t batch_size) {
  check_parent_archive(archive, genome_dim(), "MultiEmitter::ask");
  const std::vector<std::size_t> parts = allocate(batch_size);
  std::vector<std::vector<double>> offspring;
  offspring.reserve(batch_size);
  for (std::size_t k = 0; k < children_.size(); ++k) {
    if (parts[k] == 0) {
      continue;
    }
    std::vector<std::vector<double>> part = children_[k]->ask(archive, rng, parts[k]);
    ITE_CHECK(part.size() == parts[k], "MultiEmitter::ask: child " + std::to_string(k)
                                           + " returned " + std::to_string(part.size())
                                           + " genomes, expected " + std::to_string(parts[k]));
    for (auto& genome : part) {
      offspring.push_back(std::move(genome));
    }
  }
  pending_ = parts;
  return offspring;
}

void MultiEmitter::tell_results(const std::vector<std::vector<double>>& genomes,
                                std::span<const TellInfo> results) {
  if (!pending_ || genomes.size() != results.size()
      || std::accumulate(pending_->begin(), pending_->end(), std::size_t{0}) != results.size()) {
    pending_.reset();
    // not this emitter's batch (random initialisation): the children ignore it alike
    for (auto& child : children_) {
      child->tell_results(genomes, results);
    }
    return;
  }
  const std::vector<std::size_t> parts = *pending_;
  pending_.reset();
  std::size_t begin = 0;
  for (std::size_t k = 0; k < children_.size(); ++k) {
    if (parts[k] == 0) {
      continue;
    }
    const std::vector<std::vector<double>> part_genomes(
        genomes.begin() + static_cast<std::ptrdiff_t>(begin),
        genomes.begin() + static_cast<std::ptrdiff_t>(begin + parts[k]));
    const std::span<const TellInfo> part_results = results.subspan(begin, parts[k]);
    std::size_t added = 0;
    for (const TellInfo& r : part_results) {
      added += r.status != AddStatus::kNotAdded ? 1 : 0;
    }
    ++pulls_[k];
    reward_[k] += static_cast<double>(added) / static_cast<double>(parts[k]);
    children_[k]->tell_results(part_genomes, part_results);
    begin += parts[k];
  }
}

std::string MultiEmitter::state() const {
  detail::StateWriter w;
  w.tag("multi");
  w.u64(1);
  w.u64(children_.size());
  for (std::size_t k = 0; k < children_.size(); ++k) {
    w.u64(pulls_[k]);
    w.real(reward_[k]);
    w.text(children_[k]->state());
  }
  return w.str();
}

void MultiEmitter::restore_state(const std::string& text) {
  detail::StateReader r(text, "MultiEmitter::restore_state");
  r.expect("multi");
  const std::uint64_t version = r.u64();
  ITE_CHECK(version == 1, "MultiEmitter::restore_state: layout version "
                              + std::to_string(version) + ", expected 1");
  const std::uint64_t n = r.u64();
  ITE_CHECK(n == children_.size(), "MultiEmitter::restore_state: the state has "
                                       + std::to_string(n) + " children, expected "
                                       + std::to_string(children_.size()));
  std::vector<std::uint64_t> pulls(children_.size());
  std::vector<double> reward(children_.size());
  std::vector<std::string> states(children_.size());
  for (std::size_t k = 0; k < children_.size(); ++k) {
    pulls[k] = r.u64();
    reward[k] = r.real();
    states[k] = r.text();
  }
  r.finish();
  // all or nothing: a child that rejects its state leaves the earlier ones restored, so put
  // back their previous states then
  std::vector<std::string> previous;
  previous.reserve(children_.size());
  for (const auto& child : children_) {
    previous.push_back(child->state());
  }
  for (std::size_t k = 0; k < children_.size(); ++k) {
    try {
      children_[k]->restore_state(states[k]);
    } catch (...) {
      for (std::size_t j = 0; j < k; ++j) {
        children_[j]->restore_state(previous[j]);
      }
      throw;
    }
  }
  pulls_ = std::move(pulls);
  reward_ = std::move(reward);
  pending_.reset();
}

}  // namespace ite::qd
