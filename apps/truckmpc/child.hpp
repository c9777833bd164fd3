// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// A child program whose standard output is read line by line (the Dask driver of `truckmpc
// sweep --scheduler`). No shell; the child dies with its parent (PR_SET_PDEATHSIG).

#include <functional>
#include <string>
#include <vector>

namespace truckmpc::app {

/// Runs `command` (element 0 an absolute path) with its stdin from `stdin_file` (empty:
/// /dev/null) and its stderr inherited, calls `on_line` with every line of its stdout (without
/// the newline) and waits for it. Returns true when it exited with status 0, else false with the
/// reason in `why`. An exception of `on_line` kills the child and is rethrown.
bool runChildLines(const std::vector<std::string>& command, const std::string& stdin_file,
                   const std::function<void(const std::string&)>& on_line, std::string& why);

/// This executable's absolute path (/proc/self/exe).
std::string selfExecutable();

}  // namespace truckmpc::app
