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

namespace truckmpc::io {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(ResultsDb, RowsOfTheSuiteTablesComeBackBitForBit) {
  const std::string path = freshDb("rows");
  const double values[] = {0.1 + 0.2,
                           std::nextafter(1.0, 2.0),
                           std::numeric_limits<double>::denorm_min(),
                           -std::numeric_limits<double>::max(),
                           20.0,
                           -0.0,
                           1.0 / 3.0,
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  std::vector<std::vector<DbValue>> rows;
  for (std::size_t i = 0; i < std::size(values); ++i)
    rows.push_back({"v" + std::to_string(i), values[i]});
  rows.push_back({std::string("nan"), std::numeric_limits<double>::quiet_NaN()});
  {
    ResultsDb db(path);
    db.insertRows("suite_values", {"name", "value"}, rows);
    // A seed's 64 bits in an INTEGER column (as SQLite's signed integer).
    const std::uint64_t seed = 0xfedcba9876543210ull;
    db.insertRows(
        "suite_timing", {"horizon", "mean_us"},
        {{static_cast<long long>(seed), 1.5}, {std::numeric_limits<long long>::min(), DbValue{}}});
  }
  const ResultsDb db = ResultsDb::openReadOnly(path);
  const DbRows got = db.query("SELECT name, value FROM suite_values ORDER BY rowid");
  ASSERT_EQ(got.rows.size(), std::size(values) + 1);
  EXPECT_EQ(got.columns, (std::vector<std::string>{"name", "value"}));
  for (std::size_t i = 0; i < std::size(values); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(std::get<std::string>(got.rows[i][0]), "v" + std::to_string(i));
    ASSERT_TRUE(std::holds_alternative<double>(got.rows[i][1]));
    EXPECT_EQ(bits(std::get<double>(got.rows[i][1])), bits(values[i]));
  }
  EXPECT_TRUE(std::holds_alternative<std::monostate>(got.rows.back()[1]));  // NaN is NULL
  const DbRows t = db.query("SELECT horizon, mean_us FROM suite_timing ORDER BY mean_us DESC");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(static_cast<std::uint64_t>(std::get<long long>(t.rows[0][0])), 0xfedcba9876543210ull);
  EXPECT_EQ(std::get<long long>(t.rows[1][0]), std::numeric_limits<long long>::min());
  EXPECT_TRUE(std::holds_alternative<std::monostate>(t.rows[1][1]));
  // Reading only: a statement that writes is refused, and so are two statements.
  EXPECT_THROW(db.query("DELETE FROM suite_values"), std::invalid_argument);
  EXPECT_THROW(db.query("SELECT 1; SELECT 2"), std::invalid_argument);
}

TEST(ResultsDb, ARowOfTheWrongWidthStoresNothingOfItsBatch) {
  const std::string path = freshDb("width");
  ResultsDb db(path);
  EXPECT_THROW(db.insertRows("suite_values", {"name", "value"},
                             {{std::string("a"), 1.0}, {std::string("b")}}),
               std::runtime_error);
  EXPECT_TRUE(db.query("SELECT * FROM suite_values").rows.empty());  // "a" rolled back
}

// A file of schema version 1 (before the suite's tables): this schema without them.
std::string versionOneFile(const std::string& name) {
  const std::string path = freshDb(name);
  {
    ResultsDb db(path);
    db.insert(record(0, 1.0, 0.5));
  }
  sqlite3* raw = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  const char* sql =
      "DROP TABLE suite_runs; DROP TABLE suite_offset_search; DROP TABLE suite_largest_offset; "
      "DROP TABLE suite_timing; DROP TABLE suite_randomized; DROP TABLE suite_values; "
      "UPDATE schema_version SET version = 1; PRAGMA user_version = 1;";
  EXPECT_EQ(sqlite3_exec(raw, sql, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  return path;
}

TEST(ResultsDb, AVersionOneFileIsReadAsItIsAndMigratedWhenOpenedForWriting) {
  const std::string path = versionOneFile("v1");
  {
    const ResultsDb db = ResultsDb::openReadOnly(path);
    EXPECT_EQ(db.schemaVersion(), 1);
    EXPECT_FALSE(db.hasTable("suite_runs"));
    EXPECT_EQ(db.table("", {"lateral_error_max_m"}).rows.size(), 1u);
  }
  {
    ResultsDb db(path);
    EXPECT_EQ(db.schemaVersion(), 2);
    EXPECT_TRUE(db.hasTable("suite_runs"));
    EXPECT_TRUE(db.has(record(0, 1.0, 0.5).run_key));  // the stored run is kept
    db.insert(record(1, 2.0, 0.25));
  }
  const ResultsDb db = ResultsDb::openReadOnly(path);
  EXPECT_EQ(db.schemaVersion(), 2);
  const DbRows v = db.query("SELECT version FROM schema_version");
  ASSERT_EQ(v.rows.size(), 1u);
  EXPECT_EQ(std::get<long long>(v.rows[0][0]), 2);
  const ResultsTable t = db.table("", {"lateral_error_max_m"});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].back(), "0.5");
  EXPECT_EQ(t.rows[1].back(), "0.25");
}

}  // namespace
}  // namespace truckmpc::io
