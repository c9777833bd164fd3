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

}  // namespace truckmpc::reference
