#include "ite/robots/hexapod/descriptor.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <utility>

#include "ite/core/check.hpp"
#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"

namespace ite::robots::hexapod {

namespace {

enum class Kind {
  kDuty,
  kOrientation,
  kDisplacement,
  kEnergyTotal,
  kEnergyRelative,
  kDeviation,
  kGrfTotal,
  kGrfRelative,
  kLegPitch,
  kLegRoll,
  kLegYaw,
};

constexpr int kNumKinds = 11;
constexpr std::string_view kRandomPrefix = "random:";

using Values = std::array<double, kDescriptorDim>;

struct KindInfo {
  Kind kind;
  std::string_view name;
  std::array<std::string_view, kDescriptorDim> components;
  std::string_view description;
};

constexpr std::array<std::string_view, kDescriptorDim> kLegComponents = {"leg0", "leg1", "leg2",
                                                                         "leg3", "leg4", "leg5"};

// the registry: one entry per named descriptor, in the order of descriptor_names()
const std::array<KindInfo, kNumKinds>& registry() {
  static const std::array<KindInfo, kNumKinds> entries = {{
      {Kind::kDuty, "duty", kLegComponents,
       "duty factor (the paper's default): per leg, the fraction of contact samples (every "
       "0.03 s) with the tibia on the ground, rounded to 0.01 (TrialResult::duty_factors); a "
       "missing leg gives 0"},
      {Kind::kOrientation,
       "orientation",
       {"pitch_up", "pitch_down", "roll_right", "roll_left", "yaw_left", "yaw_right"},
       "body orientation: the fraction of samples in which the body's pitch (about x, > 0 = "
       "front up), roll (about y, > 0 = right side down) and yaw (about z, > 0 = turned left), "
       "relative to its orientation at the first sample (z-x-y angles), is above +0.005 pi rad "
       "and below -0.005 pi rad"},
      {Kind::kDisplacement,
       "displacement",
       {"x1", "y1", "x2", "y2", "x3", "y3"},
       "displacement: the body centre's displacement along x (lateral, + = right) and y "
       "(forward) during each third of the trial, mapped by 0.5 + d / (2 * 0.3 m/s * "
       "duration / 3) and clipped: 0.5 = no motion, 0 / 1 = a mean speed of 0.3 m/s or more "
       "along -x / +x (-y / +y)"},
      {Kind::kEnergyTotal, "energy_total", kLegComponents,
       "total energy: per leg, the mechanical work of its 3 servos, sum over samples of "
       "|torque * joint velocity| * dt, divided by a fifth of the most they can deliver in the "
       "trial, 0.2 * 3 * 1.5 N m * 6.28 rad/s * duration (28.3 J in 5 s), and clipped"},
      {Kind::kEnergyRelative, "energy_relative", kLegComponents,
       "relative energy: each leg's servo work (as energy_total) divided by the largest leg's; "
       "all 0 if no leg did any work"},
      {Kind::kDeviation,
       "deviation",
       {"right1", "left1", "right2", "left2", "right3", "left3"},
       "deviation from a straight line: the largest horizontal distance of the body centre to "
       "the right and to the left of the chord from its first to its last position, in each "
       "third of the trial, divided by 0.05 m and clipped (a chord shorter than 0.05 m is "
       "replaced by the body's heading at the first sample)"},
      {Kind::kGrfTotal, "grf_total", kLegComponents,
       "total ground reaction force: per leg, the mean magnitude of the ground's force on the "
       "tibia over the trial (sum of |F| * dt / duration), divided by half the intact "
       "robot's weight (0.5 * 3.16 kg * 9.81 m/s^2 = 15.5 N) and clipped"},
      {Kind::kGrfRelative, "grf_relative", kLegComponents,
       "relative ground reaction force: each leg's force impulse (as grf_total) divided by the "
       "largest leg's; all 0 if no foot touched the ground"},
      {Kind::kLegPitch, "leg_pitch", kLegComponents,
       "lower-leg pitch at touch-down: per leg, the mean over its touch-downs of the tibia's "
       "pitch in the body's heading frame (about x, > 0 = foot ahead of the knee), from the "
       "body orientation and the joint angles (forward kinematics), mapped by "
       "0.5 + angle / (2 * pi/12) and clipped; a leg that never lands again gives its mean "
       "over its ground contacts, one never on the ground after the start 0"},
      {Kind::kLegRoll, "leg_roll", kLegComponents,
       "lower-leg roll at touch-down: as leg_pitch, about the heading-frame y axis (> 0 = foot "
       "to the left of the knee), mapped by 0.5 + angle / (2 * pi/16) and clipped"},
      {Kind::kLegYaw, "leg_yaw", kLegComponents,
       "lower-leg yaw at touch-down: as leg_pitch, the tibia's rotation about the vertical "
       "relative to the body's heading (> 0 = counter-clockwise seen from above), mapped by "
       "0.5 + angle / (2 * 25 deg) and clipped (the hip's full swing, +-22.5 deg, gives "
       "0.05 / 0.95)"},
  }};
  return entries;
}

const KindInfo& info(Kind kind) {
  const KindInfo& k = registry()[static_cast<std::size_t>(kind)];
  assert(k.kind == kind);  // the registry is in enum order
  return k;
}

/// one component of the union: (kind, index within the kind)
struct Component {
  Kind kind{Kind::kDuty};
  int index{0};
};

struct Parsed {
  std::string name;
  std::vector<Component> components;
  std::string description;
};

std::string valid_names_text() {
  std::string text;
  for (const KindInfo& k : registry()) {
    text += std::string(k.name) + ", ";
  }
  return text + "random:SEED (SEED a decimal unsigned 64-bit integer)";
}

[[noreturn]] void unknown(std::string_view name, std::string_view why) {
  throw ConfigError("descriptor: \"" + std::string(name) + "\" " + std::string(why)
                    + "; expected one of " + valid_names_text());
}

Parsed parse(std::string_view name) {
  for (const KindInfo& k : registry()) {
    if (name == k.name) {
      Parsed p{std::string(name), {}, std::string(k.description)};
      for (int i = 0; i < kDescriptorDim; ++i) {
        p.components.push_back({k.kind, i});
      }
      return p;
    }
  }
  if (name.substr(0, kRandomPrefix.size()) != kRandomPrefix) {
    unknown(name, "is not a descriptor name");
  }
  const std::string_view digits = name.substr(kRandomPrefix.size());
  std::uint64_t seed = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, seed);
  if (digits.empty() || ec != std::errc{} || ptr != end) {
    unknown(name, "has no valid seed after \"random:\"");
  }
  // partial Fisher-Yates shuffle of the 66 union indices: the first 6 are the pick
  constexpr int kNumComponents = kNumKinds * kDescriptorDim;
  std::array<int, kNumComponents> pool{};
  for (int i = 0; i < kNumComponents; ++i) {
    pool[static_cast<std::size_t>(i)] = i;
  }
  Rng rng(seed, Rng::Algorithm::kMt19937_64);  // the definition of "random:SEED": never changes
  for (int i = 0; i < kDescriptorDim; ++i) {
    const auto j =
        i + static_cast<int>(rng.uniform_int(static_cast<std::uint64_t>(kNumComponents - i)));
    std::swap(pool[static_cast<std::size_t>(i)], pool[static_cast<std::size_t>(j)]);
  }
  std::sort(pool.begin(), pool.begin() + kDescriptorDim);
  Parsed p{std::string(name), {}, {}};
  std::string chosen;
  for (int i = 0; i < kDescriptorDim; ++i) {
    const int u = pool[static_cast<std::size_t>(i)];
    const Component c{static_cast<Kind>(u / kDescriptorDim), u % kDescriptorDim};
    p.components.push_back(c);
    chosen += (i > 0 ? ", " : "") + std::string(info(c.kind).name) + "."
              + std::string(info(c.kind).components[static_cast<std::size_t>(c.index)]);
  }
  p.description = "random subset (seed " + std::string(digits)
                  + "): 6 components drawn from the 66 of the named descriptors, each as "
                    "defined there: "
                  + chosen;
  return p;
}

// ---- telemetry checks and helpers ----

void check_telemetry(const Telemetry& t, std::string_view name) {
  const std::size_t n = t.time_s.size();
  ITE_CHECK(n > 0, "compute_descriptor(\"" + std::string(name)
                       + "\"): the telemetry is empty; this descriptor needs the trial's "
                         "samples (HexapodEvaluator::run(params, &telemetry))");
  const bool same = t.base_position_m.size() == n && t.base_orientation.size() == n
                    && t.base_linear_velocity_m_s.size() == n
                    && t.base_angular_velocity_rad_s.size() == n && t.joint_angle_rad.size() == n
                    && t.joint_velocity_rad_s.size() == n && t.joint_torque_nm.size() == n
                    && t.foot_contact.size() == n && t.foot_force_n.size() == n;
  ITE_CHECK(same, "compute_descriptor(\"" + std::string(name) + "\"): the telemetry has "
                      + std::to_string(n)
                      + " time samples but another signal has a different length; expected "
                        "one entry per sample in every signal");
}

double clip01(double v) {
  if (std::isnan(v)) {
    return 0.0;
  }
  return std::clamp(v, 0.0, 1.0);
}

// maps a signed value with scale s to [0, 1]: -s -> 0, 0 -> 0.5, +s -> 1
double centred(double value, double scale) {
  return clip01(0.5 + value / (2.0 * scale));
}

// the third of the trial a sample falls in (0, 1, 2), by its time
int third_of(double time_s, double duration_s) {
  const auto k = static_cast<int>(std::floor(3.0 * time_s / duration_s));
  return std::clamp(k, 0, 2);
}

Values duty(const TrialResult& result) {
  Values v{};
  for (std::size_t leg = 0; leg < v.size(); ++leg) {
    v[leg] = clip01(result.duty_factors[leg]);
  }
  return v;
}

Values orientation(const Telemetry& t) {
  const std::size_t n = t.time_s.size();
  const Eigen::Matrix3d start = t.base_orientation[0].normalized().toRotationMatrix();
  std::array<int, kDescriptorDim> counts{};
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d relative =
        start.transpose() * t.base_orientation[i].normalized().toRotationMatrix();
    const YawPitchRoll a = yaw_pitch_roll(relative);
    counts[0] += a.pitch_rad > kOrientationThresholdRad ? 1 : 0;
    counts[1] += a.pitch_rad < -kOrientationThresholdRad ? 1 : 0;
    counts[2] += a.roll_rad > kOrientationThresholdRad ? 1 : 0;
    counts[3] += a.roll_rad < -kOrientationThresholdRad ? 1 : 0;
    counts[4] += a.yaw_rad > kOrientationThresholdRad ? 1 : 0;
    counts[5] += a.yaw_rad < -kOrientationThresholdRad ? 1 : 0;
  }
  Values v{};
  for (std::size_t k = 0; k < v.size(); ++k) {
    v[k] = static_cast<double>(counts[k]) / static_cast<double>(n);
  }
  return v;
}

Values displacement(const Telemetry& t, const EvalConfig& config) {
  const std::size_t n = t.time_s.size();
  // the position at the end of each third: the last sample with time <= k T / 3 (the last
  // sample for the last third; the first sample if none; a trial that ended early stays put)
  std::array<Eigen::Vector3d, 4> at{};
  at.fill(t.base_position_m[0]);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 1; k <= 2; ++k) {
      if (t.time_s[i] <= k * config.duration_s / 3.0) {
        at[static_cast<std::size_t>(k)] = t.base_position_m[i];
      }
    }
  }
  at[3] = t.base_position_m[n - 1];
  const double scale = kDisplacementSpeedMPerS * config.duration_s / 3.0;
  Values v{};
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = at[k + 1] - at[k];
    v[2 * k] = centred(d.x(), scale);
    v[2 * k + 1] = centred(d.y(), scale);
  }
  return v;
}

std::array<double, kNumLegs> leg_energy_j(const Telemetry& t, const EvalConfig& config) {
  std::array<double, kNumLegs> e{};
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    for (std::size_t ch = 0; ch < static_cast<std::size_t>(kNumJoints); ++ch) {
      const double power = std::abs(t.joint_torque_nm[i][ch] * t.joint_velocity_rad_s[i][ch]);
      if (std::isfinite(power)) {
        e[ch / kJointsPerLeg] += power * config.dt_s;
      }
    }
  }
  return e;
}

std::array<double, kNumLegs> leg_impulse_ns(const Telemetry& t, const EvalConfig& config) {
  std::array<double, kNumLegs> impulse{};
  for (std::size_t i = 0; i < t.time_s.size(); ++i) {
    for (std::size_t leg = 0; leg < static_cast<std::size_t>(kNumLegs); ++leg) {
      const double f = t.foot_force_n[i][leg].norm();
      if (std::isfinite(f)) {
        impulse[leg] += f * config.dt_s;
      }
    }
  }
  return impulse;
}

Values scaled(const std::array<double, kNumLegs>& x, double divisor) {
  Values v{};
  for (std::size_t leg = 0; leg < v.size(); ++leg) {
    v[leg] = divisor > 0.0 ? clip01(x[leg] / divisor) : 0.0;
  }
  return v;
}

Values relative_to_max(const std::array<double, kNumLegs>& x) {
  return scaled(x, *std::max_element(x.begin(), x.end()));
}

Values deviation(const Telemetry& t, const EvalConfig& config) {
  const std::size_t n = t.time_s.size();
  const Eigen::Vector2d start = t.base_position_m[0].head<2>();
  Eigen::Vector2d direction = t.base_position_m[n - 1].head<2>() - start;
  if (direction.norm() < kDeviationMinChordM) {
    // no chord to speak of: the line through the start along the body's initial heading
    const Eigen::Vector3d forward = t.base_orientation[0].normalized() * Eigen::Vector3d::UnitY();
    direction = forward.head<2>();
    if (direction.norm() < 1e-9) {
      direction = Eigen::Vector2d::UnitY();
    }
  }
  direction.normalize();
  const Eigen::Vector2d left(-direction.y(), direction.x());
  Values v{};
  for (std::size_t i = 0; i < n; ++i) {
    const double lateral = left.dot(t.base_position_m[i].head<2>() - start);
    const auto k = static_cast<std::size_t>(third_of(t.time_s[i], config.duration_s));
    v[2 * k] = std::max(v[2 * k], -lateral);         // right
    v[2 * k + 1] = std::max(v[2 * k + 1], lateral);  // left
  }
  for (double& x : v) {
    x = clip01(x / kDeviationScaleM);
  }
  return v;
}

// the tibia's orientation in the body's heading frame in the state a contact sample refers
// to, as yaw, pitch, roll. Alignment of the telemetry (HexapodEvaluator::run), with X_k the
// state after physics step k (k = 0, 1, ...) and sample k recorded after step k:
// - base_orientation[k] is X_k;
// - foot_contact[k] was detected at the start of step k, on X_{k-1};
// - joint_angle_rad[k] is what the servos read at the start of step k: the motor angle ODE
//   computed during step k - 1, i.e. of X_{k-2} (ITE_SPEC.md: "from the previous step").
// So a contact of sample i (i >= 1) is paired with base_orientation[i - 1] and
// joint_angle_rad[i + 1] (for the last sample, the latest angles, one step older).
YawPitchRoll leg_angles_at(const Telemetry& t,
                           std::size_t contact_sample,
                           int leg,
                           double mount_angle_rad) {
  const std::size_t n = t.time_s.size();
  const std::size_t body_sample = contact_sample > 0 ? contact_sample - 1 : 0;
  const std::size_t joint_sample = std::min(contact_sample + 1, n - 1);
  const auto& q = t.joint_angle_rad[joint_sample];
  const std::size_t base = static_cast<std::size_t>(kJointsPerLeg) * static_cast<std::size_t>(leg);
  const Eigen::Quaterniond body = t.base_orientation[body_sample].normalized();
  const Eigen::Matrix3d tibia =
      tibia_orientation(body, mount_angle_rad, q[base], q[base + 1], q[base + 2])
          .toRotationMatrix();
  // the heading frame: the body's yaw only
  const double heading = yaw_pitch_roll(body.toRotationMatrix()).yaw_rad;
  const Eigen::Matrix3d heading_frame(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
  return yaw_pitch_roll(heading_frame.transpose() * tibia);
}

Values leg_angle(const Telemetry& t, Kind kind) {
  const std::size_t n = t.time_s.size();
  const double range = kind == Kind::kLegPitch  ? kLegPitchRangeRad
                       : kind == Kind::kLegRoll ? kLegRollRangeRad
                                                : kLegYawRangeRad;
  const HexapodParams params;
  Values v{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const auto l = static_cast<std::size_t>(leg);
    const double mount_angle_rad = params.mounts[l].angle_rad;
    const auto angle = [&](std::size_t i) {
      const YawPitchRoll a = leg_angles_at(t, i, leg, mount_angle_rad);
      return kind == Kind::kLegPitch  ? a.pitch_rad
             : kind == Kind::kLegRoll ? a.roll_rad
                                      : a.yaw_rad;
    };
    // touch-downs: samples i >= 1 with the foot on the ground and off it at sample i - 1 (the
    // contact of sample 0 is the settled start, not a landing)
    double touch_down_sum = 0.0;
    int num_touch_downs = 0;
    double stance_sum = 0.0;
    int num_stance = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (!t.foot_contact[i][l]) {
        continue;
      }
      const double a = angle(i);
      stance_sum += a;
      ++num_stance;
      if (!t.foot_contact[i - 1][l]) {
        touch_down_sum += a;
        ++num_touch_downs;
      }
    }
    if (num_touch_downs > 0) {
      v[l] = centred(touch_down_sum / num_touch_downs, range);
    } else if (num_stance > 0) {
      // the foot never lifted and landed again: its mean angle while on the ground
      v[l] = centred(stance_sum / num_stance, range);
    } else {
      v[l] = 0.0;  // never on the ground after the start (or a missing leg)
    }
  }
  return v;
}

Values compute_kind(Kind kind,
                    const Telemetry& t,
                    const TrialResult& result,
                    const EvalConfig& config) {
  const double duration_s = config.duration_s;
  switch (kind) {
    case Kind::kDuty:
      return duty(result);
    case Kind::kOrientation:
      return orientation(t);
    case Kind::kDisplacement:
      return displacement(t, config);
    case Kind::kEnergyTotal:
      return scaled(leg_energy_j(t, config), kEnergyCapacityFraction * kJointsPerLeg
                                                 * kServoMaxTorqueNm * kServoMaxVelocityRadPerS
                                                 * duration_s);
    case Kind::kEnergyRelative:
      return relative_to_max(leg_energy_j(t, config));
    case Kind::kDeviation:
      return deviation(t, config);
    case Kind::kGrfTotal:
      return scaled(leg_impulse_ns(t, config), kGrfWeightFraction * kRobotWeightN * duration_s);
    case Kind::kGrfRelative:
      return relative_to_max(leg_impulse_ns(t, config));
    case Kind::kLegPitch:
    case Kind::kLegRoll:
    case Kind::kLegYaw:
      return leg_angle(t, kind);
  }
  return {};
}

}  // namespace

std::vector<std::string> descriptor_names() {
  std::vector<std::string> names;
  for (const KindInfo& k : registry()) {
    names.emplace_back(k.name);
  }
  names.emplace_back("random:SEED");
  return names;
}

std::vector<std::string> all_component_names() {
  std::vector<std::string> names;
  for (const KindInfo& k : registry()) {
    for (std::string_view c : k.components) {
      names.push_back(std::string(k.name) + "." + std::string(c));
    }
  }
  return names;
}

DescriptorSpec descriptor_spec(std::string_view name) {
  const Parsed p = parse(name);
  DescriptorSpec spec;
  spec.name = p.name;
  spec.dims = static_cast<int>(p.components.size());
  spec.description = p.description;
  spec.grid.binning = qd::BinningMode::kRound;
  for (const Component& c : p.components) {
    const KindInfo& k = info(c.kind);
    spec.component_names.push_back(std::string(k.name) + "."
                                   + std::string(k.components[static_cast<std::size_t>(c.index)]));
    spec.grid.cells_per_dim.push_back(kDescriptorCellsPerDim);
    spec.grid.lower.push_back(0.0);
    spec.grid.upper.push_back(1.0);
  }
  return spec;
}

bool needs_telemetry(std::string_view name) {
  const Parsed p = parse(name);
  return std::any_of(p.components.begin(), p.components.end(),
                     [](const Component& c) { return c.kind != Kind::kDuty; });
}

std::vector<double> compute_descriptor(std::string_view name,
                                       const Telemetry& telemetry,
                                       const TrialResult& result,
                                       const EvalConfig& config) {
  const Parsed p = parse(name);
  const bool telemetry_needed =
      std::any_of(p.components.begin(), p.components.end(),
                  [](const Component& c) { return c.kind != Kind::kDuty; });
  if (telemetry_needed) {
    check_telemetry(telemetry, name);
  }
  ITE_CHECK(std::isfinite(config.duration_s) && config.duration_s > 0.0
                && std::isfinite(config.dt_s) && config.dt_s > 0.0,
            "compute_descriptor: config.duration_s = " + std::to_string(config.duration_s)
                + " and config.dt_s = " + std::to_string(config.dt_s)
                + ", expected both finite and > 0");
  std::array<std::optional<Values>, kNumKinds> cache{};
  std::vector<double> out;
  out.reserve(p.components.size());
  for (const Component& c : p.components) {
    std::optional<Values>& values = cache[static_cast<std::size_t>(c.kind)];
    if (!values) {
      values = compute_kind(c.kind, telemetry, result, config);
    }
    out.push_back((*values)[static_cast<std::size_t>(c.index)]);
  }
  return out;
}

YawPitchRoll yaw_pitch_roll(const Eigen::Matrix3d& r) {
  // R = Rz(yaw) Rx(pitch) Ry(roll): column y = (-sin yaw cos pitch, cos yaw cos pitch,
  // sin pitch), row z = (-cos pitch sin roll, sin pitch, cos pitch cos roll)
  YawPitchRoll a;
  a.pitch_rad = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  if (std::abs(r(2, 1)) < 1.0 - 1e-12) {
    a.yaw_rad = std::atan2(-r(0, 1), r(1, 1));
    a.roll_rad = std::atan2(-r(2, 0), r(2, 2));
  } else {
    // gimbal lock: R = Rz(yaw + sign * roll) Rx(+-pi/2); give all of it to yaw
    a.yaw_rad = std::atan2(r(1, 0), r(0, 0));
    a.roll_rad = 0.0;
  }
  return a;
}

Eigen::Quaterniond tibia_orientation(const Eigen::Quaterniond& body_orientation,
                                     double mount_angle_rad,
                                     double hip_rad,
                                     double knee_rad,
                                     double ankle_rad) {
  const Eigen::Vector3d tangent(std::cos(mount_angle_rad), -std::sin(mount_angle_rad), 0.0);
  const Eigen::Quaterniond hip(Eigen::AngleAxisd(-hip_rad, Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond knee(Eigen::AngleAxisd(-knee_rad, tangent));
  const Eigen::Quaterniond ankle(Eigen::AngleAxisd(-ankle_rad, tangent));
  return (body_orientation.normalized() * hip * knee * ankle).normalized();
}

}  // namespace ite::robots::hexapod
