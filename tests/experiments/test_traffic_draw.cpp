// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// Randomized traffic: the portable generator against the published sequences, the draws within
// their ranges, the avoidability rule against hand-computed stopping distances, and the drawn
// vehicles' geometry against sim::poseAt.

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "support/temp_dir.hpp"
#include "truckmpc/experiments/traffic_draw.hpp"
#include "truckmpc/io/scenario_file.hpp"

namespace truckmpc::experiments {
namespace {

using truckmpc::testing::TempDir;

const std::string kShipped =
    std::string(TRUCKMPC_SOURCE_DIR) + "/scenarios/randomized_traffic.yaml";

io::ScenarioRun shipped() {
  io::ScenarioOverrides ov;
  ov.plants = {sim::PlantKind::kFourWheel};
  return io::loadScenarioFile(kShipped, ov).runs.front();
}

// A hand-computable scene: 20 m/s, a_e = 1 m/s^2, T_s = 0.05 s, r_safe = 5 m, d_min = 20 m,
// h_safe = 1 s, the thesis truck (no length: its front bumper is its CoG), widths 2.55 m and
// y_safe = 0.5 m, so a cut-in from 3.5 m enters the band |y| < 3.05 m.
const char* const kHand = R"(name: hand
plants: [bicycle]
duration_s: 30
road: {type: straight, length_m: 1500}
speed: {profile: constant, speed_mps: 20}
controller: {emergency_decel_mps2: 1.0, standstill_distance_m: 5, min_distance_m: 20, headway_s: 1}
randomize:
  lead: {gap_m: [30, 60], speed_mps: [15, 20]}
  brake: {count: [0, 2], t_s: [2, 20], decel_mps2: [0.2, 1.0], to_speed_fraction: [0, 0.5]}
  cut_in: {probability: 0.5, t_s: [5, 20], gap_m: [80, 100], relative_speed_mps: [-1, 1], duration_s: [3, 5]}
)";

io::ScenarioRun hand(const TempDir& dir, const std::string& text = kHand) {
  return io::loadScenarioFile(dir.write("hand.yaml", text)).runs.front();
}

// A draw with the lead 200 m ahead at 20 m/s (it drives away from any cut-in) and no events.
TrafficDraw farLead() {
  TrafficDraw d;
  d.lead_gap_m = 200.0;
  d.lead_speed_mps = 20.0;
  return d;
}

TEST(SplitMix64, MatchesThePublishedFirstOutput) {
  // SplitMix64 seeded 0: its first output (Vigna's reference splitmix64.c).
  EXPECT_EQ(splitMix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(runSeed(5, 7), splitMix64(splitMix64(5) + 7));
}

TEST(RunSeed, DistinctAcrossSeedsAndIndices) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 20; ++s)
    for (std::uint64_t i = 0; i < 200; ++i) seen.insert(runSeed(s, i));
  EXPECT_EQ(seen.size(), 20u * 200u);
}

TEST(Draws, UniformComesFromTheStandardsMt19937_64) {
  // [rand.predef]: the default-seeded (5489) mt19937_64's first output is 14514284786278117030.
  Draws d(5489);
  EXPECT_EQ(d.uniform01(), static_cast<double>(14514284786278117030ull >> 11) * 0x1.0p-53);
}

TEST(Draws, StayInTheirRanges) {
  Draws d(42);
  const io::Range r{-2.5, 7.0};
  const io::IntRange ir{0, 3};
  std::set<int> ints;
  int hits = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double u = d.uniform01();
    EXPECT_TRUE(u >= 0.0 && u < 1.0);
    const double x = d.uniform(r);
    EXPECT_TRUE(x >= r.lo && x <= r.hi) << x;
    const int i = d.integer(ir);
    EXPECT_TRUE(i >= ir.lo && i <= ir.hi) << i;
    ints.insert(i);
    hits += d.bernoulli(0.3);
  }
  EXPECT_EQ(ints.size(), 4u);
  // Binomial(n, 0.3): 4 standard deviations.
  EXPECT_NEAR(hits, 0.3 * n, 4.0 * std::sqrt(n * 0.3 * 0.7));
  EXPECT_EQ(d.uniform({3.0, 3.0}), 3.0);
}

TEST(DrawTraffic, ShippedDrawsStayInTheirRangesAndAreAvoidable) {
  const io::ScenarioRun run = shipped();
  const auto& r = *run.randomize;
  const TruckEnvelope e = truckEnvelope(run);
  int cut_ins = 0;
  for (std::uint64_t i = 0; i < 200; ++i) {
    SCOPED_TRACE(i);
    const TrafficDraw d = drawTraffic(run, 1, i);
    EXPECT_EQ(checkDraw(d, run), DrawVerdict::kAccepted);
    EXPECT_TRUE(d.lead_gap_m >= r.lead.gap_m.lo && d.lead_gap_m <= r.lead.gap_m.hi);
    EXPECT_TRUE(d.lead_speed_mps >= r.lead.speed_mps.lo && d.lead_speed_mps <= r.lead.speed_mps.hi);
    EXPECT_LE(static_cast<int>(d.brakes.size()), r.brake.count.hi);
    double end = 0.0;
    for (const auto& b : d.brakes) {
      EXPECT_TRUE(b.drawn_t_s >= r.brake.t_s.lo && b.drawn_t_s <= r.brake.t_s.hi);
      EXPECT_GE(b.t_s, b.drawn_t_s);
      EXPECT_GE(b.t_s, end - 1e-9);  // no overlap with the event before
      EXPECT_TRUE(b.decel_mps2 >= r.brake.decel_mps2.lo && b.decel_mps2 <= e.emergency_decel_mps2);
      EXPECT_LE(b.to_speed_mps, r.brake.to_speed_fraction.hi * b.from_speed_mps + 1e-12);
      EXPECT_GE(b.to_speed_mps, 0.0);
      end = b.resume_t_s + (d.lead_speed_mps - b.to_speed_mps) / b.resume_accel_mps2;
    }
    if (d.cut_in.present) {
      ++cut_ins;
      const auto& c = d.cut_in;
      EXPECT_TRUE(c.t_s >= r.cut_in.t_s.lo && c.t_s <= r.cut_in.t_s.hi);
      EXPECT_TRUE(c.gap_m >= r.cut_in.gap_m.lo && c.gap_m <= r.cut_in.gap_m.hi);
      EXPECT_TRUE(c.relative_speed_mps >= r.cut_in.relative_speed_mps.lo &&
                  c.relative_speed_mps <= r.cut_in.relative_speed_mps.hi);
      EXPECT_GT(c.enter_t_s, c.t_s);
      EXPECT_LT(c.enter_t_s, c.t_s + c.duration_s);
      EXPECT_GE(c.gap_m, avoidanceGap(18.0, c.speed_mps, e) - 1e-9);
    }
    EXPECT_GE(d.lead_gap_m, avoidanceGap(18.0, d.lead_speed_mps, e) - 1e-9);
    EXPECT_GE(d.lead_gap_m, safeDistance(18.0, e) - 1e-9);
  }
  EXPECT_GT(cut_ins, 0);
}

TEST(DrawTraffic, RunIDependsOnSeedAndIndexOnly) {
  const io::ScenarioRun run = shipped();
  const TrafficDraw alone = drawTraffic(run, 9, 37);
  for (std::uint64_t i = 0; i < 37; ++i) drawTraffic(run, 9, i);
  const TrafficDraw after = drawTraffic(run, 9, 37);
  EXPECT_EQ(alone.lead_gap_m, after.lead_gap_m);
  EXPECT_EQ(alone.lead_speed_mps, after.lead_speed_mps);
  EXPECT_EQ(alone.brakes.size(), after.brakes.size());
  EXPECT_EQ(alone.rejected_unavoidable, after.rejected_unavoidable);
  EXPECT_NE(drawTraffic(run, 9, 38).lead_gap_m, alone.lead_gap_m);
  EXPECT_NE(drawTraffic(run, 10, 37).lead_gap_m, alone.lead_gap_m);
}

TEST(Avoidability, StoppingDistancesByHand) {
  TempDir dir;
  const TruckEnvelope e = truckEnvelope(hand(dir));
  EXPECT_EQ(e.emergency_decel_mps2, 1.0);
  EXPECT_EQ(e.reaction_s, 0.05);
  // 5 + 20 * 0.05 + (20^2 - 16^2) / (2 * 1) = 5 + 1 + 72 = 78 m.
  EXPECT_NEAR(avoidanceGap(20.0, 16.0, e), 78.0, 1e-12);
  // A faster vehicle needs only the margin and the reaction distance: 5 + 1 = 6 m.
  EXPECT_NEAR(avoidanceGap(20.0, 25.0, e), 6.0, 1e-12);
  // max(20, 1 * 20 + 5) = 25 m; max(20, 1 * 10 + 5) = 20 m.
  EXPECT_NEAR(safeDistance(20.0, e), 25.0, 1e-12);
  EXPECT_NEAR(safeDistance(10.0, e), 20.0, 1e-12);
}

TEST(Avoidability, InitialGapBelowTheSafeDistanceIsRejected) {
  TempDir dir;
  const io::ScenarioRun run = hand(dir);
  TrafficDraw d = farLead();
  d.lead_gap_m = 24.9;  // lead at our 20 m/s: d_safe = 25 m is needed
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kUnavoidable);
  d.lead_gap_m = 25.1;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kAccepted);
  // A lead at 16 m/s: 78 m (above).
  d.lead_speed_mps = 16.0;
  d.lead_gap_m = 77.9;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kUnavoidable);
  d.lead_gap_m = 78.1;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kAccepted);
}

TEST(Avoidability, BrakingHarderThanTheTruckCanIsRejected) {
  TempDir dir;
  const io::ScenarioRun run = hand(dir);
  TrafficDraw d = farLead();
  BrakeEvent b;
  b.t_s = b.drawn_t_s = 5.0;
  b.from_speed_mps = 20.0;
  b.decel_mps2 = 1.01;
  d.brakes.push_back(b);
  std::string why;
  EXPECT_EQ(checkDraw(d, run, &why), DrawVerdict::kUnavoidable);
  EXPECT_NE(why.find("1.01 m/s^2"), std::string::npos) << why;
  d.brakes[0].decel_mps2 = 1.0;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kAccepted);
}

TEST(Avoidability, CutInGapAgainstTheStoppingDistanceDifference) {
  TempDir dir;
  const io::ScenarioRun run = hand(dir);
  TrafficDraw d = farLead();
  d.cut_in.present = true;
  d.cut_in.t_s = 5.0;
  d.cut_in.duration_s = 4.0;
  d.cut_in.enter_t_s = 6.0;
  d.cut_in.relative_speed_mps = -4.0;
  d.cut_in.speed_mps = 16.0;  // 20 - 4: 78 m needed
  d.cut_in.gap_m = 77.5;
  std::string why;
  EXPECT_EQ(checkDraw(d, run, &why), DrawVerdict::kUnavoidable);
  EXPECT_NE(why.find("78.00 m needed"), std::string::npos) << why;
  d.cut_in.gap_m = 78.5;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kAccepted);
}

TEST(Avoidability, CutInRunningIntoTheLeadIsInconsistentEvenWhenNotFiltering) {
  TempDir dir;
  std::string text = kHand;
  text.replace(text.find("randomize:\n"), 11, "randomize:\n  avoidable_only: false\n");
  const io::ScenarioRun run = hand(dir, text);
  TrafficDraw d;
  d.lead_gap_m = 60.0;
  d.lead_speed_mps = 15.0;  // at t = 6 s it is 150 m ahead; a 20 m/s cut-in at 130 m catches it
  d.cut_in = {true, 5.0, 4.0, 6.0, 10.0, 0.0, 20.0};
  std::string why;
  EXPECT_EQ(checkDraw(d, run, &why), DrawVerdict::kInconsistent);
  EXPECT_NE(why.find("lead"), std::string::npos) << why;
  d.cut_in.speed_mps = -1.0;
  EXPECT_EQ(checkDraw(d, run), DrawVerdict::kInconsistent);
  // Not filtering: an unavoidable initial gap is accepted.
  TrafficDraw close = farLead();
  close.lead_gap_m = 1.0;
  EXPECT_EQ(checkDraw(close, run), DrawVerdict::kAccepted);
}

TEST(DrawnVehicles, CutInEntersOurLaneAtTheDrawnGap) {
  TempDir dir;
  const io::ScenarioRun run = hand(dir);
  int checked = 0;
  for (std::uint64_t i = 0; i < 40; ++i) {
    const TrafficDraw d = drawTraffic(run, 3, i);
    const auto v = drawnVehicles(d, run);
    ASSERT_EQ(v.size(), d.cut_in.present ? 2u : 1u);
    // The thesis truck's front bumper is its CoG (no length), at 0; the lead's centre is half
    // its 4.5 m length ahead of its rear.
    EXPECT_DOUBLE_EQ(v[0].x_m, d.lead_gap_m + 2.25);
    EXPECT_EQ(v[0].speed_mps, d.lead_speed_mps);
    if (!d.cut_in.present) continue;
    ++checked;
    const auto& c = d.cut_in;
    // At entry (sim::poseAt, independent of the closed form used to place it): on the band's
    // edge 0.5 (2.55 + 2.55) + 0.5 = 3.05 m, the drawn gap ahead of the truck's reference
    // position (20 m/s from 0) and the drawn speed.
    const sim::VehiclePose p = sim::poseAt(v[1], c.enter_t_s);
    EXPECT_NEAR(p.y_m, 3.05, 1e-9);
    EXPECT_NEAR(p.x_m - 2.25 - 20.0 * c.enter_t_s, c.gap_m, 1e-6);
    EXPECT_NEAR(sim::poseAt(v[1], c.t_s + c.duration_s + 1.0).y_m, 0.0, 1e-12);
    EXPECT_NEAR(c.speed_mps, 20.0 + c.relative_speed_mps, 1e-12);
  }
  EXPECT_GT(checked, 0);
}

TEST(DrawTraffic, RangesWithoutAvoidableDrawsThrowNamingTheField) {
  TempDir dir;
  std::string text = kHand;
  text.replace(text.find("gap_m: [30, 60]"), 15, "gap_m: [1, 2]");
  text.replace(text.find("probability: 0.5"), 16, "probability: 0");
  const io::ScenarioRun run = hand(dir, text);
  try {
    drawTraffic(run, 1, 4);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("field 'randomize'"), std::string::npos) << m;
    EXPECT_NE(m.find("run 4"), std::string::npos) << m;
    EXPECT_NE(m.find("initial gap"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace truckmpc::experiments
