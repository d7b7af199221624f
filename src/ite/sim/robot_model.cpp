#include "ite/sim/robot_model.hpp"

#include <cmath>

#include "ite/core/check.hpp"

namespace ite::sim {

double RobotModel::total_mass_kg() const {
  double m = 0.0;
  for (const Body& b : bodies) {
    m += b.mass_kg;
  }
  return m;
}

void RobotModel::validate() const {
  ITE_CHECK(!bodies.empty(), "RobotModel '" + name + "': no bodies");
  ITE_CHECK(bodies[0].limb_index == -1, "RobotModel '" + name + "': bodies[0] must be the base");
  const int nb = static_cast<int>(bodies.size());
  for (const Body& b : bodies) {
    ITE_CHECK(std::isfinite(b.mass_kg) && b.mass_kg > 0.0,
              "RobotModel '" + name + "': body '" + b.name + "' has mass "
                  + std::to_string(b.mass_kg) + ", expected > 0");
    ITE_CHECK(b.limb_index >= -1 && b.limb_index < num_limbs,
              "RobotModel '" + name + "': body '" + b.name + "' has limb index "
                  + std::to_string(b.limb_index));
    ITE_CHECK(b.position_m.allFinite(), "RobotModel '" + name + "': body '" + b.name
                                            + "' has a non-finite position");
    ITE_CHECK(std::isfinite(b.friction) && b.friction >= 0.0,
              "RobotModel '" + name + "': body '" + b.name + "' has friction "
                  + std::to_string(b.friction) + ", expected >= 0");
    if (b.shape.kind == Shape::Kind::kBox) {
      ITE_CHECK((b.shape.box_size_m.array() > 0.0).all(),
                "RobotModel '" + name + "': box '" + b.name + "' needs positive sizes");
    } else {
      ITE_CHECK(b.shape.radius_m > 0.0 && b.shape.total_length_m >= 2.0 * b.shape.radius_m,
                "RobotModel '" + name + "': capsule '" + b.name + "' has radius "
                    + std::to_string(b.shape.radius_m) + " and total length "
                    + std::to_string(b.shape.total_length_m)
                    + ", expected radius > 0 and length >= 2 radius");
    }
  }
  for (const Joint& j : joints) {
    ITE_CHECK(j.parent_index >= 0 && j.parent_index < nb && j.child_index >= 0
                  && j.child_index < nb && j.parent_index != j.child_index,
              "RobotModel '" + name + "': joint '" + j.name + "' connects bodies "
                  + std::to_string(j.parent_index) + " and " + std::to_string(j.child_index));
    ITE_CHECK(std::abs(j.axis.norm() - 1.0) < 1e-9,
              "RobotModel '" + name + "': joint '" + j.name + "' axis is not a unit vector");
    ITE_CHECK(j.channel >= 0 && j.channel < num_channels,
              "RobotModel '" + name + "': joint '" + j.name + "' has channel "
                  + std::to_string(j.channel) + ", expected 0.."
                  + std::to_string(num_channels - 1));
    ITE_CHECK(j.lower_rad <= j.upper_rad,
              "RobotModel '" + name + "': joint '" + j.name + "' has lower stop above upper");
  }
}

}  // namespace ite::sim
