// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "plot.hpp"
#include "truckmpc/common/data_path.hpp"
#include "truckmpc/experiments/suite.hpp"

namespace truckmpc::app {

namespace {
struct SuiteArgs {
  std::string out = "results";
  std::string scenarios;
  double max_qp_failure_rate = 0.05;
  bool no_plots = false;
  bool no_html = false;
};

int runSuiteCommand(const SuiteArgs& a) {
  experiments::SuiteOptions o;
  o.scenarios_dir = a.scenarios.empty() ? dataPath("scenarios") : a.scenarios;
  o.out_dir = a.out;
  o.max_qp_failure_rate = a.max_qp_failure_rate;
  o.write_replays = !a.no_html;
  o.progress = [](const std::string& line) { std::cerr << line << std::endl; };
  const experiments::SuiteResult r = experiments::runSuite(o);
  std::cout << "wrote " << a.out << "/results.json, timing.json and report.md" << std::endl;
  if (!a.no_plots && !r.plot_dirs.empty()) {
    std::cerr << "drawing the plots of " << r.plot_dirs.size() << " runs ..." << std::endl;
    std::string why;
    if (!plotRuns(r.plot_dirs, why)) std::cerr << "plots skipped: " << why << std::endl;
  }
  if (!r.collided_runs.empty()) {
    std::string list;
    for (const auto& f : r.collided_runs) list += (list.empty() ? "" : ", ") + f;
    std::fprintf(stderr, "truckmpc suite: error: %zu run(s) ended in a collision: %s\n",
                 r.collided_runs.size(), list.c_str());
  }
  if (!r.failed_runs.empty()) {
    std::string list;
    for (const auto& f : r.failed_runs) list += (list.empty() ? "" : ", ") + f;
    std::fprintf(stderr,
                 "truckmpc suite: error: QP failures or fallbacks in more than %.1f %% of the "
                 "control steps (--max-qp-failure-rate %g) in %zu run(s): %s\n",
                 100.0 * a.max_qp_failure_rate, a.max_qp_failure_rate, r.failed_runs.size(),
                 list.c_str());
    if (r.collided_runs.empty()) return kExitQpFailures;
  }
  return r.collided_runs.empty() ? kExitOk : kExitCollision;
}
}  // namespace

Command addSuiteCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "suite", "Run every experiment of the thesis and write results.json and report.md");
  auto a = std::make_shared<SuiteArgs>();
  sub->add_option("--out", a->out,
                  "output folder: new, empty, or a previous suite's output (replaced whole)")
      ->capture_default_str();
  sub->add_option("--scenarios", a->scenarios,
                  "folder of the scenario files (default: the shipped scenarios/)");
  sub->add_option("--max-qp-failure-rate", a->max_qp_failure_rate,
                  "exit with code 3 when a run's share of control steps with a failed QP or a "
                  "fallback exceeds this, in [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_flag("--no-plots", a->no_plots, "do not draw the per-run plots");
  sub->add_flag("--no-html", a->no_html,
                "do not write the replay.html of one run per family (docs/replay.md)");
  return {sub, [a]() { return runSuiteCommand(*a); }};
}

}  // namespace truckmpc::app
