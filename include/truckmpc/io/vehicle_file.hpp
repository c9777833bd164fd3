// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Reading vehicle parameter files (vehicles/*.yaml).

#include <string>

#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::io {

/// Loads and validates a vehicle file. Every field is required; an unknown field, a wrong type or
/// a value out of its physical range throws std::invalid_argument naming the file and the field.
vehicle::VehicleParams loadVehicleFile(const std::string& path);

/// The path of a shipped data file (e.g. "vehicles/truck.yaml"): looked up in $TRUCKMPC_DATA_DIR,
/// then in the source tree the library was built from, then in the install prefix.
std::string dataPath(const std::string& relative);

/// The shipped truck of the thesis (vehicles/truck.yaml).
vehicle::VehicleParams loadDefaultTruck();

}  // namespace truckmpc::io
