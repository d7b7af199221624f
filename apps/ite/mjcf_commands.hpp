#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "apps/ite/distributed.hpp"
#include "ite/io/map_io.hpp"

namespace ite::app {

/// Whether a `--robot` value names a user's MJCF robot ("mjcf:FILE.xml").
[[nodiscard]] bool is_mjcf_robot(const std::string& robot);

struct MjcfRenderOptions {
  std::string robot;
  std::string robot_config;
  std::string params;  ///< the controller (3 numbers per signal group), or
  std::string map;     ///< a map of this robot and
  long long entry{-1};  ///< the entry to draw
  std::vector<std::string> damages;
  double slope_deg{0.0};
  double duration_s{0.0};  ///< 0: the robot config's trial length
  std::string out;         ///< .mp4 or .gif
  int width{640};
  int height{480};
  double fps{30.0};
  bool quiet{false};
};

/// `ite render --robot mjcf:FILE.xml (--params P | --map DIR --entry K) --out FILE`: a video of
/// one trial of a user's robot as MuJoCo simulates it (its own geoms and floor), the camera
/// following the base body.
/// @throws ite::ConfigError on bad flags; ite::SimError if rendering fails
void run_mjcf_render(const MjcfRenderOptions& options);

}  // namespace ite::app
