// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Sweeps: the expansion of a sweep file into runs, its strict validation, and a run of the sweep
// against the same run loaded from a scenario file written out by hand (independent of the
// override mechanism).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "truckmpc/experiments/sweep.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kSmall = std::string(TRUCKMPC_TEST_DATA_DIR) + "/sweeps/small_sweep.yaml";

std::string tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("truckmpc_test_sweep_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A sweep file in a temporary folder, naming the shipped straight road.
std::string writeSweep(const std::string& name, const std::string& body) {
  const std::string path = tempDir(name) + "/sweep.yaml";
  std::ofstream(path) << "name: " << name << "\nscenario: " << TRUCKMPC_SOURCE_DIR
                      << "/scenarios/straight.yaml\nplant: bicycle\n"
                      << body;
  return path;
}

std::string loadError(const std::string& path) {
  try {
    loadSweepFile(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Sweep, RunsAreTheCartesianProductWithTheLastParameterFastest) {
  const Sweep s = loadSweepFile(kSmall);
  ASSERT_EQ(s.parameters.size(), 3u);
  EXPECT_EQ(s.runs(), 3u * 2u * 4u);
  EXPECT_EQ(s.parameters[2].values, (std::vector<std::string>{"1", "2", "3", "4"}));
  std::set<std::vector<std::pair<std::string, std::string>>> seen;
  for (std::uint64_t i = 0; i < s.runs(); ++i) seen.insert(sweepPoint(s, i));
  EXPECT_EQ(seen.size(), s.runs());  // every combination once
  const auto p9 = sweepPoint(s, 9);  // 9 = (1 * 2 + 0) * 4 + 1
  EXPECT_EQ(p9[0].second, "10");
  EXPECT_EQ(p9[1].second, "10");
  EXPECT_EQ(p9[2].second, "2");
  EXPECT_THROW(sweepPoint(s, s.runs()), std::invalid_argument);
}

TEST(Sweep, GridsAndSeededDrawsGiveTheirValues) {
  const std::string path = writeSweep(
      "grids",
      "seed: 5\nparameters:\n"
      "  - {key: speed.speed_mps, grid: {from: 5, to: 6, count: 5}}\n"
      "  - {key: initial.lateral_offset_m, grid: {from: -0.5, to: 0.5, step: 0.25}}\n"
      "  - {key: controller.horizon, random: {low: 10, high: 30, count: 50, integer: true}}\n");
  const Sweep s = loadSweepFile(path);
  EXPECT_EQ(s.parameters[0].values, (std::vector<std::string>{"5", "5.25", "5.5", "5.75", "6"}));
  EXPECT_EQ(s.parameters[1].values,
            (std::vector<std::string>{"-0.5", "-0.25", "0", "0.25", "0.5"}));
  ASSERT_EQ(s.parameters[2].values.size(), 50u);
  double mean = 0.0;
  for (const auto& v : s.parameters[2].values) {
    const double h = std::stod(v);
    EXPECT_EQ(h, std::floor(h));
    EXPECT_GE(h, 10.0);
    EXPECT_LE(h, 30.0);
    mean += h / 50.0;
  }
  // Uniform on [10, 30] rounded: mean 20, standard error of 50 draws 20 / sqrt(12 * 50) = 0.82.
  EXPECT_NEAR(mean, 20.0, 4.0 * 0.82);
  // Same seed, same draws; another seed, other draws.
  EXPECT_EQ(loadSweepFile(path).parameters[2].values, s.parameters[2].values);
  const std::string other = writeSweep(
      "grids2",
      "seed: 6\nparameters:\n"
      "  - {key: controller.horizon, random: {low: 10, high: 30, count: 50, integer: true}}\n");
  EXPECT_NE(loadSweepFile(other).parameters[0].values, s.parameters[2].values);
}

TEST(Sweep, BadFilesNameTheFileAndTheField) {
  const std::string unknown =
      writeSweep("unknown", "parameters:\n  - {key: seed, values: [1]}\nsweeep: 1\n");
  EXPECT_NE(loadError(unknown).find(unknown), std::string::npos);
  EXPECT_NE(loadError(unknown).find("sweeep"), std::string::npos);

  const std::string both = writeSweep(
      "both", "parameters:\n  - {key: seed, values: [1], grid: {from: 1, to: 2, step: 1}}\n");
  EXPECT_NE(loadError(both).find("parameters[0].values"), std::string::npos) << loadError(both);

  // A key the scenario does not have: the scenario's strict reader names it.
  const std::string key =
      writeSweep("key", "parameters:\n  - {key: controller.horizont, values: [10]}\n");
  const std::string e = loadError(key);
  EXPECT_NE(e.find(key), std::string::npos) << e;
  EXPECT_NE(e.find("parameters[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("controller.horizont"), std::string::npos) << e;

  // A value out of the scenario's range, only in the third entry of the list.
  const std::string range =
      writeSweep("range", "parameters:\n  - {key: speed.speed_mps, values: [5, 10, 99]}\n");
  EXPECT_NE(loadError(range).find("= 99"), std::string::npos) << loadError(range);
  EXPECT_NE(loadError(range).find("speed.speed_mps"), std::string::npos) << loadError(range);

  const std::string repeated = writeSweep(
      "repeated", "parameters:\n  - {key: seed, values: [1]}\n  - {key: seed, values: [2]}\n");
  EXPECT_NE(loadError(repeated).find("repeats"), std::string::npos);

  const std::string draw =
      writeSweep("draw", "parameters:\n  - {key: traffic_draw, values: [0, 1]}\n");
  EXPECT_NE(loadError(draw).find("randomize"), std::string::npos) << loadError(draw);
}

// Run i of the sweep equals the scenario with the point's values written into the file by hand.
TEST(Sweep, ARunEqualsTheScenarioFileWithItsValuesWrittenIn) {
  const Sweep s = loadSweepFile(kSmall);
  const std::uint64_t index = 9;  // speed 10, q_Y 10, seed 2
  const io::RunRecord rec = runSweepRun(s, index);
  const std::string dir = tempDir("by_hand");
  std::ofstream(dir + "/straight_by_hand.yaml")
      << "name: straight\nplants: [bicycle]\nduration_s: 3\nseed: 2\n"
         "road: {type: straight, length_m: 400}\nspeed: {profile: constant, speed_mps: 10}\n"
         "noise: {position_std_m: 0.2}\ncontroller: {q_diag: [25, 10, 5, 15, 1, 5]}\n";
  io::ScenarioRun run = io::loadScenarioFile(dir + "/straight_by_hand.yaml").runs.front();
  run.spec.name = "small_sweep/9";
  const sim::RunResult r = sim::run(run.vehicle, run.trajectory, run.spec);
  std::string expected = io::summaryJson(run, r, -1);
  expected.pop_back();  // the newline
  EXPECT_EQ(rec.summary_json, expected);
  EXPECT_EQ(rec.seed, 2u);
  EXPECT_EQ(rec.plant, "bicycle");
  // The metrics are those of the summary, and the key depends on the point.
  bool found = false;
  for (const auto& [k, v] : rec.metrics) {
    if (k == "lateral_error_max_m") {
      EXPECT_EQ(v, r.metrics.all.lateral_max_m);
      found = true;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_NE(sweepRecordKey(s, 9).run_key, sweepRecordKey(s, 10).run_key);
  EXPECT_EQ(sweepRecordKey(s, 9).run_key, rec.run_key);
}

TEST(Sweep, EveryShippedSweepLoads) {
  int n = 0;
  for (const auto& e :
       fs::directory_iterator(std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(loadSweepFile(e.path().string()));
    ++n;
  }
  EXPECT_GE(n, 1);
}

TEST(Sweep, TheThreadPoolGivesTheSameRecordsAsOneThread) {
  const Sweep s = loadSweepFile(kSmall);
  const std::vector<std::uint64_t> idx = {0, 5, 11, 17, 23};
  std::map<long long, std::string> one, three;
  runSweep(s, idx, 1, [&](const io::RunRecord& r) { one[r.run_index] = io::recordToJson(r); });
  runSweep(s, idx, 3, [&](const io::RunRecord& r) { three[r.run_index] = io::recordToJson(r); });
  EXPECT_EQ(one.size(), idx.size());
  EXPECT_EQ(one, three);
}

}  // namespace
}  // namespace truckmpc::experiments
