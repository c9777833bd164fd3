// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// A reference that stays in the lane (issue 11 item 2) and the lane error against the map
/// (item 3): the map's lane centre as a polyline, projection onto it, and a C^2 fit that keeps
/// within a tolerance of it wherever the truck can drive it. See docs/references.md.

#include <Eigen/Core>

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "truckmpc/reference/path.hpp"
#include "truckmpc/reference/road.hpp"

namespace truckmpc::reference {

/// Where a point lies relative to a polyline.
struct PolylineProjection {
  double s_m = 0.0;       ///< arc length along the polyline of the foot point [m]
  double offset_m = 0.0;  ///< signed distance, left of the driving direction positive [m]
  int segment = 0;        ///< the segment of the foot point (0 .. points - 2)
};

/// A polyline (the map's lane centre as given: CSV points or OpenDRIVE lane samples), with the
/// exact projection of a point onto it.
class Polyline {
 public:
  Polyline() = default;
  /// Throws std::invalid_argument when there are fewer than two points or two consecutive points
  /// coincide (within 1e-9 m).
  explicit Polyline(std::vector<Eigen::Vector2d> points);

  /// The closest point of the polyline to p (past the two ends of an open polyline: on the
  /// extended first / last segment, so a point beyond an end is measured across the end
  /// direction; a polyline whose last point equals its first, within 1e-6 m, is a loop). hint < 0
  /// searches every segment; otherwise only the segments within window_m of arc length of segment
  /// `hint` (follow a vehicle along a route that passes near itself). Never allocates.
  PolylineProjection project(const Eigen::Vector2d& p, int hint = -1,
                             double window_m = 50.0) const noexcept;

  const std::vector<Eigen::Vector2d>& points() const noexcept { return points_; }
  /// Arc length at each point [m].
  const std::vector<double>& s() const noexcept { return s_; }
  double length() const noexcept { return s_.empty() ? 0.0 : s_.back(); }

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<double> s_;
  bool closed_ = false;  // last point = first: the projection wraps around, no extension
};

/// The map's lane, as given by the map (never smoothed): what lane errors are measured against.
struct MapLane {
  std::string file;  ///< where it came from (for messages)
  Polyline centre;   ///< the lane centre [m]
  /// The lane's left and right edges at the centre's points (OpenDRIVE lane widths, or a CSV
  /// road's lane_width_m), or empty when the map has none [m].
  std::vector<Eigen::Vector2d> left_edge, right_edge;
  /// The narrowest lane width along the map; the half of it bounds the deviation a run accepts
  /// where the map is not drivable [m].
  double lane_width_m = 3.5;
};

/// How the reference is fitted to a map's lane centre.
///
/// Method (docs/references.md): stations every `station_spacing_m` along a base curve (the
/// Reinsch smoothing spline of the map points with the map's noise_std_m); the unknowns are the
/// lateral offsets d_j of the reference from the base along its normals. A sequential QP (our
/// Goldfarb-Idnani solver, in overlapping windows) minimises the curvature-change energy
/// sum (kappa_{j+1} - kappa_j)^2 / h plus a weak pull eps h sum (d_j - e_j)^2 towards the map
/// (e_j: the map's offset at station j), subject to |d_j - e_j| <= tolerance_m (the band around
/// the map), |kappa_j| <= kappa_max_1pm and |kappa_{j+1} - kappa_j| / h <= kappa_rate_max_1pm2,
/// with kappa_j the exact curvature of the circle through three consecutive reference points,
/// linearised at each iterate. The reference is the interpolating cubic spline of the fitted
/// points: C^2, so its curvature is continuous. Where the band makes a window infeasible the map
/// is not drivable there: the band becomes a soft constraint (a heavy penalty on the largest
/// excess over it, then on the excesses' squares: minimax_undrivable), which gives the
/// least-deviation drivable path, and the section is reported.
struct LaneFitOptions {
  /// Half-width of the band around the map's lane centre the reference stays in [m], > 0.
  double tolerance_m = 0.05;
  /// The truck's curvature limit with margin, tan(delta_max) / L times a margin [1/m], > 0.
  double kappa_max_1pm = 0.1;
  /// Curvature rate the steering rate allows at the profile's top speed, delta_rate_max / (L v)
  /// times a margin [1/m^2], > 0.
  double kappa_rate_max_1pm2 = 0.03;
  /// Distance between stations (QP unknowns) [m], in [0.25, 5].
  double station_spacing_m = 1.0;
  /// Map wiggles of wavelength above about this are followed, shorter ones only as far as the
  /// band forces: the pull weight is eps = (2 pi / follow_wavelength_m)^6, where it balances
  /// the curvature-change energy of a sine of that wavelength [m], in [5, 10000].
  double follow_wavelength_m = 50.0;
  /// Position noise of the map points (CSV measurements) for the base curve [m], in [0, 10).
  double noise_std_m = 0.0;
  /// Treat a last point equal to the first as a closed loop.
  bool detect_closed = true;
  /// Where the map is not drivable, the least-deviation path minimises the largest excess over
  /// the band (true: a lane is left at its worst point; the excesses' squares then choose among
  /// paths of the same largest excess), or only the sum of the excesses' squares (false, the
  /// first design; it let the Munich hairpin's reference leave the map by 0.218 m where 0.166 m
  /// was possible).
  bool minimax_undrivable = true;

  /// Throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// A stretch of the map the truck cannot follow within the tolerance.
struct UndrivableSection {
  double s_begin_m = 0.0, s_end_m = 0.0;  ///< map arc length where the reference leaves the band
  double map_curvature_1pm = 0.0;         ///< largest |curvature| of the map there [1/m]
  double map_curvature_rate_1pm2 = 0.0;   ///< largest |d curvature / ds| of the map there [1/m^2]
  double deviation_max_m = 0.0;           ///< largest reference-to-map distance there [m]
  /// The section widened by two station spacings on either side (the stations next to it are
  /// pulled along): where the deviation and the lane error do not count as "drivable" [m].
  double excluded_begin_m = 0.0, excluded_end_m = 0.0;
  bool excludes(double s_m) const { return s_m >= excluded_begin_m && s_m <= excluded_end_m; }
};

/// The map's lane centre as a polyline: the map's points joined by the interpolating cubic spline
/// through them (it passes through every point exactly; nothing is smoothed), sampled every
/// `spacing_m` (at most), so that the chords of a sparse map (CSV points 5-55 m apart: a 5 m
/// chord in a 10 m radius is 0.31 m inside the road) do not count as the road. A last point
/// equal to the first makes it a loop. point_s_m (optional) gets each map point's arc length.
Polyline mapCentreLine(const RoadCsv& raw, double spacing_m = 0.25,
                       std::vector<double>* point_s_m = nullptr);

/// The fitted reference and how faithful it is.
struct LaneFit {
  Road road;     ///< the reference path; point_s_m: the reference's arc length at each map point
  Polyline map;  ///< the map's lane centre (mapCentreLine) the band and deviations refer to
  /// Reference-to-map distance over the whole reference (sampled every 0.1 m, projected on the
  /// map polyline) [m].
  double deviation_mean_m = 0.0, deviation_max_m = 0.0;
  /// The largest reference-to-map distance outside the undrivable sections [m].
  double deviation_max_drivable_m = 0.0;
  double max_curvature_1pm = 0.0;  ///< largest |curvature| of the reference (0.1 m samples)
  std::vector<UndrivableSection> undrivable;  ///< in driving order
  int qp_solves = 0;                          ///< QPs solved (windows x iterations)
  int qp_failures = 0;                        ///< QPs without a solution (fell back to a soft band)
  /// Refits with the band narrowed where the path between two stations left the tolerance
  /// (0: the first fit held it everywhere drivable; at most 3) [-].
  int tightening_passes = 0;
};

/// Fits the reference to raw map points. Throws std::invalid_argument naming the file for a bad
/// road (too long, too few points) or bad options.
LaneFit fitLane(const RoadCsv& raw, const LaneFitOptions& options);

/// One line describing an undrivable section: the file, the arc length, the map's curvature
/// against the truck's limit, and the deviation the reference takes there.
std::string describeUndrivable(const std::string& file, const UndrivableSection& section,
                               const LaneFitOptions& options);

/// Lane-error statistics of points (in driving order) against a map lane [m].
struct LaneErrorStats {
  double mean_m = 0.0, max_m = 0.0;  ///< of |distance to the lane centre|
  /// The max over the points whose projection lies outside the `excluded` arc-length intervals
  /// (the map's undrivable sections): what the truck can be asked to hold [m].
  double max_drivable_m = 0.0;
  int samples = 0;
};

/// An interval [begin, end] of arc length along the map's lane centre [m].
using MapInterval = std::pair<double, double>;

/// The distance of each point to the lane centre, projected on the map polyline (a point is
/// searched near the previous one's projection, so a route passing near itself is followed).
LaneErrorStats laneErrors(const Polyline& centre, const std::vector<Eigen::Vector2d>& points,
                          std::span<const MapInterval> excluded = {});

}  // namespace truckmpc::reference
