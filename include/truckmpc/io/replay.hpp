// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The browser replay of one run (docs/replay.md): one self-contained replay.html, the page
/// template (data/replay/replay.html.in, embedded in the library at build time) with the run's
/// data inlined as JSON — the road and its lane edges, the truck's footprint and trail, the other
/// vehicles, the MPC's predicted path at every control step and the plotted signals. Nothing is
/// fetched: no network, no CDN.
///
/// Quantisation of the inlined data (its resolution, far below what a screen shows): positions in
/// centimetres from the run's first position, headings and steering in 1e-4 rad, lateral error in
/// millimetres, speed in cm/s, accelerations in cm/s^2, time in milliseconds. Every control step
/// is kept up to kReplayMaxFrames steps; a longer run keeps every n-th step (n = ceil(steps /
/// kReplayMaxFrames)).

#include <string>

#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::io {

/// The most frames a replay holds (1000 s of driving at T_s = 50 ms) [-].
inline constexpr int kReplayMaxFrames = 20000;

/// The page template embedded at build time (data/replay/replay.html.in).
const std::string& replayTemplate();

/// The run's replay data as JSON text (the object the page reads; docs/replay.md lists its keys).
/// The predicted paths and the other vehicles come from result.predicted_xy and
/// result.vehicle_poses (a run with spec.record_replay); without them the page shows neither.
std::string replayJson(const ScenarioRun& run, const sim::RunResult& result);

/// The whole page: the template with the data inlined.
std::string replayHtml(const ScenarioRun& run, const sim::RunResult& result);

/// Writes DIR/replay.html atomically (creating DIR); throws std::runtime_error on I/O.
void writeReplay(const std::string& dir, const ScenarioRun& run, const sim::RunResult& result);

}  // namespace truckmpc::io
