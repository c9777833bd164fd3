// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Vehicle parameters: the numbers of thesis table 5.1, table 2.1 and section 2.3.
/// A plain aggregate; the values live in vehicles/*.yaml and are read by vehicle::loadVehicleFile
/// (vehicle_file.hpp).

#include <cmath>
#include <string>
#include <vector>

#include "truckmpc/vehicle/magic_formula.hpp"

namespace truckmpc::vehicle {

/// Rigid-body chassis and resistances (thesis table 5.1, eq. 2.10, 2.12).
struct ChassisParams {
  double mass_kg = 0.0;                          ///< m [kg]
  double yaw_inertia_kgm2 = 0.0;                 ///< I about the z axis [kg m^2]
  double lf_m = 0.0;                             ///< CoG to front axle [m]
  double lr_m = 0.0;                             ///< CoG to rear axle [m]
  double track_front_m = 0.0;                    ///< b_f, distance between the front wheels [m]
  double track_rear_m = 0.0;                     ///< b_r, distance between the rear wheels [m]
  double width_m = 0.0;                          ///< body width W_V, for the safe-distance rule [m]
  double cornering_stiffness_front_n_rad = 0.0;  ///< C_f per front wheel [N/rad] (eq. 2.6)
  double cornering_stiffness_rear_n_rad = 0.0;   ///< C_r per rear wheel [N/rad] (eq. 2.6)
  double frontal_area_m2 = 0.0;                  ///< A_a [m^2]
  double drag_coefficient = 0.0;                 ///< C_D [-]
  double air_density_kg_m3 = 0.0;                ///< rho_a [kg/m^3]
  double rolling_resistance_coeff = 0.0;         ///< D_r [-]
  double cog_height_m = 0.0;  ///< CoG height of the whole vehicle, for the load transfer [m]
  /// Body length, bumper to bumper [m]; 0 = not given (optional in the vehicle file).
  double length_m = 0.0;
  /// Front bumper ahead of the front axle [m]; 0 = not given (optional in the vehicle file).
  double front_overhang_m = 0.0;

  /// Wheelbase L = l_f + l_r [m].
  double wheelbase() const { return lf_m + lr_m; }
  /// Curvature of the CoG's path at steering angle delta without tyre slip (the kinematic
  /// bicycle: the instantaneous centre lies on the rear axle's line at L / tan(delta) from the
  /// rear axle, so the CoG's radius is sqrt((L / tan delta)^2 + l_r^2)):
  /// tan(delta) / sqrt(L^2 + l_r^2 tan^2(delta)) [1/m]. Below tan(delta) / L, the rear axle's.
  double kinematicCogCurvature(double steer_rad) const {
    const double t = std::tan(steer_rad), L = wheelbase();
    return t / std::sqrt(L * L + lr_m * lr_m * t * t);
  }
  /// Overhang beyond each axle assumed when the file gives no length_m [m].
  static constexpr double kDefaultOverhangM = 1.0;
  /// Front bumper ahead of the CoG: l_f + front_overhang_m, or l_f + 1 m without a length [m].
  double frontBumperM() const {
    return length_m > 0.0 ? lf_m + front_overhang_m : lf_m + kDefaultOverhangM;
  }
  /// Rear bumper behind the CoG: length_m - frontBumperM(), or l_r + 1 m without a length [m].
  double rearBumperM() const {
    return length_m > 0.0 ? length_m - frontBumperM() : lr_m + kDefaultOverhangM;
  }
};

/// Air drag F_a = 1/2 rho C_D A v_x |v_x| (thesis eq. 2.12), signed with v_x [N].
double airDragN(const ChassisParams& c, double vx_mps) noexcept;
/// Default regularisation speed eps of the rolling resistance [m/s].
inline constexpr double kRollingResistanceEpsMps = 0.1;
/// Rolling resistance F_r = D_r m g sat(v_x / eps) (thesis eq. 2.10, as a regularised Coulomb
/// force that cannot push a vehicle at rest), signed with v_x [N].
double rollingResistanceN(const ChassisParams& c, double vx_mps, double eps_mps) noexcept;

/// Roll of the sprung mass about a roll axis through the two axles' roll centres, with
/// per-axle anti-roll stiffness and damping (the single-roll-axis yaw-roll model of Segel 1956,
/// as in Gillespie, "Fundamentals of Vehicle Dynamics", 1992, ch. 9 and Kiencke & Nielsen 2005,
/// ch. 7). Optional `roll:` section of the vehicle file; without it the plant has no roll degree
/// of freedom (the thesis).
struct RollParams {
  bool enabled = false;                     ///< the vehicle file has a roll section
  double sprung_mass_kg = 0.0;              ///< m_s, the mass that rolls (<= chassis.mass_kg) [kg]
  double sprung_cog_height_m = 0.0;         ///< height of the sprung mass' CoG above ground [m]
  double roll_inertia_kgm2 = 0.0;           ///< I_xx of the sprung mass about its own CoG [kg m^2]
  double stiffness_front_nm_rad = 0.0;      ///< roll stiffness of the front axle [N m/rad]
  double stiffness_rear_nm_rad = 0.0;       ///< roll stiffness of the rear axle [N m/rad]
  double damping_front_nms_rad = 0.0;       ///< roll damping of the front axle [N m s/rad]
  double damping_rear_nms_rad = 0.0;        ///< roll damping of the rear axle [N m s/rad]
  double roll_centre_height_front_m = 0.0;  ///< front roll centre above ground [m]
  double roll_centre_height_rear_m = 0.0;   ///< rear roll centre above ground [m]
};

/// The steering actuator between the commanded and the real road-wheel angle: first order with
/// time constant tau, rate limited, d(delta)/dt = sat((delta_cmd - delta) / tau, +-rate). Optional
/// `steering_actuator:` section; absent (all 0) = ideal (the thesis).
struct SteeringActuatorParams {
  double time_constant_s = 0.0;   ///< tau; 0 = no lag [s]
  double rate_limit_rad_s = 0.0;  ///< |d delta/dt| bound; 0 = unlimited [rad/s]
  double max_angle_rad = 0.0;     ///< |delta| bound of the road wheels; 0 = plant's default [rad]
};

/// Wheel rotation (thesis eq. 2.25).
struct WheelParams {
  double inertia_kgm2 = 0.0;  ///< I_w per wheel [kg m^2]
  double radius_m = 0.0;      ///< R [m]
  /// Tyres at each rear wheel station: 1, or 2 for twin (dual) tyres, which share the station's
  /// load and each add their force and inertia_kgm2 [-].
  int tyres_per_wheel_rear = 1;
};

/// Burckhardt friction model mu(s) = c1 (1 - exp(-c2 s)) - c3 s (thesis eq. 2.29).
struct BurckhardtParams {
  double c1 = 0.0;  ///< [-]
  double c2 = 0.0;  ///< [-]
  double c3 = 0.0;  ///< [-]
  /// Lateral relaxation length sigma: the lateral slip follows the kinematic slip with the
  /// first-order lag d(sigma_c)/dt = (|v_w| / sigma) (sigma_c,kin - sigma_c) (Pacejka, "Tire and
  /// Vehicle Dynamics", ch. 7); 0 = instantaneous force (the thesis) [m].
  double relaxation_length_m = 0.0;
};

/// Engine, gearbox, final drive and brakes (thesis section 2.3.1).
struct PowertrainParams {
  std::vector<double> gear_ratios;              ///< gamma_G per gear, gear 1 first (table 2.1) [-]
  double gear_efficiency = 1.0;                 ///< eta_G [-]
  double final_drive_ratio = 0.0;               ///< gamma_f [-]
  double final_drive_efficiency = 1.0;          ///< eta_f [-]
  double max_brake_torque_nm = 0.0;             ///< T_Bmax, total over all wheels [N m] (eq. 2.19)
  double engine_friction_const_nm = 0.0;        ///< T_f = const + slope * omega_e (eq. 2.15) [N m]
  double engine_friction_slope_nm_s_rad = 0.0;  ///< slope of eq. 2.15 [N m s/rad]
  double upshift_rpm = 0.0;                     ///< shift up above this engine speed [rpm]
  double downshift_rpm = 0.0;                   ///< shift down below this engine speed [rpm]
  double idle_rpm = 0.0;  ///< the engine is held at or above this speed (slipping clutch) [rpm]
  std::vector<double> torque_map_rpm;  ///< full-load curve abscissae, increasing [rpm]
  std::vector<double> torque_map_nm;   ///< full-load torque T_emax at torque_map_rpm [N m]
  /// Share of the brake torque on the front axle [-]; default by static axle load.
  double brake_share_front = 0.0;

  // Optional refinements (each off by default, so a vehicle file without them behaves as the
  // thesis model; values of a real truck: notes/powertrain_values.md).

  /// Governor: the full-load torque falls linearly from T_emax(governor_start_rpm) to 0 at
  /// governor_end_rpm (the governor's droop line) and is 0 beyond it. Both 0 = no governor (the
  /// map held constant beyond its end); otherwise idle_rpm < start < end [rpm].
  double governor_start_rpm = 0.0;
  double governor_end_rpm = 0.0;  ///< high idle, where the full-load torque reaches 0 [rpm]
  /// Speed limiter (EU Council Directive 92/6/EEC: 90 km/h for N3 trucks): the throttle is
  /// capped by a ceiling falling linearly from 1 at speed_limit_mps - speed_limit_band_mps to 0
  /// at speed_limit_mps (Powertrain::limitThrottle). 0 = no limiter [m/s].
  double speed_limit_mps = 0.0;
  double speed_limit_band_mps = 1.0;  ///< width of the throttle ramp below the limit [m/s]
  /// Automated manual gearbox: clutch-open time of one shift (no engine torque at the wheels,
  /// engine inertia decoupled). 0 = instantaneous shifts (the thesis) [s].
  double shift_interruption_s = 0.0;
  /// Time after a completed shift during which no new shift is decided. 0 = none [s].
  double shift_dwell_s = 0.0;
  /// The shift decision's speed: false = the engine speed from the driven wheels (the thesis'
  /// instantaneous gearbox, which hunts under wheel spin), true = the vehicle speed v_x / R, as a
  /// transmission control unit takes it from the non-driven wheels.
  bool shift_on_vehicle_speed = false;
  /// Engine (flywheel, crankshaft, clutch) rotational inertia J_e; 0 = neglected (the thesis)
  /// [kg m^2].
  double engine_inertia_kgm2 = 0.0;
};

/// PI cruise controller (thesis section 2.3.1, figure 2.4).
struct CruiseControlParams {
  double kp_per_mps = 0.0;    ///< proportional gain, pedal per m/s of speed error [1/(m/s)]
  double ki_per_m = 0.0;      ///< integral gain, pedal per metre of integrated error [1/m]
  double max_integral = 0.0;  ///< anti-windup bound on the integral's pedal share [-]

  // Stop and hold (on by default): with a stop command v_ref <= stop_reference_mps and the
  // measured speed below hold_speed_mps (including rolling backwards), the controller applies
  // hold_brake, no throttle, and resets its integral. hold_brake = 0 or hold_speed_mps = 0
  // switches it off.
  double stop_reference_mps = 0.1;  ///< a reference at or below this is a stop command [m/s]
  double hold_speed_mps = 0.5;      ///< hold below this measured speed [m/s]
  /// Brake pedal while holding [-]. 0.2 gives the thesis truck T_B = 16.8 kN m, which holds it
  /// on grades up to about 20 % (T_B / (m g R) = 16800 / 84023) and stops it from 0.5 m/s
  /// within about 0.25 s on a level road.
  double hold_brake = 0.2;
  /// The hold's brake pedal rises from the last command's brake at no more than this rate
  /// [1/s]; 0 = at once (the first design). Stepping to 0.2 while still rolling below
  /// hold_speed_mps stopped the thesis truck with a jolt (2.1-2.4 m/s^2 at a plant step after a
  /// 0.5 m/s^2 stop). 0.4 /s is the thesis truck's 5 m/s^3 comfort jerk limit (issue 13) in
  /// pedal: 0.2 pedal decelerates it by about 1.96 m/s^2 (T_B / (m R)), so 5 / (1.96 / 0.2) =
  /// 0.51 /s, rounded down; the full hold is reached in 0.5 s.
  double hold_brake_rate_per_s = 0.4;

  // Set-point ramp (off by default): the reference the PI tracks moves towards v_ref at no more
  // than these rates. 0 = that direction unlimited (today's step reference) [m/s^2].
  double max_accel_mps2 = 0.0;
  double max_decel_mps2 = 0.0;  ///< magnitude of the largest reference decrease rate [m/s^2]
};

/// Which tyre force model the four-wheel plant uses.
enum class TyreModelKind {
  kBurckhardt,    ///< Burckhardt friction curve of the resultant slip (thesis eq. 2.29)
  kMagicFormula,  ///< Pacejka Magic Formula with load dependence (magic_formula.hpp)
};

/// All parameters of one vehicle.
struct VehicleParams {
  std::string name;  ///< free text
  ChassisParams chassis;
  WheelParams wheel;
  /// Burckhardt coefficients (used when tyre_model is kBurckhardt) and the lateral relaxation
  /// length (used by both tyre models).
  BurckhardtParams tyre;
  TyreModelKind tyre_model = TyreModelKind::kBurckhardt;
  MagicFormulaParams magic_formula;  ///< used when tyre_model is kMagicFormula
  RollParams roll;
  SteeringActuatorParams steering;
  PowertrainParams powertrain;
  CruiseControlParams cruise;

  /// Throws std::invalid_argument naming the first field that is missing its physical range.
  void validate() const;
};

}  // namespace truckmpc::vehicle
