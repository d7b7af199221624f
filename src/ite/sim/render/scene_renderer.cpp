#include "ite/sim/render/scene_renderer.hpp"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fmt/core.h>
#include <stdexcept>

#include "ite/core/error.hpp"

namespace ite::sim::render {

void RenderConfig::validate() const {
  auto check = [](bool ok, const char* field, double value, const char* expected) {
    if (!ok) {
      throw ConfigError(fmt::format("render.{} = {}: expected {}", field, value, expected));
    }
  };
  check(width >= 16 && width <= 4096, "width", width, "16..4096 pixels");
  check(height >= 16 && height <= 4096, "height", height, "16..4096 pixels");
  check(width % 2 == 0, "width", width, "an even number of pixels (video encoders need it)");
  check(height % 2 == 0, "height", height, "an even number of pixels (video encoders need it)");
  check(std::isfinite(camera_distance_m) && camera_distance_m > 0.05 && camera_distance_m < 100,
        "camera_distance_m", camera_distance_m, "0.05..100 m");
  check(std::isfinite(camera_azimuth_deg), "camera_azimuth_deg", camera_azimuth_deg,
        "a finite angle");
  check(std::isfinite(camera_elevation_deg) && camera_elevation_deg >= -90 &&
            camera_elevation_deg <= 90,
        "camera_elevation_deg", camera_elevation_deg, "-90..90 degrees");
  check(std::isfinite(field_of_view_deg) && field_of_view_deg >= 5 && field_of_view_deg <= 120,
        "field_of_view_deg", field_of_view_deg, "5..120 degrees");
}

namespace {

std::string quat_attr(const Eigen::Quaterniond& q) {
  return fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}", q.w(), q.x(), q.y(), q.z());
}

std::string vec_attr(const Eigen::Vector3d& v) {
  return fmt::format("{:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z());
}

}  // namespace

std::string scene_mjcf(const RobotModel& model, const WorldConfig& world,
                       const RenderConfig& config) {
  config.validate();
  model.validate();
  std::string x;
  x += fmt::format("<mujoco model=\"ite scene: {}\">\n", model.name);
  x += fmt::format("  <visual>\n    <global offwidth=\"{}\" offheight=\"{}\" fovy=\"{}\"/>\n"
                   "    <quality shadowsize=\"2048\"/>\n    <map znear=\"0.01\" zfar=\"50\"/>\n"
                   "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.4 0.4 0.4\"/>\n"
                   "  </visual>\n",
                   config.width, config.height, config.field_of_view_deg);
  x += "  <asset>\n"
       "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.55 0.65 0.8\" "
       "rgb2=\"0.95 0.96 1\" width=\"256\" height=\"256\"/>\n"
       "    <texture name=\"checker\" type=\"2d\" builtin=\"checker\" rgb1=\"0.78 0.78 0.74\" "
       "rgb2=\"0.6 0.6 0.56\" width=\"256\" height=\"256\"/>\n"
       "    <material name=\"ground\" texture=\"checker\" texrepeat=\"5 5\" texuniform=\"true\" "
       "reflectance=\"0.05\"/>\n"
       "  </asset>\n  <worldbody>\n"
       "    <light directional=\"true\" pos=\"0 0 6\" dir=\"-0.3 -0.4 -1\" castshadow=\"true\" "
       "diffuse=\"0.7 0.7 0.7\"/>\n";
  // the ground's normal is (0, sin(-slope), cos(-slope)): the plane rotated about x by the slope
  const Eigen::Quaterniond ground(Eigen::AngleAxisd(world.slope_rad, Eigen::Vector3d::UnitX()));
  x += fmt::format("    <geom name=\"ground\" type=\"plane\" size=\"20 20 0.1\" "
                   "material=\"ground\" quat=\"{}\"/>\n",
                   quat_attr(ground));
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& b = model.bodies[i];
    const char* rgba = b.limb_index < 0 ? "0.2 0.38 0.75 1" : (b.is_foot ? "0.85 0.45 0.15 1"
                                                                         : "0.72 0.72 0.74 1");
    std::string geom;
    if (b.shape.kind == Shape::Kind::kBox) {
      geom = fmt::format("type=\"box\" size=\"{}\"", vec_attr(b.shape.box_size_m / 2.0));
    } else {
      const double half = std::max(0.0, b.shape.total_length_m / 2.0 - b.shape.radius_m);
      geom = fmt::format("type=\"capsule\" size=\"{:.9g} {:.9g}\"", b.shape.radius_m, half);
    }
    x += fmt::format("    <body name=\"b{}\" mocap=\"true\" pos=\"{}\" quat=\"{}\">"
                     "<geom {} rgba=\"{}\" contype=\"0\" conaffinity=\"0\"/></body>\n",
                     i, vec_attr(b.position_m), quat_attr(b.orientation), geom, rgba);
  }
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

struct SceneRenderer::Impl {
  OSMesaContext gl{nullptr};
  std::vector<std::uint8_t> gl_buffer;  // OSMesa's default framebuffer (unused: we draw offscreen)
  mjModel* m{nullptr};
  mjData* d{nullptr};
  mjvScene scene{};
  mjvCamera camera{};
  mjvOption option{};
  mjrContext context{};
  bool context_made{false};
  bool scene_made{false};

  ~Impl() {
    if (gl != nullptr) {
      OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, 1, 1);
    }
    if (context_made) {
      mjr_freeContext(&context);
    }
    if (scene_made) {
      mjv_freeScene(&scene);
    }
    if (d != nullptr) {
      mj_deleteData(d);
    }
    if (m != nullptr) {
      mj_deleteModel(m);
    }
    if (gl != nullptr) {
      OSMesaDestroyContext(gl);
    }
  }

  void make_current(int width, int height) {
    if (OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, width, height) == 0) {
      throw SimError("OSMesaMakeCurrent failed: cannot use the offscreen OpenGL context");
    }
  }
};

SceneRenderer::SceneRenderer(const RobotModel& model, const WorldConfig& world,
                             const RenderConfig& config)
    : config_(config), mjcf_(scene_mjcf(model, world, config)),
      num_bodies_(model.bodies.size()), impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (s.gl == nullptr) {
    throw SimError("OSMesaCreateContextExt failed: no offscreen OpenGL context (is Mesa's "
                   "libosmesa6 installed?)");
  }
  s.gl_buffer.assign(static_cast<std::size_t>(config_.width) *
                         static_cast<std::size_t>(config_.height) * 4U,
                     0);
  s.make_current(config_.width, config_.height);

  // the scene through MuJoCo's virtual file system: nothing on disk
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "ite_scene.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(mjcf_.size())) != 0) {
    mj_deleteVFS(&vfs);
    throw SimError("MuJoCo: cannot make the scene's in-memory file");
  }
  const int file = mj_findFileVFS(&vfs, name);
  std::memcpy(vfs.filedata[file], mjcf_.data(), mjcf_.size());
  std::array<char, 1024> error{};
  s.m = mj_loadXML(name, &vfs, error.data(), static_cast<int>(error.size()));
  mj_deleteVFS(&vfs);
  if (s.m == nullptr) {
    throw SimError(fmt::format("MuJoCo cannot load the render scene: {}", error.data()));
  }
  s.d = mj_makeData(s.m);
  mj_forward(s.m, s.d);
  mjv_defaultScene(&s.scene);
  mjv_defaultCamera(&s.camera);
  mjv_defaultOption(&s.option);
  mjr_defaultContext(&s.context);
  mjv_makeScene(s.m, &s.scene, 2000);
  s.scene_made = true;
  mjr_makeContext(s.m, &s.context, mjFONTSCALE_100);
  s.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &s.context);
  if (s.context.offWidth < config_.width || s.context.offHeight < config_.height) {
    throw SimError(fmt::format("MuJoCo's offscreen buffer is {} x {}, smaller than {} x {}",
                               s.context.offWidth, s.context.offHeight, config_.width,
                               config_.height));
  }
  s.camera.type = mjCAMERA_FREE;
  s.camera.distance = config_.camera_distance_m;
  s.camera.azimuth = config_.camera_azimuth_deg;
  s.camera.elevation = config_.camera_elevation_deg;
}

SceneRenderer::~SceneRenderer() = default;

Image SceneRenderer::render(std::span<const BodyPose> poses, const Eigen::Vector3d& look_at,
                            const std::string& caption) {
  if (poses.size() != num_bodies_) {
    throw std::invalid_argument(fmt::format("SceneRenderer::render: {} poses for {} bodies",
                                            poses.size(), num_bodies_));
  }
  if (!look_at.allFinite()) {
    throw std::invalid_argument("SceneRenderer::render: the camera target is not finite");
  }
  Impl& s = *impl_;
  s.make_current(config_.width, config_.height);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const BodyPose& p = poses[i];
    if (!p.position_m.allFinite() || !p.orientation.coeffs().allFinite()) {
      throw std::invalid_argument(
          fmt::format("SceneRenderer::render: body {} has a non-finite pose", i));
    }
    const Eigen::Quaterniond q = p.orientation.normalized();
    mjtNum* pos = s.d->mocap_pos + 3 * i;
    mjtNum* quat = s.d->mocap_quat + 4 * i;
    pos[0] = p.position_m.x();
    pos[1] = p.position_m.y();
    pos[2] = p.position_m.z();
    quat[0] = q.w();
    quat[1] = q.x();
    quat[2] = q.y();
    quat[3] = q.z();
  }
  mj_forward(s.m, s.d);
  for (int k = 0; k < 3; ++k) {
    s.camera.lookat[k] = look_at[k];
  }
  mjv_updateScene(s.m, s.d, &s.option, nullptr, &s.camera, mjCAT_ALL, &s.scene);
  const mjrRect viewport{0, 0, config_.width, config_.height};
  mjr_render(viewport, &s.scene, &s.context);
  if (!caption.empty()) {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, caption.c_str(), nullptr, &s.context);
  }
  Image img;
  img.width = config_.width;
  img.height = config_.height;
  const auto row = static_cast<std::size_t>(config_.width) * 3U;
  std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(config_.height));
  mjr_readPixels(bottom_up.data(), nullptr, viewport, &s.context);
  img.rgb.resize(bottom_up.size());
  for (std::size_t y = 0; y < static_cast<std::size_t>(config_.height); ++y) {
    std::memcpy(img.rgb.data() + y * row,
                bottom_up.data() + (static_cast<std::size_t>(config_.height) - 1 - y) * row, row);
  }
  return img;
}

}  // namespace ite::sim::render
