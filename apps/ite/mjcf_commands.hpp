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

/// One simulated trial of the robot `ite adapt` adapts.
struct SimulatedTrial {
  double measured{0.0};           ///< the performance (m along the forward axis); 0 if invalid
  std::vector<double> behaviour;  ///< the measured behaviour descriptor (duty factor per foot)
};

/// A user's MJCF robot as `ite adapt` simulates it: damaged (--damage missing:BODY |
/// unpowered:ACTUATOR), on its slope, on MuJoCo; the robot settles once on construction.
/// A thin wrapper of `robots::make_robot` (robots/mjcf/robot.hpp) and its evaluator, until
/// `ite adapt` runs every robot through run_adaptation.
class MjcfAdaptRobot {
 public:
  /// @param robot "mjcf:FILE.xml"; @param robot_config default FILE.toml beside the MJCF
  /// @throws ite::ConfigError for a bad robot config, damage or slope; ite::SimError if the
  ///         robot cannot settle
  MjcfAdaptRobot(const std::string& robot, const std::string& robot_config,
                 const std::vector<std::string>& damages, double slope_deg);
  ~MjcfAdaptRobot();
  MjcfAdaptRobot(const MjcfAdaptRobot&) = delete;
  MjcfAdaptRobot& operator=(const MjcfAdaptRobot&) = delete;
  MjcfAdaptRobot(MjcfAdaptRobot&&) = delete;
  MjcfAdaptRobot& operator=(MjcfAdaptRobot&&) = delete;

  /// @throws ite::ConfigError if the map's controllers or descriptors are not this robot's
  void check_map(const io::MapFile& map, const std::string& map_path) const;

  /// @throws std::invalid_argument on a wrong count or a value outside [0, 1]
  [[nodiscard]] SimulatedTrial run(std::span<const double> genome);

  /// "missing fr_thigh, slope 10 deg", or "intact"
  [[nodiscard]] const std::string& condition() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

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
