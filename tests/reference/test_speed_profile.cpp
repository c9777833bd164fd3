// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "truckmpc/common/data_path.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/road.hpp"
#include "truckmpc/reference/scenarios.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::reference {
namespace {

// Peak |a|, |jerk| and a_lat of a sampled trajectory (jerk by differences of a over T_s).
struct Peaks {
  double a = 0.0, jerk = 0.0, a_lat = 0.0;
};
Peaks peaks(const Trajectory& t) {
  Peaks p;
  for (int i = 0; i < t.size(); ++i) {
    p.a = std::max(p.a, std::abs(t.u[i][kAccel]));
    p.a_lat = std::max(p.a_lat, t.z[i][kVx] * t.z[i][kVx] * std::abs(t.curvature_1pm[i]));
    if (i + 1 < t.size()) {
      p.jerk = std::max(p.jerk, std::abs(t.u[i + 1][kAccel] - t.u[i][kAccel]) / t.dt_s);
    }
  }
  return p;
}

TEST(SpeedProfile, ConstantIsConstant) {
  const SpeedProfile p = SpeedProfile::constant(10.0);
  for (double s : {-5.0, 0.0, 100.0}) {
    EXPECT_EQ(p.speed(s), 10.0);
    EXPECT_EQ(p.acceleration(s), 0.0);
  }
  EXPECT_THROW(SpeedProfile::constant(0.0), std::invalid_argument);
}

TEST(SpeedProfile, SCurveDistanceMatchesEquations44To46) {
  // 10 -> 6 m/s, a = 0.7, J = 0.5: T_a = a/J, T_v = (dv - a^2/J)/a; the S-curve is point-
  // symmetric, so the mean speed is (v0 + v1)/2.
  const double a = 0.7, j = 0.5, ta = a / j, tv = (4.0 - a * a / j) / a;
  EXPECT_NEAR(speedChangeDistance(10.0, 6.0, a, j), 8.0 * (2.0 * ta + tv), 1e-9);
  EXPECT_NEAR(speedChangeDistance(6.0, 10.0, a, j), 8.0 * (2.0 * ta + tv), 1e-9);
  // Small change: no plateau, peak sqrt(dv J).
  EXPECT_NEAR(speedChangeDistance(10.0, 9.8, a, j), 9.9 * 2.0 * std::sqrt(0.2 / j), 1e-9);
}

TEST(SpeedProfile, TurnProfileStaysWithinLimitsAndReaches6mpsAtCurveEntry) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeTurn({});
  const CurveSpeedSpec spec;  // 10 -> 6 m/s, 0.7 m/s^2, 0.5 m/s^3
  const SpeedProfile v = curveSpeedProfile(p, spec);
  const Trajectory t = makeTrajectory(p, v, truck, {}, 40.0, 18);
  const Peaks pk = peaks(t);
  std::printf(
      "[figure] turn profile: peak |a| %.4f m/s^2, peak |jerk| %.4f m/s^3, peak a_lat "
      "%.4f m/s^2\n",
      pk.a, pk.jerk, pk.a_lat);
  EXPECT_LE(pk.a, spec.a_max_mps2 + 1e-9);
  // The samples run on the Euler clock s_{i+1} = s_i + v_i T_s, which differs from the profile's
  // own time by O(a T_s / v) ~ 0.6 %: allow 2 % on the sampled jerk.
  EXPECT_LE(pk.jerk, spec.jerk_max_mps3 * 1.02);
  EXPECT_LE(pk.a_lat, 2.0);
  ASSERT_GT(t.manoeuvre_begin, 0);
  EXPECT_NEAR(v.speed(p.manoeuvreBegin()), 6.0, 1e-12);
  for (int i = t.manoeuvre_begin; i < t.manoeuvre_end; ++i) EXPECT_NEAR(t.z[i][kVx], 6.0, 1e-9);
  EXPECT_GT(t.z[t.manoeuvre_begin - 1][kVx], 6.0);  // still slowing down just before
  EXPECT_LT(t.z[t.manoeuvre_begin - 1][kVx], 6.01);
  EXPECT_NEAR(t.z[0][kVx], 10.0, 1e-12);
  EXPECT_NEAR(t.z.back()[kVx], 10.0, 1e-9);  // and back to cruise speed after the exit
  // Starts slowing down 2 T_a + T_v before the curve (figure 4.4).
  CurveSpeedSpec short_approach = spec;
  short_approach.curve_begin_m = 20.0;
  short_approach.curve_end_m = 40.0;
  EXPECT_THROW(curveSpeedProfile(short_approach), std::invalid_argument);
}

TEST(SpeedProfile, RoadProfileRespectsLateralLongitudinalAndJerkLimits) {
  const auto truck = vehicle::loadDefaultTruck();
  for (const char* f :
       {"Norisring_centre.csv", "DEU_Muc_urban_centre.csv", "DEU_Hhr_racetrack_centre.csv"}) {
    const Path p = loadRoadCsv(dataPath(std::string("data/roads/") + f));
    RoadSpeedSpec spec;
    const SpeedProfile v = roadSpeedProfile(p, spec);
    // On the profile's own grid: the lateral cap and the limits.
    double a_lat = 0.0;
    for (std::size_t k = 0; k < v.knotS().size(); ++k) {
      const double vk = v.knotV()[k];
      a_lat = std::max(a_lat, vk * vk * std::abs(p.at(v.knotS()[k]).curvature_1pm));
      EXPECT_LE(vk, spec.speed_limit_mps + 1e-9);
    }
    const double duration = 0.95 * p.length() / spec.speed_limit_mps * 1.5;
    const Trajectory t = makeTrajectory(p, v, truck, {}, duration, 0);
    const Peaks pk = peaks(t);
    std::printf(
        "[figure] %s road profile: peak a_lat %.3f (grid %.3f), |a| %.3f, |jerk| %.3f, "
        "min v %.2f m/s\n",
        f, pk.a_lat, a_lat, pk.a, pk.jerk, *std::min_element(v.knotV().begin(), v.knotV().end()));
    EXPECT_LE(a_lat, spec.lateral_accel_max_mps2 * (1.0 + 1e-9)) << f;
    EXPECT_LE(pk.a_lat, spec.lateral_accel_max_mps2 * 1.002) << f;  // between grid points
    EXPECT_LE(pk.a, spec.accel_max_mps2 + 1e-9) << f;
    EXPECT_LE(pk.jerk, spec.jerk_max_mps3 * 1.05) << f;
  }
}

// The S-curve from rest in closed form (thesis eq. 4.4-4.6 with v0 = 0): jerk J for T_a = a/J,
// a for T_v = (v1 - a^2/J)/a, -J for T_a, then v1. Returns (s, v) at time t.
std::pair<double, double> launchClosedForm(double t, double v1, double a, double J) {
  const double ta = a / J, tv = (v1 - a * ta) / a;
  const double v_a = 0.5 * J * ta * ta, s_a = J * ta * ta * ta / 6.0;
  if (t <= ta) return {J * t * t * t / 6.0, 0.5 * J * t * t};
  if (t <= ta + tv) {
    const double u = t - ta;
    return {s_a + v_a * u + 0.5 * a * u * u, v_a + a * u};
  }
  const double s_b = s_a + v_a * tv + 0.5 * a * tv * tv, v_b = v_a + a * tv;
  const double u = std::min(t - ta - tv, ta);
  const double s_c = s_b + v_b * u + 0.5 * a * u * u - J * u * u * u / 6.0;
  const double v_c = v_b + a * u - 0.5 * J * u * u;
  return {s_c + v1 * std::max(0.0, t - 2.0 * ta - tv), v_c};
}

TEST(SpeedProfile, StandstillStartFollowsTheSCurveInTime) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.0, 400.0);
  RoadSpeedSpec spec;
  spec.speed_limit_mps = 10.0;
  spec.accel_max_mps2 = 1.0;
  spec.decel_max_mps2 = 1.0;
  spec.jerk_max_mps3 = 0.5;
  spec.start_speed_mps = 0.0;
  const SpeedProfile v = roadSpeedProfile(p, spec);
  EXPECT_TRUE(v.hasStandstill());
  EXPECT_EQ(v.speed(0.0), 0.0);
  const Trajectory t = makeTrajectory(p, v, truck, {}, 20.0, 0);
  double worst_v = 0.0, worst_s = 0.0, t_reach = -1.0;
  for (int i = 0; i < t.size(); ++i) {
    const auto [s_cf, v_cf] = launchClosedForm(t.time_s[i], 10.0, 1.0, 0.5);
    worst_v = std::max(worst_v, std::abs(t.z[i][kVx] - v_cf));
    worst_s = std::max(worst_s, std::abs(t.s_m[i] - s_cf));
    if (t_reach < 0.0 && t.z[i][kVx] >= 10.0 - 1e-6) t_reach = t.time_s[i];
    EXPECT_GE(t.z[i][kVx], 0.0);
    EXPECT_LE(std::abs(t.u[i][kAccel]), 1.0 + 1e-9);
  }
  std::printf(
      "[figure] standstill start: reference at 10 m/s after %.2f s (closed form 12 s), "
      "|v - v_cf| <= %.2e m/s, |s - s_cf| <= %.2e m\n",
      t_reach, worst_v, worst_s);
  // Timed exactly (constant jerk between the knots); v linear in s between knots 0.01 s apart
  // errs by <= J dt^2 / 8 = 6.3e-6 m/s.
  EXPECT_LT(worst_v, 1e-5);
  EXPECT_LT(worst_s, 1e-4);
  EXPECT_NEAR(t_reach, 12.0, 0.05 + 1e-9);  // 10/a + a/J, within one step
}

TEST(SpeedProfile, StopAtTheEndAndAtAStopLine) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.0, 300.0);
  for (double stop : {300.0, 180.0}) {
    RoadSpeedSpec spec;
    spec.speed_limit_mps = 10.0;
    spec.stop_s_m = stop;
    const SpeedProfile v = roadSpeedProfile(p, spec);
    const Trajectory t = makeTrajectory(p, v, truck, {}, 60.0, 0);
    // The reference comes to rest exactly at the stop and stays there, never backwards.
    EXPECT_NEAR(t.s_m.back(), stop, 1e-6) << stop;
    EXPECT_EQ(t.z.back()[kVx], 0.0) << stop;
    for (int i = 0; i + 1 < t.size(); ++i) {
      EXPECT_GE(t.s_m[i + 1], t.s_m[i]) << stop;
      EXPECT_LE(std::abs(t.u[i][kAccel]), spec.decel_max_mps2 + 1e-9) << stop;
    }
    // The slow-down is the S-curve 10 -> 0: it starts speedChangeDistance before the stop.
    const double d = speedChangeDistance(10.0, 0.0, spec.decel_max_mps2, spec.jerk_max_mps3);
    EXPECT_NEAR(v.speed(stop - d - 0.5), 10.0, 1e-9) << stop;
    EXPECT_LT(v.speed(stop - d + 1.0), 10.0) << stop;
    const Peaks pk = peaks(t);
    EXPECT_LE(pk.jerk, spec.jerk_max_mps3 * 1.05) << stop;
  }
}

TEST(SpeedProfile, AdvanceIsExactForConstantAcceleration) {
  // v^2 = 2 a s from rest: after t, s = a t^2 / 2, whatever the knot spacing.
  const double a = 0.8;
  std::vector<double> s, v, acc;
  for (double x : {0.0, 0.3, 2.0, 7.0, 50.0}) {
    s.push_back(x);
    v.push_back(std::sqrt(2.0 * a * x));
    acc.push_back(a);
  }
  const SpeedProfile prof(s, v, acc);
  double x = 0.0;
  for (int i = 1; i <= 100; ++i) {
    x = prof.advance(x, 0.1);
    const double t = 0.1 * i;
    EXPECT_NEAR(x, std::min(50.0, 0.5 * a * t * t), 1e-9) << t;
    if (0.5 * a * t * t > 50.0) break;
  }
}

TEST(SpeedProfile, RoadProfileKeepsItsTimingWithoutAStandstill) {
  // Profiles without a standstill keep eq. 4.3 (the thesis' reproduction): s_{i+1} = s_i + v_i T.
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.0, 300.0);
  RoadSpeedSpec spec;
  spec.start_speed_mps = 3.0;
  const SpeedProfile v = roadSpeedProfile(p, spec);
  EXPECT_FALSE(v.hasStandstill());
  const Trajectory t = makeTrajectory(p, v, truck, {}, 10.0, 0);
  for (int i = 0; i + 1 < t.size(); ++i) {
    EXPECT_DOUBLE_EQ(t.s_m[i + 1], t.s_m[i] + t.z[i][kVx] * t.dt_s);
  }
}

// Issue 11: from 0.1 m/s the road profile took 33 s to reach 5 m/s (step 3's window, a
// distance, kept the speed eroded at walking pace). A start below min_speed_mps is now the
// S-curve in time: jerk 0.5 for 2 s (to 1.1 m/s), then 1 m/s^2: 5 m/s at 2 + 3.9 = 5.9 s.
TEST(SpeedProfile, SlowStartReaches5mpsAsTheSCurveAllowsNotIn33s) {
  const auto truck = vehicle::loadDefaultTruck();
  const Path p = makeStraight(0.0, 0.0, 0.0, 400.0);
  RoadSpeedSpec spec;
  spec.speed_limit_mps = 10.0;
  spec.start_speed_mps = 0.1;
  const SpeedProfile v = roadSpeedProfile(p, spec);
  const Trajectory t = makeTrajectory(p, v, truck, {}, 40.0, 0);
  double t5 = INFINITY;
  for (int i = 0; i < t.size(); ++i) {
    if (t.z[i][kVx] >= 5.0) {
      t5 = t.time_s[i];
      break;
    }
  }
  std::printf("[figure] start at 0.1 m/s: 5 m/s after %.2f s (S-curve 5.9 s)\n", t5);
  EXPECT_NEAR(t.z[0][kVx], 0.1, 1e-12);
  // Eq. 4.3's clock runs O(a T_s / v) off the profile's time at low speed: within 0.2 s.
  EXPECT_NEAR(t5, 5.9, 0.2);
}

}  // namespace
}  // namespace truckmpc::reference
