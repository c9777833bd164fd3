// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The browser replay's data (io/replay.hpp) and the simulator's recordings it is drawn from:
// recorded predictions against the plant's own states, vehicle poses against their closed-form
// scripts, the inlined data decoded back against the trace, lane edges against the road's
// geometry. The page itself is tested in a browser (tests/replay/test_replay_browser.py).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/short_scenario.hpp"
#include "support/temp_dir.hpp"
#include "truckmpc/io/replay.hpp"
#include "truckmpc/io/scenario_file.hpp"

// Counts every operator new and malloc of the process (the one file of test_io that includes it;
// after the headers that declare the allocation functions).
#include "support/alloc_counter.hpp"

namespace {

namespace fs = std::filesystem;
using truckmpc::kPsi;
using truckmpc::kX;
using truckmpc::kY;
using truckmpc::io::ScenarioRun;
using truckmpc::sim::RunResult;
using truckmpc::testing::q;
using truckmpc::testing::runCli;
using truckmpc::testing::TempDir;

const std::string kScenarios = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/";

// Half the quantisation step of positions in the replay data (1 cm), per coordinate [m].
constexpr double kHalfCm = 0.005 + 1e-9;
// The same as a distance: both coordinates off by half a step [m].
const double kHalfCmDistance = std::sqrt(2.0) * 0.005 + 1e-9;

ScenarioRun loadRun(const std::string& name, truckmpc::sim::PlantKind plant,
                    const std::string& variant = "") {
  truckmpc::io::ScenarioOverrides ov;
  ov.plants = {plant};
  ov.variant = variant;
  auto f = truckmpc::io::loadScenarioFile(kScenarios + name + ".yaml", ov);
  return f.runs.at(0);
}

RunResult runRecorded(ScenarioRun run, double duration_s) {
  run.spec.duration_s = duration_s;
  run.spec.record_replay = true;
  return truckmpc::sim::run(run.vehicle, run.trajectory, run.spec);
}

// The data object inlined in a replay page.
nlohmann::json pageData(const std::string& html) {
  const std::string key = "<script id=\"truckmpc-data\" type=\"application/json\">";
  const std::size_t a = html.find(key);
  EXPECT_NE(a, std::string::npos);
  const std::size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + key.size(), b - a - key.size()));
}

// A delta-coded series decoded: running sums times the unit (NaN for null).
std::vector<double> decode(const nlohmann::json& a, double unit) {
  std::vector<double> out;
  long long q = 0;
  for (const auto& v : a) {
    if (v.is_null()) {
      out.push_back(NAN);
      continue;
    }
    q += v.get<long long>();
    out.push_back(static_cast<double>(q) * unit);
  }
  return out;
}

TEST(ReplayRecording, OffRecordsNothingAndOnChangesNothingInTheRun) {
  ScenarioRun run = loadRun("lane_change", truckmpc::sim::PlantKind::kBicycle);
  run.spec.duration_s = 8.0;
  const RunResult plain = truckmpc::sim::run(run.vehicle, run.trajectory, run.spec);
  EXPECT_TRUE(plain.predicted_xy.empty());
  EXPECT_TRUE(plain.vehicle_poses.empty());
  const RunResult rec = runRecorded(run, 8.0);
  ASSERT_EQ(rec.trace.size(), plain.trace.size());
  for (std::size_t k = 0; k < rec.trace.size(); ++k) {
    ASSERT_EQ(rec.trace[k].z, plain.trace[k].z) << "step " << k;
    ASSERT_EQ(rec.trace[k].u, plain.trace[k].u) << "step " << k;
  }
}

// The recordings are allocated once before the loop: recording adds exactly two allocations to
// a run, whatever its length, and none per step.
TEST(ReplayRecording, AddsTwoAllocationsPerRunAndNonePerStep) {
  if (!kCountingAllocations) GTEST_SKIP() << "allocation counting is off (sanitizer build)";
  ScenarioRun run = loadRun("follow_slower", truckmpc::sim::PlantKind::kBicycle);
  auto allocations = [&](double duration_s, bool record) {
    run.spec.duration_s = duration_s;
    run.spec.record_replay = record;
    g_allocations = 0;
    g_counting = true;
    const RunResult r = truckmpc::sim::run(run.vehicle, run.trajectory, run.spec);
    g_counting = false;
    EXPECT_EQ(r.predicted_xy.empty(), !record);
    return g_allocations.load();
  };
  const long plain_short = allocations(4.0, false), plain_long = allocations(8.0, false);
  const long rec_short = allocations(4.0, true), rec_long = allocations(8.0, true);
  // Two vectors' allocations in the counter's units (on glibc operator new and the malloc under
  // it both count).
  g_allocations = 0;
  g_counting = true;
  {
    std::vector<Eigen::Vector2d> a;
    a.assign(10, Eigen::Vector2d::Zero());
    std::vector<truckmpc::sim::VehiclePose> b;
    b.assign(10, {});
  }
  g_counting = false;
  const long two_vectors = g_allocations.load();
  ASSERT_GE(two_vectors, 2);
  EXPECT_EQ(rec_short - plain_short, two_vectors);
  EXPECT_EQ(rec_long - plain_long, two_vectors);
}

// Without noise the prediction starts at the true state, and its first step lands where the
// plant went (RK4 at 10 ms against the controller's Euler step of 50 ms: they differ by
// O(T_s^2 (|a| + v |r|)) < 1 cm here).
TEST(ReplayRecording, PredictionStartsAtTheTruckAndItsFirstStepIsWhereThePlantWent) {
  const ScenarioRun run = loadRun("lane_change", truckmpc::sim::PlantKind::kBicycle);
  const RunResult r = runRecorded(run, 12.0);
  const std::size_t H1 = r.spec.controller.horizon + 1;
  ASSERT_EQ(r.predicted_xy.size(), r.trace.size() * H1);
  for (std::size_t k = 0; k + 1 < r.trace.size(); ++k) {
    const auto& z = r.trace[k].z;
    ASSERT_NEAR(r.predicted_xy[k * H1].x(), z[kX], 1e-9) << "step " << k;
    ASSERT_NEAR(r.predicted_xy[k * H1].y(), z[kY], 1e-9) << "step " << k;
    const auto& z1 = r.trace[k + 1].z;
    ASSERT_NEAR(r.predicted_xy[k * H1 + 1].x(), z1[kX], 0.01) << "step " << k;
    ASSERT_NEAR(r.predicted_xy[k * H1 + 1].y(), z1[kY], 0.01) << "step " << k;
  }
}

// The other vehicles' recorded poses are their scripts' closed form (sim::poseAt).
TEST(ReplayRecording, VehiclePosesAreTheScriptsClosedForm) {
  const ScenarioRun run = loadRun("follow_slower", truckmpc::sim::PlantKind::kBicycle);
  const RunResult r = runRecorded(run, 20.0);
  const std::size_t V = run.spec.vehicles.size();
  ASSERT_GT(V, 0u);
  ASSERT_EQ(r.vehicle_poses.size(), r.trace.size() * V);
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    for (std::size_t v = 0; v < V; ++v) {
      const auto p = truckmpc::sim::poseAt(run.spec.vehicles[v], r.trace[k].t_s);
      ASSERT_NEAR(r.vehicle_poses[k * V + v].x_m, p.x_m, 1e-9);
      ASSERT_NEAR(r.vehicle_poses[k * V + v].y_m, p.y_m, 1e-9);
      ASSERT_NEAR(r.vehicle_poses[k * V + v].heading_rad, p.heading_rad, 1e-12);
    }
  }
}

// The inlined data decodes back to the trace, the predictions and the vehicles within half a
// quantisation step.
TEST(ReplayData, DecodesToTheTraceThePredictionsAndTheVehicles) {
  const ScenarioRun run = loadRun("follow_slower", truckmpc::sim::PlantKind::kFourWheel);
  const RunResult r = runRecorded(run, 10.0);
  const nlohmann::json j = pageData(truckmpc::io::replayHtml(run, r));
  const double u = j["units"]["position"], ua = j["units"]["angle"];
  const double ox = j["origin_m"][0], oy = j["origin_m"][1];
  ASSERT_EQ(j["decimation"], 1);
  ASSERT_EQ(j["frames"], r.trace.size());
  const auto x = decode(j["x"], u), y = decode(j["y"], u), psi = decode(j["psi"], ua);
  const auto lat = decode(j["lateral_error"], j["units"]["lateral_error"]);
  const auto steer = decode(j["steer"], ua);
  const auto vxs = decode(j["vehicles"][0]["x"], u), vys = decode(j["vehicles"][0]["y"], u);
  ASSERT_EQ(x.size(), r.trace.size());
  const std::size_t H1 = r.spec.controller.horizon + 1;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const auto& z = r.trace[k].z;
    ASSERT_NEAR(ox + x[k], z[kX], kHalfCm) << k;
    ASSERT_NEAR(oy + y[k], z[kY], kHalfCm) << k;
    ASSERT_NEAR(psi[k], z[kPsi], 0.5e-4 + 1e-12);
    ASSERT_NEAR(lat[k], r.trace[k].lateral_error_m, 5e-4 + 1e-12);
    ASSERT_NEAR(steer[k], r.trace[k].u[truckmpc::kSteer], 0.5e-4 + 1e-12);
    // The predicted path: first point from the truck's quantised position, the second from the
    // first, then second differences.
    const auto& f = j["pred"][k];
    ASSERT_EQ(f.size(), 2 * H1);
    long long qx = std::llround(x[k] / u), qy = std::llround(y[k] / u), dx = 0, dy = 0;
    for (std::size_t i = 0; i < H1; ++i) {
      dx = (i < 2 ? 0 : dx) + f[2 * i].get<long long>();
      dy = (i < 2 ? 0 : dy) + f[2 * i + 1].get<long long>();
      qx += dx;
      qy += dy;
      ASSERT_NEAR(ox + qx * u, r.predicted_xy[k * H1 + i].x(), kHalfCm) << k << " " << i;
      ASSERT_NEAR(oy + qy * u, r.predicted_xy[k * H1 + i].y(), kHalfCm) << k << " " << i;
    }
    const auto p = truckmpc::sim::poseAt(run.spec.vehicles[0], 0.05 * static_cast<double>(k));
    ASSERT_NEAR(ox + vxs[k], p.x_m, kHalfCm);
    ASSERT_NEAR(oy + vys[k], p.y_m, kHalfCm);
  }
  EXPECT_EQ(j["vehicles"][0]["length_m"], run.spec.vehicles[0].length_m);
  EXPECT_EQ(j["truck"]["front_m"], run.vehicle.chassis.frontBumperM());
  EXPECT_EQ(j["truck"]["rear_m"], run.vehicle.chassis.rearBumperM());
}

// Distance from p to the polyline [m].
double distanceToPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  double best = INFINITY;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double t = std::clamp((p - line[i]).dot(d) / std::max(d.squaredNorm(), 1e-18), 0.0, 1.0);
    best = std::min(best, (line[i] + t * d - p).norm());
  }
  return best;
}

std::vector<Eigen::Vector2d> decodeLine(const nlohmann::json& j, const nlohmann::json& xy) {
  const double u = j["units"]["position"], ox = j["origin_m"][0], oy = j["origin_m"][1];
  std::vector<Eigen::Vector2d> out;
  long long qx = 0, qy = 0;
  for (std::size_t i = 0; i + 1 < xy.size(); i += 2) {
    qx += xy[i].get<long long>();
    qy += xy[i + 1].get<long long>();
    out.emplace_back(ox + static_cast<double>(qx) * u, oy + static_cast<double>(qy) * u);
  }
  return out;
}

// A CSV road has no lane widths: its edges are the default lane width around the reference
// path, every point at w/2 from it.
TEST(ReplayData, UnmappedLaneEdgesLieHalfALaneWidthFromThePath) {
  const ScenarioRun run = loadRun("real_road", truckmpc::sim::PlantKind::kBicycle, "norisring");
  const RunResult r = runRecorded(run, 2.0);
  const nlohmann::json j = pageData(truckmpc::io::replayHtml(run, r));
  EXPECT_EQ(j["road"]["lane_width_m"], truckmpc::io::kDefaultLaneWidthM);
  EXPECT_FALSE(j["road"]["mapped_lanes"].get<bool>());
  std::vector<Eigen::Vector2d> centre;
  for (const auto& p : run.path.sample(0.05)) centre.emplace_back(p.x_m, p.y_m);
  int edges = 0;
  for (const auto& l : j["road"]["lines"]) {
    if (l["kind"] != "edge") continue;
    ++edges;
    const auto pts = decodeLine(j, l["xy"]);
    ASSERT_GT(pts.size(), 100u);
    for (std::size_t i = 0; i < pts.size(); i += 7) {
      // Sampling the centre every 5 cm: the chord's sagitta is far below 0.1 mm.
      ASSERT_NEAR(distanceToPolyline(pts[i], centre), 0.5 * truckmpc::io::kDefaultLaneWidthM,
                  kHalfCmDistance + 1e-4)
          << "point " << i;
    }
  }
  EXPECT_EQ(edges, 2);
}

// An OpenDRIVE road's edges are the map's lane edges (the lane width of the .xodr), not the
// smoothed path's offsets.
TEST(ReplayData, OpenDriveLaneEdgesAreTheMapsLaneEdges) {
  const ScenarioRun run =
      loadRun("opendrive_roads", truckmpc::sim::PlantKind::kFourWheel, "jolengatan_urban");
  ASSERT_FALSE(run.lane_left_xy.empty());
  ASSERT_EQ(run.lane_left_xy.size(), run.lane_right_xy.size());
  const RunResult r = runRecorded(run, 1.0);
  const nlohmann::json j = pageData(truckmpc::io::replayHtml(run, r));
  EXPECT_TRUE(j["road"]["mapped_lanes"].get<bool>());
  std::vector<std::vector<Eigen::Vector2d>> edges;
  for (const auto& l : j["road"]["lines"])
    if (l["kind"] == "edge") edges.push_back(decodeLine(j, l["xy"]));
  ASSERT_EQ(edges.size(), 2u);
  ASSERT_EQ(edges[0].size(), run.lane_left_xy.size());
  for (std::size_t i = 0; i < edges[0].size(); ++i) {
    ASSERT_NEAR(edges[0][i].x(), run.lane_left_xy[i].x(), kHalfCm);
    ASSERT_NEAR(edges[1][i].y(), run.lane_right_xy[i].y(), kHalfCm);
    // The lane's own width at that sample: from the map, between 2 and 5 m on this street.
    const double w = (run.lane_left_xy[i] - run.lane_right_xy[i]).norm();
    ASSERT_GT(w, 2.0);
    ASSERT_LT(w, 5.0);
  }
}

// A run longer than kReplayMaxFrames control steps keeps every n-th step, n the smallest that
// fits.
TEST(ReplayData, LongRunsAreDecimatedToTheFrameLimit) {
  ScenarioRun run;
  run.path = truckmpc::reference::Path();
  RunResult r;
  const int steps = 2 * truckmpc::io::kReplayMaxFrames + 1;
  for (int k = 0; k < steps; ++k) {
    truckmpc::sim::TraceRow row;
    row.t_s = 0.05 * k;
    row.z.setZero();
    row.z_ref.setZero();
    row.u_ref.setZero();
    row.z[kX] = 0.5 * k;
    row.u.setZero();
    r.trace.push_back(row);
  }
  const nlohmann::json j = nlohmann::json::parse(truckmpc::io::replayJson(run, r));
  EXPECT_EQ(j["decimation"], 3);
  EXPECT_EQ(j["frames"], (steps + 2) / 3);
  const auto x = decode(j["x"], j["units"]["position"]);
  ASSERT_EQ(x.size(), static_cast<std::size_t>((steps + 2) / 3));
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(x[i], 1.5 * i, 1e-9);  // step 3 i
  EXPECT_TRUE(j["pred"].is_null());
}

TEST(ReplayPage, IsSelfContainedAndEscapesScriptEnds) {
  ScenarioRun run = loadRun("straight", truckmpc::sim::PlantKind::kBicycle);
  run.scenario = "a</script><script>alert(1)</script>";
  const RunResult r = runRecorded(run, 1.0);
  const std::string html = truckmpc::io::replayHtml(run, r);
  EXPECT_EQ(html.find("/*TRUCKMPC_REPLAY_DATA*/"), std::string::npos);
  EXPECT_EQ(html.find("alert(1)</script>"), std::string::npos);
  EXPECT_EQ(pageData(html)["scenario"], run.scenario);
  // Nothing to fetch: no URL of any scheme but data: in an attribute, no import, no fetch.
  for (const char* s : {"http:", "https:", "//cdn", "src=\"", "import(", "fetch(", "XMLHttp"}) {
    EXPECT_EQ(html.find(s), std::string::npos) << s;
  }
}

TEST(ReplayCli, RunWritesReplayOnlyWithHtml) {
  TempDir dir;
  const std::string scenario = dir.write("short.yaml", truckmpc::testing::kShortScenario);
  auto o = runCli(dir, "run " + q(scenario) + " --out " + q(dir / "a") + " --no-plots");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_FALSE(fs::exists(dir / "a/replay.html"));
  o = runCli(dir, "run " + q(scenario) + " --out " + q(dir / "b") + " --no-plots --html");
  ASSERT_EQ(o.code, 0) << o.err;
  ASSERT_TRUE(fs::exists(dir / "b/replay.html"));
  const nlohmann::json j = pageData(truckmpc::testing::readFile(dir / "b/replay.html"));
  EXPECT_EQ(j["frames"], 10);  // 0.5 s at 50 ms
  EXPECT_EQ(j["pred"].size(), 10u);
}

}  // namespace
