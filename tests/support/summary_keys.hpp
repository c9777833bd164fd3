// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once
// The keys issue 6 requires in every summary.json, checked in one place.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace truckmpc::testing {

inline void expectSummaryKeys(const nlohmann::json& j) {
  for (const char* k : {"lateral_error_mean_m",
                        "lateral_error_max_m",
                        "longitudinal_error_mean_m",
                        "longitudinal_error_max_m",
                        "manoeuvre",
                        "speed_error_max_mps",
                        "max_lateral_accel_mps2",
                        "max_abs_long_accel_mps2",
                        "max_jerk_mps3",
                        "min_gap_m",
                        "min_gap_margin_m",
                        "safe_distance_violations",
                        "time_to_trajectory_s",
                        "qp_failures",
                        "fallback_steps",
                        "scenario",
                        "plant",
                        "seed",
                        "parameters",
                        "end",
                        "collisions",
                        "first_collision_s",
                        "min_bumper_gap_m",
                        "min_time_to_collision_s",
                        "emergency_braking_s",
                        "min_speed_mps"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  // The wall-clock figures live in timing.json, so that summary.json is deterministic.
  for (const char* k : {"controller_step_us", "sim_wall_time_s", "real_time_factor"})
    EXPECT_FALSE(j.contains(k)) << k;
}

// The keys of timing.json (the wall-clock figures of a run, apart from summary.json).
inline void expectTimingKeys(const nlohmann::json& j) {
  for (const char* k : {"run", "controller_step_us", "sim_wall_time_s", "real_time_factor"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"mean", "median", "p99", "max"})
    EXPECT_TRUE(j["controller_step_us"].contains(k)) << k;
}

}  // namespace truckmpc::testing
