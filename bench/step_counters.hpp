// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The per-step time counters of the closed-loop benchmarks (bench_mpc, bench_experiments_traffic):
// median, p99 and max of the controller's per-step times over every step of every iteration.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace truckmpc::bench {

/// Sorts times [us] and sets the counters median_us, p99_us (the sample at rank 0.99 n, rounded
/// down) and max_us. Returns false, setting nothing, when there are no times.
inline bool setStepTimeCounters(benchmark::State& st, std::vector<double>& times) {
  std::sort(times.begin(), times.end());
  if (times.empty()) return false;
  st.counters["median_us"] = times[times.size() / 2];
  st.counters["p99_us"] =
      times[std::min(times.size() - 1, static_cast<std::size_t>(0.99 * times.size()))];
  st.counters["max_us"] = times.back();
  return true;
}

}  // namespace truckmpc::bench
