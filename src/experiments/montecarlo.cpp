// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Monte Carlo runs of a randomized scenario: the per-run function, the local thread pool and
// the outputs (docs/montecarlo.md).
#include "truckmpc/experiments/montecarlo.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "truckmpc/io/run_output.hpp"

namespace truckmpc::experiments {

namespace {

// Safe-distance violations outside the cut-in's settling window (sim::computeMetrics counts a
// violation where gap < d_safe).
int violationsNotCutIn(const std::vector<sim::TraceRow>& trace, const CutInEvent& c,
                       double settling_s) {
  int n = 0;
  for (const auto& r : trace) {
    if (!std::isfinite(r.gap_m) || !(r.gap_m - r.d_safe_m < 0.0)) continue;
    const bool settling =
        c.present && r.t_s >= c.enter_t_s - 1e-9 && r.t_s <= c.enter_t_s + settling_s + 1e-9;
    n += !settling;
  }
  return n;
}

// A cell as runs.csv writes it: numbers with 9 significant digits, "nan" for a non-finite
// metric, nothing for a parameter the run does not have, integers in full.
std::string cellText(const RunsCsvCell& c) {
  if (!c.present) return "";
  if (c.integer) return std::to_string(static_cast<long long>(c.value));
  char b[40];
  if (std::isfinite(c.value)) {
    std::snprintf(b, sizeof b, "%.9g", c.value);
  } else {
    std::snprintf(b, sizeof b, "nan");
  }
  return b;
}

std::string joined(const std::vector<RunsCsvCell>& cells, bool names) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += ',';
    out += names ? cells[i].column : cellText(cells[i]);
  }
  return out + "\n";
}

nlohmann::ordered_json number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// The smallest finite value of a metric over the rows (NaN when none is finite).
template <typename F>
double minFinite(const std::vector<MonteCarloRow>& rows, F f) {
  double best = NAN;
  for (const auto& r : rows) {
    const double v = f(r);
    if (std::isfinite(v) && !(v >= best)) best = v;
  }
  return best;
}

}  // namespace

std::vector<std::uint64_t> monteCarloIndices(const MonteCarloOptions& o) {
  if (o.runs < 1) throw std::invalid_argument("--runs must be at least 1");
  if (o.jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
  if (o.only_index >= 0) {
    if (static_cast<std::uint64_t>(o.only_index) >= o.runs) {
      throw std::invalid_argument("--index " + std::to_string(o.only_index) +
                                  " is out of range; allowed [0, " + std::to_string(o.runs - 1) +
                                  "] (--runs " + std::to_string(o.runs) + ")");
    }
    return {static_cast<std::uint64_t>(o.only_index)};
  }
  std::vector<std::uint64_t> all(o.runs);
  for (std::uint64_t i = 0; i < o.runs; ++i) all[i] = i;
  return all;
}

MonteCarloRow runMonteCarloRun(const io::ScenarioRun& base, std::uint64_t seed,
                               std::uint64_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  MonteCarloRow row;
  row.index = index;
  row.run_seed = runSeed(seed, index);
  row.draw = drawTraffic(base, seed, index);
  sim::RunSpec spec = base.spec;
  spec.seed = row.run_seed;
  spec.name = base.spec.name + "/" + std::to_string(index);
  for (auto& v : drawnVehicles(row.draw, base)) spec.vehicles.push_back(std::move(v));
  const sim::RunResult r = sim::run(base.vehicle, base.trajectory, spec);
  row.metrics = r.metrics;
  row.violations_not_cut_in =
      violationsNotCutIn(r.trace, row.draw.cut_in, base.randomize->cut_in.settling_s);
  row.ended_in_fallback = !r.trace.empty() && r.trace.back().fallback;
  row.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return row;
}

void runMonteCarloRuns(const io::ScenarioRun& base, std::uint64_t seed,
                       const std::vector<std::uint64_t>& indices, int jobs,
                       const std::function<void(const MonteCarloRow&)>& done) {
  if (jobs < 1) throw std::invalid_argument("--jobs must be at least 1");
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mu;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size() || failed.load()) return;
      try {
        MonteCarloRow row = runMonteCarloRun(base, seed, indices[k]);
        std::lock_guard<std::mutex> lock(mu);
        if (!failed.load()) done(row);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
    }
  };
  const int n = static_cast<int>(std::min<std::size_t>(jobs, indices.size()));
  std::vector<std::thread> pool;
  for (int j = 1; j < n; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

std::vector<MonteCarloRow> runMonteCarlo(const io::ScenarioRun& base, const MonteCarloOptions& o) {
  if (!base.randomize) {
    throw std::invalid_argument("scenario '" + base.scenario +
                                "' has no randomize section; montecarlo needs one "
                                "(docs/scenarios.md)");
  }
  const std::vector<std::uint64_t> indices = monteCarloIndices(o);
  // Every draw first: ranges without acceptable draws fail before any simulation.
  for (std::uint64_t i : indices) drawTraffic(base, o.seed, i);

  std::vector<MonteCarloRow> rows(indices.size());
  const std::uint64_t first = indices.front();
  std::uint64_t done = 0;
  runMonteCarloRuns(base, o.seed, indices, o.jobs, [&](const MonteCarloRow& row) {
    rows[row.index - first] = row;
    if (o.progress) o.progress(++done, indices.size());
  });
  return rows;
}

io::ScenarioRun loadMonteCarloBase(const std::string& path, const std::string& plant) {
  io::ScenarioOverrides ov;
  if (plant == "bicycle") {
    ov.plants = {sim::PlantKind::kBicycle};
  } else if (plant == "four_wheel" || plant == "four-wheel") {
    ov.plants = {sim::PlantKind::kFourWheel};
  } else if (!plant.empty()) {
    throw std::invalid_argument("--plant '" + plant + "': allowed: four_wheel, bicycle");
  }
  io::ScenarioFile file = io::loadScenarioFile(path, ov);
  if (!file.runs.front().variant.empty()) {
    throw std::invalid_argument(path +
                                ": field 'variants' is not allowed for montecarlo; allowed: a "
                                "file without variants");
  }
  if (!file.runs.front().randomize) {
    throw std::invalid_argument(path +
                                ": field 'randomize' is missing (montecarlo draws its traffic "
                                "from it; docs/scenarios.md)");
  }
  return std::move(file.runs.front());
}

std::string runsCsv(const io::ScenarioRun& base, const std::vector<MonteCarloRow>& rows) {
  std::string out = "index,run_seed," + joined(runsCsvCells(base, MonteCarloRow{}), true);
  for (const auto& r : rows) {
    out += std::to_string(r.index) + "," + std::to_string(r.run_seed) + "," +
           joined(runsCsvCells(base, r), false);
  }
  return out;
}

int runsWithCollision(const std::vector<MonteCarloRow>& rows) {
  return static_cast<int>(std::count_if(
      rows.begin(), rows.end(), [](const MonteCarloRow& r) { return r.metrics.collisions > 0; }));
}

std::string summaryJson(const io::ScenarioRun& base, const MonteCarloOptions& o,
                        const std::vector<MonteCarloRow>& rows) {
  long long collisions = 0, violations = 0, not_cut_in = 0, fallback = 0, qp = 0, brakes = 0;
  int with_violation = 0, with_violation_not_cut_in = 0, with_qp = 0, ending_fallback = 0;
  int reversed = 0, with_cut_in = 0;
  long long unavoidable = 0, inconsistent = 0;
  double braking_total = 0.0, braking_max = 0.0;
  for (const auto& r : rows) {
    const auto& m = r.metrics;
    collisions += m.collisions;
    violations += m.safe_distance_violations;
    not_cut_in += r.violations_not_cut_in;
    with_violation += m.safe_distance_violations > 0;
    with_violation_not_cut_in += r.violations_not_cut_in > 0;
    fallback += m.fallback_steps;
    qp += m.qp_failures;
    with_qp += m.qp_failures > 0;
    ending_fallback += r.ended_in_fallback;
    reversed += m.min_speed_mps < -0.01;
    with_cut_in += r.draw.cut_in.present;
    brakes += static_cast<long long>(r.draw.brakes.size());
    unavoidable += r.draw.rejected_unavoidable;
    inconsistent += r.draw.rejected_inconsistent;
    braking_total += m.emergency_braking_s;
    braking_max = std::max(braking_max, m.emergency_braking_s);
  }
  nlohmann::ordered_json j;
  j["scenario"] = base.scenario;
  j["variant"] = base.variant;
  j["plant"] = sim::toString(base.spec.plant);
  j["seed"] = o.seed;
  j["runs"] = rows.size();
  j["batch_runs"] = o.runs;
  if (o.only_index >= 0) j["index"] = o.only_index;
  j["avoidable_only"] = base.randomize->avoidable_only;
  j["collisions"] = collisions;
  j["runs_with_collision"] = runsWithCollision(rows);
  j["safe_distance_violations"] = violations;
  j["runs_with_violations"] = with_violation;
  j["violations_not_cut_in"] = not_cut_in;
  j["runs_with_violations_not_cut_in"] = with_violation_not_cut_in;
  j["worst_gap_m"] = number(minFinite(rows, [](const auto& r) { return r.metrics.min_gap_m; }));
  j["worst_gap_margin_m"] =
      number(minFinite(rows, [](const auto& r) { return r.metrics.min_gap_margin_m; }));
  j["worst_bumper_gap_m"] =
      number(minFinite(rows, [](const auto& r) { return r.metrics.min_bumper_gap_m; }));
  j["worst_time_to_collision_s"] =
      number(minFinite(rows, [](const auto& r) { return r.metrics.min_time_to_collision_s; }));
  j["emergency_braking_s"] = {{"total", braking_total}, {"max", braking_max}};
  j["fallback_steps"] = fallback;
  j["qp_failures"] = qp;
  j["runs_with_qp_failures"] = with_qp;
  j["runs_ending_in_fallback"] = ending_fallback;
  j["runs_reversed"] = reversed;
  j["min_speed_mps"] =
      number(minFinite(rows, [](const auto& r) { return r.metrics.min_speed_mps; }));
  j["rejected_draws"] = {{"total", unavoidable + inconsistent},
                         {"unavoidable", unavoidable},
                         {"inconsistent", inconsistent}};
  j["runs_with_cut_in"] = with_cut_in;
  j["brake_events"] = brakes;
  return j.dump(2) + "\n";
}

std::string timingJson(const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                       double wall_time_s) {
  std::vector<double> w;
  for (const auto& r : rows) w.push_back(r.wall_time_s);
  const sim::Stats s = sim::statsOf(w);
  nlohmann::ordered_json j;
  j["runs"] = rows.size();
  j["jobs"] = o.jobs;
  j["wall_time_s"] = wall_time_s;
  j["runs_per_s"] = wall_time_s > 0.0 ? static_cast<double>(rows.size()) / wall_time_s : 0.0;
  j["run_wall_time_s"] = {{"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
  return j.dump(2) + "\n";
}

std::string timingCsv(const std::vector<MonteCarloRow>& rows) {
  std::string out = "index,wall_time_s,controller_step_us_median,controller_step_us_max\n";
  for (const auto& r : rows) {
    const std::vector<RunsCsvCell> cells = {{"", true, false, r.wall_time_s},
                                            {"", true, false, r.metrics.controller_step_us.median},
                                            {"", true, false, r.metrics.controller_step_us.max}};
    out += std::to_string(r.index) + "," + joined(cells, false);
  }
  return out;
}

void writeMonteCarloOutputs(const std::string& dir, const io::ScenarioRun& base,
                            const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                            double wall_time_s) {
  writeMonteCarloOutputs(dir, base, o, rows, rows, wall_time_s);
}

void writeMonteCarloOutputs(const std::string& dir, const io::ScenarioRun& base,
                            const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                            const std::vector<MonteCarloRow>& timed_rows, double wall_time_s) {
  // Everything formatted before the first file is written.
  const std::string runs = runsCsv(base, rows), summary = summaryJson(base, o, rows);
  const std::string timing = timingJson(o, timed_rows, wall_time_s);
  const std::string timing_csv = timingCsv(timed_rows);
  std::filesystem::create_directories(dir);
  io::writeFileAtomic(dir + "/timing.csv", timing_csv);
  io::writeFileAtomic(dir + "/timing.json", timing);
  io::writeFileAtomic(dir + "/runs.csv", runs);
  io::writeFileAtomic(dir + "/summary.json", summary);
}

}  // namespace truckmpc::experiments
