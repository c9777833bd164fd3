// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The metrics of a run (one function for every run): statsOf, computeMetrics.
#include <algorithm>
#include <cmath>

#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::sim {

Stats statsOf(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / v.size();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * v.size())) - 1)];
  s.max = v.back();
  return s;
}

RunMetrics computeMetrics(const std::vector<TraceRow>& trace, double dt_s,
                          const reference::Polyline* map_centre,
                          std::span<const reference::MapInterval> map_undrivable_s_m) {
  RunMetrics m;
  auto accumulate = [](ErrorMetrics& e, const TraceRow& r) {
    const double lat = std::abs(r.lateral_error_m), lon = std::abs(r.longitudinal_error_m);
    e.lateral_mean_m += lat;
    e.longitudinal_mean_m += lon;
    e.lateral_max_m = std::max(e.lateral_max_m, lat);
    e.longitudinal_max_m = std::max(e.longitudinal_max_m, lon);
    ++e.samples;
  };
  std::vector<double> times;
  double last_bad_t = -1.0;
  bool any_bad = false;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    const auto& r = trace[i];
    accumulate(m.all, r);
    if (r.in_manoeuvre) accumulate(m.manoeuvre, r);
    m.speed_error_max_mps = std::max(m.speed_error_max_mps, std::abs(r.z[kVx] - r.z_ref[kVx]));
    if (i > 0) {
      m.max_jerk_mps3 = std::max(m.max_jerk_mps3,
                                 std::abs(r.long_accel_mps2 - trace[i - 1].long_accel_mps2) / dt_s);
      m.max_steer_rate_rad_s =
          std::max(m.max_steer_rate_rad_s, std::abs(r.u[kSteer] - trace[i - 1].u[kSteer]) / dt_s);
    }
    if (std::isfinite(r.gap_m)) {
      m.min_gap_m = std::isfinite(m.min_gap_m) ? std::min(m.min_gap_m, r.gap_m) : r.gap_m;
      const double margin = r.gap_m - r.d_safe_m;
      m.min_gap_margin_m =
          std::isfinite(m.min_gap_margin_m) ? std::min(m.min_gap_margin_m, margin) : margin;
      if (margin < 0.0) ++m.safe_distance_violations;
    }
    if (r.qp_status != static_cast<int>(qp::QpStatus::kSolved)) ++m.qp_failures;
    if (r.fallback) ++m.fallback_steps;
    if (std::abs(r.lateral_error_m) >= 0.1) {
      last_bad_t = r.t_s;
      any_bad = true;
    }
    times.push_back(r.controller_step_us);
  }
  for (ErrorMetrics* e : {&m.all, &m.manoeuvre}) {
    if (e->samples > 0) {
      e->lateral_mean_m /= e->samples;
      e->longitudinal_mean_m /= e->samples;
    }
  }
  if (!trace.empty()) {
    if (!any_bad) {
      m.time_to_trajectory_s = 0.0;
    } else if (last_bad_t < trace.back().t_s) {
      m.time_to_trajectory_s = last_bad_t + dt_s - trace.front().t_s;
    }  // else: never recovered, NaN
  }
  if (map_centre != nullptr && !trace.empty()) {
    std::vector<Eigen::Vector2d> points;
    points.reserve(trace.size());
    for (const auto& r : trace) points.emplace_back(r.z[kX], r.z[kY]);
    const reference::LaneErrorStats lane =
        reference::laneErrors(*map_centre, points, map_undrivable_s_m);
    m.lane_error_mean_m = lane.mean_m;
    m.lane_error_max_m = lane.max_m;
    m.lane_error_max_drivable_m = lane.max_drivable_m;
  }
  m.controller_step_us = statsOf(times);
  m.control_steps = static_cast<int>(trace.size());
  return m;
}

}  // namespace truckmpc::sim
