#include "ite/robots/arm/arm.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/rng.hpp"

namespace ite::robots::arm {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) {
    s.remove_suffix(1);
  }
  return std::string(s);
}

// a full-string number, or nothing
bool parse_double(const std::string& text, double& out) {
  const std::optional<double> v = parse_real(text);  // the one number grammar (README)
  if (v) {
    out = *v;
  }
  return v.has_value();
}

bool parse_int(const std::string& text, int& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return !text.empty() && ec == std::errc() && ptr == end;
}

[[noreturn]] void bad_damage(std::string_view spec, const std::string& problem) {
  throw ConfigError(
      fmt::format("--damage '{}': {}; expected stuck:J[:DEG] or offset:J[:DEG] "
                  "with J a joint in 0..7 (counted from the base) and DEG in "
                  "degrees (default 45), e.g. stuck:5 or offset:2:30",
                  spec, problem));
}

JointDamage parse_one(std::string_view spec) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = spec.find(':', start);
    parts.push_back(
        trim(spec.substr(start, colon == std::string_view::npos ? colon : colon - start)));
    if (colon == std::string_view::npos) {
      break;
    }
    start = colon + 1;
  }
  JointDamage d;
  if (parts[0] == "stuck") {
    d.kind = JointDamage::Kind::kStuck;
  } else if (parts[0] == "offset") {
    d.kind = JointDamage::Kind::kOffset;
  } else {
    bad_damage(spec, fmt::format("unknown damage '{}'", parts[0]));
  }
  if (parts.size() < 2 || parts.size() > 3) {
    bad_damage(spec, fmt::format("{} field(s)", parts.size()));
  }
  if (!parse_int(parts[1], d.joint) || d.joint < 0 || d.joint >= kNumJoints) {
    bad_damage(spec, fmt::format("joint '{}' is not in 0..7", parts[1]));
  }
  if (parts.size() == 3 && !parse_double(parts[2], d.angle_deg)) {
    bad_damage(spec, fmt::format("angle '{}' is not a number of degrees", parts[2]));
  }
  return d;
}

}  // namespace

std::string Damage::to_string() const {
  if (joints.empty()) {
    return "intact";
  }
  std::string out;
  for (const JointDamage& d : joints) {
    out +=
        fmt::format("{}{}:{}:{}", out.empty() ? "" : ",",
                    d.kind == JointDamage::Kind::kStuck ? "stuck" : "offset", d.joint, d.angle_deg);
  }
  return out;
}

void Damage::validate() const {
  std::array<bool, kNumJoints> seen{};
  for (const JointDamage& d : joints) {
    const char* kind = d.kind == JointDamage::Kind::kStuck ? "stuck" : "offset";
    if (d.joint < 0 || d.joint >= kNumJoints) {
      throw ConfigError(
          fmt::format("arm damage {}: joint = {}, expected a joint in 0..7", kind, d.joint));
    }
    const double limit = d.kind == JointDamage::Kind::kStuck ? 90.0 : 180.0;
    if (!std::isfinite(d.angle_deg) || std::abs(d.angle_deg) > limit) {
      throw ConfigError(fmt::format(
          "arm damage {}:{}: angle = {} degrees, expected in [-{}, {}]{}", kind, d.joint,
          d.angle_deg, limit, limit,
          d.kind == JointDamage::Kind::kStuck ? " (a stuck joint stays within its range)" : ""));
    }
    if (seen[static_cast<std::size_t>(d.joint)]) {
      throw ConfigError(
          fmt::format("arm damage: joint {} is damaged twice, expected at most one "
                      "damage per joint",
                      d.joint));
    }
    seen[static_cast<std::size_t>(d.joint)] = true;
  }
}

JointAngles Damage::apply(const JointAngles& command) const {
  JointAngles actual = command;
  for (const JointDamage& d : joints) {
    double& a = actual[static_cast<std::size_t>(d.joint)];
    if (d.kind == JointDamage::Kind::kStuck) {
      a = d.angle_deg * kDegToRad;
    } else {
      a = std::clamp(a + d.angle_deg * kDegToRad, -kJointLimitRad, kJointLimitRad);
    }
  }
  return actual;
}

std::vector<JointDamage> parse_damage(std::string_view spec) {
  std::vector<JointDamage> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = spec.find(',', start);
    const std::string part =
        trim(spec.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (part.empty()) {
      bad_damage(spec, "an empty damage");
    }
    if (part != "intact") {
      out.push_back(parse_one(part));
    }
    if (comma == std::string_view::npos) {
      break;
    }
    start = comma + 1;
  }
  return out;
}

Damage parse_damages(const std::vector<std::string>& specs) {
  Damage damage;
  for (const std::string& s : specs) {
    for (const JointDamage& d : parse_damage(s)) {
      damage.joints.push_back(d);
    }
  }
  damage.validate();
  return damage;
}

std::vector<DamageCondition> paper_damage_set() {
  const auto stuck = [](int j) {
    return JointDamage{.kind = JointDamage::Kind::kStuck, .joint = j, .angle_deg = 45.0};
  };
  const auto offset = [](int j) {
    return JointDamage{.kind = JointDamage::Kind::kOffset, .joint = j, .angle_deg = 45.0};
  };
  std::vector<DamageCondition> out;
  const auto add = [&out](std::vector<JointDamage> joints) {
    Damage d{.joints = std::move(joints)};
    std::string name;
    for (const JointDamage& j : d.joints) {
      name += fmt::format("{}{}:{}", name.empty() ? "" : ",",
                          j.kind == JointDamage::Kind::kStuck ? "stuck" : "offset", j.joint);
    }
    out.push_back(DamageCondition{.name = name, .damage = std::move(d)});
  };
  for (int j : {5, 4, 3, 2}) {
    add({stuck(j)});
  }
  for (int j : {5, 4, 3, 2}) {
    add({offset(j)});
  }
  for (int j : {5, 4, 3}) {
    add({stuck(2), offset(j)});
  }
  for (int j : {5, 4, 3}) {
    add({stuck(j), offset(2)});
  }
  return out;
}

JointAngles angles_of_genome(std::span<const double> genome) {
  ITE_CHECK(genome.size() == kNumJoints, fmt::format("arm: the genome has {} values, expected {} "
                                                     "(one per joint)",
                                                     genome.size(), kNumJoints));
  JointAngles angles{};
  for (std::size_t j = 0; j < angles.size(); ++j) {
    ITE_CHECK(genome[j] >= 0.0 && genome[j] <= 1.0,
              fmt::format("arm: genome[{}] = {}, expected in [0, 1]", j, genome[j]));
    angles[j] = (genome[j] - 0.5) * std::numbers::pi;
  }
  return angles;
}

std::array<Point, kNumJoints + 1> joint_positions(const JointAngles& angles) {
  std::array<Point, kNumJoints + 1> points{};
  double heading = 0.0;
  for (std::size_t j = 0; j < angles.size(); ++j) {
    heading += angles[j];
    points[j + 1].x_m = points[j].x_m - kLinkLengthM * std::sin(heading);
    points[j + 1].y_m = points[j].y_m + kLinkLengthM * std::cos(heading);
  }
  return points;
}

Point end_effector(const JointAngles& angles) {
  return joint_positions(angles).back();
}

double angle_variance(const JointAngles& angles) {
  double mean = 0.0;
  for (const double a : angles) {
    mean += a;
  }
  mean /= kNumJoints;
  double variance = 0.0;
  for (const double a : angles) {
    variance += (a - mean) * (a - mean);
  }
  return variance / kNumJoints;
}

double distance(const Point& a, const Point& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
}

Reach closest_reachable(const Point& target, const Damage& damage) {
  constexpr int kNumStarts = 24;
  constexpr double kInitialStep = 0.4;
  constexpr double kFinalStep = 1e-5;
  Rng rng(20150527, Rng::Algorithm::kMt19937_64);  // part of the arm's definition: never changes
  Reach best{.end_effector = {}, .angles = {}, .distance_m = std::numeric_limits<double>::max()};
  for (int s = 0; s < kNumStarts; ++s) {
    JointAngles command{};
    if (s > 0) {
      for (double& a : command) {
        a = rng.uniform(-kJointLimitRad, kJointLimitRad);
      }
    }
    double d = distance(end_effector(damage.apply(command)), target);
    for (double step = kInitialStep; step > kFinalStep; step *= 0.5) {
      bool moved = true;
      while (moved) {
        moved = false;
        for (std::size_t j = 0; j < command.size(); ++j) {
          for (const double sign : {1.0, -1.0}) {
            JointAngles trial = command;
            trial[j] = std::clamp(trial[j] + sign * step, -kJointLimitRad, kJointLimitRad);
            const double dt = distance(end_effector(damage.apply(trial)), target);
            if (dt < d) {
              d = dt;
              command = trial;
              moved = true;
            }
          }
        }
      }
    }
    if (d < best.distance_m) {
      best = Reach{
          .end_effector = end_effector(damage.apply(command)), .angles = command, .distance_m = d};
    }
  }
  return best;
}

Point parse_target(std::string_view text) {
  const std::string s(text);
  const std::size_t comma = s.find(',');
  Point p;
  if (comma == std::string::npos || !parse_double(trim(s.substr(0, comma)), p.x_m)
      || !parse_double(trim(s.substr(comma + 1)), p.y_m)) {
    throw ConfigError(
        fmt::format("--target '{}': expected two numbers X,Y in m (e.g. "
                    "--target 0.3,0.4)",
                    s));
  }
  return p;
}

void check_reachable(const Point& target, double tolerance_m) {
  const double r = std::hypot(target.x_m, target.y_m);
  if (r > kTotalLengthM) {
    throw ConfigError(
        fmt::format("--target {},{}: out of reach, {:.3f} m from the base; the arm "
                    "is {} m long",
                    target.x_m, target.y_m, r, kTotalLengthM));
  }
  const Reach reach = closest_reachable(target);
  if (reach.distance_m > tolerance_m) {
    throw ConfigError(fmt::format(
        "--target {},{}: out of reach of the arm (joints within +-90 "
        "degrees); the closest reachable point is ({:.3f}, {:.3f}), "
        "{:.3f} m away",
        target.x_m, target.y_m, reach.end_effector.x_m, reach.end_effector.y_m, reach.distance_m));
  }
}

}  // namespace ite::robots::arm
