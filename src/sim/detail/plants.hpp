// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// The simulation plants behind one interface (simulator.cpp): the bicycle model at its own step
// and the four-wheel plant at 1 ms with the longitudinal interface of the run.

#include <functional>
#include <memory>

#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::sim::detail {

/// Called after every plant step with the time elapsed in the control period [s]; returning true
/// stops the period there (a collision ends the run at that plant step).
using PlantStepObserver = std::function<bool(double elapsed_s)>;

// The plant behind one interface: advance by one control period under a held command.
class Plant {
 public:
  virtual ~Plant() = default;
  virtual void reset(const State& z0) = 0;
  /// Advances by dt under u; returns the extreme true accelerations seen during the period. The
  /// observer, when given, sees every plant step and may stop the period early.
  virtual void advance(const Input& u, double dt, double& max_abs_lat, double& max_abs_long,
                       const PlantStepObserver& observer = {}) noexcept = 0;
  virtual const State& state() const noexcept = 0;
  virtual double lateralAccel() const noexcept = 0;
  virtual double longAccel() const noexcept = 0;
  virtual int gear() const noexcept { return 0; }
  /// Roll and load-transfer extremes since reset (four-wheel plant).
  virtual void rollExtremes(RunMetrics&) const noexcept {}
};

/// The plant of spec.plant for these vehicle parameters.
std::unique_ptr<Plant> makePlant(const vehicle::VehicleParams& params, const RunSpec& spec);

}  // namespace truckmpc::sim::detail
