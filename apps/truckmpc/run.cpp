// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "plot.hpp"
#include "truckmpc/io/replay.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/qp/qps_file.hpp"

namespace truckmpc::app {

namespace {
struct RunArgs {
  std::string scenario;
  std::string plant;
  int horizon = 0;
  std::string seed;
  std::string out = "out";
  std::string variant;
  std::string dump_qp;
  double max_qp_failure_rate = 0.05;
  bool no_plots = false;
  bool html = false;
};

std::string plantDir(const io::ScenarioRun& r) {
  return std::string(sim::toString(r.spec.plant));
}

int runScenario(const RunArgs& a) {
  io::ScenarioOverrides ov;
  if (a.plant == "bicycle") ov.plants = {sim::PlantKind::kBicycle};
  if (a.plant == "four-wheel") ov.plants = {sim::PlantKind::kFourWheel};
  ov.horizon = a.horizon;
  ov.seed = a.seed.empty() ? -1 : parseSeed(a.seed);
  ov.variant = a.variant;
  const io::ScenarioFile file = io::loadScenarioFile(a.scenario, ov);
  // Undrivable map sections, one line each (the same for every plant of a variant).
  std::vector<std::string> warned;
  for (const auto& r : file.runs) {
    for (const std::string& w : r.road_warnings) {
      if (std::find(warned.begin(), warned.end(), w) != warned.end()) continue;
      warned.push_back(w);
      std::cerr << "truckmpc run: warning: " << w << std::endl;
    }
  }
  // Before the first simulation: an unwritable folder is bad input, not a lost run.
  prepareOutDir(a.out, "--out");
  if (!a.dump_qp.empty()) prepareOutDir(a.dump_qp, "--dump-qp");
  const bool single = file.runs.size() == 1;
  std::vector<std::string> failed, collided;
  for (const auto& r : file.runs) {
    const std::string sub_dir =
        single ? "" : "/" + (r.variant.empty() ? "" : r.variant + "/") + plantDir(r);
    const std::string dir = a.out + sub_dir;
    sim::QpObserver observer;
    if (!a.dump_qp.empty()) {
      const std::string qdir = a.dump_qp + sub_dir;
      std::filesystem::create_directories(qdir);
      observer = [qdir](int step, const qp::QpProblem& p) {
        char name[64];
        std::snprintf(name, sizeof name, "/step_%04d.QPS", step);
        qp::writeQpsFile(qdir + name, p, "TRUCKMPC_STEP_" + std::to_string(step));
      };
    }
    sim::RunSpec spec = r.spec;
    spec.record_replay = a.html;  // the predicted paths and vehicle poses of the replay
    const sim::RunResult result = sim::run(r.vehicle, r.trajectory, spec, observer);
    io::writeRunOutputs(dir, r, result);
    if (a.html) io::writeReplay(dir, r, result);
    std::string why;
    if (!a.no_plots && !plotRuns({dir}, why)) {
      std::cerr << "truckmpc run: plots skipped: " << why << std::endl;
    }
    const auto& m = result.metrics;
    std::printf(
        "%-40s lat max %.3f m  long mean %.3f m  speed err %.3f m/s  |a_y| %.2f m/s^2  "
        "QP fail %d  median %.1f us  -> %s\n",
        r.spec.name.c_str(), m.all.lateral_max_m, m.all.longitudinal_mean_m, m.speed_error_max_mps,
        m.max_lateral_accel_mps2, m.qp_failures, m.controller_step_us.median, dir.c_str());
    if (result.end == sim::RunEnd::kCollision) {
      char b[160];
      std::snprintf(b, sizeof b, "%s (t = %.3f s, %d vehicle(s))", r.spec.name.c_str(),
                    m.first_collision_s, m.collisions);
      collided.push_back(b);
      std::printf("%-40s end: collision at t = %.3f s with %d vehicle(s)\n", r.spec.name.c_str(),
                  m.first_collision_s, m.collisions);
    }
    std::fflush(stdout);  // a progress line survives a kill
    const double rate = io::qpFailureRate(m);
    if (rate > a.max_qp_failure_rate) {
      char b[64];
      std::snprintf(b, sizeof b, " (%.1f %%)", 100.0 * rate);
      failed.push_back(r.spec.name + b);
    }
  }
  if (!collided.empty()) {
    std::string list;
    for (const auto& f : collided) list += (list.empty() ? "" : ", ") + f;
    std::fprintf(stderr, "truckmpc run: error: %zu run(s) ended in a collision: %s\n",
                 collided.size(), list.c_str());
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    std::fprintf(stderr,
                 "truckmpc run: error: QP failures or fallbacks in more than %.1f %% of the "
                 "control steps (--max-qp-failure-rate %g) in %zu run(s): %s\n",
                 100.0 * a.max_qp_failure_rate, a.max_qp_failure_rate, failed.size(), list.c_str());
    if (collided.empty()) return kExitQpFailures;
  }
  return collided.empty() ? kExitOk : kExitCollision;
}
}  // namespace

Command addRunCommand(CLI::App& app) {
  auto* sub =
      app.add_subcommand("run", "Run one scenario file (every variant and plant unless selected)");
  auto a = std::make_shared<RunArgs>();
  sub->add_option("scenario", a->scenario, "scenario file (YAML), e.g. scenarios/turn.yaml")
      ->required();
  sub->add_option("--plant", a->plant, "plant: bicycle or four-wheel (default: the file's plants)")
      ->check(CLI::IsMember({"bicycle", "four-wheel"}));
  sub->add_option("--horizon", a->horizon, "MPC horizon H (overrides the file)")
      ->check(CLI::Range(1, 200));
  sub->add_option("--seed", a->seed,
                  "noise seed, an integer in [0, 9223372036854775807] (overrides the file)");
  sub->add_option("--out", a->out,
                  "output folder (summary.json, trace.csv, timing.*, plots, replay.html)")
      ->capture_default_str();
  sub->add_option("--variant", a->variant, "run only this variant of the file");
  sub->add_option("--dump-qp", a->dump_qp,
                  "also save every control step's QP as DIR/step_NNNN.QPS");
  sub->add_option("--max-qp-failure-rate", a->max_qp_failure_rate,
                  "exit with code 3 when a run's share of control steps with a failed QP or a "
                  "fallback exceeds this, in [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_flag("--no-plots", a->no_plots, "do not draw the PNG plots");
  sub->add_flag("--html", a->html,
                "also write replay.html: the run in the browser, self-contained (docs/replay.md)");
  return {sub, [a]() { return runScenario(*a); }};
}

}  // namespace truckmpc::app
