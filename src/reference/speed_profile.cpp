// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/reference/speed_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace truckmpc::reference {

namespace {

[[noreturn]] void bad(const char* what, const char* field, double value, const char* allowed) {
  std::ostringstream os;
  os << what << ": '" << field << "' = " << value << " is not allowed; allowed: " << allowed;
  throw std::invalid_argument(os.str());
}

// A phase of constant jerk.
struct Phase {
  double duration_s;
  double jerk_mps3;
};

// The S-curve from v0 to v1 (thesis eq. 4.4-4.6), as phases of constant jerk.
std::vector<Phase> sCurve(double v0, double v1, double a_max, double j_max) {
  const double dv = std::abs(v1 - v0), sign = v1 >= v0 ? 1.0 : -1.0;
  if (dv == 0.0) return {};
  double ta = a_max / j_max;  // eq. 4.4 with a_start = 0
  double tv = 0.0;
  if (dv >= a_max * ta) {
    tv = (dv - a_max * ta) / a_max;  // eq. 4.6: dv - 2 v_diff, v_diff = j ta^2 / 2 (eq. 4.5)
  } else {
    ta = std::sqrt(dv / j_max);  // the acceleration never reaches a_max
  }
  return {{ta, sign * j_max}, {tv, 0.0}, {ta, -sign * j_max}};
}

struct Kinematics {
  double s = 0.0, v = 0.0, a = 0.0;
};

Kinematics advance(const Kinematics& k, double jerk, double dt) {
  return {k.s + k.v * dt + 0.5 * k.a * dt * dt + jerk * dt * dt * dt / 6.0,
          k.v + k.a * dt + 0.5 * jerk * dt * dt, k.a + jerk * dt};
}

// Samples an S-curve every dt (and at phase ends), starting at arc length s0.
void appendSCurve(double s0, double v0, double v1, double a_max, double j_max,
                  std::vector<double>& s, std::vector<double>& v, std::vector<double>& a) {
  constexpr double kDt = 0.01;
  Kinematics k{s0, v0, 0.0};
  for (const Phase& p : sCurve(v0, v1, a_max, j_max)) {
    const int n = static_cast<int>(std::ceil(p.duration_s / kDt));
    for (int i = 1; i <= n; ++i) {
      const Kinematics q = advance(k, p.jerk_mps3, p.duration_s * i / n);
      s.push_back(q.s);
      v.push_back(q.v);
      a.push_back(q.a);
    }
    k = advance(k, p.jerk_mps3, p.duration_s);
  }
  if (!v.empty()) {
    v.back() = v1;  // exact end values, free of rounding
    a.back() = 0.0;
  }
}

}  // namespace

SpeedProfile SpeedProfile::constant(double v_mps) {
  if (!(v_mps > 0.0 && std::isfinite(v_mps))) {
    throw std::invalid_argument("SpeedProfile::constant: v_mps = " + std::to_string(v_mps) +
                                " is not allowed; allowed: > 0");
  }
  return SpeedProfile({0.0}, {v_mps}, {0.0});
}

SpeedProfile::SpeedProfile(std::vector<double> s_m, std::vector<double> v_mps,
                           std::vector<double> a_mps2)
    : s_(std::move(s_m)), v_(std::move(v_mps)), a_(std::move(a_mps2)) {
  if (s_.empty() || v_.size() != s_.size() || a_.size() != s_.size()) {
    throw std::invalid_argument("SpeedProfile: s_m, v_mps and a_mps2 need the same size >= 1");
  }
  for (std::size_t k = 0; k < s_.size(); ++k) {
    if (!std::isfinite(s_[k]) || !(v_[k] >= 0.0 && std::isfinite(v_[k])) || !std::isfinite(a_[k])) {
      throw std::invalid_argument("SpeedProfile: knot " + std::to_string(k) +
                                  " needs finite s, a and v >= 0");
    }
    if (v_[k] == 0.0) standstill_ = true;
    if (k > 0 && !(s_[k] > s_[k - 1])) {
      throw std::invalid_argument("SpeedProfile: s_m not strictly increasing at knot " +
                                  std::to_string(k));
    }
  }
}

double SpeedProfile::interpolate(const std::vector<double>& y, double s_m, double outside_value,
                                 bool hold_ends) const noexcept {
  if (!(s_m > s_.front())) return hold_ends ? y.front() : outside_value;
  if (!(s_m < s_.back())) return hold_ends ? y.back() : outside_value;
  const auto it = std::upper_bound(s_.begin(), s_.end(), s_m);
  const std::size_t k = static_cast<std::size_t>(it - s_.begin()) - 1;
  const double w = (s_m - s_[k]) / (s_[k + 1] - s_[k]);
  return (1.0 - w) * y[k] + w * y[k + 1];
}

double SpeedProfile::speed(double s_m) const noexcept {
  return interpolate(v_, s_m, 0.0, true);
}

double SpeedProfile::acceleration(double s_m) const noexcept {
  if (s_.size() == 1) return 0.0;
  if (s_m == s_.front()) return a_.front();
  if (s_m == s_.back()) return a_.back();
  return interpolate(a_, s_m, 0.0, false);
}

namespace {

// One knot interval as motion with constant jerk: s(tau) = v0 tau + a0 tau^2 / 2 + j tau^3 / 6,
// j = (a1 - a0) / T, with its duration T from ds = v0 T + (2 a0 + a1) T^2 / 6 (exact for the
// S-curves' knots: constant jerk between them); T = 2 ds / (v0 + v1) (constant acceleration)
// where the knots' accelerations do not give a positive root. +inf when the interval is never
// left (v0 = v1 = 0).
struct Interval {
  double v0, a0, jerk, duration;
  double distance(double tau) const noexcept {
    return tau * (v0 + tau * (0.5 * a0 + tau * jerk / 6.0));
  }
  // The time at which `d` (in [0, ds]) is reached: Newton on distance(tau) = d.
  double timeAt(double d, double ds) const noexcept {
    double tau = duration * d / ds;
    for (int it = 0; it < 50; ++it) {
      const double speed = v0 + tau * (a0 + 0.5 * jerk * tau);
      if (!(speed > 1e-12)) break;
      const double step = (distance(tau) - d) / speed;
      tau = std::clamp(tau - step, 0.0, duration);
      if (std::abs(step) < 1e-15 * (1.0 + duration)) break;
    }
    return tau;
  }
};

Interval interval(double ds, double v0, double v1, double a0, double a1) noexcept {
  const double c2 = (2.0 * a0 + a1) / 6.0;
  double t = -1.0;
  if (std::abs(c2) * ds > 1e-14 * std::max(v0 * v0, 1e-300)) {
    const double disc = v0 * v0 + 4.0 * c2 * ds;
    if (disc >= 0.0) t = 2.0 * ds / (v0 + std::sqrt(disc));  // the root nearest 0, stable form
  } else if (v0 > 0.0) {
    t = ds / v0;
  }
  const double t_acc = 2.0 * ds / (v0 + v1);
  // The knots' accelerations are the profile's own; when they do not fit the speeds (the
  // cubic's speed at the end off by more than 10 %), time by constant acceleration instead.
  if (t > 0.0 && std::isfinite(t)) {
    const double v_end = v0 + 0.5 * (a0 + a1) * t;
    if (std::abs(v_end - v1) <= 0.1 * std::max(v1, v0) + 1e-9) {
      return {v0, a0, (a1 - a0) / t, t};
    }
  }
  if (!std::isfinite(t_acc)) return {0.0, 0.0, 0.0, std::numeric_limits<double>::infinity()};
  return {v0, (v1 - v0) / t_acc, 0.0, t_acc};
}

}  // namespace

double SpeedProfile::advance(double s_m, double dt_s) const noexcept {
  double s = s_m, left = dt_s;
  if (s < s_.front()) {  // before the first knot: its speed
    if (!(v_.front() > 0.0)) return s;
    const double to = (s_.front() - s) / v_.front();
    if (to >= left) return s + v_.front() * left;
    left -= to;
    s = s_.front();
  }
  auto it = std::upper_bound(s_.begin(), s_.end(), s);
  std::size_t k = static_cast<std::size_t>(it - s_.begin());  // s_[k-1] <= s < s_[k]
  while (left > 0.0) {
    if (k >= s_.size()) return s + v_.back() * left;  // past the last knot
    const double ds = s_[k] - s_[k - 1];
    const Interval in = interval(ds, v_[k - 1], v_[k], a_[k - 1], a_[k]);
    if (!std::isfinite(in.duration)) return s;  // at rest for good
    const double tau0 = s > s_[k - 1] ? in.timeAt(s - s_[k - 1], ds) : 0.0;
    if (tau0 + left < in.duration) {
      return std::clamp(s_[k - 1] + in.distance(tau0 + left), s, s_[k]);
    }
    left -= in.duration - tau0;
    s = s_[k];
    if (v_[k] == 0.0 && v_[k - 1] > 0.0) return s;  // stopped
    ++k;
  }
  return s;
}

void CurveSpeedSpec::validate() const {
  const char* w = "CurveSpeedSpec";
  if (!(v_cruise_mps > 0.0 && v_cruise_mps < 100.0))
    bad(w, "v_cruise_mps", v_cruise_mps, "(0, 100)");
  if (!(v_curve_mps > 0.0 && v_curve_mps < 100.0)) bad(w, "v_curve_mps", v_curve_mps, "(0, 100)");
  if (!(a_max_mps2 > 0.0 && a_max_mps2 < 20.0)) bad(w, "a_max_mps2", a_max_mps2, "(0, 20)");
  if (!(jerk_max_mps3 > 0.0 && jerk_max_mps3 < 100.0)) {
    bad(w, "jerk_max_mps3", jerk_max_mps3, "(0, 100)");
  }
  if (!std::isfinite(curve_begin_m)) bad(w, "curve_begin_m", curve_begin_m, "finite");
  if (!(curve_end_m >= curve_begin_m && std::isfinite(curve_end_m))) {
    bad(w, "curve_end_m", curve_end_m, ">= curve_begin_m");
  }
}

double speedChangeDistance(double v0_mps, double v1_mps, double a_max_mps2, double jerk_max_mps3) {
  Kinematics k{0.0, v0_mps, 0.0};
  for (const Phase& p : sCurve(v0_mps, v1_mps, a_max_mps2, jerk_max_mps3)) {
    k = advance(k, p.jerk_mps3, p.duration_s);
  }
  return k.s;
}

SpeedProfile curveSpeedProfile(const CurveSpeedSpec& spec) {
  spec.validate();
  const double d =
      speedChangeDistance(spec.v_cruise_mps, spec.v_curve_mps, spec.a_max_mps2, spec.jerk_max_mps3);
  const double s_dec = spec.curve_begin_m - d;
  if (s_dec < -1e-9) {
    std::ostringstream os;
    os << "CurveSpeedSpec: the slow-down from " << spec.v_cruise_mps << " to " << spec.v_curve_mps
       << " m/s needs " << d << " m before the curve, but curve_begin_m = " << spec.curve_begin_m;
    throw std::invalid_argument(os.str());
  }
  std::vector<double> s{std::min(0.0, s_dec)}, v{spec.v_cruise_mps}, a{0.0};
  if (s_dec > s.front()) {
    s.push_back(s_dec);
    v.push_back(spec.v_cruise_mps);
    a.push_back(0.0);
  }
  appendSCurve(s_dec, spec.v_cruise_mps, spec.v_curve_mps, spec.a_max_mps2, spec.jerk_max_mps3, s,
               v, a);
  s.back() = spec.curve_begin_m;  // the curve speed is reached exactly at the entry
  if (spec.curve_end_m > spec.curve_begin_m) {
    s.push_back(spec.curve_end_m);
    v.push_back(spec.v_curve_mps);
    a.push_back(0.0);
  }
  appendSCurve(spec.curve_end_m, spec.v_curve_mps, spec.v_cruise_mps, spec.a_max_mps2,
               spec.jerk_max_mps3, s, v, a);
  // Drop knots that rounding made coincide.
  std::vector<double> s2, v2, a2;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s2.empty() && !(s[k] > s2.back() + 1e-12)) {
      v2.back() = v[k];
      a2.back() = a[k];
      continue;
    }
    s2.push_back(s[k]);
    v2.push_back(v[k]);
    a2.push_back(a[k]);
  }
  return SpeedProfile(std::move(s2), std::move(v2), std::move(a2));
}

SpeedProfile curveSpeedProfile(const Path& path, CurveSpeedSpec spec) {
  if (path.manoeuvreBegin() < 0.0) {
    throw std::invalid_argument("curveSpeedProfile: the path has no manoeuvre window (curve)");
  }
  spec.curve_begin_m = path.manoeuvreBegin();
  spec.curve_end_m = path.manoeuvreEnd();
  return curveSpeedProfile(spec);
}

void RoadSpeedSpec::validate() const {
  const char* w = "RoadSpeedSpec";
  if (!(speed_limit_mps > 0.0 && speed_limit_mps < 100.0)) {
    bad(w, "speed_limit_mps", speed_limit_mps, "(0, 100)");
  }
  if (limit_s_m.size() != limit_mps.size()) {
    bad(w, "limit_mps.size()", static_cast<double>(limit_mps.size()), "limit_s_m.size()");
  }
  for (std::size_t k = 0; k < limit_mps.size(); ++k) {
    if (!(limit_mps[k] > 0.0 && std::isfinite(limit_mps[k])))
      bad(w, "limit_mps[k]", limit_mps[k], "> 0");
    if (!std::isfinite(limit_s_m[k]) || (k > 0 && !(limit_s_m[k] >= limit_s_m[k - 1]))) {
      bad(w, "limit_s_m[k]", limit_s_m[k], "finite, non-decreasing");
    }
  }
  if (!(lateral_accel_max_mps2 > 0.0 && lateral_accel_max_mps2 < 20.0)) {
    bad(w, "lateral_accel_max_mps2", lateral_accel_max_mps2, "(0, 20)");
  }
  if (!(accel_max_mps2 > 0.0 && accel_max_mps2 < 20.0))
    bad(w, "accel_max_mps2", accel_max_mps2, "(0, 20)");
  if (!(decel_max_mps2 > 0.0 && decel_max_mps2 < 20.0))
    bad(w, "decel_max_mps2", decel_max_mps2, "(0, 20)");
  if (!(jerk_max_mps3 > 0.0 && jerk_max_mps3 < 100.0))
    bad(w, "jerk_max_mps3", jerk_max_mps3, "(0, 100)");
  if (!(min_speed_mps > 0.0 && min_speed_mps <= speed_limit_mps)) {
    bad(w, "min_speed_mps", min_speed_mps, "(0, speed_limit_mps]");
  }
  if (!std::isfinite(start_speed_mps) || start_speed_mps > speed_limit_mps) {
    bad(w, "start_speed_mps", start_speed_mps,
        "0 (standstill) up to speed_limit_mps, or < 0 for the limit");
  }
  if (!std::isfinite(end_speed_mps) || end_speed_mps == 0.0) {
    bad(w, "end_speed_mps", end_speed_mps, "> 0, or < 0 for free");
  }
  if (!(grid_step_m > 0.0 && grid_step_m <= 10.0)) bad(w, "grid_step_m", grid_step_m, "(0, 10]");
  if (!(start_s_m >= 0.0 && std::isfinite(start_s_m))) bad(w, "start_s_m", start_s_m, ">= 0");
  if (!std::isfinite(stop_s_m) || stop_s_m == 0.0) {
    bad(w, "stop_s_m", stop_s_m, "> 0 (the arc length of the stop), or < 0 for none");
  }
}

SpeedProfile speedChangeProfile(double s0_m, double v0_mps, double v1_mps, double a_max_mps2,
                                double jerk_max_mps3) {
  const char* w = "speedChangeProfile";
  if (!std::isfinite(s0_m)) bad(w, "s0_m", s0_m, "finite");
  if (!(v0_mps >= 0.0 && v0_mps < 100.0)) bad(w, "v0_mps", v0_mps, "[0, 100)");
  if (!(v1_mps >= 0.0 && v1_mps < 100.0)) bad(w, "v1_mps", v1_mps, "[0, 100)");
  if (!(a_max_mps2 > 0.0 && a_max_mps2 < 100.0)) bad(w, "a_max_mps2", a_max_mps2, "(0, 100)");
  if (!(jerk_max_mps3 > 0.0 && jerk_max_mps3 < 100.0)) {
    bad(w, "jerk_max_mps3", jerk_max_mps3, "(0, 100)");
  }
  std::vector<double> s{s0_m}, v{v0_mps}, a{0.0};
  appendSCurve(s0_m, v0_mps, v1_mps, a_max_mps2, jerk_max_mps3, s, v, a);
  std::vector<double> s2, v2, a2;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s2.empty() && !(s[k] > s2.back() + 1e-12)) continue;
    s2.push_back(s[k]);
    v2.push_back(v[k]);
    a2.push_back(a[k]);
  }
  return SpeedProfile(std::move(s2), std::move(v2), std::move(a2));
}

namespace {

// Steps 1-3 of roadSpeedProfile (the profile without a launch from rest or a stop).
SpeedProfile roadProfileCore(const Path& path, const RoadSpeedSpec& spec);

// The S-curve from rest to v_top from s = 0, as knots (s, v, a), starting with (0, 0, 0).
SpeedProfile launchCurve(double v_top, double a_max, double j_max) {
  return speedChangeProfile(0.0, 0.0, v_top, a_max, j_max);
}

}  // namespace

SpeedProfile roadSpeedProfile(const Path& path, const RoadSpeedSpec& spec) {
  spec.validate();
  if (spec.stop_s_m > path.length() + 1e-9) {
    bad("RoadSpeedSpec", "stop_s_m", spec.stop_s_m, "<= the road's length");
  }
  if (spec.start_s_m >= path.length()) {
    bad("RoadSpeedSpec", "start_s_m", spec.start_s_m, "< the road's length");
  }
  if (spec.stop_s_m > 0.0 && !(spec.stop_s_m > spec.start_s_m)) {
    bad("RoadSpeedSpec", "stop_s_m", spec.stop_s_m, "> start_s_m");
  }
  // A start below the floor min_speed_mps (0: standstill) is launched in time: step 3's window
  // is a distance, far too long at walking speed (from 0.1 m/s it took 33 s to reach 5 m/s).
  const bool launch = spec.start_speed_mps >= 0.0 && spec.start_speed_mps < spec.min_speed_mps;
  const bool stop = spec.stop_s_m > 0.0;
  if (!launch && !stop) return roadProfileCore(path, spec);
  RoadSpeedSpec core_spec = spec;
  if (launch) core_spec.start_speed_mps = -1.0;
  const SpeedProfile core = roadProfileCore(path, core_spec);
  const double v_top = *std::max_element(core.knotV().begin(), core.knotV().end());
  const SpeedProfile up =
      speedChangeProfile(0.0, launch ? spec.start_speed_mps : 0.0, std::max(v_top, 1e-3),
                         spec.accel_max_mps2, spec.jerk_max_mps3);
  const SpeedProfile down = launchCurve(v_top, spec.decel_max_mps2, spec.jerk_max_mps3);
  const double stop_s = stop ? spec.stop_s_m : 0.0, s0 = spec.start_s_m;
  // The knots: the core's grid, the launch's and the (mirrored) stop's samples.
  std::vector<double> knots = core.knotS();
  if (launch) {
    for (double d : up.knotS()) knots.push_back(s0 + d);
  }
  if (stop) {
    for (double d : down.knotS()) knots.push_back(stop_s - d);
    knots.push_back(stop_s);
  }
  std::sort(knots.begin(), knots.end());
  std::vector<double> s, v, a;
  for (double x : knots) {
    if (x < 0.0 || x > path.length() || (!s.empty() && !(x > s.back() + 1e-9))) continue;
    double vk = core.speed(x), ak = core.acceleration(x);
    if (launch) {
      const double d = x - s0;
      const double vl = d >= 0.0 ? up.speed(d) : spec.start_speed_mps;  // held before the start
      if (vl < vk) {
        vk = vl;
        ak = d >= 0.0 && d < up.knotS().back() ? up.acceleration(d) : 0.0;
      }
    }
    if (stop) {
      const double d = stop_s - x;
      const double vs = d > 0.0 ? down.speed(d) : 0.0;
      if (vs < vk) {
        vk = vs;
        ak = d > 0.0 && d < down.knotS().back() ? -down.acceleration(d) : 0.0;
      }
    }
    s.push_back(x);
    v.push_back(vk);
    a.push_back(ak);
  }
  return SpeedProfile(std::move(s), std::move(v), std::move(a));
}

namespace {

SpeedProfile roadProfileCore(const Path& path, const RoadSpeedSpec& spec) {
  const double length = path.length();
  const int m = std::max(1, static_cast<int>(std::ceil(length / spec.grid_step_m)));
  const double ds = length > 0.0 ? length / m : spec.grid_step_m;
  const double e_min = spec.min_speed_mps * spec.min_speed_mps;

  // 1. The cap.
  std::vector<double> s(m + 1), cap(m + 1);
  std::size_t lim = 0;
  for (int k = 0; k <= m; ++k) {
    s[k] = k * ds;
    double v_lim = spec.speed_limit_mps;
    while (lim + 1 < spec.limit_s_m.size() && spec.limit_s_m[lim + 1] <= s[k]) ++lim;
    if (!spec.limit_s_m.empty() && spec.limit_s_m[lim] <= s[k]) {
      v_lim = std::min(v_lim, spec.limit_mps[lim]);
    }
    double e = v_lim * v_lim;
    // The largest curvature within half a cell, so that the cap also holds between grid points.
    double kappa = 0.0;
    for (double f : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
      kappa = std::max(kappa, std::abs(path.at(s[k] + f * ds).curvature_1pm));
    }
    if (kappa > 0.0) e = std::min(e, spec.lateral_accel_max_mps2 / kappa);
    cap[k] = std::max(e, e_min);
  }
  // 2. Backward then forward pass on E = v^2 (dE/ds = 2 a).
  std::vector<double> e = cap;
  if (spec.end_speed_mps > 0.0) e[m] = std::min(e[m], spec.end_speed_mps * spec.end_speed_mps);
  for (int k = m - 1; k >= 0; --k) e[k] = std::min(e[k], e[k + 1] + 2.0 * spec.decel_max_mps2 * ds);
  // The start: at s = 0 unless the run starts further along (start_s_m).
  const int k0 = std::clamp(static_cast<int>(std::lround(spec.start_s_m / ds)), 0, m);
  if (spec.start_speed_mps > 0.0)
    e[k0] = std::min(e[k0], spec.start_speed_mps * spec.start_speed_mps);
  for (int k = 0; k < k0; ++k) e[k] = e[k0];
  for (int k = k0; k < m; ++k) e[k + 1] = std::min(e[k + 1], e[k] + 2.0 * spec.accel_max_mps2 * ds);

  // 3. Erosion then moving average over +-W (ends extended by their values).
  const double v_max = std::sqrt(*std::max_element(e.begin(), e.end()));
  const double w_m =
      v_max * (spec.accel_max_mps2 + spec.decel_max_mps2) / (2.0 * spec.jerk_max_mps3);
  const int w = static_cast<int>(std::ceil(w_m / ds));
  auto clampIndex = [m](int k) { return std::clamp(k, 0, m); };
  std::vector<double> eroded(m + 1);
  for (int k = 0; k <= m; ++k) {
    double lo = e[k];
    for (int j = k - w; j <= k + w; ++j) lo = std::min(lo, e[clampIndex(j)]);
    eroded[k] = lo;
  }
  std::vector<double> smooth(m + 1);
  double window = 0.0;
  for (int j = -w; j <= w; ++j) window += eroded[clampIndex(j)];
  for (int k = 0; k <= m; ++k) {
    smooth[k] = window / (2 * w + 1);
    window += eroded[clampIndex(k + w + 1)] - eroded[clampIndex(k - w)];
  }
  std::vector<double> v(m + 1), a(m + 1);
  for (int k = 0; k <= m; ++k) v[k] = std::sqrt(std::max(smooth[k], e_min));
  for (int k = 0; k <= m; ++k) {
    const int k0 = std::max(0, k - 1), k1 = std::min(m, k + 1);
    a[k] = k1 > k0 ? (v[k1] * v[k1] - v[k0] * v[k0]) / (2.0 * (s[k1] - s[k0])) : 0.0;
  }
  return SpeedProfile(std::move(s), std::move(v), std::move(a));
}

}  // namespace

}  // namespace truckmpc::reference
