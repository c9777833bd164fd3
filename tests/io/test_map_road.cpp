// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Map roads through the loader and the command line (issue 11 items 2 and 3): an undrivable
// corner reported in one line and followed, a loop tighter than the truck can steer refused
// with exit code 2, the removed smoothing key rejected, and the lane error against the map.

#include <gtest/gtest.h>

#include "support/cli_runner.hpp"
#include "support/temp_dir.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "truckmpc/common/types.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace {

namespace fs = std::filesystem;
using truckmpc::kPi;
using truckmpc::testing::Outcome;
using truckmpc::testing::q;
using truckmpc::testing::readFile;
using truckmpc::testing::runCli;
using truckmpc::testing::TempDir;

// A CSV road: `lead` m east, a left arc of radius r through `angle` rad, `lead` m on; 1 m apart.
std::string arcRoadCsv(double lead, double r, double angle) {
  std::string text = "x_m,y_m\n";
  char buf[64];
  auto put = [&](double x, double y) {
    std::snprintf(buf, sizeof buf, "%.9f,%.9f\n", x, y);
    text += buf;
  };
  for (double s = 0.0; s < lead; s += 1.0) put(s, 0.0);
  const int n = static_cast<int>(std::ceil(r * angle));
  for (int i = 0; i < n; ++i) {
    const double th = angle * i / n;
    put(lead + r * std::sin(th), r - r * std::cos(th));
  }
  const double ex = lead + r * std::sin(angle), ey = r - r * std::cos(angle);
  for (double s = 0.0; s <= lead; s += 1.0) put(ex + s * std::cos(angle), ey + s * std::sin(angle));
  return text;
}

std::string scenario(const std::string& csv, const std::string& extra_road = "",
                     const std::string& extra = "") {
  return "name: map_road\nplants: [bicycle]\nduration_s: 8\nroad:\n  type: csv\n  file: " + csv +
         "\n  noise_std_m: 0\n" + extra_road +
         "speed:\n  profile: road\n  speed_limit_mps: 8\n  min_speed_mps: 2\n" + extra;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// A 180 degree loop of radius 4 m: the truck's CoG turns no tighter than 8.3 m at full lock
// (sqrt((L / tan 0.7)^2 + l_r^2), L = 6.25 m, l_r = 3.7761 m), its limit 0.9 / 8.33 m = 0.1081 1/m
// with the margin, so the least-deviation path leaves the lane centre by metres, more than half
// a 3.5 m lane.
TEST(MapRoad, LoopTighterThanTheTruckIsRefusedWithExitCode2) {
  TempDir dir;
  write(dir / "loop.csv", arcRoadCsv(60.0, 4.0, kPi));
  write(dir / "loop.yaml", scenario("loop.csv"));
  const std::string out = dir / "out";
  const Outcome o = runCli(dir, "run " + q(dir / "loop.yaml") + " --out " + q(out) + " --no-plots");
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("loop.csv"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("not drivable at s = "), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("against the truck's limit 0.1081 1/m"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("refused"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
}

// A 90 degree corner of radius 6 m: not drivable within the tolerance, but the least-deviation
// path stays well inside half a lane: one warning line, and summary.json reports it.
TEST(MapRoad, UndrivableCornerIsReportedAndFollowed) {
  TempDir dir;
  write(dir / "corner.csv", arcRoadCsv(40.0, 6.0, kPi / 2));
  write(dir / "corner.yaml", scenario("corner.csv"));
  const auto f = truckmpc::io::loadScenarioFile(dir / "corner.yaml");
  ASSERT_EQ(f.runs.size(), 1u);
  ASSERT_EQ(f.runs[0].road_warnings.size(), 1u);
  EXPECT_NE(f.runs[0].road_warnings[0].find("corner.csv: the map is not drivable at s = "),
            std::string::npos);
  const std::string out = dir / "out";
  const Outcome o =
      runCli(dir, "run " + q(dir / "corner.yaml") + " --out " + q(out) + " --no-plots");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_NE(o.err.find("warning: "), std::string::npos) << o.err;
  const nlohmann::json j = nlohmann::json::parse(readFile(out + "/summary.json"));
  EXPECT_EQ(j["undrivable_sections"], 1);
  EXPECT_GT(j["reference_map_deviation_max_m"].get<double>(), 0.2);
  EXPECT_LE(j["reference_map_deviation_max_drivable_m"].get<double>(), 0.05);
  EXPECT_EQ(j["road_warnings"].size(), 1u);
  EXPECT_TRUE(fs::exists(out + "/map_lane.csv"));
}

TEST(MapRoad, RemovedSmoothingLoopKeyIsAnError) {
  TempDir dir;
  write(dir / "corner.csv", arcRoadCsv(40.0, 30.0, kPi / 2));
  write(dir / "old.yaml", scenario("corner.csv", "  max_curvature_1pm: 0.1\n"));
  try {
    truckmpc::io::loadScenarioFile(dir / "old.yaml");
    FAIL() << "accepted road.max_curvature_1pm";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("old.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("road.max_curvature_1pm"), std::string::npos) << m;
    EXPECT_NE(m.find("removed"), std::string::npos) << m;
  }
}

// The lane error against a straight map, with the truck started 0.4 m to its left: at t = 0 the
// CoG is 0.4 m from the map's centre line (closed form), and on a straight road the lane error
// equals the lateral error against the reference at every step.
TEST(MapRoad, LaneErrorOnAStraightMapMatchesTheKnownOffset) {
  TempDir dir;
  std::string text = "x_m,y_m\n";
  for (int i = 0; i <= 200; ++i) text += std::to_string(i) + ".0,5.0\n";
  write(dir / "straight.csv", text);
  write(dir / "straight.yaml",
        scenario("straight.csv", "  lane_width_m: 3.5\n", "initial:\n  lateral_offset_m: 0.4\n"));
  const std::string out = dir / "out";
  const Outcome o =
      runCli(dir, "run " + q(dir / "straight.yaml") + " --out " + q(out) + " --no-plots");
  ASSERT_EQ(o.code, 0) << o.err;
  const nlohmann::json j = nlohmann::json::parse(readFile(out + "/summary.json"));
  EXPECT_NEAR(j["lane_error_max_m"].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(j["lane_error_max_m"].get<double>(), j["lateral_error_max_m"].get<double>(), 1e-9);
  EXPECT_NEAR(j["lane_error_mean_m"].get<double>(), j["lateral_error_mean_m"].get<double>(), 1e-6);
  EXPECT_LE(j["reference_map_deviation_max_m"].get<double>(), 1e-9);
  EXPECT_EQ(readFile(out + "/map_lane.csv").rfind("x_m,y_m\n", 0), 0u);
  EXPECT_EQ(
      readFile(out + "/map_lane_edges.csv").rfind("left_x_m,left_y_m,right_x_m,right_y_m\n", 0),
      0u);
}

}  // namespace
