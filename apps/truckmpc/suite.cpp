// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <regex>
#include <string>

#include "commands.hpp"
#include "plot.hpp"
#include "progress.hpp"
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
  bool quiet = false;
};

// The suite's progress lines ("[realistic 3/41] name ...") as a bar per phase on a terminal;
// the lines themselves otherwise (a log), nothing with --quiet.
class SuiteProgress {
 public:
  explicit SuiteProgress(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}
  void operator()(const std::string& line) {
    if (quiet_) return;
    if (!tty_) {
      std::cerr << line << std::endl;
      return;
    }
    static const std::regex kCount(R"(^\[([a-z ]*?) ?(\d+)/(\d+)\])");
    std::smatch m;
    if (!std::regex_search(line, m, kCount)) {
      std::cerr << "\r\033[K" << line << std::endl;
      return;
    }
    const std::string phase = m[1].str().empty() ? "thesis" : m[1].str();
    if (!bar_ || phase != phase_) {
      bar_.reset();
      phase_ = phase;
      bar_ = std::make_unique<ProgressBar>("suite " + phase, std::stoull(m[3].str()), false);
    }
    bar_->update(std::stoull(m[2].str()));
  }

 private:
  bool quiet_, tty_;
  std::string phase_;
  std::unique_ptr<ProgressBar> bar_;
};

int runSuiteCommand(const SuiteArgs& a) {
  experiments::SuiteOptions o;
  o.scenarios_dir = a.scenarios.empty() ? dataPath("scenarios") : a.scenarios;
  o.out_dir = a.out;
  o.max_qp_failure_rate = a.max_qp_failure_rate;
  o.write_replays = !a.no_html;
  auto progress = std::make_shared<SuiteProgress>(a.quiet);
  o.progress = [progress](const std::string& line) { (*progress)(line); };
  const experiments::SuiteResult r = experiments::runSuite(o);
  o.progress = nullptr;
  progress.reset();  // ends the bar's line
  std::cout << "wrote " << a.out << "/results.sqlite (" << r.stored_runs << " runs) and from it "
            << a.out << "/results.json, timing.json and report.md" << std::endl;
  if (!a.no_plots && !r.plot_dirs.empty()) {
    if (!a.quiet)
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
  sub->add_flag("--quiet", a->quiet, "no progress (bar or lines) on stderr");
  return {sub, [a]() { return runSuiteCommand(*a); }};
}

}  // namespace truckmpc::app
