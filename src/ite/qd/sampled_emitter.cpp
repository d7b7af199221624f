#include "ite/qd/sampled_emitter.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {

void SampledEmitterConfig::validate() const {
  if (genome_dim < 1) {
    throw ConfigError("sampled_emitter.genome_dim = 0, expected >= 1");
  }
  if (num_values < 2) {
    throw ConfigError("sampled_emitter.num_values = " + std::to_string(num_values)
                      + ", expected >= 2");
  }
  if (!(mutation_rate >= 0.0 && mutation_rate <= 1.0)) {
    throw ConfigError("sampled_emitter.mutation_rate = " + format_number(mutation_rate)
                      + ", expected a probability in [0, 1]");
  }
}

SampledEmitter::SampledEmitter(SampledEmitterConfig config)
    : MutationEmitter((config.validate(), config.genome_dim), config.selector, 1, "SampledEmitter"),
      config_(std::move(config)) {}

double SampledEmitter::value(int k) const {
  ITE_CHECK(k >= 0 && k < config_.num_values, "SampledEmitter::value: k = " + std::to_string(k)
                                                  + ", expected [0, "
                                                  + std::to_string(config_.num_values) + ")");
  return static_cast<double>(k) / static_cast<double>(config_.num_values - 1);
}

std::vector<double> SampledEmitter::random_genome(Rng& rng) const {
  const auto n = static_cast<std::uint64_t>(config_.num_values);
  std::vector<double> genome(config_.genome_dim);
  for (double& gene : genome) {
    gene = value(static_cast<int>(rng.uniform_int(n)));
  }
  return genome;
}

std::vector<double> SampledEmitter::mutate(std::span<const double> parent, Rng& rng) const {
  ITE_CHECK(parent.size() == config_.genome_dim,
            "SampledEmitter::mutate: parent has " + std::to_string(parent.size())
                + " genes, expected " + std::to_string(config_.genome_dim));
  const auto n = static_cast<std::uint64_t>(config_.num_values);
  std::vector<double> child(parent.begin(), parent.end());
  for (double& gene : child) {
    if (rng.bernoulli(config_.mutation_rate)) {
      gene = value(static_cast<int>(rng.uniform_int(n)));
    }
  }
  return child;
}

}  // namespace ite::qd
