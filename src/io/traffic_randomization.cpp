// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The `randomize` section of a scenario file (docs/scenarios.md, docs/montecarlo.md).
#include "io/detail/traffic_randomization.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace truckmpc::io::detail {

namespace {

using truckmpc::detail::YamlMap;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string fmt(const Range& r) {
  char b[64];
  std::snprintf(b, sizeof b, "[%g, %g]", r.lo, r.hi);
  return b;
}

// An interval [lo, hi] given as a list of two numbers within [min, max] (lo == hi: a fixed
// value); `fallback` when absent.
Range range(YamlMap& m, const std::string& key, double min, double max, const Range& fallback) {
  if (!m.has(key)) {
    m.touch(key);
    return fallback;
  }
  const std::vector<double> v = m.numbers(key, min, max, 2);
  if (v.size() != 2) {
    m.fail(key,
           "must be a list of two numbers [lo, hi] within [" + fmt(min) + ", " + fmt(max) + "]");
  }
  const Range r{v[0], v[1]};
  if (r.lo > r.hi) m.fail(key, "= " + fmt(r) + " is not allowed; allowed: [lo, hi] with lo <= hi");
  return r;
}

IntRange intRange(YamlMap& m, const std::string& key, int min, int max, const IntRange& fallback) {
  const Range r = range(m, key, min, max, Range{double(fallback.lo), double(fallback.hi)});
  if (r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi)) {
    m.fail(key, "= " + fmt(r) + " is not allowed; allowed: two integers [lo, hi] within [" +
                    std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return {static_cast<int>(r.lo), static_cast<int>(r.hi)};
}

// A time range must end within the run.
void checkWithinRun(YamlMap& m, const std::string& key, const Range& r, double duration_s) {
  if (r.hi > duration_s) {
    m.fail(key, "= " + fmt(r) + " ends after duration_s = " + fmt(duration_s) +
                    "; allowed: within [0, duration_s]");
  }
}

LeadRandomization readLead(YamlMap& m) {
  LeadRandomization l;
  l.gap_m = range(m, "gap_m", 0.1, 1000.0, l.gap_m);
  l.speed_mps = range(m, "speed_mps", 0.0, 60.0, l.speed_mps);
  l.width_m = m.number("width_m", 0.5, 4.0, l.width_m);
  l.length_m = m.number("length_m", 0.0, 30.0, l.length_m);
  m.finish();
  return l;
}

BrakeRandomization readBrake(YamlMap& m, double duration_s) {
  BrakeRandomization b;
  b.count = intRange(m, "count", 0, 10, b.count);
  b.t_s = range(m, "t_s", 0.0, 3600.0, b.t_s);
  checkWithinRun(m, "t_s", b.t_s, duration_s);
  b.decel_mps2 = range(m, "decel_mps2", 0.01, 10.0, b.decel_mps2);
  b.to_speed_fraction = range(m, "to_speed_fraction", 0.0, 1.0, b.to_speed_fraction);
  if (auto r = m.optionalMap("resume")) {
    b.resume = true;
    b.resume_after_s = range(*r, "after_s", 0.0, 3600.0, b.resume_after_s);
    b.resume_accel_mps2 = range(*r, "accel_mps2", 0.01, 10.0, b.resume_accel_mps2);
    r->finish();
  }
  m.finish();
  return b;
}

CutInRandomization readCutIn(YamlMap& m, const ScenarioRun& base) {
  CutInRandomization c;
  const double duration_s = base.spec.duration_s;
  c.probability = m.number("probability", 0.0, 1.0);
  c.t_s = range(m, "t_s", 0.0, 3600.0, c.t_s);
  checkWithinRun(m, "t_s", c.t_s, duration_s);
  c.gap_m = range(m, "gap_m", 0.1, 1000.0, c.gap_m);
  c.relative_speed_mps = range(m, "relative_speed_mps", -60.0, 60.0, c.relative_speed_mps);
  c.duration_s = range(m, "duration_s", 0.5, 60.0, c.duration_s);
  c.width_m = m.number("width_m", 0.5, 4.0, c.width_m);
  c.length_m = m.number("length_m", 0.0, 30.0, c.length_m);
  c.lane_offset_m = m.number("lane_offset_m", -20.0, 20.0, c.lane_offset_m);
  // It must start outside the band in which the safe-distance rule applies (eq. 3.30).
  const double band = 0.5 * c.width_m + 0.5 * base.vehicle.chassis.width_m +
                      base.spec.controller.lateral_clearance_m;
  if (std::abs(c.lane_offset_m) <= band) {
    m.fail("lane_offset_m", "= " + fmt(c.lane_offset_m) +
                                " starts in our lane; allowed: |lane_offset_m| > " + fmt(band) +
                                " (half both widths + controller.lateral_clearance_m)");
  }
  c.settling_s = m.number("settling_s", 0.0, 3600.0, c.settling_s);
  m.finish();
  return c;
}

}  // namespace

TrafficRandomization readTrafficRandomization(YamlMap& m, const ScenarioRun& base) {
  if (base.road_type != "straight") {
    throw std::invalid_argument(m.file() + ": field '" + m.path() +
                                "' needs road.type: straight (the drawn vehicles drive straight "
                                "along +X); got '" +
                                base.road_type + "'");
  }
  TrafficRandomization t;
  t.avoidable_only = m.boolean("avoidable_only", t.avoidable_only);
  t.max_attempts = static_cast<int>(m.integer("max_attempts", 1, 1000000, t.max_attempts));
  {
    YamlMap lead = m.map("lead");
    t.lead = readLead(lead);
  }
  if (auto b = m.optionalMap("brake")) t.brake = readBrake(*b, base.spec.duration_s);
  if (auto c = m.optionalMap("cut_in")) t.cut_in = readCutIn(*c, base);
  m.finish();
  return t;
}

}  // namespace truckmpc::io::detail
