// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// OpenDRIVE geometry: the plan view (ASAM OpenDRIVE 1.6 section 7), lane offsets and widths
// (sections 9.3-9.5), and a lane's centre line along a route of linked roads (sections 8, 10).
#include "truckmpc/reference/opendrive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "detail/fresnel.hpp"
#include "detail/opendrive_geometry.hpp"
#include "truckmpc/common/types.hpp"

namespace truckmpc::reference {

namespace {

constexpr int kArcTableSteps = 16;  // arc_table_m has kArcTableSteps + 1 entries
constexpr int kGaussPoints = 16;

// A planar cubic r(p) = (u(p), v(p)) in the record's local frame.
struct LocalCubic {
  double u[4], v[4];
  double du(double p) const { return u[1] + p * (2.0 * u[2] + 3.0 * u[3] * p); }
  double dv(double p) const { return v[1] + p * (2.0 * v[2] + 3.0 * v[3] * p); }
  double speed(double p) const { return std::hypot(du(p), dv(p)); }
};

LocalCubic localCubic(const OdrGeometry& g) {
  if (g.kind == OdrGeometryKind::kPoly3) return {{0.0, 1.0, 0.0, 0.0}, {g.a, g.b, g.c, g.d}};
  return {{g.au, g.bu, g.cu, g.du}, {g.av, g.bv, g.cv, g.dv}};
}

// int_a^b f(x) dx by one Gauss-Legendre rule.
template <class F>
double gauss(F&& f, double a, double b, int n = kGaussPoints) {
  const detail::GaussRule& r = detail::gaussLegendre(n);
  const double h = 0.5 * (b - a), m = 0.5 * (a + b);
  double sum = 0.0;
  for (std::size_t i = 0; i < r.x.size(); ++i) sum += r.w[i] * f(m + h * r.x[i]);
  return h * sum;
}

double cubicArc(const LocalCubic& c, double p0, double p1) {
  return gauss([&](double p) { return c.speed(p); }, p0, p1);
}

double cubicArcFromZero(const LocalCubic& c, double p, int steps) {
  double sum = 0.0;
  for (int k = 0; k < steps; ++k) sum += cubicArc(c, p * k / steps, p * (k + 1) / steps);
  return sum;
}

// The parameter p at which the arc length from the start is `target` (Newton in the table's
// interval, which brackets it).
double paramAtArc(const OdrGeometry& g, const LocalCubic& c, double target) {
  const std::vector<double>& t = g.arc_table_m;
  const double step = g.param_end / kArcTableSteps;
  if (target <= 0.0) return 0.0;
  if (target >= t.back()) return g.param_end;
  const auto it = std::upper_bound(t.begin(), t.end(), target);
  const int k = std::clamp(static_cast<int>(it - t.begin()) - 1, 0, kArcTableSteps - 1);
  const double lo = k * step, hi = (k + 1) * step;
  const double span = t[k + 1] - t[k];
  double p = span > 0.0 ? lo + step * (target - t[k]) / span : lo;
  for (int it2 = 0; it2 < 30; ++it2) {
    const double f = t[k] + cubicArc(c, lo, p) - target;
    const double v = c.speed(p);
    if (!(v > 0.0)) break;
    const double next = std::clamp(p - f / v, lo, hi);
    const bool done = std::abs(next - p) <= 1e-15 * (1.0 + std::abs(p));
    p = next;
    if (done) break;
  }
  return p;
}

OdrPose cubicPose(const OdrGeometry& g, double ds) {
  const LocalCubic c = localCubic(g);
  const double total = g.arc_table_m.back();
  const double p = paramAtArc(g, c, g.length_m > 0.0 ? ds / g.length_m * total : 0.0);
  const double u = c.u[0] + p * (c.u[1] + p * (c.u[2] + p * c.u[3]));
  const double v = c.v[0] + p * (c.v[1] + p * (c.v[2] + p * c.v[3]));
  const double u1 = c.du(p), v1 = c.dv(p);
  const double u2 = 2.0 * c.u[2] + 6.0 * c.u[3] * p, v2 = 2.0 * c.v[2] + 6.0 * c.v[3] * p;
  const double u3 = 6.0 * c.u[3], v3 = 6.0 * c.v[3];
  const double q = u1 * u1 + v1 * v1, sp = std::sqrt(q);
  const double cross = u1 * v2 - v1 * u2;
  const double ch = std::cos(g.hdg_rad), sh = std::sin(g.hdg_rad);
  OdrPose out;
  out.speed = g.length_m > 0.0 ? total / g.length_m : 1.0;
  out.x_m = g.x_m + ch * u - sh * v;
  out.y_m = g.y_m + sh * u + ch * v;
  out.heading_rad = g.hdg_rad + std::atan2(v1, u1);
  if (sp > 0.0) {
    out.curvature_1pm = cross / (q * sp);
    // d kappa / dp of kappa = N D^(-3/2), N = u'v'' - v'u'', D = u'^2 + v'^2; then / (ds/dp).
    const double dcross = u1 * v3 - v1 * u3;
    const double dq = 2.0 * (u1 * u2 + v1 * v2);
    out.curvature_rate_1pm2 = (dcross / (q * sp) - 1.5 * cross * dq / (q * q * sp)) / sp;
  }
  return out;
}

// int_0^l (cos, sin)(theta0 + k0 u + c u^2 / 2) du by composite Gauss-Legendre, steps of at most
// 0.2 rad of phase: for a spiral whose Fresnel form would cancel (a tiny curvature rate).
void phaseQuadrature(double theta0, double k0, double c, double l, double& x, double& y) {
  const double turn = std::abs(k0) * l + 0.5 * std::abs(c) * l * l;
  const int n = std::clamp(static_cast<int>(std::ceil(turn / 0.2)), 1, 100000);
  x = y = 0.0;
  for (int k = 0; k < n; ++k) {
    const double a = l * k / n, b = l * (k + 1) / n;
    x += gauss([&](double u) { return std::cos(theta0 + u * (k0 + 0.5 * c * u)); }, a, b);
    y += gauss([&](double u) { return std::sin(theta0 + u * (k0 + 0.5 * c * u)); }, a, b);
  }
}

// The clothoid kappa(l) = k0 + c l from heading theta0: with tau = (l + k0/c) sqrt(|c|/pi),
// theta = phi0 + sign(c) pi tau^2 / 2, phi0 = theta0 - k0^2 / (2c), and
// x = sqrt(pi/|c|) [cos phi0 dC - sign(c) sin phi0 dS], y = sqrt(pi/|c|) [sin phi0 dC + sign(c)
// cos phi0 dS] (Abramowitz & Stegun 7.3; dC, dS the Fresnel differences over [tau0, tau1]).
void spiralOffset(double theta0, double k0, double k1, double length, double l, double& x,
                  double& y) {
  const double c = length > 0.0 ? (k1 - k0) / length : 0.0;
  const double kmax = std::max(std::abs(k0), std::abs(k0 + c * l));
  // phi0 and the Fresnel arguments lose about kmax^2 / |c| ulps: beyond 1e4 the quadrature
  // (then nearly an arc, a few nodes) is the accurate one.
  if (c == 0.0 || kmax * kmax > 1e4 * std::abs(c)) {
    phaseQuadrature(theta0, k0, c, l, x, y);
    return;
  }
  const double sg = c > 0.0 ? 1.0 : -1.0;
  const double scale = std::sqrt(kPi / std::abs(c));
  const double tau0 = k0 / c / scale, tau1 = (l + k0 / c) / scale;
  const detail::Fresnel f0 = detail::fresnel(tau0), f1 = detail::fresnel(tau1);
  const double dc = f1.c - f0.c, dsn = f1.s - f0.s;
  const double phi0 = theta0 - k0 * k0 / (2.0 * c);
  const double cp = std::cos(phi0), sp = std::sin(phi0);
  x = scale * (cp * dc - sg * sp * dsn);
  y = scale * (sp * dc + sg * cp * dsn);
}

}  // namespace

const char* toString(OdrGeometryKind k) noexcept {
  switch (k) {
    case OdrGeometryKind::kLine:
      return "line";
    case OdrGeometryKind::kArc:
      return "arc";
    case OdrGeometryKind::kSpiral:
      return "spiral";
    case OdrGeometryKind::kPoly3:
      return "poly3";
    case OdrGeometryKind::kParamPoly3:
      return "paramPoly3";
  }
  return "?";
}

namespace detail {

bool prepareGeometry(OdrGeometry& g) {
  if (g.kind != OdrGeometryKind::kPoly3 && g.kind != OdrGeometryKind::kParamPoly3) return true;
  const LocalCubic c = localCubic(g);
  if (g.kind == OdrGeometryKind::kParamPoly3) {
    g.param_end = g.normalized ? 1.0 : g.length_m;
  } else {
    // u such that the arc length of v(u) over [0, u] is `length` (speed >= 1: Newton is safe).
    double u = g.length_m;
    for (int it = 0; it < 60 && u > 0.0; ++it) {
      const double f = cubicArcFromZero(c, u, kArcTableSteps) - g.length_m;
      const double next = std::max(0.0, u - f / c.speed(u));
      const bool done = std::abs(next - u) <= 1e-14 * (1.0 + u);
      u = next;
      if (done) break;
    }
    g.param_end = u;
  }
  g.arc_table_m.assign(kArcTableSteps + 1, 0.0);
  for (int k = 0; k < kArcTableSteps; ++k) {
    g.arc_table_m[k + 1] = g.arc_table_m[k] + cubicArc(c, g.param_end * k / kArcTableSteps,
                                                       g.param_end * (k + 1) / kArcTableSteps);
  }
  const double total = g.arc_table_m.back();
  return std::isfinite(total) && (total > 0.0 || g.length_m == 0.0);
}

}  // namespace detail

OdrPose evaluateGeometry(const OdrGeometry& g, double ds) noexcept {
  OdrPose out;
  const double ch = std::cos(g.hdg_rad), sh = std::sin(g.hdg_rad);
  switch (g.kind) {
    case OdrGeometryKind::kLine:
      out.x_m = g.x_m + ds * ch;
      out.y_m = g.y_m + ds * sh;
      out.heading_rad = g.hdg_rad;
      return out;
    case OdrGeometryKind::kArc: {
      // The chord 2 sin(k l / 2) / k along hdg + k l / 2: no cancellation as k -> 0.
      const double half = 0.5 * g.curvature_1pm * ds;
      const double chord = std::abs(half) < 1e-8 ? ds * (1.0 - half * half / 6.0)
                                                 : std::sin(half) / (0.5 * g.curvature_1pm);
      out.x_m = g.x_m + chord * std::cos(g.hdg_rad + half);
      out.y_m = g.y_m + chord * std::sin(g.hdg_rad + half);
      out.heading_rad = g.hdg_rad + 2.0 * half;
      out.curvature_1pm = g.curvature_1pm;
      return out;
    }
    case OdrGeometryKind::kSpiral: {
      const double c = g.length_m > 0.0 ? (g.curv_end_1pm - g.curv_start_1pm) / g.length_m : 0.0;
      double x = 0.0, y = 0.0;
      spiralOffset(g.hdg_rad, g.curv_start_1pm, g.curv_end_1pm, g.length_m, ds, x, y);
      out.x_m = g.x_m + x;
      out.y_m = g.y_m + y;
      out.heading_rad = g.hdg_rad + ds * (g.curv_start_1pm + 0.5 * c * ds);
      out.curvature_1pm = g.curv_start_1pm + c * ds;
      out.curvature_rate_1pm2 = c;
      return out;
    }
    case OdrGeometryKind::kPoly3:
    case OdrGeometryKind::kParamPoly3: {
      if (g.arc_table_m.size() == static_cast<std::size_t>(kArcTableSteps) + 1) {
        return cubicPose(g, std::clamp(ds, 0.0, g.length_m));
      }
      // A record built by hand, not by the reader: tabulate its arc length first.
      OdrGeometry prepared = g;
      if (!detail::prepareGeometry(prepared)) return out;
      return cubicPose(prepared, std::clamp(ds, 0.0, g.length_m));
    }
  }
  return out;
}

const OdrLane* OdrLaneSection::lane(int id) const noexcept {
  for (const OdrLane& l : id > 0 ? left : right) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

OdrPose OdrRoad::referenceLine(double s) const noexcept {
  s = std::clamp(s, 0.0, length_m);
  auto it = std::upper_bound(plan_view.begin(), plan_view.end(), s,
                             [](double v, const OdrGeometry& g) { return v < g.s_m; });
  const OdrGeometry& g = it == plan_view.begin() ? plan_view.front() : *(it - 1);
  return evaluateGeometry(g, std::max(0.0, s - g.s_m));
}

// The record of a list (ascending s_m) holding x: the last with s_m <= x, else the first.
static const OdrCubic* recordAt(const std::vector<OdrCubic>& records, double x) noexcept {
  if (records.empty()) return nullptr;
  auto it = std::upper_bound(records.begin(), records.end(), x,
                             [](double v, const OdrCubic& c) { return v < c.s_m; });
  return it == records.begin() ? &records.front() : &*(it - 1);
}

double OdrRoad::laneOffset(double s, double* slope, double* second) const noexcept {
  const OdrCubic* r = recordAt(lane_offset, s);
  if (slope) *slope = 0.0;
  if (second) *second = 0.0;
  if (!r || s < r->s_m) return 0.0;  // before the first record: no offset
  const double ds = s - r->s_m;
  if (slope) *slope = r->slope(ds);
  if (second) *second = r->second(ds);
  return r->value(ds);
}

std::size_t OdrRoad::sectionAt(double s) const noexcept {
  auto it = std::upper_bound(sections.begin(), sections.end(), s,
                             [](double v, const OdrLaneSection& c) { return v < c.s_m; });
  return it == sections.begin() ? 0 : static_cast<std::size_t>(it - sections.begin()) - 1;
}

bool OdrRoad::laneEdges(std::size_t section, int lane_id, double s, LaneEdges& out) const noexcept {
  if (section >= sections.size() || lane_id == 0) return false;
  const OdrLaneSection& sec = sections[section];
  const double ds = s - sec.s_m;
  const double sign = lane_id > 0 ? 1.0 : -1.0;
  double t1 = 0.0, t2 = 0.0;
  double t = laneOffset(s, &t1, &t2);
  for (int j = 1; j <= std::abs(lane_id); ++j) {
    const OdrLane* lane = sec.lane(static_cast<int>(sign) * j);
    if (!lane) return false;
    double w = 0.0, w1 = 0.0, w2 = 0.0;
    if (const OdrCubic* r = recordAt(lane->width, ds)) {
      const double x = ds - r->s_m;
      w = r->value(x), w1 = r->slope(x), w2 = r->second(x);
    }
    if (j == std::abs(lane_id)) out.inner_m = t, out.inner_slope = t1, out.inner_second = t2;
    t += sign * w, t1 += sign * w1, t2 += sign * w2;
  }
  out.outer_m = t, out.outer_slope = t1, out.outer_second = t2;
  return true;
}

const OdrRoad* OpenDriveNetwork::road(const std::string& id) const noexcept {
  for (const OdrRoad& r : roads) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

const OdrJunction* OpenDriveNetwork::junction(const std::string& id) const noexcept {
  for (const OdrJunction& j : junctions) {
    if (j.id == id) return &j;
  }
  return nullptr;
}

}  // namespace truckmpc::reference
