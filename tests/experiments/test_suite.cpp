// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The experiment suite's targets: each target's `holds` is its measured value against its limit,
// and the global targets are recomputed here from the runs' own summaries in results.json (the
// lateral acceleration is plant truth: the largest |a_y| over every 1 ms plant step of a run).

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "experiments/detail/suite_report.hpp"
#include "support/cli_runner.hpp"
#include "support/temp_dir.hpp"
#include "truckmpc/experiments/suite.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::experiments {
namespace {

using Json = nlohmann::json;

// ctest runs every test in its own process, so the suite (its longest run) is run by one test
// only, which checks everything below.
struct SuiteOutput {
  Json results;
  std::string report;
};

const SuiteOutput& suiteOutput() {
  static const SuiteOutput out = [] {
    const std::string dir =
        ::testing::TempDir() + "truckmpc_test_suite_" + std::to_string(::getpid());
    SuiteOptions o;
    o.scenarios_dir = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios";
    o.out_dir = dir;
    o.write_runs = false;
    runSuite(o);
    SuiteOutput s;
    std::ifstream(dir + "/results.json") >> s.results;
    std::ostringstream md;
    md << std::ifstream(dir + "/report.md").rdbuf();
    s.report = md.str();
    std::filesystem::remove_all(dir);
    return s;
  }();
  return out;
}

const Json* findTarget(const Json& targets, const std::string& prefix) {
  for (const auto& t : targets) {
    if (t["target"].get<std::string>().rfind(prefix, 0) == 0) return &t;
  }
  return nullptr;
}

// The thesis experiments on the thesis truck (the suite repeats them on the realistic truck, and
// runs the traffic scenarios of issue 10, both prefixed).
bool thesisTruckRun(const Json& e) {
  const std::string run = e["run"].get<std::string>();
  // Traffic (issue 10), the starts, stops and manoeuvres and the OpenDRIVE lanes (issue 11), the
  // speed range and large initial errors (issue 13) have their own sections and targets.
  for (const char* family : {"realistic_truck/", "traffic/", "starts/", "roads/", "recovery/"}) {
    if (run.rfind(family, 0) == 0) return false;
  }
  return true;
}

bool trafficRun(const Json& e) {
  return e["run"].get<std::string>().rfind("traffic/", 0) == 0;
}

void expectHoldsIsTheValueAgainstTheLimit() {
  const Json& targets = suiteOutput().results["targets"];
  ASSERT_GE(targets.size(), 10u);
  for (const auto& t : targets) {
    SCOPED_TRACE(t["target"].get<std::string>());
    const bool holds = t["holds"].get<bool>();
    if (t["value"].is_null()) {
      EXPECT_FALSE(holds) << "a target that was not measured cannot hold";
      continue;
    }
    const double v = t["value"].get<double>(), limit = t["limit"].get<double>();
    EXPECT_EQ(holds, t["at_most"].get<bool>() ? v <= limit : v >= limit) << v << " vs " << limit;
    // The report prints the same verdict in the same row.
    const std::string row = "| " + t["target"].get<std::string>() + " | " +
                            t["measured"].get<std::string>() + " | " +
                            (holds ? "holds" : "**missed**") + " |";
    EXPECT_NE(suiteOutput().report.find(row), std::string::npos) << row;
  }
}

void expectTableTargetsAreTheFourWheelRunsMaxima() {
  const Json& r = suiteOutput().results;
  for (const auto& [scenario, prefix] : {std::pair{"straight", "straight: lateral max"},
                                         std::pair{"lane_change", "lane change: lateral max"},
                                         std::pair{"turn", "turn: lateral max"}}) {
    SCOPED_TRACE(scenario);
    const Json* t = findTarget(r["targets"], prefix);
    ASSERT_NE(t, nullptr);
    int found = 0;
    for (const auto& e : r["experiments"]) {
      if (!thesisTruckRun(e) || e["scenario"] != scenario || e["variant"] != "" ||
          e["plant"] != "four_wheel")
        continue;
      ++found;
      EXPECT_EQ((*t)["value"].get<double>(), e["lateral_error_max_m"].get<double>());
    }
    EXPECT_EQ(found, 1);
  }
}

void expectGlobalTargetsRecomputedFromTheRunSummaries() {
  const Json& r = suiteOutput().results;
  int violations = 0, failures = 0;
  double worst_ay = 0.0;
  std::string worst_ay_run;
  for (const auto& e : r["experiments"]) {
    if (!thesisTruckRun(e)) continue;
    violations += e["safe_distance_violations"].get<int>();
    failures += e["qp_failures"].get<int>();
    const Json& p = e["parameters"];
    const bool noisy = p["position_noise_std_m"].get<double>() > 0.0;
    const bool ay_off_offset =
        e["scenario"] == "offset_start" && !p["lateral_accel_limit"].get<bool>();
    if (!noisy && !ay_off_offset && e["max_lateral_accel_mps2"].get<double>() > worst_ay) {
      worst_ay = e["max_lateral_accel_mps2"].get<double>();
      worst_ay_run = e["run"].get<std::string>();
    }
  }
  const Json* tv = findTarget(r["targets"], "zero safe-distance violations");
  const Json* tf = findTarget(r["targets"], "zero QP failures");
  const Json* ta = findTarget(r["targets"], "lateral acceleration <= 2");
  ASSERT_TRUE(tv && tf && ta);
  EXPECT_EQ((*tv)["value"].get<double>(), violations);
  EXPECT_EQ((*tf)["value"].get<double>(), failures);
  // The a_y target is the largest plant-step |a_y| of the runs it covers, and names that run.
  // It is a known miss when this was written (6.06 m/s² in lane_change_into_traffic/four_wheel,
  // see test_shipped_closed_loops.cpp): this test checks that the number is the truth and the
  // verdict follows from it, not that the target holds.
  EXPECT_EQ((*ta)["value"].get<double>(), worst_ay);
  EXPECT_NE((*ta)["measured"].get<std::string>().find("(" + worst_ay_run + ")"), std::string::npos)
      << (*ta)["measured"];
  EXPECT_EQ((*ta)["holds"].get<bool>(), worst_ay <= 2.0);
}

// Issue 10: the traffic runs' collision target is the sum of their summaries' collisions, a
// collided run is marked in the report, and its summary says how it ended.
void expectTrafficTargetsFromTheRunSummaries() {
  const Json& r = suiteOutput().results;
  int collisions = 0, runs = 0;
  for (const auto& e : r["experiments"]) {
    if (!trafficRun(e)) continue;
    ++runs;
    collisions += e["collisions"].get<int>();
    EXPECT_EQ(e["end"].get<std::string>(),
              e["collisions"].get<int>() > 0 ? "collision" : "completed")
        << e["run"];
    const std::string row = "| " + e["run"].get<std::string>() + " | " +
                            (e["collisions"].get<int>() > 0 ? "**collision**" : "completed") + " |";
    EXPECT_NE(suiteOutput().report.find(row), std::string::npos) << row;
  }
  EXPECT_EQ(runs, 8) << "four traffic scenarios on two plants";
  const Json* tc = findTarget(r["targets"], "traffic scenarios: zero collisions");
  ASSERT_NE(tc, nullptr);
  EXPECT_EQ((*tc)["value"].get<double>(), collisions);
}

// Issue 13: the sigma = 0.5 m estimator targets are the worst of the five EKF runs' summaries
// (the lateral mean of the worst seed, the largest maximum and plant-step |a_y|, |a_x|).
void expectNoiseTargetsFromTheRunSummaries() {
  const Json& r = suiteOutput().results;
  double mean = 0.0, max = 0.0, ay = 0.0, ax = 0.0;
  int runs = 0;
  for (const auto& e : r["experiments"]) {
    if (!thesisTruckRun(e) || e["scenario"] != "noise" || e["plant"] != "four_wheel" ||
        e["variant"].get<std::string>().rfind("ekf_sigma_0.5_seed_", 0) != 0)
      continue;
    ++runs;
    EXPECT_EQ(e["parameters"]["estimator"], "ekf");
    EXPECT_TRUE(e["estimation"]["gnss_position"]["nis_mean"].is_number());
    mean = std::max(mean, e["lateral_error_mean_m"].get<double>());
    max = std::max(max, e["lateral_error_max_m"].get<double>());
    ay = std::max(ay, e["max_lateral_accel_mps2"].get<double>());
    ax = std::max(ax, e["max_abs_long_accel_mps2"].get<double>());
  }
  EXPECT_EQ(runs, 5);
  const std::string w = "noise σ = 0.5 m, EKF (five seeds): ";
  const std::pair<const char*, double> expected[] = {{"lateral mean", mean},
                                                     {"lateral max", max},
                                                     {"max lateral acceleration", ay},
                                                     {"max longitudinal acceleration", ax}};
  for (const auto& [what, value] : expected) {
    const Json* t = findTarget(r["targets"], w + what);
    ASSERT_NE(t, nullptr) << what;
    EXPECT_EQ((*t)["value"].get<double>(), value) << what;
  }
}

TEST(SuiteTargets, HoldIsTheValueAgainstTheLimitAndTheValuesAreTheRunsTruth) {
  {
    SCOPED_TRACE("holds = value against limit");
    expectHoldsIsTheValueAgainstTheLimit();
  }
  {
    SCOPED_TRACE("table 6.1 targets");
    expectTableTargetsAreTheFourWheelRunsMaxima();
  }
  {
    SCOPED_TRACE("global targets");
    expectGlobalTargetsRecomputedFromTheRunSummaries();
  }
  {
    SCOPED_TRACE("traffic targets");
    expectTrafficTargetsFromTheRunSummaries();
  }
  {
    SCOPED_TRACE("noise targets");
    expectNoiseTargetsFromTheRunSummaries();
  }
}

// Issue 14 item 3: the report is generated from the database. The whole suite is run once; the
// report rendered from its results in memory (as report.md was written before it came from the
// database) must equal, byte for byte, the report from the database they were stored in — and
// so must results.json (every summary's numbers at full precision) and timing.json. Then the
// report must follow what the database holds.
TEST(SuiteReport, FromTheDatabaseIsTheReportFromMemoryByteForByte) {
  truckmpc::testing::TempDir dir;
  SuiteOptions o;
  o.scenarios_dir = std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios";
  o.out_dir = dir / "suite";
  o.write_runs = false;
  const std::string db = dir / "results.sqlite";
  const detail::SuiteReportBothWays both = detail::suiteReportBothWays(o, db);
  EXPECT_GE(both.stored_runs, 200);
  EXPECT_EQ(both.from_db.report_md, both.from_memory.report_md);
  EXPECT_EQ(both.from_db.results_json, both.from_memory.results_json);
  EXPECT_EQ(both.from_db.timing_json, both.from_memory.timing_json);
  const Json results = Json::parse(both.from_db.results_json);
  EXPECT_EQ(static_cast<long long>(results["experiments"].size()), both.stored_runs);
  for (const char* section :
       {"## Table 6.1", "## Table 6.2", "## Table 6.3", "## State estimation under noise",
        "## Section 6.3", "## Section 6.4", "## Safety in traffic", "## Starts, stops",
        "## Figure 5.2", "## The same experiments on the realistic truck", "## Targets",
        "Randomized traffic"}) {
    EXPECT_NE(both.from_db.report_md.find(section), std::string::npos) << section;
  }

  // `truckmpc report` writes the same three files from the database alone.
  const truckmpc::testing::Outcome cli = truckmpc::testing::runCli(
      dir, "report " + truckmpc::testing::q(db) + " --out " + truckmpc::testing::q(dir / "r.md") +
               " --results-json " + truckmpc::testing::q(dir / "r.json") + " --timing-json " +
               truckmpc::testing::q(dir / "t.json"));
  EXPECT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(truckmpc::testing::readFile(dir / "r.md"), both.from_db.report_md);
  EXPECT_EQ(truckmpc::testing::readFile(dir / "r.json"), both.from_db.results_json);
  EXPECT_EQ(truckmpc::testing::readFile(dir / "t.json"), both.from_db.timing_json);

  // The report is what the database holds: edit a suite-level value, a timing row and a
  // randomized-traffic row, and the report shows the edits.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw,
                         "UPDATE suite_values SET value = 1234.56 WHERE name = 'wall_time_s';"
                         "UPDATE suite_timing SET median_us = 9999.0 WHERE horizon = 18;"
                         "UPDATE suite_randomized SET collisions = 1 WHERE batch_position = 0 AND "
                         "run_index = 0;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(raw);
  sqlite3_close(raw);
  const std::string edited = suiteReportFromDb(db).report_md;
  EXPECT_NE(edited.find("Suite wall time: 1234.6 s on this machine."), std::string::npos);
  EXPECT_NE(edited.find("| 18 | 20000 µs | 9999.0 µs |"), std::string::npos);
  EXPECT_NE(edited.find("| randomized traffic: no run with a collision | 1 | **missed** |"),
            std::string::npos);
}

}  // namespace
}  // namespace truckmpc::experiments
