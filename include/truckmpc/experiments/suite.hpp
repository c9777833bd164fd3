// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The experiment suite of thesis chapter 6: every shipped scenario, the largest recoverable
/// start offset, and the control-step time against the horizon (figure 5.2); written as
/// results.json and report.md (each row: thesis value | ours | better or worse).
///
/// Two stages: the suite runs every experiment and stores every run and the suite-level results
/// in OUT/results.sqlite (schema: docs/sweeps.md); then results.json, timing.json and report.md
/// are generated from what is read back from that database (suiteReportFromDb), so `truckmpc
/// report DB` regenerates them from a database alone, without running anything.
///
/// Outputs: results.json (deterministic: two suites give byte-identical files), timing.json
/// (the wall-clock figures: control-step time against the horizon, suite wall time, the timing
/// targets), report.md (both), and runs/<name>/ per run (see run_output.hpp).
///
/// All or nothing: everything is written into a staging folder OUT.partial-PID beside OUT and
/// renamed to OUT at the very end. A suite that fails or is killed leaves OUT as it was (absent,
/// or the previous suite's complete output); a failure removes the staging folder, a kill may
/// leave it behind (delete it). OUT must be absent, empty, or a previous suite's output (it holds
/// results.json), which the new output replaces.

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace truckmpc::experiments {

struct SuiteOptions {
  std::string scenarios_dir;  ///< folder holding the shipped scenarios/*.yaml
  std::string out_dir;        ///< where results.json, report.md and runs/ go
  bool write_runs = true;     ///< write runs/<name>/{summary.json, trace.csv, timing.*}
  /// With write_runs: also a replay.html (docs/replay.md) for one representative run of each
  /// family (the runs of SuiteResult::plot_dirs).
  bool write_replays = true;
  /// A run whose share of control steps with a failed QP or a fallback exceeds this is listed
  /// in SuiteResult::failed_runs [-]; the largest-offset search, which runs until the
  /// controller fails, is not checked.
  double max_qp_failure_rate = 0.05;
  /// Progress: called with one line per finished run.
  std::function<void(const std::string&)> progress;
};

struct SuiteResult {
  /// The run folders (under out_dir/runs/) worth plotting: one representative run per family.
  /// The library draws nothing; the application plots them (tools/plot_run.py).
  std::vector<std::string> plot_dirs;
  /// Runs over SuiteOptions::max_qp_failure_rate, as "name (rate)".
  std::vector<std::string> failed_runs;
  /// The runs that ended in a collision (failed whatever their QP figures), "name (t = ... s)".
  std::vector<std::string> collided_runs;
  /// Runs stored in out_dir/results.sqlite (table runs, batch "suite") [-].
  long long stored_runs = 0;
};

/// The files of the suite's report, as text.
struct SuiteReportFiles {
  std::string report_md;     ///< report.md
  std::string results_json;  ///< results.json (deterministic)
  std::string timing_json;   ///< timing.json (the wall-clock figures)
};

/// The report of a suite from its results database (OUT/results.sqlite of runSuite, or a copy),
/// read back alone (and the thesis' figures, data/thesis/chapter6_results.yaml). Throws
/// std::invalid_argument naming the file and what is wrong for a file that is not a suite's
/// database: absent, foreign, of another schema version, a table missing, no suite in it.
SuiteReportFiles suiteReportFromDb(const std::string& db_path);

/// Runs the suite; throws std::invalid_argument on a bad scenario or --out folder,
/// std::runtime_error on I/O.
SuiteResult runSuite(const SuiteOptions& options);

}  // namespace truckmpc::experiments
