// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// Randomized traffic (docs/montecarlo.md): the seeded draw of one run's lead vehicle, braking
/// events and cut-in from a scenario's `randomize` ranges, the physical-avoidability rule that
/// filters the draws, and the scripted vehicles built from a draw.
///
/// Reproducibility: run i of a batch seeded S draws from std::mt19937_64 seeded with
/// runSeed(S, i) (a counter-based derivation: no stream is shared between runs), through the
/// portable transforms of class Draws (never std::uniform_real_distribution, whose output differs
/// between standard libraries). The same (scenario, S, i) gives the same draw on every platform.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "truckmpc/io/scenario_file.hpp"
#include "truckmpc/io/traffic_randomization.hpp"
#include "truckmpc/sim/simulator.hpp"

namespace truckmpc::experiments {

/// SplitMix64 (Steele, Lea & Flood 2014, as in java.util.SplittableRandom): the finaliser
/// applied to x + 0x9E3779B97F4A7C15; a bijection of 64-bit words with full avalanche.
std::uint64_t splitMix64(std::uint64_t x) noexcept;

/// The seed of run `index` of a batch seeded `seed`: splitMix64(splitMix64(seed) + index).
std::uint64_t runSeed(std::uint64_t seed, std::uint64_t index) noexcept;

/// Portable draws from std::mt19937_64 (whose output sequence the C++ standard fixes).
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  /// Uniform in [0, 1) from the top 53 bits of one output: (x >> 11) 2^-53.
  double uniform01();
  /// lo + (hi - lo) u; exactly lo when lo == hi.
  double uniform(const io::Range& r);
  /// An integer in [lo, hi]: lo + floor(u (hi - lo + 1)).
  int integer(const io::IntRange& r);
  /// true with probability p (u < p).
  bool bernoulli(double p);

 private:
  std::mt19937_64 rng_;
};

/// One braking event of the lead as it will happen (times after sequencing).
struct BrakeEvent {
  double drawn_t_s = 0.0;   ///< drawn start time [s]
  double t_s = 0.0;         ///< actual start: the drawn time, or the end of the event before [s]
  double decel_mps2 = 0.0;  ///< [m/s^2]
  double from_speed_mps = 0.0;     ///< the lead's speed when it starts [m/s]
  double to_speed_mps = 0.0;       ///< target speed [m/s]
  double resume_t_s = -1.0;        ///< start of the return to the initial speed; < 0: none [s]
  double resume_accel_mps2 = 0.0;  ///< [m/s^2]
};

/// The cut-in of one run.
struct CutInEvent {
  bool present = false;
  double t_s = 0.0;                 ///< start of its lane change [s]
  double duration_s = 0.0;          ///< [s]
  double enter_t_s = 0.0;           ///< when the safe-distance rule starts to apply to it [s]
  double gap_m = 0.0;               ///< gap to it then, truck at its reference position [m]
  double relative_speed_mps = 0.0;  ///< its speed minus the truck's reference speed then [m/s]
  double speed_mps = 0.0;           ///< its constant speed [m/s]
};

/// The draw of one run.
struct TrafficDraw {
  double lead_gap_m = 0.0;      ///< initial gap, our front bumper to its rear [m]
  double lead_speed_mps = 0.0;  ///< [m/s]
  std::vector<BrakeEvent> brakes;
  CutInEvent cut_in;
  int rejected_unavoidable = 0;  ///< draws rejected before this one: not avoidable [-]
  int rejected_inconsistent =
      0;  ///< rejected: the cut-in runs into the lead, or drives backwards [-]
};

/// What the avoidability rule assumes of the truck (docs/montecarlo.md).
struct TruckEnvelope {
  double emergency_decel_mps2 = 4.0;   ///< a_e: controller.emergency_decel_mps2 [m/s^2]
  double reaction_s = 0.05;            ///< one control period T_s [s]
  double standstill_distance_m = 5.0;  ///< r_safe [m]
  double min_distance_m = 20.0;        ///< d_min [m]
  double headway_s = 1.0;              ///< h_safe [s]
  double front_bumper_m = 0.0;  ///< our front bumper ahead of the CoG (0: no length given) [m]
};
/// The envelope of a scenario run (its controller settings and vehicle).
TruckEnvelope truckEnvelope(const io::ScenarioRun& run);

/// The safe distance d_safe = max(d_min, h_safe v + r_safe) (thesis eq. 3.29) [m].
double safeDistance(double v_mps, const TruckEnvelope& e) noexcept;

/// The gap a truck at v needs behind a vehicle at v_P to avoid it when that vehicle brakes as
/// hard as a_e or less: r_safe + v T_s + max(0, v^2 - v_P^2) / (2 a_e) [m] (docs/montecarlo.md).
double avoidanceGap(double v_mps, double v_other_mps, const TruckEnvelope& e) noexcept;

/// Why a draw is rejected.
enum class DrawVerdict {
  kAccepted,
  kUnavoidable,   ///< a rule of docs/montecarlo.md fails (only with avoidable_only)
  kInconsistent,  ///< the cut-in vehicle comes within r_safe of the lead, or has a speed < 0
};

/// Checks a draw against the avoidability rule and the consistency of the scripted vehicles;
/// `why` receives a short reason when it is rejected. Requires run.randomize.
DrawVerdict checkDraw(const TrafficDraw& draw, const io::ScenarioRun& run,
                      std::string* why = nullptr);

/// Draws run `index` of a batch seeded `seed`: redraws (from the same stream) until checkDraw
/// accepts, at most randomize.max_attempts times; throws std::invalid_argument naming the field
/// `randomize`, the index and the last reason when none is accepted (the caller prefixes the
/// file). Requires run.randomize.
TrafficDraw drawTraffic(const io::ScenarioRun& run, std::uint64_t seed, std::uint64_t index);

/// The scripted vehicles of a draw: the lead, and the cut-in vehicle when present.
std::vector<sim::ScriptedVehicle> drawnVehicles(const TrafficDraw& draw,
                                                const io::ScenarioRun& run);

}  // namespace truckmpc::experiments
