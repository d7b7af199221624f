#include "ite/qd/map_elites.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::qd {

void MapElitesConfig::validate() const {
  if (num_random_init < 1) {
    throw ConfigError("map_elites.num_random_init = 0, expected >= 1");
  }
  if (batch_size < 1) {
    throw ConfigError("map_elites.batch_size = 0, expected >= 1");
  }
  archive.validate();
}

namespace {

std::unique_ptr<Emitter> checked(std::unique_ptr<Emitter> emitter) {
  ITE_CHECK(emitter != nullptr, "MapElites: the emitter is null");
  return emitter;
}

}  // namespace

MapElites::MapElites(MapElitesConfig config, CellSpace cells, std::unique_ptr<Emitter> emitter)
    : config_((config.validate(), config)),
      archive_(std::move(cells), config_.archive),
      emitter_(checked(std::move(emitter))),
      rng_(config_.seed),
      start_(std::chrono::steady_clock::now()) {}

Batch MapElites::ask(std::uint64_t max_size) {
  ITE_CHECK(!outstanding_.has_value(),
            "MapElites::ask: the batch starting at evaluation "
                + std::to_string(outstanding_ ? outstanding_->first_evaluation_index : 0)
                + " has not been told yet");
  ITE_CHECK(max_size >= 1, "MapElites::ask: max_size = 0, expected >= 1");
  Batch batch;
  batch.first_evaluation_index = num_evaluations_;
  const std::uint64_t limit = std::min<std::uint64_t>(config_.batch_size, max_size);
  if (num_evaluations_ < config_.num_random_init || archive_.num_elites() == 0) {
    // random initialisation (or nothing to vary yet: every evaluation so far was invalid)
    const std::uint64_t remaining_init = num_evaluations_ < config_.num_random_init
                                             ? config_.num_random_init - num_evaluations_
                                             : limit;
    const std::uint64_t size = std::min(limit, remaining_init);
    batch.random_init = true;
    batch.genomes.reserve(static_cast<std::size_t>(size));
    for (std::uint64_t i = 0; i < size; ++i) {
      batch.genomes.push_back(emitter_->random_genome(rng_));
    }
  } else {
    batch.genomes = emitter_->ask(archive_, rng_, static_cast<std::size_t>(limit));
    ITE_CHECK(batch.genomes.size() == limit, "MapElites::ask: the emitter returned "
                                                 + std::to_string(batch.genomes.size())
                                                 + " genomes, expected " + std::to_string(limit));
  }
  outstanding_ = Outstanding{.first_evaluation_index = batch.first_evaluation_index,
                             .size = batch.genomes.size()};
  return batch;
}

std::vector<AddStatus> MapElites::tell(const Batch& batch,
                                       const std::vector<Evaluation>& evaluations) {
  ITE_CHECK(outstanding_.has_value(), "MapElites::tell: no batch was asked");
  ITE_CHECK(batch.first_evaluation_index == outstanding_->first_evaluation_index
                && batch.genomes.size() == outstanding_->size,
            "MapElites::tell: batch of " + std::to_string(batch.genomes.size())
                + " genomes starting at evaluation " + std::to_string(batch.first_evaluation_index)
                + ", expected the outstanding batch of " + std::to_string(outstanding_->size)
                + " starting at " + std::to_string(outstanding_->first_evaluation_index));
  ITE_CHECK(evaluations.size() == batch.genomes.size(),
            "MapElites::tell: " + std::to_string(evaluations.size()) + " evaluations for "
                + std::to_string(batch.genomes.size()) + " genomes");
  const std::size_t descriptor_dim = archive_.num_dims();
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    ITE_CHECK(!evaluations[i].valid || evaluations[i].descriptor.size() == descriptor_dim,
              "MapElites::tell: evaluation " + std::to_string(batch.first_evaluation_index + i)
                  + " has a descriptor of " + std::to_string(evaluations[i].descriptor.size())
                  + " entries, expected " + std::to_string(descriptor_dim));
  }
  GenerationStats row;
  row.batch_size = batch.genomes.size();
  std::vector<AddStatus> statuses(batch.genomes.size(), AddStatus::kNotAdded);
  std::vector<TellInfo> results(batch.genomes.size());
  for (std::size_t i = 0; i < batch.genomes.size(); ++i) {
    const Evaluation& e = evaluations[i];
    if (!e.valid) {
      ++row.num_invalid;
      continue;
    }
    TellInfo& info = results[i];
    info.valid = true;
    info.fitness = e.fitness;
    const AddOutcome outcome =
        archive_.offer(batch.genomes[i], e.fitness, e.descriptor, batch.first_evaluation_index + i);
    info.cell_index = outcome.cell_index;
    info.previous_fitness = outcome.previous_fitness;
    statuses[i] = outcome.status;
    info.status = statuses[i];
    row.num_new += static_cast<std::uint64_t>(statuses[i] == AddStatus::kNew);
    row.num_improved += static_cast<std::uint64_t>(statuses[i] == AddStatus::kImproved);
  }
  outstanding_.reset();
  num_evaluations_ += batch.genomes.size();
  ++num_generations_;
  emitter_->tell_results(batch.genomes, results);
  row.generation = num_generations_;
  row.num_evaluations = num_evaluations_;
  row.archive = archive_.stats(/*with_median=*/false);
  row.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  history_.push_back(row);
  return statuses;
}

void MapElites::run(const BatchEvaluate& evaluate,
                    std::uint64_t max_evaluations,
                    const ProgressCallback& progress) {
  ITE_CHECK(static_cast<bool>(evaluate), "MapElites::run: no evaluate function");
  while (num_evaluations_ < max_evaluations) {
    const Batch batch = ask(max_evaluations - num_evaluations_);
    try {
      (void)tell(batch, evaluate(batch));
    } catch (...) {
      // leave the object usable: the batch is dropped, its draws are not undone
      outstanding_.reset();
      throw;
    }
    if (progress) {
      progress(history_.back());
    }
  }
}

MapElitesState MapElites::state() const {
  ITE_CHECK(!outstanding_.has_value(),
            "MapElites::state: a batch is outstanding; take the state between generations");
  MapElitesState s;
  s.elites.reserve(static_cast<std::size_t>(archive_.num_elites()));
  archive_.for_each_elite([&](const Elite& e) { s.elites.push_back(e); });
  s.rng_state = rng_.state();
  s.num_evaluations = num_evaluations_;
  s.num_generations = num_generations_;
  s.emitter_state = emitter_->state();
  return s;
}

void MapElites::restore_state(const MapElitesState& state) {
  ITE_CHECK(!outstanding_.has_value(), "MapElites::restore_state: a batch is outstanding");
  Archive archive(archive_.cells(), archive_.config());
  for (const Elite& e : state.elites) {
    archive.restore(e);
  }
  Rng rng(0);
  rng.set_state(state.rng_state);
  emitter_->restore_state(state.emitter_state);
  archive_ = std::move(archive);
  rng_ = rng;
  num_evaluations_ = state.num_evaluations;
  num_generations_ = state.num_generations;
  history_.clear();
}

}  // namespace ite::qd
