// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Speed references along a path (thesis section 4.2): constant, the jerk-limited slow-down
/// before a curve and speed-up after it (eq. 4.4-4.6), and the profile of a real road.

#include <vector>

#include "truckmpc/reference/path.hpp"

namespace truckmpc::reference {

/// A speed reference v(s) over arc length: knots (s_k, v_k, a_k) interpolated linearly, constant
/// before the first knot and after the last (with a = 0 there).
class SpeedProfile {
 public:
  /// Constant speed v_mps (> 0) everywhere.
  static SpeedProfile constant(double v_mps);
  /// Knots: s strictly increasing [m], v >= 0 [m/s], a the acceleration dv/dt = v dv/ds [m/s^2]
  /// (same sizes, at least one). Throws std::invalid_argument otherwise. A knot at v = 0 is a
  /// standstill (a start from rest, a stop): see hasStandstill() and advance().
  SpeedProfile(std::vector<double> s_m, std::vector<double> v_mps, std::vector<double> a_mps2);

  /// Speed at arc length s [m/s]. Never allocates.
  double speed(double s_m) const noexcept;
  /// Acceleration at arc length s [m/s^2]. Never allocates.
  double acceleration(double s_m) const noexcept;

  /// True when a knot is at v = 0 (a start from rest or a stop): such a profile is timed by
  /// advance(), since s_{i+1} = s_i + v_i T_s (thesis eq. 4.3) never leaves a point where v = 0.
  bool hasStandstill() const noexcept { return standstill_; }
  /// The arc length reached after dt_s from s_m [m], moving with constant jerk between
  /// consecutive knots (a linear in time from a_k to a_k+1: exact for the S-curves, whose knots
  /// are 0.01 s apart): the interval's duration T solves ds = v_k T + (2 a_k + a_k+1) T^2 / 6,
  /// finite when v_k = 0 (a start from rest). Where the knots' accelerations do not fit their
  /// speeds (the end speed off by > 10 %), constant acceleration: T = 2 ds / (v_k + v_k+1). A
  /// knot at v = 0 reached from a moving one is a stop: it stays there; past the last knot at the
  /// last speed. noexcept, never allocates.
  double advance(double s_m, double dt_s) const noexcept;

  const std::vector<double>& knotS() const noexcept { return s_; }  ///< [m]
  const std::vector<double>& knotV() const noexcept { return v_; }  ///< [m/s]
  const std::vector<double>& knotA() const noexcept { return a_; }  ///< [m/s^2]

 private:
  double interpolate(const std::vector<double>& y, double s_m, double outside_value,
                     bool hold_ends) const noexcept;
  std::vector<double> s_, v_, a_;
  bool standstill_ = false;
};

/// The slow-down before a curve and the speed-up after it (thesis eq. 4.4-4.6, figure 4.4).
///
/// Each change of speed is an S-curve in time: jerk -+jerk_max for T_a = a_max / jerk_max
/// (eq. 4.4), which changes the speed by v_diff = jerk_max T_a^2 / 2 (eq. 4.5), constant
/// acceleration for T_v = (|dv| - 2 v_diff) / a_max (eq. 4.6), then jerk back to zero for T_a;
/// when |dv| < a_max^2 / jerk_max the plateau is dropped and the peak is sqrt(|dv| jerk_max).
/// The slow-down ends exactly at curve_begin_m at v_curve_mps; the speed-up starts at
/// curve_end_m. The jerk default, 0.5 m/s^3, is a comfort value well inside the MPC's 20 m/s^3
/// (thesis table 5.2); a_max = 0.7 m/s^2 as in section 6.1.
struct CurveSpeedSpec {
  double v_cruise_mps = 10.0;  ///< speed before and after the curve [m/s], > 0
  double v_curve_mps = 6.0;    ///< speed in the curve [m/s], > 0
  double a_max_mps2 = 0.7;     ///< |a| limit [m/s^2], > 0
  double jerk_max_mps3 = 0.5;  ///< |da/dt| limit [m/s^3], > 0
  double curve_begin_m = 0.0;  ///< arc length of the curve entry [m]
  double curve_end_m = 0.0;    ///< arc length of the curve exit [m], >= curve_begin_m

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// Length of road [m] one S-curve needs to change the speed from v0 to v1 under the limits.
double speedChangeDistance(double v0_mps, double v1_mps, double a_max_mps2, double jerk_max_mps3);

/// v0_mps at s0_m (and before), the S-curve of eq. 4.4-4.6 to v1_mps under a_max_mps2 and
/// jerk_max_mps3, then v1_mps (v0 may be 0: a start from standstill). Throws
/// std::invalid_argument for a speed outside [0, 100) or a limit outside (0, 100).
SpeedProfile speedChangeProfile(double s0_m, double v0_mps, double v1_mps, double a_max_mps2,
                                double jerk_max_mps3);

/// The curve profile. Throws std::invalid_argument if the slow-down would have to start before
/// s = 0 (the approach is too short), naming the distance it needs.
SpeedProfile curveSpeedProfile(const CurveSpeedSpec& spec);
/// The curve profile for a path with a manoeuvre window (a turn): the spec's curve_begin_m and
/// curve_end_m are replaced by the path's manoeuvreBegin() and manoeuvreEnd().
SpeedProfile curveSpeedProfile(const Path& path, CurveSpeedSpec spec);

/// Limits of a real-road speed profile (thesis sections 5.2, 6.4; GCDC table 5.3).
struct RoadSpeedSpec {
  double speed_limit_mps = 50.0 / 3.6;  ///< global speed limit [m/s], > 0
  /// Optional speed limits along the road: piecewise constant, limit_mps[k] from limit_s_m[k] to
  /// limit_s_m[k+1] (e.g. Road::point_s_m and Road::v_mps); the global limit also applies.
  std::vector<double> limit_s_m;
  std::vector<double> limit_mps;
  double lateral_accel_max_mps2 = 2.0;  ///< v^2 |kappa| limit [m/s^2], > 0 (table 5.3)
  double accel_max_mps2 = 1.0;          ///< longitudinal acceleration limit [m/s^2], > 0
  double decel_max_mps2 = 1.0;          ///< longitudinal deceleration limit (> 0) [m/s^2]
  double jerk_max_mps3 = 0.5;           ///< |da/dt| limit [m/s^3], > 0
  double min_speed_mps = 1.0;           ///< the profile never goes below this [m/s], > 0
  /// Speed at s = 0 [m/s]; < 0: the limit there; below min_speed_mps (0: a start from
  /// standstill): the jerk-limited S-curve of CurveSpeedSpec (eq. 4.4-4.6) from it under
  /// accel_max_mps2 and jerk_max_mps3 (0 -> 10 m/s in 10 / a_max + a_max / jerk_max seconds).
  double start_speed_mps = -1.0;
  double end_speed_mps = -1.0;  ///< speed at the end [m/s]; < 0: free (> 0 otherwise)
  /// Standstill at this arc length (a stop line, or the road's end) and beyond [m], reached by
  /// the mirrored S-curve under decel_max_mps2 and jerk_max_mps3; < 0: no stop.
  double stop_s_m = -1.0;
  /// Where the run starts [m], >= 0: start_speed_mps (and the launch from standstill) apply here;
  /// before it the profile holds its value there.
  double start_s_m = 0.0;
  double grid_step_m = 0.25;  ///< resolution of the computation [m], > 0

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The real-road profile, computed in E = v^2 on a grid in s:
///  1. the cap E_max(s) = min(v_limit(s)^2, a_lat_max / |kappa(s)|), floored at min_speed^2;
///  2. a backward then a forward pass: E_k <= E_{k+1} + 2 decel ds and E_{k+1} <= E_k + 2 accel ds
///     (the classic forward-backward pass: the fastest profile under the cap and |a| limits);
///  3. jerk: an erosion (running minimum over +-W) followed by a moving average over +-W, with
///     W = v_max (accel + decel) / (2 jerk_max). Both keep E under the result of step 2 (so under
///     the cap), the average of a signal with |a| <= limits keeps |a| within them, and its
///     derivative is bounded: |da/ds| <= (accel + decel) / (2 W), so |jerk| = v |da/ds| <=
///     jerk_max. The price: slow-downs start up to 2 W earlier than the time-optimal profile would.
///  4. a start from standstill (or below min_speed_mps) and a stop: the window W is a distance, far
///  too long at walking
///     speeds (from 0.1 m/s the smoothed profile took 33 s to reach 5 m/s), so these are made in
///     time instead: the profile is min(launch(s), steps 1-3 (s), stop(s)), the launch being the
///     S-curve from 0 to the largest speed of steps 1-3 and the stop the S-curve from it down to
///     0 at stop_s_m, both sampled every 0.01 s. Where the road's profile is at a constant speed
///     where the launch ends (or the stop begins) — a straight with one limit — the acceleration
///     is continuous; where it is still changing there, the acceleration steps (within the
///     limits) at the junction.
SpeedProfile roadSpeedProfile(const Path& path, const RoadSpeedSpec& spec);

}  // namespace truckmpc::reference
