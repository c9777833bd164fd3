// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// Private to the OpenDRIVE reader: the preparation of a plan-view record after parsing.

#include "truckmpc/reference/opendrive.hpp"

namespace truckmpc::reference::detail {

/// Fills param_end and arc_table_m of a poly3 / paramPoly3 record (poly3: the u at which the
/// curve's arc length reaches `length`). False when the curve's arc length is zero or not finite.
bool prepareGeometry(OdrGeometry& g);

}  // namespace truckmpc::reference::detail
