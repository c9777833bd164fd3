// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The truckmpc command line: parses arguments, calls the library, prints. No control logic here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

#include "truckmpc/io/vehicle_file.hpp"

int main(int argc, char** argv) {
  CLI::App app{"truckmpc: model predictive control of an autonomous heavy truck"};
  app.require_subcommand(1);
  auto* demo = app.add_subcommand("demo", "Load the shipped truck and print its parameters");
  std::string vehicle_file;
  demo->add_option("--vehicle", vehicle_file, "vehicle parameter file (YAML)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*demo) {
      const auto v = vehicle_file.empty() ? truckmpc::io::loadDefaultTruck()
                                          : truckmpc::io::loadVehicleFile(vehicle_file);
      std::printf("%s: m = %.0f kg, L = %.4f m\n", v.name.c_str(), v.chassis.mass_kg,
                  v.chassis.wheelbase());
    }
  } catch (const std::exception& e) {
    std::cerr << "truckmpc: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
