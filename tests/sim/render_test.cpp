// SceneRenderer: the robot appears where the camera looks, disappears when it looks elsewhere,
// the scene holds one mocap body per robot body, and bad input is refused.
#include "ite/sim/render/scene_renderer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/core.h>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/robots/hexapod/damage.hpp"
#include "ite/robots/hexapod/model.hpp"

namespace {

namespace hx = ite::robots::hexapod;
using ite::sim::render::BodyPose;
using ite::sim::render::Image;
using ite::sim::render::RenderConfig;
using ite::sim::render::SceneRenderer;
using testing::HasSubstr;

std::vector<BodyPose> construction_poses(const ite::sim::RobotModel& m) {
  std::vector<BodyPose> poses;
  for (const auto& b : m.bodies) {
    poses.push_back({b.position_m, b.orientation});
  }
  return poses;
}

/// Pixels of the base's colour (blue: b clearly above r and g).
struct BluePixels {
  int count{0};
  double mean_x{0.0};
  double mean_y{0.0};
};

BluePixels blue_pixels(const Image& img) {
  BluePixels p;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::size_t i = 3U * (static_cast<std::size_t>(y) * img.width + x);
      const int r = img.rgb[i];
      const int g = img.rgb[i + 1];
      const int b = img.rgb[i + 2];
      if (b > 110 && b > r + 60 && b > g + 40) {
        ++p.count;
        p.mean_x += x;
        p.mean_y += y;
      }
    }
  }
  if (p.count > 0) {
    p.mean_x /= p.count;
    p.mean_y /= p.count;
  }
  return p;
}

RenderConfig small() {
  RenderConfig c;
  c.width = 160;
  c.height = 120;
  return c;
}

TEST(SceneRendererTest, TheRobotIsInTheMiddleOfTheImageWhereTheCameraLooks) {
  const ite::sim::RobotModel model = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  SceneRenderer r(model, ite::sim::WorldConfig{}, small());
  const std::vector<BodyPose> poses = construction_poses(model);
  const Image img = r.render(poses, model.bodies[0].position_m);
  ASSERT_EQ(img.rgb.size(), 160U * 120U * 3U);
  const BluePixels blue = blue_pixels(img);
  EXPECT_GT(blue.count, 200);  // the 0.24 m body at 1.3 m fills a good part of the view
  EXPECT_NEAR(blue.mean_x, 80.0, 16.0);
  EXPECT_NEAR(blue.mean_y, 60.0, 16.0);
}

TEST(SceneRendererTest, MovingTheRobotOutOfViewEmptiesTheImageOfIt) {
  const ite::sim::RobotModel model = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  SceneRenderer r(model, ite::sim::WorldConfig{}, small());
  std::vector<BodyPose> poses = construction_poses(model);
  const Eigen::Vector3d centre = model.bodies[0].position_m;
  const Image seen = r.render(poses, centre);
  for (BodyPose& p : poses) {
    p.position_m += Eigen::Vector3d(0.0, 8.0, 0.0);  // 8 m away, behind the camera's view
  }
  const Image gone = r.render(poses, centre);
  EXPECT_GT(blue_pixels(seen).count, 200);
  EXPECT_EQ(blue_pixels(gone).count, 0);
  // and the camera that follows it finds it again
  const Image found = r.render(poses, centre + Eigen::Vector3d(0.0, 8.0, 0.0));
  EXPECT_NEAR(blue_pixels(found).count, blue_pixels(seen).count,
              0.1 * blue_pixels(seen).count);
}

TEST(SceneRendererTest, SceneHasOneMocapBodyPerRobotBodyAndTheSlopedGround) {
  const ite::sim::RobotModel model = hx::build_model(hx::HexapodParams{},
                                                     hx::parse_damages({"missing:1"}));
  ite::sim::WorldConfig world;
  world.slope_rad = 10.0 * std::numbers::pi / 180.0;
  const std::string x = ite::sim::render::scene_mjcf(model, world, small());
  std::size_t count = 0;
  for (std::size_t at = x.find("mocap=\"true\""); at != std::string::npos;
       at = x.find("mocap=\"true\"", at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, model.bodies.size());
  // rotation about x by the slope: (cos(s/2), sin(s/2), 0, 0)
  const double h = world.slope_rad / 2.0;
  EXPECT_THAT(x, HasSubstr(fmt::format("quat=\"{:.9g} {:.9g} 0 0\"", std::cos(h), std::sin(h))));
}

TEST(SceneRendererTest, BadInputIsRefused) {
  const ite::sim::RobotModel model = hx::build_model(hx::HexapodParams{}, hx::Damage{});
  RenderConfig odd = small();
  odd.width = 161;
  EXPECT_THROW(SceneRenderer(model, ite::sim::WorldConfig{}, odd), ite::ConfigError);
  SceneRenderer r(model, ite::sim::WorldConfig{}, small());
  std::vector<BodyPose> poses = construction_poses(model);
  poses.pop_back();
  EXPECT_THROW((void)r.render(poses, Eigen::Vector3d::Zero()), std::invalid_argument);
  poses = construction_poses(model);
  poses[3].position_m.x() = std::nan("");
  EXPECT_THROW((void)r.render(poses, Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
