#include "ite/qd/mutation_emitter.hpp"

#include <utility>

#include "ite/core/check.hpp"

namespace ite::qd {

MutationEmitter::MutationEmitter(std::size_t genome_dim,
                                 const SelectorConfig& selector,
                                 std::size_t num_parents,
                                 std::string name)
    : genome_dim_(genome_dim),
      num_parents_(num_parents),
      ask_name_(std::move(name) + "::ask"),
      selection_(selector) {
  ITE_CHECK(num_parents_ >= 1, ask_name_ + ": an offspring needs at least one parent");
}

std::vector<double> MutationEmitter::random_genome(Rng& rng) const {
  std::vector<double> genome(genome_dim_);
  for (double& gene : genome) {
    gene = rng.uniform01();
  }
  return genome;
}

std::vector<std::vector<double>> MutationEmitter::ask(const Archive& archive,
                                                      Rng& rng,
                                                      std::size_t batch_size) {
  check_parent_archive(archive, genome_dim_, ask_name_.c_str());
  std::vector<std::vector<double>> offspring;
  offspring.reserve(batch_size);
  std::vector<std::span<const double>> parents(num_parents_);
  selection_.begin(archive);
  for (std::size_t i = 0; i < batch_size; ++i) {
    for (std::size_t p = 0; p < num_parents_; ++p) {
      parents[p] = selection_.pick(rng).genome;
      if (p == 0) {
        selection_.credit_last_pick();  // curiosity credits the first parent
      }
    }
    offspring.push_back(vary_parents(parents, rng));
  }
  return offspring;
}

void MutationEmitter::tell_results(const std::vector<std::vector<double>>& genomes,
                                   std::span<const TellInfo> results) {
  (void)genomes;
  selection_.tell(results);
}

}  // namespace ite::qd
