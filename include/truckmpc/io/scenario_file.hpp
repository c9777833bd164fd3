// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Scenario files (scenarios/*.yaml): a road, a speed profile, the plant(s), the controller's
/// settings, other vehicles, noise, start offset, duration and seed; optional `variants` that
/// override any of these. The schema is documented in docs/scenarios.md. Loading is strict: an
/// unknown key, a wrong type or an out-of-range value throws std::invalid_argument naming the
/// file and the field.

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "truckmpc/io/traffic_randomization.hpp"
#include "truckmpc/reference/lane_fit.hpp"
#include "truckmpc/reference/path.hpp"
#include "truckmpc/reference/trajectory.hpp"
#include "truckmpc/sim/simulator.hpp"
#include "truckmpc/vehicle/vehicle_params.hpp"

namespace truckmpc::io {

/// The lane width assumed where a road gives none (straight, turn and CSV roads): a motorway
/// lane [m].
inline constexpr double kDefaultLaneWidthM = 3.5;

/// One fully-resolved run of a scenario file (one variant, one plant).
struct ScenarioRun {
  std::string scenario;   ///< the file's `name`
  std::string variant;    ///< the variant's `name`, empty for a file without variants
  std::string road_type;  ///< straight, lane_change, turn, csv or opendrive
  std::string road_note;  ///< for csv / opendrive roads: the source, the fit used and its
                          ///< residual to the map
  /// Map roads (csv, opendrive): one line per undrivable section (and unsolved fit windows),
  /// printed by the application when it loads the file, and listed in summary.json.
  std::vector<std::string> road_warnings;
  /// Map roads: the map's lane (centre as given, edges where known), else null. The lane error
  /// (summary.json lane_error_*) is measured against its centre (spec.map_centre).
  std::shared_ptr<const reference::MapLane> map_lane;
  /// Map roads: reference-to-map distance of the fitted reference, mean and max over the whole
  /// reference and max outside undrivable sections [m]; NaN for other roads.
  double fit_deviation_mean_m = NAN, fit_deviation_max_m = NAN, fit_deviation_max_drivable_m = NAN;
  int fit_undrivable_sections = 0;  ///< map sections the truck cannot follow within tolerance
  vehicle::VehicleParams vehicle;
  reference::Path path;  ///< the reference path of the road
  /// The Bezier control points of a lane change or turn (thesis figures 4.2, 4.4), else empty.
  std::vector<Eigen::Vector2d> control_points;
  /// The driven lane's width: a lane change's lane_width_m, else kDefaultLaneWidthM (roads
  /// whose lane is not mapped) [m].
  double lane_width_m = kDefaultLaneWidthM;
  /// An OpenDRIVE road's lane edges as mapped (left and right, seen driving; the lane widths of
  /// the map), one point per lane sample; empty for other roads [m].
  std::vector<Eigen::Vector2d> lane_left_xy, lane_right_xy;
  reference::Trajectory trajectory;
  sim::RunSpec spec;  ///< spec.name = scenario[/variant]/plant
  /// The `randomize` section (truckmpc montecarlo), when the file has one; `spec.vehicles` holds
  /// only the file's own `vehicles`, the drawn ones are added per run.
  std::optional<TrafficRandomization> randomize;
};

/// A scenario file: its runs (variants x plants).
struct ScenarioFile {
  std::string name;
  std::string description;
  std::string path;
  std::vector<ScenarioRun> runs;
};

/// Options applied on top of the file (from the command line).
struct ScenarioOverrides {
  std::vector<sim::PlantKind> plants;  ///< empty: the file's `plants`
  int horizon = 0;                     ///< 0: the file's
  long long seed = -1;                 ///< < 0: the file's
  std::string variant;                 ///< empty: every variant
  /// Non-empty: this vehicle file (a path, or a shipped file such as
  /// "vehicles/generic_4x2_rigid_truck.yaml") replaces the scenario's `vehicle`.
  std::string vehicle_file;
  /// Put before every run's name (spec.name), e.g. "realistic/" [-].
  std::string name_prefix;
  /// Values set on top of the file and of its variant (a sweep's parameters), each a dotted key
  /// and a YAML value: {"controller.horizon", "20"}. A key through a list takes an index
  /// ("vehicles.0.speed_mps"). The result is read and checked like the file itself, so an unknown
  /// key or a bad value throws naming the field.
  std::vector<std::pair<std::string, std::string>> set;
};

/// Loads, validates and resolves a scenario file (builds every trajectory).
ScenarioFile loadScenarioFile(const std::string& path, const ScenarioOverrides& overrides = {});

}  // namespace truckmpc::io
