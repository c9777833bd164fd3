// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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

}  // namespace
}  // namespace truckmpc::reference
