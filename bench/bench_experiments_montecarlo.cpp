// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Monte Carlo throughput on scenarios/randomized_traffic.yaml (35 s simulated per run): one run
// per iteration on one thread (runs/s = items_per_second), on each plant, and the draw alone.
// Issue 14's local-sweep target compares a batch's runs/s on J jobs with J x this figure.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>

#include "truckmpc/experiments/montecarlo.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace {

using namespace truckmpc;

io::ScenarioRun shipped(sim::PlantKind plant) {
  io::ScenarioOverrides ov;
  ov.plants = {plant};
  return io::loadScenarioFile(
             std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml", ov)
      .runs.front();
}

void runs(benchmark::State& st, sim::PlantKind plant) {
  const io::ScenarioRun base = shipped(plant);
  std::uint64_t index = 0;
  for (auto _ : st) {
    const experiments::MonteCarloRow row = experiments::runMonteCarloRun(base, 1, index++);
    benchmark::DoNotOptimize(row.metrics.min_gap_m);
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_MonteCarloRunFourWheel(benchmark::State& st) {
  runs(st, sim::PlantKind::kFourWheel);
}
void BM_MonteCarloRunBicycle(benchmark::State& st) {
  runs(st, sim::PlantKind::kBicycle);
}

void BM_TrafficDraw(benchmark::State& st) {
  const io::ScenarioRun base = shipped(sim::PlantKind::kFourWheel);
  std::uint64_t index = 0;
  for (auto _ : st) {
    const experiments::TrafficDraw d = experiments::drawTraffic(base, 1, index++);
    benchmark::DoNotOptimize(d.lead_gap_m);
  }
  st.SetItemsProcessed(st.iterations());
}

}  // namespace

BENCHMARK(BM_MonteCarloRunFourWheel)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_MonteCarloRunBicycle)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TrafficDraw)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
