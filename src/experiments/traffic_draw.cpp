// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Randomized traffic: seeded draws, the avoidability rule, the scripted vehicles of a draw
// (docs/montecarlo.md).
#include "truckmpc/experiments/traffic_draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "truckmpc/common/types.hpp"

namespace truckmpc::experiments {

namespace {

// A scripted vehicle's position is the centre of its footprint (length_m x width_m): every gap
// of the draws is bumper to bumper.
double rearBehindReference(const sim::ScriptedVehicle& v) {
  return 0.5 * v.length_m;
}
double frontAheadOfReference(const sim::ScriptedVehicle& v) {
  return 0.5 * v.length_m;
}

// The truck as the rule assumes it: on its time-indexed reference (never ahead of it), linear
// between the samples. The road is straight along +X (the loader checks).
struct ReferencePoint {
  double x_m = 0.0, y_m = 0.0, v_mps = 0.0;
};
ReferencePoint referenceAt(const reference::Trajectory& ref, double t_s) {
  const int n = ref.size();
  const int last = std::max(0, n - 2);
  const double k = std::clamp(t_s / ref.dt_s, 0.0, static_cast<double>(std::max(0, n - 1)));
  const int i = std::min(static_cast<int>(k), last);
  const int j = std::min(i + 1, n - 1);
  const double w = k - i;
  ReferencePoint p;
  p.x_m = (1.0 - w) * ref.z[i][kX] + w * ref.z[j][kX];
  p.y_m = (1.0 - w) * ref.z[i][kY] + w * ref.z[j][kY];
  p.v_mps = (1.0 - w) * ref.z[i][kVx] + w * ref.z[j][kVx];
  return p;
}

// When a vehicle changing lanes by -offset over duration (cosine profile, sim::poseAt) enters
// the band |y| < band: the fraction x of the duration with 1 - (1 - cos(pi x)) / 2 = band /
// |offset|.
double enterFraction(double lane_offset_m, double band_m) {
  const double sigma = 1.0 - band_m / std::abs(lane_offset_m);
  return std::acos(1.0 - 2.0 * sigma) / kPi;
}

// The lead's braking events in time order, each starting no earlier than the last one ended
// (the order sim::poseAt applies speed changes in).
void sequenceBrakes(std::vector<BrakeEvent>& brakes, double v0) {
  std::stable_sort(brakes.begin(), brakes.end(), [](const BrakeEvent& a, const BrakeEvent& b) {
    return a.drawn_t_s < b.drawn_t_s;
  });
  double v = v0, end = 0.0;
  for (auto& b : brakes) {
    b.t_s = std::max(b.drawn_t_s, end);
    b.from_speed_mps = v;
    b.to_speed_mps *= v;  // drawn as a fraction
    end = b.t_s + (b.from_speed_mps - b.to_speed_mps) / b.decel_mps2;
    if (b.resume_t_s >= 0.0) {
      b.resume_t_s += end;  // drawn as the hold time
      end = b.resume_t_s + (v0 - b.to_speed_mps) / b.resume_accel_mps2;
      v = v0;
    } else {
      v = b.to_speed_mps;
    }
  }
}

// One draw from the ranges, in a fixed order: lead gap, lead speed, brake count, per brake (t,
// deceleration, fraction[, hold, acceleration]), cut-in (whether, t, duration, gap, relative
// speed).
TrafficDraw drawOnce(Draws& d, const io::TrafficRandomization& r, const io::ScenarioRun& run) {
  TrafficDraw out;
  out.lead_gap_m = d.uniform(r.lead.gap_m);
  out.lead_speed_mps = d.uniform(r.lead.speed_mps);
  const int n = d.integer(r.brake.count);
  for (int i = 0; i < n; ++i) {
    BrakeEvent b;
    b.drawn_t_s = d.uniform(r.brake.t_s);
    b.decel_mps2 = d.uniform(r.brake.decel_mps2);
    b.to_speed_mps = d.uniform(r.brake.to_speed_fraction);
    if (r.brake.resume) {
      b.resume_t_s = d.uniform(r.brake.resume_after_s);
      b.resume_accel_mps2 = d.uniform(r.brake.resume_accel_mps2);
    }
    out.brakes.push_back(b);
  }
  sequenceBrakes(out.brakes, out.lead_speed_mps);
  const auto& c = r.cut_in;
  CutInEvent& e = out.cut_in;
  e.present = d.bernoulli(c.probability);
  if (e.present) {
    e.t_s = d.uniform(c.t_s);
    e.duration_s = d.uniform(c.duration_s);
    e.gap_m = d.uniform(c.gap_m);
    e.relative_speed_mps = d.uniform(c.relative_speed_mps);
    const double band = 0.5 * c.width_m + 0.5 * run.vehicle.chassis.width_m +
                        run.spec.controller.lateral_clearance_m;
    e.enter_t_s = e.t_s + enterFraction(c.lane_offset_m, band) * e.duration_s;
    e.speed_mps = referenceAt(run.trajectory, e.enter_t_s).v_mps + e.relative_speed_mps;
  }
  return out;
}

std::string fmt(const char* f, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// The cut-in vehicle, once in our lane, never within r_safe of the lead (scripted vehicles do
// not see each other). Checked on the control grid from its entry to the end of the run.
bool cutInClearOfLead(const std::vector<sim::ScriptedVehicle>& v, const TrafficDraw& d,
                      const io::ScenarioRun& run, std::string* why) {
  const sim::ScriptedVehicle& lead = v[0];
  const sim::ScriptedVehicle& cut = v[1];
  const double r = run.spec.controller.standstill_distance_m;
  const double dt = run.spec.controller.dt_s;
  int order = 0;  // +1: the cut-in is behind the lead, -1: ahead of it
  for (double t = d.cut_in.enter_t_s; t <= run.spec.duration_s + 1e-9; t += dt) {
    const double xl = sim::poseAt(lead, t).x_m, xc = sim::poseAt(cut, t).x_m;
    const double behind = (xl - rearBehindReference(lead)) - (xc + frontAheadOfReference(cut));
    const double ahead = (xc - rearBehindReference(cut)) - (xl + frontAheadOfReference(lead));
    if (order == 0) order = behind >= ahead ? 1 : -1;
    const double clearance = order > 0 ? behind : ahead;
    if (clearance < r) {
      if (why)
        *why =
            fmt("the cut-in vehicle comes within %.2f m of the lead at t = %.2f s", clearance, t);
      return false;
    }
  }
  return true;
}

}  // namespace

std::uint64_t splitMix64(std::uint64_t x) noexcept {
  std::uint64_t z = x + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t runSeed(std::uint64_t seed, std::uint64_t index) noexcept {
  return splitMix64(splitMix64(seed) + index);
}

double Draws::uniform01() {
  return static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

double Draws::uniform(const io::Range& r) {
  const double u = uniform01();
  return r.lo == r.hi ? r.lo : r.lo + (r.hi - r.lo) * u;
}

int Draws::integer(const io::IntRange& r) {
  const double u = uniform01();
  return r.lo + static_cast<int>(std::floor(u * (r.hi - r.lo + 1)));
}

bool Draws::bernoulli(double p) {
  return uniform01() < p;
}

TruckEnvelope truckEnvelope(const io::ScenarioRun& run) {
  const auto& c = run.spec.controller;
  const auto& ch = run.vehicle.chassis;
  TruckEnvelope e;
  e.emergency_decel_mps2 = c.emergency_decel_mps2;
  e.reaction_s = c.dt_s;
  e.standstill_distance_m = c.standstill_distance_m;
  e.min_distance_m = c.min_distance_m;
  e.headway_s = c.headway_s;
  // MpcSettings::gap_between_bumpers: l_f + front overhang, the CoG when no length is given.
  e.front_bumper_m = ch.length_m > 0.0 ? ch.lf_m + ch.front_overhang_m : 0.0;
  return e;
}

double safeDistance(double v, const TruckEnvelope& e) noexcept {
  return std::max(e.min_distance_m, e.headway_s * v + e.standstill_distance_m);
}

double avoidanceGap(double v, double v_other, const TruckEnvelope& e) noexcept {
  const double braking = std::max(0.0, v * v - v_other * v_other) / (2.0 * e.emergency_decel_mps2);
  return e.standstill_distance_m + v * e.reaction_s + braking;
}

DrawVerdict checkDraw(const TrafficDraw& d, const io::ScenarioRun& run, std::string* why) {
  const io::TrafficRandomization& r = *run.randomize;
  if (d.cut_in.present && d.cut_in.speed_mps < 0.0) {
    if (why)
      *why = fmt("the cut-in's speed %.2f m/s is negative (%.2f m/s relative)", d.cut_in.speed_mps,
                 d.cut_in.relative_speed_mps);
    return DrawVerdict::kInconsistent;
  }
  if (d.cut_in.present && !cutInClearOfLead(drawnVehicles(d, run), d, run, why)) {
    return DrawVerdict::kInconsistent;
  }
  if (!r.avoidable_only) return DrawVerdict::kAccepted;
  const TruckEnvelope e = truckEnvelope(run);
  for (const auto& b : d.brakes) {
    if (b.decel_mps2 > e.emergency_decel_mps2) {
      if (why)
        *why = fmt("a braking at %.2f m/s^2 exceeds the truck's %.2f m/s^2", b.decel_mps2,
                   e.emergency_decel_mps2);
      return DrawVerdict::kUnavoidable;
    }
  }
  const double v0 = referenceAt(run.trajectory, 0.0).v_mps;
  const double need0 = std::max(safeDistance(v0, e), avoidanceGap(v0, d.lead_speed_mps, e));
  if (d.lead_gap_m < need0) {
    if (why) *why = fmt("the initial gap %.2f m is below the %.2f m needed", d.lead_gap_m, need0);
    return DrawVerdict::kUnavoidable;
  }
  if (d.cut_in.present) {
    const double v = referenceAt(run.trajectory, d.cut_in.enter_t_s).v_mps;
    const double need = avoidanceGap(v, d.cut_in.speed_mps, e);
    if (d.cut_in.gap_m < need) {
      if (why)
        *why = fmt("the cut-in's gap %.2f m is below the %.2f m needed", d.cut_in.gap_m, need);
      return DrawVerdict::kUnavoidable;
    }
  }
  return DrawVerdict::kAccepted;
}

TrafficDraw drawTraffic(const io::ScenarioRun& run, std::uint64_t seed, std::uint64_t index) {
  if (!run.randomize) {
    throw std::invalid_argument("scenario '" + run.scenario + "' has no randomize section");
  }
  const io::TrafficRandomization& r = *run.randomize;
  Draws draws(runSeed(seed, index));
  int unavoidable = 0, inconsistent = 0;
  std::string why;
  for (int attempt = 0; attempt < r.max_attempts; ++attempt) {
    TrafficDraw d = drawOnce(draws, r, run);
    const DrawVerdict v = checkDraw(d, run, &why);
    if (v == DrawVerdict::kAccepted) {
      d.rejected_unavoidable = unavoidable;
      d.rejected_inconsistent = inconsistent;
      return d;
    }
    ++(v == DrawVerdict::kUnavoidable ? unavoidable : inconsistent);
  }
  throw std::invalid_argument(
      "field 'randomize': no acceptable draw in " + std::to_string(r.max_attempts) +
      " attempts for run " + std::to_string(index) + " (seed " + std::to_string(seed) +
      "; last: " + why +
      "); allowed: ranges that admit avoidable draws (widen them, raise randomize.max_attempts "
      "or set avoidable_only: false)");
}

std::vector<sim::ScriptedVehicle> drawnVehicles(const TrafficDraw& d, const io::ScenarioRun& run) {
  const io::TrafficRandomization& r = *run.randomize;
  const TruckEnvelope e = truckEnvelope(run);
  const ReferencePoint start = referenceAt(run.trajectory, 0.0);
  std::vector<sim::ScriptedVehicle> out;
  sim::ScriptedVehicle lead;
  lead.name = "lead";
  lead.width_m = r.lead.width_m;
  lead.length_m = r.lead.length_m;
  lead.x_m = start.x_m + e.front_bumper_m + d.lead_gap_m + rearBehindReference(lead);
  lead.y_m = start.y_m;
  lead.speed_mps = d.lead_speed_mps;
  for (const auto& b : d.brakes) {
    lead.speed_changes.push_back({b.t_s, b.to_speed_mps, b.decel_mps2});
    if (b.resume_t_s >= 0.0) {
      lead.speed_changes.push_back({b.resume_t_s, d.lead_speed_mps, b.resume_accel_mps2});
    }
  }
  out.push_back(lead);
  if (d.cut_in.present) {
    const CutInEvent& c = d.cut_in;
    sim::ScriptedVehicle cut;
    cut.name = "cut_in";
    cut.width_m = r.cut_in.width_m;
    cut.length_m = r.cut_in.length_m;
    const double x_enter = referenceAt(run.trajectory, c.enter_t_s).x_m + e.front_bumper_m +
                           c.gap_m + rearBehindReference(cut);
    cut.x_m = x_enter - c.speed_mps * c.enter_t_s;
    cut.y_m = start.y_m + r.cut_in.lane_offset_m;
    cut.speed_mps = c.speed_mps;
    cut.lane_shifts.push_back({c.t_s, -r.cut_in.lane_offset_m, c.duration_s});
    out.push_back(cut);
  }
  return out;
}

}  // namespace truckmpc::experiments
