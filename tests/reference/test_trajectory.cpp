// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::reference {
namespace {

static_assert(noexcept(std::declval<const Trajectory&>().state(0)));
static_assert(noexcept(std::declval<const Trajectory&>().input(0)));
static_assert(noexcept(std::declval<const Path&>().at(0.0)));

// Closed-form arc length of a quadratic Bezier between parameters t0 and t1: the integral of
// sqrt(A t^2 + B t + C), independent of Path's quadrature.
double bezierArcLength(const QuadraticBezier& b, double t0, double t1) {
  const Eigen::Vector2d p = 2.0 * (b.p1 - b.p0), q = 2.0 * (b.p0 - 2.0 * b.p1 + b.p2);
  // B'(t) = p + q t; |B'|^2 = A t^2 + B t + C.
  const double A = q.squaredNorm(), B = 2.0 * p.dot(q), C = p.squaredNorm();
  auto F = [&](double t) {
    const double sq = std::sqrt(A * t * t + B * t + C);
    const double u = 2.0 * A * t + B;
    return u * sq / (4.0 * A) +
           (4.0 * A * C - B * B) / (8.0 * std::pow(A, 1.5)) * std::log(u + 2.0 * std::sqrt(A) * sq);
  };
  return F(t1) - F(t0);
}

// The Bezier parameter of a point on the curve (Newton on the foot-point condition).
double bezierParameter(const QuadraticBezier& b, const Eigen::Vector2d& x) {
  double best = 0.0, dist = 1e300;
  for (int k = 0; k <= 100; ++k) {
    const double d = (b.point(k / 100.0) - x).norm();
    if (d < dist) dist = d, best = k / 100.0;
  }
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = b.point(best) - x, d1 = b.derivative(best);
    const Eigen::Vector2d d2 = 2.0 * (b.p0 - 2.0 * b.p1 + b.p2);
    best -= r.dot(d1) / (d1.squaredNorm() + r.dot(d2));
  }
  return best;
}

TEST(Trajectory, StraightWaypointsAreVTsApart) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.4, 300.0);
  const Trajectory t = makeTrajectory(p, SpeedProfile::constant(10.0), truck, {}, 20.0, 18);
  EXPECT_EQ(t.size(), 400 + 18 + 1);
  double worst = 0.0;
  for (int i = 0; i + 1 < t.size(); ++i) {
    const double d = std::hypot(t.z[i + 1][kX] - t.z[i][kX], t.z[i + 1][kY] - t.z[i][kY]);
    worst = std::max(worst, std::abs(d - 0.5));
    EXPECT_NEAR(t.z[i][kPsi], 0.4, 1e-12);
    EXPECT_NEAR(t.u[i][kSteer], 0.0, 1e-12);  // a straight road gives zero steering
    EXPECT_NEAR(t.u[i][kAccel], 0.0, 1e-12);
  }
  std::printf("[figure] straight: max |spacing - v Ts| = %.3e m\n", worst);
  EXPECT_LT(worst, 1e-6);
}

TEST(Trajectory, TurnWaypointsAreVTsApartInArcLength) {
  const auto truck = vehicle::loadDefaultTruck();
  TurnSpec spec;
  const Path p = makeTurn(spec);
  const QuadraticBezier b = turnCurve(spec);
  // A varying speed through the curve: the turn profile, entered at cruise speed.
  const SpeedProfile v = curveSpeedProfile(p, {});
  const Trajectory t = makeTrajectory(p, v, truck, {}, 35.0, 18);
  double worst = 0.0;
  int inside = 0;
  for (int i = 0; i + 1 < t.size(); ++i) {
    const double expected = t.z[i][kVx] * t.dt_s;
    EXPECT_NEAR(t.s_m[i + 1] - t.s_m[i], expected, 1e-12);
    const Eigen::Vector2d a(t.z[i][kX], t.z[i][kY]), c(t.z[i + 1][kX], t.z[i + 1][kY]);
    if (t.s_m[i] > p.manoeuvreBegin() && t.s_m[i + 1] < p.manoeuvreEnd()) {
      // Both on the Bezier: measure along it, in closed form.
      const double ta = bezierParameter(b, a), tc = bezierParameter(b, c);
      ++inside;
      ASSERT_LT((b.point(ta) - a).norm(), 1e-9);
      worst = std::max(worst, std::abs(bezierArcLength(b, ta, tc) - expected));
    } else if (t.s_m[i + 1] < p.manoeuvreBegin() || t.s_m[i] > p.manoeuvreEnd()) {
      worst = std::max(worst, std::abs((c - a).norm() - expected));  // on a straight
    }
  }
  std::printf("[figure] turn: max |arc length between waypoints - v Ts| = %.3e m (%d in curve)\n",
              worst, inside);
  EXPECT_GT(inside, 50);
  EXPECT_LT(worst, 1e-6);
}

TEST(Trajectory, HeadingOfA90DegreeTurnIsUnwrappedAndSteeringHasTheTurnsSign) {
  const auto truck = vehicle::loadDefaultTruck();
  for (double h0 : {0.0, 2.9}) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      TurnSpec spec;
      spec.heading_rad = h0;
      spec.side = side;
      const Path p = makeTurn(spec);
      const Trajectory t = makeTrajectory(p, curveSpeedProfile(p, {}), truck, {}, 40.0, 18);
      const double sign = side == Side::kLeft ? 1.0 : -1.0;
      for (int i = 0; i + 1 < t.size(); ++i) {
        EXPECT_LT(std::abs(t.z[i + 1][kPsi] - t.z[i][kPsi]), 0.05) << i;
        EXPECT_GE(sign * t.u[i][kSteer], -1e-9);  // left curve: positive steering
        EXPECT_NEAR(t.z[i][kYawRate], (t.z[i + 1][kPsi] - t.z[i][kPsi]) / t.dt_s, 1e-9);
      }
      EXPECT_NEAR(t.z.back()[kPsi], h0 + sign * kPi / 2.0, 1e-9);
      EXPECT_GT(t.manoeuvre_begin, 0);
      EXPECT_GT(t.manoeuvre_end, t.manoeuvre_begin);
      EXPECT_GE(t.s_m[t.manoeuvre_begin], p.manoeuvreBegin());
      EXPECT_LT(t.s_m[t.manoeuvre_begin - 1], p.manoeuvreBegin());
    }
  }
}

TEST(Trajectory, DynamicSteadyStateNeedsAboutHalfTheKinematicSteeringAt10mps) {
  const auto truck = vehicle::loadDefaultTruck();
  const auto& c = truck.chassis;
  // Linear bicycle theory, by hand: delta = (L + K_us v^2) kappa, K_us = m (l_r/C_F - l_f/C_R)/L.
  const double L = c.wheelbase(), cf = 2.0 * c.cornering_stiffness_front_n_rad;
  const double cr = 2.0 * c.cornering_stiffness_rear_n_rad, v = 10.0;
  const double kus = c.mass_kg * (c.lr_m / cf - c.lf_m / cr) / L;
  const double ratio = (L + kus * v * v) / L;
  std::printf("[figure] K_us = %.5f rad s^2/m; dynamic/kinematic delta at 10 m/s = %.3f\n", kus,
              ratio);
  EXPECT_GT(ratio, 0.4);
  EXPECT_LT(ratio, 0.6);

  TurnSpec spec;
  spec.entry_leg_m = spec.exit_leg_m = 60.0;  // gentle: a_lat = v^2 sqrt(2)/60 = 2.4 m/s^2 max
  const Path p = makeTurn(spec);
  ReferenceOptions dyn;
  dyn.steering = SteeringReference::kDynamicSteadyState;
  const SpeedProfile prof = SpeedProfile::constant(v);
  const Trajectory tk = makeTrajectory(p, prof, truck, {}, 25.0, 0);
  const Trajectory td = makeTrajectory(p, prof, truck, dyn, 25.0, 0);
  const vehicle::BicycleModel model(truck);
  int checked = 0;
  for (int i = 0; i < tk.size(); ++i) {
    if (std::abs(tk.u[i][kSteer]) < 1e-3) continue;
    ++checked;
    EXPECT_NEAR(std::tan(td.u[i][kSteer]) / std::tan(tk.u[i][kSteer]), ratio, 1e-9) << i;
    // The dynamic references are an equilibrium of the lead's bicycle model: v_y and the yaw
    // rate do not change, to the small-angle error of the linear closed form (~delta^2): 1 % of
    // the terms that balance (v r in the side force equation, the front axle's yaw moment).
    const State zdot = model.derivative(td.z[i], Input(0.0, td.u[i][kSteer]));
    const double kappa = td.z[i][kYawRate] / v;
    const double moment =
        c.mass_kg * v * v * std::abs(kappa) * c.lf_m * c.lr_m / (c.yaw_inertia_kgm2 * L);
    EXPECT_LT(std::abs(zdot[kVy]), 0.01 * v * std::abs(td.z[i][kYawRate])) << i;
    EXPECT_LT(std::abs(zdot[kYawRate]), 0.01 * moment) << i;
  }
  EXPECT_GT(checked, 50);
}

// With K_us = 0 the dynamic steady-state steering must reduce to the kinematic atan(L kappa), also
// in a tight turn where the small-angle form L kappa is 0.1 rad too large (the bug this catches:
// delta_ref = (L + K v^2) kappa without the atan exceeded the 0.7 rad steering limit in hairpins).
TEST(Trajectory, DynamicSteeringIsAtanOfTheSteadyStateInTightTurns) {
  auto truck = vehicle::loadDefaultTruck();
  auto& c = truck.chassis;
  c.cornering_stiffness_rear_n_rad =
      c.cornering_stiffness_front_n_rad * c.lf_m / c.lr_m;  // K_us = 0
  TurnSpec spec;
  spec.entry_leg_m = spec.exit_leg_m = 12.0;  // apex curvature sqrt(2)/12 = 0.118 1/m
  const Path p = makeTurn(spec);
  ReferenceOptions dyn;
  dyn.steering = SteeringReference::kDynamicSteadyState;
  const Trajectory td = makeTrajectory(p, SpeedProfile::constant(3.5), truck, dyn, 40.0, 0);
  const Trajectory tk = makeTrajectory(p, SpeedProfile::constant(3.5), truck, {}, 40.0, 0);
  const double L = c.wheelbase();
  double kappa_max = 0.0;
  for (int i = 0; i < td.size(); ++i) {
    const double kappa = std::tan(tk.u[i][kSteer]) / L;  // eq. 4.10's curvature of this sample
    kappa_max = std::max(kappa_max, std::abs(kappa));
    EXPECT_NEAR(td.u[i][kSteer], tk.u[i][kSteer], 1e-12) << i;
  }
  EXPECT_GT(kappa_max, 0.11);
  EXPECT_GT(L * kappa_max - std::atan(L * kappa_max), 0.08);  // where the small-angle form is off
}

TEST(Trajectory, ExtendsPastTheEndAtConstantSpeed) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.0, 50.0);
  const Trajectory t = makeTrajectory(p, SpeedProfile::constant(10.0), truck, {}, 10.0, 5);
  const int n = t.size();
  for (int i = n - 1; i < n + 100; ++i) {
    const State a = t.state(i), b = t.state(i + 1);
    EXPECT_NEAR(b[kX] - a[kX], 0.5, 1e-9) << i;
    EXPECT_NEAR(b[kY], 0.0, 1e-12);
    EXPECT_EQ(t.input(i + 1)[kAccel], 0.0);
  }
  EXPECT_EQ(t.state(-3), t.z.front());
  EXPECT_THROW(makeTrajectory(p, SpeedProfile::constant(10.0), truck, {}, 10.0, -1),
               std::invalid_argument);
}

TEST(Trajectory, LaneChangeHasItsManoeuvreWindow) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeLaneChange({});
  const Trajectory t = makeTrajectory(p, SpeedProfile::constant(10.0), truck, {}, 20.0, 18);
  ASSERT_GE(t.manoeuvre_begin, 0);
  EXPECT_NEAR(t.time_s[t.manoeuvre_begin], 5.0, 1e-9);            // 50 m lead-in at 10 m/s
  EXPECT_NEAR(t.time_s[t.manoeuvre_end - 1], 11.0, 0.05 + 1e-9);  // 60 m of lane change
  EXPECT_NEAR(t.z.back()[kY], 3.5, 1e-9);
}

// The re-planned window (after being held back): from s0 at the truck's speed, up at a_max,
// never above the reference's own speed at that arc length; waypoints v_i T_s apart along the
// path, the states of that speed (closed forms on a straight road at heading 0.4 and in the
// turn's arc: yaw rate v kappa, kinematic steering atan(L kappa)).
TEST(Trajectory, ReplannedWindowStartsAtOurSpeedAndNeverExceedsTheProfile) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.4, 300.0);
  const Trajectory t = makeTrajectory(p, SpeedProfile::constant(10.0), truck, {}, 20.0, 18);
  std::vector<State> z(200);
  std::vector<Input> u(200);
  replannedWindow(t, 12.0, 4.0, 1.0, z, u);
  double s = 12.0;
  for (int i = 0; i < 200; ++i) {
    const double v = std::min(10.0, 4.0 + 1.0 * i * t.dt_s);
    EXPECT_NEAR(z[i][kVx], v, 1e-12) << i;
    EXPECT_NEAR(z[i][kX], s * std::cos(0.4), 1e-9) << i;
    EXPECT_NEAR(z[i][kY], s * std::sin(0.4), 1e-9) << i;
    EXPECT_NEAR(z[i][kPsi], 0.4, 1e-12);
    EXPECT_NEAR(z[i][kYawRate], 0.0, 1e-12);
    if (i + 1 < 200) {
      EXPECT_NEAR(u[i][kAccel], (std::min(10.0, 4.0 + (i + 1) * t.dt_s) - v) / t.dt_s, 1e-9);
    }
    s += v * t.dt_s;
  }
  // From standstill: the first waypoints stay where we are, then it moves off.
  replannedWindow(t, 12.0, 0.0, 1.0, z, u);
  EXPECT_EQ(z[0][kVx], 0.0);
  EXPECT_NEAR(z[1][kX], z[0][kX], 1e-12);
  EXPECT_GT(z[10][kX], z[1][kX]);
  // In the turn's arc the yaw rate is v kappa and the steering atan(L kappa) at our speed.
  TurnSpec spec;
  const Path turn = makeTurn(spec);
  const Trajectory tt = makeTrajectory(turn, SpeedProfile::constant(10.0), truck, {}, 40.0, 18);
  const double s_mid = 0.5 * (turn.manoeuvreBegin() + turn.manoeuvreEnd());
  replannedWindow(tt, s_mid, 5.0, 0.0, z, u);
  const PathPoint q = turn.at(s_mid);
  EXPECT_NEAR(z[0][kYawRate], 5.0 * q.curvature_1pm, 1e-12);
  EXPECT_NEAR(u[0][kSteer], std::atan(truck.chassis.wheelbase() * q.curvature_1pm), 1e-12);
  EXPECT_NEAR(z[0][kPsi], q.heading_rad, 1e-12);
}

}  // namespace
}  // namespace truckmpc::reference
