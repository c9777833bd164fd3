// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "sim/detail/safety.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace truckmpc::sim::detail {

namespace {

// The corners of a rectangle.
std::array<Eigen::Vector2d, 4> corners(const Rect& r) noexcept {
  const Eigen::Vector2d ax(std::cos(r.heading_rad), std::sin(r.heading_rad));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  const Eigen::Vector2d hl = 0.5 * r.length_m * ax, hw = 0.5 * r.width_m * ay;
  return {r.centre + hl + hw, r.centre + hl - hw, r.centre - hl - hw, r.centre - hl + hw};
}

double fmin(double a, double b) {
  return std::isfinite(a) ? std::min(a, b) : b;
}

}  // namespace

bool overlaps(const Rect& a, const Rect& b) noexcept {
  // Two convex polygons are disjoint iff their projections onto some edge normal are disjoint;
  // a rectangle's edge normals are its two axes.
  const Eigen::Vector2d d = b.centre - a.centre;
  for (const Rect* r : {&a, &b}) {
    const Eigen::Vector2d u(std::cos(r->heading_rad), std::sin(r->heading_rad));
    const Eigen::Vector2d n(-u.y(), u.x());
    for (const Eigen::Vector2d& axis : {u, n}) {
      auto radius = [&](const Rect& q) {
        const Eigen::Vector2d qu(std::cos(q.heading_rad), std::sin(q.heading_rad));
        const Eigen::Vector2d qn(-qu.y(), qu.x());
        return 0.5 * q.length_m * std::abs(qu.dot(axis)) + 0.5 * q.width_m * std::abs(qn.dot(axis));
      };
      if (std::abs(d.dot(axis)) > radius(a) + radius(b)) return false;
    }
  }
  return true;
}

TruckBody truckBody(const vehicle::ChassisParams& c) noexcept {
  TruckBody b;
  b.width_m = c.width_m;
  if (c.length_m > 0.0) {
    b.front_m = c.lf_m + c.front_overhang_m;
    b.rear_m = c.length_m - b.front_m;
  } else {
    b.front_m = c.lf_m + kDefaultOverhangM;
    b.rear_m = c.lr_m + kDefaultOverhangM;
  }
  return b;
}

Rect truckRect(const State& z, const TruckBody& b) noexcept {
  Rect r;
  const double c = std::cos(z[kPsi]), s = std::sin(z[kPsi]);
  const double mid = 0.5 * (b.front_m - b.rear_m);  // footprint centre ahead of the CoG
  r.centre = Eigen::Vector2d(z[kX] + mid * c, z[kY] + mid * s);
  r.heading_rad = z[kPsi];
  r.length_m = b.front_m + b.rear_m;
  r.width_m = b.width_m;
  return r;
}

double bumperGapAhead(const State& z, const TruckBody& b, const Rect& other,
                      double corridor_half_width) noexcept {
  const double c = std::cos(z[kPsi]), s = std::sin(z[kPsi]);
  const Eigen::Vector2d d = other.centre - Eigen::Vector2d(z[kX], z[kY]);
  if (c * d.x() + s * d.y() <= 0.0) return NAN;  // centre behind our CoG: not ahead
  double x_min = INFINITY, y_min = INFINITY, y_max = -INFINITY;
  for (const auto& p : corners(other)) {
    const Eigen::Vector2d q = p - Eigen::Vector2d(z[kX], z[kY]);
    const double x = c * q.x() + s * q.y(), y = -s * q.x() + c * q.y();
    x_min = std::min(x_min, x);
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  }
  if (y_min > corridor_half_width || y_max < -corridor_half_width) return NAN;
  return x_min - b.front_m;
}

SafetyMonitor::SafetyMonitor(const TruckBody& body, double corridor_half_width,
                             const std::vector<ScriptedVehicle>& vehicles)
    : body_(body), corridor_half_width_(corridor_half_width), vehicles_(vehicles) {}

bool SafetyMonitor::observe(double t, const State& z) noexcept {
  min_speed_mps_ = fmin(min_speed_mps_, z[kVx]);
  if (vehicles_.empty()) return false;
  const Rect own = truckRect(z, body_);
  const double c = std::cos(z[kPsi]), s = std::sin(z[kPsi]);
  const double v_own = c * (z[kVx] * c - z[kVy] * s) + s * (z[kVx] * s + z[kVy] * c);
  int hit = 0;
  for (const auto& v : vehicles_) {
    const VehiclePose p = poseAt(v, t);
    Rect other;
    other.centre = Eigen::Vector2d(p.x_m, p.y_m);
    other.heading_rad = p.heading_rad;
    other.length_m = v.length_m;
    other.width_m = v.width_m;
    if (overlaps(own, other)) ++hit;
    const double gap = bumperGapAhead(z, body_, other, corridor_half_width_);
    if (!std::isfinite(gap)) continue;
    min_gap_m_ = fmin(min_gap_m_, gap);
    const double closing = v_own - p.speed_mps * std::cos(p.heading_rad - z[kPsi]);
    if (closing > 0.0 && gap > 0.0) min_ttc_s_ = fmin(min_ttc_s_, gap / closing);
  }
  if (hit > 0 && collisions_ == 0) {
    collisions_ = hit;
    first_collision_s_ = t;
  }
  return hit > 0;
}

void SafetyMonitor::fill(RunMetrics& m) const noexcept {
  m.collisions = collisions_;
  m.first_collision_s = first_collision_s_;
  m.min_bumper_gap_m = min_gap_m_;
  m.min_time_to_collision_s = min_ttc_s_;
  m.min_speed_mps = min_speed_mps_;
}

}  // namespace truckmpc::sim::detail
