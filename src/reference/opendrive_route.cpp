// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// A lane's centre line along a route of linked OpenDRIVE roads (ASAM OpenDRIVE 1.6 sections 8.3
// road linkage, 9.3 lane offset, 9.5 lane width, 10 junctions).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "detail/fresnel.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/opendrive.hpp"

namespace truckmpc::reference {

namespace {

constexpr double kMaxJump_m = 0.01;
// Samples closer than this along the lane are merged [m].
constexpr double kMinSpacing_m = 1e-3;

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

bool drivable(const std::string& type) {
  for (const char* t :
       {"driving", "entry", "exit", "onRamp", "offRamp", "connectingRamp", "bidirectional"}) {
    if (type == t) return true;
  }
  return false;
}

// One road of the route and how it is driven.
struct Leg {
  const OdrRoad* road = nullptr;
  bool forward = true;  // driven along +s
  int entry_lane = 0;   // the lane id where the road is entered
};

class RouteSampler {
 public:
  RouteSampler(const OpenDriveNetwork& net, double ds) : net_(net), ds_(ds) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(net_.file + ": " + what);
  }

  // The lateral position t (left of the reference line) of the lane centre and its derivatives.
  struct Lateral {
    OdrPose ref;
    OdrRoad::LaneEdges e;
    double t = 0.0, t1 = 0.0, t2 = 0.0;
    // sigma (1 - kappa t): the tangential part of dP/ds (sigma = |dR/ds|, kappa per arc length).
    double a = 1.0;
  };
  Lateral lateral(const OdrRoad& road, std::size_t sec, int lane, double s) const {
    Lateral l;
    l.ref = road.referenceLine(s);
    if (!road.laneEdges(sec, lane, s, l.e)) {
      fail("road '" + road.id + "' lane section at s = " + num(road.sections[sec].s_m) +
           " m: lane " + std::to_string(lane) +
           " (or a lane between it and the centre) is missing");
    }
    l.t = 0.5 * (l.e.inner_m + l.e.outer_m);
    l.t1 = 0.5 * (l.e.inner_slope + l.e.outer_slope);
    l.t2 = 0.5 * (l.e.inner_second + l.e.outer_second);
    l.a = l.ref.speed * (1.0 - l.ref.curvature_1pm * l.t);
    return l;
  }
  // |dP/ds| of the lane centre P = R + t N.
  double speed(const OdrRoad& road, std::size_t sec, int lane, double s) const {
    const Lateral l = lateral(road, sec, lane, s);
    return std::hypot(l.a, l.t1);
  }
  double arc(const OdrRoad& road, std::size_t sec, int lane, double a, double b) const {
    const detail::GaussRule& r = detail::gaussLegendre(8);
    const double h = 0.5 * (b - a), m = 0.5 * (a + b);
    double sum = 0.0;
    for (std::size_t i = 0; i < r.x.size(); ++i)
      sum += r.w[i] * speed(road, sec, lane, m + h * r.x[i]);
    return h * sum;
  }

  LaneSample sample(const OdrRoad& road, std::size_t sec, int lane, double s) const {
    const Lateral l = lateral(road, sec, lane, s);
    if (!(l.a > 0.0)) {
      fail("road '" + road.id + "' at s = " + num(s) + " m: the centre of lane " +
           std::to_string(lane) + " (offset " + num(l.t) +
           " m) lies beyond the reference line's radius of curvature " +
           num(1.0 / l.ref.curvature_1pm) + " m");
    }
    const double h = l.ref.heading_rad;
    const double nx = -std::sin(h), ny = std::cos(h);
    LaneSample p;
    p.road_s_m = s;
    p.lane_id = lane;
    p.x_m = l.ref.x_m + l.t * nx;
    p.y_m = l.ref.y_m + l.t * ny;
    p.heading_rad = h + std::atan2(l.t1, l.a);
    // kappa of P = R + t N with dP/ds = a T + b N, a = sigma (1 - k t), b = t', dT/ds = sigma k N:
    // [sigma k (a^2 + b^2) + a b' - b a'] / (a^2 + b^2)^(3/2), a' = -sigma (sigma k' t + k t').
    const double k = l.ref.curvature_1pm, sg = l.ref.speed, q = l.a * l.a + l.t1 * l.t1;
    const double da = -sg * (sg * l.ref.curvature_rate_1pm2 * l.t + k * l.t1);
    p.curvature_1pm = (sg * k * q + l.a * l.t2 - l.t1 * da) / (q * std::sqrt(q));
    const double tl = std::max(l.e.inner_m, l.e.outer_m), tr = std::min(l.e.inner_m, l.e.outer_m);
    p.left_x_m = l.ref.x_m + tl * nx, p.left_y_m = l.ref.y_m + tl * ny;
    p.right_x_m = l.ref.x_m + tr * nx, p.right_y_m = l.ref.y_m + tr * ny;
    return p;
  }

  // Samples of [a, b] on one section, equally spaced in lane arc length (at most ds_), in +s;
  // s_m holds the arc length from a. The first sample is at a, the last at b.
  void sampleInterval(const OdrRoad& road, std::size_t sec, int lane, double a, double b,
                      std::vector<LaneSample>& out) {
    const int m = std::max(1, static_cast<int>(std::ceil((b - a) / ds_)));
    double total = 0.0;
    for (int k = 0; k < m; ++k)
      total += arc(road, sec, lane, a + (b - a) * k / m, a + (b - a) * (k + 1) / m);
    if (!(total <= 10.0 * (b - a) + 1.0)) {
      fail("road '" + road.id + "' from s = " + num(a) + " m to " + num(b) +
           " m: the centre of lane " + std::to_string(lane) + " is " + num(total) +
           " m long, more than 10 times its reference line (a width or offset slope over 10); "
           "allowed: lane geometry a vehicle can drive");
    }
    const double n_d = std::ceil(total / ds_ - 1e-9);
    if (!(n_d <= static_cast<double>(kMaxLaneSamples - count_))) {
      fail("the route needs more than " + std::to_string(kMaxLaneSamples) +
           " samples (the limit); use a larger ds_m");
    }
    const int n = std::max(1, static_cast<int>(n_d));
    count_ += static_cast<std::size_t>(n);
    const double step = total / n;
    LaneSample first = sample(road, sec, lane, a);
    first.s_m = 0.0;
    out.push_back(first);
    double x = a;
    for (int i = 1; i <= n; ++i) {
      double next = b;
      if (i < n) {
        // Newton on int_x^next speed = step.
        next = std::min(b, x + step / std::max(1e-9, speed(road, sec, lane, x)));
        for (int it = 0; it < 8; ++it) {
          const double f = arc(road, sec, lane, x, next) - step;
          const double v = speed(road, sec, lane, next);
          const double cand = std::clamp(next - f / v, x, b);
          const bool done = std::abs(cand - next) < 1e-12;
          next = cand;
          if (done) break;
        }
      }
      LaneSample p = sample(road, sec, lane, next);
      p.s_m = out.back().s_m + arc(road, sec, lane, x, next);
      out.push_back(p);
      x = next;
    }
  }

  // The lane ids of every section, in driving order from the entry lane.
  std::vector<int> sectionLanes(const Leg& leg) const {
    const OdrRoad& road = *leg.road;
    const std::size_t n = road.sections.size();
    std::vector<int> ids(n, 0);
    int lane = leg.entry_lane;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t k = leg.forward ? j : n - 1 - j;
      const OdrLane* l = road.sections[k].lane(lane);
      if (!l) {
        fail("road '" + road.id + "' lane section at s = " + num(road.sections[k].s_m) +
             " m has no lane " + std::to_string(lane));
      }
      if (!drivable(l->type)) {
        fail("road '" + road.id + "' lane section at s = " + num(road.sections[k].s_m) +
             " m: lane " + std::to_string(lane) + " is of type '" + l->type +
             "'; allowed: driving, entry, exit, onRamp, offRamp, connectingRamp, bidirectional");
      }
      ids[k] = lane;
      const std::optional<int> next = leg.forward ? l->successor : l->predecessor;
      if (next && *next != 0) lane = *next;
    }
    return ids;
  }

  // The samples of one road in driving order; `exit_lane` is the lane id at its exit.
  std::vector<LaneSample> sampleRoad(const Leg& leg, std::size_t route_index, int& exit_lane) {
    const OdrRoad& road = *leg.road;
    const std::vector<int> ids = sectionLanes(leg);
    exit_lane = leg.forward ? ids.back() : ids.front();
    std::vector<LaneSample> pts;
    for (std::size_t k = 0; k < road.sections.size(); ++k) {
      const double a = std::clamp(road.sections[k].s_m, 0.0, road.length_m);
      const double b = k + 1 < road.sections.size()
                           ? std::clamp(road.sections[k + 1].s_m, 0.0, road.length_m)
                           : road.length_m;
      if (!(b - a > 1e-9)) continue;
      std::vector<double> cuts{a};
      for (const OdrGeometry& g : road.plan_view) {
        if (g.s_m > a + 1e-9 && g.s_m < b - 1e-9) cuts.push_back(g.s_m);
      }
      cuts.push_back(b);
      for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
        std::vector<LaneSample> part;
        sampleInterval(road, k, ids[k], cuts[c], cuts[c + 1], part);
        join(pts, part,
             "road '" + road.id + "' at s = " + num(cuts[c]) + " m (lane " +
                 std::to_string(ids[k]) + ")");
      }
    }
    if (!leg.forward) {
      std::reverse(pts.begin(), pts.end());
      const double len = pts.front().s_m;
      for (LaneSample& p : pts) {
        p.s_m = len - p.s_m;
        p.heading_rad += kPi;
        p.curvature_1pm = -p.curvature_1pm;
        std::swap(p.left_x_m, p.right_x_m);
        std::swap(p.left_y_m, p.right_y_m);
      }
    }
    for (LaneSample& p : pts) p.route_index = route_index;
    return pts;
  }

  // Appends `part` to `pts` (its s_m continuing pts'), merging the common point.
  void join(std::vector<LaneSample>& pts, const std::vector<LaneSample>& part,
            const std::string& where) const {
    if (pts.empty()) {
      pts = part;
      return;
    }
    const LaneSample& last = pts.back();
    const double jump = std::hypot(part.front().x_m - last.x_m, part.front().y_m - last.y_m);
    if (jump > kMaxJump_m) {
      fail(where + ": the lane centre jumps " + num(jump) + " m (from lane " +
           std::to_string(last.lane_id) + " to lane " + std::to_string(part.front().lane_id) +
           "); allowed: at most " + num(kMaxJump_m) + " m (choose another lane or route)");
    }
    const double s0 = last.s_m;
    for (std::size_t i = 1; i < part.size(); ++i) {
      LaneSample p = part[i];
      p.s_m += s0;
      pts.push_back(p);
    }
  }

  // How the route goes on from `prev` (left at its exit, lane `lane`) into road `next`.
  Leg link(const Leg& prev, int lane, const OdrRoad& next) const {
    const OdrRoad& a = *prev.road;
    const OdrLink& out = prev.forward ? a.successor : a.predecessor;
    const char* end = prev.forward ? "end" : "start";
    Leg leg;
    leg.road = &next;
    // The lane link of the exit section, if any.
    const OdrLaneSection& sec = prev.forward ? a.sections.back() : a.sections.front();
    const OdrLane* l = sec.lane(lane);
    const std::optional<int> lane_link =
        l ? (prev.forward ? l->successor : l->predecessor) : std::optional<int>();
    leg.entry_lane = lane_link && *lane_link != 0 ? *lane_link : lane;
    bool found = false;
    if (out.element == OdrLink::Element::kRoad && out.element_id == next.id) {
      leg.forward = out.contact_start;
      found = true;
    } else if (out.element == OdrLink::Element::kJunction) {
      const OdrJunction* j = net_.junction(out.element_id);
      if (!j) {
        fail("road '" + a.id + "' " + (prev.forward ? "successor" : "predecessor") +
             " names junction '" + out.element_id + "', which is not in the file");
      }
      for (const OdrJunction::Connection& c : j->connections) {
        if (c.incoming_road != a.id || c.connecting_road != next.id) continue;
        leg.forward = c.contact_start;
        found = true;
        if (!c.lane_links.empty()) {
          const auto it = std::find_if(c.lane_links.begin(), c.lane_links.end(),
                                       [&](const auto& ll) { return ll.first == lane; });
          if (it == c.lane_links.end()) {
            fail("junction '" + j->id + "' connection '" + c.id + "' (road '" + a.id +
                 "' to road '" + next.id + "') has no laneLink from lane " + std::to_string(lane));
          }
          leg.entry_lane = it->second;
        }
        break;
      }
    }
    if (!found) {
      // The next road may name this one (a junction's connecting road names its roads).
      const bool exit_at_start = !prev.forward;
      const auto names = [&](const OdrLink& k) {
        return k.element == OdrLink::Element::kRoad && k.element_id == a.id &&
               k.contact_start == exit_at_start;
      };
      if (names(next.predecessor)) {
        leg.forward = true, found = true;
      } else if (names(next.successor)) {
        leg.forward = false, found = true;
      }
    }
    if (!found) {
      const std::string what =
          out.element == OdrLink::Element::kNone
              ? std::string("none")
              : (out.element == OdrLink::Element::kRoad ? "road '" : "junction '") +
                    out.element_id + "'";
      fail("route: road '" + a.id + "' is not linked to road '" + next.id + "' at its " + end +
           " (its " + (prev.forward ? "successor" : "predecessor") + " is " + what +
           "; no junction connection or link of road '" + next.id + "' joins them)");
    }
    checkDirection(leg);
    return leg;
  }

  void checkDirection(const Leg& leg) const {
    const bool along_s = (leg.entry_lane < 0) != leg.road->left_hand_traffic;
    if (along_s != leg.forward) {
      fail("route: lane " + std::to_string(leg.entry_lane) + " of road '" + leg.road->id +
           "' is driven " + (along_s ? "along" : "against") + " s (" +
           (leg.road->left_hand_traffic ? "LHT" : "RHT") +
           "), but the route enters the road at its " + (leg.forward ? "start" : "end"));
    }
  }

  const OpenDriveNetwork& net_;
  double ds_;
  std::size_t count_ = 0;
};

}  // namespace

std::vector<LaneSample> laneCentreLine(const OpenDriveNetwork& net,
                                       const std::vector<std::string>& route, int lane_id,
                                       double ds_m) {
  RouteSampler rs(net, ds_m);
  if (!(ds_m >= 0.01 && ds_m <= 100.0)) {
    rs.fail("ds_m = " + num(ds_m) + " is not allowed; allowed: [0.01, 100] m");
  }
  if (route.empty()) rs.fail("route is empty; allowed: one or more road ids");
  if (lane_id == 0) rs.fail("lane 0 is the centre lane; allowed: a lane id other than 0");
  std::vector<const OdrRoad*> roads;
  double total = 0.0;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const OdrRoad* r = net.road(route[i]);
    if (!r) rs.fail("route[" + std::to_string(i) + "] = '" + route[i] + "': no road of that id");
    roads.push_back(r);
    total += r->length_m;
  }
  if (total / ds_m > static_cast<double>(kMaxLaneSamples)) {
    rs.fail("the route of " + num(total) + " m at ds_m = " + num(ds_m) + " needs more than " +
            std::to_string(kMaxLaneSamples) + " samples (the limit)");
  }
  Leg leg;
  leg.road = roads[0];
  leg.entry_lane = lane_id;
  leg.forward = (lane_id < 0) != roads[0]->left_hand_traffic;
  std::vector<LaneSample> pts;
  for (std::size_t i = 0; i < roads.size(); ++i) {
    int exit_lane = 0;
    std::vector<LaneSample> part = rs.sampleRoad(leg, i, exit_lane);
    rs.join(pts, part,
            i == 0 ? std::string("road '") + leg.road->id + "'"
                   : "route: the link from road '" + roads[i - 1]->id + "' to road '" +
                         leg.road->id + "'");
    if (i + 1 < roads.size()) leg = rs.link(leg, exit_lane, *roads[i + 1]);
  }
  // Records and sections shorter than kMinSpacing_m (map exports have them) would leave samples
  // a hair apart: merge them, keeping the route's last sample.
  std::size_t kept = pts.empty() ? 0 : 1;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const bool last = i + 1 == pts.size();
    if (pts[i].s_m - pts[kept - 1].s_m >= kMinSpacing_m) {
      pts[kept++] = pts[i];
    } else if (last && kept > 1) {
      pts[kept - 1] = pts[i];
    }
  }
  pts.resize(kept);
  if (!pts.empty()) pts[0].heading_rad = wrapAngle(pts[0].heading_rad);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    pts[i].heading_rad =
        pts[i - 1].heading_rad + wrapAngle(pts[i].heading_rad - pts[i - 1].heading_rad);
  }
  return pts;
}

}  // namespace truckmpc::reference
