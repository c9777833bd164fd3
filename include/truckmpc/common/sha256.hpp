// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// SHA-256 (FIPS 180-4) of a byte string, for the results database: the hash of a scenario file
/// and the key that identifies a run by its inputs (docs/sweeps.md).

#include <string>

namespace truckmpc {

/// The SHA-256 digest of `bytes` as 64 lowercase hexadecimal digits.
std::string sha256Hex(const std::string& bytes);

}  // namespace truckmpc
