// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The results database (DIR/results.sqlite, SQLite 3): one row per run of a sweep, a Monte Carlo
/// batch or the suite — its parameters, its metrics, the software version and the scenario
/// file's hash. A run is identified by its inputs (RunRecord::run_key); a run whose key is
/// already stored is not run again, which is how an interrupted sweep resumes. The schema (and
/// its version, kSchemaVersion, in `PRAGMA user_version` and the schema_version table) is in
/// docs/sweeps.md. Every insert is its own transaction: a run is stored whole or not at all.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace truckmpc::io {

/// The schema's version. Version 2 adds the suite's tables (suite_*) to version 1's: a version-1
/// file opened for writing is migrated (the tables added, nothing else changed), one opened
/// read-only is read as it is; any other version is refused.
inline constexpr int kResultsSchemaVersion = 2;

/// The software version stored with every run (CMake's project version).
std::string softwareVersion();

/// One run as it is stored.
struct RunRecord {
  std::string run_key;      ///< SHA-256 of the run's inputs (see runKey)
  std::string kind;         ///< "sweep", "montecarlo" or "suite"
  std::string batch;        ///< the sweep's name, "montecarlo:<scenario>/<plant>/seed=<S>", "suite"
  long long run_index = 0;  ///< the run's index in its batch [-]
  std::string scenario, variant, plant;
  unsigned long long seed = 0;  ///< the run's seed [-]
  std::string scenario_file;    ///< the path given
  std::string scenario_sha256;  ///< SHA-256 of the scenario file's bytes
  std::string software_version;
  /// The varied parameters: dotted key -> value as JSON text ("0.5", "20", "\"bicycle\"").
  std::vector<std::pair<std::string, std::string>> params;
  /// The metrics: name -> value (NaN stored as NULL).
  std::vector<std::pair<std::string, double>> metrics;
  std::string summary_json;  ///< the run's summary (JSON text), as summary.json would hold it
};

/// SHA-256 of a file's bytes (a scenario file of at most 1 MiB); throws std::invalid_argument
/// naming the file.
std::string fileSha256(const std::string& path);

/// The key of a run: SHA-256 over the kind, the software version, the scenario's hash, the plant,
/// the variant, the seed and the parameters in order (and `extra`, e.g. a traffic-draw index).
std::string runKey(const RunRecord& r, const std::string& extra);

/// The numeric metrics of a summary object (JSON text): every top-level number, and the numbers
/// of nested objects as "<object>_<key>" (e.g. manoeuvre_lateral_error_max_m); null -> NaN.
std::vector<std::pair<std::string, double>> metricsOfSummary(const std::string& summary_json);

/// A record as one line of JSON (the metrics travel inside summary_json), and back; what a
/// distributed worker sends (`truckmpc sweep FILE --index I --record`). Doubles are written so
/// that they read back to the same bits. recordFromJson throws std::invalid_argument.
std::string recordToJson(const RunRecord& r);
RunRecord recordFromJson(const std::string& text);

/// A table read back (ResultsDb::table): column names and cells as text ("" for NULL).
struct ResultsTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

/// A cell of a table read or written by ResultsDb::query and insertRows: NULL, an integer, a
/// double (stored as SQLite's REAL, an IEEE double: read back bit for bit; NaN is stored as
/// NULL) or text.
using DbValue = std::variant<std::monostate, long long, double, std::string>;

/// Rows read back by ResultsDb::query, each cell with the type SQLite stored.
struct DbRows {
  std::vector<std::string> columns;
  std::vector<std::vector<DbValue>> rows;
};

/// An open results database. Not thread-safe: one writer (the command's main thread).
class ResultsDb {
 public:
  /// Opens (creating it and its schema when absent) `path`; throws std::invalid_argument naming
  /// the file for a file that is not a results database of this schema version.
  explicit ResultsDb(const std::string& path);
  /// Opens an existing database read-only; throws std::invalid_argument when absent or foreign.
  static ResultsDb openReadOnly(const std::string& path);
  ~ResultsDb();
  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;

  /// Whether a run of this key is stored.
  bool has(const std::string& run_key) const;
  /// The summary_json of the stored run `run_key`; std::nullopt when no run of that key is
  /// stored (a resumed Monte Carlo batch rebuilds its rows from it).
  std::optional<std::string> storedSummary(const std::string& run_key) const;
  /// Stores a run and its membership of (batch, run_index), in one transaction. Throws
  /// std::runtime_error when the key is already stored (a run is stored exactly once).
  void insert(const RunRecord& r);
  /// Records that run `run_key` (already stored) is run `run_index` of `batch` (a skipped run of
  /// a resumed or edited sweep).
  void addMember(const std::string& batch, long long run_index, const std::string& run_key);
  /// Runs stored for `batch` [-].
  long long countMembers(const std::string& batch) const;

  /// The runs as a table: id, kind, batch, run_index, scenario, variant, plant, seed, one column
  /// per parameter key (named as the key), one per metric of `metrics` (all metrics when empty),
  /// filtered by the SQL expression `where` over those columns (empty: every run), ordered by
  /// batch and run_index. Throws std::invalid_argument naming the expression when SQLite rejects
  /// it.
  ResultsTable table(const std::string& where, const std::vector<std::string>& metrics) const;

  /// The schema version of the file (PRAGMA user_version): kResultsSchemaVersion, or 1 for an
  /// older file opened read-only.
  int schemaVersion() const;
  /// Whether the file has a table `name`.
  bool hasTable(const std::string& name) const;
  /// Inserts `rows` (each one value per column of `columns`) into `table`, all in one
  /// transaction (stored whole or not at all). Throws std::runtime_error naming the file.
  void insertRows(const std::string& table, const std::vector<std::string>& columns,
                  const std::vector<std::vector<DbValue>>& rows);
  /// Ends the write-ahead log: the file is then complete on its own (no -wal or -shm file beside
  /// it, none created by a reader), e.g. to be copied to another machine. A later writer turns
  /// the log on again.
  void endWriteAheadLog();
  /// Runs one SQL statement that reads (a SELECT) and returns its rows. Throws
  /// std::invalid_argument naming the file when SQLite rejects it.
  DbRows query(const std::string& sql) const;

 private:
  struct Impl;
  ResultsDb(const std::string& path, bool read_only);
  std::unique_ptr<Impl> impl_;
};

}  // namespace truckmpc::io
