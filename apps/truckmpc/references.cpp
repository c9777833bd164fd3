// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <iostream>

#include "commands.hpp"

namespace truckmpc::app {

// Placeholder until the references command lands.
Command addReferencesCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("references", "(not yet implemented)");
  return {sub, []() {
            std::cerr << "truckmpc references: not yet implemented\n";
            return 1;
          }};
}

}  // namespace truckmpc::app
