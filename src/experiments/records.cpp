// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/experiments/records.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace truckmpc::experiments {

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
  MonteCarloRow row;
  row.index = static_cast<std::uint64_t>(record.run_index);
  row.run_seed = runSeed(seed, row.index);
  TrafficDraw& d = row.draw;
  d.rejected_unavoidable = count("rejected_unavoidable");
  d.rejected_inconsistent = count("rejected_inconsistent");
  d.lead_gap_m = num("lead_gap_m");
  d.lead_speed_mps = num("lead_speed_mps");
  const int brakes = count("brakes");
  if (brakes < 0 || brakes > base.randomize->brake.count.hi) {
    throw std::invalid_argument(what + ": field 'brakes' is out of range");
  }
  for (int k = 1; k <= brakes; ++k) {
    const std::string b = "brake" + std::to_string(k) + "_";
    BrakeEvent e;
    e.drawn_t_s = num(b + "drawn_t_s");
    e.t_s = num(b + "t_s");
    e.decel_mps2 = num(b + "decel_mps2");
    e.from_speed_mps = num(b + "from_speed_mps");
    e.to_speed_mps = num(b + "to_speed_mps");
    if (base.randomize->brake.resume) {
      e.resume_t_s = num(b + "resume_t_s");
      e.resume_accel_mps2 = num(b + "resume_accel_mps2");
    }
    d.brakes.push_back(e);
  }
  CutInEvent& c = d.cut_in;
  c.present = count("cut_in") == 1;
  if (c.present) {
    c.t_s = num("cut_in_t_s");
    c.duration_s = num("cut_in_duration_s");
    c.enter_t_s = num("cut_in_enter_t_s");
    c.gap_m = num("cut_in_gap_m");
    c.relative_speed_mps = num("cut_in_relative_speed_mps");
    c.speed_mps = num("cut_in_speed_mps");
  }
  sim::RunMetrics& m = row.metrics;
  m.collisions = count("collisions");
  m.first_collision_s = num("first_collision_s");
  m.min_time_to_collision_s = num("min_time_to_collision_s");
  m.min_bumper_gap_m = num("min_bumper_gap_m");
  m.min_gap_m = num("min_gap_m");
  m.min_gap_margin_m = num("min_gap_margin_m");
  m.safe_distance_violations = count("safe_distance_violations");
  row.violations_not_cut_in = count("violations_not_cut_in");
  m.emergency_braking_s = num("emergency_braking_s");
  m.min_speed_mps = num("min_speed_mps");
  m.qp_failures = count("qp_failures");
  m.fallback_steps = count("fallback_steps");
  row.ended_in_fallback = count("ended_in_fallback") == 1;
  m.control_steps = count("control_steps");
  m.max_abs_long_accel_mps2 = num("max_abs_long_accel_mps2");
  m.max_jerk_mps3 = num("max_jerk_mps3");
  m.all.lateral_max_m = num("lateral_error_max_m");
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
