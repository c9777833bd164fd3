// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

// Safety in traffic at the plant (simulator.cpp): footprints as oriented rectangles, their
// overlap by the separating-axis test, bumper-to-bumper gaps along our heading, and the monitor
// that checks every plant step.

#include <Eigen/Core>

#include <vector>

#include "truckmpc/sim/simulator.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::sim::detail {

/// An oriented rectangle: centre, heading of its length axis, length and width [m, rad].
struct Rect {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double length_m = 0.0;
  double width_m = 0.0;
};

/// True when the closed rectangles share a point (touching counts): the separating-axis test
/// over the four edge normals of the two rectangles (Gottschalk, Lin & Manocha 1996, in 2-D).
bool overlaps(const Rect& a, const Rect& b) noexcept;

/// Our footprint relative to the CoG (the plant's X, Y): front bumper front_m ahead, rear
/// bumper rear_m behind, width_m wide.
struct TruckBody {
  double front_m = 0.0;
  double rear_m = 0.0;
  double width_m = 0.0;
};

/// Overhang of the default footprint beyond each axle when the vehicle file gives no length [m].
inline constexpr double kDefaultOverhangM = 1.0;

/// The vehicle file's footprint: front bumper at l_f + front_overhang_m, length length_m; when
/// the file gives no length_m, l_f + l_r + 2 kDefaultOverhangM with the bumpers kDefaultOverhangM
/// beyond the axles.
TruckBody truckBody(const vehicle::ChassisParams& c) noexcept;

/// Our footprint at plant state z.
Rect truckRect(const State& z, const TruckBody& b) noexcept;

/// Gap along our heading from our front bumper to the nearest corner of `other`, when `other` is
/// ahead (its centre ahead of our CoG) and its footprint overlaps
/// our corridor |y| <= corridor_half_width across our heading; NaN otherwise [m]. Negative only
/// when the footprints overlap.
double bumperGapAhead(const State& z, const TruckBody& b, const Rect& other,
                      double corridor_half_width) noexcept;

/// Checks every plant step against every other vehicle's true position (their scripts).
class SafetyMonitor {
 public:
  /// corridor_half_width: half our width plus the controller's side clearance [m].
  SafetyMonitor(const TruckBody& body, double corridor_half_width,
                const std::vector<ScriptedVehicle>& vehicles);
  /// One plant step at time t_s with the true state z; true when a footprint overlaps ours.
  bool observe(double t_s, const State& z) noexcept;
  bool collided() const noexcept { return collisions_ > 0; }
  /// Fills collisions, first_collision_s, min_bumper_gap_m, min_time_to_collision_s,
  /// min_speed_mps.
  void fill(RunMetrics& m) const noexcept;

 private:
  TruckBody body_;
  double corridor_half_width_;
  const std::vector<ScriptedVehicle>& vehicles_;
  int collisions_ = 0;
  double first_collision_s_ = NAN;
  double min_gap_m_ = NAN, min_ttc_s_ = NAN, min_speed_mps_ = NAN;
};

}  // namespace truckmpc::sim::detail
