// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/experiments/suite.hpp"

#include <unistd.h>

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "experiments/detail/report_util.hpp"
#include "experiments/detail/suite_report.hpp"
#include "io/detail/json_util.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/experiments/records.hpp"
#include "truckmpc/io/replay.hpp"
#include "truckmpc/io/results_db.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::experiments {

using io::loadScenarioFile;
using io::qpFailureRate;
using io::ScenarioFile;
using io::ScenarioOverrides;
using io::ScenarioRun;
using io::writeFileAtomic;
using io::writeRunOutputs;

namespace {

using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// The shipped experiments, in report order.
const char* const kScenarios[] = {
    "straight",     "lane_change", "turn",     "follow_slower", "lane_change_into_traffic",
    "offset_start", "noise",       "real_road"};
// Safety in traffic (issue 10), thesis truck only, reported in their own section; their targets
// are apart from the thesis experiments' global ones.
const char* const kTrafficScenarios[] = {"lead_emergency_brake", "stop_and_go", "cut_in",
                                         "follow_in_curve"};
// Starts, stops and continuous-curvature manoeuvres (issue 11 items 4-6), thesis truck only,
// reported in their own section with their own targets.
const char* const kStartScenarios[] = {"starts_and_stops", "continuous_curvature"};
// Lanes of OpenDRIVE road networks (issue 11 items 1, 6), thesis truck only, in their own section.
const char* const kRoadScenarios[] = {"opendrive_roads"};
// The GCDC speed range and large initial errors (issue 13 item 5), thesis truck only.
const char* const kRecoveryScenarios[] = {"speed_and_recovery"};

constexpr double kOffsetSearchMax = 8.0;  // [m]
// The realistic truck the thesis experiments are repeated on.
constexpr const char* kRealisticTruck = "vehicles/generic_4x2_rigid_truck.yaml";

struct Done {
  std::string scenario, variant;
  sim::PlantKind plant;
  sim::RunSpec spec;
  sim::RunMetrics m;
  /// Map roads: the fitted reference's largest distance to the map, outside undrivable
  /// sections [m]; NaN for other roads.
  double map_deviation_max_m = NAN;
  // Plant truth from the trace, for the starts and stops (issue 11).
  double time_to_9_9_mps_s = NAN;   ///< first time v_x >= 9.9 m/s (99 % of 10 m/s) [s]
  double end_speed_mps = NAN;       ///< v_x at the end of the run [m/s]
  double end_longitudinal_m = NAN;  ///< along-track error at the end (to a stop: its point) [m]
  double max_speed_mps = NAN;       ///< largest v_x [m/s]
  double gnss_nis_mean = NAN;       ///< mean NIS of the GNSS positions (EKF runs; NaN otherwise)
};

using detail::fmt;
using detail::Target;
using detail::targetAtLeast;
using detail::targetAtMost;
using detail::verdict;

const Done* find(const std::vector<Done>& done, const std::string& scenario,
                 const std::string& variant, sim::PlantKind plant) {
  for (const auto& d : done) {
    if (d.scenario == scenario && d.variant == variant && d.plant == plant) return &d;
  }
  return nullptr;
}

namespace fs = std::filesystem;

// OUT as an absolute path without a trailing separator.
fs::path outPath(const std::string& dir) {
  if (dir.empty()) throw std::invalid_argument("suite: --out is empty; allowed: a folder name");
  fs::path p = fs::absolute(fs::path(dir)).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();
  return p;
}

// OUT may be absent, an empty folder or a previous suite's output (never a user's folder that
// the final rename would replace).
void checkOutDir(const fs::path& out, const std::string& given) {
  std::error_code ec;
  const auto st = fs::status(out, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) {
    throw std::invalid_argument("suite: --out '" + given + "' exists and is not a folder");
  }
  if (fs::is_empty(out, ec) || fs::exists(out / "results.json")) return;
  throw std::invalid_argument("suite: --out '" + given +
                              "' exists and is not a suite's output (no results.json); allowed: "
                              "a new folder, an empty one or a previous suite's output");
}

// Moves the finished staging folder to OUT, replacing a previous output.
void publish(const fs::path& stage, const fs::path& out) {
  const std::string pid = std::to_string(::getpid());
  if (fs::exists(out)) {
    const fs::path old = out.string() + ".old-" + pid;
    fs::rename(out, old);
    fs::rename(stage, out);
    fs::remove_all(old);
  } else {
    fs::rename(stage, out);
  }
}

// Everything the runs produce, for the report.
struct SuiteData {
  std::vector<Done> done, realistic, traffic, starts, roads, recovery;
  struct Randomized {
    std::string name;
    std::vector<MonteCarloRow> rows;
  };
  std::vector<Randomized> randomized;  // scenarios/randomized_traffic.yaml, per plant
  Json experiments = Json::array(), timing_experiments = Json::array();
  Json offsets = Json::array();
  std::map<std::string, std::pair<double, double>> largest;  // label -> (recovered, with |a_y|<=2)
  Json timing = Json::array();
  std::vector<std::pair<int, sim::Stats>> timing_rows;
  std::vector<std::string> run_dirs, failed_runs, collided_runs;
  double wall = 0.0;
};

// The run families, in run order (results.json's experiments; the database's suite_runs.family
// and position). A new family of runs is one line here.
struct Family {
  std::vector<Done> SuiteData::*runs;
  const char* name;
};
const Family kFamilies[] = {{&SuiteData::done, "thesis"},     {&SuiteData::realistic, "realistic"},
                            {&SuiteData::traffic, "traffic"}, {&SuiteData::starts, "starts"},
                            {&SuiteData::roads, "roads"},     {&SuiteData::recovery, "recovery"}};

// The thesis' published figures (data/thesis/chapter6_results.yaml).
struct T61 {
  std::string scenario, label;
  double dx, dy, dxmax, dymax;
};
struct T64 {
  double dy, dymax, dx, dxmax;
};
struct ThesisFigures {
  std::vector<T61> t61;
  std::vector<std::string> t62_weights, t62_labels, t62_offsets;
  std::vector<std::vector<double>> t62;  // [weight][offset] time to trajectory [s]
  double t62_worst = 0.0;                // the largest of them [s]
  std::vector<std::string> t63_sigma;
  std::vector<std::array<double, 2>> t63;  // [sigma] (dx mean, dy mean) [m]
  T64 r64{};
  int step_horizon = 0;
  double step_us = 0.0;
  const T61& row61(const std::string& scenario) const {
    for (const auto& r : t61) {
      if (r.scenario == scenario) return r;
    }
    throw std::invalid_argument("data/thesis/chapter6_results.yaml: table_6_1 has no '" + scenario +
                                "'");
  }
};

ThesisFigures loadThesisFigures() {
  const std::string file = dataPath("data/thesis/chapter6_results.yaml");
  try {
    const YAML::Node n = YAML::LoadFile(file);
    ThesisFigures th;
    for (const auto& r : n["table_6_1"]) {
      th.t61.push_back({r["scenario"].as<std::string>(), r["label"].as<std::string>(),
                        r["dx_mean"].as<double>(), r["dy_mean"].as<double>(),
                        r["dx_max"].as<double>(), r["dy_max"].as<double>()});
    }
    const YAML::Node t2 = n["table_6_2"];
    th.t62_weights = t2["weights"].as<std::vector<std::string>>();
    th.t62_labels = t2["weight_labels"].as<std::vector<std::string>>();
    th.t62_offsets = t2["offsets_m"].as<std::vector<std::string>>();
    th.t62 = t2["time_to_trajectory_s"].as<std::vector<std::vector<double>>>();
    for (const auto& row : th.t62) {
      for (double t : row) th.t62_worst = std::max(th.t62_worst, t);
    }
    const YAML::Node t3 = n["table_6_3"];
    th.t63_sigma = t3["sigma_m"].as<std::vector<std::string>>();
    const auto dx = t3["dx_mean"].as<std::vector<double>>();
    const auto dy = t3["dy_mean"].as<std::vector<double>>();
    for (std::size_t i = 0; i < th.t63_sigma.size(); ++i) th.t63.push_back({dx.at(i), dy.at(i)});
    const YAML::Node r4 = n["section_6_4"];
    th.r64 = {r4["dy_mean"].as<double>(), r4["dy_max"].as<double>(), r4["dx_mean"].as<double>(),
              r4["dx_max"].as<double>()};
    th.step_horizon = n["figure_5_2"]["horizon"].as<int>();
    th.step_us = n["figure_5_2"]["step_us"].as<double>();
    const bool shapes_ok = th.t61.size() == 3 && th.t62.size() == 3 && th.t62_weights.size() == 3 &&
                           th.t62_labels.size() == 3 && th.t62_offsets.size() == 3 &&
                           th.t63.size() == 4;
    for (const auto& row : th.t62) {
      if (row.size() != 3) throw std::out_of_range("table_6_2 rows need 3 entries");
    }
    if (!shapes_ok) throw std::out_of_range("tables of the wrong size");
    return th;
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": the thesis' figures cannot be read: " + e.what());
  }
}

SuiteResult runStaged(const SuiteOptions& opt, const std::string& stage_dir);

Json targetJson(const Target& t) {
  return {{"target", t.what}, {"measured", t.measured}, {"value", io::detail::number(t.value)},
          {"limit", t.limit}, {"at_most", t.at_most},   {"holds", t.holds}};
}

}  // namespace

SuiteResult runSuite(const SuiteOptions& options) {
  const fs::path out = outPath(options.out_dir);
  checkOutDir(out, options.out_dir);
  fs::create_directories(out.parent_path());
  const fs::path stage = out.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(stage);
  std::error_code ec;
  if (!fs::create_directory(stage, ec)) {
    throw std::runtime_error("suite: cannot create '" + stage.string() + "': " + ec.message());
  }
  SuiteResult result;
  try {
    result = runStaged(options, stage.string());
    publish(stage, out);
  } catch (...) {
    fs::remove_all(stage, ec);
    throw;
  }
  // The plot folders, at their final place.
  for (auto& d : result.plot_dirs) d = (out / fs::path(d).lexically_relative(stage)).string();
  return result;
}

namespace {

// Load and run every shipped scenario, every variant, every plant, with the overrides (the
// realistic truck, or none: the thesis truck); the runs go to `out`. Plots are drawn for one
// representative run of each family of the thesis truck (drawing all of them takes a minute).
std::vector<ScenarioFile> loadShipped(const SuiteOptions& opt, const ScenarioOverrides& ov,
                                      std::span<const char* const> names) {
  std::vector<ScenarioFile> files;
  for (const char* name : names) {
    files.push_back(loadScenarioFile(opt.scenarios_dir + "/" + name + ".yaml", ov));
  }
  return files;
}

void runShipped(const SuiteOptions& opt, const std::vector<ScenarioFile>& files,
                const std::string& label, bool plots, std::vector<Done> SuiteData::*out,
                SuiteData& d) {
  int total = 0;
  for (const auto& file : files) total += static_cast<int>(file.runs.size());
  int count = 0;
  for (const auto& file : files) {
    for (const auto& run : file.runs) {
      const auto t0 = Clock::now();
      const std::string& v = run.variant;
      const bool representative = v.empty() || run.scenario == "real_road" ||
                                  run.scenario == "opendrive_roads" || v == "w5_1.3m_ay_off" ||
                                  v == "w5_1.3m_ay_on" || v == "sigma_0.3_seed_1" ||
                                  v == "kf_sigma_0.3_seed_1";
      const bool replay = opt.write_runs && opt.write_replays && plots && representative;
      sim::RunSpec spec = run.spec;
      spec.record_replay = replay;  // recording changes nothing in the run itself
      const sim::RunResult r = sim::run(run.vehicle, run.trajectory, spec);
      if (opt.write_runs) {
        const std::string dir = opt.out_dir + "/runs/" + run.spec.name;
        writeRunOutputs(dir, run, r);
        if (replay) io::writeReplay(dir, run, r);
        if (plots && representative) d.run_dirs.push_back(dir);
      }
      d.experiments.push_back(io::detail::summaryObject(run, r));
      d.timing_experiments.push_back(io::detail::timingObject(run, r));
      const double rate = qpFailureRate(r.metrics);
      if (rate > opt.max_qp_failure_rate) {
        d.failed_runs.push_back(run.spec.name + " (" + fmt(100.0 * rate, 1) + " %)");
      }
      // A collision fails the run whatever else it scores (issue 10 item 1).
      if (r.end == sim::RunEnd::kCollision) {
        d.collided_runs.push_back(run.spec.name + " (t = " + fmt(r.metrics.first_collision_s, 2) +
                                  " s)");
      }
      Done row{run.scenario, run.variant, run.spec.plant,
               run.spec,     r.metrics,   run.fit_deviation_max_drivable_m};
      row.gnss_nis_mean = r.metrics.estimation.gnss_position.nisMean();
      for (const auto& t : r.trace) {
        if (t.z[kVx] >= 9.9) {
          row.time_to_9_9_mps_s = t.t_s;
          break;
        }
      }
      for (const auto& t : r.trace) {
        row.max_speed_mps =
            std::isfinite(row.max_speed_mps) ? std::max(row.max_speed_mps, t.z[kVx]) : t.z[kVx];
      }
      if (!r.trace.empty()) {
        row.end_speed_mps = r.trace.back().z[kVx];
        row.end_longitudinal_m = r.trace.back().longitudinal_error_m;
      }
      (d.*out).push_back(row);
      char line[256];
      std::snprintf(line, sizeof line, "[%s%d/%d] %-44s lat max %.3f m, %.2f s", label.c_str(),
                    ++count, total, run.spec.name.c_str(), r.metrics.all.lateral_max_m,
                    std::chrono::duration<double>(Clock::now() - t0).count());
      if (opt.progress) opt.progress(line);
    }
  }
}

// The thesis experiments on the thesis truck (the scenarios' own vehicle file), then on the
// realistic truck (roll, load transfer, Magic Formula tyres, steering actuator, AMT: no thesis
// figures to compare with; reported on their own).
void runThesisExperiments(const SuiteOptions& opt, SuiteData& d) {
  // Every stage's files are loaded before the first run: a bad file fails the suite at once.
  ScenarioOverrides ov;
  ov.vehicle_file = kRealisticTruck;
  ov.name_prefix = "realistic_truck/";
  ScenarioOverrides traffic;
  traffic.name_prefix = "traffic/";
  ScenarioOverrides starts;
  starts.name_prefix = "starts/";
  const auto thesis_files = loadShipped(opt, ScenarioOverrides{}, kScenarios);
  const auto realistic_files = loadShipped(opt, ov, kScenarios);
  const auto traffic_files = loadShipped(opt, traffic, kTrafficScenarios);
  const auto start_files = loadShipped(opt, starts, kStartScenarios);
  ScenarioOverrides roads;
  roads.name_prefix = "roads/";
  const auto road_files = loadShipped(opt, roads, kRoadScenarios);
  ScenarioOverrides recovery;
  recovery.name_prefix = "recovery/";
  const auto recovery_files = loadShipped(opt, recovery, kRecoveryScenarios);
  runShipped(opt, thesis_files, "", true, &SuiteData::done, d);
  runShipped(opt, realistic_files, "realistic ", false, &SuiteData::realistic, d);
  runShipped(opt, traffic_files, "traffic ", true, &SuiteData::traffic, d);
  runShipped(opt, start_files, "starts ", true, &SuiteData::starts, d);
  runShipped(opt, road_files, "roads ", true, &SuiteData::roads, d);
  runShipped(opt, recovery_files, "recovery ", true, &SuiteData::recovery, d);
}

// Randomized traffic (issue 10 item 6): a short Monte Carlo batch of the shipped randomized file
// per plant (the 10,000-run figure is the montecarlo command's, docs/montecarlo.md).
constexpr std::uint64_t kSuiteMonteCarloRuns = 40;
void runRandomizedTraffic(const SuiteOptions& opt, SuiteData& d) {
  const ScenarioFile f = loadScenarioFile(opt.scenarios_dir + "/randomized_traffic.yaml", {});
  for (const auto& run : f.runs) {
    MonteCarloOptions o;
    o.seed = run.spec.seed;
    o.runs = kSuiteMonteCarloRuns;
    o.jobs = std::max(1u, std::thread::hardware_concurrency());
    const std::string name = "traffic/" + run.spec.name;
    d.randomized.push_back({name, runMonteCarlo(run, o)});
    if (opt.progress) {
      opt.progress(name + ": " + std::to_string(kSuiteMonteCarloRuns) + " randomized runs, " +
                   std::to_string(runsWithCollision(d.randomized.back().rows)) +
                   " with a collision");
    }
  }
}

// The largest start offset recovered from.
void searchLargestOffset(const SuiteOptions& opt, SuiteData& d) {
  auto say = [&](const std::string& s) {
    if (opt.progress) opt.progress(s);
  };
  // 2. The largest start offset it recovers from (weights of table 5.4), a_y limit off and on.
  auto& offsets = d.offsets;
  auto& largest = d.largest;
  for (const char* label : {"ay_off", "ay_on"}) {
    ScenarioOverrides ov;
    ov.variant = std::string("w5_1.0m_") + label;
    ScenarioFile f = loadScenarioFile(opt.scenarios_dir + "/offset_start.yaml", ov);
    ScenarioRun base = f.runs.front();
    double best = NAN, best_ay = NAN;
    bool ay_ok_so_far = true;
    for (double off = 1.0; off <= kOffsetSearchMax + 1e-9; off += 0.25) {
      base.spec.initial_lateral_offset_m = off;
      const sim::RunResult r = sim::run(base.vehicle, base.trajectory, base.spec);
      const bool recovered =
          std::isfinite(r.metrics.time_to_trajectory_s) && r.metrics.qp_failures == 0;
      Json o;
      o["lateral_accel_limit"] = std::string(label) == "ay_on";
      o["offset_m"] = off;
      o["recovered"] = recovered;
      o["time_to_trajectory_s"] = io::detail::number(r.metrics.time_to_trajectory_s);
      o["max_lateral_accel_mps2"] = r.metrics.max_lateral_accel_mps2;
      offsets.push_back(o);
      if (!recovered) break;
      best = off;
      ay_ok_so_far = ay_ok_so_far && r.metrics.max_lateral_accel_mps2 <= 2.0;
      if (ay_ok_so_far) best_ay = off;
    }
    largest[label] = {best, best_ay};
    say(std::string("largest recoverable offset (") + label + "): " + fmt(best, 2) + " m");
  }
}

// Control-step time against the horizon.
void timeAgainstHorizon(const SuiteOptions& opt, SuiteData& d) {
  auto say = [&](const std::string& s) {
    if (opt.progress) opt.progress(s);
  };
  // 3. Control-step time against the horizon (figure 5.2), on the turn with the bicycle plant.
  auto& timing = d.timing;
  auto& timing_rows = d.timing_rows;
  for (int H : {5, 10, 15, 18, 20, 25, 30, 40}) {
    ScenarioOverrides ov;
    ov.horizon = H;
    ov.plants = {sim::PlantKind::kBicycle};
    ScenarioFile f = loadScenarioFile(opt.scenarios_dir + "/turn.yaml", ov);
    const sim::RunResult r =
        sim::run(f.runs.front().vehicle, f.runs.front().trajectory, f.runs.front().spec);
    const auto& s = r.metrics.controller_step_us;
    timing.push_back(
        {{"horizon", H}, {"median_us", s.median}, {"p99_us", s.p99}, {"max_us", s.max}});
    timing_rows.emplace_back(H, s);
    say("timing H = " + std::to_string(H) + ": median " + fmt(s.median, 1) + " us");
  }
}

// Table 6.1 and its targets.
void reportTable61(std::ostringstream& md, std::vector<Target>& targets, const SuiteData& d,
                   const ThesisFigures& th) {
  using sim::PlantKind;
  const auto& done = d.done;
  md << "## Table 6.1 — following the generated trajectories\n\n"
     << "Mean over the manoeuvre only for the lane change and the turn (as the thesis), maximum "
        "over the whole "
        "run.\n\n"
     << "| scenario | plant | metric | thesis | ours | |\n|---|---|---|---|---|---|\n";
  for (const auto& row : th.t61) {
    for (PlantKind p : {PlantKind::kFourWheel, PlantKind::kBicycle}) {
      const Done* d = find(done, row.scenario, "", p);
      if (!d) continue;
      const bool win = d->m.manoeuvre.samples > 0;
      const auto& mean = win ? d->m.manoeuvre : d->m.all;
      const double vals[4] = {mean.longitudinal_mean_m, mean.lateral_mean_m,
                              d->m.all.longitudinal_max_m, d->m.all.lateral_max_m};
      const double ref[4] = {row.dx, row.dy, row.dxmax, row.dymax};
      const char* names[4] = {"Δx mean", "Δy mean", "Δx max", "Δy max"};
      for (int i = 0; i < 4; ++i) {
        md << "| " << row.label << " | " << sim::toString(p) << " | " << names[i] << " | "
           << fmt(ref[i]) << " m | " << fmt(vals[i]) << " m | " << verdict(ref[i], vals[i], 5e-4)
           << " |\n";
      }
    }
  }
  if (const Done* d = find(done, "straight", "", PlantKind::kFourWheel)) {
    targets.push_back(targetAtMost("straight: lateral max <= 0.001 m", d->m.all.lateral_max_m,
                                   0.001, fmt(d->m.all.lateral_max_m, 4) + " m"));
    targets.push_back(targetAtMost("straight: longitudinal mean <= 0.010 m",
                                   d->m.all.longitudinal_mean_m, 0.010,
                                   fmt(d->m.all.longitudinal_mean_m, 4) + " m"));
  }
  if (const Done* d = find(done, "lane_change", "", PlantKind::kFourWheel)) {
    const double limit = th.row61("lane_change").dymax;
    targets.push_back(targetAtMost("lane change: lateral max <= " + fmt(limit) + " m",
                                   d->m.all.lateral_max_m, limit,
                                   fmt(d->m.all.lateral_max_m, 4) + " m"));
  }
  if (const Done* d = find(done, "turn", "", PlantKind::kFourWheel)) {
    const T61& t = th.row61("turn");
    targets.push_back(targetAtMost("turn: lateral max <= " + fmt(t.dymax) + " m",
                                   d->m.all.lateral_max_m, t.dymax,
                                   fmt(d->m.all.lateral_max_m, 4) + " m"));
    targets.push_back(targetAtMost("turn: longitudinal max <= " + fmt(t.dxmax) + " m",
                                   d->m.all.longitudinal_max_m, t.dxmax,
                                   fmt(d->m.all.longitudinal_max_m, 4) + " m"));
  }
}

// Table 6.2 and the offset search.
void reportTable62(std::ostringstream& md, std::vector<Target>& targets, const SuiteData& d,
                   const ThesisFigures& th) {
  using sim::PlantKind;
  const auto& done = d.done;
  const auto& largest = d.largest;
  md << "\n## Table 6.2 — start off the path (time to trajectory)\n\n"
     << "Time after which |lateral error| stays below 0.1 m. `a_y off`: without the "
        "lateral-acceleration "
        "limit, as the thesis' constraint set (our other defaults — input-change cost, matched "
        "tyres, sub-stepped "
        "prediction, four-wheel acceleration interface — stay); `a_y on` adds the soft |a_y| <= 2 "
        "m/s² limit.\n\n"
     << "| Q_ψ = Q_ψ̇ | offset | thesis | ours, a_y off | max a_y | | ours, a_y on | max a_y | |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  const auto& t62 = th.t62;
  const auto& wnames = th.t62_weights;
  const auto& wlabel = th.t62_labels;
  const auto& offs = th.t62_offsets;
  double offset_worst = 0.0;  // NaN once a run never recovers
  std::string offset_measured;
  for (int w = 0; w < 3; ++w) {
    for (int o = 0; o < 3; ++o) {
      const std::string base = wnames[w] + "_" + offs[o] + "m_";
      const Done* off = find(done, "offset_start", base + "ay_off", PlantKind::kFourWheel);
      const Done* on = find(done, "offset_start", base + "ay_on", PlantKind::kFourWheel);
      if (!off || !on) continue;
      md << "| " << wlabel[w] << " | " << offs[o] << " m | " << fmt(t62[w][o], 2) << " s | "
         << fmt(off->m.time_to_trajectory_s, 2) << " s | " << fmt(off->m.max_lateral_accel_mps2, 1)
         << " | " << verdict(t62[w][o], off->m.time_to_trajectory_s, 0.005) << " | "
         << fmt(on->m.time_to_trajectory_s, 2) << " s | " << fmt(on->m.max_lateral_accel_mps2, 1)
         << " | " << verdict(t62[w][o], on->m.time_to_trajectory_s, 0.005) << " |\n";
      if (o == 2) {  // the largest offset of the table
        for (const Done* d : {off, on}) {
          const double t = d->m.time_to_trajectory_s;
          offset_worst = std::isfinite(t) && std::isfinite(offset_worst)
                             ? std::max(offset_worst, t)
                             : std::numeric_limits<double>::quiet_NaN();
          offset_measured +=
              (offset_measured.empty() ? "" : ", ") + fmt(d->m.time_to_trajectory_s, 2);
        }
      }
    }
  }
  targets.push_back(targetAtMost(offs[2] + " m start offset recovered within " +
                                     fmt(th.t62_worst, 2) + " s (all weight sets, a_y off and on)",
                                 offset_worst, th.t62_worst, offset_measured + " s"));
  auto offsetText = [&](double v) {
    return v >= kOffsetSearchMax - 1e-9
               ? ">= " + fmt(v, 2) + " m (every offset up to the search's end)"
               : fmt(v, 2) + " m";
  };
  md << "\nLargest start offset recovered from (table 5.4 weights, 0.25 m steps, 1 to 8 m; "
        "recovered = |lateral "
        "error| below 0.1 m for good before the 20 s run ends): thesis 1.3 m; ours "
     << offsetText(largest.at("ay_off").first) << " with the a_y limit off, "
     << offsetText(largest.at("ay_on").first) << " with it on, of which "
     << fmt(largest.at("ay_on").second, 2)
     << " m with |a_y| <= 2 m/s² throughout (every 1 ms plant step).\n";
}

// Table 6.3 (noise).
void reportTable63(std::ostringstream& md, std::vector<Target>& targets, const SuiteData& d,
                   const ThesisFigures& th) {
  using sim::PlantKind;
  const auto& done = d.done;
  md << "\n## Table 6.3 — position noise (mean of five seeds)\n\n"
     << "| σ | metric | thesis | ours | | ours, worst seed |\n|---|---|---|---|---|---|\n";
  const auto& t63 = th.t63;
  const auto& sig = th.t63_sigma;
  for (const char* prefix : {"", "kf_"}) {
    if (std::string(prefix) == "kf_") {
      md << "\nWith the odometry Kalman filter between the noisy positions and the controller (our "
            "addition; the thesis feeds the noisy positions directly):\n\n"
         << "| σ | metric | thesis | ours | | ours, worst seed |\n|---|---|---|---|---|---|\n";
    }
    for (int i = 0; i < 4; ++i) {
      double dx = 0, dy = 0, dxw = 0, dyw = 0;
      int n = 0;
      for (int seed = 1; seed <= 5; ++seed) {
        const Done* d =
            find(done, "noise",
                 std::string(prefix) + "sigma_" + sig[i] + "_seed_" + std::to_string(seed),
                 PlantKind::kFourWheel);
        if (!d) continue;
        dx += d->m.all.longitudinal_mean_m;
        dy += d->m.all.lateral_mean_m;
        dxw = std::max(dxw, d->m.all.longitudinal_mean_m);
        dyw = std::max(dyw, d->m.all.lateral_mean_m);
        ++n;
      }
      if (n == 0) continue;
      dx /= n;
      dy /= n;
      md << "| " << sig[i] << " m | Δx mean | " << fmt(t63[i][0]) << " m | " << fmt(dx) << " m | "
         << verdict(t63[i][0], dx, 5e-4) << " | " << fmt(dxw) << " m |\n";
      md << "| " << sig[i] << " m | Δy mean | " << fmt(t63[i][1], i == 3 ? 2 : 3) << " m | "
         << fmt(dy) << " m | " << verdict(t63[i][1], dy, i == 3 ? 5e-3 : 5e-4) << " | " << fmt(dyw)
         << " m |\n";
      if (i == 2) {
        targets.push_back(
            targetAtMost("noise σ = " + sig[i] + " m: lateral mean <= " + fmt(t63[i][1]) + " m (" +
                             (std::string(prefix).empty() ? "noisy positions, as the thesis"
                                                          : "with the Kalman filter") +
                             ")",
                         dy, t63[i][1], fmt(dy, 4) + " m"));
      }
    }
  }
}

// The estimators under noise (issue 13 items 3 and 5): sigma up to 0.5 m, five seeds each, the
// comfort figures beside the tracking errors and the estimate against the plant's truth.
void reportNoiseEstimators(std::ostringstream& md, std::vector<Target>& targets,
                           const SuiteData& d) {
  using sim::PlantKind;
  md << "\n## State estimation under noise (σ up to 0.5 m, five seeds each)\n\n"
     << "Four-wheel plant, straight road at 10 m/s, 30 s. Estimators: none (the thesis: the "
        "controller sees the noisy X, Y and the true heading and speeds), the odometry Kalman "
        "filter (X, Y only; true heading and speeds), the kinematic EKF (10 Hz GNSS, 100 Hz wheel "
        "speed with a 1 % scale error, gyro with a 5 mrad/s bias; the controller sees its X, Y, ψ, "
        "v_x, v_y, r; docs/estimator.md), at σ = 0.5 m also with a dual-antenna GNSS heading "
        "(0.005 rad), and the dynamic EKF (the default whenever a run has noise: the same sensors, "
        "v_y and r as states of the single-track model driven by the steering command, the gyro as "
        "a measurement). Tracking errors: mean "
        "of the five seeds' means, and the worst seed's mean and maximum; the comfort figures: the "
        "worst seed (a_y, a_x at every 1 ms plant step; jerk of a_x and the steering command's "
        "rate at T_s); the estimate: RMS against the plant's truth at the control instants, mean "
        "of the seeds; NIS: mean normalised innovation squared of the GNSS positions (2 for a "
        "consistent filter).\n\n"
     << "| σ | estimator | Δy mean | Δy mean, worst seed | Δy max | Δx mean | max \\|a_y\\| | max "
        "\\|a_x\\| | max jerk | max steer rate | position RMS | cross-track RMS | heading RMS | "
        "speed RMS | NIS |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  const char* sigmas[] = {"0.1", "0.2", "0.3", "0.4", "0.5"};
  const std::pair<const char*, const char*> estimators[] = {
      {"", "none"},
      {"kf_", "odometry Kalman"},
      {"ekf_", "EKF"},
      {"ekf_heading_", "EKF + GNSS heading 0.005 rad"},
      {"ekfdyn_", "dynamic EKF (default)"}};
  for (const char* sig : sigmas) {
    for (const auto& [prefix, label] : estimators) {
      double dy = 0, dyw = 0, dymax = 0, dx = 0, ay = 0, ax = 0, jerk = 0, rate = 0;
      double pos = 0, cross = 0, psi = 0, v = 0, nis = 0;
      int n = 0;
      for (int seed = 1; seed <= 5; ++seed) {
        const Done* r = find(d.done, "noise",
                             std::string(prefix) + "sigma_" + sig + "_seed_" + std::to_string(seed),
                             PlantKind::kFourWheel);
        if (!r) continue;
        const auto& m = r->m;
        dy += m.all.lateral_mean_m;
        dyw = std::max(dyw, m.all.lateral_mean_m);
        dymax = std::max(dymax, m.all.lateral_max_m);
        dx += m.all.longitudinal_mean_m;
        ay = std::max(ay, m.max_lateral_accel_mps2);
        ax = std::max(ax, m.max_abs_long_accel_mps2);
        jerk = std::max(jerk, m.max_jerk_mps3);
        rate = std::max(rate, m.max_steer_rate_rad_s);
        pos += m.estimation.position_rms_m;
        cross += m.estimation.cross_track_rms_m;
        psi += m.estimation.heading_rms_rad;
        v += m.estimation.speed_rms_mps;
        nis += r->gnss_nis_mean;
        ++n;
      }
      if (n == 0) continue;
      const bool has_nis = std::string(prefix).starts_with("ekf");
      md << "| " << sig << " m | " << label << " | " << fmt(dy / n) << " m | " << fmt(dyw)
         << " m | " << fmt(dymax) << " m | " << fmt(dx / n) << " m | " << fmt(ay, 2) << " m/s² | "
         << fmt(ax, 2) << " m/s² | " << fmt(jerk, 1) << " m/s³ | " << fmt(rate, 3) << " rad/s | "
         << fmt(pos / n) << " m | " << fmt(cross / n) << " m | " << fmt(psi / n, 4) << " rad | "
         << fmt(v / n) << " m/s | " << (has_nis ? fmt(nis / n, 2) : std::string("–")) << " |\n";
      if (std::string(sig) == "0.5" && has_nis) {
        const std::string w = std::string("noise σ = 0.5 m, ") + label + " (five seeds): ";
        targets.push_back(
            targetAtMost(w + "lateral mean <= 0.05 m (worst seed)", dyw, 0.05, fmt(dyw, 4) + " m"));
        targets.push_back(
            targetAtMost(w + "lateral max <= 0.20 m", dymax, 0.20, fmt(dymax) + " m"));
        targets.push_back(targetAtMost(w + "max lateral acceleration <= 2 m/s² at every plant step",
                                       ay, 2.0, fmt(ay, 2) + " m/s²"));
        targets.push_back(
            targetAtMost(w + "max longitudinal acceleration <= 2 m/s² at every plant step", ax, 2.0,
                         fmt(ax, 2) + " m/s²"));
      }
    }
  }
}

// Section 6.3 (other vehicles) and 6.4 (real roads).
// A time in the tables, or "—" when there is none (never recovered, never reached).
std::string seconds(double t) {
  return std::isfinite(t) ? fmt(t, 2) + " s" : std::string("—");
}

void mapRoadTable(std::ostringstream& md, std::vector<Target>& targets,
                  const std::vector<Done>& done, const std::string& scenario,
                  const std::string& what, const ThesisFigures* th);

void reportTrafficAndRoads(std::ostringstream& md, std::vector<Target>& targets, const SuiteData& d,
                           const ThesisFigures& th) {
  using sim::PlantKind;
  const auto& done = d.done;
  md << "\n## Section 6.3 — other vehicles\n\n"
     << "The thesis shows the distance kept (figures 6.10, 6.11) without numbers; d_safe = max(20 "
        "m, h v + r).\n\n"
     << "| scenario | plant | min gap | min gap − d_safe | violations | speed error max | QP "
        "failures |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const char* sc : {"follow_slower", "lane_change_into_traffic"}) {
    for (PlantKind p : {PlantKind::kFourWheel, PlantKind::kBicycle}) {
      const Done* d = find(done, sc, "", p);
      if (!d) continue;
      md << "| " << sc << " | " << sim::toString(p) << " | " << fmt(d->m.min_gap_m, 2) << " m | "
         << fmt(d->m.min_gap_margin_m, 3) << " m | " << d->m.safe_distance_violations << " | "
         << fmt(d->m.speed_error_max_mps, 2) << " m/s | " << d->m.qp_failures << " |\n";
    }
  }

  md << "\n## Section 6.4 — real roads (table 6.4 weights)\n\n"
     << "The thesis' road is not published; its figures (Δy mean " << fmt(th.r64.dy)
     << " m, Δy max " << fmt(th.r64.dymax, 1) << " m, Δx mean " << fmt(th.r64.dx, 1)
     << " m, Δx max " << fmt(th.r64.dxmax, 1)
     << " m) are compared with each of ours. Δy, Δx are "
        "against our reference; the lane error is the CoG's distance to the map's own lane "
        "centre (the CSV centre line, projected on its polyline at every control step), and "
        "the target (GCDC accuracy) is on it. Reference → map: the fitted reference's largest "
        "distance to the map where the map is drivable (docs/references.md).\n\n"
     << "Lane error (drivable): the same outside the map's undrivable sections, where the map "
        "is tighter than the truck can steer (90 % of the CoG's curvature at full lock, tan δ_max "
        "/ √(L² + l_r² tan² δ_max)) and the reference leaves the "
        "lane centre by the deviation the loader reports.\n\n";
  mapRoadTable(md, targets, done, "real_road", "real road ", &th);
}

// One row per run of a map-road scenario (CSV centre lines, OpenDRIVE lanes) and the targets of
// issue 11 on the four-wheel runs; th: compare with the thesis' section 6.4 figures.
void mapRoadTable(std::ostringstream& md, std::vector<Target>& targets,
                  const std::vector<Done>& done, const std::string& scenario,
                  const std::string& what, const ThesisFigures* th) {
  md << "| road | plant | Δy mean | Δy max | Δx mean | Δx max | lane error mean | lane error "
        "max | lane error max (drivable) | reference → map max | max a_y | max a_x | max jerk | "
        "QP failures |"
     << (th ? " |" : "") << "\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
     << (th ? "---|" : "") << "\n";
  for (const auto& d : done) {
    if (d.scenario != scenario) continue;
    md << "| " << d.variant << " | " << sim::toString(d.plant) << " | "
       << fmt(d.m.all.lateral_mean_m) << " m | " << fmt(d.m.all.lateral_max_m) << " m | "
       << fmt(d.m.all.longitudinal_mean_m) << " m | " << fmt(d.m.all.longitudinal_max_m) << " m | "
       << fmt(d.m.lane_error_mean_m) << " m | " << fmt(d.m.lane_error_max_m) << " m | "
       << fmt(d.m.lane_error_max_drivable_m) << " m | " << fmt(d.map_deviation_max_m, 4) << " m | "
       << fmt(d.m.max_lateral_accel_mps2, 2) << " | " << fmt(d.m.max_abs_long_accel_mps2, 2)
       << " | " << fmt(d.m.max_jerk_mps3, 1) << " | " << d.m.qp_failures << " |";
    if (th) md << " " << verdict(th->r64.dymax, d.m.all.lateral_max_m, 0.05) << " (Δy max) |";
    md << "\n";
    if (d.plant == sim::PlantKind::kFourWheel) {
      const std::string name = what + d.variant;
      targets.push_back(targetAtMost(name + ": lane error max <= 0.2 m (whole road)",
                                     d.m.lane_error_max_m, 0.2,
                                     fmt(d.m.lane_error_max_m, 3) + " m"));
      targets.push_back(targetAtMost(name + ": lane error max <= 0.2 m where the map is drivable",
                                     d.m.lane_error_max_drivable_m, 0.2,
                                     fmt(d.m.lane_error_max_drivable_m, 3) + " m"));
      targets.push_back(targetAtMost(name + ": reference-to-map deviation <= 0.05 m (drivable)",
                                     d.map_deviation_max_m, 0.05,
                                     fmt(d.map_deviation_max_m, 4) + " m"));
      targets.push_back(targetAtMost(name + ": zero QP failures", d.m.qp_failures, 0.0,
                                     std::to_string(d.m.qp_failures)));
    }
  }
}

// OpenDRIVE lanes (issue 11 items 1 and 6).
void reportOpenDriveRoads(std::ostringstream& md, std::vector<Target>& targets,
                          const SuiteData& d) {
  md << "\n## OpenDRIVE lanes (issue 11)\n\n"
     << "`scenarios/opendrive_roads.yaml`: one lane of each sample of data/opendrive/ (esmini, "
        "MPL-2.0), four-wheel plant, table 6.4 weights, the lane's centre line from the "
        "OpenDRIVE geometry (docs/opendrive.md). Lane error: the CoG's distance to that centre "
        "line at every control step. Max a_y, a_x: plant, at every control step [m/s²]; max jerk "
        "[m/s³].\n\n";
  mapRoadTable(md, targets, d.roads, "opendrive_roads", "OpenDRIVE ", nullptr);
}

// The speed range and large initial errors (issue 13 item 5).
void reportSpeedAndRecovery(std::ostringstream& md, std::vector<Target>& targets,
                            const SuiteData& d) {
  md << "\n## Speed, offsets and heading errors (issue 13)\n\n"
     << "`scenarios/speed_and_recovery.yaml`, table 6.4 weights, the controller's defaults "
        "(a_y limit: the complete a_y from 10 m/s, the steady part below 7 m/s, both with the "
        "jump of a steering step; terminal weight diag(Q_f)). Plant truth: max |a_y|, |a_x| at "
        "every plant step; jerk of a_x and the steering command's rate at T_s; recovered = "
        "|lateral error| < 0.1 m for good (— = not by the end). Norisring: the speed limit; the "
        "profile keeps |a_lat| <= 1.6 m/s² in the bends, so the largest errors are in the bends "
        "at the same speed whatever the limit.\n\n"
     << "| run | max v_x | Δy max | recovered after | max a_y | max a_x | max jerk | max steer "
        "rate | QP failures |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : d.recovery) {
    const auto& m = r.m;
    md << "| " << r.spec.name << " | " << fmt(r.max_speed_mps, 1) << " m/s | "
       << fmt(m.all.lateral_max_m, 3) << " m | " << seconds(m.time_to_trajectory_s) << " | "
       << fmt(m.max_lateral_accel_mps2, 2) << " m/s² | " << fmt(m.max_abs_long_accel_mps2, 2)
       << " m/s² | " << fmt(m.max_jerk_mps3, 1) << " m/s³ | " << fmt(m.max_steer_rate_rad_s, 2)
       << " rad/s | " << m.qp_failures << " |\n";
    const std::string& v = r.variant;
    const std::string& n = r.spec.name;
    const double recovered =
        std::isfinite(m.time_to_trajectory_s) ? m.time_to_trajectory_s : INFINITY;
    if (v == "lane_change_25mps") {
      targets.push_back(targetAtMost(n + ": Δy max <= 0.05 m", m.all.lateral_max_m, 0.05,
                                     fmt(m.all.lateral_max_m, 4) + " m"));
    }
    if (v == "offset_1m_25mps" || v == "offset_3.5m_10mps" || v == "heading_error_20deg") {
      targets.push_back(targetAtMost(n + ": recovered (|lateral error| < 0.1 m for good)",
                                     recovered, r.spec.duration_s,
                                     seconds(m.time_to_trajectory_s)));
    }
    targets.push_back(targetAtMost(n + ": |a_y| <= 2 m/s² (plant)", m.max_lateral_accel_mps2, 2.0,
                                   fmt(m.max_lateral_accel_mps2, 2) + " m/s²"));
    targets.push_back(targetAtMost(n + ": |a_x| <= 2 m/s² (plant)", m.max_abs_long_accel_mps2, 2.0,
                                   fmt(m.max_abs_long_accel_mps2, 2) + " m/s²"));
  }
}

// Figure 5.2.
void reportTiming(std::ostringstream& md, std::vector<Target>& /*targets*/, const SuiteData& d,
                  const ThesisFigures& th) {
  const auto& timing_rows = d.timing_rows;
  md << "\n## Figure 5.2 — time of one control step against the horizon\n\n"
     << "Whole controller step (linearise, condense, constraints, solve) in the closed loop of the "
        "turn, bicycle "
        "plant. The thesis gives "
     << fmt(th.step_us, 0) << " µs at H = " << th.step_horizon << " (MATLAB, quadprog).\n\n"
     << "| H | thesis | median | p99 | max | |\n|---|---|---|---|---|---|\n";
  for (const auto& [H, s] : timing_rows) {
    md << "| " << H << " | "
       << (H == th.step_horizon ? fmt(th.step_us, 0) + " µs" : std::string("—")) << " | "
       << fmt(s.median, 1) << " µs | " << fmt(s.p99, 1) << " µs | " << fmt(s.max, 1) << " µs | "
       << (H == th.step_horizon ? verdict(th.step_us, s.median, 0.5) : "") << " |\n";
  }
}

// The realistic truck's table and targets.
void reportRealisticTruck(std::ostringstream& md, std::vector<Target>& targets, const SuiteData& d,
                          const ThesisFigures& /*th*/) {
  const auto& realistic = d.realistic;
  md << "\n## The same experiments on the realistic truck\n\n"
     << "`" << kRealisticTruck
     << "` (Magic Formula truck tyres, roll and load transfer, steering actuator, AMT): the "
        "thesis' scenarios unchanged. No thesis figures to compare with. Plant truth: "
        "lateral error against the reference, |a_y| and |LTR| (load transfer ratio) at every "
        "plant step; a wheel lift is flagged.\n\n"
     << "| run | lat mean m | lat max m | max a_y m/s² | max roll deg | max LTR | wheel lift "
        "steps | QP failures | fallback steps |\n|---|---|---|---|---|---|---|---|---|\n";
  int realistic_lift = 0, realistic_failures = 0;
  for (const auto& d : realistic) {
    md << "| " << d.spec.name << " | " << fmt(d.m.all.lateral_mean_m) << " | "
       << fmt(d.m.all.lateral_max_m) << " | " << fmt(d.m.max_lateral_accel_mps2, 2) << " | "
       << fmt(d.m.max_roll_rad * 180.0 / 3.14159265358979323846, 2) << " | "
       << fmt(d.m.max_load_transfer_ratio, 3) << " | "
       << (d.m.wheel_lift_steps > 0 ? "**" + std::to_string(d.m.wheel_lift_steps) + "**"
                                    : std::string("0"))
       << " | " << d.m.qp_failures << " | " << d.m.fallback_steps << " |\n";
    realistic_lift += d.m.wheel_lift_steps;
    realistic_failures += d.m.qp_failures;
  }
  targets.push_back(targetAtMost("realistic truck: no wheel lift (all runs)", realistic_lift, 0.0,
                                 std::to_string(realistic_lift) + " plant steps"));
  targets.push_back(targetAtMost("realistic truck: zero QP failures (all runs)", realistic_failures,
                                 0.0, std::to_string(realistic_failures)));
}

// Issue 10: the traffic scenarios' safety figures (plant truth at every plant step) and targets.
void reportSafetyInTraffic(std::ostringstream& md, std::vector<Target>& targets,
                           const SuiteData& d) {
  md << "\n## Safety in traffic (issue 10)\n\n"
     << "Plant truth at every plant step: footprint overlap (oriented rectangles), the gap bumper "
        "to bumper along our heading to the vehicles in our corridor, time to collision = gap / "
        "closing speed, the smallest v_x. Emergency braking: time with the command below "
        "a_min. A collision ends the run (end = collision) and fails it.\n\n"
     << "| run | end | collisions | first collision | min bumper gap | min TTC | violations | "
        "emergency braking | min v_x | QP failures | fallback steps |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  int collisions = 0, failures = 0, stop_go_violations = 0;
  double min_speed = INFINITY, brake_gap = INFINITY, cut_in_below = 0.0;
  for (const auto& t : d.traffic) {
    const auto& m = t.m;
    md << "| " << t.spec.name << " | " << (m.collisions > 0 ? "**collision**" : "completed")
       << " | " << m.collisions << " | "
       << (std::isfinite(m.first_collision_s) ? fmt(m.first_collision_s, 2) + " s" : "—") << " | "
       << fmt(m.min_bumper_gap_m, 2) << " m | " << fmt(m.min_time_to_collision_s, 2) << " s | "
       << m.safe_distance_violations << " | " << fmt(m.emergency_braking_s, 2) << " s | "
       << fmt(m.min_speed_mps, 3) << " m/s | " << m.qp_failures << " | " << m.fallback_steps
       << " |\n";
    collisions += m.collisions;
    failures += m.qp_failures;
    if (std::isfinite(m.min_speed_mps)) min_speed = std::min(min_speed, m.min_speed_mps);
    if (t.scenario == "lead_emergency_brake" && std::isfinite(m.min_bumper_gap_m))
      brake_gap = std::min(brake_gap, m.min_bumper_gap_m);
    if (t.scenario == "stop_and_go") stop_go_violations += m.safe_distance_violations;
    if (t.scenario == "cut_in") {
      cut_in_below = std::max(cut_in_below, m.safe_distance_violations * t.spec.controller.dt_s);
    }
  }
  targets.push_back(targetAtMost("traffic scenarios: zero collisions (all runs)", collisions, 0.0,
                                 std::to_string(collisions)));
  targets.push_back(targetAtLeast("traffic scenarios: never reversing (min v_x >= 0)", min_speed,
                                  0.0, fmt(min_speed, 3) + " m/s"));
  targets.push_back(targetAtLeast("lead_emergency_brake: bumper gap never below r_safe = 5 m",
                                  brake_gap, 5.0, fmt(brake_gap, 2) + " m"));
  targets.push_back(targetAtMost("traffic scenarios: zero QP failures (all runs)", failures, 0.0,
                                 std::to_string(failures)));
  targets.push_back(targetAtMost("stop_and_go: zero safe-distance violations", stop_go_violations,
                                 0.0, std::to_string(stop_go_violations)));
  targets.push_back(targetAtMost("cut_in: time below d_safe (all of it after the cut-in) <= 5 s",
                                 cut_in_below, 5.0, fmt(cut_in_below, 2) + " s"));
  md << "\nRandomized traffic (`scenarios/randomized_traffic.yaml`, physically avoidable draws "
        "only, docs/montecarlo.md): the first "
     << kSuiteMonteCarloRuns
     << " runs per plant of the file's seed (runs.csv of `truckmpc "
        "montecarlo` with the same seed has the same rows).\n\n"
     << "| batch | runs | with a collision | reversing | ending in fallback | with violations not "
        "caused by a cut-in | worst bumper gap | worst TTC | emergency braking (max) | QP "
        "failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  int mc_collisions = 0, mc_reversing = 0, mc_fallback = 0;
  for (const auto& b : d.randomized) {
    int reversing = 0, fallback = 0, violating = 0, qp = 0;
    double gap = INFINITY, ttc = INFINITY, brake = 0.0;
    for (const auto& r : b.rows) {
      reversing += r.metrics.min_speed_mps < -0.01;
      fallback += r.ended_in_fallback;
      violating += r.violations_not_cut_in > 0;
      qp += r.metrics.qp_failures;
      if (std::isfinite(r.metrics.min_bumper_gap_m))
        gap = std::min(gap, r.metrics.min_bumper_gap_m);
      if (std::isfinite(r.metrics.min_time_to_collision_s))
        ttc = std::min(ttc, r.metrics.min_time_to_collision_s);
      brake = std::max(brake, r.metrics.emergency_braking_s);
    }
    const int collided = runsWithCollision(b.rows);
    md << "| " << b.name << " | " << b.rows.size() << " | " << collided << " | " << reversing
       << " | " << fallback << " | " << violating << " | " << fmt(gap, 2) << " m | " << fmt(ttc, 2)
       << " s | " << fmt(brake, 2) << " s | " << qp << " |\n";
    mc_collisions += collided;
    mc_reversing += reversing;
    mc_fallback += fallback;
  }
  targets.push_back(targetAtMost("randomized traffic: no run with a collision", mc_collisions, 0.0,
                                 std::to_string(mc_collisions)));
  targets.push_back(targetAtMost("randomized traffic: no run reversing", mc_reversing, 0.0,
                                 std::to_string(mc_reversing)));
  targets.push_back(targetAtMost("randomized traffic: no run ending in fallback", mc_fallback, 0.0,
                                 std::to_string(mc_fallback)));
}

// Starts, stops and continuous-curvature manoeuvres (issue 11 items 4-6).
void reportStartsAndManoeuvres(std::ostringstream& md, std::vector<Target>& targets,
                               const SuiteData& d) {
  md << "\n## Starts, stops and continuous-curvature manoeuvres (issue 11)\n\n"
     << "Four-wheel plant, table 6.4 weights; `scenarios/starts_and_stops.yaml` and "
        "`scenarios/continuous_curvature.yaml` (septic lane change, clothoid turn; "
        "docs/references.md). Plant truth at every plant step: max |a_y|, max |a|, min v_x; "
        "recovered = |lateral error| < 0.1 m for good; t(9.9 m/s) = first time v_x >= 9.9 m/s; "
        "at the end: v_x and the along-track error to the reference (at a stop: to its point).\n\n"
     << "| run | Δy max | recovered after | max a_y | max a | min v_x | t(9.9 m/s) | v_x at the "
        "end | Δx at the end | QP failures |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : d.starts) {
    const auto& m = r.m;
    md << "| " << r.spec.name << " | " << fmt(m.all.lateral_max_m, 4) << " m | "
       << seconds(m.time_to_trajectory_s) << " | " << fmt(m.max_lateral_accel_mps2, 2) << " m/s² | "
       << fmt(m.max_abs_long_accel_mps2, 2) << " m/s² | " << fmt(m.min_speed_mps, 3) << " m/s | "
       << seconds(r.time_to_9_9_mps_s) << " | " << fmt(r.end_speed_mps, 3) << " m/s | "
       << fmt(r.end_longitudinal_m, 3) << " m | " << m.qp_failures << " |\n";
    const std::string& v = r.variant;
    const auto& n = r.spec.name;
    if (v == "standstill_start") {
      targets.push_back(
          targetAtMost(n + ": 0 -> 10 m/s (9.9) in <= 15 s",
                       std::isfinite(r.time_to_9_9_mps_s) ? r.time_to_9_9_mps_s : INFINITY, 15.0,
                       seconds(r.time_to_9_9_mps_s)));
      targets.push_back(targetAtMost(n + ": |a| <= 1 m/s² (plant)", m.max_abs_long_accel_mps2, 1.0,
                                     fmt(m.max_abs_long_accel_mps2, 3) + " m/s²"));
    }
    if (v == "standstill_start" || v == "stop_at_end" || v == "stop_line" ||
        v == "standstill_start_mid_road") {
      targets.push_back(targetAtLeast(n + ": no reversing (min v_x >= 0)", m.min_speed_mps, 0.0,
                                      fmt(m.min_speed_mps, 4) + " m/s"));
    }
    if (v == "heading_error_30deg") {
      targets.push_back(
          targetAtMost(n + ": recovered (|lateral error| < 0.1 m for good)",
                       std::isfinite(m.time_to_trajectory_s) ? m.time_to_trajectory_s : INFINITY,
                       r.spec.duration_s, seconds(m.time_to_trajectory_s)));
      targets.push_back(targetAtMost(n + ": |a_y| <= 2 m/s² (plant)", m.max_lateral_accel_mps2, 2.0,
                                     fmt(m.max_lateral_accel_mps2, 2) + " m/s²"));
    }
    if (v == "stop_at_end" || v == "stop_line" || v == "standstill_start_mid_road") {
      // At rest at the stop: below the controller's standstill speed, within 0.5 m of its point.
      targets.push_back(targetAtMost(n + ": at rest at the end (v_x <= 0.1 m/s)",
                                     std::abs(r.end_speed_mps), 0.1,
                                     fmt(r.end_speed_mps, 3) + " m/s"));
      targets.push_back(targetAtMost(n + ": stopped within 0.5 m of the stop",
                                     std::abs(r.end_longitudinal_m), 0.5,
                                     fmt(r.end_longitudinal_m, 3) + " m"));
    }
    if (v == "lane_change_10mps" || v == "lane_change_25mps") {
      targets.push_back(targetAtMost(n + ": Δy max <= 0.010 m", m.all.lateral_max_m, 0.010,
                                     fmt(m.all.lateral_max_m, 4) + " m"));
      targets.push_back(targetAtMost(n + ": |a_y| <= 2 m/s² at every plant step",
                                     m.max_lateral_accel_mps2, 2.0,
                                     fmt(m.max_lateral_accel_mps2, 2) + " m/s²"));
    }
    targets.push_back(
        targetAtMost(n + ": zero QP failures", m.qp_failures, 0.0, std::to_string(m.qp_failures)));
  }
  md << "\nheading_error_30deg runs with the complete a_y = v̇_y + v_x ψ̇ in the controller's "
        "lateral-acceleration limit (`lateral_accel_transient: true`, as offset_start's a_y-on "
        "runs): turning 30° back within 2 m/s² needs an arc of radius v²/a_y = 50 m, so the truck "
        "swings several metres out (its Δy max) before it is back for good. "
        "heading_error_30deg_steady_ay_limit is the same start with the first design's limit on "
        "v_x ψ̇ alone at every speed, without the steering step's jump, which sees neither the "
        "side-slip transient nor the steps: back sooner, far above 2 m/s² (no target; shown for "
        "comparison). In the stops, max a includes the instant the truck comes to rest: the "
        "controller's standstill hold (faded in to `standstill_hold_decel_mps2` at rest below "
        "`standstill_speed_mps`) and the plant's stop-and-hold brake pedal (`hold_brake` below "
        "`hold_speed_mps`); the reference's own deceleration is at most the profile's 0.8 "
        "m/s².\n";
}

// Targets over every run; the timing targets apart (timing.json).
std::vector<Target> globalTargets(std::vector<Target>& targets, const SuiteData& d) {
  using sim::PlantKind;
  const auto& done = d.done;
  const double wall = d.wall;
  // Global targets over every run.
  int violations = 0, failures = 0;
  double worst_speed = 0.0, worst_ay = 0.0, rtf_min = INFINITY;
  std::string worst_speed_run, worst_ay_run, worst_speed_free_run;
  double worst_speed_free = 0.0;
  for (const auto& d : done) {
    violations += d.m.safe_distance_violations;
    failures += d.m.qp_failures;
    const bool noisy = d.spec.position_noise_std_m > 0.0;
    const bool ay_off_offset =
        d.scenario == "offset_start" && !d.spec.controller.lateral_accel_limit;
    if (!noisy && !ay_off_offset && d.spec.vehicles.empty() &&
        d.m.speed_error_max_mps > worst_speed_free) {
      worst_speed_free = d.m.speed_error_max_mps;
      worst_speed_free_run = d.spec.name;
    }
    if (!noisy && !ay_off_offset && d.m.speed_error_max_mps > worst_speed) {
      worst_speed = d.m.speed_error_max_mps;
      worst_speed_run = d.spec.name;
    }
    if (!noisy && !ay_off_offset && d.m.max_lateral_accel_mps2 > worst_ay) {
      worst_ay = d.m.max_lateral_accel_mps2;
      worst_ay_run = d.spec.name;
    }
    if (d.plant == PlantKind::kFourWheel) rtf_min = std::min(rtf_min, d.m.real_time_factor);
  }
  targets.push_back(targetAtMost("zero safe-distance violations (all runs)", violations, 0.0,
                                 std::to_string(violations)));
  targets.push_back(
      targetAtMost("zero QP failures (all runs)", failures, 0.0, std::to_string(failures)));
  targets.push_back(targetAtMost(
      "speed error <= 0.5 m/s in every run without noise (offset runs with a_y off excepted)",
      worst_speed, 0.5, fmt(worst_speed, 3) + " m/s (" + worst_speed_run + ")"));
  targets.push_back(targetAtMost(
      "the same, also without other vehicles (a slower "
      "preceding vehicle holds the truck below its 10 m/s reference by design)",
      worst_speed_free, 0.5, fmt(worst_speed_free, 3) + " m/s (" + worst_speed_free_run + ")"));
  // max_lateral_accel_mps2 is plant truth: the largest |a_y| over every 1 ms plant step.
  targets.push_back(
      targetAtMost("lateral acceleration <= 2 m/s² in every run without noise (offset runs with "
                   "a_y off excepted)",
                   worst_ay, 2.0, fmt(worst_ay, 2) + " m/s² (" + worst_ay_run + ")"));
  // Timings apart from the deterministic results (timing.json).
  const std::vector<Target> timing_targets = {
      targetAtMost("suite finishes in <= 60 s", wall, 60.0, fmt(wall, 1) + " s"),
      targetAtLeast("four-wheel closed loop >= 200x real time (slowest run)", rtf_min, 200.0,
                    fmt(rtf_min, 0) + "x")};

  return timing_targets;
}

// The suite's database (schema: docs/sweeps.md, "The suite's tables"). Every double goes in as
// an IEEE double (runs: inside summary_json, whose numbers print back to the same bits; the
// suite's tables: REAL columns) and comes back bit for bit, so the report printed from the
// database is the report of the runs.

using io::DbValue;

// The suite's tables the report needs (with runs).
const char* const kSuiteTables[] = {
    "runs",         "suite_runs",       "suite_offset_search", "suite_largest_offset",
    "suite_timing", "suite_randomized", "suite_values"};

// The columns of suite_randomized after its key (batch_position, batch, run_index, run_seed):
// the metrics of a randomized-traffic run the report reads.
struct RandomizedColumn {
  const char* name;
  double (*get)(const MonteCarloRow&);
  void (*set)(MonteCarloRow&, double);
  bool integer;
};
#define TRUCKMPC_REAL_COLUMN(name, field)                                                       \
  RandomizedColumn {                                                                            \
#name, [](const MonteCarloRow&                                                              \
                  r) { return static_cast<double>(field); }, [](MonteCarloRow & r,              \
                                                                double v) { field = v; }, false \
  }
#define TRUCKMPC_INT_COLUMN(name, field)                                                             \
  RandomizedColumn {                                                                                 \
#name,                                                                                           \
        [](const MonteCarloRow&                                                                      \
               r) { return static_cast<double>(field); },                                            \
                                                       [](MonteCarloRow & r,                         \
                                                          double                                     \
                                                              v) { field = static_cast<int>(v); },   \
                                                                                                true \
  }
const RandomizedColumn kRandomizedColumns[] = {
    TRUCKMPC_INT_COLUMN(collisions, r.metrics.collisions),
    TRUCKMPC_REAL_COLUMN(first_collision_s, r.metrics.first_collision_s),
    TRUCKMPC_REAL_COLUMN(min_time_to_collision_s, r.metrics.min_time_to_collision_s),
    TRUCKMPC_REAL_COLUMN(min_bumper_gap_m, r.metrics.min_bumper_gap_m),
    TRUCKMPC_REAL_COLUMN(min_gap_m, r.metrics.min_gap_m),
    TRUCKMPC_REAL_COLUMN(min_gap_margin_m, r.metrics.min_gap_margin_m),
    TRUCKMPC_INT_COLUMN(safe_distance_violations, r.metrics.safe_distance_violations),
    TRUCKMPC_INT_COLUMN(violations_not_cut_in, r.violations_not_cut_in),
    TRUCKMPC_REAL_COLUMN(emergency_braking_s, r.metrics.emergency_braking_s),
    TRUCKMPC_REAL_COLUMN(min_speed_mps, r.metrics.min_speed_mps),
    TRUCKMPC_INT_COLUMN(qp_failures, r.metrics.qp_failures),
    TRUCKMPC_INT_COLUMN(fallback_steps, r.metrics.fallback_steps),
    RandomizedColumn{"ended_in_fallback",
                     [](const MonteCarloRow& r) { return r.ended_in_fallback ? 1.0 : 0.0; },
                     [](MonteCarloRow& r, double v) { r.ended_in_fallback = v != 0.0; }, true},
    TRUCKMPC_INT_COLUMN(control_steps, r.metrics.control_steps),
    TRUCKMPC_REAL_COLUMN(max_abs_long_accel_mps2, r.metrics.max_abs_long_accel_mps2),
    TRUCKMPC_REAL_COLUMN(max_jerk_mps3, r.metrics.max_jerk_mps3),
    TRUCKMPC_REAL_COLUMN(lateral_error_max_m, r.metrics.all.lateral_max_m),
};
#undef TRUCKMPC_REAL_COLUMN
#undef TRUCKMPC_INT_COLUMN

// Stores the suite in `db_path` (a new file, or a database without a suite): every run as a row
// of runs (batch "suite", its summary.json) and of suite_runs, and the suite-level results.
// Returns the runs stored.
long long storeSuiteData(const SuiteData& d, const std::string& db_path,
                         const std::string& scenarios_dir) {
  io::ResultsDb db(db_path);
  std::vector<std::vector<DbValue>> runs;
  long long position = 0;
  for (const Family& f : kFamilies) {
    for (const Done& r : d.*f.runs) {
      const auto i = static_cast<std::size_t>(position);
      if (i >= d.experiments.size() || i >= d.timing_experiments.size() ||
          d.experiments[i].at("run") != r.spec.name) {
        throw std::logic_error("suite: run " + r.spec.name + " has no summary at its place");
      }
      const std::string file = scenarios_dir + "/" + r.scenario + ".yaml";
      const io::RunRecord rec = suiteRecord(d.experiments[i].dump(), r.spec.name,
                                            fs::is_regular_file(file) ? file : "", position);
      db.insert(rec);
      const sim::Stats& s = r.m.controller_step_us;
      runs.push_back({rec.run_key, position, std::string(f.name), r.time_to_9_9_mps_s,
                      r.end_speed_mps, r.end_longitudinal_m, r.max_speed_mps, s.mean, s.median,
                      s.p99, s.max, r.m.sim_wall_time_s, r.m.real_time_factor});
      ++position;
    }
  }
  db.insertRows(
      "suite_runs",
      {"run_key", "position", "family", "time_to_9_9_mps_s", "end_speed_mps", "end_longitudinal_m",
       "max_speed_mps", "controller_step_mean_us", "controller_step_median_us",
       "controller_step_p99_us", "controller_step_max_us", "sim_wall_time_s", "real_time_factor"},
      runs);

  std::vector<std::vector<DbValue>> offsets;
  for (const auto& o : d.offsets) {
    const Json& t = o.at("time_to_trajectory_s");
    offsets.push_back({static_cast<long long>(offsets.size()),
                       static_cast<long long>(o.at("lateral_accel_limit").get<bool>()),
                       o.at("offset_m").get<double>(),
                       static_cast<long long>(o.at("recovered").get<bool>()),
                       t.is_null() ? DbValue{} : DbValue{t.get<double>()},
                       o.at("max_lateral_accel_mps2").get<double>()});
  }
  db.insertRows("suite_offset_search",
                {"position", "lateral_accel_limit", "offset_m", "recovered", "time_to_trajectory_s",
                 "max_lateral_accel_mps2"},
                offsets);
  std::vector<std::vector<DbValue>> largest;
  for (const auto& [label, v] : d.largest) largest.push_back({label, v.first, v.second});
  db.insertRows("suite_largest_offset", {"label", "recovered_m", "recovered_within_ay_m"}, largest);
  std::vector<std::vector<DbValue>> timing;
  for (const auto& [H, s] : d.timing_rows)
    timing.push_back({static_cast<long long>(H), s.mean, s.median, s.p99, s.max});
  db.insertRows("suite_timing", {"horizon", "mean_us", "median_us", "p99_us", "max_us"}, timing);

  std::vector<std::string> columns = {"batch_position", "batch", "run_index", "run_seed"};
  for (const auto& c : kRandomizedColumns) columns.emplace_back(c.name);
  std::vector<std::vector<DbValue>> randomized;
  for (std::size_t b = 0; b < d.randomized.size(); ++b) {
    for (const MonteCarloRow& r : d.randomized[b].rows) {
      // The seed's 64 bits as SQLite's signed integer (as runs.seed).
      std::vector<DbValue> row = {static_cast<long long>(b), d.randomized[b].name,
                                  static_cast<long long>(r.index),
                                  static_cast<long long>(r.run_seed)};
      for (const auto& c : kRandomizedColumns) {
        const double v = c.get(r);
        if (c.integer) {
          row.emplace_back(static_cast<long long>(v));
        } else {
          row.emplace_back(v);
        }
      }
      randomized.push_back(std::move(row));
    }
  }
  db.insertRows("suite_randomized", columns, randomized);
  db.insertRows("suite_values", {"name", "value"}, {{std::string("wall_time_s"), d.wall}});
  db.endWriteAheadLog();  // one file: OUT/results.sqlite alone is the whole suite
  return position;
}

// A cell read back: a REAL (or an INTEGER) as a double, NULL as NaN.
double realOf(const DbValue& v, const std::string& what) {
  if (const auto* x = std::get_if<double>(&v)) return *x;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  if (std::holds_alternative<std::monostate>(v)) return NAN;
  throw std::invalid_argument(what + " is text; allowed: a number or NULL");
}
long long integerOf(const DbValue& v, const std::string& what) {
  if (const auto* i = std::get_if<long long>(&v)) return *i;
  throw std::invalid_argument(what + " is not an integer");
}
std::string textOf(const DbValue& v, const std::string& what) {
  if (const auto* t = std::get_if<std::string>(&v)) return *t;
  throw std::invalid_argument(what + " is not text");
}

// A number of a summary: null (a non-finite value) is NaN; an absent key throws.
double summaryNumber(const Json& j, const char* key) {
  const Json& v = j.at(key);
  return v.is_null() ? NAN : v.get<double>();
}

sim::PlantKind plantOf(const std::string& name) {
  for (sim::PlantKind p : {sim::PlantKind::kBicycle, sim::PlantKind::kFourWheel}) {
    if (name == sim::toString(p)) return p;
  }
  throw std::invalid_argument("plant '" + name + "' is not allowed; allowed: bicycle, four_wheel");
}

// A run of the suite from its summary.json (the inverse of io::detail::summaryObject for what
// the report reads: the run's name, plant, seed, the settings of `parameters` below, every
// metric of the summary; not all.samples, which the summary does not hold).
Done doneFromSummary(const Json& j) {
  Done r;
  r.scenario = j.at("scenario").get<std::string>();
  r.variant = j.at("variant").get<std::string>();
  r.plant = plantOf(j.at("plant").get<std::string>());
  r.spec.name = j.at("run").get<std::string>();
  r.spec.plant = r.plant;
  r.spec.seed = j.at("seed").get<std::uint64_t>();
  const Json& p = j.at("parameters");
  r.spec.duration_s = p.at("duration_s").get<double>();
  r.spec.controller.horizon = p.at("horizon").get<int>();
  r.spec.controller.dt_s = p.at("dt_s").get<double>();
  for (int i = 0; i < 6; ++i) {
    r.spec.controller.q_diag[i] = p.at("q_diag").at(i).get<double>();
    r.spec.controller.qf_diag[i] = p.at("qf_diag").at(i).get<double>();
  }
  for (int i = 0; i < 2; ++i) r.spec.controller.r_diag[i] = p.at("r_diag").at(i).get<double>();
  r.spec.controller.lateral_accel_limit = p.at("lateral_accel_limit").get<bool>();
  r.spec.controller.lateral_accel_transient = p.at("lateral_accel_transient").get<bool>();
  r.spec.initial_lateral_offset_m = p.at("initial_lateral_offset_m").get<double>();
  r.spec.position_noise_std_m = p.at("position_noise_std_m").get<double>();
  r.spec.vehicles.resize(p.at("vehicles").get<std::size_t>());
  sim::RunMetrics& m = r.m;
  m.all.lateral_mean_m = summaryNumber(j, "lateral_error_mean_m");
  m.all.lateral_max_m = summaryNumber(j, "lateral_error_max_m");
  m.all.longitudinal_mean_m = summaryNumber(j, "longitudinal_error_mean_m");
  m.all.longitudinal_max_m = summaryNumber(j, "longitudinal_error_max_m");
  const Json& w = j.at("manoeuvre");
  m.manoeuvre.lateral_mean_m = summaryNumber(w, "lateral_error_mean_m");
  m.manoeuvre.lateral_max_m = summaryNumber(w, "lateral_error_max_m");
  m.manoeuvre.longitudinal_mean_m = summaryNumber(w, "longitudinal_error_mean_m");
  m.manoeuvre.longitudinal_max_m = summaryNumber(w, "longitudinal_error_max_m");
  m.manoeuvre.samples = w.at("samples").get<int>();
  m.lane_error_mean_m = summaryNumber(j, "lane_error_mean_m");
  m.lane_error_max_m = summaryNumber(j, "lane_error_max_m");
  m.lane_error_max_drivable_m = summaryNumber(j, "lane_error_max_drivable_m");
  r.map_deviation_max_m = summaryNumber(j, "reference_map_deviation_max_drivable_m");
  m.speed_error_max_mps = summaryNumber(j, "speed_error_max_mps");
  m.max_lateral_accel_mps2 = summaryNumber(j, "max_lateral_accel_mps2");
  m.max_load_transfer_ratio = summaryNumber(j, "max_load_transfer_ratio");
  m.wheel_lift_steps = j.at("wheel_lift_steps").get<int>();
  m.max_roll_rad = summaryNumber(j, "max_roll_rad");
  m.max_abs_long_accel_mps2 = summaryNumber(j, "max_abs_long_accel_mps2");
  m.max_jerk_mps3 = summaryNumber(j, "max_jerk_mps3");
  m.max_steer_rate_rad_s = summaryNumber(j, "max_steer_rate_rad_s");
  if (j.contains("estimation")) {
    const Json& e = j.at("estimation");
    m.estimation.position_rms_m = summaryNumber(e, "position_rms_m");
    m.estimation.cross_track_rms_m = summaryNumber(e, "cross_track_rms_m");
    m.estimation.heading_rms_rad = summaryNumber(e, "heading_rms_rad");
    m.estimation.speed_rms_mps = summaryNumber(e, "speed_rms_mps");
    m.estimation.yaw_rate_rms_rad_s = summaryNumber(e, "yaw_rate_rms_rad_s");
    if (e.contains("gnss_position")) {
      r.gnss_nis_mean = summaryNumber(e.at("gnss_position"), "nis_mean");
    }
  }
  m.min_gap_m = summaryNumber(j, "min_gap_m");
  m.min_gap_margin_m = summaryNumber(j, "min_gap_margin_m");
  m.safe_distance_violations = j.at("safe_distance_violations").get<int>();
  m.collisions = j.at("collisions").get<int>();
  m.first_collision_s = summaryNumber(j, "first_collision_s");
  m.min_bumper_gap_m = summaryNumber(j, "min_bumper_gap_m");
  m.min_time_to_collision_s = summaryNumber(j, "min_time_to_collision_s");
  m.emergency_braking_s = summaryNumber(j, "emergency_braking_s");
  m.min_speed_mps = summaryNumber(j, "min_speed_mps");
  m.time_to_trajectory_s = summaryNumber(j, "time_to_trajectory_s");
  m.qp_failures = j.at("qp_failures").get<int>();
  m.fallback_steps = j.at("fallback_steps").get<int>();
  m.control_steps = j.at("control_steps").get<int>();
  return r;
}

// The suite read back from its database (what storeSuiteData wrote).
SuiteData loadSuiteData(const std::string& path) {
  const io::ResultsDb db = io::ResultsDb::openReadOnly(path);
  if (db.schemaVersion() != io::kResultsSchemaVersion) {
    throw std::invalid_argument(
        path + ": results schema version " + std::to_string(db.schemaVersion()) +
        " holds no suite results; allowed: version " + std::to_string(io::kResultsSchemaVersion) +
        ", the results.sqlite of truckmpc suite (docs/sweeps.md)");
  }
  for (const char* t : kSuiteTables) {
    if (!db.hasTable(t)) {
      throw std::invalid_argument(path + ": table '" + t +
                                  "' is missing; allowed: the results.sqlite of truckmpc suite "
                                  "(schema version " +
                                  std::to_string(io::kResultsSchemaVersion) + ", docs/sweeps.md)");
    }
  }
  SuiteData d;
  std::string where = "table suite_runs";
  try {
    const io::DbRows runs = db.query(
        "SELECT s.family, r.summary_json, s.time_to_9_9_mps_s, s.end_speed_mps, "
        "s.end_longitudinal_m, s.max_speed_mps, s.controller_step_mean_us, "
        "s.controller_step_median_us, "
        "s.controller_step_p99_us, s.controller_step_max_us, s.sim_wall_time_s, "
        "s.real_time_factor FROM suite_runs s LEFT JOIN runs r ON r.run_key = s.run_key ORDER BY "
        "s.position");
    if (runs.rows.empty()) {
      throw std::invalid_argument(
          "table suite_runs is empty (a database of sweep or montecarlo?); allowed: the "
          "results.sqlite of truckmpc suite");
    }
    for (const auto& row : runs.rows) {
      const std::string family = textOf(row[0], "suite_runs.family");
      const Family* f = nullptr;
      for (const Family& k : kFamilies) {
        if (family == k.name) f = &k;
      }
      if (!f) {
        std::string allowed;
        for (const Family& k : kFamilies)
          allowed += (allowed.empty() ? "" : ", ") + std::string(k.name);
        throw std::invalid_argument("suite_runs.family '" + family +
                                    "' is not allowed; allowed: " + allowed);
      }
      if (std::holds_alternative<std::monostate>(row[1])) {
        throw std::invalid_argument("a row of suite_runs has no run of that run_key in runs");
      }
      const Json summary = Json::parse(textOf(row[1], "runs.summary_json"));
      where = "run " + summary.value("run", std::string("?"));
      Done r = doneFromSummary(summary);
      r.time_to_9_9_mps_s = realOf(row[2], "time_to_9_9_mps_s");
      r.end_speed_mps = realOf(row[3], "end_speed_mps");
      r.end_longitudinal_m = realOf(row[4], "end_longitudinal_m");
      r.max_speed_mps = realOf(row[5], "max_speed_mps");
      sim::Stats& s = r.m.controller_step_us;
      s.mean = realOf(row[6], "controller_step_mean_us");
      s.median = realOf(row[7], "controller_step_median_us");
      s.p99 = realOf(row[8], "controller_step_p99_us");
      s.max = realOf(row[9], "controller_step_max_us");
      r.m.sim_wall_time_s = realOf(row[10], "sim_wall_time_s");
      r.m.real_time_factor = realOf(row[11], "real_time_factor");
      d.experiments.push_back(summary);
      // timing.json's object of the run (io::detail::timingObject).
      Json t;
      t["run"] = r.spec.name;
      t["controller_step_us"] = {
          {"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
      t["sim_wall_time_s"] = r.m.sim_wall_time_s;
      t["real_time_factor"] = r.m.real_time_factor;
      d.timing_experiments.push_back(t);
      (d.*(f->runs)).push_back(std::move(r));
    }

    where = "table suite_offset_search";
    for (const auto& row : db.query("SELECT lateral_accel_limit, offset_m, recovered, "
                                    "time_to_trajectory_s, max_lateral_accel_mps2 FROM "
                                    "suite_offset_search ORDER BY position")
                               .rows) {
      Json o;
      o["lateral_accel_limit"] = integerOf(row[0], "lateral_accel_limit") != 0;
      o["offset_m"] = realOf(row[1], "offset_m");
      o["recovered"] = integerOf(row[2], "recovered") != 0;
      o["time_to_trajectory_s"] = io::detail::number(realOf(row[3], "time_to_trajectory_s"));
      o["max_lateral_accel_mps2"] = realOf(row[4], "max_lateral_accel_mps2");
      d.offsets.push_back(o);
    }
    where = "table suite_largest_offset";
    for (const auto& row :
         db.query("SELECT label, recovered_m, recovered_within_ay_m FROM suite_largest_offset")
             .rows) {
      d.largest[textOf(row[0], "label")] = {realOf(row[1], "recovered_m"),
                                            realOf(row[2], "recovered_within_ay_m")};
    }
    for (const char* label : {"ay_off", "ay_on"}) {
      if (!d.largest.count(label))
        throw std::invalid_argument(std::string("no row of label '") + label + "'");
    }
    where = "table suite_timing";
    for (const auto& row :
         db.query("SELECT horizon, mean_us, median_us, p99_us, max_us FROM suite_timing ORDER BY "
                  "horizon")
             .rows) {
      const int H = static_cast<int>(integerOf(row[0], "horizon"));
      sim::Stats s;
      s.mean = realOf(row[1], "mean_us");
      s.median = realOf(row[2], "median_us");
      s.p99 = realOf(row[3], "p99_us");
      s.max = realOf(row[4], "max_us");
      d.timing.push_back(
          {{"horizon", H}, {"median_us", s.median}, {"p99_us", s.p99}, {"max_us", s.max}});
      d.timing_rows.emplace_back(H, s);
    }
    where = "table suite_randomized";
    std::string sql = "SELECT batch_position, batch, run_index, run_seed";
    for (const auto& c : kRandomizedColumns) sql += std::string(", ") + c.name;
    sql += " FROM suite_randomized ORDER BY batch_position, run_index";
    long long batch_position = -1;
    for (const auto& row : db.query(sql).rows) {
      const long long b = integerOf(row[0], "batch_position");
      if (b != batch_position) {
        d.randomized.push_back({textOf(row[1], "batch"), {}});
        batch_position = b;
      }
      MonteCarloRow r;
      r.index = static_cast<std::uint64_t>(integerOf(row[2], "run_index"));
      r.run_seed = static_cast<std::uint64_t>(integerOf(row[3], "run_seed"));
      for (std::size_t i = 0; i < std::size(kRandomizedColumns); ++i) {
        const RandomizedColumn& c = kRandomizedColumns[i];
        c.set(r, c.integer ? static_cast<double>(integerOf(row[4 + i], c.name))
                           : realOf(row[4 + i], c.name));
      }
      d.randomized.back().rows.push_back(r);
    }
    where = "table suite_values";
    const io::DbRows wall = db.query("SELECT value FROM suite_values WHERE name = 'wall_time_s'");
    if (wall.rows.size() != 1) throw std::invalid_argument("no row 'wall_time_s'");
    d.wall = realOf(wall.rows[0][0], "wall_time_s");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path + ": " + where + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + where + ": " + e.what());
  }
  return d;
}

// 2. Score and report: results.json (deterministic), timing.json (wall-clock), report.md, from
// the suite's data (read back from its database).
SuiteReportFiles renderReport(const SuiteData& d, const ThesisFigures& th) {
  Json results;
  results["experiments"] = d.experiments;
  results["offset_search"] = d.offsets;
  const auto& largest = d.largest;
  results["largest_recoverable_offset_m"] = {
      {"lateral_accel_limit_off", io::detail::number(largest.at("ay_off").first)},
      {"lateral_accel_limit_on", io::detail::number(largest.at("ay_on").first)},
      {"lateral_accel_limit_on_and_ay_within_2", io::detail::number(largest.at("ay_on").second)}};
  Json timing_json;
  timing_json["experiments"] = d.timing_experiments;
  timing_json["timing_vs_horizon"] = d.timing;
  timing_json["suite_wall_time_s"] = d.wall;

  std::ostringstream md;
  std::vector<Target> targets;
  md << "# truckmpc experiment report\n\n"
     << "Every row: the thesis' value | ours | better or worse (lower is better; \"same\" within "
        "half a unit of the thesis' last printed digit; the thesis' figures: "
        "data/thesis/chapter6_results.yaml). Four-wheel plant unless stated. Generated by "
        "`truckmpc suite`.\n\n";
  reportTable61(md, targets, d, th);
  reportTable62(md, targets, d, th);
  reportTable63(md, targets, d, th);
  reportNoiseEstimators(md, targets, d);
  reportTrafficAndRoads(md, targets, d, th);
  reportSafetyInTraffic(md, targets, d);
  reportStartsAndManoeuvres(md, targets, d);
  reportOpenDriveRoads(md, targets, d);
  reportSpeedAndRecovery(md, targets, d);
  reportTiming(md, targets, d, th);
  const std::vector<Target> timing_targets = globalTargets(targets, d);
  reportRealisticTruck(md, targets, d, th);

  md << "\n## Targets\n\n| target | measured | |\n|---|---|---|\n";
  const std::vector<Target>* target_lists[] = {&targets, &timing_targets};
  for (const std::vector<Target>* list : target_lists) {
    for (const auto& t : *list)
      md << "| " << t.what << " | " << t.measured << " | " << (t.holds ? "holds" : "**missed**")
         << " |\n";
  }
  md << "\nSuite wall time: " << fmt(d.wall, 1) << " s on this machine.\n";

  results["targets"] = Json::array();
  for (const auto& t : targets) results["targets"].push_back(targetJson(t));
  timing_json["targets"] = Json::array();
  for (const auto& t : timing_targets) timing_json["targets"].push_back(targetJson(t));
  SuiteReportFiles files;
  files.results_json = results.dump(2) + "\n";
  files.timing_json = timing_json.dump(2) + "\n";
  files.report_md = md.str();
  return files;
}

// 1. Load and run.
SuiteData runExperiments(const SuiteOptions& opt) {
  const auto t_start = Clock::now();
  SuiteData d;
  runThesisExperiments(opt, d);
  runRandomizedTraffic(opt, d);
  searchLargestOffset(opt, d);
  timeAgainstHorizon(opt, d);
  d.wall = std::chrono::duration<double>(Clock::now() - t_start).count();
  return d;
}

SuiteResult runStaged(const SuiteOptions& options, const std::string& stage_dir) {
  SuiteOptions opt = options;
  opt.out_dir = stage_dir;
  loadThesisFigures();  // a bad figures file fails the suite before any run
  const SuiteData d = runExperiments(opt);
  SuiteResult suite_result;
  suite_result.plot_dirs = d.run_dirs;
  suite_result.failed_runs = d.failed_runs;
  suite_result.collided_runs = d.collided_runs;
  // Every run and the suite-level results into the database; the report from what it holds.
  const std::string db = opt.out_dir + "/results.sqlite";
  suite_result.stored_runs = storeSuiteData(d, db, opt.scenarios_dir);
  const SuiteReportFiles files = suiteReportFromDb(db);
  writeFileAtomic(opt.out_dir + "/results.json", files.results_json);
  writeFileAtomic(opt.out_dir + "/timing.json", files.timing_json);
  writeFileAtomic(opt.out_dir + "/report.md", files.report_md);
  return suite_result;
}

}  // namespace

SuiteReportFiles suiteReportFromDb(const std::string& db_path) {
  const SuiteData d = loadSuiteData(db_path);
  return renderReport(d, loadThesisFigures());
}

namespace detail {

SuiteReportBothWays suiteReportBothWays(const SuiteOptions& options, const std::string& db_path) {
  const SuiteData d = runExperiments(options);
  SuiteReportBothWays both;
  both.from_memory = renderReport(d, loadThesisFigures());
  both.stored_runs = storeSuiteData(d, db_path, options.scenarios_dir);
  both.from_db = suiteReportFromDb(db_path);
  return both;
}

}  // namespace detail

}  // namespace truckmpc::experiments
