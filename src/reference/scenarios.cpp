// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/reference/scenarios.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "truckmpc/common/types.hpp"

namespace truckmpc::reference {

const char* toString(Side s) noexcept {
  return s == Side::kLeft ? "left" : "right";
}

namespace {

[[noreturn]] void bad(const char* what, const char* field, double value, const char* allowed) {
  std::ostringstream os;
  os << what << ": '" << field << "' = " << value << " is not allowed; allowed: " << allowed;
  throw std::invalid_argument(os.str());
}

// Maps lane-frame coordinates (x along the heading, y to its left) to global ones.
struct Frame {
  Eigen::Vector2d origin;
  Eigen::Vector2d t, n;  // unit tangent and left normal
  Frame(double x, double y, double heading)
      : origin(x, y), t(std::cos(heading), std::sin(heading)), n(-t.y(), t.x()) {}
  Eigen::Vector2d operator()(double x, double y) const { return origin + x * t + y * n; }
};

}  // namespace

Path makeStraight(double start_x_m, double start_y_m, double heading_rad, double length_m) {
  if (!std::isfinite(start_x_m)) bad("makeStraight", "start_x_m", start_x_m, "finite");
  if (!std::isfinite(start_y_m)) bad("makeStraight", "start_y_m", start_y_m, "finite");
  if (!std::isfinite(heading_rad)) bad("makeStraight", "heading_rad", heading_rad, "finite");
  if (!(length_m > 0.0 && std::isfinite(length_m)))
    bad("makeStraight", "length_m", length_m, "> 0");
  const Frame f(start_x_m, start_y_m, heading_rad);
  return Path({CubicCurve::line(f(0.0, 0.0), f(length_m, 0.0))});
}

void LaneChangeSpec::validate() const {
  const char* w = "LaneChangeSpec";
  if (!std::isfinite(start_x_m)) bad(w, "start_x_m", start_x_m, "finite");
  if (!std::isfinite(start_y_m)) bad(w, "start_y_m", start_y_m, "finite");
  if (!std::isfinite(heading_rad)) bad(w, "heading_rad", heading_rad, "finite");
  if (!(lane_width_m > 0.0 && lane_width_m < 100.0))
    bad(w, "lane_width_m", lane_width_m, "(0, 100)");
  if (!(lane_change_time_s > 0.0 && lane_change_time_s < 1000.0)) {
    bad(w, "lane_change_time_s", lane_change_time_s, "(0, 1000)");
  }
  if (!(speed_mps > 0.0 && speed_mps < 100.0)) bad(w, "speed_mps", speed_mps, "(0, 100)");
  if (!(c > 0.0 && c < 1.0)) bad(w, "c", c, "(0, 1)");
  if (!(lead_in_m >= 0.0 && std::isfinite(lead_in_m))) bad(w, "lead_in_m", lead_in_m, ">= 0");
  if (!(lead_out_m >= 0.0 && std::isfinite(lead_out_m))) bad(w, "lead_out_m", lead_out_m, ">= 0");
}

std::array<QuadraticBezier, 2> laneChangeCurves(const LaneChangeSpec& spec) {
  spec.validate();
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  const double xs = spec.lead_in_m, xa = 0.5 * spec.speed_mps * spec.lane_change_time_s;
  const double ys = 0.0, ye = spec.side == Side::kLeft ? spec.lane_width_m : -spec.lane_width_m;
  const double ym = 0.5 * (ys + ye);  // the true midpoint, not eq. 4.2's |Y_s - Y_e| / 2
  const double c = spec.c;
  QuadraticBezier p{f(xs, ys), f(xs + c * xa, ys), f(xs + xa, ym)};
  QuadraticBezier q{f(xs + xa, ym), f(xs + 2.0 * xa - c * xa, ye), f(xs + 2.0 * xa, ye)};
  return {p, q};
}

Path makeLaneChange(const LaneChangeSpec& spec) {
  const auto [p, q] = laneChangeCurves(spec);
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  std::vector<CubicCurve> pieces;
  if (spec.lead_in_m > 0.0) pieces.push_back(CubicCurve::line(f(0.0, 0.0), p.p0));
  const int first = static_cast<int>(pieces.size());
  pieces.push_back(CubicCurve::bezier(p));
  pieces.push_back(CubicCurve::bezier(q));
  const int last = first + 1;
  if (spec.lead_out_m > 0.0) {
    pieces.push_back(CubicCurve::line(q.p2, q.p2 + spec.lead_out_m * f.t));
  }
  return Path(std::move(pieces), first, last);
}

void TurnSpec::validate() const {
  const char* w = "TurnSpec";
  if (!std::isfinite(start_x_m)) bad(w, "start_x_m", start_x_m, "finite");
  if (!std::isfinite(start_y_m)) bad(w, "start_y_m", start_y_m, "finite");
  if (!std::isfinite(heading_rad)) bad(w, "heading_rad", heading_rad, "finite");
  if (!(turn_angle_rad > 0.0 && turn_angle_rad < kPi)) {
    bad(w, "turn_angle_rad", turn_angle_rad, "(0, pi)");
  }
  if (!(approach_length_m >= 0.0 && std::isfinite(approach_length_m))) {
    bad(w, "approach_length_m", approach_length_m, ">= 0");
  }
  if (!(entry_leg_m > 0.0 && std::isfinite(entry_leg_m))) bad(w, "entry_leg_m", entry_leg_m, "> 0");
  if (!(exit_leg_m > 0.0 && std::isfinite(exit_leg_m))) bad(w, "exit_leg_m", exit_leg_m, "> 0");
  if (!(exit_length_m >= 0.0 && std::isfinite(exit_length_m))) {
    bad(w, "exit_length_m", exit_length_m, ">= 0");
  }
}

QuadraticBezier turnCurve(const TurnSpec& spec) {
  spec.validate();
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  const double turn = spec.side == Side::kLeft ? spec.turn_angle_rad : -spec.turn_angle_rad;
  const Eigen::Vector2d t1(std::cos(spec.heading_rad + turn), std::sin(spec.heading_rad + turn));
  QuadraticBezier b;
  b.p0 = f(spec.approach_length_m, 0.0);
  b.p1 = b.p0 + spec.entry_leg_m * f.t;
  b.p2 = b.p1 + spec.exit_leg_m * t1;
  return b;
}

Path makeTurn(const TurnSpec& spec) {
  const QuadraticBezier b = turnCurve(spec);
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  const Eigen::Vector2d t1 = (b.p2 - b.p1).normalized();
  std::vector<CubicCurve> pieces;
  if (spec.approach_length_m > 0.0) pieces.push_back(CubicCurve::line(f(0.0, 0.0), b.p0));
  const int curve = static_cast<int>(pieces.size());
  pieces.push_back(CubicCurve::bezier(b));
  if (spec.exit_length_m > 0.0) {
    pieces.push_back(CubicCurve::line(b.p2, b.p2 + spec.exit_length_m * t1));
  }
  return Path(std::move(pieces), curve, curve);
}

}  // namespace truckmpc::reference
