// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// libFuzzer harness: OpenDRIVE files, read and every lane of every road sampled (and a route of
// the first two roads). A bad file must throw std::invalid_argument; anything else is a bug.
#include <algorithm>
#include <stdexcept>

#include "fuzz_common.hpp"
#include "truckmpc/reference/opendrive.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace truckmpc::reference;
  const std::string file = truckmpc::fuzz::writeInput(data, size, ".xodr");
  try {
    const OpenDriveNetwork net = readOpenDrive(file);
    // Bounded work per input (libFuzzer's time-out is not a finding): the first 20 roads, about
    // 200 samples each whatever their length.
    for (std::size_t k = 0; k < net.roads.size() && k < 20; ++k) {
      const OdrRoad& road = net.roads[k];
      const double ds = std::clamp(road.length_m / 200.0, 0.01, 100.0);
      for (int lane : {-2, -1, 1, 2}) {
        try {
          (void)laneCentreLine(net, {road.id}, lane, ds);
        } catch (const std::invalid_argument&) {
        }
      }
    }
    if (net.roads.size() >= 2) {
      try {
        const double ds =
            std::clamp((net.roads[0].length_m + net.roads[1].length_m) / 400.0, 0.01, 100.0);
        (void)laneCentreLine(net, {net.roads[0].id, net.roads[1].id}, -1, ds);
      } catch (const std::invalid_argument&) {
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
