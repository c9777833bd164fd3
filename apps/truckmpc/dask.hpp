// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// Runs on a Dask cluster through tools/dask_sweep.py (`sweep --scheduler`, `montecarlo
// --scheduler`; docs/sweeps.md): one task per run, each run's record back as one JSON line.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "truckmpc/io/results_db.hpp"

namespace truckmpc::app {

/// How the tasks ran: in the workers' own processes (the Python module truckmpc) or as a
/// `truckmpc ... --record` process each (where the module could not be imported).
struct DaskTasks {
  std::uint64_t in_process = 0;
  std::uint64_t subprocess = 0;
};

/// Runs `indices` on the cluster of `scheduler`; `task` is the driver's task and its arguments
/// ({"sweep", FILE} or {"montecarlo", FILE, "--seed", S, "--plant", P}, FILE absolute).
/// `on_record` gets every record as it comes back (on this thread). `scratch_dir` holds the
/// index list while the driver runs. Throws std::invalid_argument when Python or the driver is
/// missing and std::runtime_error when the driver fails.
DaskTasks runOnDask(const std::string& scheduler, const std::vector<std::string>& task,
                    const std::vector<std::uint64_t>& indices, const std::string& scratch_dir,
                    const std::function<void(const io::RunRecord&)>& on_record);

/// "24 in the workers' processes" (and ", 3 as subprocesses" when some were).
std::string describe(const DaskTasks& t);

/// The --scheduler option's check: tcp://, tls:// or inproc:// addresses.
std::string checkSchedulerAddress(const std::string& s);

}  // namespace truckmpc::app
