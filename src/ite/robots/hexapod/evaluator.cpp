#include "ite/robots/hexapod/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <mutex>

#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"
#include "ite/sim/ode/ode_plant.hpp"

namespace ite::robots::hexapod {

namespace {

constexpr std::string_view kConfig = "evaluation config";  // names the config in messages

/// rounds to a multiple of step; for steps like 0.01 the result is the double nearest to the
/// decimal (0.83, not 0.8300000000000001)
double round_to(double value, double step) {
  if (step <= 0.0) {
    return value;
  }
  const double inverse = std::round(1.0 / step);
  if (std::abs(inverse * step - 1.0) < 1e-12) {
    return std::round(value * inverse) / inverse;
  }
  return std::round(value / step) * step;
}

void validate_settle(const sim::SettleConfig& s, std::string_view name) {
  require(std::isfinite(s.dt_s) && s.dt_s > 0.0 && s.dt_s <= 0.1, kConfig,
          fmt::format("{}.dt_s", name), s.dt_s, "a value in (0, 0.1]");
  require(std::isfinite(s.threshold_m) && s.threshold_m > 0.0, kConfig,
          fmt::format("{}.threshold_m", name), s.threshold_m, "> 0");
  require(s.num_still_steps >= 0, kConfig, fmt::format("{}.num_still_steps", name),
          s.num_still_steps, ">= 0");
  require(s.max_steps >= 0 && s.max_steps <= 1000000, kConfig, fmt::format("{}.max_steps", name),
          s.max_steps, "an integer in [0, 1e6]");
}

}  // namespace

void EvalConfig::validate() const {
  require(std::isfinite(duration_s) && duration_s > 0.0 && duration_s <= 600.0, kConfig,
          "duration_s", duration_s, "a value in (0, 600]");
  require(std::isfinite(dt_s) && dt_s > 0.0 && dt_s <= 0.1, kConfig, "dt_s", dt_s,
          "a value in (0, 0.1]");
  require(contact_sample_period_steps >= 1, kConfig, "contact_sample_period_steps",
          contact_sample_period_steps, "an integer >= 1");
  require(std::isfinite(max_body_height_m) && max_body_height_m > 0.0, kConfig, "max_body_height_m",
          max_body_height_m, "> 0");
  require(std::isfinite(max_settle_motion_m) && max_settle_motion_m > 0.0, kConfig,
          "max_settle_motion_m", max_settle_motion_m, "> 0");
  validate_settle(initial_settle, "initial_settle");
  validate_settle(final_settle, "final_settle");
  require(std::isfinite(final_settle_gravity_scale) && final_settle_gravity_scale >= 0.0, kConfig,
          "final_settle_gravity_scale", final_settle_gravity_scale, ">= 0");
  require(std::isfinite(max_abs_distance_m) && max_abs_distance_m > 0.0, kConfig,
          "max_abs_distance_m", max_abs_distance_m, "> 0");
  require(std::isfinite(fitness_rounding_m) && fitness_rounding_m >= 0.0, kConfig,
          "fitness_rounding_m", fitness_rounding_m, ">= 0");
  require(std::isfinite(duty_rounding) && duty_rounding >= 0.0, kConfig, "duty_rounding",
          duty_rounding, ">= 0");
}

EvalConfig EvalConfig::with_time_step(double new_dt_s) const {
  require(std::isfinite(new_dt_s) && new_dt_s > 0.0 && new_dt_s <= 0.1, kConfig, "dt_s", new_dt_s,
          "a value in (0, 0.1]");
  const double sample_period_s = dt_s * contact_sample_period_steps;
  const double steps_per_sample = sample_period_s / new_dt_s;
  require(std::abs(steps_per_sample - std::round(steps_per_sample)) < 1e-9, kConfig, "dt_s",
          new_dt_s,
          fmt::format("a step that divides the contact sampling period ({} s)", sample_period_s));
  EvalConfig c = *this;
  const double ratio = new_dt_s / dt_s;
  c.dt_s = new_dt_s;
  c.contact_sample_period_steps = static_cast<int>(std::lround(steps_per_sample));
  c.final_settle.dt_s = final_settle.dt_s * ratio;
  c.final_settle.threshold_m = final_settle.threshold_m * ratio;
  c.final_settle.num_still_steps =
      static_cast<int>(std::lround(final_settle.num_still_steps / ratio));
  c.final_settle.max_steps = static_cast<int>(std::lround(final_settle.max_steps / ratio));
  return c;
}

EvalConfig EvalConfig::for_physics(sim::Physics physics) const {
  EvalConfig c = *this;
  if (physics == sim::Physics::kMujoco) {
    const double dt = 0.015;
    const double ratio = dt / initial_settle.dt_s;
    c.initial_settle.dt_s = dt;
    c.initial_settle.threshold_m = initial_settle.threshold_m * ratio;
    c.initial_settle.num_still_steps =
        std::max(1, static_cast<int>(std::lround(initial_settle.num_still_steps / ratio)));
  }
  return c;
}

void Telemetry::clear() {
  time_s.clear();
  base_position_m.clear();
  base_orientation.clear();
  base_linear_velocity_m_s.clear();
  base_angular_velocity_rad_s.clear();
  joint_angle_rad.clear();
  joint_velocity_rad_s.clear();
  joint_torque_nm.clear();
  foot_contact.clear();
  foot_force_n.clear();
  body_position_m.clear();
  body_orientation.clear();
}

PlantFactory ode_plant_factory() {
  return [](const sim::RobotModel& model, const sim::WorldConfig& world) {
    return sim::ode::make_ode_plant(model, world);
  };
}

HexapodEvaluator::HexapodEvaluator(const sim::RobotModel& model, const sim::WorldConfig& world,
                                   const EvalConfig& config, const PlantFactory& factory)
    : model_(model), world_(world), config_(config) {
  config_.validate();
  world_.validate();
  joint_of_channel_.fill(-1);
  for (std::size_t j = 0; j < model_.joints.size(); ++j) {
    const int ch = model_.joints[j].channel;
    if (ch >= 0 && ch < kNumJoints) {
      joint_of_channel_[static_cast<std::size_t>(ch)] = static_cast<int>(j);
    }
  }
  plant_ = factory(model_, world_);
  // the initial settle, once: every trial starts from a fresh copy of this state
  plant_->reset();
  const sim::SettleResult settled = sim::settle(*plant_, config_.initial_settle);
  if (!settled.step.ok) {
    throw SimError("the hexapod (" + model_.name + ") failed to settle: " + settled.step.error);
  }
  num_settle_steps_ = settled.num_steps;
  plant_->capture_initial_state();
}

TrialResult HexapodEvaluator::run(std::span<const double> params, Telemetry* telemetry) {
  const HexapodController controller(params);  // validates the parameters
  const bool map_variant = config_.variant == EvalConfig::Variant::kMapCreation;
  sim::Plant& plant = *plant_;
  plant.reset();
  plant.set_record_forces(telemetry != nullptr);
  if (telemetry != nullptr) {
    telemetry->clear();
  }

  TrialResult result;
  const Eigen::Vector3d start = plant.base_position();
  std::array<double, kNumJoints> targets{};
  std::array<int, kNumLegs> contacts{};
  int num_samples = 0;
  int index = 0;
  bool failed = false;
  bool fell = false;  // a death rule fired
  // the 2015 code keeps time in single precision: the sample index depends on it
  const auto dt = static_cast<float>(config_.dt_s);
  const auto duration = static_cast<float>(config_.duration_s);
  float t = 0.0f;
  while (t < duration) {
    controller.targets(HexapodController::sample_index(t), targets);
    plant.set_targets(targets);
    const sim::ContactFlags& flags = plant.flags();
    if (fell) {
      // the outcome is already certain (stop_at_death = false: simulated on for the video)
    } else if (flags.base_touched_ground) {
      fell = true;
      result.reason = "body touched the ground";
    } else if (flags.limbs_collided) {
      fell = true;
      result.reason = "legs collided";
    } else if (map_variant && plant.base_position().z() > config_.max_body_height_m) {
      fell = true;
      result.reason = fmt::format("body above {} m", config_.max_body_height_m);
    }
    if (fell && config_.stop_at_death) {
      break;  // the outcome is certain: stop the trial
    }
    if (index % config_.contact_sample_period_steps == 0) {
      ++num_samples;
      for (int leg = 0; leg < kNumLegs; ++leg) {
        contacts[static_cast<std::size_t>(leg)] += plant.foot_in_contact(leg) ? 1 : 0;
      }
    }
    ++index;
    t += dt;
    const sim::StepResult step = plant.step(config_.dt_s);
    ++result.num_steps;
    if (!step.ok) {
      failed = true;
      result.reason = step.error;
      break;
    }
    if (telemetry != nullptr) {
      telemetry->time_s.push_back(static_cast<double>(t));
      telemetry->base_position_m.push_back(plant.base_position());
      telemetry->base_orientation.push_back(plant.base_orientation());
      telemetry->base_linear_velocity_m_s.push_back(plant.base_linear_velocity());
      telemetry->base_angular_velocity_rad_s.push_back(plant.base_angular_velocity());
      std::array<double, kNumJoints> angle{};
      std::array<double, kNumJoints> velocity{};
      std::array<double, kNumJoints> torque{};
      for (std::size_t ch = 0; ch < static_cast<std::size_t>(kNumJoints); ++ch) {
        const int j = joint_of_channel_[ch];
        if (j >= 0) {
          angle[ch] = plant.joint_angle(j);
          velocity[ch] = plant.joint_velocity(j);
          torque[ch] = plant.joint_torque(j);
        }
      }
      telemetry->joint_angle_rad.push_back(angle);
      telemetry->joint_velocity_rad_s.push_back(velocity);
      telemetry->joint_torque_nm.push_back(torque);
      std::array<bool, kNumLegs> on_ground{};
      std::array<Eigen::Vector3d, kNumLegs> force{};
      for (int leg = 0; leg < kNumLegs; ++leg) {
        on_ground[static_cast<std::size_t>(leg)] = plant.foot_in_contact(leg);
        force[static_cast<std::size_t>(leg)] = plant.foot_force(leg);
      }
      telemetry->foot_contact.push_back(on_ground);
      telemetry->foot_force_n.push_back(force);
      if (telemetry->record_body_poses) {
        const int num_bodies = static_cast<int>(model_.bodies.size());
        std::vector<Eigen::Vector3d> position(static_cast<std::size_t>(num_bodies));
        std::vector<Eigen::Quaterniond> orientation(static_cast<std::size_t>(num_bodies));
        for (int b = 0; b < num_bodies; ++b) {
          position[static_cast<std::size_t>(b)] = plant.body_position(b);
          orientation[static_cast<std::size_t>(b)] = plant.body_orientation(b);
        }
        telemetry->body_position_m.push_back(std::move(position));
        telemetry->body_orientation.push_back(std::move(orientation));
      }
    }
  }

  if (failed) {
    result.status = TrialResult::Status::kInvalid;
    return result;
  }
  if (fell && map_variant) {
    result.status = TrialResult::Status::kDied;
    return result;
  }
  // duty factors: the fraction of samples with the foot on the ground (a missing leg gives 0)
  for (std::size_t leg = 0; leg < static_cast<std::size_t>(kNumLegs); ++leg) {
    const double d = num_samples > 0 ? static_cast<double>(contacts[leg]) / num_samples : 0.0;
    result.duty_factors[leg] = round_to(d, config_.duty_rounding);
    result.cell[leg] = static_cast<int>(std::lround(4.0 * result.duty_factors[leg]));
  }
  result.status = TrialResult::Status::kAlive;
  if (fell) {
    // adaptation variant: a fall or a collision scores 0
    result.fitness_m = 0.0;
    result.reason += " (scored 0 m)";
    return result;
  }

  // final settle: last targets held until the robot is at rest. As in the 2015 code, the death
  // rules were checked at the top of each trial iteration, on the flags of the step before: the
  // last trial step's flags are never checked, and the settle checks no contact at all; after it
  // only the displacement rule applies.
  const bool do_settle = map_variant || world_.slope_rad == 0.0;
  if (do_settle) {
    const Eigen::Vector3d before = plant.base_position();
    plant.set_gravity_scale(map_variant ? config_.final_settle_gravity_scale : 1.0);
    const sim::SettleResult settled = sim::settle(plant, config_.final_settle);
    plant.set_gravity_scale(1.0);
    result.num_steps += settled.num_steps;
    if (!settled.step.ok) {
      result.status = TrialResult::Status::kInvalid;
      result.reason = settled.step.error;
      return result;
    }
    if (map_variant && (plant.base_position() - before).norm() > config_.max_settle_motion_m) {
      result.status = TrialResult::Status::kDied;
      result.reason = fmt::format("moved more than {} m in the final settle",
                                  config_.max_settle_motion_m);
      return result;
    }
  }
  result.raw_displacement_m = plant.base_position().y() - start.y();
  double fitness = round_to(result.raw_displacement_m, config_.fitness_rounding_m);
  if (!map_variant && std::abs(fitness) > config_.max_abs_distance_m) {
    fitness = 0.0;
    result.reason = "implausible distance (scored 0 m)";
  }
  result.fitness_m = fitness;
  return result;
}

qd::Evaluation HexapodEvaluator::evaluate(std::span<const double> genome) {
  const TrialResult r = run(genome);
  qd::Evaluation e;
  e.fitness = r.fitness_m;
  e.descriptor.assign(r.duty_factors.begin(), r.duty_factors.end());
  e.valid = r.alive();
  e.reason = r.reason;
  return e;
}

std::vector<TrialResult> evaluate_all(const sim::RobotModel& model, const sim::WorldConfig& world,
                                      const EvalConfig& config,
                                      const std::vector<std::array<double, kNumParams>>& params,
                                      int num_threads,
                                      const std::function<void(std::size_t)>& on_done,
                                      const PlantFactory& factory) {
  std::vector<TrialResult> results(params.size());
  std::mutex progress_mutex;
  std::size_t num_done = 0;
  parallel_for_each_index(
      params.size(), num_threads,
      [&] { return std::make_unique<HexapodEvaluator>(model, world, config, factory); },
      [&](HexapodEvaluator& evaluator, std::size_t i) {
        results[i] = evaluator.run(params[i]);
        if (on_done) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          on_done(++num_done);
        }
      });
  return results;
}

}  // namespace ite::robots::hexapod
