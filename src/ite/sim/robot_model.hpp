#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ite::sim {

/// Collision shape of a rigid body, in the body frame (centred on the body's centre of mass).
struct Shape {
  enum class Kind { kBox, kCapsule };
  Kind kind{Kind::kBox};
  Eigen::Vector3d box_size_m{Eigen::Vector3d::Zero()};  ///< full edge lengths (box only)
  double radius_m{0.0};                                  ///< capsule radius
  double total_length_m{0.0};  ///< capsule length including both caps, along the local z axis
};

/// A rigid body with uniform density, placed in its construction pose.
struct Body {
  std::string name;
  Shape shape;
  double mass_kg{0.0};
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};           ///< centre, world frame
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};  ///< body frame -> world frame
  /// -1 for the base (the trunk); otherwise the limb the body belongs to
  int limb_index{-1};
  /// its ground contacts count as the limb's foot contacts (the descriptor's contacts)
  bool is_foot{false};
  double friction{0.8};  ///< Coulomb friction against the ground
};

/// A powered hinge between two bodies (a servo), or a passive one.
struct Joint {
  std::string name;
  int parent_index{0};  ///< body index
  int child_index{0};   ///< body index
  Eigen::Vector3d anchor_m{Eigen::Vector3d::Zero()};  ///< world frame, construction pose
  Eigen::Vector3d axis{Eigen::Vector3d::UnitZ()};     ///< unit vector, world frame
  double lower_rad{-1.5707963267948966};              ///< stop, relative to the construction pose
  double upper_rad{1.5707963267948966};
  /// index into the target vector given to `Plant::set_targets`
  int channel{0};
  /// false: no motor torque, the joint swings freely between its stops
  bool powered{true};
};

/// The immutable description of a robot (the Model of MuJoCo's Model/Data split): built once,
/// shared by `const&` between the per-thread plants.
struct RobotModel {
  std::string name;
  std::vector<Body> bodies;  ///< bodies[0] is the base
  std::vector<Joint> joints;
  int num_channels{0};  ///< size of the target vector
  int num_limbs{0};

  [[nodiscard]] double total_mass_kg() const;

  /// Checks indices, masses, shapes and axes.
  /// @throws std::invalid_argument naming the first inconsistent element
  void validate() const;
};

}  // namespace ite::sim
