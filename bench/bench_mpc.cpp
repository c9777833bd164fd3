// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// One whole control step (linearise, condense, constraints, solve) against the horizon, the
// analogue of thesis figure 5.2. The closed loop runs on the bicycle plant along a curving,
// dynamically inconsistent reference (kinematic steering), started 0.3 m off the path, so that
// soft bounds and rate limits become active as in a real run. Reported per horizon: median (the
// benchmark's own), and p99 / max of the per-step times as counters, plus the phase shares.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "step_counters.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace {

using namespace truckmpc;

struct Loop {
  std::vector<State> z_ref;
  std::vector<Input> u_ref;
};

// A sinusoidal road at 10 m/s with the kinematic references of thesis eq. 4.7-4.10.
Loop makeReference(int n, double dt, double L) {
  Loop l;
  const double v = 10.0;
  for (int i = 0; i < n; ++i) {
    const double x = v * dt * i;
    const double y = 3.0 * std::sin(x / 40.0);
    const double psi = std::atan(3.0 / 40.0 * std::cos(x / 40.0));
    const double kappa = -3.0 / 1600.0 * std::sin(x / 40.0);
    State z;
    z << x, y, psi, v, 0.0, v * kappa;
    l.z_ref.push_back(z);
    l.u_ref.push_back(Input(0.0, std::atan(L * kappa)));
  }
  return l;
}

// The window re-anchored at the truck, as the simulator does once a vehicle held it back
// (reference::replannedWindow): from our x and speed, up at a_max to the road's 10 m/s, on the
// same sinusoid (x advancing at v, as makeReference).
void reanchoredWindow(double x0, double v0, double a_max, double dt, double L, int H,
                      std::vector<State>& z, std::vector<Input>& u) {
  double x = x0;
  for (int i = 0; i <= H; ++i) {
    const double v = std::min(10.0, v0 + a_max * dt * i);
    const double v_next = std::min(10.0, v0 + a_max * dt * (i + 1));
    const double kappa = -3.0 / 1600.0 * std::sin(x / 40.0);
    z[i] << x, 3.0 * std::sin(x / 40.0), std::atan(3.0 / 40.0 * std::cos(x / 40.0)), v, 0.0,
        v * kappa;
    u[i] = Input((v_next - v) / dt, std::atan(L * kappa));
    x += 0.5 * (v + v_next) * dt;
  }
}

// With a lead vehicle (the safety layer's rows active): none, or one that starts 30 m ahead at
// 9 m/s, 1 m/s slower than the road's speed. Its reference: re-anchored at the truck (the
// simulator's), or the time-indexed one running away ahead of the held-back truck (a stress
// case: tens of metres of state error, the soft bounds and the safe distance binding together).
void runSteps(benchmark::State& st, bool soft_bounds, bool lead_vehicle = false,
              bool reanchor = false, bool gap_reference = true) {
  const int H = static_cast<int>(st.range(0));
  const auto params = vehicle::loadDefaultTruck();
  mpc::MpcSettings s;
  s.horizon = H;
  s.soft_state_bounds = soft_bounds;
  s.gap_reference = gap_reference;
  mpc::MpcController ctrl(params, s);
  const vehicle::BicycleModel plant(params);
  const int n = 4000;
  const Loop ref = makeReference(n + H + 2, s.dt_s, params.chassis.wheelbase());
  State z = ref.z_ref[0];
  z[kY] += 0.3;
  Input u_prev = ref.u_ref[0];
  int k = 0;
  mpc::OtherVehicle lead;
  auto resetLead = [&] {
    lead.x_m = ref.z_ref[0][kX] + 30.0;
    lead.y_m = ref.z_ref[0][kY];
    lead.speed_mps = 9.0;
  };
  resetLead();
  std::vector<State> window_z(H + 1);
  std::vector<Input> window_u(H + 1);
  std::vector<double> times;
  double iterations = 0.0, steps = 0.0, binding = 0.0, governed = 0.0;
  times.reserve(1 << 20);
  mpc::MpcTiming sum;
  for (auto _ : st) {
    mpc::MpcInput in;
    in.z0 = z;
    in.z_ref = std::span<const State>(ref.z_ref).subspan(k, H + 1);
    in.u_ref = std::span<const Input>(ref.u_ref).subspan(k, H + 1);
    if (lead_vehicle && reanchor) {
      reanchoredWindow(z[kX], z[kVx], s.accel_max_mps2, s.dt_s, params.chassis.wheelbase(), H,
                       window_z, window_u);
      in.z_ref = window_z;
      in.u_ref = window_u;
    }
    in.u_prev = u_prev;
    if (lead_vehicle) in.vehicles = std::span<const mpc::OtherVehicle>(&lead, 1);
    const auto& r = ctrl.step(in);
    st.PauseTiming();
    times.push_back(r.timing.total_us);
    iterations += r.qp_iterations;
    binding += r.distance_constraint_binding ? 1.0 : 0.0;
    governed += r.gap_reference_active ? 1.0 : 0.0;
    ++steps;
    sum.linearise_us += r.timing.linearise_us;
    sum.condense_us += r.timing.condense_us;
    sum.constraints_us += r.timing.constraints_us;
    sum.solve_us += r.timing.solve_us;
    sum.total_us += r.timing.total_us;
    z = plant.step(z, r.u, s.dt_s);
    u_prev = r.u;
    // The lead follows the road's shape 30 m ahead of the reference point, 1 m/s slower.
    lead.x_m += s.dt_s * lead.speed_mps;
    lead.y_m = 3.0 * std::sin(lead.x_m / 40.0);
    lead.heading_rad = std::atan(3.0 / 40.0 * std::cos(lead.x_m / 40.0));
    if (++k >= n || lead.x_m - z[kX] < 5.0) {  // restart the run
      k = 0;
      z = ref.z_ref[0];
      z[kY] += 0.3;
      u_prev = ref.u_ref[0];
      resetLead();
      ctrl.reset();
    }
    st.ResumeTiming();
  }
  if (bench::setStepTimeCounters(st, times)) {
    st.counters["qp_iterations"] = iterations / steps;
    st.counters["share_distance_binding"] = binding / steps;
    st.counters["share_gap_reference"] = governed / steps;
    st.counters["share_linearise"] = sum.linearise_us / sum.total_us;
    st.counters["share_condense"] = sum.condense_us / sum.total_us;
    st.counters["share_constraints"] = sum.constraints_us / sum.total_us;
    st.counters["share_solve"] = sum.solve_us / sum.total_us;
  }
}
void BM_MpcStep(benchmark::State& st) {
  runSteps(st, true);
}
// The cost of the soft state-error bounds: the same loop without them.
void BM_MpcStepNoSoftBounds(benchmark::State& st) {
  runSteps(st, false);
}
// The safety layer's rows active: following a slower vehicle.
void BM_MpcStepFollowing(benchmark::State& st) {
  runSteps(st, true, true, true);
}
// Re-anchored, without the gap-keeping reference: riding on the safe distance.
void BM_MpcStepFollowingOnSafeDistance(benchmark::State& st) {
  runSteps(st, true, true, true, false);
}
// The same behind a time-indexed reference that runs away from the held-back truck.
void BM_MpcStepFollowingTimeReference(benchmark::State& st) {
  runSteps(st, true, true, false);
}
BENCHMARK(BM_MpcStepNoSoftBounds)->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MpcStepFollowing)->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MpcStepFollowingOnSafeDistance)->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MpcStepFollowingTimeReference)->Arg(18)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MpcStep)
    ->Arg(5)
    ->Arg(10)
    ->Arg(15)
    ->Arg(18)
    ->Arg(20)
    ->Arg(25)
    ->Arg(30)
    ->Arg(40)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
