// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "truckmpc/common/data_path.hpp"
#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/road.hpp"
#include "truckmpc/reference/speed_profile.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::reference {
namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A closed circle of radius r, unevenly spaced (1.5 to 3.5 m), optionally with seeded noise.
std::string circleCsv(const std::string& name, double r, double noise_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(1.5 / r, 3.5 / r);
  std::normal_distribution<double> noise(0.0, noise_m);
  std::string text = "x_m,y_m\n";
  char buf[96];
  double first_x = 0.0, first_y = 0.0;
  for (double th = 0.0; th < 2.0 * kPi - 3.5 / r; th += step(rng)) {
    const double x = r * std::cos(th) + (noise_m > 0 ? noise(rng) : 0.0);
    const double y = r * std::sin(th) + (noise_m > 0 ? noise(rng) : 0.0);
    if (th == 0.0) first_x = x, first_y = y;
    std::snprintf(buf, sizeof buf, "%.9f,%.9f\n", x, y);
    text += buf;
  }
  std::snprintf(buf, sizeof buf, "%.9f,%.9f\n", first_x, first_y);  // closed: last = first
  return writeFile(name, text + buf);
}

double maxRelativeCurvatureError(const Path& p, double r) {
  double worst = 0.0;
  for (double s = 0.0; s <= p.length(); s += 0.25) {
    worst = std::max(worst, std::abs(p.at(s).curvature_1pm * r - 1.0));
  }
  return worst;
}

constexpr double kR = 40.0;

TEST(RoadCsv, CircleOfExactPointsGivesCurvatureWithinOnePercent) {
  const Road road = loadRoad(circleCsv("circle_exact.csv", kR, 0.0, 1));
  EXPECT_TRUE(road.path.closed());
  EXPECT_NEAR(road.path.length(), 2.0 * kPi * kR, 0.01 * 2.0 * kPi * kR);
  const double err = maxRelativeCurvatureError(road.path, kR);
  std::printf("[figure] exact circle R=%.0f: max |kappa R - 1| = %.3e\n", kR, err);
  EXPECT_LT(err, 0.01);
  // Interpolating (sigma = 0) works too.
  CsvRoadOptions interp;
  interp.noise_std_m = 0.0;
  const Path exact = loadRoadCsv(circleCsv("circle_exact0.csv", kR, 0.0, 1), interp);
  EXPECT_LT(maxRelativeCurvatureError(exact, kR), 0.01);
}

TEST(RoadCsv, CircleWithFiveCentimetreNoiseGivesCurvatureWithinFivePercent) {
  for (unsigned seed : {11u, 12u, 13u}) {
    const Road road = loadRoad(circleCsv("circle_noisy.csv", kR, 0.05, seed));
    const double err = maxRelativeCurvatureError(road.path, kR);
    std::printf(
        "[figure] noisy circle R=%.0f sigma=5cm seed %u: max |kappa R - 1| = %.3e, "
        "residual %.3f m\n",
        kR, seed, err, road.residual_rms_m);
    EXPECT_LT(err, 0.05) << seed;
  }
}

TEST(RoadCsv, SteeringOnACircleIsAtanOfWheelbaseOverRadius) {
  const auto truck = vehicle::loadDefaultTruck();
  CsvRoadOptions interp;
  interp.noise_std_m = 0.0;
  const Path p = loadRoadCsv(circleCsv("circle_delta.csv", kR, 0.0, 2), interp);
  const Trajectory t = makeTrajectory(p, SpeedProfile::constant(8.0), truck, {}, 20.0, 0);
  const double expected = std::atan(truck.chassis.wheelbase() / kR);
  for (int i = 0; i < t.size(); ++i) EXPECT_NEAR(t.u[i][kSteer], expected, 0.01 * expected) << i;
}

void expectErrorNaming(const std::string& text, const std::string& what) {
  const std::string file = writeFile("bad.csv", text);
  try {
    readRoadCsv(file);
    FAIL() << "no error for " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

TEST(RoadCsv, BadFilesGiveAnErrorNamingTheLine) {
  expectErrorNaming("x_m,y_m\n1,2\n", ":2: needs at least two points");
  expectErrorNaming("x_m,y_m\n", "needs at least two points");
  expectErrorNaming("x_m,y_m\n0,0\n1,0\nnan,3\n", ":4: column 'x_m' = 'nan' is not finite");
  expectErrorNaming("x_m,y_m\n0,0\n1,0\n1,0\n", ":4: point repeats the one on line 3");
  expectErrorNaming("x_m,y_m\n0,0\n1\n", ":3: expected 2 columns, found 1");
  expectErrorNaming("x_m,z\n0,0\n1,1\n", ":1: header has no column y_m");
  expectErrorNaming("x_m,y_m\n0,0\n1,abc\n", ":3: column 'y_m' = 'abc' is not a number");
  expectErrorNaming("x_m,y_m,v_mps\n0,0,5\n1,0,\n", ":3: column 'v_mps' is empty");
  EXPECT_THROW(readRoadCsv("/nonexistent/road.csv"), std::invalid_argument);
}

TEST(RoadCsv, OptionalColumnsAreRead) {
  const std::string file =
      writeFile("cols.csv", "# comment\nx_m,y_m,v_mps,psi_rad\n0,0,5,0\n10,0,6,0\n20,1,7,0.1\n");
  const Road road = loadRoad(file);
  ASSERT_EQ(road.v_mps.size(), 3u);
  EXPECT_EQ(road.v_mps[2], 7.0);
  ASSERT_EQ(road.point_s_m.size(), 3u);
  EXPECT_EQ(road.point_s_m[0], 0.0);
  EXPECT_NEAR(road.point_s_m[2], road.path.length(), 1e-9);
}

struct ShippedRoad {
  const char* file;
  double length_m;   // data/roads/README.md
  double max_kappa;  // data/roads/README.md (10 m chord estimate)
  bool closed;
};

TEST(RoadCsv, EveryShippedRoadLoadsWithCurvatureComparableToTheReadme) {
  for (const ShippedRoad& r : {ShippedRoad{"Norisring_centre.csv", 2296, 0.10, true},
                               ShippedRoad{"DEU_Muc_urban_centre.csv", 776, 0.14, false},
                               ShippedRoad{"DEU_Hhr_racetrack_centre.csv", 4571, 0.11, false}}) {
    const Road road = loadRoad(dataPath(std::string("data/roads/") + r.file));
    const Path& p = road.path;
    double kmax = 0.0, step = 0.0;
    PathPoint prev = p.at(0.0);
    for (double s = 0.1; s <= p.length(); s += 0.1) {
      const PathPoint q = p.at(s);
      ASSERT_TRUE(std::isfinite(q.x_m) && std::isfinite(q.heading_rad) &&
                  std::isfinite(q.curvature_1pm));
      kmax = std::max(kmax, std::abs(q.curvature_1pm));
      step = std::max(step, std::abs(q.heading_rad - prev.heading_rad));
      prev = q;
    }
    std::printf("[figure] %s: length %.1f m, max |kappa| %.4f 1/m, residual rms %.3f m\n", r.file,
                p.length(), kmax, road.residual_rms_m);
    EXPECT_EQ(p.closed(), r.closed) << r.file;
    EXPECT_NEAR(p.length(), r.length_m, 0.02 * r.length_m) << r.file;
    // Smoothing takes the 10 m-chord peaks down somewhat, never far; a 0.1 m step never turns
    // the heading by more than 0.1 m times the largest curvature.
    EXPECT_GT(kmax, 0.5 * r.max_kappa) << r.file;
    EXPECT_LT(kmax, 1.5 * r.max_kappa) << r.file;
    EXPECT_LT(step, 0.1 * kmax * 1.01) << r.file;
    if (r.closed) {
      const PathPoint a = p.at(0.0), b = p.at(p.length());
      EXPECT_LT(std::hypot(a.x_m - b.x_m, a.y_m - b.y_m), 0.05) << r.file;
      EXPECT_NEAR(std::abs(b.heading_rad - a.heading_rad), 2.0 * kPi, 0.01) << r.file;
    }
  }
}

}  // namespace
}  // namespace truckmpc::reference
