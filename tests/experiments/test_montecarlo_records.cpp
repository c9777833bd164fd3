// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// A Monte Carlo run stored as a record (the results database, a Dask worker's answer) rebuilds
// its row exactly: runs.csv and summary.json from the rebuilt rows are byte for byte those of
// the rows that were run, so a resumed batch writes the files of an uninterrupted one.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/experiments/records.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::experiments {
namespace {

const std::string kScenario =
    std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml";

TEST(MonteCarloRecords, ARecordRebuildsItsRowExactly) {
  const io::ScenarioRun base = loadMonteCarloBase(kScenario, "bicycle");
  MonteCarloOptions o;
  o.seed = 7;
  o.runs = 8;
  o.jobs = 2;
  const std::vector<MonteCarloRow> rows = runMonteCarlo(base, o);
  std::vector<MonteCarloRow> rebuilt;
  int brakes = 0, cut_ins = 0;
  for (const auto& row : rows) {
    // Through the text a worker sends and back, as the database reads it.
    const io::RunRecord r =
        io::recordFromJson(io::recordToJson(monteCarloRecord(base, kScenario, "sha", o.seed, row)));
    rebuilt.push_back(monteCarloRowFromRecord(base, o.seed, r));
    brakes += static_cast<int>(row.draw.brakes.size());
    cut_ins += row.draw.cut_in.present;
    // Full precision: the minima summary.json reports are the same doubles.
    EXPECT_EQ(rebuilt.back().metrics.min_gap_m, row.metrics.min_gap_m) << row.index;
    EXPECT_EQ(rebuilt.back().metrics.emergency_braking_s, row.metrics.emergency_braking_s);
    EXPECT_EQ(rebuilt.back().draw.lead_gap_m, row.draw.lead_gap_m);
  }
  ASSERT_GT(brakes, 0);  // the batch exercises the brake and cut-in columns
  ASSERT_GT(cut_ins, 0);
  EXPECT_EQ(runsCsv(base, rebuilt), runsCsv(base, rows));
  EXPECT_EQ(summaryJson(base, o, rebuilt), summaryJson(base, o, rows));
}

TEST(MonteCarloRecords, ARecordThatIsNotAWholeRowIsRefused) {
  const io::ScenarioRun base = loadMonteCarloBase(kScenario, "bicycle");
  const MonteCarloRow row = runMonteCarloRun(base, 3, 1);
  io::RunRecord r = monteCarloRecord(base, kScenario, "sha", 3, row);
  io::RunRecord missing = r;
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.summary_json);
  j.erase("min_gap_m");
  missing.summary_json = j.dump();
  EXPECT_THROW(monteCarloRowFromRecord(base, 3, missing), std::invalid_argument);
  io::RunRecord not_json = r;
  not_json.summary_json = "{";
  EXPECT_THROW(monteCarloRowFromRecord(base, 3, not_json), std::invalid_argument);
  // A field the rows of this scenario do not have (a record of another one): not rebuilt.
  io::RunRecord extra = r;
  j = nlohmann::ordered_json::parse(r.summary_json);
  j["unknown"] = 1;
  extra.summary_json = j.dump();
  EXPECT_THROW(monteCarloRowFromRecord(base, 3, extra), std::invalid_argument);
}

TEST(MonteCarloRecords, TheBaseLoaderRefusesWhatMontecarloCannotRun) {
  EXPECT_THROW(loadMonteCarloBase(kScenario, "tricycle"), std::invalid_argument);
  EXPECT_THROW(
      loadMonteCarloBase(std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/straight.yaml", ""),
      std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::experiments
