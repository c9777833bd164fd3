// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/vehicle/vehicle_params.hpp"

#include "truckmpc/common/validation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace truckmpc::vehicle {

namespace {
void check(const char* field, double v, double lo, double hi) {
  requireRange("field", field, v, lo, hi);
}
void checkPositive(const char* field, double v, double hi) {
  requireRange("field", field, v, 0.0, hi, true);
}
}  // namespace

void VehicleParams::validate() const {
  const auto& c = chassis;
  // Lower bounds: a road vehicle the models are meant for (a 1 kg or 1 cm-wheelbase "truck"
  // would pass a positivity check and give a meaningless simulation).
  check("chassis.mass_kg", c.mass_kg, 500.0, 1e5);
  checkPositive("chassis.yaw_inertia_kgm2", c.yaw_inertia_kgm2, 1e7);
  checkPositive("chassis.lf_m", c.lf_m, 20.0);
  checkPositive("chassis.lr_m", c.lr_m, 20.0);
  check("chassis.wheelbase (lf_m + lr_m)", c.wheelbase(), 1.0, 20.0);
  checkPositive("chassis.track_front_m", c.track_front_m, 4.0);
  checkPositive("chassis.track_rear_m", c.track_rear_m, 4.0);
  checkPositive("chassis.width_m", c.width_m, 5.0);
  checkPositive("chassis.cornering_stiffness_front_n_rad", c.cornering_stiffness_front_n_rad, 1e7);
  checkPositive("chassis.cornering_stiffness_rear_n_rad", c.cornering_stiffness_rear_n_rad, 1e7);
  check("chassis.frontal_area_m2", c.frontal_area_m2, 0.0, 50.0);
  check("chassis.drag_coefficient", c.drag_coefficient, 0.0, 3.0);
  check("chassis.air_density_kg_m3", c.air_density_kg_m3, 0.0, 5.0);
  check("chassis.rolling_resistance_coeff", c.rolling_resistance_coeff, 0.0, 0.1);
  check("chassis.cog_height_m", c.cog_height_m, 0.0, 5.0);
  check("chassis.length_m", c.length_m, 0.0, 30.0);
  check("chassis.front_overhang_m", c.front_overhang_m, 0.0, 5.0);
  if (c.length_m > 0.0 && !(c.front_overhang_m + c.wheelbase() < c.length_m)) {
    throw std::invalid_argument(
        "field 'chassis.length_m' must exceed chassis.front_overhang_m + the wheelbase");
  }

  checkPositive("wheel.inertia_kgm2", wheel.inertia_kgm2, 1e3);
  checkPositive("wheel.radius_m", wheel.radius_m, 2.0);

  checkPositive("tyre.c1", tyre.c1, 3.0);
  checkPositive("tyre.c2", tyre.c2, 1e3);
  check("tyre.c3", tyre.c3, 0.0, 3.0);
  check("tyre.relaxation_length_m", tyre.relaxation_length_m, 0.0, 5.0);

  if (tyre_model == TyreModelKind::kMagicFormula) magic_formula.validate();
  if (roll.enabled) {
    const auto& r = roll;
    checkPositive("roll.sprung_mass_kg", r.sprung_mass_kg, c.mass_kg);
    checkPositive("roll.sprung_cog_height_m", r.sprung_cog_height_m, 5.0);
    checkPositive("roll.roll_inertia_kgm2", r.roll_inertia_kgm2, 1e6);
    checkPositive("roll.stiffness_front_nm_rad", r.stiffness_front_nm_rad, 1e8);
    checkPositive("roll.stiffness_rear_nm_rad", r.stiffness_rear_nm_rad, 1e8);
    check("roll.damping_front_nms_rad", r.damping_front_nms_rad, 0.0, 1e7);
    check("roll.damping_rear_nms_rad", r.damping_rear_nms_rad, 0.0, 1e7);
    check("roll.roll_centre_height_front_m", r.roll_centre_height_front_m, 0.0,
          r.sprung_cog_height_m);
    check("roll.roll_centre_height_rear_m", r.roll_centre_height_rear_m, 0.0,
          r.sprung_cog_height_m);
  }
  check("steering_actuator.time_constant_s", steering.time_constant_s, 0.0, 2.0);
  check("steering_actuator.rate_limit_rad_s", steering.rate_limit_rad_s, 0.0, 10.0);
  check("steering_actuator.max_angle_rad", steering.max_angle_rad, 0.0, 1.2);

  const auto& p = powertrain;
  if (p.gear_ratios.empty() || p.gear_ratios.size() > 32) {
    throw std::invalid_argument("field 'powertrain.gear_ratios' must list 1 to 32 gear ratios");
  }
  for (std::size_t i = 0; i < p.gear_ratios.size(); ++i) {
    checkPositive("powertrain.gear_ratios[i]", p.gear_ratios[i], 100.0);
    if (i > 0 && !(p.gear_ratios[i] < p.gear_ratios[i - 1])) {
      throw std::invalid_argument(
          "field 'powertrain.gear_ratios' must be strictly decreasing (gear 1 first); entry " +
          std::to_string(i) + " is not");
    }
  }
  check("powertrain.gear_efficiency", p.gear_efficiency, 0.5, 1.0);
  checkPositive("powertrain.final_drive_ratio", p.final_drive_ratio, 20.0);
  check("powertrain.final_drive_efficiency", p.final_drive_efficiency, 0.5, 1.0);
  checkPositive("powertrain.max_brake_torque_nm", p.max_brake_torque_nm, 1e6);
  check("powertrain.engine_friction_const_nm", p.engine_friction_const_nm, 0.0, 1e3);
  check("powertrain.engine_friction_slope_nm_s_rad", p.engine_friction_slope_nm_s_rad, 0.0, 10.0);
  checkPositive("powertrain.idle_rpm", p.idle_rpm, 2000.0);
  checkPositive("powertrain.downshift_rpm", p.downshift_rpm, 5000.0);
  checkPositive("powertrain.upshift_rpm", p.upshift_rpm, 5000.0);
  if (!(p.downshift_rpm >= p.idle_rpm)) {
    throw std::invalid_argument(
        "field 'powertrain.downshift_rpm' must be at least powertrain.idle_rpm");
  }
  // Without hysteresis wider than one ratio step the gearbox would hunt between two gears.
  for (std::size_t i = 1; i < p.gear_ratios.size(); ++i) {
    const double rpm_after_upshift = p.upshift_rpm * p.gear_ratios[i] / p.gear_ratios[i - 1];
    if (!(rpm_after_upshift > p.downshift_rpm)) {
      throw std::invalid_argument(
          "fields 'powertrain.upshift_rpm'/'powertrain.downshift_rpm' would make the gearbox hunt: "
          "an up-shift "
          "into gear " +
          std::to_string(i + 1) + " lands below the down-shift speed");
    }
  }
  if (p.torque_map_rpm.size() < 2 || p.torque_map_rpm.size() != p.torque_map_nm.size()) {
    throw std::invalid_argument(
        "fields 'powertrain.torque_map_rpm' and 'powertrain.torque_map_nm' must have the same "
        "length, at least 2");
  }
  for (std::size_t i = 0; i < p.torque_map_rpm.size(); ++i) {
    checkPositive("powertrain.torque_map_rpm[i]", p.torque_map_rpm[i], 5000.0);
    check("powertrain.torque_map_nm[i]", p.torque_map_nm[i], 0.0, 1e4);
    if (i > 0 && !(p.torque_map_rpm[i] > p.torque_map_rpm[i - 1])) {
      throw std::invalid_argument("field 'powertrain.torque_map_rpm' must be strictly increasing");
    }
  }
  check("powertrain.brake_share_front", p.brake_share_front, 0.0, 1.0);
  check("powertrain.governor_start_rpm", p.governor_start_rpm, 0.0, 5000.0);
  check("powertrain.governor_end_rpm", p.governor_end_rpm, 0.0, 5000.0);
  if (p.governor_start_rpm != 0.0 || p.governor_end_rpm != 0.0) {
    // The clutch model holds the engine at idle below idle_rpm with the full-load torque of the
    // map there, so the governor must act above idle.
    if (!(p.governor_start_rpm > p.idle_rpm && p.governor_end_rpm > p.governor_start_rpm)) {
      std::ostringstream s;
      s.precision(10);
      s << "fields 'powertrain.governor_start_rpm' = " << p.governor_start_rpm
        << " and 'powertrain.governor_end_rpm' = " << p.governor_end_rpm
        << " are not allowed; allowed: both 0 (no governor) or powertrain.idle_rpm (" << p.idle_rpm
        << ") < governor_start_rpm < governor_end_rpm <= 5000";
      throw std::invalid_argument(s.str());
    }
  }
  check("powertrain.speed_limit_mps", p.speed_limit_mps, 0.0, 100.0);
  checkPositive("powertrain.speed_limit_band_mps", p.speed_limit_band_mps, 10.0);
  check("powertrain.shift_interruption_s", p.shift_interruption_s, 0.0, 5.0);
  check("powertrain.shift_dwell_s", p.shift_dwell_s, 0.0, 30.0);
  check("powertrain.engine_inertia_kgm2", p.engine_inertia_kgm2, 0.0, 50.0);

  checkPositive("cruise.kp_per_mps", cruise.kp_per_mps, 100.0);
  check("cruise.ki_per_m", cruise.ki_per_m, 0.0, 100.0);
  check("cruise.max_integral", cruise.max_integral, 0.0, 1.0);
  check("cruise.stop_reference_mps", cruise.stop_reference_mps, 0.0, 5.0);
  check("cruise.hold_speed_mps", cruise.hold_speed_mps, 0.0, 5.0);
  check("cruise.hold_brake", cruise.hold_brake, 0.0, 1.0);
  check("cruise.hold_brake_rate_per_s", cruise.hold_brake_rate_per_s, 0.0, 1000.0);
  check("cruise.max_accel_mps2", cruise.max_accel_mps2, 0.0, 10.0);
  check("cruise.max_decel_mps2", cruise.max_decel_mps2, 0.0, 10.0);
}

}  // namespace truckmpc::vehicle
