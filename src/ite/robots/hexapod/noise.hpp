#pragma once

// The observation model of the paper's simulated adaptation experiments (Cully et al. 2015,
// Methods, "Simulated experiments"): what the hexapod's adaptation observes of a trial.
#include "ite/core/rng.hpp"

namespace ite::robots::hexapod {

/// The 2015 simulated-adaptation experiments' measurement noise: the value multiplied by a
/// N(0.95, 0.1^2) factor (one `rng.normal()` per call); values outside [0, 2.5] m become 0.
/// @param value the measured performance, m
/// @returns the observed performance, m
[[nodiscard]] double paper_noise(double value, Rng& rng);

}  // namespace ite::robots::hexapod
