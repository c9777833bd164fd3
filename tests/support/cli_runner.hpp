// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// Runs the truckmpc command-line tool (TRUCKMPC_CLI, set by tests/CMakeLists.txt) from a test:
// stdout and stderr captured in files of a TempDir, the exit code, the wall-clock time and the
// CPU time of the command and everything it waited for.

#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "support/temp_dir.hpp"

namespace truckmpc::testing {

/// The whole file (binary), "" when it cannot be read.
inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `s` in single quotes, for the shell command line (s holds no single quote).
inline std::string q(const std::string& s) {
  return "'" + s + "'";
}

/// What a command did.
struct Outcome {
  int code = -1;             ///< exit code, -1 when killed by a signal
  double seconds = 0.0;      ///< wall-clock time [s]
  double cpu_seconds = 0.0;  ///< user + system CPU time of the command and its waited-for
                             ///< descendants (getrusage RUSAGE_CHILDREN) [s]
  std::string out, err;
  int errLines() const { return static_cast<int>(std::count(err.begin(), err.end(), '\n')); }
};

inline double childrenCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  auto sec = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return sec(u.ru_utime) + sec(u.ru_stime);
}

/// `prefix 'TRUCKMPC_CLI' args` through /bin/sh, stdout and stderr in dir/stdout.txt and
/// dir/stderr.txt. `prefix` holds environment assignments, a `cd ... &&` or wrapper commands
/// (timeout, prlimit), each ending in a space.
inline Outcome runCli(const TempDir& dir, const std::string& args, const std::string& prefix = "") {
  const std::string out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd =
      prefix + "'" + TRUCKMPC_CLI + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const double cpu0 = childrenCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.cpu_seconds = childrenCpuSeconds() - cpu0;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = readFile(out);
  o.err = readFile(err);
  return o;
}

}  // namespace truckmpc::testing
