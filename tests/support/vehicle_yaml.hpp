// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The shipped truck file with a few lines inserted into one of its sections, loaded: for the
// tests of a vehicle file section's fields and messages.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::testing {

/// vehicles/thesis_truck.yaml with `extra` inserted after the line `section:`, loaded; the error
/// message if loading throws std::invalid_argument, "" otherwise (and the params in *out).
inline std::string loadTruckWith(const std::string& section, const std::string& extra,
                                 vehicle::VehicleParams* out = nullptr) {
  std::ifstream in(std::string(TRUCKMPC_SOURCE_DIR) + "/vehicles/thesis_truck.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string key = "\n" + section + ":\n";
  text.insert(text.find(key) + key.size(), extra);
  const auto path = std::filesystem::temp_directory_path() /
                    ("truckmpc_test_" + section + "_" +
                     ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml");
  std::ofstream(path) << text;
  try {
    const vehicle::VehicleParams v = vehicle::loadVehicleFile(path.string());
    if (out) *out = v;
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace truckmpc::testing
