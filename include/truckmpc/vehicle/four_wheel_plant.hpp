// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The four-wheel simulation plant (thesis section 2.3, eq. 2.20-2.29): chassis with four
/// Burckhardt tyres and wheel-spin dynamics, powertrain and PI cruise controller, stepped at a
/// fixed dt (1 ms by default) and keeping all of its state across steps. Modelling choices and
/// where they depart from the thesis: docs/four_wheel_plant.md.

#include <array>

#include "truckmpc/common/types.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/cruise_controller.hpp"
#include "truckmpc/vehicle/powertrain.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::vehicle {

/// Wheel indices (ISO frame: x forward, y left).
enum WheelIndex : int {
  kFrontLeft = 0,
  kFrontRight = 1,
  kRearLeft = 2,
  kRearRight = 3,
};
inline constexpr int kNumWheels = 4;

/// Options of the four-wheel plant.
struct FourWheelOptions {
  /// How psi is integrated; the same option as the bicycle model. The chassis equations use the
  /// yaw-rate state in either mode.
  HeadingMode heading = HeadingMode::kYawRateState;
  double dt_s = 1e-3;  ///< integration step of step(v_ref, delta) [s] (thesis table 5.1)
  /// Slip regularisation: the slip denominators max(v_w, v_R cos(alpha)) of eq. 2.24 are held
  /// at or above this speed, so the slips stay finite at standstill [m/s].
  double slip_speed_eps_mps = 1.0;
  /// Rolling resistance is D_r m g sat(v_x / this speed), so it cannot push a truck at rest [m/s].
  double rolling_speed_eps_mps = 0.1;
  /// Quasi-static longitudinal and lateral load transfer with the CoG height; off by default
  /// (the thesis uses the static loads of eq. 2.23).
  bool load_transfer = false;
  /// Steering angles are clamped to +-this, so tan(delta) stays finite [rad].
  double max_steer_rad = 1.2;

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Per-wheel quantities of the last step (evaluated at the start of the step).
struct WheelDiagnostics {
  double speed_rad_s = 0.0;       ///< omega_w at the start of the step [rad/s]
  double ground_speed_mps = 0.0;  ///< |v_w|, speed of the wheel's ground point [m/s]
  double slip_angle_rad = 0.0;    ///< alpha: wheel heading minus direction of v_w [rad]
  double long_slip = 0.0;         ///< s_L (eq. 2.24, regularised) [-]
  double lat_slip = 0.0;          ///< s_s (section 2.3.3, regularised) [-]
  /// Kinematic lateral slip sigma_c,kin = -v_c / D: lateral component of the wheel-frame slip
  /// vector from this step's kinematics (what the force would use without relaxation) [-].
  double lat_slip_kinematic = 0.0;
  /// Relaxed lateral slip sigma_c after this step's update, used for the force; equals
  /// lat_slip_kinematic when tyre.relaxation_length_m = 0 [-].
  double lat_slip_relaxed = 0.0;
  double resultant_slip = 0.0;        ///< s_Res (eq. 2.28) of the slip used for the force [-]
  double mu = 0.0;                    ///< Burckhardt friction coefficient (eq. 2.29) [-]
  double normal_force_n = 0.0;        ///< F_z (eq. 2.23, plus load transfer if enabled) [N]
  double longitudinal_force_n = 0.0;  ///< F_l in the wheel frame (eq. 2.22a) [N]
  double lateral_force_n = 0.0;       ///< F_c in the wheel frame (eq. 2.22b) [N]
  double drive_torque_nm = 0.0;       ///< drive torque on this wheel [N m]
  double brake_torque_nm = 0.0;       ///< brake torque capacity on this wheel (>= 0) [N m]
};

/// Everything of the last step besides the state.
struct FourWheelDiagnostics {
  int gear = 1;                       ///< gear after this step's shift decision [1..12]
  double engine_rpm = 0.0;            ///< engine speed [rpm]
  double engine_torque_nm = 0.0;      ///< clutch torque T_G [N m]
  bool clutch_slipping = false;       ///< engine held at idle (below idle_rpm)
  double throttle = 0.0;              ///< t_p [-]
  double brake = 0.0;                 ///< b_p [-]
  double axle_torque_nm = 0.0;        ///< drive torque on the rear axle (both wheels) [N m]
  double brake_torque_nm = 0.0;       ///< T_B = T_Bmax b_p over all wheels (eq. 2.19) [N m]
  double air_drag_n = 0.0;            ///< F_a, opposing v_x (eq. 2.12) [N]
  double rolling_resistance_n = 0.0;  ///< F_r, opposing v_x (eq. 2.10) [N]
  double vx_dot_mps2 = 0.0;           ///< dv_x/dt in the body frame [m/s^2]
  double vy_dot_mps2 = 0.0;           ///< dv_y/dt in the body frame [m/s^2]
  double yaw_accel_rad_s2 = 0.0;      ///< d(yaw-rate state)/dt [rad/s^2]
  double heading_rate_rad_s =
      0.0;  ///< psi_dot actually integrated (depends on HeadingMode) [rad/s]
  /// Acceleration along the heading, dv_x/dt - v_y psi_dot_heading [m/s^2].
  double longitudinal_accel_mps2 = 0.0;
  /// Acceleration across the heading, dv_y/dt + v_x psi_dot_heading [m/s^2].
  double lateral_accel_mps2 = 0.0;
  std::array<WheelDiagnostics, kNumWheels> wheels{};
};

/// The four-wheel plant. Owns its state: z = [X, Y, psi, v_x, v_y, yaw_rate], four wheel
/// speeds, four relaxed lateral tyre slips (tyre.relaxation_length_m > 0), the gear and the cruise
/// controller's integral. step() never allocates and never produces NaN or inf for finite inputs.
class FourWheelPlant {
 public:
  /// Validates params and options; throws std::invalid_argument naming the field.
  explicit FourWheelPlant(const VehicleParams& params, const FourWheelOptions& options = {});

  /// Restarts at chassis state z0 [SI, see types.hpp] with every wheel rolling without slip,
  /// steering 0, each relaxed lateral slip at its kinematic value (the steady state), the gear a
  /// truck accelerating to v_x would be in (Powertrain::matchingGear), and the cruise integral at
  /// the pedal that holds v_x against air drag and rolling resistance.
  void reset(const State& z0) noexcept;

  /// One step of options().dt_s under the cruise controller: v_ref_mps is the speed reference
  /// [m/s], delta_rad the front steering angle [rad].
  void step(double v_ref_mps, double delta_rad) noexcept { step(v_ref_mps, delta_rad, dt_); }
  /// One step of dt_s [s] (dt_s > 0; about 1 ms or less is accurate) under the cruise controller.
  void step(double v_ref_mps, double delta_rad, double dt_s) noexcept;
  /// One step of dt_s [s] with the pedals given directly (throttle, brake each clamped to
  /// [0, 1]; both may be non-zero here), bypassing the cruise controller.
  void stepPedals(double throttle, double brake, double delta_rad, double dt_s) noexcept;

  /// Chassis state z [SI, see types.hpp].
  const State& state() const { return z_; }
  /// Wheel speeds omega_w, indexed by WheelIndex [rad/s].
  const std::array<double, kNumWheels>& wheelSpeeds() const { return omega_; }
  /// Relaxed lateral slips sigma_c (tyre relaxation state), indexed by WheelIndex [-].
  const std::array<double, kNumWheels>& relaxedLateralSlips() const { return sig_c_relaxed_; }
  /// Current gear [1..numGears].
  int gear() const { return gear_; }
  /// The cruise controller (its integral is plant state).
  const CruiseController& cruiseController() const { return cruise_; }
  /// Diagnostics of the last step.
  const FourWheelDiagnostics& diagnostics() const { return diag_; }
  /// Simulated time since reset [s].
  double time() const { return time_s_; }

  /// Static wheel load of one front / rear wheel, eq. 2.23 [N].
  double staticLoadFrontN() const { return fz_front_; }
  double staticLoadRearN() const { return fz_rear_; }
  /// Small-slip cornering stiffness of one front / rear wheel at its static load:
  /// (c1 c2 - c3) F_z [N/rad] (exact first-order slope of the lateral force in alpha at free
  /// rolling; see docs/four_wheel_plant.md).
  double corneringStiffnessFrontNRad() const;
  double corneringStiffnessRearNRad() const;

  const VehicleParams& params() const { return params_; }
  const FourWheelOptions& options() const { return options_; }
  const Powertrain& powertrain() const { return powertrain_; }

 private:
  void advance(double throttle, double brake, double delta_rad, double dt_s) noexcept;

  VehicleParams params_;
  FourWheelOptions options_;
  Powertrain powertrain_;
  CruiseController cruise_;
  double dt_ = 1e-3;
  // Wheel positions in the body frame relative to the CoG [m].
  std::array<double, kNumWheels> wx_{}, wy_{};
  double fz_front_ = 0.0, fz_rear_ = 0.0;         // static loads per wheel [N]
  double inv_slope0_ = 0.0;                       // 1 / (c1 c2 - c3) [-]
  std::array<double, kNumWheels> brake_share_{};  // share of T_B per wheel [-]
  // Tyre-force specific forces of the previous step, for the optional load transfer [m/s^2].
  double load_ax_mps2_ = 0.0, load_ay_mps2_ = 0.0;

  State z_ = State::Zero();
  std::array<double, kNumWheels> omega_{};
  std::array<double, kNumWheels> sig_c_relaxed_{};  // relaxed lateral slip per wheel [-]
  int gear_ = 1;
  double time_s_ = 0.0;
  FourWheelDiagnostics diag_;
};

}  // namespace truckmpc::vehicle
