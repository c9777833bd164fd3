// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The experiment suite of thesis chapter 6: every shipped scenario, the largest recoverable
/// start offset, and the control-step time against the horizon (figure 5.2); written as
/// results.json and report.md (each row: thesis value | ours | better or worse).

#include <functional>
#include <string>

namespace truckmpc::io {

struct SuiteOptions {
  std::string scenarios_dir;  ///< folder holding the shipped scenarios/*.yaml
  std::string out_dir;        ///< where results.json, report.md and runs/ go
  bool plots = true;          ///< draw the plots of one run per family (runs/<name>/*.png)
  bool write_runs = true;     ///< write runs/<name>/summary.json and trace.csv
  /// Progress: called with one line per finished run.
  std::function<void(const std::string&)> progress;
};

/// Runs the suite; throws std::invalid_argument on a bad scenario, std::runtime_error on I/O.
void runSuite(const SuiteOptions& options);

}  // namespace truckmpc::io
