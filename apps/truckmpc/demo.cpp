// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::app {

Command addDemoCommand(CLI::App& app) {
  auto* sub = app.add_subcommand("demo", "Load a vehicle file and print its main parameters");
  auto file = std::make_shared<std::string>();
  sub->add_option("--vehicle", *file, "vehicle parameter file (YAML); default: the shipped truck");
  return {sub, [file]() {
            const auto v =
                file->empty() ? vehicle::loadDefaultTruck() : vehicle::loadVehicleFile(*file);
            std::printf("%s: m = %.0f kg, L = %.4f m\n", v.name.c_str(), v.chassis.mass_kg,
                        v.chassis.wheelbase());
            return 0;
          }};
}

}  // namespace truckmpc::app
