// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The C++ values the Python model tests compare the bindings with (python/tests/test_models.py):
// for the vehicle file argv[1], the bicycle model's f, Jacobians and discrete steps at fixed
// points, and the four-wheel plant after a fixed input sequence, as JSON on stdout (doubles
// printed to round trip exactly).
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>

#include "truckmpc/vehicle/bicycle_model.hpp"
#include "truckmpc/vehicle/four_wheel_plant.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace {

using namespace truckmpc;

template <typename M>
nlohmann::json matrix(const M& a) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < a.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < a.cols(); ++j) row.push_back(a(i, j));
    rows.push_back(row);
  }
  return rows;
}

// The points and inputs of the comparison; test_models.py uses the same.
const State kPoints[] = {(State() << 1.0, -2.0, 0.3, 15.0, 0.4, 0.1).finished(),
                         (State() << -3.0, 5.0, -1.2, 2.0, -0.1, 0.05).finished()};
const Input kInputs[] = {(Input() << 0.5, 0.05).finished(), (Input() << -0.8, -0.2).finished()};

nlohmann::json bicycle(const vehicle::VehicleParams& p) {
  nlohmann::json out = nlohmann::json::array();
  for (auto heading : {vehicle::HeadingMode::kYawRateState, vehicle::HeadingMode::kKinematic}) {
    for (auto integrator : {vehicle::Integrator::kEuler, vehicle::Integrator::kRk4}) {
      vehicle::BicycleOptions o;
      o.heading = heading;
      o.integrator = integrator;
      const vehicle::BicycleModel model(p, o);
      for (int k = 0; k < 2; ++k) {
        StateMatrix A, Ad;
        InputMatrix B, Bd;
        model.jacobians(kPoints[k], kInputs[k], A, B);
        const State next = model.stepWithJacobians(kPoints[k], kInputs[k], 0.05, Ad, Bd);
        out.push_back({{"heading", vehicle::toString(heading)},
                       {"integrator", vehicle::toString(integrator)},
                       {"point", k},
                       {"f", matrix(model.derivative(kPoints[k], kInputs[k]))},
                       {"A", matrix(A)},
                       {"B", matrix(B)},
                       {"step", matrix(model.step(kPoints[k], kInputs[k], 0.05))},
                       {"next", matrix(next)},
                       {"Ad", matrix(Ad)},
                       {"Bd", matrix(Bd)}});
      }
    }
  }
  return out;
}

// 2 s at 1 ms from 15 m/s straight ahead: throttle 0.3 and a steering command of 0.02 rad.
nlohmann::json fourWheel(const vehicle::VehicleParams& p) {
  const vehicle::FourWheelModel model(p);
  vehicle::FourWheelState x = model.initialState(kPoints[0]);
  vehicle::FourWheelDiagnostics diag;
  const vehicle::FourWheelInput u{0.3, 0.0, 0.02};
  for (int i = 0; i < 2000; ++i) model.step(x, u, 1e-3, &diag);
  nlohmann::json omega = x.omega;
  return {{"z", matrix(x.z)},
          {"omega", omega},
          {"gear", x.gearbox.gear},
          {"time_s", x.time_s},
          {"lateral_accel_mps2", diag.lateral_accel_mps2},
          {"engine_rpm", diag.engine_rpm}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: truckmpc_py_model_values VEHICLE.yaml\n");
    return 2;
  }
  try {
    const auto p = vehicle::loadVehicleFile(argv[1]);
    std::cout << nlohmann::json{{"bicycle", bicycle(p)}, {"four_wheel", fourWheel(p)}}.dump()
              << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "truckmpc_py_model_values: %s\n", e.what());
    return 2;
  }
  return 0;
}
