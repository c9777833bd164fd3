// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The truckmpc command line: parses arguments, calls the library, prints. No control logic here.
#include <exception>
#include <iostream>
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace truckmpc::app;
  CLI::App app{"truckmpc: model predictive control of an autonomous heavy truck"};
  app.require_subcommand(1);
  std::vector<Command> commands = {addDemoCommand(app), addQpCommand(app),
                                   addReferencesCommand(app), addRunCommand(app),
                                   addSuiteCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (const auto& c : commands) {
    if (!c.sub->parsed()) continue;
    try {
      return c.run();
    } catch (const std::exception& e) {
      std::cerr << "truckmpc " << c.sub->get_name() << ": error: " << e.what() << "\n";
      return 2;
    }
  }
  return 1;
}
