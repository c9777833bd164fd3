// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The time-indexed reference trajectory the MPC tracks (thesis sections 4.1-4.3).

#include <span>
#include <vector>

#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/path.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::reference {

/// How the steering angle, side velocity and yaw rate references are made.
enum class SteeringReference {
  /// Kinematic (thesis eq. 4.8-4.10): yaw rate (psi_{i+1} - psi_i) / T_s,
  /// delta = atan(L (psi_{i+1} - psi_i) / (v_i T_s)) with L = l_f + l_r, v_y = 0.
  kKinematic,
  /// Steady-state cornering of the linear dynamic bicycle (axle stiffnesses C_F = 2 C_f,
  /// C_R = 2 C_r; small angles) at the waypoints' curvature kappa_i = (psi_{i+1} - psi_i) /
  /// (v_i T_s) and speed v: yaw rate r = v kappa, v_y = (l_r - m v^2 l_f / (L C_R)) v kappa,
  /// delta = (L + K_us v^2) kappa with K_us = m (l_r / C_F - l_f / C_R) / L; the heading is turned
  /// by the side-slip angle atan(v_y / v) so that the velocity, not the body, follows the path.
  kDynamicSteadyState,
};
const char* toString(SteeringReference s) noexcept;

/// How psi_ref is taken from the path.
enum class HeadingReference {
  /// atan2 of successive waypoints (thesis eq. 4.7 with atan2), unwrapped. It is the heading of
  /// the chord, i.e. the path's heading about half a step ahead.
  kWaypointChord,
  /// The path's exact tangent at the waypoint.
  kPathTangent,
};
const char* toString(HeadingReference h) noexcept;

/// Options of the reference generation.
struct ReferenceOptions {
  double dt_s = 0.05;  ///< sampling time T_s [s], > 0 (thesis section 5.2)
  SteeringReference steering = SteeringReference::kKinematic;
  HeadingReference heading = HeadingReference::kWaypointChord;
  double start_s_m = 0.0;  ///< arc length of the first waypoint [m]

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// The reference at the sampling instants t_i = i T_s, i = 0..size()-1.
///
/// Waypoints (eq. 4.3): s_{i+1} = s_i + v_i T_s with v_i = profile.speed(s_i), and
/// (X_i, Y_i) = path.at(s_i) exactly, so successive waypoints are v_i T_s apart in arc length.
/// a_i = profile.acceleration(s_i), the profile's own acceleration at the waypoint (so |a_i| never
/// exceeds the profile's limit); v_y and the yaw rate per SteeringReference.
struct Trajectory {
  double dt_s = 0.05;                 ///< sampling time [s]
  std::vector<State> z;               ///< [X, Y, psi, v_x, v_y, yaw_rate] at each sample
  std::vector<Input> u;               ///< [a, delta] at each sample
  std::vector<double> s_m;            ///< arc length of each waypoint [m]
  std::vector<double> curvature_1pm;  ///< path curvature at each waypoint [1/m]
  std::vector<double> time_s;         ///< t_i = i dt_s [s]
  /// Samples [manoeuvre_begin, manoeuvre_end) lie in the path's manoeuvre window (the lane change
  /// or the turn proper, for metrics); -1 when the path has none.
  int manoeuvre_begin = -1;
  int manoeuvre_end = -1;

  Path path;  ///< the path, used to extend the reference past the last sample
  SteeringReference steering = SteeringReference::kKinematic;
  double wheelbase_m = 0.0;                   ///< L [m]
  double lr_m = 0.0;                          ///< CoG to rear axle l_r [m], for v_y
  double understeer_gradient_rad_s2_m = 0.0;  ///< K_us [rad s^2/m], for the dynamic option
  double rear_side_slip_coeff_s2_m = 0.0;     ///< m l_f / (L C_R) [s^2/m], for v_y

  /// Number of samples.
  int size() const noexcept { return static_cast<int>(z.size()); }
  /// The reference state at sample i. Past the end: constant speed along the path (and its
  /// straight extension) with steady-state yaw rate and steering; before 0: sample 0. noexcept,
  /// no allocation.
  State state(int i) const noexcept;
  /// The reference input at sample i, extended like state(): a = 0 past the end.
  Input input(int i) const noexcept;
};

/// The reference re-planned from where the truck is (after a vehicle held it back, issue 10): the
/// waypoints s_{i+1} = s_i + v_i T_s from s0_m with v_i = min(the reference's own speed at s_i
/// (interpolated in arc length), v0_mps + accel_max_mps2 i T_s), so it never asks for more than
/// the speed profile at that point of the road and starts at the truck's speed; states and
/// inputs as makeTrajectory's at those waypoints, with the path's tangent and curvature (yaw
/// rate v kappa, the steering and side velocity of the reference's SteeringReference at v), a_i =
/// (v_{i+1} - v_i) / T_s. Fills z.size() samples (u.size() must equal it). noexcept, no
/// allocation.
void replannedWindow(const Trajectory& ref, double s0_m, double v0_mps, double accel_max_mps2,
                     std::span<State> z, std::span<Input> u) noexcept;

/// Builds the reference for a run of duration_s plus one horizon: floor(duration_s / dt_s + 0.5)
/// + horizon + 1 samples. Throws std::invalid_argument on bad options, duration or horizon.
Trajectory makeTrajectory(const Path& path, const SpeedProfile& profile,
                          const vehicle::VehicleParams& vehicle, const ReferenceOptions& options,
                          double duration_s, int horizon);

}  // namespace truckmpc::reference
