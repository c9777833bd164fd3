// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Monte Carlo runs of a scenario with a `randomize` section (docs/montecarlo.md): run i draws
/// its traffic from (seed, i) alone (traffic_draw.hpp), runs the closed loop and gives one row.
/// runMonteCarloRun is the pure per-run function (scenario, seed, index) -> row that any
/// scheduler can call; runMonteCarlo runs a batch on a local std::thread pool. Rows are ordered
/// by index, so the outputs do not depend on the number of threads.
///
/// Outputs (writeMonteCarloOutputs): runs.csv (one row per run: index, run seed, every drawn
/// parameter, the metrics) and summary.json are deterministic — byte-identical for the same
/// scenario, seed and indices —; the wall-clock figures go to timing.json and timing.csv.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "truckmpc/experiments/traffic_draw.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::experiments {

/// The outcome of one run.
struct MonteCarloRow {
  std::uint64_t index = 0;     ///< the run's index in the batch [-]
  std::uint64_t run_seed = 0;  ///< runSeed(seed, index); also the run's noise seed [-]
  TrafficDraw draw;
  sim::RunMetrics metrics;
  /// Control instants with gap < d_safe outside [enter, enter + settling_s] of the cut-in (all
  /// of them when there is no cut-in) [-].
  int violations_not_cut_in = 0;
  bool ended_in_fallback = false;  ///< the last control step used the fallback
  double wall_time_s = 0.0;        ///< draw + closed loop (timing.csv only) [s]
};

/// Runs run `index` of a batch seeded `seed` of `base` (which must have a randomize section):
/// draws its traffic, adds the drawn vehicles to the file's own and runs the closed loop.
/// Deterministic apart from wall_time_s; thread-safe (shares nothing but const `base`).
MonteCarloRow runMonteCarloRun(const io::ScenarioRun& base, std::uint64_t seed,
                               std::uint64_t index);

/// Options of a batch.
struct MonteCarloOptions {
  std::uint64_t seed = 1;
  std::uint64_t runs = 1;  ///< runs 0..runs-1
  /// Only this run (>= 0, < runs); -1: all of them.
  long long only_index = -1;
  int jobs = 1;  ///< worker threads (>= 1)
  /// Called after each finished run with (runs done, runs in total), from a worker thread,
  /// serialised.
  std::function<void(std::uint64_t, std::uint64_t)> progress;
};

/// The indices of a batch: {only_index} or 0..runs-1. Throws std::invalid_argument for bad
/// options (runs < 1, jobs < 1, only_index >= runs).
std::vector<std::uint64_t> monteCarloIndices(const MonteCarloOptions& o);

/// Runs `indices` of the batch seeded `seed` on `jobs` threads; `done` is called (serialised,
/// from a worker thread, in completion order) with every finished row. Stops at the first
/// exception (of a run or of `done`) and rethrows it.
void runMonteCarloRuns(const io::ScenarioRun& base, std::uint64_t seed,
                       const std::vector<std::uint64_t>& indices, int jobs,
                       const std::function<void(const MonteCarloRow&)>& done);

/// Loads the one run of a Monte Carlo scenario file: `plant` "bicycle", "four_wheel" (or
/// "four-wheel"), or empty for the file's first. Throws std::invalid_argument naming the file
/// for a file with variants or without a randomize section.
io::ScenarioRun loadMonteCarloBase(const std::string& path, const std::string& plant);

/// One cell of a runs.csv line after `index` and `run_seed`: its column, whether the run has it
/// (a brake or cut-in the run does not have is an empty cell), whether it is an integer column,
/// and its value at full precision (runs.csv prints 9 significant digits; NaN prints "nan").
struct RunsCsvCell {
  std::string column;
  bool present = false;
  bool integer = false;
  double value = 0.0;
};

/// The cells of a row's runs.csv line after index and run_seed, in the file's column order (the
/// same columns for every row of `base`).
std::vector<RunsCsvCell> runsCsvCells(const io::ScenarioRun& base, const MonteCarloRow& row);

/// Runs the batch; the rows are ordered by index. Throws std::invalid_argument for bad options
/// or when a run has no acceptable draw (before any run is simulated: the draws are checked
/// first), and rethrows the first exception of a run after stopping the pool.
std::vector<MonteCarloRow> runMonteCarlo(const io::ScenarioRun& base, const MonteCarloOptions& o);

/// runs.csv: a header and one line per row; the brake columns are repeated for the largest
/// brake count of the ranges (empty cells where a run has fewer); no wall-clock column.
std::string runsCsv(const io::ScenarioRun& base, const std::vector<MonteCarloRow>& rows);

/// summary.json (deterministic; keys in docs/montecarlo.md).
std::string summaryJson(const io::ScenarioRun& base, const MonteCarloOptions& o,
                        const std::vector<MonteCarloRow>& rows);

/// timing.json: the batch's wall time [s], runs per second, jobs, the runs' wall times.
std::string timingJson(const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                       double wall_time_s);

/// timing.csv: index, wall_time_s, controller_step_us_median, controller_step_us_max.
std::string timingCsv(const std::vector<MonteCarloRow>& rows);

/// Runs whose metrics count a collision [-].
int runsWithCollision(const std::vector<MonteCarloRow>& rows);

/// Writes DIR/timing.csv, DIR/timing.json, DIR/runs.csv and DIR/summary.json, each atomically
/// (temporary file + rename), summary.json last.
void writeMonteCarloOutputs(const std::string& dir, const io::ScenarioRun& base,
                            const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                            double wall_time_s);

/// The same, with timing.json and timing.csv of `timed_rows` only (the rows run now when the
/// others were read back from the results database, which keeps no timings).
void writeMonteCarloOutputs(const std::string& dir, const io::ScenarioRun& base,
                            const MonteCarloOptions& o, const std::vector<MonteCarloRow>& rows,
                            const std::vector<MonteCarloRow>& timed_rows, double wall_time_s);

}  // namespace truckmpc::experiments
