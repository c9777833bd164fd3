// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/experiments/records.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace truckmpc::experiments {

namespace {

int brakeColumnSets(const io::TrafficRandomization& r) {
  return r.brake.count.hi;
}

// The columns of runs.csv after index and run_seed, in the file's order: one list for the
// writer (runsCsvCells) and the reader (monteCarloRowFromRecord) of a row. Row is MonteCarloRow
// or const MonteCarloRow; the visitor v is told each column's name and the row's value in it as
// number(), count() (an integer) or flag() (0 or 1).

// The drawn traffic before the brake columns.
template <class Row, class Visitor>
void leadColumns(Row& row, Visitor& v) {
  v.count("rejected_unavoidable", row.draw.rejected_unavoidable);
  v.count("rejected_inconsistent", row.draw.rejected_inconsistent);
  v.number("lead_gap_m", row.draw.lead_gap_m);
  v.number("lead_speed_mps", row.draw.lead_speed_mps);
}

// One brake event's columns after their prefix "brake<k>_": f(name, value).
template <class Event, class F>
void brakeColumns(Event& e, bool resume, F&& f) {
  f("drawn_t_s", e.drawn_t_s);
  f("t_s", e.t_s);
  f("decel_mps2", e.decel_mps2);
  f("from_speed_mps", e.from_speed_mps);
  f("to_speed_mps", e.to_speed_mps);
  if (resume) {
    f("resume_t_s", e.resume_t_s);
    f("resume_accel_mps2", e.resume_accel_mps2);
  }
}

// The cut-in's columns after its flag: f(name, value).
template <class Event, class F>
void cutInColumns(Event& c, F&& f) {
  f("cut_in_t_s", c.t_s);
  f("cut_in_duration_s", c.duration_s);
  f("cut_in_enter_t_s", c.enter_t_s);
  f("cut_in_gap_m", c.gap_m);
  f("cut_in_relative_speed_mps", c.relative_speed_mps);
  f("cut_in_speed_mps", c.speed_mps);
}

// The metrics, after the cut-in.
template <class Row, class Visitor>
void metricColumns(Row& row, Visitor& v) {
  auto& m = row.metrics;
  v.count("collisions", m.collisions);
  v.number("first_collision_s", m.first_collision_s);
  v.number("min_time_to_collision_s", m.min_time_to_collision_s);
  v.number("min_bumper_gap_m", m.min_bumper_gap_m);
  v.number("min_gap_m", m.min_gap_m);
  v.number("min_gap_margin_m", m.min_gap_margin_m);
  v.count("safe_distance_violations", m.safe_distance_violations);
  v.count("violations_not_cut_in", row.violations_not_cut_in);
  v.number("emergency_braking_s", m.emergency_braking_s);
  v.number("min_speed_mps", m.min_speed_mps);
  v.count("qp_failures", m.qp_failures);
  v.count("fallback_steps", m.fallback_steps);
  v.flag("ended_in_fallback", row.ended_in_fallback);
  v.count("control_steps", m.control_steps);
  v.number("max_abs_long_accel_mps2", m.max_abs_long_accel_mps2);
  v.number("max_jerk_mps3", m.max_jerk_mps3);
  v.number("lateral_error_max_m", m.all.lateral_max_m);
}

// The cells of one runs.csv line under construction, with their column names.
class Cells {
 public:
  Cells& num(const std::string& column, double v) { return add(column, true, false, v); }
  Cells& integer(const std::string& column, double v) { return add(column, true, true, v); }
  Cells& empty(const std::string& column) { return add(column, false, false, NAN); }
  std::vector<RunsCsvCell> done() { return std::move(cells_); }

  // The visitor of the column lists.
  void number(const char* column, double v) { num(column, v); }
  void count(const char* column, int v) { integer(column, v); }
  void flag(const char* column, bool v) { integer(column, v ? 1 : 0); }

 private:
  Cells& add(const std::string& column, bool present, bool is_integer, double v) {
    cells_.push_back({column, present, is_integer, v});
    return *this;
  }
  std::vector<RunsCsvCell> cells_;
};

}  // namespace

std::vector<RunsCsvCell> runsCsvCells(const io::ScenarioRun& base, const MonteCarloRow& row) {
  const io::TrafficRandomization& r = *base.randomize;
  const TrafficDraw& d = row.draw;
  Cells l;
  leadColumns(row, l);
  l.integer("brakes", static_cast<double>(d.brakes.size()));
  for (int k = 0; k < brakeColumnSets(r); ++k) {
    const std::string b = "brake" + std::to_string(k + 1) + "_";
    const bool has = k < static_cast<int>(d.brakes.size());
    const BrakeEvent e = has ? d.brakes[k] : BrakeEvent{};
    brakeColumns(e, r.brake.resume,
                 [&](const char* name, double v) { has ? l.num(b + name, v) : l.empty(b + name); });
  }
  const CutInEvent& c = d.cut_in;
  l.integer("cut_in", c.present ? 1 : 0);
  cutInColumns(c, [&](const char* name, double v) { c.present ? l.num(name, v) : l.empty(name); });
  metricColumns(row, l);
  return l.done();
}

std::string monteCarloBatch(const io::ScenarioRun& base, std::uint64_t seed) {
  return "montecarlo:" + base.scenario + "/" + sim::toString(base.spec.plant) +
         "/seed=" + std::to_string(seed);
}

io::RunRecord monteCarloRecordKey(const io::ScenarioRun& base, const std::string& scenario_file,
                                  const std::string& scenario_sha256, std::uint64_t seed,
                                  std::uint64_t index) {
  io::RunRecord r;
  r.kind = "montecarlo";
  r.batch = monteCarloBatch(base, seed);
  r.run_index = static_cast<long long>(index);
  r.scenario = base.scenario;
  r.plant = sim::toString(base.spec.plant);
  r.scenario_file = scenario_file;
  r.scenario_sha256 = scenario_sha256;
  r.software_version = io::softwareVersion();
  r.seed = runSeed(seed, index);
  r.run_key = io::runKey(r, "seed=" + std::to_string(seed) + ";index=" + std::to_string(index));
  return r;
}

io::RunRecord monteCarloRecord(const io::ScenarioRun& base, const std::string& scenario_file,
                               const std::string& scenario_sha256, std::uint64_t seed,
                               const MonteCarloRow& row) {
  io::RunRecord r = monteCarloRecordKey(base, scenario_file, scenario_sha256, seed, row.index);
  // runs.csv's columns after run_seed, at full precision (so that the row can be rebuilt from
  // the record bit for bit): the drawn traffic up to cut_in_speed_mps, then the metrics.
  nlohmann::ordered_json summary;
  bool metrics = false;
  for (const RunsCsvCell& c : runsCsvCells(base, row)) {
    nlohmann::ordered_json v = nullptr;
    if (c.present && c.integer) {
      v = static_cast<long long>(c.value);
    } else if (c.present && std::isfinite(c.value)) {
      v = c.value;
    }
    summary[c.column] = v;
    if (metrics) {
      r.metrics.emplace_back(c.column, c.present ? c.value : NAN);
    } else if (c.present) {
      r.params.emplace_back("draw." + c.column, v.dump());
    }
    if (c.column == "cut_in_speed_mps") metrics = true;
  }
  r.summary_json = summary.dump();
  return r;
}

MonteCarloRow monteCarloRowFromRecord(const io::ScenarioRun& base, std::uint64_t seed,
                                      const io::RunRecord& record) {
  const std::string what =
      "stored run " + std::to_string(record.run_index) + " of '" + record.batch + "'";
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(record.summary_json);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(what + ": summary_json is not JSON (" + e.what() + ")");
  }
  auto num = [&](const std::string& k) {
    if (!j.contains(k)) throw std::invalid_argument(what + ": field '" + k + "' is missing");
    const auto& v = j[k];
    if (!v.is_null() && !v.is_number()) {
      throw std::invalid_argument(what + ": field '" + k + "' is not a number");
    }
    return v.is_null() ? NAN : v.get<double>();
  };
  auto count = [&](const std::string& k) { return static_cast<int>(num(k)); };
  // The visitor of the column lists: each value from the record's field of the column's name.
  using Num = decltype(num);
  using Count = decltype(count);
  struct Reader {
    Num& num_of;
    Count& count_of;
    void number(const char* k, double& v) { v = num_of(k); }
    void count(const char* k, int& v) { v = count_of(k); }
    void flag(const char* k, bool& v) { v = count_of(k) == 1; }
  } reader{num, count};
  MonteCarloRow row;
  row.index = static_cast<std::uint64_t>(record.run_index);
  row.run_seed = runSeed(seed, row.index);
  TrafficDraw& d = row.draw;
  leadColumns(row, reader);
  const int brakes = count("brakes");
  if (brakes < 0 || brakes > base.randomize->brake.count.hi) {
    throw std::invalid_argument(what + ": field 'brakes' is out of range");
  }
  for (int k = 1; k <= brakes; ++k) {
    const std::string b = "brake" + std::to_string(k) + "_";
    BrakeEvent e;
    brakeColumns(e, base.randomize->brake.resume,
                 [&](const char* name, double& v) { v = num(b + name); });
    d.brakes.push_back(e);
  }
  CutInEvent& c = d.cut_in;
  c.present = count("cut_in") == 1;
  if (c.present) cutInColumns(c, [&](const char* name, double& v) { v = num(name); });
  metricColumns(row, reader);
  // What the outputs read of the row is what the record holds: the row written back gives the
  // same record, or the record is not one of this truckmpc (or of this scenario).
  if (monteCarloRecord(base, record.scenario_file, record.scenario_sha256, seed, row)
          .summary_json != record.summary_json) {
    throw std::invalid_argument(what + ": its fields do not rebuild the same row");
  }
  return row;
}

io::RunRecord suiteRecord(const std::string& summary_json, const std::string& run_dir,
                          const std::string& scenario_file, long long index) {
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(summary_json);
  io::RunRecord r;
  r.kind = "suite";
  r.batch = "suite";
  r.run_index = index;
  r.scenario = j.value("scenario", "");
  r.variant = j.value("variant", "");
  r.plant = j.value("plant", "");
  r.seed = j.value("seed", 0ull);
  r.scenario_file = scenario_file;
  r.scenario_sha256 = scenario_file.empty() ? "" : io::fileSha256(scenario_file);
  r.software_version = io::softwareVersion();
  r.params = {{"run", nlohmann::json(run_dir).dump()}};
  r.run_key = io::runKey(r, "");
  r.summary_json = j.dump();
  r.metrics = io::metricsOfSummary(r.summary_json);
  return r;
}

long long storeSuiteRuns(const std::string& out_dir, const std::string& scenarios_dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> summaries;
  const fs::path runs = fs::path(out_dir) / "runs";
  if (fs::is_directory(runs)) {
    for (const auto& e : fs::recursive_directory_iterator(runs)) {
      if (e.is_regular_file() && e.path().filename() == "summary.json")
        summaries.push_back(e.path());
    }
  }
  std::sort(summaries.begin(), summaries.end());
  io::ResultsDb db(out_dir + "/results.sqlite");
  long long stored = 0;
  for (std::size_t i = 0; i < summaries.size(); ++i) {
    std::ifstream in(summaries[i]);
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text.str());
    const std::string file = scenarios_dir + "/" + j.value("scenario", "") + ".yaml";
    const io::RunRecord r =
        suiteRecord(text.str(), fs::relative(summaries[i].parent_path(), runs).string(),
                    fs::is_regular_file(file) ? file : "", static_cast<long long>(i));
    if (db.has(r.run_key)) {
      db.addMember(r.batch, r.run_index, r.run_key);
    } else {
      db.insert(r);
      ++stored;
    }
  }
  return stored;
}

}  // namespace truckmpc::experiments
