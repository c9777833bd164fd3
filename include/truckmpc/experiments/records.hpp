// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The rows of the results database (io/results_db.hpp) for the runs of a Monte Carlo batch:
/// one record per run, with the drawn traffic as its parameters and the columns of runs.csv
/// after them as its metrics (docs/sweeps.md).

#include <string>
#include <vector>

#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/io/results_db.hpp"

namespace truckmpc::experiments {

/// The batch name of a Monte Carlo batch: "montecarlo:<scenario>/<plant>/seed=<S>".
std::string monteCarloBatch(const io::ScenarioRun& base, std::uint64_t seed);

/// The key-only record of run `index` (no metrics): what decides whether it is stored.
io::RunRecord monteCarloRecordKey(const io::ScenarioRun& base, const std::string& scenario_file,
                                  const std::string& scenario_sha256, std::uint64_t seed,
                                  std::uint64_t index);

/// The full record of a finished run.
io::RunRecord monteCarloRecord(const io::ScenarioRun& base, const std::string& scenario_file,
                               const std::string& scenario_sha256, std::uint64_t seed,
                               const MonteCarloRow& row);

/// The row of a stored run (a record of monteCarloRecord, e.g. read back from the database or
/// sent by a Dask worker), exact: its runs.csv line and its part of summary.json are those of
/// the row that was run. Not rebuilt: wall_time_s and the controller timings (0). Throws
/// std::invalid_argument naming the run for a record that does not hold a whole row.
MonteCarloRow monteCarloRowFromRecord(const io::ScenarioRun& base, std::uint64_t seed,
                                      const io::RunRecord& record);

/// The record of one run of the suite from its summary.json text (compact or not): kind "suite",
/// batch "suite", the run's folder under runs/ (`run_dir`) as its one parameter `run`, the
/// summary's numbers as metrics. `scenario_file` may be empty (a run not from a file: its hash is
/// then empty).
io::RunRecord suiteRecord(const std::string& summary_json, const std::string& run_dir,
                          const std::string& scenario_file, long long index);

/// Stores every DIR/runs/**/summary.json of a finished suite in DIR/results.sqlite (runs in
/// path order; the scenario file of a run is SCENARIOS/<scenario>.yaml when it exists). Returns
/// the number of runs stored.
/// (`truckmpc suite` does not call it: runSuite stores its runs itself, in run order, with the
/// suite's tables its report is generated from; suite.hpp, docs/sweeps.md.)
long long storeSuiteRuns(const std::string& out_dir, const std::string& scenarios_dir);

}  // namespace truckmpc::experiments
