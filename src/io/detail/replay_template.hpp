// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The replay page template (data/replay/replay.html.in), embedded at build time by CMake into
// <build>/generated/replay_template.cpp (cmake/replay_template.cpp.in), so that an installed
// binary needs no data file to write a replay.

namespace truckmpc::io::detail {

extern const char* const kReplayTemplate;

}  // namespace truckmpc::io::detail
