// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/vehicle/vehicle_file.hpp"

#include <limits>
#include <stdexcept>

#include "common/detail/yaml_reader.hpp"
#include "truckmpc/common/data_path.hpp"

namespace truckmpc::vehicle {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

void readMagicFormula(truckmpc::detail::YamlMap m, MagicFormulaParams& p) {
  p.nominal_load_n = m.number("nominal_load_n", -kInf, kInf);
  p.max_load_n = m.number("max_load_n", -kInf, kInf);
  p.slip_stiffness_p_kx2 = m.number("slip_stiffness_p_kx2", -kInf, kInf);
  p.slip_stiffness_p_kx3 = m.number("slip_stiffness_p_kx3", -kInf, kInf);
  p.shape_x = m.number("shape_x", -kInf, kInf);
  p.peak_mu_x = m.number("peak_mu_x", -kInf, kInf);
  p.peak_mu_x_load_sensitivity = m.number("peak_mu_x_load_sensitivity", -kInf, kInf);
  p.slip_stiffness_per_load = m.number("slip_stiffness_per_load", -kInf, kInf);
  p.curvature_x = m.number("curvature_x", -kInf, kInf);
  p.shape_y = m.number("shape_y", -kInf, kInf);
  p.peak_mu_y = m.number("peak_mu_y", -kInf, kInf);
  p.peak_mu_y_load_sensitivity = m.number("peak_mu_y_load_sensitivity", -kInf, kInf);
  p.curvature_y = m.number("curvature_y", -kInf, kInf);
  p.cornering_stiffness_p_ky1 = m.number("cornering_stiffness_p_ky1", -kInf, kInf);
  p.cornering_stiffness_p_ky2 = m.number("cornering_stiffness_p_ky2", -kInf, kInf);
  m.finish();
}

}  // namespace

namespace {

VehicleParams loadVehicle(const std::string& path) {
  using truckmpc::detail::YamlMap;
  YamlMap root(truckmpc::detail::loadYamlFile(path), "", path);
  VehicleParams v;
  v.name = root.string("name");
  {
    YamlMap c = root.map("chassis");
    auto& p = v.chassis;
    p.mass_kg = c.number("mass_kg", -kInf, kInf);
    p.yaw_inertia_kgm2 = c.number("yaw_inertia_kgm2", -kInf, kInf);
    p.lf_m = c.number("lf_m", -kInf, kInf);
    p.lr_m = c.number("lr_m", -kInf, kInf);
    p.track_front_m = c.number("track_front_m", -kInf, kInf);
    p.track_rear_m = c.number("track_rear_m", -kInf, kInf);
    p.width_m = c.number("width_m", -kInf, kInf);
    p.cornering_stiffness_front_n_rad = c.number("cornering_stiffness_front_n_rad", -kInf, kInf);
    p.cornering_stiffness_rear_n_rad = c.number("cornering_stiffness_rear_n_rad", -kInf, kInf);
    p.frontal_area_m2 = c.number("frontal_area_m2", -kInf, kInf);
    p.drag_coefficient = c.number("drag_coefficient", -kInf, kInf);
    p.air_density_kg_m3 = c.number("air_density_kg_m3", -kInf, kInf);
    p.rolling_resistance_coeff = c.number("rolling_resistance_coeff", -kInf, kInf);
    p.cog_height_m = c.number("cog_height_m", -kInf, kInf);
    p.length_m = c.number("length_m", -kInf, kInf, 0.0);
    p.front_overhang_m = c.number("front_overhang_m", -kInf, kInf, 0.0);
    c.finish();
  }
  {
    YamlMap w = root.map("wheel");
    v.wheel.inertia_kgm2 = w.number("inertia_kgm2", -kInf, kInf);
    v.wheel.radius_m = w.number("radius_m", -kInf, kInf);
    v.wheel.tyres_per_wheel_rear =
        static_cast<int>(w.number("tyres_per_wheel_rear", 1.0, 2.0, 1.0));
    w.finish();
  }
  {
    YamlMap t = root.map("tyre");
    const bool mf =
        t.choice("model", {"burckhardt", "magic_formula"}, "burckhardt") == "magic_formula";
    v.tyre.relaxation_length_m = t.number("relaxation_length_m", -kInf, kInf);
    if (mf) {
      v.tyre_model = TyreModelKind::kMagicFormula;
      // Burckhardt's coefficients are not used; they keep values that pass validate().
      v.tyre.c1 = 1.0;
      v.tyre.c2 = 1.0;
      readMagicFormula(t.map("magic_formula"), v.magic_formula);
      v.magic_formula.relaxation_length_m = v.tyre.relaxation_length_m;
    } else {
      v.tyre.c1 = t.number("c1", -kInf, kInf);
      v.tyre.c2 = t.number("c2", -kInf, kInf);
      v.tyre.c3 = t.number("c3", -kInf, kInf);
    }
    t.finish();
  }
  if (auto r = root.optionalMap("roll")) {
    auto& q = v.roll;
    q.enabled = true;
    q.sprung_mass_kg = r->number("sprung_mass_kg", -kInf, kInf);
    q.sprung_cog_height_m = r->number("sprung_cog_height_m", -kInf, kInf);
    q.roll_inertia_kgm2 = r->number("roll_inertia_kgm2", -kInf, kInf);
    q.stiffness_front_nm_rad = r->number("stiffness_front_nm_rad", -kInf, kInf);
    q.stiffness_rear_nm_rad = r->number("stiffness_rear_nm_rad", -kInf, kInf);
    q.damping_front_nms_rad = r->number("damping_front_nms_rad", -kInf, kInf);
    q.damping_rear_nms_rad = r->number("damping_rear_nms_rad", -kInf, kInf);
    q.roll_centre_height_front_m = r->number("roll_centre_height_front_m", -kInf, kInf);
    q.roll_centre_height_rear_m = r->number("roll_centre_height_rear_m", -kInf, kInf);
    r->finish();
  }
  if (auto s = root.optionalMap("steering_actuator")) {
    v.steering.time_constant_s = s->number("time_constant_s", -kInf, kInf);
    v.steering.rate_limit_rad_s = s->number("rate_limit_rad_s", -kInf, kInf);
    v.steering.max_angle_rad = s->number("max_angle_rad", -kInf, kInf);
    s->finish();
  }
  {
    YamlMap p = root.map("powertrain");
    auto& q = v.powertrain;
    q.gear_ratios = p.numbers("gear_ratios", -kInf, kInf, 1);
    q.gear_efficiency = p.number("gear_efficiency", -kInf, kInf);
    q.final_drive_ratio = p.number("final_drive_ratio", -kInf, kInf);
    q.final_drive_efficiency = p.number("final_drive_efficiency", -kInf, kInf);
    q.max_brake_torque_nm = p.number("max_brake_torque_nm", -kInf, kInf);
    q.engine_friction_const_nm = p.number("engine_friction_const_nm", -kInf, kInf);
    q.engine_friction_slope_nm_s_rad = p.number("engine_friction_slope_nm_s_rad", -kInf, kInf);
    q.upshift_rpm = p.number("upshift_rpm", -kInf, kInf);
    q.downshift_rpm = p.number("downshift_rpm", -kInf, kInf);
    q.idle_rpm = p.number("idle_rpm", -kInf, kInf);
    q.torque_map_rpm = p.numbers("torque_map_rpm", -kInf, kInf, 2);
    q.torque_map_nm = p.numbers("torque_map_nm", -kInf, kInf, 2);
    q.brake_share_front = p.number("brake_share_front", -kInf, kInf);
    // Optional; the defaults (PowertrainParams) are the thesis model.
    const PowertrainParams d;
    q.governor_start_rpm = p.number("governor_start_rpm", -kInf, kInf, d.governor_start_rpm);
    q.governor_end_rpm = p.number("governor_end_rpm", -kInf, kInf, d.governor_end_rpm);
    q.speed_limit_mps = p.number("speed_limit_mps", -kInf, kInf, d.speed_limit_mps);
    q.speed_limit_band_mps = p.number("speed_limit_band_mps", -kInf, kInf, d.speed_limit_band_mps);
    q.shift_interruption_s = p.number("shift_interruption_s", -kInf, kInf, d.shift_interruption_s);
    q.shift_dwell_s = p.number("shift_dwell_s", -kInf, kInf, d.shift_dwell_s);
    q.shift_on_vehicle_speed =
        p.choice("shift_speed", {"engine", "vehicle"}, "engine") == "vehicle";
    q.engine_inertia_kgm2 = p.number("engine_inertia_kgm2", -kInf, kInf, d.engine_inertia_kgm2);
    p.finish();
  }
  {
    YamlMap c = root.map("cruise");
    v.cruise.kp_per_mps = c.number("kp_per_mps", -kInf, kInf);
    v.cruise.ki_per_m = c.number("ki_per_m", -kInf, kInf);
    v.cruise.max_integral = c.number("max_integral", -kInf, kInf);
    // Optional; the defaults are those of CruiseControlParams.
    const CruiseControlParams d;
    v.cruise.stop_reference_mps = c.number("stop_reference_mps", -kInf, kInf, d.stop_reference_mps);
    v.cruise.hold_speed_mps = c.number("hold_speed_mps", -kInf, kInf, d.hold_speed_mps);
    v.cruise.hold_brake = c.number("hold_brake", -kInf, kInf, d.hold_brake);
    v.cruise.hold_brake_rate_per_s =
        c.number("hold_brake_rate_per_s", -kInf, kInf, d.hold_brake_rate_per_s);
    v.cruise.max_accel_mps2 = c.number("max_accel_mps2", -kInf, kInf, d.max_accel_mps2);
    v.cruise.max_decel_mps2 = c.number("max_decel_mps2", -kInf, kInf, d.max_decel_mps2);
    c.finish();
  }
  root.finish();
  try {
    v.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  return v;
}

}  // namespace

VehicleParams loadVehicleFile(const std::string& path) {
  try {
    return loadVehicle(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": " + e.msg);  // never a bare "bad conversion"
  }
}

VehicleParams loadDefaultTruck() {
  return loadVehicleFile(truckmpc::dataPath("vehicles/thesis_truck.yaml"));
}

}  // namespace truckmpc::vehicle
