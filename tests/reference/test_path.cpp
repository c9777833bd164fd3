// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "truckmpc/common/types.hpp"
#include "truckmpc/reference/path.hpp"
#include "truckmpc/reference/scenarios.hpp"

namespace truckmpc::reference {
namespace {

// Largest heading change between points 1 cm apart, and the largest |kappa| seen.
struct Scan {
  double max_step = 0.0, max_kappa = 0.0;
};
Scan scan(const Path& p) {
  Scan out;
  PathPoint prev = p.at(0.0);
  for (double s = 0.01; s <= p.length(); s += 0.01) {
    const PathPoint q = p.at(s);
    out.max_step = std::max(out.max_step, std::abs(q.heading_rad - prev.heading_rad));
    out.max_kappa = std::max(out.max_kappa, std::abs(q.curvature_1pm));
    prev = q;
  }
  return out;
}

TEST(Bezier, PassesThroughItsEndPoints) {
  const QuadraticBezier b{{1.0, 2.0}, {5.0, -3.0}, {7.0, 4.0}};
  EXPECT_EQ(b.point(0.0), b.p0);
  EXPECT_EQ(b.point(1.0), b.p2);
  const CubicCurve c = CubicCurve::bezier(b);
  for (double t = 0.0; t <= 1.0; t += 0.125) {
    EXPECT_NEAR((c.point(t) - b.point(t)).norm(), 0.0, 1e-12) << t;
    EXPECT_NEAR((c.derivative(t) - b.derivative(t)).norm(), 0.0, 1e-12) << t;
  }
}

TEST(Path, StraightIsExactAndExtendsStraight) {
  const Path p = makeStraight(1.0, 2.0, 0.3, 100.0);
  EXPECT_NEAR(p.length(), 100.0, 1e-9);
  for (double s : {-20.0, 0.0, 37.5, 100.0, 150.0}) {
    const PathPoint q = p.at(s);
    EXPECT_NEAR(q.x_m, 1.0 + s * std::cos(0.3), 1e-9) << s;
    EXPECT_NEAR(q.y_m, 2.0 + s * std::sin(0.3), 1e-9) << s;
    EXPECT_NEAR(q.heading_rad, 0.3, 1e-12);
    EXPECT_EQ(q.curvature_1pm, 0.0);
  }
}

TEST(Path, ArcLengthMatchesDenseChordSum) {
  TurnSpec spec;
  spec.approach_length_m = 0.0;
  spec.exit_length_m = 0.0;
  const Path p = makeTurn(spec);
  // Chords of 1 mm: the chord sum underestimates by about L kappa^2 h^2 / 24 < 1e-9 m.
  const QuadraticBezier b = turnCurve(spec);
  double chords = 0.0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) chords += (b.point((k + 1.0) / n) - b.point(double(k) / n)).norm();
  EXPECT_NEAR(p.length(), chords, 1e-7);
  // at(s) lands on the curve, with |at(s1) - at(s0)| -> s1 - s0 for a short step.
  for (double s = 0.0; s + 1e-3 <= p.length(); s += 3.7) {
    const PathPoint a = p.at(s), c = p.at(s + 1e-3);
    EXPECT_NEAR(std::hypot(c.x_m - a.x_m, c.y_m - a.y_m), 1e-3, 1e-9) << s;
  }
}

TEST(LaneChange, IsC1AtTheJoinAndOffsetsByTheLaneWidth) {
  for (Side side : {Side::kLeft, Side::kRight}) {
    LaneChangeSpec spec;
    spec.start_x_m = 10.0;
    spec.start_y_m = 7.0;  // Y_start != 0: eq. 4.2 would put the midpoint in the wrong place
    spec.side = side;
    const auto [p, q] = laneChangeCurves(spec);
    const double sign = side == Side::kLeft ? 1.0 : -1.0;
    EXPECT_NEAR(p.p2.y(), 7.0 + sign * 1.75, 1e-12);  // the true midpoint
    EXPECT_EQ(p.p2, q.p0);
    // Slope continuity: P1, P2 = Q0, Q1 collinear and equally spaced (C^1 in t as well).
    EXPECT_NEAR((p.derivative(1.0) - q.derivative(0.0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(q.p2.x() - p.p0.x(), 2.0 * 30.0, 1e-12);  // X_a = v T / 2 = 30 m

    const Path path = makeLaneChange(spec);
    const PathPoint start = path.at(0.0), end = path.at(path.length());
    EXPECT_NEAR(end.y_m - start.y_m, sign * 3.5, 1e-9) << toString(side);
    EXPECT_NEAR(start.heading_rad, 0.0, 1e-12);
    EXPECT_NEAR(end.heading_rad, 0.0, 1e-12);
    const double join = path.pieceStarts()[2];  // lead-in, P, Q, lead-out
    const PathPoint before = path.at(join - 1e-7), after = path.at(join + 1e-7);
    EXPECT_NEAR(before.heading_rad, after.heading_rad, 1e-8);
    EXPECT_NEAR(before.x_m, p.p2.x(), 1e-6);
    EXPECT_NEAR(path.manoeuvreBegin(), 50.0, 1e-9);
    const Scan sc = scan(path);
    EXPECT_LT(sc.max_step, sc.max_kappa * 0.01 + 1e-9);  // no heading jump anywhere
  }
}

TEST(Turn, LeftEndsAtPlus90RightAtMinus90WithContinuousHeading) {
  for (double h0 : {0.0, 3.0, -2.5}) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      TurnSpec spec;
      spec.heading_rad = h0;
      spec.side = side;
      const Path path = makeTurn(spec);
      const double sign = side == Side::kLeft ? 1.0 : -1.0;
      EXPECT_NEAR(path.at(0.0).heading_rad, h0, 1e-12);
      // Unwrapped: +-pi/2 from the start, never a 2 pi jump, even across +-pi.
      EXPECT_NEAR(path.at(path.length()).heading_rad, h0 + sign * kPi / 2.0, 1e-9);
      EXPECT_NEAR(path.at(path.length() + 50.0).heading_rad, h0 + sign * kPi / 2.0, 1e-9);
      const Scan sc = scan(path);
      EXPECT_LT(sc.max_step, sc.max_kappa * 0.01 + 1e-9);
      // Curvature of the Bezier: 1/(2d) at the ends, sqrt(2)/d at the apex (d = 30 m).
      EXPECT_NEAR(sc.max_kappa, std::sqrt(2.0) / 30.0, 1e-6);
      EXPECT_NEAR(path.at(path.manoeuvreBegin() + 1e-9).curvature_1pm, sign / 60.0, 1e-6);
      EXPECT_GT(sign * path.at(0.5 * (path.manoeuvreBegin() + path.manoeuvreEnd())).curvature_1pm,
                0.0);
    }
  }
}

TEST(Specs, ValidateNamesTheField) {
  LaneChangeSpec lc;
  lc.c = 1.0;
  try {
    lc.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'c'"), std::string::npos) << e.what();
  }
  TurnSpec t;
  t.entry_leg_m = 0.0;
  EXPECT_THROW(makeTurn(t), std::invalid_argument);
  EXPECT_THROW(makeStraight(0, 0, 0, -1), std::invalid_argument);
}

}  // namespace
}  // namespace truckmpc::reference
