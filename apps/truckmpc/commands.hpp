// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The subcommands of the truckmpc command line, one file each. A command parses its own options
// and returns the function that runs it; main() turns exceptions into one line on stderr and a
// non-zero exit code.

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace truckmpc::app {

struct Command {
  CLI::App* sub = nullptr;   ///< the CLI11 subcommand
  std::function<int()> run;  ///< runs it; returns the exit code
};

Command addDemoCommand(CLI::App& app);        // demo.cpp
Command addMonteCarloCommand(CLI::App& app);  // montecarlo.cpp
Command addQpCommand(CLI::App& app);          // qp.cpp
Command addReferencesCommand(CLI::App& app);  // references.cpp
Command addReportCommand(CLI::App& app);      // report.cpp
Command addResultsCommand(CLI::App& app);     // results.cpp
Command addRunCommand(CLI::App& app);         // run.cpp
Command addSuiteCommand(CLI::App& app);       // suite.cpp
Command addSweepCommand(CLI::App& app);       // sweep.cpp

/// The names of the subcommands, in the order of the help text.
inline constexpr const char* kCommandNames[] = {
    "run", "suite", "qp", "references", "demo", "montecarlo", "sweep", "results", "report"};

/// Exit codes (README, "Exit codes").
constexpr int kExitOk = 0;
constexpr int kExitNotSolved = 1;   ///< qp: the QP was not solved
constexpr int kExitBadInput = 2;    ///< a bad argument or input file, an I/O error
constexpr int kExitQpFailures = 3;  ///< run, suite: QP failures/fallbacks over the limit
constexpr int kExitCollision = 4;   ///< run, suite, montecarlo: some run ended in a collision

/// Creates `dir` and checks that it is a writable folder, before any work is done; throws
/// std::invalid_argument naming `option`, the folder and the system's reason.
void prepareOutDir(const std::string& dir, const std::string& option);  // args.cpp

/// A --seed value: a decimal integer in [0, LONG_MAX]; anything else (1e23, -1, 0x10, a value
/// beyond the range) throws std::invalid_argument naming the allowed range.
long long parseSeed(const std::string& text);  // args.cpp

}  // namespace truckmpc::app
