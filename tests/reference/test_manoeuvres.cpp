// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The continuous-curvature lane change and turn (issue 11 item 4): geometry against closed forms
// (the septic offset, Fresnel integrals), curvature continuity at every join, and the reference's
// steering, yaw rate and lateral acceleration continuous by finite differences in time — where
// the thesis' Bezier curves show their curvature steps.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "reference/detail/fresnel.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::reference {
namespace {

LaneChangeSpec laneChange(double v_mps) {
  LaneChangeSpec lc;
  lc.speed_mps = v_mps;
  lc.lead_in_m = 30.0;
  lc.lead_out_m = 100.0;
  return lc;
}

TEST(SepticOffset, DerivativesMatchCentralDifferencesAndEndsAreFlat) {
  const double xl = 60.0, w = 3.5, h = 1e-3;
  for (double x = 0.5; x < xl; x += 0.75) {
    const SepticOffset o = septicOffset(x, xl, w);
    const SepticOffset lo = septicOffset(x - h, xl, w), hi = septicOffset(x + h, xl, w);
    EXPECT_NEAR(o.dy, (hi.y - lo.y) / (2 * h), 1e-8);
    EXPECT_NEAR(o.d2y, (hi.dy - lo.dy) / (2 * h), 1e-9);
    EXPECT_NEAR(o.d3y, (hi.d2y - lo.d2y) / (2 * h), 1e-10);
  }
  for (double x : {0.0, xl}) {
    const SepticOffset o = septicOffset(x, xl, w);
    EXPECT_NEAR(o.y, x == 0.0 ? 0.0 : w, 1e-12);
    EXPECT_NEAR(o.dy, 0.0, 1e-15);
    EXPECT_NEAR(o.d2y, 0.0, 1e-15);
    EXPECT_NEAR(o.d3y, 0.0, 1e-15);
  }
  // The documented peaks: |p''| = 84 sqrt(5) / 25 at tau = (5 - sqrt(5)) / 10, |p'''| = 52.5.
  const double t2 = (5.0 - std::sqrt(5.0)) / 10.0;
  EXPECT_NEAR(septicOffset(t2 * xl, xl, 1.0).d2y * xl * xl, 84.0 * std::sqrt(5.0) / 25.0, 1e-12);
  EXPECT_NEAR(std::abs(septicOffset(0.5 * xl, xl, 1.0).d3y) * xl * xl * xl, 52.5, 1e-9);
}

TEST(SmoothLaneChange, FollowsTheSepticOffsetAndItsCurvature) {
  for (double v : {10.0, 25.0}) {
    const LaneChangeSpec lc = laneChange(v);
    const Path p = makeSmoothLaneChange(lc);
    const double xl = v * lc.lane_change_time_s;
    double worst_y = 0.0, worst_kappa = 0.0;
    for (const PathPoint& pt : p.sample(0.1)) {
      const double x = pt.x_m - lc.lead_in_m;  // the lane frame is the global one here
      const SepticOffset o = septicOffset(x, xl, lc.lane_width_m);
      worst_y = std::max(worst_y, std::abs(pt.y_m - o.y));
      const double kappa = o.d2y / std::pow(1.0 + o.dy * o.dy, 1.5);  // of a graph y(x)
      worst_kappa = std::max(worst_kappa, std::abs(pt.curvature_1pm - kappa));
    }
    // The C^2 spline every h <= 1 m: its second derivative errs by at most 3/8 h^2 max|y''''|
    // (Hall & Meyer 1976, the complete cubic spline; measured within it for ours too), and
    // slopes < 0.1 change curvature by < 2 %. Max |y''''| by differences of the closed-form y'''.
    double y4 = 0.0;
    for (double x = 0.0; x <= xl; x += 0.01) {
      y4 = std::max(y4, std::abs(septicOffset(x + 1e-4, xl, lc.lane_width_m).d3y -
                                 septicOffset(x - 1e-4, xl, lc.lane_width_m).d3y) /
                            2e-4);
    }
    const double h = xl / std::max(16.0, std::ceil(xl));
    EXPECT_LT(worst_kappa, 1.02 * 3.0 / 8.0 * h * h * y4) << v;
    // Position: within 1e-5 m of the septic, a thousandth of the 0.010 m tracking target.
    EXPECT_LT(worst_y, 1e-5) << v;
    std::printf(
        "[figure] septic lane change at %.0f m/s: |y - y_septic| <= %.2e m, |kappa - "
        "kappa_septic| <= %.2e 1/m (3/8 h^2 |y''''| = %.2e)\n",
        v, worst_y, worst_kappa, 3.0 / 8.0 * h * h * y4);
    EXPECT_NEAR(p.at(p.length()).y_m, lc.lane_width_m, 1e-9);
    EXPECT_NEAR(p.manoeuvreBegin(), lc.lead_in_m, 1e-9);
  }
}

// The largest jump of curvature across any join of the path's pieces [1/m].
double curvatureJump(const Path& p) {
  double jump = 0.0;
  const auto& starts = p.pieceStarts();
  for (std::size_t k = 1; k + 1 < starts.size(); ++k) {
    const double s = starts[k];
    jump = std::max(jump, std::abs(p.at(s + 1e-7).curvature_1pm - p.at(s - 1e-7).curvature_1pm));
  }
  return jump;
}

TEST(SmoothLaneChange, CurvatureIsContinuousWhereTheBezierCurvesStep) {
  const LaneChangeSpec lc = laneChange(10.0);
  // Within a piece curvature changes by at most |kappa'| 2e-7 across the probe.
  EXPECT_LT(curvatureJump(makeSmoothLaneChange(lc)), 1e-8);
  EXPECT_GT(curvatureJump(makeLaneChange(lc)), 1e-3);  // the thesis' curves: steps
}

// Largest |x_{i+1} - x_i| / dt over the reference, and the same at half the step: a continuous
// signal's finite differences stay bounded by its derivative, a step's grow as 1 / dt.
struct Rates {
  double steer = 0.0, yaw_rate = 0.0, lateral_accel = 0.0;
};
Rates maxRates(const Path& path, double v, double dt) {
  const auto truck = vehicle::loadDefaultTruck();
  ReferenceOptions ro;
  ro.dt_s = dt;
  ro.steering = SteeringReference::kDynamicSteadyState;
  ro.heading = HeadingReference::kPathTangent;
  const Trajectory t =
      makeTrajectory(path, SpeedProfile::constant(v), truck, ro, (path.length() - 1.0) / v, 0);
  Rates r;
  for (int i = 0; i + 1 < t.size(); ++i) {
    r.steer = std::max(r.steer, std::abs(t.u[i + 1][kSteer] - t.u[i][kSteer]) / dt);
    r.yaw_rate = std::max(r.yaw_rate, std::abs(t.z[i + 1][kYawRate] - t.z[i][kYawRate]) / dt);
    r.lateral_accel =
        std::max(r.lateral_accel, v * std::abs(t.z[i + 1][kYawRate] - t.z[i][kYawRate]) / dt);
  }
  return r;
}

TEST(SmoothLaneChange, SteeringYawRateAndLateralAccelerationAreContinuous) {
  const auto truck = vehicle::loadDefaultTruck();
  const double L = truck.chassis.wheelbase();
  for (double v : {10.0, 25.0}) {
    const LaneChangeSpec lc = laneChange(v);
    const double xl = v * lc.lane_change_time_s;
    // Closed-form bounds: |dkappa/ds| <= 52.5 W / X_L^3 (the septic's |y'''|, slopes < 0.1 add
    // < 5 %), so |d(yaw rate)/dt| <= v^2 |kappa'|, |d(a_y)/dt| <= v^3 |kappa'|, and |d delta/dt|
    // <= (L + K_us v^2) v |kappa'| with K_us = m (l_r / C_F - l_f / C_R) / L.
    const double dk = 1.05 * 52.5 * lc.lane_width_m / (xl * xl * xl);
    const auto& c = truck.chassis;
    const double kus = c.mass_kg *
                       (c.lr_m / (2.0 * c.cornering_stiffness_front_n_rad) -
                        c.lf_m / (2.0 * c.cornering_stiffness_rear_n_rad)) /
                       L;
    for (double dt : {0.02, 0.01}) {
      const Rates r = maxRates(makeSmoothLaneChange(lc), v, dt);
      std::printf(
          "[figure] septic lane change at %.0f m/s, dt %.2f s: max |d delta/dt| %.4f "
          "rad/s, |d r/dt| %.4f rad/s^2, |d a_y/dt| %.3f m/s^3\n",
          v, dt, r.steer, r.yaw_rate, r.lateral_accel);
      EXPECT_LE(r.steer, (L + std::abs(kus) * v * v) * v * dk) << v << " " << dt;
      EXPECT_LE(r.yaw_rate, v * v * dk) << v << " " << dt;
      EXPECT_LE(r.lateral_accel, v * v * v * dk) << v << " " << dt;
      // The thesis' Bezier lane change at the same step: the curvature steps make the
      // differences exceed the smooth bound many times over.
      const Rates b = maxRates(makeLaneChange(lc), v, dt);
      EXPECT_GT(b.steer, 3.0 * (L + std::abs(kus) * v * v) * v * dk) << v << " " << dt;
    }
  }
}

TEST(ClothoidTurn, EndPointAndHeadingMatchFresnelClosedForm) {
  for (Side side : {Side::kLeft, Side::kRight}) {
    ClothoidTurnSpec t;
    t.side = side;
    t.heading_rad = 0.3;
    t.start_x_m = 5.0;
    t.start_y_m = -2.0;
    const Path p = makeClothoidTurn(t);
    const double sign = side == Side::kLeft ? 1.0 : -1.0, R = t.radius_m, lc = t.clothoid_length_m;
    // Clothoid from kappa = 0 with sharpness 1/(R lc): (x, y) = sqrt(pi a^2) (C, S)(l / sqrt(pi
    // a^2))... with a^2 = R lc: the standard form x = a sqrt(pi) C(l / (a sqrt(pi))).
    const double a = std::sqrt(R * lc), k = a * std::sqrt(kPi);
    const detail::Fresnel f = detail::fresnel(lc / k);
    const Eigen::Vector2d c(k * f.c, sign * k * f.s);  // in the frame of the approach
    const double th1 = lc / (2.0 * R), tha = t.turn_angle_rad - lc / R;
    Eigen::Vector2d p1 = c;
    // The arc around its centre, turning by tha.
    const Eigen::Vector2d n1(-std::sin(sign * th1), std::cos(sign * th1));
    const Eigen::Vector2d centre = p1 + sign * R * n1;
    const double a1 = sign * (th1 + tha);
    const Eigen::Vector2d p2 = centre - sign * R * Eigen::Vector2d(-std::sin(a1), std::cos(a1));
    // The second clothoid is the first one run backwards from the end: end = p2 + Rot(th_end)
    // (c_x, -c_y) with th_end the final heading.
    const double th_end = sign * t.turn_angle_rad;
    const Eigen::Rotation2Dd rot_end(th_end);
    const Eigen::Vector2d p_end = p2 + rot_end * Eigen::Vector2d(c.x(), -c.y());
    const Eigen::Rotation2Dd rot(t.heading_rad);
    const Eigen::Vector2d start =
        Eigen::Vector2d(t.start_x_m, t.start_y_m) + rot * Eigen::Vector2d(t.approach_length_m, 0.0);
    const Eigen::Vector2d expect = start + rot * p_end;
    const PathPoint e = p.at(p.manoeuvreEnd());
    EXPECT_NEAR(e.x_m, expect.x(), 1e-6);
    EXPECT_NEAR(e.y_m, expect.y(), 1e-6);
    EXPECT_NEAR(e.heading_rad, t.heading_rad + th_end, 1e-9);
    EXPECT_NEAR(p.manoeuvreEnd() - p.manoeuvreBegin(), t.curveLength(), 1e-5);
    // Curvature along the curve against the exact piecewise-linear one.
    double worst = 0.0;
    for (double u = 0.0; u <= t.curveLength(); u += 0.1) {
      worst =
          std::max(worst, std::abs(p.at(p.manoeuvreBegin() + u).curvature_1pm - t.curvature(u)));
    }
    EXPECT_LT(worst, 0.02 / R);  // 2 % of the arc's curvature
    EXPECT_LT(curvatureJump(p), 1e-8);
  }
}

TEST(ClothoidTurn, RejectsClothoidsLongerThanTheTurn) {
  ClothoidTurnSpec t;
  t.radius_m = 10.0;
  t.clothoid_length_m = 20.0;  // 2 rad of clothoids for a 1.57 rad turn
  EXPECT_THROW(t.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::reference
