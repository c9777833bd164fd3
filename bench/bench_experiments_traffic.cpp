// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The control step in the shipped traffic scenarios, as the simulator runs them (bicycle plant:
// re-anchored reference, path coordinates, the safety layer's rows), with the gap-keeping
// reference and without it (riding on the safe distance), and the straight road for the ratio.
// One whole run per iteration; the counters are the per-step controller time over every step of
// every iteration (median, p99) and the mean QP iterations per step.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "step_counters.hpp"
#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace {

using namespace truckmpc;

void scenarioSteps(benchmark::State& st, const char* name, bool gap_reference) {
  io::ScenarioOverrides ov;
  ov.plants = {sim::PlantKind::kBicycle};
  io::ScenarioRun run =
      io::loadScenarioFile(std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/" + name + ".yaml", ov)
          .runs.front();
  run.spec.controller.gap_reference = gap_reference;
  std::vector<double> times;
  double iterations = 0.0;
  for (auto _ : st) {
    const sim::RunResult r = sim::run(run.vehicle, run.trajectory, run.spec);
    st.PauseTiming();
    for (const auto& row : r.trace) {
      times.push_back(row.controller_step_us);
      iterations += row.qp_iterations;
    }
    st.ResumeTiming();
  }
  if (bench::setStepTimeCounters(st, times)) {
    st.counters["qp_iterations"] = iterations / static_cast<double>(times.size());
  }
}

void BM_Step(benchmark::State& st, const char* name) {
  scenarioSteps(st, name, true);
}
void BM_StepOnSafeDistance(benchmark::State& st, const char* name) {
  scenarioSteps(st, name, false);
}
BENCHMARK_CAPTURE(BM_Step, straight, "straight")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_Step, follow_in_curve, "follow_in_curve")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_StepOnSafeDistance, follow_in_curve, "follow_in_curve")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Step, stop_and_go, "stop_and_go")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_StepOnSafeDistance, stop_and_go, "stop_and_go")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Step, cut_in, "cut_in")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_StepOnSafeDistance, cut_in, "cut_in")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Step, lead_emergency_brake, "lead_emergency_brake")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_StepOnSafeDistance, lead_emergency_brake, "lead_emergency_brake")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
