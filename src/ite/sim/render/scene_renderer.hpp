#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ite/sim/plant.hpp"
#include "ite/sim/robot_model.hpp"

struct mjModel_;

namespace ite::sim::render {

/// Image size and camera. The camera follows a point (the robot's base) from a fixed direction.
struct RenderConfig {
  int width{640};
  int height{480};
  double camera_distance_m{1.3};
  double camera_azimuth_deg{135.0};   ///< MuJoCo's azimuth: 90 looks along +y
  double camera_elevation_deg{-25.0};  ///< negative = from above
  double field_of_view_deg{45.0};

  /// @throws ite::ConfigError naming the field, value and expected range
  void validate() const;
};

/// A body's pose in the world.
struct BodyPose {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};
};

/// An RGB image, rows from the top, 3 bytes per pixel.
struct Image {
  int width{0};
  int height{0};
  std::vector<std::uint8_t> rgb;
};

/// Draws a robot on its ground with MuJoCo's renderer in an offscreen OSMesa context (software
/// rendering: no display, no window, no GPU). The robot's bodies become MuJoCo mocap bodies placed
/// at the given poses, so the physics that moved them does not matter. One renderer per thread;
/// `render()` makes its context current on the calling thread.
class SceneRenderer {
 public:
  /// @param model the robot drawn (bodies and shapes; the base in blue, legs grey, feet dark)
  /// @param world its ground (the slope tilts the checkered plane)
  /// @throws ite::ConfigError for a bad config; ite::SimError when MuJoCo cannot load the scene
  ///         or no offscreen OpenGL context can be made (the message says why)
  SceneRenderer(const RobotModel& model, const WorldConfig& world, const RenderConfig& config);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;
  SceneRenderer(SceneRenderer&&) = delete;
  SceneRenderer& operator=(SceneRenderer&&) = delete;

  /// Renders the bodies in `poses` (RobotModel::bodies order) with the camera looking at
  /// `look_at`, and `caption` (lines separated by '\n') in the top-left corner when not empty.
  /// @throws std::invalid_argument if poses.size() differs from the model's body count or a
  ///         pose is not finite
  [[nodiscard]] Image render(std::span<const BodyPose> poses, const Eigen::Vector3d& look_at,
                             const std::string& caption = {});

  /// The MJCF of the scene (the robot as mocap bodies, the ground, lights).
  [[nodiscard]] const std::string& mjcf() const { return mjcf_; }

  [[nodiscard]] const RenderConfig& config() const { return config_; }

 private:
  struct Impl;
  RenderConfig config_;
  std::string mjcf_;
  std::size_t num_bodies_{0};
  std::unique_ptr<Impl> impl_;
};

/// Draws a MuJoCo model as it is (a user's MJCF robot with its own geoms, materials, lights and
/// floor) in given configurations, offscreen as SceneRenderer. Geoms in group 5 (hidden by
/// MuJoCo's default visual options) are not drawn: the ghosts of removed bodies. One renderer per
/// thread.
class ModelRenderer {
 public:
  /// @param model copied: the renderer does not keep it
  /// @throws ite::ConfigError for a bad config; ite::SimError when no offscreen OpenGL context
  ///         can be made
  ModelRenderer(const mjModel_* model, const RenderConfig& config);
  ~ModelRenderer();
  ModelRenderer(const ModelRenderer&) = delete;
  ModelRenderer& operator=(const ModelRenderer&) = delete;
  ModelRenderer(ModelRenderer&&) = delete;
  ModelRenderer& operator=(ModelRenderer&&) = delete;

  /// Renders the model at `qpos` (nq values) with the camera looking at `look_at`.
  /// @throws std::invalid_argument on a wrong count or a non-finite value
  [[nodiscard]] Image render(std::span<const double> qpos, const Eigen::Vector3d& look_at,
                             const std::string& caption = {});

  /// The world position of body `body` at `qpos` (for a camera that follows the robot).
  /// @throws std::invalid_argument on a wrong count or body index
  [[nodiscard]] Eigen::Vector3d body_position(std::span<const double> qpos, int body);

  [[nodiscard]] std::size_t num_qpos() const { return num_qpos_; }

 private:
  struct Impl;
  RenderConfig config_;
  std::size_t num_qpos_{0};
  std::unique_ptr<Impl> impl_;
};

/// The scene's MJCF for a robot and a world (what SceneRenderer loads).
[[nodiscard]] std::string scene_mjcf(const RobotModel& model, const WorldConfig& world,
                                     const RenderConfig& config);

}  // namespace ite::sim::render
