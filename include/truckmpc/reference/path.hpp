// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// One representation for every road: a planar curve made of polynomial pieces (lines, quadratic
/// Bezier curves, cubic spline pieces), parametrised by its exact arc length s.

#include <Eigen/Core>

#include <vector>

namespace truckmpc::reference {

/// A quadratic Bezier curve B(t) = (1-t)^2 P0 + 2t(1-t) P1 + t^2 P2, t in [0, 1] (thesis eq. 4.1).
struct QuadraticBezier {
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  ///< start point [m]
  Eigen::Vector2d p1 = Eigen::Vector2d::Zero();  ///< middle control point [m]
  Eigen::Vector2d p2 = Eigen::Vector2d::Zero();  ///< end point [m]

  /// B(t) [m].
  Eigen::Vector2d point(double t) const noexcept;
  /// dB/dt [m].
  Eigen::Vector2d derivative(double t) const noexcept;
};

/// One piece of a path: r(t) = c0 + c1 t + c2 t^2 + c3 t^3 for t in [0, 1] (positions in m).
struct CubicCurve {
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero();
  Eigen::Vector2d c1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d c2 = Eigen::Vector2d::Zero();
  Eigen::Vector2d c3 = Eigen::Vector2d::Zero();

  /// The straight line from a to b.
  static CubicCurve line(const Eigen::Vector2d& a, const Eigen::Vector2d& b);
  /// The same curve as a quadratic Bezier, in power form.
  static CubicCurve bezier(const QuadraticBezier& b);

  Eigen::Vector2d point(double t) const noexcept;       ///< r(t) [m]
  Eigen::Vector2d derivative(double t) const noexcept;  ///< dr/dt [m]
  Eigen::Vector2d second(double t) const noexcept;      ///< d2r/dt2 [m]
};

/// The geometry of a path at one arc length.
struct PathPoint {
  double s_m = 0.0;            ///< arc length from the path's start [m]
  double x_m = 0.0;            ///< global X [m]
  double y_m = 0.0;            ///< global Y [m]
  double heading_rad = 0.0;    ///< tangent direction, continuous (unwrapped) along the path [rad]
  double curvature_1pm = 0.0;  ///< signed curvature, positive to the left (counter-clockwise) [1/m]
};

/// A planar path parametrised by arc length s in [0, length()].
///
/// Made of CubicCurve pieces joined end to end. Position is exact (the pieces are evaluated as
/// given); s is the exact arc length (Gauss-Legendre quadrature of |r'(t)| on sub-intervals,
/// inverted by Newton's method to ~1e-12 m). The heading is unwrapped so that it is continuous
/// along the path (a 90 degree turn never jumps by 2 pi). Heading is C^1 in s when the pieces
/// join with a common tangent; curvature is continuous inside every piece and across joins of
/// the smoothing spline, but jumps where a Bezier curve meets a straight (thesis section 4.1).
/// Past the ends the path continues straight along its end tangents, with zero curvature.
class Path {
 public:
  /// An empty path: the X axis from the origin (length 0, straight extension).
  Path();
  /// Joins the pieces in order. The pieces [manoeuvre_first, manoeuvre_last] form the
  /// manoeuvre window (the lane change or the turn proper); -1 for none. Throws
  /// std::invalid_argument if there is no piece, a coefficient is not finite, a piece has zero
  /// length, or consecutive pieces do not meet (gap > 1e-6 m).
  explicit Path(std::vector<CubicCurve> pieces, int manoeuvre_first = -1, int manoeuvre_last = -1,
                bool closed = false);

  /// Total arc length [m].
  double length() const noexcept { return length_m_; }
  /// Position, heading and curvature at arc length s [m]; s < 0 and s > length() extend the path
  /// straight along its start and end tangents. Never fails, never allocates.
  PathPoint at(double s_m) const noexcept;

  /// Arc length at which the manoeuvre (lane change / turn curve) begins [m]; -1 when none.
  double manoeuvreBegin() const noexcept { return manoeuvre_begin_m_; }
  /// Arc length at which the manoeuvre ends [m]; -1 when none.
  double manoeuvreEnd() const noexcept { return manoeuvre_end_m_; }
  /// True for a closed loop (read from a CSV whose last point equals its first).
  bool closed() const noexcept { return closed_; }

  /// The pieces, in order.
  const std::vector<CubicCurve>& pieces() const noexcept { return pieces_; }
  /// Arc length at the start of each piece, plus length() at the end (size pieces()+1) [m].
  const std::vector<double>& pieceStarts() const noexcept { return piece_s_; }

  /// Points every `step_m` from 0 to length() (both ends included), for plots and checks.
  std::vector<PathPoint> sample(double step_m) const;

 private:
  // One sub-interval [t0, t1] of a piece, with its arc length and unwrapped heading at t0.
  struct Node {
    int piece = 0;
    double t0 = 0.0, t1 = 0.0;
    double s0 = 0.0;        // arc length at t0
    double heading0 = 0.0;  // unwrapped heading at t0
  };
  PathPoint evaluate(const Node& n, double s_m) const noexcept;

  std::vector<CubicCurve> pieces_;
  std::vector<double> piece_s_;
  std::vector<Node> nodes_;
  std::vector<double> node_s_;  // nodes_[k].s0, for binary search
  double length_m_ = 0.0;
  double manoeuvre_begin_m_ = -1.0, manoeuvre_end_m_ = -1.0;
  bool closed_ = false;
  PathPoint start_, end_;
};

}  // namespace truckmpc::reference
