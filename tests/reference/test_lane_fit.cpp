// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The lane fit (issue 11 item 2) and the lane error against the map (item 3), against
// independent truth: closed-form offsets from straight and circular maps, maps built by
// integrating a known curvature profile, finite differences of the fitted curvature.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "truckmpc/common/data_path.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/lane_fit.hpp"

namespace truckmpc::reference {
namespace {

using V2 = Eigen::Vector2d;

// A map by integrating heading' = kappa(s) from the origin (midpoint rule at 1 mm), sampled
// every `spacing` m, with seeded Gaussian noise per coordinate; `truth` gets the exact points.
RoadCsv integratedMap(const std::function<double(double)>& kappa, double length, double spacing,
                      double noise_m, unsigned seed, std::vector<V2>* truth = nullptr) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m > 0.0 ? noise_m : 1.0);
  RoadCsv raw;
  raw.file = "synthetic.csv";
  double x = 0.0, y = 0.0, th = 0.0, next = 0.0;
  constexpr double ds = 1e-3;
  const int steps = static_cast<int>(std::round(length / ds));
  for (int i = 0; i <= steps; ++i) {
    const double s = i * ds;
    if (s >= next - 1e-9) {
      const double nx = noise_m > 0.0 ? noise(rng) : 0.0;
      const double ny = noise_m > 0.0 ? noise(rng) : 0.0;
      raw.x_m.push_back(x + nx);
      raw.y_m.push_back(y + ny);
      raw.line.push_back(static_cast<int>(raw.x_m.size()) + 1);
      if (truth) truth->push_back({x, y});
      next += spacing;
    }
    const double thm = th + 0.5 * ds * kappa(s);
    x += ds * std::cos(thm);
    y += ds * std::sin(thm);
    th += ds * kappa(s + 0.5 * ds);
  }
  return raw;
}

// The truck's limits: kappa_max = 0.9 tan(0.7) / 6.25 m, rate at 13.89 m/s and 3 rad/s.
LaneFitOptions truckOptions() {
  LaneFitOptions o;
  o.kappa_max_1pm = 0.9 * std::tan(0.7) / 6.25;
  o.kappa_rate_max_1pm2 = 0.9 * 3.0 / (6.25 * 13.89);
  return o;
}

TEST(Polyline, ProjectionOfStraightAndCircleClosedForm) {
  const Polyline line({{0, 0}, {10, 0}, {20, 0}});
  const PolylineProjection a = line.project({12.5, 0.3});
  EXPECT_NEAR(a.s_m, 12.5, 1e-12);
  EXPECT_NEAR(a.offset_m, 0.3, 1e-12);
  EXPECT_NEAR(line.project({5, -1.25}).offset_m, -1.25, 1e-12);
  // Beyond the end: across the extended last segment.
  EXPECT_NEAR(line.project({25, 0.4}).offset_m, 0.4, 1e-12);
  EXPECT_NEAR(line.project({25, 0.4}).s_m, 25.0, 1e-12);

  // A counter-clockwise circle of radius 50 m at 0.5 m chords: a point at radius r is
  // (50 - r) to the left, up to the chord's sagitta 0.5^2 / (8 50) = 6.25e-4 m.
  std::vector<V2> circle;
  for (int i = 0; i <= 600; ++i) {
    const double th = i * 0.5 / 50.0;
    circle.push_back({50 * std::sin(th), 50 - 50 * std::cos(th)});
  }
  const Polyline arc(circle);
  for (double r : {49.0, 49.8, 50.0, 50.3, 52.0}) {
    const double th = 1.234;
    const PolylineProjection q = arc.project({r * std::sin(th), 50 - r * std::cos(th)});
    EXPECT_NEAR(q.offset_m, 50.0 - r, 7e-4) << r;
    // The foot on a chord shifts along it by up to |offset| x half the chord angle (0.005).
    EXPECT_NEAR(q.s_m, 50.0 * th, 3e-4 + 0.005 * std::abs(50.0 - r)) << r;
  }
}

TEST(LaneErrors, KnownOffsetFromStraightAndCircularMaps) {
  const Polyline line({{0, 0}, {100, 0}});
  std::vector<V2> truck;
  for (int i = 0; i <= 100; ++i) truck.push_back({i * 0.9, -0.17});
  LaneErrorStats e = laneErrors(line, truck);
  EXPECT_NEAR(e.mean_m, 0.17, 1e-12);
  EXPECT_NEAR(e.max_m, 0.17, 1e-12);
  EXPECT_EQ(e.samples, 101);

  // A closed loop of radius 30 m, 0.25 m chords (sagitta 2.6e-4 m); the truck on radius
  // 30.12 m for half the lap and 29.95 m for the other half: mean (0.12 + 0.05) / 2, max 0.12.
  std::vector<V2> circle;
  for (int i = 0; i < 754; ++i) {
    const double th = 2.0 * kPi * i / 754.0;
    circle.push_back({30 * std::cos(th), 30 * std::sin(th)});
  }
  circle.push_back(circle.front());
  truck.clear();
  for (int i = 0; i < 200; ++i) {
    const double th = 0.01 + i * 6.2 / 200.0;
    const double r = i < 100 ? 30.12 : 29.95;
    truck.push_back({r * std::cos(th), r * std::sin(th)});
  }
  e = laneErrors(Polyline(circle), truck);
  EXPECT_NEAR(e.mean_m, 0.085, 3e-4);
  EXPECT_NEAR(e.max_m, 0.12, 3e-4);
  EXPECT_NEAR(e.max_drivable_m, 0.12, 3e-4);  // nothing excluded
}

// The drivable max leaves out the points whose projection falls in an excluded interval: a
// truck 0.17 m off a straight map, 0.6 m off between x = 40 and 50 m.
TEST(LaneErrors, DrivableMaxLeavesOutTheExcludedSections) {
  const Polyline line({{0, 0}, {100, 0}});
  std::vector<V2> truck;
  for (int i = 0; i <= 100; ++i)
    truck.push_back({i * 0.9, i * 0.9 >= 40 && i * 0.9 <= 50 ? 0.6 : -0.17});
  const std::vector<MapInterval> undrivable = {{39.0, 51.0}};
  const LaneErrorStats e = laneErrors(line, truck, undrivable);
  EXPECT_NEAR(e.max_m, 0.6, 1e-12);
  EXPECT_NEAR(e.max_drivable_m, 0.17, 1e-12);
  const std::vector<MapInterval> elsewhere = {{60.0, 70.0}};
  EXPECT_NEAR(laneErrors(line, truck, elsewhere).max_drivable_m, 0.6, 1e-12);
}

// A clothoid (0 -> 1/40 m over 60 m), an arc of radius 40 m, a clothoid back to straight: within
// the truck's limits. The map points are 2 m apart with 15 mm noise.
TEST(LaneFit, NoisyClothoidMapWithinToleranceC2AndBounded) {
  const auto kappa = [](double s) {
    if (s < 50.0) return 0.0;
    if (s < 110.0) return (s - 50.0) / 60.0 / 40.0;
    if (s < 170.0) return 1.0 / 40.0;
    if (s < 230.0) return (230.0 - s) / 60.0 / 40.0;
    return 0.0;
  };
  std::vector<V2> truth;
  const RoadCsv raw = integratedMap(kappa, 300.0, 2.0, 0.015, 7, &truth);
  LaneFitOptions o = truckOptions();
  o.noise_std_m = 0.015;
  const LaneFit fit = fitLane(raw, o);
  EXPECT_TRUE(fit.undrivable.empty());
  EXPECT_EQ(fit.qp_failures, 0);
  // Within the band of the (noisy) map everywhere, measured on the final spline every 0.25 m.
  EXPECT_LE(fit.deviation_max_m, o.tolerance_m);
  // ... and close to the truth (the band is around noisy points).
  const Polyline truth_line(truth);
  std::vector<V2> ref;
  for (const PathPoint& p : fit.road.path.sample(0.5)) ref.push_back({p.x_m, p.y_m});
  EXPECT_LE(laneErrors(truth_line, ref).max_m, o.tolerance_m + 3 * 0.015);

  // C^2: curvature continuous at every knot (finite differences across each join), bounded,
  // and not chasing the noise: its error to the true curvature is far below the noise's
  // curvature (15 mm over 2 m chords: about 0.015 sqrt(6) / 4 ~ 0.01 1/m).
  const Path& path = fit.road.path;
  const auto& knots = path.pieceStarts();
  double jump = 0.0;
  for (std::size_t k = 1; k + 1 < knots.size(); ++k) {
    jump = std::max(jump, std::abs(path.at(knots[k] + 1e-7).curvature_1pm -
                                   path.at(knots[k] - 1e-7).curvature_1pm));
  }
  EXPECT_LT(jump, 1e-4);
  EXPECT_LE(fit.max_curvature_1pm, o.kappa_max_1pm * 1.01);
  double rms = 0.0;
  int n = 0;
  for (double s = 5.0; s < path.length() - 5.0; s += 0.5) {
    const double e = path.at(s).curvature_1pm - kappa(s);
    rms += e * e;
    ++n;
  }
  EXPECT_LT(std::sqrt(rms / n), 2e-3);
}

// A 90 degree corner of radius 6 m: tighter than the truck (kappa_max = 0.121 1/m, radius
// 8.3 m). The section is reported; elsewhere the reference stays in the band.
TEST(LaneFit, CornerTighterThanTheTruckIsReportedAndLeastDeviation) {
  const double arc_begin = 80.0, arc_len = 6.0 * kPi / 2.0;
  const auto kappa = [&](double s) {
    return s >= arc_begin && s < arc_begin + arc_len ? 1.0 / 6.0 : 0.0;
  };
  const RoadCsv raw = integratedMap(kappa, 2 * arc_begin + arc_len, 1.0, 0.0, 1);
  for (const bool minimax : {false, true}) {
    LaneFitOptions o = truckOptions();
    o.minimax_undrivable = minimax;
    const LaneFit fit = fitLane(raw, o);
    ASSERT_EQ(fit.undrivable.size(), 1u) << minimax;
    const UndrivableSection& sec = fit.undrivable[0];
    EXPECT_LT(sec.s_begin_m, arc_begin + arc_len / 2);
    EXPECT_GT(sec.s_end_m, arc_begin + arc_len / 2);
    EXPECT_NEAR(sec.map_curvature_1pm, 1.0 / 6.0, 0.02);
    // A radius-8.3 m arc tangent to both legs is (8.3 - 6)(sqrt 2 - 1) = 0.95 m inside the
    // corner's apex; the least-deviation path shares that between apex and legs: less, but more
    // than the tolerance.
    EXPECT_GT(sec.deviation_max_m, 0.2);
    EXPECT_LT(sec.deviation_max_m, 0.96);
    // kappa_max holds at the stations (three-point curvature); the interpolating spline between
    // them rings where the rate-limited curvature profile has kinks: by a few per cent for the
    // least-squares path, more for the minimax one (its curvature is bang-bang between the
    // limits), still below the truck's own limit tan(delta_max) / L = kappa_max / 0.9.
    EXPECT_LE(fit.max_curvature_1pm, minimax ? o.kappa_max_1pm / 0.9 : o.kappa_max_1pm * 1.05);
    EXPECT_LE(fit.deviation_max_drivable_m, o.tolerance_m);
    const std::string line = describeUndrivable("corner.csv", sec, o);
    EXPECT_NE(line.find("corner.csv"), std::string::npos);
    EXPECT_NE(line.find("not drivable"), std::string::npos);
    EXPECT_NE(line.find("0.1213"), std::string::npos) << line;
  }
}

// The two least-deviation objectives on the undrivable 6 m corner, each against the other's
// optimum: the minimax path (the default) has the smaller largest excess over the band, the
// least-squares path the smaller sum of squared excesses (both sampled every 0.25 m along the
// reference over the section, projected on the map). Neither figure is known in closed form;
// each optimisation must win on its own criterion, or it did not optimise it.
TEST(LaneFit, UndrivableCornerMinimaxAndLeastSquaresEachWinOnTheirCriterion) {
  const double arc_begin = 80.0, arc_len = 6.0 * kPi / 2.0;
  const auto kappa = [&](double s) {
    return s >= arc_begin && s < arc_begin + arc_len ? 1.0 / 6.0 : 0.0;
  };
  const RoadCsv raw = integratedMap(kappa, 2 * arc_begin + arc_len, 1.0, 0.0, 1);
  LaneFitOptions o = truckOptions();
  struct Excess {
    double max = 0.0, sum_sq = 0.0;
  };
  auto excess = [&](const LaneFit& fit) {
    Excess e;
    const Path& path = fit.road.path;
    for (double s = 0.0; s <= path.length(); s += 0.25) {
      const PathPoint p = path.at(s);
      const double dev = std::abs(fit.map.project({p.x_m, p.y_m}).offset_m);
      const double x = std::max(0.0, dev - o.tolerance_m);
      e.max = std::max(e.max, x);
      e.sum_sq += x * x;
    }
    return e;
  };
  const LaneFit minimax = fitLane(raw, o);
  o.minimax_undrivable = false;
  const LaneFit squares = fitLane(raw, o);
  ASSERT_EQ(minimax.undrivable.size(), 1u);
  ASSERT_EQ(squares.undrivable.size(), 1u);
  const Excess a = excess(minimax), b = excess(squares);
  EXPECT_LT(a.max, b.max) << a.max << " " << b.max;
  EXPECT_LT(b.sum_sq, a.sum_sq) << b.sum_sq << " " << a.sum_sq;
  EXPECT_LE(minimax.deviation_max_drivable_m, o.tolerance_m);
}

// The shipped real roads (measured maps, noise 0.05 m, the suite's options): wherever drivable,
// the reference keeps within the tolerance of the map also between the stations, measured every
// 0.1 m here (the fit checks every 0.25 m). The first fit left it by up to 1 mm on Hhr and Munich
// (the spline between stations); the band is narrowed there and refitted.
TEST(LaneFit, ShippedRoadsStayWithinTheToleranceBetweenStations) {
  for (const char* f :
       {"Norisring_centre.csv", "DEU_Muc_urban_centre.csv", "DEU_Hhr_racetrack_centre.csv"}) {
    const RoadCsv raw = readRoadCsv(dataPath(std::string("data/roads/") + f));
    LaneFitOptions o = truckOptions();
    o.noise_std_m = 0.05;
    const LaneFit fit = fitLane(raw, o);
    double worst = 0.0;
    int hint = -1;
    for (const PathPoint& p : fit.road.path.sample(0.1)) {
      const PolylineProjection m = fit.map.project(V2(p.x_m, p.y_m), hint, 30.0);
      hint = m.segment;
      bool inside = false;
      for (const UndrivableSection& sec : fit.undrivable) {
        inside = inside || sec.excludes(m.s_m);
      }
      if (!inside) worst = std::max(worst, std::abs(m.offset_m));
    }
    EXPECT_LE(worst, o.tolerance_m) << f;
    EXPECT_LE(fit.deviation_max_drivable_m, o.tolerance_m) << f;
  }
}

}  // namespace
}  // namespace truckmpc::reference
