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

// One CSV line under construction: numbers with 9 significant digits, "nan" for a non-finite
// metric, an empty cell for a parameter the run does not have.
class CsvLine {
 public:
  CsvLine& num(double v) {
    char b[40];
    if (std::isfinite(v)) {
      std::snprintf(b, sizeof b, "%.9g", v);
    } else {
      std::snprintf(b, sizeof b, "nan");
    }
    return cell(b);
  }
  CsvLine& integer(long long v) { return cell(std::to_string(v)); }
  CsvLine& unsignedInt(std::uint64_t v) { return cell(std::to_string(v)); }
  CsvLine& empty(int n = 1) {
    for (int i = 0; i < n; ++i) cell("");
    return *this;
  }
  CsvLine& cell(const std::string& s) {
    if (!first_) text_ += ',';
    first_ = false;
    text_ += s;
    return *this;
  }
  std::string done() const { return text_ + "\n"; }

 private:
  std::string text_;
  bool first_ = true;
};

int brakeColumnSets(const io::TrafficRandomization& r) {
  return r.brake.count.hi;
}

std::string header(const io::TrafficRandomization& r) {
  CsvLine h;
  h.cell("index").cell("run_seed").cell("rejected_unavoidable").cell("rejected_inconsistent");
  h.cell("lead_gap_m").cell("lead_speed_mps").cell("brakes");
  for (int k = 1; k <= brakeColumnSets(r); ++k) {
    const std::string b = "brake" + std::to_string(k) + "_";
    h.cell(b + "drawn_t_s").cell(b + "t_s").cell(b + "decel_mps2").cell(b + "from_speed_mps");
    h.cell(b + "to_speed_mps");
    if (r.brake.resume) h.cell(b + "resume_t_s").cell(b + "resume_accel_mps2");
  }
  h.cell("cut_in").cell("cut_in_t_s").cell("cut_in_duration_s").cell("cut_in_enter_t_s");
  h.cell("cut_in_gap_m").cell("cut_in_relative_speed_mps").cell("cut_in_speed_mps");
  h.cell("collisions").cell("first_collision_s").cell("min_time_to_collision_s");
  h.cell("min_bumper_gap_m").cell("min_gap_m").cell("min_gap_margin_m");
  h.cell("safe_distance_violations").cell("violations_not_cut_in").cell("emergency_braking_s");
  h.cell("min_speed_mps").cell("qp_failures").cell("fallback_steps").cell("ended_in_fallback");
  h.cell("control_steps").cell("max_abs_long_accel_mps2").cell("max_jerk_mps3");
  h.cell("lateral_error_max_m");
  return h.done();
}

std::string line(const io::TrafficRandomization& r, const MonteCarloRow& row) {
  const TrafficDraw& d = row.draw;
  const sim::RunMetrics& m = row.metrics;
  CsvLine l;
  l.unsignedInt(row.index).unsignedInt(row.run_seed);
  l.integer(d.rejected_unavoidable).integer(d.rejected_inconsistent);
  l.num(d.lead_gap_m).num(d.lead_speed_mps).integer(static_cast<long long>(d.brakes.size()));
  const int per_brake = r.brake.resume ? 7 : 5;
  for (int k = 0; k < brakeColumnSets(r); ++k) {
    if (k >= static_cast<int>(d.brakes.size())) {
      l.empty(per_brake);
      continue;
    }
    const BrakeEvent& b = d.brakes[k];
    l.num(b.drawn_t_s).num(b.t_s).num(b.decel_mps2).num(b.from_speed_mps).num(b.to_speed_mps);
    if (r.brake.resume) l.num(b.resume_t_s).num(b.resume_accel_mps2);
  }
  const CutInEvent& c = d.cut_in;
  l.integer(c.present ? 1 : 0);
  if (c.present) {
    l.num(c.t_s).num(c.duration_s).num(c.enter_t_s).num(c.gap_m).num(c.relative_speed_mps);
    l.num(c.speed_mps);
  } else {
    l.empty(6);
  }
  l.integer(m.collisions).num(m.first_collision_s).num(m.min_time_to_collision_s);
  l.num(m.min_bumper_gap_m).num(m.min_gap_m).num(m.min_gap_margin_m);
  l.integer(m.safe_distance_violations).integer(row.violations_not_cut_in);
  l.num(m.emergency_braking_s).num(m.min_speed_mps).integer(m.qp_failures);
  l.integer(m.fallback_steps).integer(row.ended_in_fallback ? 1 : 0).integer(m.control_steps);
  l.num(m.max_abs_long_accel_mps2).num(m.max_jerk_mps3).num(m.all.lateral_max_m);
  return l.done();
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

std::vector<std::uint64_t> indicesOf(const MonteCarloOptions& o) {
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

}  // namespace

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

std::vector<MonteCarloRow> runMonteCarlo(const io::ScenarioRun& base, const MonteCarloOptions& o) {
  if (!base.randomize) {
    throw std::invalid_argument("scenario '" + base.scenario +
                                "' has no randomize section; montecarlo needs one "
                                "(docs/scenarios.md)");
  }
  const std::vector<std::uint64_t> indices = indicesOf(o);
  // Every draw first: ranges without acceptable draws fail before any simulation.
  for (std::uint64_t i : indices) drawTraffic(base, o.seed, i);

  std::vector<MonteCarloRow> rows(indices.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mu;
  std::exception_ptr error;
  std::uint64_t done = 0;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= indices.size() || failed.load()) return;
      try {
        rows[k] = runMonteCarloRun(base, o.seed, indices[k]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
      std::lock_guard<std::mutex> lock(mu);
      ++done;
      if (o.progress) o.progress(done, indices.size());
    }
  };
  const int jobs = static_cast<int>(std::min<std::size_t>(o.jobs, indices.size()));
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return rows;
}

std::string runsCsv(const io::ScenarioRun& base, const std::vector<MonteCarloRow>& rows) {
  std::string out = header(*base.randomize);
  for (const auto& r : rows) out += line(*base.randomize, r);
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
    CsvLine l;
    l.unsignedInt(r.index).num(r.wall_time_s).num(r.metrics.controller_step_us.median);
    l.num(r.metrics.controller_step_us.max);
    out += l.done();
  }
  return out;
}

void writeMonteCarloOutputs(const std::string& dir, const io::ScenarioRun& base,
                            const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                            double wall_time_s) {
  // Everything formatted before the first file is written.
  const std::string runs = runsCsv(base, rows), summary = summaryJson(base, o, rows);
  const std::string timing = timingJson(o, rows, wall_time_s), timing_csv = timingCsv(rows);
  std::filesystem::create_directories(dir);
  io::writeFileAtomic(dir + "/timing.csv", timing_csv);
  io::writeFileAtomic(dir + "/timing.json", timing);
  io::writeFileAtomic(dir + "/runs.csv", runs);
  io::writeFileAtomic(dir + "/summary.json", summary);
}

}  // namespace truckmpc::experiments
