// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "dask.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "child.hpp"
#include "truckmpc/common/data_path.hpp"

namespace truckmpc::app {

namespace {

constexpr const char* kPython = "/usr/bin/python3";

// The folder of the Python package truckmpc built with this executable (build/python next to
// build/truckmpc), or "" when there is none (an installed truckmpc: the workers import the
// installed module from their own sys.path).
std::string pythonPath() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(selfExecutable()).parent_path() / "python";
  return fs::exists(dir / "truckmpc" / "__init__.py") ? dir.string() : std::string();
}

// "#tasks in_process=N subprocess=M" -> the counts.
DaskTasks parseTasks(const std::string& line) {
  DaskTasks t;
  unsigned long long a = 0, b = 0;
  if (std::sscanf(line.c_str(), "#tasks in_process=%llu subprocess=%llu", &a, &b) == 2) {
    t.in_process = a;
    t.subprocess = b;
  }
  return t;
}

}  // namespace

DaskTasks runOnDask(const std::string& scheduler, const std::vector<std::string>& task,
                    const std::vector<std::uint64_t>& indices, const std::string& scratch_dir,
                    const std::function<void(const io::RunRecord&)>& on_record) {
  namespace fs = std::filesystem;
  const std::string driver = dataPath("tools/dask_sweep.py");
  if (!fs::exists(kPython) || !fs::exists(driver)) {
    throw std::invalid_argument("--scheduler needs " + std::string(kPython) +
                                " with Debian's python3-distributed and tools/dask_sweep.py");
  }
  const std::string pending = scratch_dir + "/.pending_indices";
  {
    std::ofstream f(pending);
    for (auto i : indices) f << i << "\n";
    if (!f) throw std::runtime_error(pending + ": cannot be written");
  }
  // The index file goes whatever happens (a refused record, a failed driver).
  struct RemoveOnExit {
    std::string path;
    ~RemoveOnExit() {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  } remove_pending{pending};
  std::vector<std::string> command = {kPython,         driver,       "--scheduler",
                                      scheduler,       "--truckmpc", selfExecutable(),
                                      "--python-path", pythonPath()};
  command.insert(command.end(), task.begin(), task.end());
  DaskTasks tasks;
  std::string why;
  const bool ok = runChildLines(
      command, pending,
      [&](const std::string& line) {
        if (line.rfind("#tasks ", 0) == 0) {
          tasks = parseTasks(line);
          return;
        }
        on_record(io::recordFromJson(line));
      },
      why);
  if (!ok) throw std::runtime_error("the Dask driver failed: " + why);
  return tasks;
}

std::string describe(const DaskTasks& t) {
  std::string s = std::to_string(t.in_process) + " in the workers' processes";
  if (t.subprocess > 0) s += ", " + std::to_string(t.subprocess) + " as subprocesses";
  return s;
}

std::string checkSchedulerAddress(const std::string& s) {
  return s.rfind("tcp://", 0) == 0 || s.rfind("tls://", 0) == 0 || s.rfind("inproc://", 0) == 0
             ? std::string()
             : std::string("--scheduler '" + s + "': allowed: tcp://HOST:PORT");
}

}  // namespace truckmpc::app
