// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Scenario files: every shipped scenario loads into the runs the issue asks for; a bad file is
// rejected with std::invalid_argument naming the field; summary.json is deterministic.

#include <gtest/gtest.h>

#include <unistd.h>
#include "support/short_scenario.hpp"
#include "support/summary_keys.hpp"
#include "support/temp_dir.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/reference/opendrive.hpp"

namespace truckmpc::io {
namespace {

namespace fs = std::filesystem;

std::string scenarioPath(const std::string& name) {
  return std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

using truckmpc::testing::TempDir;

// ---------------------------------------------------------------------------------------------
// The shipped scenarios.

TEST(ShippedScenarios, EveryFileLoadsWithTheExpectedRuns) {
  // noise: the 20 runs of table 6.3 plus optional estimator variants, counted below.
  const std::map<std::string, std::size_t> expected = {
      {"straight", 2},
      {"lane_change", 2},
      {"turn", 2},
      {"follow_slower", 2},
      {"lane_change_into_traffic", 2},
      {"offset_start", 18},
      {"real_road", 6},
      {"lead_emergency_brake", 2},
      {"stop_and_go", 2},
      {"cut_in", 2},
      {"follow_in_curve", 2},
      {"opendrive_roads", 5},
      {"starts_and_stops", 6},
      {"continuous_curvature", 3},
      {"speed_and_recovery", 13},
  };
  std::set<std::string> on_disk;
  for (const auto& e : fs::directory_iterator(std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios")) {
    if (e.path().extension() == ".yaml") on_disk.insert(e.path().stem().string());
  }
  for (const auto& [name, runs] : expected) {
    EXPECT_TRUE(on_disk.count(name)) << "scenarios/" << name << ".yaml is not shipped";
  }
  for (const auto& name : on_disk) {
    SCOPED_TRACE(name);
    ScenarioFile f;
    ASSERT_NO_THROW(f = loadScenarioFile(scenarioPath(name)));
    EXPECT_EQ(f.name, name);
    ASSERT_FALSE(f.runs.empty());
    if (expected.count(name)) {
      EXPECT_EQ(f.runs.size(), expected.at(name));
    }
    std::set<std::string> names;
    for (const auto& r : f.runs) {
      EXPECT_TRUE(names.insert(r.spec.name).second) << "duplicate run name " << r.spec.name;
      EXPECT_NO_THROW(r.spec.validate()) << r.spec.name;
      // The reference covers the run plus one horizon (what sim::run requires).
      const int steps =
          static_cast<int>(std::floor(r.spec.duration_s / r.spec.controller.dt_s + 1e-9));
      EXPECT_GE(r.trajectory.size(), steps + r.spec.controller.horizon + 1) << r.spec.name;
      EXPECT_GT(r.spec.duration_s, 0.0);
    }
  }
}

TEST(ShippedScenarios, ContentsMatchTheExperiments) {
  {
    const auto f = loadScenarioFile(scenarioPath("straight"));
    std::set<sim::PlantKind> plants;
    for (const auto& r : f.runs) {
      plants.insert(r.spec.plant);
      EXPECT_EQ(r.road_type, "straight");
    }
    EXPECT_EQ(plants,
              (std::set<sim::PlantKind>{sim::PlantKind::kBicycle, sim::PlantKind::kFourWheel}));
  }
  {
    const auto f = loadScenarioFile(scenarioPath("follow_slower"));
    for (const auto& r : f.runs) {
      ASSERT_EQ(r.spec.vehicles.size(), 1u);
      EXPECT_DOUBLE_EQ(r.spec.vehicles[0].speed_mps, 9.0);
      EXPECT_DOUBLE_EQ(r.spec.vehicles[0].x_m, 40.0);
      EXPECT_NEAR(r.trajectory.z[0][kVx], 10.0, 1e-12);
    }
  }
  {
    const auto f = loadScenarioFile(scenarioPath("lane_change_into_traffic"));
    for (const auto& r : f.runs) {
      ASSERT_EQ(r.spec.vehicles.size(), 1u);
      ASSERT_EQ(r.spec.vehicles[0].speed_changes.size(), 1u);
      EXPECT_DOUBLE_EQ(r.spec.vehicles[0].speed_changes[0].speed_mps, 9.0);
      EXPECT_EQ(r.road_type, "lane_change");
      EXPECT_GE(r.trajectory.manoeuvre_begin, 0);
    }
  }
  {
    const auto f = loadScenarioFile(scenarioPath("offset_start"));
    std::map<double, int> offsets;
    for (const auto& r : f.runs) ++offsets[r.spec.initial_lateral_offset_m];
    EXPECT_EQ(offsets,
              (std::map<double, int>{{1.0, 6}, {1.2, 6}, {1.3, 6}}));  // 3 weight sets x a_y on/off
  }
  {
    // Table 6.3: sigma 0.1 ... 0.4, five seeds each, the controller seeing the noisy positions
    // (sigma 0.5 and the estimator variants are beyond the thesis).
    const auto f = loadScenarioFile(scenarioPath("noise"));
    std::set<std::pair<double, std::uint64_t>> combos;
    int thesis_runs = 0, ekf_runs = 0, dynamic_runs = 0;
    for (const auto& r : f.runs) {
      if (r.spec.estimator == sim::EstimatorKind::kEkf) ++ekf_runs;
      if (r.spec.estimator == sim::EstimatorKind::kEkfDynamic) ++dynamic_runs;
      if (r.spec.estimator != sim::EstimatorKind::kNone || r.spec.position_noise_std_m > 0.45) {
        continue;
      }
      ++thesis_runs;
      combos.insert({r.spec.position_noise_std_m, r.spec.seed});
    }
    EXPECT_EQ(thesis_runs, 20);
    // sigma 0.1 ... 0.5, five seeds each, and sigma 0.5 with a GNSS heading
    EXPECT_EQ(ekf_runs, 30);
    EXPECT_EQ(dynamic_runs, 25);    // sigma 0.1 ... 0.5, five seeds each
    EXPECT_EQ(combos.size(), 20u);  // all distinct
    std::set<double> sigmas;
    for (const auto& c : combos) sigmas.insert(c.first);
    EXPECT_EQ(sigmas, (std::set<double>{0.1, 0.2, 0.3, 0.4}));
  }
  {
    const auto f = loadScenarioFile(scenarioPath("real_road"));
    std::set<std::string> variants;
    for (const auto& r : f.runs) {
      variants.insert(r.variant);
      EXPECT_EQ(r.road_type, "csv");
    }
    EXPECT_EQ(variants.size(), 3u);
  }
}

TEST(ScenarioOverrides, PlantHorizonSeedAndVariant) {
  ScenarioOverrides ov;
  ov.plants = {sim::PlantKind::kBicycle};
  ov.horizon = 10;
  ov.seed = 42;
  ov.variant = "sigma_0.3_seed_2";
  const auto f = loadScenarioFile(scenarioPath("noise"), ov);
  ASSERT_EQ(f.runs.size(), 1u);
  const auto& r = f.runs[0];
  EXPECT_EQ(r.variant, "sigma_0.3_seed_2");
  EXPECT_EQ(r.spec.plant, sim::PlantKind::kBicycle);
  EXPECT_EQ(r.spec.controller.horizon, 10);
  EXPECT_EQ(r.spec.seed, 42u);
  EXPECT_DOUBLE_EQ(r.spec.position_noise_std_m, 0.3);
  const int steps = static_cast<int>(std::floor(r.spec.duration_s / r.spec.controller.dt_s + 1e-9));
  EXPECT_GE(r.trajectory.size(), steps + 10 + 1);
}

TEST(ScenarioOverrides, NoOverrideKeepsTheFilesValues) {
  ScenarioOverrides ov;
  ov.variant = "sigma_0.2_seed_4";
  const auto f = loadScenarioFile(scenarioPath("noise"), ov);
  ASSERT_EQ(f.runs.size(), 1u);
  EXPECT_EQ(f.runs[0].spec.seed, 4u);
  EXPECT_EQ(f.runs[0].spec.plant, sim::PlantKind::kFourWheel);
  EXPECT_EQ(f.runs[0].spec.controller.horizon, mpc::MpcSettings{}.horizon);
}

// ---------------------------------------------------------------------------------------------
// Bad files: std::invalid_argument naming the field.

// The good base: the shortest valid scenario.
const char* const kGood = truckmpc::testing::kShortScenario;

// Replaces the first occurrence of `from` in the good file by `to`.
std::string edit(const std::string& from, const std::string& to) {
  std::string s = kGood;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// Loads `text` and expects std::invalid_argument whose message contains every one of `needles`.
void expectRejected(const std::string& text, const std::vector<std::string>& needles,
                    const ScenarioOverrides& ov = {}) {
  TempDir dir;
  const std::string file = dir.write("bad.yaml", text);
  try {
    loadScenarioFile(file, ov);
    ADD_FAILURE() << "accepted:\n" << text;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const auto& n : needles)
      EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(BadScenario, TheGoodBaseLoads) {
  TempDir dir;
  const auto f = loadScenarioFile(dir.write("good.yaml", kGood));
  ASSERT_EQ(f.runs.size(), 1u);
  EXPECT_EQ(f.runs[0].spec.plant, sim::PlantKind::kBicycle);
  EXPECT_DOUBLE_EQ(f.runs[0].spec.duration_s, 0.5);
}

TEST(BadScenario, UnknownTopLevelKey) {
  expectRejected(std::string(kGood) + "colour: red\n", {"colour"});
}

TEST(BadScenario, UnknownNestedKey) {
  expectRejected(edit("  length_m: 100\n", "  length_m: 100\n  lenght_m: 100\n"),
                 {"road.lenght_m"});
}

TEST(SensorsBlock, NoiseMeansTheEkfUnlessTheFileSaysOtherwise) {
  TempDir dir;
  const std::string noisy = std::string(kGood) + "noise: {position_std_m: 0.3}\n";
  const auto f = loadScenarioFile(dir.write("ekf.yaml", noisy));
  EXPECT_EQ(f.runs[0].spec.estimator, sim::EstimatorKind::kEkfDynamic);
  const auto k = loadScenarioFile(
      dir.write("kinematic.yaml", noisy + "sensors: {estimator: ekf, "
                                          "model_yaw_rate_std_rad_s_sqrt_s: 0.05}\n"));
  EXPECT_EQ(k.runs[0].spec.estimator, sim::EstimatorKind::kEkf);
  EXPECT_DOUBLE_EQ(k.runs[0].spec.sensors.model_yaw_rate_std_rad_s_sqrt_s, 0.05);
  const auto g = loadScenarioFile(dir.write(
      "raw.yaml", std::string(kGood) + "noise: {position_std_m: 0.3, estimator: none}\n"));
  EXPECT_EQ(g.runs[0].spec.estimator, sim::EstimatorKind::kNone);
  const auto h = loadScenarioFile(
      dir.write("kf.yaml", noisy + "sensors: {estimator: kalman, gyro_bias_rad_s: 0.01}\n"));
  EXPECT_EQ(h.runs[0].spec.estimator, sim::EstimatorKind::kOdometryKalman);
  EXPECT_DOUBLE_EQ(h.runs[0].spec.sensors.gyro_bias_rad_s, 0.01);
  // The EKF's statistics reach summary.json.
  const auto& r = f.runs[0];
  const nlohmann::json j =
      nlohmann::json::parse(summaryJson(r, sim::run(r.vehicle, r.trajectory, r.spec)));
  EXPECT_EQ(j["parameters"]["estimator"], "ekf_dynamic");
  ASSERT_TRUE(j.contains("estimation")) << j.dump(1);
  EXPECT_EQ(j["estimation"]["gnss_position"]["dim"], 2);
  EXPECT_EQ(j["estimation"]["gyro"]["dim"], 1);
  EXPECT_TRUE(j["estimation"].contains("position_rms_m"));
  EXPECT_TRUE(j.contains("max_steer_rate_rad_s"));
}

TEST(BadScenario, SensorsAreCheckedAndTheEstimatorGivenOnce) {
  expectRejected(std::string(kGood) + "sensors: {imu_rate_hz: 0}\n", {"sensors.imu_rate_hz"});
  expectRejected(std::string(kGood) + "sensors: {estimator: ukf}\n", {"sensors.estimator"});
  expectRejected(std::string(kGood) +
                     "noise: {position_std_m: 0.3, estimator: none}\nsensors: {estimator: ekf}\n",
                 {"sensors.estimator", "twice"});
}

TEST(BadScenario, UnknownKeyInAVehicle) {
  expectRejected(std::string(kGood) +
                     "vehicles:\n  - {name: lead, x_m: 40, y_m: 0, speed_mps: 9, colour: red}\n",
                 {"colour"});
}

TEST(TrafficSchema, RoadVehiclesAndTheirEvents) {
  TempDir dir;
  const auto f = loadScenarioFile(dir.write("traffic.yaml", std::string(kGood) + R"(vehicles:
  - name: lead
    along: road
    s_m: 30
    lane_offset_m: -0.5
    speed_mps: 9
    length_m: 5
    width_m: 1.8
    events:
      - {type: stop_and_go, t_s: 5, cycles: 2, stop_s: 3}
      - {type: brake, t_s: 2, decel_mps2: 4, speed_mps: 3}
      - {type: accelerate, t_s: 3, accel_mps2: 0.5, speed_mps: 8}
      - {type: cut_out, t_s: 20, offset_m: 3.5}
  - name: cutter
    along: road
    s_m: 0
    lane_offset_m: 3.5
    speed_mps: 10
    events:
      - {type: cut_in, t_s: 4, gap_m: 15, relative_speed_mps: -1}
  - {name: thesis, x_m: 40, y_m: 0, speed_mps: 9}
)"));
  const auto& vs = f.runs.at(0).spec.vehicles;
  ASSERT_EQ(vs.size(), 3u);
  const sim::ScriptedVehicle& lead = vs[0];
  ASSERT_TRUE(lead.road);
  EXPECT_NEAR(lead.road->length(), 100.0, 1e-9);  // the run's own road
  EXPECT_DOUBLE_EQ(lead.s_m, 30.0);
  EXPECT_DOUBLE_EQ(lead.lane_offset_m, -0.5);
  EXPECT_DOUBLE_EQ(lead.length_m, 5.0);
  EXPECT_DOUBLE_EQ(lead.width_m, 1.8);
  ASSERT_EQ(lead.speed_changes.size(), 2u);  // in time order
  EXPECT_DOUBLE_EQ(lead.speed_changes[0].t_s, 2.0);
  EXPECT_DOUBLE_EQ(lead.speed_changes[0].accel_mps2, 4.0);
  EXPECT_DOUBLE_EQ(lead.speed_changes[0].speed_mps, 3.0);
  EXPECT_DOUBLE_EQ(lead.speed_changes[1].speed_mps, 8.0);
  ASSERT_EQ(lead.stop_and_go.size(), 1u);
  EXPECT_EQ(lead.stop_and_go[0].cycles, 2);
  EXPECT_DOUBLE_EQ(lead.stop_and_go[0].stop_s, 3.0);
  EXPECT_DOUBLE_EQ(lead.stop_and_go[0].speed_mps, 9.0);  // default: its own speed
  ASSERT_EQ(lead.lane_shifts.size(), 1u);
  EXPECT_DOUBLE_EQ(lead.lane_shifts[0].offset_m, 3.5);
  ASSERT_TRUE(vs[1].cut_in);
  EXPECT_DOUBLE_EQ(vs[1].cut_in->gap_m, 15.0);
  EXPECT_DOUBLE_EQ(vs[1].cut_in->relative_speed_mps, -1.0);
  EXPECT_DOUBLE_EQ(vs[1].cut_in->lane_offset_m, 0.0);
  EXPECT_FALSE(vs[2].road);  // a straight-line vehicle, as before
  EXPECT_DOUBLE_EQ(vs[2].x_m, 40.0);
  EXPECT_DOUBLE_EQ(vs[2].length_m, 4.5);
}

TEST(TrafficSchema, ErrorsNameTheDottedField) {
  const std::string base = std::string(kGood) + "vehicles:\n  - name: lead\n    along: road\n";
  expectRejected(base + "    speed_mps: 9\n", {"bad.yaml", "vehicles[0].s_m"});
  expectRejected(
      base + "    s_m: 10\n    speed_mps: 9\n    events:\n      - {type: brake, t_s: 1}\n",
      {"bad.yaml", "vehicles[0].events[0].decel_mps2"});
  expectRejected(
      base +
          "    s_m: 10\n    speed_mps: 9\n    events:\n      - {type: cut_in, t_s: 1, gap_m: -3}\n",
      {"bad.yaml", "vehicles[0].events[0].gap_m"});
  expectRejected(base + "    s_m: 10\n    speed_mps: 9\n    events:\n      - {type: teleport}\n",
                 {"bad.yaml", "vehicles[0].events[0].type", "cut_in"});
  expectRejected(base + "    s_m: 10\n    speed_mps: 9\n    x_m: 3\n", {"x_m"});
  expectRejected(base + "    s_m: 10\n    speed_mps: 9\n    length_m: 40\n",
                 {"vehicles[0].length_m"});
}

TEST(BadScenario, WrongType) {
  expectRejected(edit("duration_s: 0.5", "duration_s: ten"), {"duration_s", "ten"});
}

TEST(BadScenario, WrongTypeOfAList) {
  expectRejected(std::string(kGood) + "controller:\n  q_diag: [1, 2, 3]\n", {"controller.q_diag"});
}

TEST(BadScenario, HorizonOutOfRange) {
  expectRejected(std::string(kGood) + "controller:\n  horizon: 0\n", {"controller.horizon"});
}

TEST(BadScenario, NegativeSpeed) {
  expectRejected(edit("speed_mps: 10", "speed_mps: -3"), {"speed.speed_mps"});
}

TEST(BadScenario, MissingRequiredField) {
  expectRejected(edit("  length_m: 100\n", ""), {"road.length_m"});
}

TEST(BadScenario, UnknownRoadType) {
  expectRejected(edit("type: straight", "type: spiral"), {"road.type", "spiral"});
}

TEST(BadScenario, UnknownPlant) {
  expectRejected(edit("plants: [bicycle]", "plants: [truck]"), {"plants", "truck"});
}

TEST(BadScenario, VariantWithoutAName) {
  expectRejected(std::string(kGood) + "variants:\n  - {seed: 3}\n", {"variants[0].name"});
}

TEST(BadScenario, BadFieldInsideAVariantNamesFieldAndVariant) {
  expectRejected(std::string(kGood) + "variants:\n  - {name: fast, speed: {speed_mps: -3}}\n",
                 {"speed.speed_mps", "fast"});
}

TEST(BadScenario, MissingVariant) {
  ScenarioOverrides ov;
  ov.variant = "no_such_variant";
  expectRejected(std::string(kGood) + "variants:\n  - {name: a, seed: 3}\n", {"no_such_variant"},
                 ov);
  expectRejected(kGood, {"no_such_variant"}, ov);  // a file without variants
}

TEST(BadScenario, MissingCsvRoadFile) {
  expectRejected(
      edit("  type: straight\n  length_m: 100\n", "  type: csv\n  file: no_such_road_4711.csv\n"),
      {"no_such_road_4711.csv"});
}

TEST(BadScenario, YamlSyntaxErrorAndMissingFile) {
  expectRejected("name: tmp\nroad: [unclosed\n", {"bad.yaml"});
  TempDir dir;
  const std::string missing = (dir.path() / "does_not_exist.yaml").string();
  try {
    loadScenarioFile(missing);
    ADD_FAILURE() << "loaded a missing file";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism of summary.json

// summary.json and trace.csv hold no wall-clock figures (timing.json and timing.csv do).
nlohmann::json summaryWithoutTimings(const ScenarioRun& r, const sim::RunResult& res) {
  nlohmann::json j = nlohmann::json::parse(summaryJson(r, res));
  for (const char* k : {"controller_step_us", "sim_wall_time_s", "real_time_factor"}) {
    EXPECT_FALSE(j.contains(k)) << k << " is a timing: it belongs in timing.json";
  }
  return j;
}

TEST(SummaryJson, SameSeedGivesTheSameSummary) {
  ScenarioOverrides ov;
  ov.plants = {sim::PlantKind::kBicycle};
  ov.variant = "sigma_0.1_seed_1";
  const auto f = loadScenarioFile(scenarioPath("noise"), ov);
  ASSERT_EQ(f.runs.size(), 1u);
  const auto& r = f.runs[0];
  const auto a = sim::run(r.vehicle, r.trajectory, r.spec);
  const auto b = sim::run(r.vehicle, r.trajectory, r.spec);
  const nlohmann::json ja = summaryWithoutTimings(r, a), jb = summaryWithoutTimings(r, b);
  EXPECT_EQ(ja, jb) << ja.dump(1) << "\n---\n" << jb.dump(1);
  EXPECT_EQ(summaryJson(r, a), summaryJson(r, b));  // byte-identical
  EXPECT_EQ(traceCsv(a), traceCsv(b));

  // Another seed: other noise, other errors.
  ov.seed = 2;
  const auto g = loadScenarioFile(scenarioPath("noise"), ov);
  const auto c = sim::run(g.runs[0].vehicle, g.runs[0].trajectory, g.runs[0].spec);
  const nlohmann::json jc = summaryWithoutTimings(g.runs[0], c);
  EXPECT_EQ(jc["seed"], 2);
  EXPECT_NE(jc["lateral_error_mean_m"], ja["lateral_error_mean_m"]);
}

TEST(SummaryJson, HasTheIssuesKeys) {
  TempDir dir;
  const auto f = loadScenarioFile(dir.write("s.yaml", kGood));
  const auto& r = f.runs[0];
  const auto res = sim::run(r.vehicle, r.trajectory, r.spec);
  const nlohmann::json j = nlohmann::json::parse(summaryJson(r, res));
  truckmpc::testing::expectSummaryKeys(j);
  truckmpc::testing::expectTimingKeys(nlohmann::json::parse(timingJson(r, res)));
  for (const char* k : {"lateral_error_mean_m", "lateral_error_max_m", "longitudinal_error_mean_m",
                        "longitudinal_error_max_m"}) {
    EXPECT_TRUE(j["manoeuvre"].contains(k)) << k;
  }
  EXPECT_EQ(j["scenario"], "short");
  EXPECT_EQ(j["plant"], "bicycle");
  EXPECT_EQ(j["seed"], 1);
  // No vehicles: the gap is not a number, written as null (JSON has no NaN).
  EXPECT_TRUE(j["min_gap_m"].is_null());
  EXPECT_DOUBLE_EQ(j["lateral_error_max_m"].get<double>(), res.metrics.all.lateral_max_m);
  // The trace: a header and one line per control step.
  const std::string csv = traceCsv(res);
  EXPECT_EQ(static_cast<int>(std::count(csv.begin(), csv.end(), '\n')),
            res.metrics.control_steps + 1);
}

// ---------------------------------------------------------------------------------------------
// OpenDRIVE roads (type: opendrive).

TEST(OpenDriveRoad, ShippedLanesFollowTheMapLaneCentre) {
  const auto f = loadScenarioFile(scenarioPath("opendrive_roads"));
  ASSERT_EQ(f.runs.size(), 5u);
  struct Lane {
    const char* file;
    std::vector<std::string> route;
    int lane;
  };
  const std::map<std::string, Lane> lanes = {
      {"e6mini_motorway", {"e6mini.xodr", {"0"}, -3}},
      {"jolengatan_urban", {"jolengatan.xodr", {"1"}, -1}},
      {"curves_clothoids", {"curves.xodr", {"1"}, -1}},
      {"soderleden_route", {"soderleden.xodr", {"2", "0"}, -1}},
      {"soderleden_ramp", {"soderleden.xodr", {"1", "5"}, -1}},
  };
  for (const auto& r : f.runs) {
    SCOPED_TRACE(r.variant);
    EXPECT_EQ(r.road_type, "opendrive");
    const Lane& l = lanes.at(r.variant);
    const auto pts = reference::laneCentreLine(
        reference::readOpenDrive(std::string(TRUCKMPC_SOURCE_DIR) + "/data/opendrive/" + l.file),
        l.route, l.lane, 0.5);
    // The fitted path (road.fit_tolerance_m 0.05) stays within the tolerance of every map sample
    // (independent samples at 0.5 m): the distance of each sample to the path's polyline at
    // 0.25 m (both run along the route).
    const auto ps = r.path.sample(0.25);
    auto seg = [&](std::size_t a, const reference::LaneSample& p) {
      const double ux = ps[a + 1].x_m - ps[a].x_m, uy = ps[a + 1].y_m - ps[a].y_m;
      const double t = std::clamp(
          ((p.x_m - ps[a].x_m) * ux + (p.y_m - ps[a].y_m) * uy) / (ux * ux + uy * uy), 0.0, 1.0);
      return std::hypot(ps[a].x_m + t * ux - p.x_m, ps[a].y_m + t * uy - p.y_m);
    };
    double worst = 0.0;
    std::size_t j = 0;
    for (const auto& p : pts) {
      while (j + 2 < ps.size() && seg(j + 1, p) <= seg(j, p)) ++j;
      worst = std::max(worst, seg(j, p));
    }
    std::printf("[figure] %s: fitted path to map lane centre max %.4f m\n", r.variant.c_str(),
                worst);
    EXPECT_LE(worst, 0.05 + 1e-3) << "path to map lane centre";
    EXPECT_NEAR(r.path.length(), pts.back().s_m, 0.01 * pts.back().s_m);
  }
}

TEST(OpenDriveRoad, BadFieldsNameTheScenarioAndTheField) {
  const std::string base = edit("  type: straight\n  length_m: 100\n",
                                "  type: opendrive\n  file: data/opendrive/soderleden.xodr\n");
  auto with = [&](const std::string& extra) {
    std::string s = base;
    s.replace(s.find("soderleden.xodr\n") + 16, 0, extra);
    return s;
  };
  expectRejected(with("  road: 2\n  route: [2, 0]\n"), {"bad.yaml", "road.route", "exactly one"});
  expectRejected(with("  road: 2\n  lane: 0\n"), {"bad.yaml", "road.lane", "centre lane"});
  expectRejected(with("  road: 99\n"),
                 {"bad.yaml: field 'road' (type: opendrive): ", "soderleden.xodr: ",
                  "route[0] = '99': no road of that id"});
  expectRejected(with("  route: [2, 1]\n"), {"soderleden.xodr: ", "not linked to road '1'"});
  expectRejected(with("  road: 2\n  lane: 1\n  ds_m: 0\n"), {"road.ds_m"});
  expectRejected(with("  road: 2\n  lane: -3\n"), {"lane -3 is of type 'border'"});
  expectRejected(with("  road: 2\n  lane: -9\n"), {"has no lane -9"});
}

// Issue 11 items 4-5: the new keys take effect.
TEST(ScenarioFile, InitialHeadingSpeedAndStartAlongTheRoad) {
  TempDir dir;
  const std::string file = dir.write("start.yaml", R"(name: start
plants: [four_wheel]
duration_s: 5
road: {type: straight, length_m: 300}
speed: {profile: road, speed_limit_mps: 10, stop_at_end: true}
initial: {heading_error_deg: 30, speed_mps: 0, s_m: 40}
)");
  const ScenarioFile f = loadScenarioFile(file);
  ASSERT_EQ(f.runs.size(), 1u);
  const ScenarioRun& r = f.runs.front();
  EXPECT_NEAR(r.spec.initial_heading_error_rad, 30.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_EQ(r.trajectory.z[0][kVx], 0.0);
  EXPECT_NEAR(r.trajectory.s_m[0], 40.0, 1e-12);
  EXPECT_NEAR(r.trajectory.z[0][kX], 40.0, 1e-12);
  EXPECT_GT(r.trajectory.s_m.back(), 40.0);  // it drives off
  const State z0 = sim::initialState(r.trajectory, r.spec);
  EXPECT_NEAR(z0[kPsi], 30.0 * std::numbers::pi / 180.0, 1e-12);
}

TEST(ScenarioFile, ManoeuvresDefaultToContinuousCurvatureAndKeepBezierOnRequest) {
  TempDir dir;
  for (const char* type : {"lane_change", "turn"}) {
    SCOPED_TRACE(type);
    const std::string head =
        std::string("name: m\nplants: [four_wheel]\nduration_s: 5\n") + "road: {type: " + type;
    const std::string speed = "speed: {profile: constant}\n";
    const ScenarioFile smooth = loadScenarioFile(dir.write("smooth.yaml", head + "}\n" + speed));
    const ScenarioFile bezier =
        loadScenarioFile(dir.write("bezier.yaml", head + ", shape: bezier}\n" + speed));
    EXPECT_TRUE(smooth.runs.front().control_points.empty());
    EXPECT_FALSE(bezier.runs.front().control_points.empty());
    // Curvature across every join of the path's pieces: continuous, or the Bezier's steps.
    auto jump = [](const reference::Path& p) {
      double j = 0.0;
      for (std::size_t k = 1; k + 1 < p.pieceStarts().size(); ++k) {
        const double s = p.pieceStarts()[k];
        j = std::max(j, std::abs(p.at(s + 1e-7).curvature_1pm - p.at(s - 1e-7).curvature_1pm));
      }
      return j;
    };
    EXPECT_LT(jump(smooth.runs.front().path), 1e-8);
    EXPECT_GT(jump(bezier.runs.front().path), 1e-3);
  }
}

}  // namespace
}  // namespace truckmpc::io
