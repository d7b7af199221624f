#include "ite/robots/hexapod/model.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "ite/robots/hexapod/controller.hpp"

namespace ite::robots::hexapod {

namespace {

/// rotation taking the capsule's local z axis onto `direction`
Eigen::Quaterniond along(const Eigen::Vector3d& direction) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), direction.normalized());
}

sim::Body capsule(std::string name, const Segment& s, const Eigen::Vector3d& centre,
                  const Eigen::Quaterniond& orientation, int leg, double friction) {
  sim::Body b;
  b.name = std::move(name);
  b.shape.kind = sim::Shape::Kind::kCapsule;
  b.shape.radius_m = s.radius_m;
  b.shape.total_length_m = s.total_length_m;
  b.mass_kg = s.mass_kg;
  b.position_m = centre;
  b.orientation = orientation;
  b.limb_index = leg;
  b.friction = friction;
  return b;
}

}  // namespace

sim::RobotModel build_model(const HexapodParams& p, const Damage& damage) {
  damage.validate();
  sim::RobotModel model;
  model.name = "hexapod";
  model.num_channels = kNumJoints;
  model.num_limbs = kNumLegs;

  const double body_z = p.drop_height_m + p.tibia.total_length_m + p.clearance_m;
  sim::Body body;
  body.name = "body";
  body.shape.kind = sim::Shape::Kind::kBox;
  body.shape.box_size_m = {p.body_size_x_m, p.body_size_y_m, p.body_size_z_m};
  body.mass_kg = p.body_mass_kg;
  body.position_m = {0.0, 0.0, body_z};
  body.friction = p.friction;
  model.bodies.push_back(body);

  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (damage.is_missing(leg)) {
      continue;
    }
    Segment tibia = p.tibia;
    double tip_friction = p.friction;
    bool powered = true;
    for (const LegDamage& d : damage.legs) {
      if (d.leg != leg) {
        continue;
      }
      switch (d.kind) {
        case LegDamage::Kind::kShortened:
          tibia.total_length_m *= d.factor;
          tibia.mass_kg *= d.factor;
          break;
        case LegDamage::Kind::kUnpowered:
          powered = false;
          break;
        case LegDamage::Kind::kRepaired:
          tibia.total_length_m -= kRepairedTibiaShorteningM;
          tibia.radius_m = kRepairedTipRadiusM;
          tip_friction = kRepairedTipFriction;
          break;
        case LegDamage::Kind::kMissing:
          break;
      }
    }
    // a capsule cannot be shorter than its diameter: it becomes a sphere
    tibia.radius_m = std::min(tibia.radius_m, tibia.total_length_m / 2.0);

    const LegMount& m = p.mounts[static_cast<std::size_t>(leg)];
    const Eigen::Vector3d radial(std::sin(m.angle_rad), std::cos(m.angle_rad), 0.0);
    const Eigen::Vector3d tangent(std::cos(m.angle_rad), -std::sin(m.angle_rad), 0.0);
    const Eigen::Vector3d attach(m.x_m, m.y_m, body_z);
    const Eigen::Vector3d knee = attach + p.coxa.total_length_m * radial;
    const Eigen::Vector3d ankle = knee + p.femur.total_length_m * radial;
    const Eigen::Quaterniond horizontal = along(radial);

    const int base = static_cast<int>(model.bodies.size());
    model.bodies.push_back(capsule(fmt::format("coxa{}", leg), p.coxa,
                                   attach + 0.5 * p.coxa.total_length_m * radial, horizontal,
                                   leg, p.friction));
    model.bodies.push_back(capsule(fmt::format("femur{}", leg), p.femur,
                                   knee + 0.5 * p.femur.total_length_m * radial, horizontal,
                                   leg, p.friction));
    sim::Body tib = capsule(fmt::format("tibia{}", leg), tibia,
                            ankle - 0.5 * tibia.total_length_m * Eigen::Vector3d::UnitZ(),
                            Eigen::Quaterniond::Identity(), leg, tip_friction);
    tib.is_foot = true;
    model.bodies.push_back(tib);

    const auto add_joint = [&](const char* name, int parent, int child,
                               const Eigen::Vector3d& anchor, const Eigen::Vector3d& axis,
                               int k) {
      sim::Joint j;
      j.name = fmt::format("{}{}", name, leg);
      j.parent_index = parent;
      j.child_index = child;
      j.anchor_m = anchor;
      j.axis = axis;
      j.lower_rad = -p.joint_limit_rad;
      j.upper_rad = p.joint_limit_rad;
      j.channel = 3 * leg + k;
      j.powered = powered;
      model.joints.push_back(j);
    };
    add_joint("hip", 0, base, attach, Eigen::Vector3d::UnitZ(), 0);
    add_joint("knee", base, base + 1, knee, tangent, 1);
    add_joint("ankle", base + 1, base + 2, ankle, tangent, 2);
  }
  model.validate();
  return model;
}

}  // namespace ite::robots::hexapod
