// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// Reading of a scenario file's `randomize` section (private to the io module).

#include <string>

#include "common/detail/yaml_reader.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/io/traffic_randomization.hpp"

namespace truckmpc::io::detail {

/// Reads and validates `randomize` (the mapping `m`) against the rest of the resolved scenario
/// `base` (its road type, duration, truck width and lateral clearance); throws
/// std::invalid_argument naming the file and the dotted field.
TrafficRandomization readTrafficRandomization(truckmpc::detail::YamlMap& m,
                                              const ScenarioRun& base);

}  // namespace truckmpc::io::detail
