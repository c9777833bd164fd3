// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// One bicycle-model step with its Jacobians (the per-horizon-step work of the linearisation).
#include <benchmark/benchmark.h>

#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace {

using namespace truckmpc;

void runStepWithJacobians(benchmark::State& st, vehicle::Integrator integ) {
  vehicle::BicycleOptions o;
  o.integrator = integ;
  const vehicle::BicycleModel model(vehicle::loadDefaultTruck(), o);
  State z;
  z << 10.0, 2.0, 0.3, 10.0, 0.1, 0.05;
  Input u(0.2, 0.05);
  StateMatrix Ad;
  InputMatrix Bd;
  for (auto _ : st) {
    benchmark::DoNotOptimize(z);
    State zn = model.stepWithJacobians(z, u, 0.05, Ad, Bd);
    benchmark::DoNotOptimize(zn);
    benchmark::DoNotOptimize(Ad);
    benchmark::DoNotOptimize(Bd);
  }
}

void BM_BicycleEulerStepWithJacobians(benchmark::State& st) {
  runStepWithJacobians(st, vehicle::Integrator::kEuler);
}
void BM_BicycleRk4StepWithJacobians(benchmark::State& st) {
  runStepWithJacobians(st, vehicle::Integrator::kRk4);
}
BENCHMARK(BM_BicycleEulerStepWithJacobians);
BENCHMARK(BM_BicycleRk4StepWithJacobians);

}  // namespace

BENCHMARK_MAIN();
