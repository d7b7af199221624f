#include "ite/sim/plant.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "ite/core/error.hpp"

namespace ite::sim {

namespace {

constexpr std::string_view kConfig = "world config";  // names the config in messages

}  // namespace

void WorldConfig::validate() const {
  require(std::isfinite(gravity_mps2) && gravity_mps2 >= 0.0, kConfig, "gravity_mps2", gravity_mps2,
          "a finite value >= 0");
  const double max_slope = std::numbers::pi / 4.0;
  require(std::isfinite(slope_rad) && std::abs(slope_rad) <= max_slope, kConfig, "slope_rad",
          slope_rad, "a value in [-pi/4, pi/4]");
  require(std::isfinite(contact_slip) && contact_slip >= 0.0, kConfig, "contact_slip", contact_slip,
          ">= 0");
  require(std::isfinite(contact_soft_erp) && contact_soft_erp >= 0.0 && contact_soft_erp <= 1.0,
          kConfig, "contact_soft_erp", contact_soft_erp, "a value in [0, 1]");
  require(std::isfinite(contact_soft_cfm) && contact_soft_cfm >= 0.0, kConfig, "contact_soft_cfm",
          contact_soft_cfm, ">= 0");
  require(max_contacts_per_pair >= 1 && max_contacts_per_pair <= 64, kConfig,
          "max_contacts_per_pair", max_contacts_per_pair, "an integer in [1, 64]");
  require(std::isfinite(contact_max_correcting_velocity_m_s)
              && contact_max_correcting_velocity_m_s > 0.0,
          kConfig, "contact_max_correcting_velocity_m_s", contact_max_correcting_velocity_m_s,
          "> 0");
  require(std::isfinite(servo.gain_per_s) && servo.gain_per_s > 0.0, kConfig, "servo.gain_per_s",
          servo.gain_per_s, "> 0");
  require(std::isfinite(servo.max_velocity_rad_s) && servo.max_velocity_rad_s > 0.0, kConfig,
          "servo.max_velocity_rad_s", servo.max_velocity_rad_s, "> 0");
  require(std::isfinite(servo.max_torque_nm) && servo.max_torque_nm >= 0.0, kConfig,
          "servo.max_torque_nm", servo.max_torque_nm, ">= 0");
  require(std::isfinite(servo.dead_band_rad_s) && servo.dead_band_rad_s >= 0.0, kConfig,
          "servo.dead_band_rad_s", servo.dead_band_rad_s, ">= 0");
}

WorldConfig WorldConfig::with_contact_time_step(double from_dt_s, double to_dt_s) const {
  require(std::isfinite(from_dt_s) && from_dt_s > 0.0, kConfig, "from_dt_s", from_dt_s, "> 0");
  require(std::isfinite(to_dt_s) && to_dt_s > 0.0, kConfig, "to_dt_s", to_dt_s, "> 0");
  const double kp = contact_soft_erp / (from_dt_s * contact_soft_cfm);
  const double kd = (1.0 - contact_soft_erp) / contact_soft_cfm;
  WorldConfig c = *this;
  c.contact_soft_erp = to_dt_s * kp / (to_dt_s * kp + kd);
  c.contact_soft_cfm = 1.0 / (to_dt_s * kp + kd);
  return c;
}

}  // namespace ite::sim
