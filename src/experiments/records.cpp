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

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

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
  // runs.csv's header and this run's line: the drawn traffic up to cut_in_speed_mps, then metrics.
  const std::string csv = runsCsv(base, {row});
  const std::size_t nl = csv.find('\n');
  const std::vector<std::string> head = splitCsvLine(csv.substr(0, nl));
  const std::vector<std::string> cells = splitCsvLine(csv.substr(nl + 1, csv.size() - nl - 2));
  nlohmann::ordered_json summary;
  bool metrics = false;
  for (std::size_t i = 0; i < head.size() && i < cells.size(); ++i) {
    const std::string& k = head[i];
    const std::string& v = cells[i];
    if (k == "index" || k == "run_seed") continue;
    const double d = v.empty() || v == "nan" ? NAN : std::stod(v);
    summary[k] = std::isfinite(d) ? nlohmann::ordered_json(d) : nlohmann::ordered_json(nullptr);
    if (metrics) {
      r.metrics.emplace_back(k, d);
    } else if (!v.empty()) {
      r.params.emplace_back("draw." + k, v == "nan" ? "null" : v);
    }
    if (k == "cut_in_speed_mps") metrics = true;
  }
  r.summary_json = summary.dump();
  return r;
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
