#pragma once

// What the hexapod benchmarks (hexapod_bench, mujoco_bench) evaluate: the intact robot's model
// and a fixed, dependency-free sequence of 32 controllers on the 2015 controller's 21-value grid,
// the same in every program so that their figures compare.
#include <array>
#include <cstdint>
#include <vector>

#include "ite/robots/hexapod/controller.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace ite::bench {

inline const sim::RobotModel& intact_hexapod() {
  namespace hx = robots::hexapod;
  static const sim::RobotModel m = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  return m;
}

inline std::vector<std::array<double, robots::hexapod::kNumParams>> grid_controllers() {
  std::vector<std::array<double, robots::hexapod::kNumParams>> out(32);
  std::uint64_t x = 20261212;  // a linear congruential generator
  for (auto& p : out) {
    for (double& v : p) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      v = static_cast<double>((x >> 33) % 21) / 20.0;
    }
  }
  return out;
}

}  // namespace ite::bench
