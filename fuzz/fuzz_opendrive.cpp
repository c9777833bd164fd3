// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// libFuzzer harness: OpenDRIVE files, read and every lane of every road sampled (and a route of
// the first two roads). A bad file must throw std::invalid_argument; anything else is a bug.
#include <stdexcept>

#include "fuzz_common.hpp"
#include "truckmpc/reference/opendrive.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace truckmpc::reference;
  const std::string file = truckmpc::fuzz::writeInput(data, size, ".xodr");
  try {
    const OpenDriveNetwork net = readOpenDrive(file);
    for (const OdrRoad& road : net.roads) {
      for (int lane : {-2, -1, 1, 2}) {
        try {
          (void)laneCentreLine(net, {road.id}, lane, 2.0);
        } catch (const std::invalid_argument&) {
        }
      }
    }
    if (net.roads.size() >= 2) {
      try {
        (void)laneCentreLine(net, {net.roads[0].id, net.roads[1].id}, -1, 2.0);
      } catch (const std::invalid_argument&) {
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
