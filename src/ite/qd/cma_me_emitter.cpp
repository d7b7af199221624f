#include "ite/qd/cma_me_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/cma_mae_emitter.hpp"
#include "ite/qd/format.hpp"
#include "ite/qd/state_text.hpp"

namespace ite::qd {

void CmaMeEmitterConfig::validate() const {
  if (genome_dim < 1) {
    throw ConfigError("cma_me.genome_dim = 0, expected >= 1");
  }
  if (!std::isfinite(sigma0) || sigma0 <= 0.0) {
    throw ConfigError("cma_me.sigma0 = " + format_number(sigma0)
                      + ", expected a finite step size > 0");
  }
  if (lambda == 1) {
    throw ConfigError("cma_me.lambda = 1, expected 0 (the default 4 + floor(3 ln n)) or >= 2");
  }
  (void)CellThresholds(learning_rate, threshold_min);  // checks both (used by kThreshold only)
}

CmaEsConfig CmaMeEmitterConfig::cma_es() const {
  return CmaEsConfig{.dim = genome_dim, .lambda = lambda, .sigma0 = sigma0};
}

const char* to_string(CmaMeRanker ranker) {
  switch (ranker) {
    case CmaMeRanker::kObjective:
      return "objective";
    case CmaMeRanker::kThreshold:
      return "threshold";
    case CmaMeRanker::kImprovement:
      break;
  }
  return "improvement";
}

const char* to_string(CmaMeStart start) {
  return start == CmaMeStart::kBestElite ? "best" : "random";
}

std::string describe_cma_me_options(const CmaMeEmitterConfig& config) {
  std::string text;
  if (config.ranker != CmaMeEmitterConfig{}.ranker) {
    text += std::string(", ranker=") + to_string(config.ranker);
  }
  if (config.start != CmaMeEmitterConfig{}.start) {
    text += std::string(", start=") + to_string(config.start);
  }
  if (config.ranker == CmaMeRanker::kThreshold) {
    text += ", learning_rate=" + format_number(config.learning_rate)
            + ", threshold_min=" + format_number(config.threshold_min);
  }
  return text;
}

namespace {

const Elite& best_elite(const Archive& archive) {
  const Elite* best = nullptr;
  archive.for_each_elite([&](const Elite& e) {  // cell order: the first of equal fitness wins
    if (best == nullptr || e.fitness > best->fitness) {
      best = &e;
    }
  });
  ITE_CHECK(best != nullptr, "CmaMeEmitter::ask: the archive is empty (no elite to start from)");
  return *best;
}

}  // namespace

CmaMeEmitter::CmaMeEmitter(CmaMeEmitterConfig config, std::shared_ptr<CellThresholds> thresholds)
    : config_((config.validate(), config)),
      es_(config_.cma_es(), Eigen::VectorXd::Constant(static_cast<Eigen::Index>(
                                                           config_.genome_dim),
                                                       0.5)),
      thresholds_(std::move(thresholds)) {
  ITE_CHECK(config_.ranker != CmaMeRanker::kThreshold || thresholds_ != nullptr,
            "CmaMeEmitter: ranker 'threshold' needs the thresholds of its group (CmaMaeEmitter)");
}

std::vector<double> CmaMeEmitter::random_genome(Rng& rng) const {
  std::vector<double> genome(config_.genome_dim);
  for (double& gene : genome) {
    gene = rng.uniform01();
  }
  return genome;
}

std::vector<std::vector<double>> CmaMeEmitter::ask(const Archive& archive,
                                                   Rng& rng,
                                                   std::size_t batch_size) {
  check_parent_archive(archive, config_.genome_dim, "CmaMeEmitter::ask");
  if (restart_due_) {
    const Elite& start =
        config_.start == CmaMeStart::kBestElite ? best_elite(archive) : archive.sample_elite(rng);
    es_.reset(Eigen::Map<const Eigen::VectorXd>(start.genome.data(),
                                                static_cast<Eigen::Index>(start.genome.size())));
    restart_due_ = false;
    ++num_restarts_;
  }
  const auto inside = [](const Eigen::VectorXd& x) {
    return (x.array() >= 0.0).all() && (x.array() <= 1.0).all();
  };
  std::vector<std::vector<double>> offspring;
  offspring.reserve(batch_size);
  for (std::size_t k = 0; k < batch_size; ++k) {
    Eigen::VectorXd x = es_.sample(rng);
    for (std::size_t tries = 0; tries < config_.max_resamples && !inside(x); ++tries) {
      x = es_.sample(rng);
    }
    std::vector<double> genome(config_.genome_dim);
    for (std::size_t i = 0; i < genome.size(); ++i) {
      genome[i] = std::clamp(x[static_cast<Eigen::Index>(i)], 0.0, 1.0);
    }
    offspring.push_back(std::move(genome));
  }
  pending_ = batch_size;
  return offspring;
}

std::vector<std::size_t> CmaMeEmitter::rank(std::span<const TellInfo> results,
                                            CmaMeRanker ranker) {
  ITE_CHECK(ranker != CmaMeRanker::kThreshold,
            "CmaMeEmitter::rank: ranker 'threshold' ranks against the thresholds of a group "
            "(CmaMaeEmitter), not the results alone");
  if (ranker == CmaMeRanker::kObjective) {
    std::vector<std::size_t> valid;
    for (std::size_t k = 0; k < results.size(); ++k) {
      // a non-finite fitness (which the archive rejects) cannot be ranked: left out like an
      // invalid evaluation
      if (results[k].valid && std::isfinite(results[k].fitness)) {
        valid.push_back(k);
      }
    }
    std::stable_sort(valid.begin(), valid.end(), [&](std::size_t a, std::size_t b) {
      return results[a].fitness > results[b].fitness;
    });
    valid.resize(std::min(valid.size(), std::max<std::size_t>(1, results.size() / 2)));
    return valid;
  }
  std::vector<std::size_t> added;
  for (std::size_t k = 0; k < results.size(); ++k) {
    if (results[k].status != AddStatus::kNotAdded) {
      added.push_back(k);
    }
  }
  // new cells first (by fitness), then improvements (by the gain over the previous elite)
  const auto value = [&](std::size_t k) {
    const TellInfo& r = results[k];
    return r.status == AddStatus::kNew ? r.fitness
                                       : r.fitness - r.previous_fitness.value_or(r.fitness);
  };
  std::stable_sort(added.begin(), added.end(), [&](std::size_t a, std::size_t b) {
    const bool new_a = results[a].status == AddStatus::kNew;
    const bool new_b = results[b].status == AddStatus::kNew;
    if (new_a != new_b) {
      return new_a;
    }
    return value(a) > value(b);
  });
  return added;
}

void CmaMeEmitter::tell_results(const std::vector<std::vector<double>>& genomes,
                                std::span<const TellInfo> results) {
  if (!pending_ || *pending_ != results.size() || genomes.size() != results.size()) {
    pending_.reset();
    return;  // not this emitter's batch (random initialisation)
  }
  pending_.reset();
  bool passed = true;  // kThreshold: some offspring passed its cell's threshold
  std::vector<std::size_t> order;
  if (config_.ranker == CmaMeRanker::kThreshold) {
    std::vector<double> value(results.size());
    passed = false;
    for (std::size_t k = 0; k < results.size(); ++k) {
      const TellInfo& r = results[k];
      if (r.valid && r.cell_index && std::isfinite(r.fitness)) {
        value[k] = thresholds_->offer(*r.cell_index, r.fitness);  // batch order
        passed = passed || value[k] > 0.0;
        order.push_back(k);
      }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return value[a] > value[b]; });
    order.resize(std::min(order.size(), std::max<std::size_t>(1, results.size() / 2)));
  } else {
    order = rank(results, config_.ranker);
  }
  if (order.empty()) {
    restart_due_ = true;
    return;
  }
  std::vector<Eigen::VectorXd> parents;
  std::vector<double> values;  // the objective ranker's (lower is better); none by improvement
  parents.reserve(order.size());
  for (std::size_t k : order) {
    parents.emplace_back(Eigen::Map<const Eigen::VectorXd>(
        genomes[k].data(), static_cast<Eigen::Index>(genomes[k].size())));
    if (config_.ranker == CmaMeRanker::kObjective) {
      values.push_back(-results[k].fitness);
    }
  }
  es_.tell(parents, values);
  if (!passed || es_.stop_reason()) {
    restart_due_ = true;
  }
}

std::string CmaMeEmitter::state() const {
  detail::StateWriter w;
  w.tag("cma_me");
  w.u64(1);
  w.u64(restart_due_ ? 1 : 0);
  w.u64(num_restarts_);
  w.text(es_.state());
  return w.str();
}

void CmaMeEmitter::restore_state(const std::string& text) {
  detail::StateReader r(text, "CmaMeEmitter::restore_state");
  r.expect("cma_me");
  const std::uint64_t version = r.u64();
  ITE_CHECK(version == 1, "CmaMeEmitter::restore_state: layout version "
                              + std::to_string(version) + ", expected 1");
  const bool restart_due = r.u64() != 0;
  const std::uint64_t num_restarts = r.u64();
  const std::string es_state = r.text();
  r.finish();
  CmaEs es = es_;
  es.restore_state(es_state);
  es_ = std::move(es);
  restart_due_ = restart_due;
  num_restarts_ = num_restarts;
  pending_.reset();
}

}  // namespace ite::qd
