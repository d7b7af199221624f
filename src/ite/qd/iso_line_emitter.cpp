#include "ite/qd/iso_line_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/qd/format.hpp"

namespace ite::qd {

void IsoLineEmitterConfig::validate() const {
  if (genome_dim < 1) {
    throw ConfigError("iso_line_emitter.genome_dim = 0, expected >= 1");
  }
  if (!std::isfinite(iso_stddev) || iso_stddev < 0.0) {
    throw ConfigError("iso_line_emitter.iso_stddev = " + format_number(iso_stddev)
                      + ", expected a finite value >= 0");
  }
  if (!std::isfinite(line_stddev) || line_stddev < 0.0) {
    throw ConfigError("iso_line_emitter.line_stddev = " + format_number(line_stddev)
                      + ", expected a finite value >= 0");
  }
}

IsoLineEmitter::IsoLineEmitter(IsoLineEmitterConfig config)
    : MutationEmitter((config.validate(), config.genome_dim), config.selector, 2, "IsoLineEmitter"),
      config_(std::move(config)) {}

std::vector<double> IsoLineEmitter::vary(std::span<const double> x_i,
                                         std::span<const double> x_j,
                                         Rng& rng) const {
  ITE_CHECK(x_i.size() == config_.genome_dim && x_j.size() == config_.genome_dim,
            "IsoLineEmitter::vary: parents have " + std::to_string(x_i.size()) + " and "
                + std::to_string(x_j.size()) + " genes, expected "
                + std::to_string(config_.genome_dim));
  const double line_step = config_.line_stddev * rng.normal();
  std::vector<double> child(config_.genome_dim);
  for (std::size_t k = 0; k < child.size(); ++k) {
    const double x = x_i[k] + config_.iso_stddev * rng.normal() + line_step * (x_j[k] - x_i[k]);
    child[k] = std::clamp(x, 0.0, 1.0);
  }
  return child;
}

}  // namespace ite::qd
