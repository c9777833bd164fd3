// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The results database on SQLite 3 (schema: docs/sweeps.md).
#include "truckmpc/io/results_db.hpp"

#include <sqlite3.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "common/detail/file_io.hpp"
#include "truckmpc/common/sha256.hpp"

namespace truckmpc::io {

namespace {

// Version 1 of the schema. Parameters and metrics are key/value rows (a sweep chooses its own
// parameters); the index on (key, value) is the index on the swept parameters.
constexpr const char* kSchema = R"sql(
CREATE TABLE schema_version(version INTEGER NOT NULL);
CREATE TABLE runs(
  id INTEGER PRIMARY KEY,
  run_key TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  batch TEXT NOT NULL,
  run_index INTEGER NOT NULL,
  scenario TEXT NOT NULL,
  variant TEXT NOT NULL,
  plant TEXT NOT NULL,
  seed INTEGER NOT NULL,
  scenario_file TEXT NOT NULL,
  scenario_sha256 TEXT NOT NULL,
  software_version TEXT NOT NULL,
  params_json TEXT NOT NULL,
  summary_json TEXT NOT NULL,
  created_utc TEXT NOT NULL);
CREATE TABLE params(
  run_id INTEGER NOT NULL REFERENCES runs(id),
  key TEXT NOT NULL,
  value REAL,
  text TEXT NOT NULL,
  PRIMARY KEY(run_id, key));
CREATE INDEX params_by_key_value ON params(key, value);
CREATE TABLE metrics(
  run_id INTEGER NOT NULL REFERENCES runs(id),
  name TEXT NOT NULL,
  value REAL,
  PRIMARY KEY(run_id, name));
CREATE INDEX metrics_by_name_value ON metrics(name, value);
CREATE TABLE batch_members(
  batch TEXT NOT NULL,
  run_index INTEGER NOT NULL,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  PRIMARY KEY(batch, run_index));
)sql";

// Version 2 adds the suite's results that its report is written from (docs/sweeps.md): per run
// of the suite what its summary does not hold, and the suite-level results that are not single
// runs. A double's column has no declared type: SQLite then stores the IEEE double as it is, bit
// for bit (a REAL column would store -0.0 as the integer 0); NULL is NaN.
constexpr const char* kSchemaV2 = R"sql(
CREATE TABLE suite_runs(
  run_key TEXT PRIMARY KEY REFERENCES runs(run_key),
  position INTEGER NOT NULL UNIQUE,
  family TEXT NOT NULL,
  time_to_9_9_mps_s,
  end_speed_mps,
  end_longitudinal_m,
  max_speed_mps,
  controller_step_mean_us,
  controller_step_median_us,
  controller_step_p99_us,
  controller_step_max_us,
  sim_wall_time_s,
  real_time_factor);
CREATE TABLE suite_offset_search(
  position INTEGER PRIMARY KEY,
  lateral_accel_limit INTEGER NOT NULL,
  offset_m NOT NULL,
  recovered INTEGER NOT NULL,
  time_to_trajectory_s,
  max_lateral_accel_mps2);
CREATE TABLE suite_largest_offset(
  label TEXT PRIMARY KEY,
  recovered_m,
  recovered_within_ay_m);
CREATE TABLE suite_timing(
  horizon INTEGER PRIMARY KEY,
  mean_us,
  median_us,
  p99_us,
  max_us);
CREATE TABLE suite_randomized(
  batch_position INTEGER NOT NULL,
  batch TEXT NOT NULL,
  run_index INTEGER NOT NULL,
  run_seed INTEGER NOT NULL,
  collisions INTEGER NOT NULL,
  first_collision_s,
  min_time_to_collision_s,
  min_bumper_gap_m,
  min_gap_m,
  min_gap_margin_m,
  safe_distance_violations INTEGER NOT NULL,
  violations_not_cut_in INTEGER NOT NULL,
  emergency_braking_s,
  min_speed_mps,
  qp_failures INTEGER NOT NULL,
  fallback_steps INTEGER NOT NULL,
  ended_in_fallback INTEGER NOT NULL,
  control_steps INTEGER NOT NULL,
  max_abs_long_accel_mps2,
  max_jerk_mps3,
  lateral_error_max_m,
  PRIMARY KEY(batch, run_index));
CREATE TABLE suite_values(
  name TEXT PRIMARY KEY,
  value);
)sql";

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

// An SQL identifier in double quotes.
std::string quoteIdent(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string quoteText(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string softwareVersion() {
  return std::string("truckmpc ") + TRUCKMPC_VERSION;
}

std::string fileSha256(const std::string& path) {
  return sha256Hex(truckmpc::detail::readTextFile(path, "scenario file", {1 << 20, 1 << 20}));
}

std::string runKey(const RunRecord& r, const std::string& extra) {
  // One field per line, each length-prefixed, so no two different inputs give the same text.
  std::string text = "truckmpc run key v1\n";
  auto field = [&text](const std::string& s) { text += std::to_string(s.size()) + ":" + s + "\n"; };
  field(r.kind);
  field(r.software_version);
  field(r.scenario_sha256);
  field(r.plant);
  field(r.variant);
  field(std::to_string(r.seed));
  for (const auto& [k, v] : r.params) {
    field(k);
    field(v);
  }
  field(extra);
  return sha256Hex(text);
}

std::vector<std::pair<std::string, double>> metricsOfSummary(const std::string& summary_json) {
  std::vector<std::pair<std::string, double>> out;
  auto add = [&out](const std::string& name, const nlohmann::ordered_json& v) {
    if (v.is_number()) out.emplace_back(name, v.get<double>());
    if (v.is_null()) out.emplace_back(name, NAN);
  };
  const nlohmann::ordered_json o = nlohmann::ordered_json::parse(summary_json);
  for (auto it = o.begin(); it != o.end(); ++it) {
    // The seed is an input (a column); `parameters` are the run's settings, not metrics.
    if (it.key() == "seed" || it.key() == "parameters") continue;
    if (it->is_object()) {
      for (auto jt = it->begin(); jt != it->end(); ++jt) add(it.key() + "_" + jt.key(), *jt);
    } else {
      add(it.key(), *it);
    }
  }
  return out;
}

std::string recordToJson(const RunRecord& r) {
  nlohmann::ordered_json j;
  j["run_key"] = r.run_key;
  j["kind"] = r.kind;
  j["batch"] = r.batch;
  j["run_index"] = r.run_index;
  j["scenario"] = r.scenario;
  j["variant"] = r.variant;
  j["plant"] = r.plant;
  j["seed"] = r.seed;
  j["scenario_file"] = r.scenario_file;
  j["scenario_sha256"] = r.scenario_sha256;
  j["software_version"] = r.software_version;
  nlohmann::ordered_json p = nlohmann::ordered_json::array();
  for (const auto& [k, v] : r.params) p.push_back({k, v});
  j["params"] = p;
  // The metrics travel inside the summary (text): metricsOfSummary gives the same doubles back.
  j["summary_json"] = r.summary_json;
  return j.dump();
}

RunRecord recordFromJson(const std::string& text) {
  try {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    RunRecord r;
    r.run_key = j.at("run_key").get<std::string>();
    r.kind = j.at("kind").get<std::string>();
    r.batch = j.at("batch").get<std::string>();
    r.run_index = j.at("run_index").get<long long>();
    r.scenario = j.at("scenario").get<std::string>();
    r.variant = j.at("variant").get<std::string>();
    r.plant = j.at("plant").get<std::string>();
    r.seed = j.at("seed").get<unsigned long long>();
    r.scenario_file = j.at("scenario_file").get<std::string>();
    r.scenario_sha256 = j.at("scenario_sha256").get<std::string>();
    r.software_version = j.at("software_version").get<std::string>();
    for (const auto& p : j.at("params"))
      r.params.emplace_back(p.at(0).get<std::string>(), p.at(1).get<std::string>());
    r.summary_json = j.at("summary_json").get<std::string>();
    r.metrics = metricsOfSummary(r.summary_json);
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("a run record is not valid: ") + e.what());
  }
}

struct ResultsDb::Impl {
  sqlite3* db = nullptr;
  std::string path;
  int version = 0;
  ~Impl() {
    if (db) sqlite3_close(db);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(path + ": " + what + ": " + sqlite3_errmsg(db));
  }
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "unknown error";
      sqlite3_free(err);
      throw std::runtime_error(path + ": " + msg);
    }
  }
};

namespace {

// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db) {
    const char* tail = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, &tail) != SQLITE_OK) {
      throw std::invalid_argument(path + ": " + sqlite3_errmsg(db));
    }
    while (tail && *tail && std::isspace(static_cast<unsigned char>(*tail))) ++tail;
    if (tail && *tail) {
      // The destructor does not run for a constructor that throws: finalize here, else the
      // statement outlives it and the connection cannot close (a leak under LeakSanitizer).
      sqlite3_finalize(s_);
      s_ = nullptr;
      throw std::invalid_argument(path + ": only one SQL statement is allowed, got more at '" +
                                  std::string(tail).substr(0, 40) + "'");
    }
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& integer(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Statement& real(int i, double v) {
    if (std::isfinite(v)) {
      sqlite3_bind_double(s_, i, v);
    } else {
      sqlite3_bind_null(s_, i);
    }
    return *this;
  }
  /// Steps once; true while a row is available.
  bool step(const std::string& path) {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(path + ": " + sqlite3_errmsg(db_));
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  sqlite3_stmt* get() const { return s_; }
  std::string column(int i) const {
    const unsigned char* t = sqlite3_column_text(s_, i);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

}  // namespace

ResultsDb::ResultsDb(const std::string& path) : ResultsDb(path, false) {}

ResultsDb ResultsDb::openReadOnly(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::invalid_argument(path +
                                ": no such results database (written by truckmpc sweep, "
                                "montecarlo or suite as DIR/results.sqlite)");
  }
  return ResultsDb(path, true);
}

ResultsDb::ResultsDb(const std::string& path, bool read_only) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &impl_->db, flags, nullptr) != SQLITE_OK) {
    throw std::invalid_argument(path +
                                ": cannot open the results database: " + sqlite3_errmsg(impl_->db));
  }
  sqlite3_busy_timeout(impl_->db, 10000);
  int version = -1;
  try {
    Statement s(impl_->db, "PRAGMA user_version", path);
    if (s.step(path)) version = sqlite3_column_int(s.get(), 0);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": not a results database (" + e.what() + ")");
  }
  bool empty = false;
  {
    Statement s(impl_->db, "SELECT count(*) FROM sqlite_master", path);
    empty = s.step(path) && sqlite3_column_int(s.get(), 0) == 0;
  }
  if (version == 0 && empty && !read_only) {
    impl_->exec("BEGIN IMMEDIATE");
    impl_->exec(kSchema);
    impl_->exec(kSchemaV2);
    impl_->exec("INSERT INTO schema_version VALUES (" + std::to_string(kResultsSchemaVersion) +
                ")");
    impl_->exec("PRAGMA user_version = " + std::to_string(kResultsSchemaVersion));
    impl_->exec("COMMIT");
    version = kResultsSchemaVersion;
  }
  if (version == 1 && !read_only) {
    // Migration 1 -> 2: the suite's tables are added; the tables of version 1 are unchanged.
    impl_->exec("BEGIN IMMEDIATE");
    try {
      impl_->exec(kSchemaV2);
      impl_->exec("UPDATE schema_version SET version = " + std::to_string(kResultsSchemaVersion));
      impl_->exec("PRAGMA user_version = " + std::to_string(kResultsSchemaVersion));
      impl_->exec("COMMIT");
    } catch (...) {
      sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
    version = kResultsSchemaVersion;
  }
  const bool readable_old = read_only && version == 1;
  if (version != kResultsSchemaVersion && !readable_old) {
    throw std::invalid_argument(
        path + ": results schema version " + std::to_string(version) +
        " is not allowed; allowed: " + std::to_string(kResultsSchemaVersion) +
        " (1 is migrated when opened for writing; PRAGMA user_version; docs/sweeps.md)");
  }
  impl_->version = version;
  // Write-ahead log: a commit is one append, not a journal copy and three fsyncs; a committed run
  // survives the process being killed (synchronous NORMAL risks the last commits only on a power
  // loss).
  if (!read_only) {
    impl_->exec("PRAGMA journal_mode = WAL");
    impl_->exec("PRAGMA synchronous = NORMAL");
  }
}

ResultsDb::~ResultsDb() = default;
ResultsDb::ResultsDb(ResultsDb&&) noexcept = default;
ResultsDb& ResultsDb::operator=(ResultsDb&&) noexcept = default;

bool ResultsDb::has(const std::string& run_key) const {
  Statement s(impl_->db, "SELECT 1 FROM runs WHERE run_key = ?1", impl_->path);
  s.text(1, run_key);
  return s.step(impl_->path);
}

std::optional<std::string> ResultsDb::storedSummary(const std::string& run_key) const {
  Statement s(impl_->db, "SELECT summary_json FROM runs WHERE run_key = ?1", impl_->path);
  s.text(1, run_key);
  if (!s.step(impl_->path)) return std::nullopt;
  return s.column(0);
}

void ResultsDb::insert(const RunRecord& r) {
  const std::string& p = impl_->path;
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r.params) params[k] = nlohmann::ordered_json::parse(v);
  impl_->exec("BEGIN IMMEDIATE");
  try {
    Statement run(impl_->db,
                  "INSERT INTO runs(run_key, kind, batch, run_index, scenario, variant, plant, "
                  "seed, scenario_file, scenario_sha256, software_version, params_json, "
                  "summary_json, created_utc) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, "
                  "?11, ?12, ?13, ?14)",
                  p);
    run.text(1, r.run_key).text(2, r.kind).text(3, r.batch).integer(4, r.run_index);
    run.text(5, r.scenario).text(6, r.variant).text(7, r.plant);
    run.integer(8, static_cast<long long>(r.seed)).text(9, r.scenario_file);
    run.text(10, r.scenario_sha256).text(11, r.software_version).text(12, params.dump());
    run.text(13, r.summary_json).text(14, utcNow());
    if (sqlite3_step(run.get()) != SQLITE_DONE) {
      throw std::runtime_error(p + ": run " + r.run_key.substr(0, 12) +
                               " cannot be stored: " + sqlite3_errmsg(impl_->db));
    }
    const long long id = sqlite3_last_insert_rowid(impl_->db);
    Statement par(impl_->db, "INSERT INTO params(run_id, key, value, text) VALUES (?1,?2,?3,?4)",
                  p);
    for (const auto& [k, v] : r.params) {
      const auto j = nlohmann::json::parse(v);
      par.integer(1, id).text(2, k).text(4, v);
      if (j.is_number()) par.real(3, j.get<double>());
      par.step(p);
      par.reset();
    }
    Statement met(impl_->db, "INSERT INTO metrics(run_id, name, value) VALUES (?1, ?2, ?3)", p);
    for (const auto& [k, v] : r.metrics) {
      met.integer(1, id).text(2, k).real(3, v);
      met.step(p);
      met.reset();
    }
    Statement mem(impl_->db,
                  "INSERT OR REPLACE INTO batch_members(batch, run_index, run_id) VALUES (?1, ?2, "
                  "?3)",
                  p);
    mem.text(1, r.batch).integer(2, r.run_index).integer(3, id).step(p);
    impl_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultsDb::addMember(const std::string& batch, long long run_index,
                          const std::string& run_key) {
  Statement mem(impl_->db,
                "INSERT OR REPLACE INTO batch_members(batch, run_index, run_id) SELECT ?1, ?2, id "
                "FROM runs WHERE run_key = ?3",
                impl_->path);
  mem.text(1, batch).integer(2, run_index).text(3, run_key).step(impl_->path);
}

long long ResultsDb::countMembers(const std::string& batch) const {
  Statement s(impl_->db, "SELECT count(*) FROM batch_members WHERE batch = ?1", impl_->path);
  s.text(1, batch).step(impl_->path);
  return sqlite3_column_int64(s.get(), 0);
}

ResultsTable ResultsDb::table(const std::string& where,
                              const std::vector<std::string>& metrics) const {
  const std::string& p = impl_->path;
  auto names = [&](const std::string& sql) {
    std::vector<std::string> out;
    Statement s(impl_->db, sql, p);
    while (s.step(p)) out.push_back(s.column(0));
    return out;
  };
  const std::vector<std::string> keys =
      names("SELECT key FROM params GROUP BY key ORDER BY min(rowid)");
  const std::vector<std::string> mets =
      metrics.empty() ? names("SELECT name FROM metrics GROUP BY name ORDER BY min(rowid)")
                      : metrics;
  std::string sql =
      "SELECT * FROM (SELECT r.id AS id, r.kind AS kind, b.batch AS batch, b.run_index AS "
      "run_index, r.scenario AS scenario, r.variant AS variant, r.plant AS plant, r.seed AS seed";
  const std::set<std::string> fixed = {"id",       "kind",    "batch", "run_index",
                                       "scenario", "variant", "plant", "seed"};
  for (const auto& k : keys) {
    if (fixed.count(k)) continue;  // e.g. a swept `seed`: the column seed holds it
    // A number as a number, a JSON string as its text ('turn/bicycle'), a list as JSON.
    sql +=
        ", (SELECT coalesce(q.value, json_extract(q.text, '$')) FROM params q WHERE q.run_id "
        "= r.id AND q.key = " +
        quoteText(k) + ") AS " + quoteIdent(k);
  }
  for (const auto& m : mets) {
    sql += ", (SELECT q.value FROM metrics q WHERE q.run_id = r.id AND q.name = " + quoteText(m) +
           ") AS " + quoteIdent(m);
  }
  sql += " FROM batch_members b JOIN runs r ON r.id = b.run_id)";
  if (!where.empty()) sql += " WHERE (" + where + "\n)";
  sql += " ORDER BY batch, run_index";
  ResultsTable t;
  std::unique_ptr<Statement> s;
  try {
    s = std::make_unique<Statement>(impl_->db, sql, p);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--where '" + where + "' is not allowed: " + e.what() +
                                "; allowed: an SQL expression over the columns (quote dotted "
                                "names: \"controller.horizon\" > 20)");
  }
  const int n = sqlite3_column_count(s->get());
  for (int i = 0; i < n; ++i) t.columns.emplace_back(sqlite3_column_name(s->get(), i));
  while (s->step(p)) {
    std::vector<std::string> row;
    for (int i = 0; i < n; ++i) {
      if (sqlite3_column_type(s->get(), i) == SQLITE_FLOAT) {
        char b[40];
        std::snprintf(b, sizeof b, "%.9g", sqlite3_column_double(s->get(), i));
        row.emplace_back(b);
      } else {
        row.push_back(s->column(i));
      }
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

int ResultsDb::schemaVersion() const {
  return impl_->version;
}

bool ResultsDb::hasTable(const std::string& name) const {
  Statement s(impl_->db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?1",
              impl_->path);
  s.text(1, name);
  return s.step(impl_->path);
}

void ResultsDb::insertRows(const std::string& table, const std::vector<std::string>& columns,
                           const std::vector<std::vector<DbValue>>& rows) {
  const std::string& p = impl_->path;
  std::string sql = "INSERT INTO " + quoteIdent(table) + "(";
  std::string marks;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    sql += (i ? ", " : "") + quoteIdent(columns[i]);
    marks += (i ? ", ?" : "?") + std::to_string(i + 1);
  }
  sql += ") VALUES (" + marks + ")";
  impl_->exec("BEGIN IMMEDIATE");
  try {
    Statement s(impl_->db, sql, p);
    for (const auto& row : rows) {
      if (row.size() != columns.size()) {
        throw std::runtime_error(p + ": a row of " + std::to_string(row.size()) +
                                 " values for the " + std::to_string(columns.size()) +
                                 " columns of table " + table);
      }
      for (std::size_t i = 0; i < row.size(); ++i) {
        const int k = static_cast<int>(i + 1);
        if (const auto* v = std::get_if<long long>(&row[i])) {
          s.integer(k, *v);
        } else if (const auto* d = std::get_if<double>(&row[i])) {
          // NaN is NULL; an infinity is a REAL as any other double.
          if (std::isnan(*d)) {
            sqlite3_bind_null(s.get(), k);
          } else {
            sqlite3_bind_double(s.get(), k, *d);
          }
        } else if (const auto* t = std::get_if<std::string>(&row[i])) {
          s.text(k, *t);
        } else {
          sqlite3_bind_null(s.get(), k);
        }
      }
      s.step(p);
      s.reset();
    }
    impl_->exec("COMMIT");
  } catch (...) {
    sqlite3_exec(impl_->db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultsDb::endWriteAheadLog() {
  impl_->exec("PRAGMA journal_mode = DELETE");
}

DbRows ResultsDb::query(const std::string& sql) const {
  const std::string& p = impl_->path;
  Statement s(impl_->db, sql, p);
  if (!sqlite3_stmt_readonly(s.get())) {
    throw std::invalid_argument(p + ": only a statement that reads is allowed, got '" +
                                sql.substr(0, 40) + "'");
  }
  DbRows out;
  const int n = sqlite3_column_count(s.get());
  for (int i = 0; i < n; ++i) out.columns.emplace_back(sqlite3_column_name(s.get(), i));
  while (s.step(p)) {
    std::vector<DbValue> row;
    row.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      switch (sqlite3_column_type(s.get(), i)) {
        case SQLITE_INTEGER:
          row.emplace_back(static_cast<long long>(sqlite3_column_int64(s.get(), i)));
          break;
        case SQLITE_FLOAT:
          row.emplace_back(sqlite3_column_double(s.get(), i));
          break;
        case SQLITE_NULL:
          row.emplace_back(std::monostate{});
          break;
        default:
          row.emplace_back(s.column(i));
          break;
      }
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace truckmpc::io
