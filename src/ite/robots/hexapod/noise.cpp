#include "ite/robots/hexapod/noise.hpp"

namespace ite::robots::hexapod {

double paper_noise(double value, Rng& rng) {
  const double noisy = value * (0.95 + 0.1 * rng.normal());
  return (noisy < 0.0 || noisy > 2.5) ? 0.0 : noisy;
}

}  // namespace ite::robots::hexapod
