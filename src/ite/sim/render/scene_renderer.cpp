#include "ite/sim/render/scene_renderer.hpp"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <algorithm>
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

namespace {

/// An offscreen OSMesa context with MuJoCo's renderer for one model, which it owns.
struct Offscreen {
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
  RenderConfig config;

  Offscreen() = default;
  Offscreen(const Offscreen&) = delete;
  Offscreen& operator=(const Offscreen&) = delete;
  Offscreen(Offscreen&&) = delete;
  Offscreen& operator=(Offscreen&&) = delete;

  ~Offscreen() {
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

  void make_current() {
    if (OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, config.width, config.height)
        == 0) {
      throw SimError("OSMesaMakeCurrent failed: cannot use the offscreen OpenGL context");
    }
  }

  /// Creates the OpenGL context (call first; the model's renderer needs it current).
  void make_gl(const RenderConfig& c) {
    c.validate();
    config = c;
    gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (gl == nullptr) {
      throw SimError("OSMesaCreateContextExt failed: no offscreen OpenGL context (is Mesa's "
                     "libosmesa6 installed?)");
    }
    gl_buffer.assign(static_cast<std::size_t>(config.width)
                         * static_cast<std::size_t>(config.height) * 4U,
                     0);
    make_current();
  }

  /// Takes `model` (owned from here on) and makes its scene and renderer.
  void open(mjModel* model) {
    m = model;
    // the offscreen buffer must hold the image, whatever the model's <visual> asks
    m->vis.global.offwidth = std::max(m->vis.global.offwidth, config.width);
    m->vis.global.offheight = std::max(m->vis.global.offheight, config.height);
    d = mj_makeData(m);
    mj_forward(m, d);
    mjv_defaultScene(&scene);
    mjv_defaultCamera(&camera);
    mjv_defaultOption(&option);
    mjr_defaultContext(&context);
    mjv_makeScene(m, &scene, 2000);
    scene_made = true;
    mjr_makeContext(m, &context, mjFONTSCALE_100);
    context_made = true;
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    if (context.offWidth < config.width || context.offHeight < config.height) {
      throw SimError(fmt::format("MuJoCo's offscreen buffer is {} x {}, smaller than {} x {}",
                                 context.offWidth, context.offHeight, config.width,
                                 config.height));
    }
    camera.type = mjCAMERA_FREE;
    camera.distance = config.camera_distance_m;
    camera.azimuth = config.camera_azimuth_deg;
    camera.elevation = config.camera_elevation_deg;
  }

  /// Draws the model as `d` holds it (positions computed), the camera looking at `look_at`.
  Image draw(const Eigen::Vector3d& look_at, const std::string& caption) {
    for (int k = 0; k < 3; ++k) {
      camera.lookat[k] = look_at[k];
    }
    mjv_updateScene(m, d, &option, nullptr, &camera, mjCAT_ALL, &scene);
    const mjrRect viewport{0, 0, config.width, config.height};
    mjr_render(viewport, &scene, &context);
    if (!caption.empty()) {
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, caption.c_str(), nullptr, &context);
    }
    Image img;
    img.width = config.width;
    img.height = config.height;
    const auto row = static_cast<std::size_t>(config.width) * 3U;
    std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(config.height));
    mjr_readPixels(bottom_up.data(), nullptr, viewport, &context);
    img.rgb.resize(bottom_up.size());
    for (std::size_t y = 0; y < static_cast<std::size_t>(config.height); ++y) {
      std::memcpy(img.rgb.data() + y * row,
                  bottom_up.data() + (static_cast<std::size_t>(config.height) - 1 - y) * row,
                  row);
    }
    return img;
  }
};

}  // namespace

struct SceneRenderer::Impl {
  Offscreen view;
};

SceneRenderer::SceneRenderer(const RobotModel& model, const WorldConfig& world,
                             const RenderConfig& config)
    : config_(config), mjcf_(scene_mjcf(model, world, config)),
      num_bodies_(model.bodies.size()), impl_(std::make_unique<Impl>()) {
  Offscreen& s = impl_->view;
  s.make_gl(config_);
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
  mjModel* m = mj_loadXML(name, &vfs, error.data(), static_cast<int>(error.size()));
  mj_deleteVFS(&vfs);
  if (m == nullptr) {
    throw SimError(fmt::format("MuJoCo cannot load the render scene: {}", error.data()));
  }
  s.open(m);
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
  Offscreen& s = impl_->view;
  s.make_current();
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
  return s.draw(look_at, caption);
}

struct ModelRenderer::Impl {
  Offscreen view;
};

ModelRenderer::ModelRenderer(const mjModel_* model, const RenderConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  if (model == nullptr) {
    throw std::invalid_argument("ModelRenderer: no model");
  }
  Offscreen& s = impl_->view;
  s.make_gl(config_);
  mjModel* copy = mj_copyModel(nullptr, model);
  if (copy == nullptr) {
    throw SimError("MuJoCo could not copy the model to render");
  }
  if (copy->nlight == 0) {
    // a model without lights has only MuJoCo's dim default headlight: brighten it
    for (int k = 0; k < 3; ++k) {
      copy->vis.headlight.ambient[k] = std::max(copy->vis.headlight.ambient[k], 0.35F);
      copy->vis.headlight.diffuse[k] = std::max(copy->vis.headlight.diffuse[k], 0.6F);
    }
  }
  s.open(copy);
  num_qpos_ = static_cast<std::size_t>(copy->nq);
}

ModelRenderer::~ModelRenderer() = default;

Image ModelRenderer::render(std::span<const double> qpos, const Eigen::Vector3d& look_at,
                            const std::string& caption) {
  if (qpos.size() != num_qpos_) {
    throw std::invalid_argument(fmt::format("ModelRenderer::render: {} qpos values, the model "
                                            "has nq = {}",
                                            qpos.size(), num_qpos_));
  }
  if (!look_at.allFinite()) {
    throw std::invalid_argument("ModelRenderer::render: the camera target is not finite");
  }
  for (std::size_t i = 0; i < qpos.size(); ++i) {
    if (!std::isfinite(qpos[i])) {
      throw std::invalid_argument(fmt::format("ModelRenderer::render: qpos[{}] is not finite", i));
    }
  }
  Offscreen& s = impl_->view;
  s.make_current();
  std::copy(qpos.begin(), qpos.end(), s.d->qpos);
  mj_forward(s.m, s.d);  // positions, and the lights and cameras that follow bodies
  return s.draw(look_at, caption);
}

Eigen::Vector3d ModelRenderer::body_position(std::span<const double> qpos, int body) {
  Offscreen& s = impl_->view;
  if (qpos.size() != num_qpos_ || body < 0 || body >= s.m->nbody) {
    throw std::invalid_argument(fmt::format("ModelRenderer::body_position: {} qpos values (nq = "
                                            "{}), body {} of {}",
                                            qpos.size(), num_qpos_, body, s.m->nbody));
  }
  std::copy(qpos.begin(), qpos.end(), s.d->qpos);
  mj_kinematics(s.m, s.d);
  const mjtNum* x = s.d->xpos + 3 * body;
  return {x[0], x[1], x[2]};
}

}  // namespace ite::sim::render
