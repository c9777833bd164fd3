// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The subcommands of the truckmpc command line, one file each. A command parses its own options
// and returns the function that runs it; main() turns exceptions into one line on stderr and a
// non-zero exit code.

#include <CLI/CLI.hpp>

#include <functional>

namespace truckmpc::app {

struct Command {
  CLI::App* sub = nullptr;   ///< the CLI11 subcommand
  std::function<int()> run;  ///< runs it; returns the exit code
};

Command addDemoCommand(CLI::App& app);        // demo.cpp
Command addQpCommand(CLI::App& app);          // qp.cpp
Command addReferencesCommand(CLI::App& app);  // references.cpp
Command addRunCommand(CLI::App& app);         // run.cpp
Command addSuiteCommand(CLI::App& app);       // suite.cpp

}  // namespace truckmpc::app
