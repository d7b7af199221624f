#include "ite/sim/mujoco/mjcf.hpp"

#include <cctype>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"

namespace ite::sim::mujoco {

namespace {

constexpr std::string_view kConfig = "mujoco config";  // names the config in messages

/// shortest round-trip text of a double (the XML is what is simulated, to the last bit)
std::string num(double v) {
  return fmt::format("{}", v);
}

std::string vec(const Eigen::Vector3d& v) {
  return fmt::format("{} {} {}", num(v.x()), num(v.y()), num(v.z()));
}

std::string quat(const Eigen::Quaterniond& q) {
  return fmt::format("{} {} {} {}", num(q.w()), num(q.x()), num(q.y()), num(q.z()));
}

/// the XML attribute-safe form of a name (names come from our own models: letters, digits, _)
std::string xml_name(const std::string& name) {
  for (const char c : name) {
    ITE_CHECK(std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.',
              "to_mjcf: name '" + name + "' has a character MJCF names cannot hold here");
  }
  return name;
}

constexpr int kGroundBit = 1;
constexpr int kMaxLimbs = 29;  // limb bits 1..29, base bit 30

int limb_bit(int limb) {
  return 1 << (limb + 1);
}

struct Tree {
  std::vector<int> parent_joint;           // per body: the joint whose child it is, or -1
  std::vector<std::vector<int>> children;  // per body: child bodies
};

Tree make_tree(const RobotModel& model) {
  const std::size_t nb = model.bodies.size();
  Tree t{std::vector<int>(nb, -1), std::vector<std::vector<int>>(nb)};
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint& joint = model.joints[j];
    const auto child = static_cast<std::size_t>(joint.child_index);
    ITE_CHECK(child != 0, "to_mjcf: joint '" + joint.name + "' has the base as its child");
    ITE_CHECK(t.parent_joint[child] < 0,
              "to_mjcf: body '" + model.bodies[child].name
                  + "' is the child of two joints (MuJoCo needs a tree)");
    t.parent_joint[child] = static_cast<int>(j);
    t.children[static_cast<std::size_t>(joint.parent_index)].push_back(joint.child_index);
  }
  for (std::size_t b = 1; b < nb; ++b) {
    ITE_CHECK(t.parent_joint[b] >= 0, "to_mjcf: body '" + model.bodies[b].name
                                          + "' is not attached by a joint (MuJoCo needs a tree)");
  }
  return t;
}

class Writer {
 public:
  Writer(const RobotModel& model, const Tree& tree, const MujocoConfig& config)
      : model_(model), tree_(tree), config_(config) {}

  void body(int index, int depth, std::string& out) const {
    const Body& b = model_.bodies[static_cast<std::size_t>(index)];
    const std::string pad(static_cast<std::size_t>(2 * depth), ' ');
    const int pj = tree_.parent_joint[static_cast<std::size_t>(index)];
    Eigen::Vector3d pos = b.position_m;
    Eigen::Quaterniond q = b.orientation;
    if (pj >= 0) {
      const Body& p = model_.bodies[static_cast<std::size_t>(
          model_.joints[static_cast<std::size_t>(pj)].parent_index)];
      pos = p.orientation.conjugate() * (b.position_m - p.position_m);
      q = p.orientation.conjugate() * b.orientation;
    }
    out += fmt::format("{}<body name=\"{}\" pos=\"{}\" quat=\"{}\">\n", pad, xml_name(b.name),
                       vec(pos), quat(q.normalized()));
    if (pj < 0) {
      out += fmt::format("{}  <freejoint name=\"{}_free\"/>\n", pad, xml_name(b.name));
    } else {
      const Joint& j = model_.joints[static_cast<std::size_t>(pj)];
      const Eigen::Vector3d anchor = b.orientation.conjugate() * (j.anchor_m - b.position_m);
      // the ODE backend's servo angle (its Euler motor's) grows for a rotation of the child about
      // -axis: MuJoCo's hinge gets -axis so that angles, targets and stops mean the same
      const Eigen::Vector3d axis = b.orientation.conjugate() * (-j.axis);
      out += fmt::format(
          "{}  <joint name=\"{}\" type=\"hinge\" pos=\"{}\" axis=\"{}\" limited=\"true\" "
          "range=\"{} {}\" damping=\"{}\" armature=\"{}\"/>\n",
          pad, xml_name(j.name), vec(anchor), vec(axis), num(j.lower_rad), num(j.upper_rad),
          num(j.powered ? config_.servo_kv_nm_s : 0.0), num(config_.servo_armature_kg_m2));
    }
    int contype = 0;
    int conaffinity = kGroundBit;
    if (b.limb_index < 0) {
      contype = 1 << (kMaxLimbs + 1);
    } else {
      contype = limb_bit(b.limb_index);
      for (int l = 0; l < model_.num_limbs; ++l) {
        if (l != b.limb_index) {
          conaffinity |= limb_bit(l);
        }
      }
    }
    const std::string common = fmt::format(
        "mass=\"{}\" friction=\"{} 0 0\" condim=\"3\" contype=\"{}\" conaffinity=\"{}\"",
        num(b.mass_kg), num(b.friction), contype, conaffinity);
    if (b.shape.kind == Shape::Kind::kBox) {
      out += fmt::format("{}  <geom name=\"{}\" type=\"box\" size=\"{}\" {}/>\n", pad, geom_name(b),
                         vec(0.5 * b.shape.box_size_m), common);
    } else {
      const double half_cylinder = 0.5 * b.shape.total_length_m - b.shape.radius_m;
      if (half_cylinder > 0.0) {
        out += fmt::format("{}  <geom name=\"{}\" type=\"capsule\" size=\"{} {}\" {}/>\n", pad,
                           geom_name(b), num(b.shape.radius_m), num(half_cylinder), common);
      } else {
        out += fmt::format("{}  <geom name=\"{}\" type=\"sphere\" size=\"{}\" {}/>\n", pad,
                           geom_name(b), num(b.shape.radius_m), common);
      }
    }
    for (const int c : tree_.children[static_cast<std::size_t>(index)]) {
      body(c, depth + 1, out);
    }
    out += fmt::format("{}</body>\n", pad);
  }

 private:
  const RobotModel& model_;
  const Tree& tree_;
  const MujocoConfig& config_;
};

}  // namespace

void MujocoConfig::validate() const {
  require(std::isfinite(timestep_s) && timestep_s > 0.0 && timestep_s <= 0.015, kConfig,
          "timestep_s", timestep_s, "a value in (0, 0.015]");
  require(solver_iterations >= 1 && solver_iterations <= 1000, kConfig, "solver_iterations",
          solver_iterations, "an integer in [1, 1000]");
  require(std::isfinite(solver_tolerance) && solver_tolerance >= 0.0, kConfig, "solver_tolerance",
          solver_tolerance, ">= 0");
  require(std::isfinite(servo_kv_nm_s) && servo_kv_nm_s > 0.0 && servo_kv_nm_s <= 1000.0, kConfig,
          "servo_kv_nm_s", servo_kv_nm_s, "a value in (0, 1000]");
  require(std::isfinite(servo_armature_kg_m2) && servo_armature_kg_m2 >= 0.0, kConfig,
          "servo_armature_kg_m2", servo_armature_kg_m2, ">= 0");
}

std::string geom_name(const Body& body) {
  return body.name + "_geom";
}

std::string actuator_name(const Joint& joint) {
  return joint.name + "_servo";
}

std::string to_mjcf(const RobotModel& model, const WorldConfig& world, const MujocoConfig& config) {
  model.validate();
  world.validate();
  config.validate();
  ITE_CHECK(model.num_limbs <= kMaxLimbs, "to_mjcf: robot '" + model.name + "' has "
                                              + std::to_string(model.num_limbs)
                                              + " limbs, at most 29 are supported");
  const Tree tree = make_tree(model);
  std::string out;
  out += fmt::format("<mujoco model=\"{}\">\n", xml_name(model.name));
  out +=
      "  <!-- generated by ite from its robot model (src/ite/sim/mujoco/mjcf.cpp): this is "
      "exactly what ite simulates -->\n";
  out += "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n";
  out += fmt::format(
      "  <option timestep=\"{}\" gravity=\"0 0 {}\" integrator=\"Euler\" solver=\"Newton\" "
      "iterations=\"{}\" tolerance=\"{}\" cone=\"pyramidal\"/>\n",
      num(config.timestep_s), num(-world.gravity_mps2), config.solver_iterations,
      num(config.solver_tolerance));
  out += "  <worldbody>\n";
  // the ground: the plane's normal is (0, sin(-slope), cos(-slope)), as in the ODE backend;
  // friction 0 so that the robot geom's friction (MuJoCo takes the larger) is the contact's
  out += fmt::format(
      "    <geom name=\"{}\" type=\"plane\" size=\"0 0 1\" axisangle=\"1 0 0 {}\" "
      "friction=\"0 0 0\" condim=\"3\" contype=\"{}\" conaffinity=\"{}\"/>\n",
      kGroundGeomName, num(world.slope_rad), kGroundBit, ~kGroundBit & 0x7fffffff);
  const Writer writer(model, tree, config);
  std::string bodies;
  writer.body(0, 2, bodies);
  out += bodies;
  out += "  </worldbody>\n";
  bool any_powered = false;
  for (const Joint& j : model.joints) {
    any_powered = any_powered || j.powered;
  }
  if (any_powered) {
    out += "  <actuator>\n";
    for (const Joint& j : model.joints) {
      if (j.powered) {
        out +=
            fmt::format("    <motor name=\"{}\" joint=\"{}\" gear=\"1\" ctrllimited=\"false\"/>\n",
                        actuator_name(j), j.name);
      }
    }
    out += "  </actuator>\n";
  }
  out += "</mujoco>\n";
  return out;
}

}  // namespace ite::sim::mujoco
