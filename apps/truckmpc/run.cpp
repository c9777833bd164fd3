// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "truckmpc/io/run_output.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/qp/qps_file.hpp"

namespace truckmpc::app {

namespace {
struct RunArgs {
  std::string scenario;
  std::string plant;
  int horizon = 0;
  long long seed = -1;
  std::string out = "out";
  std::string variant;
  std::string dump_qp;
  bool no_plots = false;
};

std::string plantDir(const io::ScenarioRun& r) {
  return std::string(sim::toString(r.spec.plant));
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
  sub->add_option("--seed", a->seed, "noise seed (overrides the file)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--out", a->out, "output folder (summary.json, trace.csv, plots)")
      ->capture_default_str();
  sub->add_option("--variant", a->variant, "run only this variant of the file");
  sub->add_option("--dump-qp", a->dump_qp,
                  "also save every control step's QP as DIR/step_NNNN.QPS");
  sub->add_flag("--no-plots", a->no_plots, "do not draw the PNG plots");
  return {sub, [a]() {
            io::ScenarioOverrides ov;
            if (a->plant == "bicycle") ov.plants = {sim::PlantKind::kBicycle};
            if (a->plant == "four-wheel") ov.plants = {sim::PlantKind::kFourWheel};
            ov.horizon = a->horizon;
            ov.seed = a->seed;
            ov.variant = a->variant;
            const io::ScenarioFile file = io::loadScenarioFile(a->scenario, ov);
            const bool single = file.runs.size() == 1;
            for (const auto& r : file.runs) {
              const std::string sub_dir =
                  single ? "" : "/" + (r.variant.empty() ? "" : r.variant + "/") + plantDir(r);
              const std::string dir = a->out + sub_dir;
              sim::QpObserver observer;
              if (!a->dump_qp.empty()) {
                const std::string qdir = a->dump_qp + sub_dir;
                std::filesystem::create_directories(qdir);
                observer = [qdir](int step, const qp::QpProblem& p) {
                  char name[64];
                  std::snprintf(name, sizeof name, "/step_%04d.QPS", step);
                  qp::writeQpsFile(qdir + name, p, "TRUCKMPC_STEP_" + std::to_string(step));
                };
              }
              const sim::RunResult result = sim::run(r.vehicle, r.trajectory, r.spec, observer);
              io::writeRunOutputs(dir, r, result);
              std::string why;
              if (!a->no_plots && !io::plotRun(dir, why))
                std::cerr << "truckmpc run: plots skipped: " << why << "\n";
              const auto& m = result.metrics;
              std::printf(
                  "%-40s lat max %.3f m  long mean %.3f m  speed err %.3f m/s  |a_y| %.2f m/s^2  "
                  "QP fail %d  median %.1f us  -> %s\n",
                  r.spec.name.c_str(), m.all.lateral_max_m, m.all.longitudinal_mean_m,
                  m.speed_error_max_mps, m.max_lateral_accel_mps2, m.qp_failures,
                  m.solve_time_us.median, dir.c_str());
            }
            return 0;
          }};
}

}  // namespace truckmpc::app
