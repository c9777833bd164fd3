// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/reference/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace truckmpc::reference {

const char* toString(SteeringReference s) noexcept {
  return s == SteeringReference::kKinematic ? "kinematic" : "dynamic_steady_state";
}
const char* toString(HeadingReference h) noexcept {
  return h == HeadingReference::kWaypointChord ? "waypoint_chord" : "path_tangent";
}

void ReferenceOptions::validate() const {
  if (!(dt_s > 0.0 && dt_s <= 10.0)) {
    throw std::invalid_argument("ReferenceOptions: 'dt_s' = " + std::to_string(dt_s) +
                                " is not allowed; allowed: (0, 10]");
  }
  if (!std::isfinite(start_s_m)) {
    throw std::invalid_argument("ReferenceOptions: 'start_s_m' is not finite");
  }
}

State Trajectory::state(int i) const noexcept {
  const int n = size();
  if (n == 0) return State::Zero();
  if (i < 0) return z.front();
  if (i < n) return z[static_cast<std::size_t>(i)];
  const State& last = z.back();
  const double v = last[kVx] > 0.0 ? last[kVx] : 0.0;
  const double s = s_m.back() + (i - n + 1) * v * dt_s;
  const PathPoint p = path.at(s);
  State out;
  out[kX] = p.x_m;
  out[kY] = p.y_m;
  out[kVx] = v;
  out[kYawRate] = v * p.curvature_1pm;
  out[kVy] = 0.0;
  out[kPsi] = p.heading_rad;
  if (steering == SteeringReference::kDynamicSteadyState) {
    out[kVy] = (lr_m - rear_side_slip_coeff_s2_m * v * v) * v * p.curvature_1pm;
    out[kPsi] -= v > 0.0 ? std::atan(out[kVy] / v) : 0.0;
  }
  return out;
}

Input Trajectory::input(int i) const noexcept {
  const int n = size();
  if (n == 0) return Input::Zero();
  if (i < 0) return u.front();
  if (i < n) return u[static_cast<std::size_t>(i)];
  const double v = z.back()[kVx] > 0.0 ? z.back()[kVx] : 0.0;
  const double s = s_m.back() + (i - n + 1) * v * dt_s;
  const double kappa = path.at(s).curvature_1pm;
  Input out;
  out[kAccel] = 0.0;
  out[kSteer] = steering == SteeringReference::kKinematic
                    ? std::atan(wheelbase_m * kappa)
                    : std::atan((wheelbase_m + understeer_gradient_rad_s2_m * v * v) * kappa);
  return out;
}

namespace {
// A waypoint step below this is standstill for the steering reference [m].
constexpr double kStandstillStepM = 1e-6;

// The reference's speed at arc length s, linear between its waypoints (held past the ends).
double speedAt(const Trajectory& ref, double s) noexcept {
  const auto& sm = ref.s_m;
  if (sm.empty()) return 0.0;
  if (s <= sm.front()) return ref.z.front()[kVx];
  if (s >= sm.back()) return ref.z.back()[kVx];
  const auto it = std::upper_bound(sm.begin(), sm.end(), s);
  const auto j = static_cast<std::size_t>(it - sm.begin());
  const double w = sm[j] > sm[j - 1] ? (s - sm[j - 1]) / (sm[j] - sm[j - 1]) : 0.0;
  return (1.0 - w) * ref.z[j - 1][kVx] + w * ref.z[j][kVx];
}
}  // namespace

void replannedWindow(const Trajectory& ref, double s0_m, double v0_mps, double accel_max_mps2,
                     std::span<State> z, std::span<Input> u) noexcept {
  const double dt = ref.dt_s;
  const double v_start = v0_mps > 0.0 ? v0_mps : 0.0;
  double s = s0_m;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double ramp = v_start + accel_max_mps2 * static_cast<double>(i) * dt;
    const double v = std::min(speedAt(ref, s), ramp);
    const PathPoint p = ref.path.at(s);
    State& zi = z[i];
    zi[kX] = p.x_m;
    zi[kY] = p.y_m;
    zi[kPsi] = p.heading_rad;
    zi[kVx] = v;
    zi[kVy] = 0.0;
    zi[kYawRate] = v * p.curvature_1pm;
    double steer = std::atan(ref.wheelbase_m * p.curvature_1pm);
    if (ref.steering == SteeringReference::kDynamicSteadyState) {
      zi[kVy] = (ref.lr_m - ref.rear_side_slip_coeff_s2_m * v * v) * v * p.curvature_1pm;
      zi[kPsi] -= v > 0.0 ? std::atan(zi[kVy] / v) : 0.0;
      steer =
          std::atan((ref.wheelbase_m + ref.understeer_gradient_rad_s2_m * v * v) * p.curvature_1pm);
    }
    u[i] = Input(0.0, steer);
    if (i > 0) u[i - 1][kAccel] = (v - z[i - 1][kVx]) / dt;
    s += v * dt;
  }
}

Trajectory makeTrajectory(const Path& path, const SpeedProfile& profile,
                          const vehicle::VehicleParams& vehicle, const ReferenceOptions& options,
                          double duration_s, int horizon) {
  options.validate();
  if (!(duration_s >= 0.0 && duration_s < 1e6)) {
    throw std::invalid_argument("makeTrajectory: 'duration_s' = " + std::to_string(duration_s) +
                                " is not allowed; allowed: [0, 1e6)");
  }
  if (horizon < 0) {
    throw std::invalid_argument("makeTrajectory: 'horizon' = " + std::to_string(horizon) +
                                " is not allowed; allowed: >= 0");
  }
  const auto& c = vehicle.chassis;
  const double L = c.wheelbase();
  if (!(L > 0.0)) throw std::invalid_argument("makeTrajectory: vehicle wheelbase must be > 0");
  const double dt = options.dt_s;
  const int n = static_cast<int>(std::floor(duration_s / dt + 0.5)) + horizon + 1;

  Trajectory t;
  t.dt_s = dt;
  t.path = path;
  t.steering = options.steering;
  t.wheelbase_m = L;
  t.lr_m = c.lr_m;
  if (options.steering == SteeringReference::kDynamicSteadyState) {
    const double cf = 2.0 * c.cornering_stiffness_front_n_rad;
    const double cr = 2.0 * c.cornering_stiffness_rear_n_rad;
    if (!(cf > 0.0 && cr > 0.0 && c.mass_kg > 0.0)) {
      throw std::invalid_argument(
          "makeTrajectory: the dynamic steering reference needs mass and cornering stiffnesses > "
          "0");
    }
    t.understeer_gradient_rad_s2_m = c.mass_kg * (c.lr_m / cf - c.lf_m / cr) / L;
    t.rear_side_slip_coeff_s2_m = c.mass_kg * c.lf_m / (L * cr);
  }

  // Waypoints 0..n+1 (two beyond the last sample, for the differences of eq. 4.7-4.10).
  std::vector<double> s(n + 2), v(n + 2);
  std::vector<PathPoint> p(n + 2);
  s[0] = options.start_s_m;
  for (int j = 0; j < n + 2; ++j) {
    // Eq. 4.3, except for a profile with a standstill, which eq. 4.3 never leaves (v = 0).
    if (j > 0) {
      s[j] = profile.hasStandstill() ? profile.advance(s[j - 1], dt) : s[j - 1] + v[j - 1] * dt;
    }
    v[j] = profile.speed(s[j]);
    p[j] = path.at(s[j]);
  }
  // Heading of each sample, unwrapped on the branch of the path's heading.
  std::vector<double> psi(n + 1);
  double prev = p[0].heading_rad;
  for (int j = 0; j <= n; ++j) {
    if (options.heading == HeadingReference::kPathTangent) {
      psi[j] = p[j].heading_rad;
      continue;
    }
    const double dx = p[j + 1].x_m - p[j].x_m, dy = p[j + 1].y_m - p[j].y_m;
    const double chord = (dx != 0.0 || dy != 0.0) ? std::atan2(dy, dx) : prev;
    psi[j] = prev + wrapAngle(chord - prev);
    prev = psi[j];
  }

  t.z.resize(n);
  t.u.resize(n);
  t.s_m.resize(n);
  t.curvature_1pm.resize(n);
  t.time_s.resize(n);
  for (int i = 0; i < n; ++i) {
    const double dpsi = psi[i + 1] - psi[i];
    State& zi = t.z[i];
    Input& ui = t.u[i];
    zi[kX] = p[i].x_m;
    zi[kY] = p[i].y_m;
    zi[kPsi] = psi[i];
    zi[kVx] = v[i];
    zi[kVy] = 0.0;
    zi[kYawRate] = dpsi / dt;  // eq. 4.8
    ui[kAccel] = profile.acceleration(s[i]);
    // At (or next to) standstill the waypoints do not move: the path's own curvature.
    const bool moving = v[i] * dt > kStandstillStepM;
    const double kappa = moving ? dpsi / (v[i] * dt) : p[i].curvature_1pm;
    ui[kSteer] = moving ? std::atan(L * dpsi / (v[i] * dt)) : std::atan(L * kappa);  // eq. 4.10
    if (options.steering == SteeringReference::kDynamicSteadyState) {
      zi[kVy] = (c.lr_m - t.rear_side_slip_coeff_s2_m * v[i] * v[i]) * v[i] * kappa;
      if (v[i] > 0.0) zi[kPsi] -= std::atan(zi[kVy] / v[i]);
      ui[kSteer] = std::atan((L + t.understeer_gradient_rad_s2_m * v[i] * v[i]) * kappa);
    }
    t.s_m[i] = s[i];
    t.curvature_1pm[i] = p[i].curvature_1pm;
    t.time_s[i] = i * dt;
    if (path.manoeuvreBegin() >= 0.0) {
      const bool inside = s[i] >= path.manoeuvreBegin() && s[i] <= path.manoeuvreEnd();
      if (inside && t.manoeuvre_begin < 0) t.manoeuvre_begin = i;
      if (inside) t.manoeuvre_end = i + 1;
    }
  }
  return t;
}

}  // namespace truckmpc::reference
