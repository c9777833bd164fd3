// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The smallest valid scenario file, for the tests of the scenario loader and the command line.

namespace truckmpc::testing {

/// A short run (0.5 s = 10 control steps) on the bicycle plant along a straight road, as a
/// scenario file's text.
inline constexpr const char* kShortScenario = R"(name: short
plants: [bicycle]
duration_s: 0.5
road:
  type: straight
  length_m: 100
speed:
  profile: constant
  speed_mps: 10
)";

}  // namespace truckmpc::testing
