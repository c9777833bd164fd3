// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Engine, clutch, gearbox, final drive and brakes of the four-wheel plant (thesis section 2.3.1,
/// eq. 2.14-2.19). Immutable parameters and pure functions; the gear is state of the plant.

#include <vector>

#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// Converts [rpm] to [rad/s].
inline constexpr double kRadPerSecPerRpm = 3.14159265358979323846 / 30.0;

/// Result of one powertrain evaluation at a given gear, driven-wheel speed and throttle.
struct PowertrainOutput {
  double engine_speed_rad_s = 0.0;  ///< omega_e; held at idle while the clutch slips [rad/s]
  double engine_rpm = 0.0;          ///< omega_e [rpm]
  double engine_torque_nm = 0.0;    ///< torque through the clutch T_G (eq. 2.14, 2.16a) [N m]
  /// Drive torque at the driven axle, summed over its wheels, before brakes (eq. 2.18a without
  /// T_B) [N m].
  double axle_torque_nm = 0.0;
  /// d axle_torque / d omega_wheel at fixed throttle [N m s/rad]; 0 while the clutch slips.
  double daxle_torque_dwheel_speed = 0.0;
  bool clutch_slipping = false;  ///< true below idle: the engine is held at idle_rpm
};

/// The powertrain of eq. 2.14-2.19 with a stiff clutch above idle.
///
/// Engine: T_e = T_emax(omega_e) t_p - T_f(omega_e), T_f = c0 + c1 omega_e (eq. 2.14, 2.15),
/// T_emax piecewise linear in the full-load map, constant beyond its ends. Clutch: stiff above
/// idle (eq. 2.16), so omega_e = omega_wheel gamma_G gamma_f (eq. 2.17b, 2.18b). Below idle (in
/// practice only in first gear, since the gearbox shifts down at downshift_rpm > idle_rpm) the
/// clutch slips: the engine is held at idle and passes max(0, T_emax(idle) t_p - T_f(idle)), so
/// the truck can pull away and is never dragged backwards by engine friction. Gearbox and final
/// drive multiply the torque by gamma eta (eq. 2.17a, 2.18a).
class Powertrain {
 public:
  /// The parameters must have passed VehicleParams::validate().
  explicit Powertrain(const PowertrainParams& params);

  /// Number of forward gears.
  int numGears() const { return static_cast<int>(ratio_.size()); }
  /// Overall ratio gamma_G(gear) gamma_f, gear in [1, numGears()] [-].
  double overallRatio(int gear) const noexcept { return ratio_[gear - 1]; }
  /// Engine speed for a driven-wheel speed in a gear, stiff clutch (eq. 2.17b, 2.18b) [rad/s].
  double engineSpeed(int gear, double wheel_speed_rad_s) const noexcept {
    return wheel_speed_rad_s * ratio_[gear - 1];
  }

  /// Full-load torque T_emax(omega_e) of the map [N m].
  double fullLoadTorqueNm(double engine_speed_rad_s) const noexcept;
  /// Slope d T_emax / d omega_e of the map [N m s/rad] (0 outside the map).
  double fullLoadTorqueSlope(double engine_speed_rad_s) const noexcept;
  /// Engine friction T_f = c0 + c1 omega_e (eq. 2.15) [N m].
  double frictionTorqueNm(double engine_speed_rad_s) const noexcept;

  /// The gear after one shift decision at this driven-wheel speed: up one gear above
  /// upshift_rpm, down one below downshift_rpm, otherwise unchanged. A shift is refused when it
  /// would land beyond the opposite threshold, so the gearbox cannot hunt.
  int selectGear(int gear, double wheel_speed_rad_s) const noexcept;
  /// The gear a truck cruising at this wheel speed is in after accelerating: the lowest gear
  /// whose engine speed does not exceed upshift_rpm (the highest gear if none).
  int matchingGear(double wheel_speed_rad_s) const noexcept;

  /// Engine and drive torque at a gear, driven-wheel speed [rad/s] and throttle t_p in [0, 1].
  PowertrainOutput evaluate(int gear, double wheel_speed_rad_s, double throttle) const noexcept;
  /// Throttle that makes the axle torque equal axle_torque_nm in steady state, clamped to
  /// [0, 1]; 0 if the demand is not positive.
  double throttleFor(int gear, double wheel_speed_rad_s, double axle_torque_nm) const noexcept;
  /// Total brake torque over all wheels, T_B = T_Bmax b_p (eq. 2.19) [N m].
  double brakeTorqueNm(double brake) const noexcept { return max_brake_nm_ * brake; }

  const PowertrainParams& params() const { return params_; }

 private:
  PowertrainParams params_;
  std::vector<double> ratio_;      // gamma_G gamma_f per gear
  std::vector<double> map_rad_s_;  // map abscissae [rad/s]
  std::vector<double> map_nm_;     // map ordinates [N m]
  double efficiency_ = 1.0;        // eta_G eta_f
  double idle_rad_s_ = 0.0;
  double upshift_rad_s_ = 0.0;  // engine speeds of the shift thresholds
  double downshift_rad_s_ = 0.0;
  double max_brake_nm_ = 0.0;
};

}  // namespace truckmpc::vehicle
