// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// ASAM OpenDRIVE 1.4-1.7 road networks (`.xodr`): the plan view, lane offsets, lane sections and
/// lane widths, road links and junction connections, and the centre line of one lane along a
/// route of linked roads. XML is parsed with pugixml; the geometry is ours.
///
/// Supported: `header` (revMajor 1), `road` (id, length, junction, rule RHT/LHT, link
/// predecessor/successor with elementType road/junction and contactPoint), `planView.geometry`
/// records line, arc, spiral (clothoid, through Fresnel integrals), poly3, paramPoly3 (pRange
/// arcLength or normalized; default normalized), `lanes.laneOffset`, `lanes.laneSection` with
/// left/right lanes (id, type, `width` polynomials, lane link predecessor/successor), `junction`
/// connections (incomingRoad, connectingRoad or linkedRoad of a direct junction, contactPoint,
/// laneLink). Ignored: elevation, superelevation, lane heights, road marks, objects, signals.
/// Not supported (an error names them): lane `border` records instead of `width`.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace truckmpc::reference {

/// The largest `.xodr` file read [bytes].
constexpr std::size_t kMaxOpenDriveFileBytes = std::size_t{64} << 20;
/// The most samples laneCentreLine returns (a route of 1000 km at 0.5 m).
constexpr std::size_t kMaxLaneSamples = 2000000;

/// A cubic a + b ds + c ds^2 + d ds^3 in ds = s - s_m (OpenDRIVE's laneOffset and width records).
struct OdrCubic {
  double s_m = 0.0;  ///< where the record starts: s of the road (laneOffset) or sOffset from the
                     ///< lane section's start (width) [m]
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;  ///< coefficients [m], [-], [1/m], [1/m^2]

  double value(double ds) const noexcept { return a + ds * (b + ds * (c + ds * d)); }
  double slope(double ds) const noexcept { return b + ds * (2.0 * c + 3.0 * d * ds); }
  double second(double ds) const noexcept { return 2.0 * c + 6.0 * d * ds; }
};

/// The kind of a plan-view geometry record.
enum class OdrGeometryKind { kLine, kArc, kSpiral, kPoly3, kParamPoly3 };
const char* toString(OdrGeometryKind k) noexcept;

/// One `planView.geometry` record: a piece of the road's reference line from (x, y, hdg) at s.
struct OdrGeometry {
  double s_m = 0.0;       ///< start along the road [m]
  double x_m = 0.0;       ///< start X [m]
  double y_m = 0.0;       ///< start Y [m]
  double hdg_rad = 0.0;   ///< start heading [rad]
  double length_m = 0.0;  ///< arc length of the record [m], >= 0
  OdrGeometryKind kind = OdrGeometryKind::kLine;
  double curvature_1pm = 0.0;   ///< arc: constant curvature [1/m]
  double curv_start_1pm = 0.0;  ///< spiral: curvature at the start [1/m]
  double curv_end_1pm = 0.0;    ///< spiral: curvature at the end [1/m]
  /// poly3: v(u) = a + b u + c u^2 + d u^3 in the local frame (u along hdg, v to its left).
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  /// paramPoly3: u(p) = aU + bU p + cU p^2 + dU p^3, v(p) likewise.
  double au = 0.0, bu = 0.0, cu = 0.0, du = 0.0, av = 0.0, bv = 0.0, cv = 0.0, dv = 0.0;
  bool normalized = true;  ///< paramPoly3: p in [0, 1] (normalized) or [0, length] (arcLength)

  /// poly3 / paramPoly3 (filled by the reader): the parameter range [0, param_end] and the
  /// arc length of the curve at 16 equal parameter steps, for the inversion p(s).
  double param_end = 0.0;
  std::vector<double> arc_table_m;
};

/// A point of a road's reference line.
struct OdrPose {
  double x_m = 0.0, y_m = 0.0;
  double heading_rad = 0.0;          ///< tangent direction [rad]
  double curvature_1pm = 0.0;        ///< signed curvature, positive to the left [1/m]
  double curvature_rate_1pm2 = 0.0;  ///< d curvature / d arc length [1/m^2]
  /// |d position / ds| [-]: 1, except for a poly3 / paramPoly3 whose arc length over its
  /// parameter range differs from the record's `length` (then arc length / length).
  double speed = 1.0;
};

/// Position, heading and curvature of a geometry record at ds in [0, length] from its start.
/// Line, arc: closed form; spiral: Fresnel integrals (Gauss-Legendre quadrature of the quadratic
/// phase where the clothoid's offset makes the Fresnel form ill-conditioned); poly3 and
/// paramPoly3: parametrised by arc length (Gauss-Legendre arc length, inverted by Newton's
/// method, scaled so that the record's parameter range spans its `length`; a record not from the
/// reader, without its arc-length table, is tabulated on each call). A curve of no usable arc
/// length gives the default pose.
OdrPose evaluateGeometry(const OdrGeometry& g, double ds_m) noexcept;

/// One lane of a lane section.
struct OdrLane {
  int id = 0;                      ///< > 0 left of the reference line, < 0 right
  std::string type;                ///< `type` attribute (driving, border, sidewalk, ...)
  std::vector<OdrCubic> width;     ///< width records, s_m = sOffset from the section start
  std::optional<int> predecessor;  ///< lane link to the previous section / road
  std::optional<int> successor;    ///< lane link to the next section / road
};

/// A `laneSection`: the lanes from s_m to the next section's s (or the road's end).
struct OdrLaneSection {
  double s_m = 0.0;
  std::vector<OdrLane> left;   ///< ids > 0
  std::vector<OdrLane> right;  ///< ids < 0
  /// The lane of this id, or nullptr.
  const OdrLane* lane(int id) const noexcept;
};

/// A road or junction link (`link.predecessor`, `link.successor`).
struct OdrLink {
  enum class Element { kNone, kRoad, kJunction };
  Element element = Element::kNone;  ///< kNone: no link
  std::string element_id;
  bool contact_start = true;  ///< road links: true when the linked road is joined at its start
};

/// A `road`.
struct OdrRoad {
  std::string id;
  std::string name;
  double length_m = 0.0;
  std::string junction = "-1";     ///< the junction this road belongs to, "-1" for none
  bool left_hand_traffic = false;  ///< rule="LHT"
  OdrLink predecessor, successor;
  std::vector<OdrGeometry> plan_view;
  std::vector<OdrCubic> lane_offset;  ///< s_m = s of the road
  std::vector<OdrLaneSection> sections;

  /// The reference line at s in [0, length_m] (clamped).
  OdrPose referenceLine(double s_m) const noexcept;
  /// The lane offset at s [m] and its first and second derivatives.
  double laneOffset(double s_m, double* slope = nullptr, double* second = nullptr) const noexcept;
  /// Index of the lane section holding s.
  std::size_t sectionAt(double s_m) const noexcept;
  /// Lateral positions (positive to the left of the reference line) of a lane's inner and outer
  /// edges at s, with their first and second derivatives in s; false when the section has no
  /// lane `lane_id` or misses a lane between it and the centre lane.
  struct LaneEdges {
    double inner_m = 0.0, inner_slope = 0.0, inner_second = 0.0;
    double outer_m = 0.0, outer_slope = 0.0, outer_second = 0.0;
  };
  bool laneEdges(std::size_t section, int lane_id, double s_m, LaneEdges& out) const noexcept;
};

/// A `junction`.
struct OdrJunction {
  struct Connection {
    std::string id;
    std::string incoming_road;
    std::string connecting_road;  ///< connectingRoad, or linkedRoad of a direct junction
    bool contact_start = true;    ///< contactPoint: the connecting road is entered at its start
    std::vector<std::pair<int, int>> lane_links;  ///< (from, to)
  };
  std::string id;
  std::string type;  ///< default, direct, virtual, ...
  std::vector<Connection> connections;
};

/// A parsed `.xodr` file.
struct OpenDriveNetwork {
  std::string file;  ///< where it was read from (for messages)
  int rev_major = 1, rev_minor = 4;
  std::string name;  ///< header name
  std::vector<OdrRoad> roads;
  std::vector<OdrJunction> junctions;

  const OdrRoad* road(const std::string& id) const noexcept;
  const OdrJunction* junction(const std::string& id) const noexcept;
};

/// Reads a `.xodr` file (a regular file of at most kMaxOpenDriveFileBytes). Throws
/// std::invalid_argument with one line "<file>: <element path>: <what is wrong>; allowed: ..."
/// (e.g. "road[id=3].planView.geometry[2].@length") for an XML error, a missing or malformed
/// attribute, an unknown geometry, a non-ascending record, a duplicate road id.
OpenDriveNetwork readOpenDrive(const std::string& file);
/// The same from XML text; `file` names it in messages.
OpenDriveNetwork parseOpenDrive(const std::string& xml, const std::string& file);

/// One sample of a lane's centre line along a route, in the direction of travel.
struct LaneSample {
  double s_m = 0.0;             ///< arc length of the lane centre from the route's start [m]
  double x_m = 0.0, y_m = 0.0;  ///< lane centre [m]
  double heading_rad = 0.0;     ///< direction of travel, unwrapped along the route [rad]
  double curvature_1pm = 0.0;   ///< signed curvature of the lane centre, positive left [1/m]
  double left_x_m = 0.0, left_y_m = 0.0;    ///< the lane's left edge (seen driving) [m]
  double right_x_m = 0.0, right_y_m = 0.0;  ///< the lane's right edge (seen driving) [m]
  std::size_t route_index = 0;              ///< which road of the route
  double road_s_m = 0.0;                    ///< s on that road's reference line [m]
  int lane_id = 0;  ///< the lane's id there (it may change at sections and links)
};

/// The centre line of one lane along a route of roads.
///
/// `route` lists road ids in driving order; consecutive roads must be linked: by a road link
/// (either road's predecessor/successor naming the other), or through a junction whose
/// connection joins them (a route may name a junction's connecting road). `lane_id` is the lane
/// on the first road (not 0); it is followed through lane sections and links by the lane links
/// (a junction's laneLink), keeping the id where a link gives none. The driving direction is
/// +s for right lanes (negative ids) in right-hand traffic and for left lanes under rule="LHT";
/// a lane driven against s is sampled from the road's end to its start. Samples are spaced
/// ds_m (at most; equal in lane arc length within each geometry record and lane section) and
/// include every record and section boundary once; samples closer than 1 mm (records or sections
/// shorter than that) are merged, so that a spacing may then exceed ds_m by up to 1 mm.
///
/// Throws std::invalid_argument naming the file and the road for: an empty route, an unknown
/// road, roads that are not linked, a lane missing from a section, a lane that is not a
/// drivable type (driving, entry, exit, onRamp, offRamp, connectingRamp, bidirectional), a lane
/// driven against the route, a lane centre that jumps by more than 0.01 m at a section or a
/// link, a lane centre beyond the reference line's radius of curvature or more than 10 times
/// longer than its reference line, ds_m outside [0.01, 100], more than kMaxLaneSamples samples.
std::vector<LaneSample> laneCentreLine(const OpenDriveNetwork& network,
                                       const std::vector<std::string>& route, int lane_id,
                                       double ds_m);

}  // namespace truckmpc::reference
