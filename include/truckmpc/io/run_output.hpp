// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// What a run writes: summary.json (the metrics of one run) and trace.csv (one row per control
/// step), which are deterministic — two runs of the same scenario and seed give byte-identical
/// files —, and apart from them the wall-clock measurements: timing.json (solve-time statistics,
/// simulation wall time, real-time factor) and timing.csv (the solve time of every step).
/// Files are written to a temporary name and renamed, so a failure never leaves a half-written
/// file. The plots (tools/plot_run.py) are drawn by the application, never by the library.

#include <string>
#include <vector>

#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::io {

/// The summary of one run as a JSON object (text). Keys: see docs/scenarios.md.
std::string summaryJson(const ScenarioRun& run, const sim::RunResult& result, int indent = 2);

/// The wall-clock measurements of one run as a JSON object (text): run, controller_step_us {mean,
/// median, p99, max} [us], sim_wall_time_s [s], real_time_factor [-].
std::string timingJson(const ScenarioRun& run, const sim::RunResult& result, int indent = 2);

/// The trace as CSV text (header + one row per control step); no wall-clock column.
std::string traceCsv(const sim::RunResult& result);

/// The solve time of every control step as CSV text: t_s, controller_step_us.
std::string timingCsv(const sim::RunResult& result);

/// Writes `text` to `path` atomically (temporary file in the same folder + rename); throws
/// std::runtime_error naming the file and the system's reason.
void writeFileAtomic(const std::string& path, const std::string& text);

/// The share of control steps whose QP was not solved or that used the fallback [-]:
/// max(qp_failures, fallback_steps) / control_steps (0 for a run without control steps).
double qpFailureRate(const sim::RunMetrics& metrics);

/// The map's lane centre (reference::mapCentreLine) as CSV text: x_m, y_m.
std::string mapLaneCsv(const reference::MapLane& lane);
/// The map's lane edges as CSV text: left_x_m, left_y_m, right_x_m, right_y_m (OpenDRIVE lane
/// widths at the map's samples, or a CSV road's +- lane_width_m / 2).
std::string mapLaneEdgesCsv(const reference::MapLane& lane);

/// Writes DIR/summary.json, DIR/trace.csv, DIR/timing.json and DIR/timing.csv (creating DIR),
/// and for a map road (csv, opendrive) DIR/map_lane.csv and, where the map has lane edges,
/// DIR/map_lane_edges.csv (for the plots).
void writeRunOutputs(const std::string& dir, const ScenarioRun& run, const sim::RunResult& result);

}  // namespace truckmpc::io
