// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Scripted other vehicles (simulator.hpp: ScriptedVehicle, poseAt): straight lines or roads,
// speed changes, stop-and-go cycles, lane changes and a cut-in, all in closed form.
#include <algorithm>
#include <cmath>
#include <span>

#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::sim {

namespace {

// Smooth 0 -> 1 over [0, 1] (cosine), and its derivative.
double cosineStep(double x) {
  return x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : 0.5 - 0.5 * std::cos(kPi * x));
}
double cosineStepRate(double x) {
  return (x <= 0.0 || x >= 1.0) ? 0.0 : 0.5 * kPi * std::sin(kPi * x);
}

// Distance and speed at t of piecewise constant-acceleration segments in script order, starting
// at (t0, s0, v0); changes before t0 are not part of it, and a change that starts before the
// previous one has ended starts when it ends.
ScriptProgress integrate(std::span<const SpeedChange> changes, double t0, double s0, double v0,
                         double t) noexcept {
  double s = s0, speed = v0, time = t0;
  for (const auto& c : changes) {
    if (c.t_s < t0) continue;
    if (c.t_s >= t) break;
    if (c.t_s > time) {  // cruise until the change starts
      s += speed * (c.t_s - time);
      time = c.t_s;
    }
    const double dv = c.speed_mps - speed;
    const double ramp = std::abs(dv) / c.accel_mps2;
    const double a = dv >= 0 ? c.accel_mps2 : -c.accel_mps2;
    const double tr = std::max(0.0, std::min(ramp, t - time));
    s += speed * tr + 0.5 * a * tr * tr;
    speed += a * tr;
    time += tr;
  }
  if (t > time) s += speed * (t - time);
  return {s, speed};
}

ScriptProgress progressOf(const ScriptedVehicle& v, std::span<const SpeedChange> changes,
                          double t) noexcept {
  const double s0 = v.road ? v.s_m : 0.0;
  if (t >= v.restart.t_s) {
    return integrate(changes, v.restart.t_s, v.restart.s_m, v.restart.speed_mps, t);
  }
  return integrate(changes, 0.0, s0, v.speed_mps, t);
}

VehiclePose poseOf(const ScriptedVehicle& v, std::span<const SpeedChange> changes,
                   double t) noexcept {
  const ScriptProgress pr = progressOf(v, changes, t);
  double lat = v.road ? v.lane_offset_m : 0.0, lat_rate = 0.0;
  for (const auto& l : v.lane_shifts) {
    const double x = (t - l.t_s) / l.duration_s;
    lat += l.offset_m * cosineStep(x);
    lat_rate += l.offset_m * cosineStepRate(x) / l.duration_s;
  }
  VehiclePose p;
  if (v.road) {
    const reference::PathPoint q = v.road->at(pr.s_m);
    const double c = std::cos(q.heading_rad), sn = std::sin(q.heading_rad);
    // A point at lateral offset lat moves (1 - kappa lat) times the centre line's arc length.
    const double forward = std::max(pr.speed_mps * (1.0 - q.curvature_1pm * lat), 0.0);
    p.x_m = q.x_m - lat * sn;
    p.y_m = q.y_m + lat * c;
    p.heading_rad = q.heading_rad + std::atan2(lat_rate, std::max(forward, 1e-6));
    p.speed_mps = std::hypot(forward, lat_rate);
    return p;
  }
  const double c = std::cos(v.heading_rad), sn = std::sin(v.heading_rad);
  p.x_m = v.x_m + pr.s_m * c - lat * sn;
  p.y_m = v.y_m + pr.s_m * sn + lat * c;
  const double forward = std::max(pr.speed_mps, 1e-6);
  p.heading_rad = v.heading_rad + std::atan2(lat_rate, forward);
  p.speed_mps = std::hypot(pr.speed_mps, lat_rate);
  return p;
}

}  // namespace

std::vector<SpeedChange> expandedSpeedChanges(const ScriptedVehicle& v) {
  std::vector<SpeedChange> out = v.speed_changes;
  if (v.stop_and_go.empty()) return out;
  std::sort(out.begin(), out.end(),
            [](const SpeedChange& a, const SpeedChange& b) { return a.t_s < b.t_s; });
  for (const auto& g : v.stop_and_go) {
    // The scripted speed when the cycles begin (the changes before them).
    std::vector<SpeedChange> before;
    for (const auto& c : out)
      if (c.t_s < g.t_s) before.push_back(c);
    double v0 = integrate(before, 0.0, 0.0, v.speed_mps, g.t_s).speed_mps;
    double t = g.t_s;
    std::vector<SpeedChange> cycle;
    for (int i = 0; i < g.cycles; ++i) {
      cycle.push_back({t, 0.0, g.decel_mps2});
      t += v0 / g.decel_mps2 + g.stop_s;
      cycle.push_back({t, g.speed_mps, g.accel_mps2});
      t += g.speed_mps / g.accel_mps2 + g.cruise_s;
      v0 = g.speed_mps;
    }
    // Later changes that start inside the cycles start when they end.
    const double end = t - g.cruise_s;
    std::vector<SpeedChange> merged = before;
    merged.insert(merged.end(), cycle.begin(), cycle.end());
    for (const auto& c : out) {
      if (c.t_s < g.t_s) continue;
      SpeedChange d = c;
      d.t_s = std::max(d.t_s, end);
      merged.push_back(d);
    }
    out = std::move(merged);
  }
  return out;
}

ScriptProgress progressAt(const ScriptedVehicle& v, double t) noexcept {
  if (v.stop_and_go.empty()) return progressOf(v, v.speed_changes, t);
  try {
    return progressOf(v, expandedSpeedChanges(v), t);
  } catch (...) {  // out of memory: the script without its cycles
    return progressOf(v, v.speed_changes, t);
  }
}

double alongLine(const ScriptedVehicle& v, double x, double y, double s_guess) noexcept {
  if (!v.road) return std::cos(v.heading_rad) * (x - v.x_m) + std::sin(v.heading_rad) * (y - v.y_m);
  // Newton on the tangential distance (the normal's foot); converges in a few steps near it.
  double s = s_guess;
  for (int i = 0; i < 20; ++i) {
    const reference::PathPoint q = v.road->at(s);
    const double c = std::cos(q.heading_rad), sn = std::sin(q.heading_rad);
    const double along = c * (x - q.x_m) + sn * (y - q.y_m);
    const double lat = -sn * (x - q.x_m) + c * (y - q.y_m);
    const double step = along / std::max(0.1, 1.0 - q.curvature_1pm * lat);
    s += step;
    if (std::abs(step) < 1e-9) break;
  }
  return s;
}

void triggerCutIn(ScriptedVehicle& v, double t, double front_s_m, double speed_mps) {
  if (!v.cut_in) return;
  const CutIn& c = *v.cut_in;
  double lat = v.road ? v.lane_offset_m : 0.0;
  for (const auto& l : v.lane_shifts) lat += l.offset_m * cosineStep((t - l.t_s) / l.duration_s);
  v.restart.t_s = t;
  v.restart.s_m = front_s_m + c.gap_m + 0.5 * v.length_m;
  v.restart.speed_mps = std::max(0.0, speed_mps + c.relative_speed_mps);
  v.lane_shifts.push_back({t, c.lane_offset_m - lat, c.duration_s});
}

VehiclePose poseAt(const ScriptedVehicle& v, double t) noexcept {
  if (v.stop_and_go.empty()) return poseOf(v, v.speed_changes, t);
  try {
    return poseOf(v, expandedSpeedChanges(v), t);
  } catch (...) {
    return poseOf(v, v.speed_changes, t);
  }
}

}  // namespace truckmpc::sim
