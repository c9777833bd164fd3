// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Parameter sweeps (docs/sweeps.md): a sweep file names a base scenario and the parameters to
/// vary — each a dotted scenario key (`controller.weights.q_y`, `speed.speed_mps`, `seed`, ...)
/// with a list of values, a grid or seeded random draws, or `traffic_draw` (the index of a
/// Monte Carlo draw of the scenario's `randomize` section) — and runs every combination. Run i
/// is a pure function of (sweep file, i): runSweepRun, which any scheduler can call (the local
/// thread pool of runSweep, or one Dask task per run through `truckmpc sweep FILE --index i`).

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "truckmpc/io/results_db.hpp"

namespace truckmpc::experiments {

/// The key of the traffic-draw parameter (not a scenario key).
inline constexpr const char* kTrafficDrawKey = "traffic_draw";

/// One varied parameter: its dotted key and its values (each JSON text, e.g. "0.5",
/// "[\"bicycle\"]").
struct SweepParameter {
  std::string key;
  std::vector<std::string> values;
};

/// A loaded and validated sweep file.
struct Sweep {
  std::string file;  ///< the sweep file's path
  std::string name;  ///< the sweep's name (the batch name in the results database)
  std::string description;
  std::string scenario_file;    ///< the base scenario, resolved (relative to the sweep file,
                                ///< then the shipped data)
  std::string scenario_sha256;  ///< of the scenario file's bytes
  std::string plant;            ///< "bicycle" or "four_wheel"; empty: the scenario's first
  std::string variant;          ///< the scenario's variant; empty for a file without variants
  std::uint64_t seed = 1;       ///< the seed of the random draws [-]
  /// Fixed values set on the scenario before the parameters (the sweep file's `set`): dotted
  /// key -> JSON text.
  std::vector<std::pair<std::string, std::string>> fixed;
  /// Runs are the Cartesian product, the last parameter varying fastest.
  std::vector<SweepParameter> parameters;
  /// The metrics plotted against every parameter (tools/plot_sweep.py).
  std::vector<std::string> plot_metrics;

  /// Number of runs: the product of the parameters' value counts [-].
  std::uint64_t runs() const;
};

/// Loads and validates a sweep file: the fields, and every value of every parameter against the
/// scenario (each loaded once with the other parameters at their first value), so that a bad key
/// or value fails before any run with a message naming the sweep file, the parameter and the
/// scenario's field. Throws std::invalid_argument. `check_values` false skips the check against
/// the scenario (a worker running one run of a sweep validated where it was submitted).
Sweep loadSweepFile(const std::string& path, bool check_values = true);

/// The parameter values of run `index` (< runs()), in the order of the parameters.
std::vector<std::pair<std::string, std::string>> sweepPoint(const Sweep& sweep,
                                                            std::uint64_t index);

/// The record of run `index` before it is run: everything but the seed, scenario names and
/// metrics, with its run_key (what decides whether a stored run is this one).
io::RunRecord sweepRecordKey(const Sweep& sweep, std::uint64_t index);

/// Runs run `index`: loads the scenario with the point's values set, runs the closed loop (with
/// the drawn traffic when `traffic_draw` is a parameter) and returns its record. Deterministic;
/// thread-safe.
io::RunRecord runSweepRun(const Sweep& sweep, std::uint64_t index);

/// Runs `indices` on `jobs` threads; `done` is called (serialised, from a worker thread) with
/// every finished record. Stops at the first exception (of a run or of `done`) and rethrows it.
void runSweep(const Sweep& sweep, const std::vector<std::uint64_t>& indices, int jobs,
              const std::function<void(const io::RunRecord&)>& done);

}  // namespace truckmpc::experiments
