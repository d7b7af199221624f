#include "ite/qd/polynomial_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {

void PolynomialEmitterConfig::validate() const {
  if (genome_dim < 1) {
    throw ConfigError("polynomial_emitter.genome_dim = 0, expected >= 1");
  }
  if (!std::isfinite(eta) || eta < 0.0) {
    throw ConfigError("polynomial_emitter.eta = " + format_number(eta)
                      + ", expected a finite value >= 0");
  }
  if (!(mutation_rate >= 0.0 && mutation_rate <= 1.0)) {
    throw ConfigError("polynomial_emitter.mutation_rate = " + format_number(mutation_rate)
                      + ", expected a probability in [0, 1]");
  }
}

PolynomialMutationEmitter::PolynomialMutationEmitter(PolynomialEmitterConfig config)
    : MutationEmitter(
        (config.validate(), config.genome_dim), config.selector, 1, "PolynomialMutationEmitter"),
      config_(std::move(config)) {}

std::vector<double> PolynomialMutationEmitter::mutate(std::span<const double> parent,
                                                      Rng& rng) const {
  ITE_CHECK(parent.size() == config_.genome_dim,
            "PolynomialMutationEmitter::mutate: parent has " + std::to_string(parent.size())
                + " genes, expected " + std::to_string(config_.genome_dim));
  const double power = 1.0 / (config_.eta + 1.0);
  std::vector<double> child(parent.begin(), parent.end());
  for (double& gene : child) {
    ITE_CHECK(gene >= 0.0 && gene <= 1.0, "PolynomialMutationEmitter::mutate: gene "
                                              + format_number(gene) + ", expected [0, 1]");
    if (!rng.bernoulli(config_.mutation_rate)) {
      continue;
    }
    const double u = rng.uniform01();
    double delta = 0.0;
    if (u < 0.5) {
      const double base = 2.0 * u + (1.0 - 2.0 * u) * std::pow(1.0 - gene, config_.eta + 1.0);
      delta = std::pow(base, power) - 1.0;
    } else {
      const double base = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * std::pow(gene, config_.eta + 1.0);
      delta = 1.0 - std::pow(base, power);
    }
    gene = std::clamp(gene + delta, 0.0, 1.0);
  }
  return child;
}

}  // namespace ite::qd
