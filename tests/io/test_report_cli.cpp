// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// `truckmpc report DB --out FILE` refuses a database that is not a suite's: one line on stderr
// naming the file and what is wrong, exit code 2, nothing written. (The report it writes from a
// suite's database is checked against the report from memory in
// tests/experiments/test_suite.cpp.)

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/cli_runner.hpp"
#include "support/temp_dir.hpp"
#include "truckmpc/io/results_db.hpp"

namespace {

namespace fs = std::filesystem;
using truckmpc::testing::Outcome;
using truckmpc::testing::q;
using truckmpc::testing::runCli;
using truckmpc::testing::TempDir;

void sql(const std::string& path, const std::string& statements) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(raw, statements.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(raw);
  sqlite3_close(raw);
}

// Runs `truckmpc report DB --out DIR/report.md --results-json DIR/results.json` and checks the
// refusal: exit code 2, one line naming the database and containing `what`, no file written.
void expectRefused(const TempDir& dir, const std::string& db, const std::string& what) {
  const std::string out = dir / "report.md", json = dir / "results.json";
  const Outcome o =
      runCli(dir, "report " + q(db) + " --out " + q(out) + " --results-json " + q(json));
  EXPECT_EQ(o.code, 2) << o.err;
  EXPECT_EQ(o.errLines(), 1) << o.err;
  EXPECT_EQ(o.err.rfind("truckmpc report: error: " + db + ": ", 0), 0u) << o.err;
  EXPECT_NE(o.err.find(what), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(json));
}

TEST(ReportCli, ADatabaseWithoutOneOfTheSuiteTablesIsRefused) {
  TempDir dir;
  const std::string db = dir / "results.sqlite";
  { truckmpc::io::ResultsDb created(db); }
  sql(db, "DROP TABLE suite_timing");
  expectRefused(dir, db, "table 'suite_timing' is missing");
}

TEST(ReportCli, ADatabaseOfAnotherSchemaVersionIsRefused) {
  TempDir dir;
  const std::string db = dir / "results.sqlite";
  { truckmpc::io::ResultsDb created(db); }
  sql(db, "PRAGMA user_version = 7");
  expectRefused(dir, db, "results schema version 7 is not allowed");
  // Version 1 (before the suite's tables) is read by `results` but holds no suite.
  const std::string v1 = dir / "v1.sqlite";
  { truckmpc::io::ResultsDb created(v1); }
  sql(v1,
      "DROP TABLE suite_runs; DROP TABLE suite_offset_search; DROP TABLE suite_largest_offset; "
      "DROP TABLE suite_timing; DROP TABLE suite_randomized; DROP TABLE suite_values; "
      "UPDATE schema_version SET version = 1; PRAGMA user_version = 1;");
  expectRefused(dir, v1, "results schema version 1 holds no suite results");
}

TEST(ReportCli, ADatabaseWithoutASuiteOrAbsentOrForeignIsRefused) {
  TempDir dir;
  const std::string db = dir / "results.sqlite";
  { truckmpc::io::ResultsDb created(db); }  // every table, no suite (as a sweep's database)
  expectRefused(dir, db, "table suite_runs is empty");
  expectRefused(dir, dir / "absent.sqlite", "no such results database");
  const std::string text = dir / "text.sqlite";
  std::ofstream(text) << "not a database\n";
  expectRefused(dir, text, "results database");
}

}  // namespace
