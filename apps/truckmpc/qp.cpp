// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <iostream>

#include "commands.hpp"

namespace truckmpc::app {

// Placeholder until the qp command lands.
Command addQpCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("qp", "(not yet implemented)");
  return {sub, []() {
            std::cerr << "truckmpc qp: not yet implemented\n";
            return 1;
          }};
}

}  // namespace truckmpc::app
