// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The `randomize` section of a scenario file (docs/scenarios.md, docs/montecarlo.md): the
/// ranges from which `truckmpc montecarlo` draws, per run, a lead vehicle (initial gap and
/// speed), its braking events and an optional cut-in. A plain aggregate: the loader validates
/// every field (file and dotted field name in the message); the draws are in
/// truckmpc/experiments/traffic_draw.hpp.

namespace truckmpc::io {

/// A closed interval [lo, hi] of a drawn quantity (lo == hi: a fixed value).
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

/// A closed interval of integers [lo, hi].
struct IntRange {
  int lo = 0;
  int hi = 0;
};

/// The lead vehicle: in our lane ahead of the truck from t = 0.
struct LeadRandomization {
  Range gap_m{25.0, 60.0};     ///< initial gap, our front bumper to its rear [m]
  Range speed_mps{5.0, 20.0};  ///< initial (and cruise) speed [m/s]
  double width_m = 2.55;       ///< W_P [m]
  double length_m = 4.5;       ///< bumper to bumper [m]
};

/// The lead's braking events (each optionally followed by a return to its initial speed).
struct BrakeRandomization {
  IntRange count{0, 0};  ///< number of braking events [-]
  Range t_s{2.0,
            25.0};  ///< drawn start time; an event starts no earlier than the last one ended [s]
  Range decel_mps2{0.5, 4.0};  ///< deceleration magnitude [m/s^2]
  /// Target speed as a fraction of the lead's speed when the event starts; 0 = to standstill [-].
  Range to_speed_fraction{0.0, 1.0};
  /// Resume: after holding the target speed for resume_after_s, accelerate back to the initial
  /// speed at resume_accel_mps2. Off when resume is false.
  bool resume = false;
  Range resume_after_s{1.0, 5.0};     ///< [s]
  Range resume_accel_mps2{0.5, 1.5};  ///< [m/s^2]
};

/// A vehicle from the adjacent lane that changes into ours between the truck and the lead.
struct CutInRandomization {
  double probability = 0.0;  ///< chance that a run has a cut-in [-]
  Range t_s{5.0, 25.0};      ///< start of its lane change [s]
  /// Gap from our front bumper to its rear when it enters our lane (when the safe-distance rule
  /// starts to apply to it), with the truck assumed at its reference position [m].
  Range gap_m{10.0, 40.0};
  /// Its (constant) speed minus the truck's reference speed at that moment [m/s].
  Range relative_speed_mps{-3.0, 2.0};
  Range duration_s{3.0, 6.0};  ///< duration of its lane change [s]
  double lane_offset_m = 3.5;  ///< its lane's offset from ours, positive to the left [m]
  double width_m = 2.55;       ///< W_P [m]
  double length_m = 4.5;       ///< bumper to bumper [m]
  /// Safe-distance violations within this time after it enters our lane are counted as caused
  /// by the cut-in [s].
  double settling_s = 5.0;
};

/// The whole `randomize` section.
struct TrafficRandomization {
  /// Draw only physically avoidable scenes (docs/montecarlo.md); a draw that is not is redrawn.
  bool avoidable_only = true;
  int max_attempts = 1000;  ///< draws per run before giving up (an error) [-]
  LeadRandomization lead;
  BrakeRandomization brake;
  CutInRandomization cut_in;
};

}  // namespace truckmpc::io
