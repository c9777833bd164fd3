// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The truckmpc command line: parses arguments, calls the library, prints. No control logic here.
// Exit codes: 0 success, 1 `qp` did not solve, 2 bad input or I/O error (one line on stderr),
// 3 QP failures or fallbacks over --max-qp-failure-rate (run, suite), 4 a run collided (run,
// suite, montecarlo).
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

std::string allowedCommands() {
  std::string list;
  for (const char* c : truckmpc::app::kCommandNames)
    list += (list.empty() ? "" : ", ") + std::string(c);
  return list;
}

bool isCommand(const std::string& s) {
  for (const char* c : truckmpc::app::kCommandNames) {
    if (s == c) return true;
  }
  return false;
}

// CLI11 messages can span lines; the contract is one line.
std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace truckmpc::app;
  CLI::App app{"truckmpc: model predictive control of an autonomous heavy truck"};
  app.require_subcommand(1);
  std::vector<Command> commands = {
      addRunCommand(app),        addSuiteCommand(app),   addQpCommand(app),
      addReferencesCommand(app), addDemoCommand(app),    addMonteCarloCommand(app),
      addSweepCommand(app),      addResultsCommand(app), addReportCommand(app)};
  const std::string first = argc > 1 ? argv[1] : "";
  if (argc < 2) {
    std::cerr << "truckmpc: error: a command is required; allowed: " << allowedCommands()
              << " (see truckmpc --help)\n";
    return kExitBadInput;
  }
  if (first.empty() || (first[0] != '-' && !isCommand(first))) {
    std::cerr << "truckmpc: error: unknown command '" << first
              << "'; allowed: " << allowedCommands() << "\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "truckmpc" << (isCommand(first) ? " " + first : std::string())
              << ": error: " << oneLine(e.what()) << "\n";
    return kExitBadInput;
  }
  for (const auto& c : commands) {
    if (!c.sub->parsed()) continue;
    const std::string name = c.sub->get_name();
    try {
      return c.run();
    } catch (const std::bad_alloc&) {
      std::cerr << "truckmpc " << name << ": error: out of memory (an input too large?)\n";
    } catch (const std::length_error& e) {
      std::cerr << "truckmpc " << name << ": error: an input needs too much memory (" << e.what()
                << ")\n";
    } catch (const std::exception& e) {
      std::cerr << "truckmpc " << name << ": error: " << oneLine(e.what()) << "\n";
    }
    return kExitBadInput;
  }
  return kExitBadInput;
}
