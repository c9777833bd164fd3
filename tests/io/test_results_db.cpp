// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The results database: a run is stored once, whole, read back with the same bits; the schema
// version is checked; the table filters with an SQL condition; records survive the JSON line of
// the distributed path bit for bit.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "truckmpc/io/results_db.hpp"

namespace truckmpc::io {
namespace {

namespace fs = std::filesystem;

std::string freshDb(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("truckmpc_test_db_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return (d / "results.sqlite").string();
}

RunRecord record(long long index, double q, double metric) {
  RunRecord r;
  r.kind = "sweep";
  r.batch = "b";
  r.run_index = index;
  r.scenario = "straight";
  r.plant = "bicycle";
  r.seed = 3;
  r.scenario_file = "scenarios/straight.yaml";
  r.scenario_sha256 = std::string(64, 'a');
  r.software_version = softwareVersion();
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", q);
  r.params = {{"controller.q_diag.1", b}, {"plants", "[\"bicycle\"]"}, {"road", "\"turn\""}};
  r.run_key = runKey(r, "");
  std::snprintf(b, sizeof b, "%.17g", metric);
  r.summary_json = std::string("{\"run\":\"x\",\"seed\":3,\"lateral_error_max_m\":") + b +
                   ",\"min_gap_m\":null,\"manoeuvre\":{\"lateral_error_max_m\":0.25},"
                   "\"parameters\":{\"horizon\":18}}";
  r.metrics = metricsOfSummary(r.summary_json);
  return r;
}

TEST(ResultsDb, MetricsOfASummaryAreItsNumbersWithNestedObjectsFlattened) {
  const auto m = metricsOfSummary(record(0, 1.0, 0.125).summary_json);
  ASSERT_EQ(m.size(), 3u);  // seed and parameters are inputs, "run" is text
  EXPECT_EQ(m[0].first, "lateral_error_max_m");
  EXPECT_EQ(m[0].second, 0.125);
  EXPECT_EQ(m[1].first, "min_gap_m");
  EXPECT_TRUE(std::isnan(m[1].second));
  EXPECT_EQ(m[2].first, "manoeuvre_lateral_error_max_m");
}

TEST(ResultsDb, ARunIsStoredOnceAndReadBackWithItsBits) {
  const std::string path = freshDb("once");
  const double q = 0.1 + 0.2;  // not a short decimal: its 17 digits must survive
  const double metric = 1.0 / 3.0;
  {
    ResultsDb db(path);
    const RunRecord r = record(0, q, metric);
    EXPECT_FALSE(db.has(r.run_key));
    db.insert(r);
    EXPECT_TRUE(db.has(r.run_key));
    EXPECT_THROW(db.insert(r), std::runtime_error);  // never twice
    db.insert(record(1, 2.0, 0.5));
    EXPECT_EQ(db.countMembers("b"), 2);
  }
  // Read back with SQLite itself, not through the class.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw,
                               "SELECT p.value, m.value, (SELECT count(*) FROM runs) FROM runs r "
                               "JOIN params p ON p.run_id = r.id AND p.key = "
                               "'controller.q_diag.1' JOIN metrics m ON m.run_id = r.id AND "
                               "m.name = 'lateral_error_max_m' WHERE r.run_index = 0",
                               -1, &s, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_double(s, 0), q);
  EXPECT_EQ(sqlite3_column_double(s, 1), metric);
  EXPECT_EQ(sqlite3_column_int(s, 2), 2);
  sqlite3_finalize(s);
  ASSERT_EQ(sqlite3_prepare_v2(raw, "PRAGMA user_version", -1, &s, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(s, 0), kResultsSchemaVersion);
  sqlite3_finalize(s);
  sqlite3_close(raw);
}

TEST(ResultsDb, TheTableFiltersWithAnSqlCondition) {
  const std::string path = freshDb("table");
  {
    ResultsDb db(path);
    for (int i = 0; i < 4; ++i) db.insert(record(i, 10.0 * i, 0.1 * i));
  }
  const ResultsDb db = ResultsDb::openReadOnly(path);
  const ResultsTable all = db.table("", {"lateral_error_max_m"});
  ASSERT_EQ(all.rows.size(), 4u);
  const ResultsTable some = db.table("\"controller.q_diag.1\" >= 20", {"lateral_error_max_m"});
  ASSERT_EQ(some.rows.size(), 2u);
  EXPECT_EQ(some.columns.back(), "lateral_error_max_m");
  EXPECT_EQ(some.rows[0].back(), "0.2");
  // A text value is its text, a list its JSON (a string once showed with its JSON quotes).
  EXPECT_EQ(db.table("road = 'turn' AND plants = '[\"bicycle\"]'", {}).rows.size(), 4u);
  EXPECT_THROW(db.table("no_such_column > 1", {}), std::invalid_argument);
  EXPECT_THROW(db.table("1); DROP TABLE runs; SELECT (1", {}), std::invalid_argument);
}

TEST(ResultsDb, AForeignFileOrAnotherSchemaVersionIsRefused) {
  const std::string text = freshDb("foreign");
  std::ofstream(text) << "not a database\n";
  EXPECT_THROW(ResultsDb{text}, std::invalid_argument);
  EXPECT_THROW(ResultsDb::openReadOnly(freshDb("absent")), std::invalid_argument);
  const std::string other = freshDb("version");
  { ResultsDb db(other); }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  try {
    ResultsDb db(other);
    ADD_FAILURE() << "version 99 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
}

TEST(ResultsDb, ARecordSurvivesItsJsonLineBitForBit) {
  const RunRecord r = record(7, 0.1 + 0.2, std::nextafter(1.0, 2.0));
  const RunRecord back = recordFromJson(recordToJson(r));
  EXPECT_EQ(back.run_key, r.run_key);
  EXPECT_EQ(back.params, r.params);
  EXPECT_EQ(back.summary_json, r.summary_json);
  ASSERT_EQ(back.metrics.size(), r.metrics.size());
  for (std::size_t i = 0; i < r.metrics.size(); ++i) {
    EXPECT_EQ(std::memcmp(&back.metrics[i].second, &r.metrics[i].second, sizeof(double)), 0);
  }
  EXPECT_THROW(recordFromJson("{\"run_key\": 1}"), std::invalid_argument);
}

TEST(ResultsDb, TheKeyChangesWithEveryInput) {
  const RunRecord r = record(0, 1.0, 0.0);
  RunRecord o = r;
  o.scenario_sha256[0] = 'b';
  EXPECT_NE(runKey(o, ""), r.run_key);
  o = r;
  o.params[0].second = "1.5";
  EXPECT_NE(runKey(o, ""), r.run_key);
  o = r;
  o.software_version += "x";
  EXPECT_NE(runKey(o, ""), r.run_key);
  EXPECT_NE(runKey(r, "index=1"), r.run_key);
  // Length-prefixed fields: moving text between two fields changes the key.
  o = r;
  o.plant = "bicycl";
  o.variant = "e" + o.variant;
  EXPECT_NE(runKey(o, ""), r.run_key);
}

}  // namespace
}  // namespace truckmpc::io
