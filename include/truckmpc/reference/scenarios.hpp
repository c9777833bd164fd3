// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The generated paths of thesis chapter 4 / section 6.1: a straight road, a lane change from two
/// quadratic Bezier curves and a turn at a T-intersection from one.

#include <array>

#include "truckmpc/reference/path.hpp"

namespace truckmpc::reference {

/// Left (counter-clockwise, towards +Y when driving along +X) or right.
enum class Side { kLeft, kRight };
const char* toString(Side s) noexcept;

/// A straight road from (x, y) along `heading_rad`, `length_m` long. Throws std::invalid_argument
/// if length_m <= 0 or a value is not finite.
Path makeStraight(double start_x_m, double start_y_m, double heading_rad, double length_m);

/// A lane change (thesis section 4.1): straight lead-in, two quadratic Bezier curves, straight
/// lead-out. In the frame of the lane (x along `heading_rad`, y to its left), with
/// X_s = lead_in_m, X_a = speed_mps * lane_change_time_s / 2, Y_s = 0, Y_e = +-lane_width_m and
/// the true midpoint Y_m = (Y_s + Y_e) / 2 (thesis eq. 4.2 is right only when Y_s = 0):
///   P0 = (X_s, Y_s), P1 = (X_s + c X_a, Y_s), P2 = (X_s + X_a, Y_m),
///   Q0 = P2,         Q1 = (X_s + 2 X_a - c X_a, Y_e), Q2 = (X_s + 2 X_a, Y_e).
/// P1, P2, Q1 are collinear with |P2 - P1| = |Q1 - P2|, so the join is C^1.
struct LaneChangeSpec {
  double start_x_m = 0.0;           ///< where the path (the lead-in) starts, global X [m]
  double start_y_m = 0.0;           ///< where the path starts, global Y [m]
  double heading_rad = 0.0;         ///< direction of the lane [rad]
  double lane_width_m = 3.5;        ///< lateral offset of the lane change [m], > 0
  double lane_change_time_s = 6.0;  ///< duration at speed_mps, about 6 s (Chen et al. 2013) [s]
  double speed_mps = 10.0;          ///< speed used for X_a = v T / 2 [m/s], > 0
  double c = 0.5;                   ///< Bezier tuning parameter, 0 < c < 1 [-]
  Side side = Side::kLeft;          ///< change to the left or to the right lane
  double lead_in_m = 50.0;          ///< straight before the lane change [m], >= 0
  double lead_out_m = 150.0;        ///< straight after it [m], >= 0

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The two Bezier curves {P, Q} of a lane change, in global coordinates.
std::array<QuadraticBezier, 2> laneChangeCurves(const LaneChangeSpec& spec);
/// The lane-change path; its manoeuvre window is the two Bezier curves.
Path makeLaneChange(const LaneChangeSpec& spec);

/// A turn at a T-intersection: straight approach, one quadratic Bezier curve, straight exit.
/// With t0 the approach direction and t1 = t0 rotated by +-turn_angle_rad:
///   P0 = start + approach_length_m t0,   P1 = P0 + entry_leg_m t0,   P2 = P1 + exit_leg_m t1.
/// The middle control point P1 is the corner where the approach and exit lines cross; it is
/// configured by the two legs (it must lie on both lines for the straights to be tangent). With
/// equal legs d the curvature is 1/(2d) at both ends and sqrt(2)/d at the apex of a 90 deg turn.
struct TurnSpec {
  double start_x_m = 0.0;    ///< start of the approach, global X [m]
  double start_y_m = 0.0;    ///< start of the approach, global Y [m]
  double heading_rad = 0.0;  ///< approach direction [rad]
  Side side = Side::kLeft;   ///< left ends at heading + turn_angle, right at - turn_angle
  double turn_angle_rad = 1.5707963267948966;  ///< 90 deg at a T-intersection, in (0, pi) [rad]
  double approach_length_m = 100.0;            ///< straight before the curve [m], >= 0
  double entry_leg_m = 30.0;                   ///< |P1 - P0| [m], > 0
  double exit_leg_m = 30.0;                    ///< |P2 - P1| [m], > 0
  double exit_length_m = 100.0;                ///< straight after the curve [m], >= 0

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The Bezier curve of a turn, in global coordinates.
QuadraticBezier turnCurve(const TurnSpec& spec);
/// The turn path; its manoeuvre window is the Bezier curve.
Path makeTurn(const TurnSpec& spec);

/// The shape of a lane change or a turn (issue 11 item 4; docs/references.md compares them).
enum class ManoeuvreShape {
  /// Continuous curvature and curvature rate, the default of new scenarios: the lane change's
  /// lateral offset is a septic polynomial (makeSmoothLaneChange), the turn is clothoid - arc -
  /// clothoid (makeClothoidTurn).
  kContinuousCurvature,
  /// The thesis' quadratic Bezier curves (section 4.1): curvature steps where they meet each
  /// other and the straights; kept for the table 6.1 reproduction.
  kBezier,
};
const char* toString(ManoeuvreShape s) noexcept;

/// The septic lateral offset of a continuous-curvature lane change, in the lane frame:
/// y(x) = W p(tau), p = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7, tau = x / X_L in [0, 1] (the
/// smoothest-step polynomial of degree 7: p', p'' and p''' vanish at both ends; p' = 140 tau^3
/// (1 - tau)^3). Peaks: |p''| = 84 sqrt(5) / 25 = 7.51 at tau = (5 -+ sqrt(5)) / 10, |p'''| =
/// 52.5 at tau = 1/2. With offset_m = W and length_m = X_L; x outside [0, X_L] is clamped.
struct SepticOffset {
  double y = 0.0;    ///< offset [m]
  double dy = 0.0;   ///< dy/dx [-]
  double d2y = 0.0;  ///< d2y/dx2 [1/m]
  double d3y = 0.0;  ///< d3y/dx3 [1/m^2]
};
SepticOffset septicOffset(double x_m, double length_m, double offset_m) noexcept;

/// The continuous-curvature lane change: straight lead-in, the septic offset over X_L =
/// speed_mps * lane_change_time_s (the length of the thesis' two Bezier curves, 2 X_a), straight
/// lead-out; the spec's `c` is not used. Its curvature is about y'' (small slopes): peak 7.51 W /
/// X_L^2, so the peak lateral acceleration is 7.51 W / T^2 at any speed (0.73 m/s^2 for 3.5 m in
/// 6 s). The curve is a C^2 cubic spline through the exact offset every <= 1 m, with zero slope
/// and zero curvature at both ends, so curvature is continuous everywhere, the joins with the
/// straights included. The manoeuvre window is the spline.
Path makeSmoothLaneChange(const LaneChangeSpec& spec);

/// A turn with continuous curvature: straight approach, a clothoid from kappa = 0 to 1/radius_m
/// over clothoid_length_m (curvature rate 1 / (radius_m clothoid_length_m)), a circular arc, the
/// mirrored clothoid back to 0, straight exit (the CC turn of Fraichard & Scheuer 2004). The arc
/// turns by turn_angle_rad - clothoid_length_m / radius_m, which must be >= 0.
struct ClothoidTurnSpec {
  double start_x_m = 0.0;    ///< start of the approach, global X [m]
  double start_y_m = 0.0;    ///< start of the approach, global Y [m]
  double heading_rad = 0.0;  ///< approach direction [rad]
  Side side = Side::kLeft;   ///< left ends at heading + turn_angle, right at - turn_angle
  double turn_angle_rad = 1.5707963267948966;  ///< in (0, pi) [rad]
  double radius_m = 25.0;                      ///< radius of the arc [m], > 0
  double clothoid_length_m = 20.0;             ///< each clothoid's length [m], > 0
  double approach_length_m = 100.0;            ///< straight before the curve [m], >= 0
  double exit_length_m = 100.0;                ///< straight after the curve [m], >= 0

  /// Length of clothoid - arc - clothoid [m].
  double curveLength() const noexcept;
  /// The exact signed curvature (left positive) at arc length u_m from the start of the first
  /// clothoid [1/m]; 0 outside the curve.
  double curvature(double u_m) const noexcept;
  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// The clothoid turn path; its manoeuvre window is clothoid - arc - clothoid. The curve is a C^2
/// cubic spline through the exact curve sampled about every 0.5 m (positions by Simpson's rule
/// on the exact heading), with the exact tangent and zero curvature at both ends.
Path makeClothoidTurn(const ClothoidTurnSpec& spec);

}  // namespace truckmpc::reference
