// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// What a run writes: summary.json (the metrics of one run), trace.csv (one row per control
/// step) and the plots drawn from it by tools/plot_run.py. Files are written to a temporary name
/// and renamed, so a failure never leaves a half-written file.

#include <string>
#include <vector>

#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::io {

/// The summary of one run as a JSON object (text). Keys: see docs/scenarios.md.
std::string summaryJson(const ScenarioRun& run, const sim::RunResult& result, int indent = 2);

/// The trace as CSV text (header + one row per control step).
std::string traceCsv(const sim::RunResult& result);

/// Writes `text` to `path` atomically (temporary file + rename); throws std::runtime_error.
void writeFileAtomic(const std::string& path, const std::string& text);

/// Writes DIR/summary.json and DIR/trace.csv (creating DIR).
void writeRunOutputs(const std::string& dir, const ScenarioRun& run, const sim::RunResult& result);

/// Draws DIR/*.png from DIR/trace.csv with tools/plot_run.py and the system python3 (which
/// owns Debian's matplotlib). Returns false, with the reason in `why`, when it could not.
bool plotRun(const std::string& dir, std::string& why);
/// The same for many runs in one python process (the suite).
bool plotRuns(const std::vector<std::string>& dirs, std::string& why);

}  // namespace truckmpc::io
