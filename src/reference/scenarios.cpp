// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "truckmpc/reference/scenarios.hpp"

#include <Eigen/Dense>

#include <algorithm>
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

const char* toString(ManoeuvreShape s) noexcept {
  return s == ManoeuvreShape::kBezier ? "bezier" : "continuous_curvature";
}

namespace {

// A C^2 cubic spline through r(u_k), u_k = k h (k = 0..N), with r'(0) = t0, r'(U) = t1 and
// r''(0) = r''(U) = 0, as pieces of a Path. Four end conditions on a cubic spline need two more
// unknowns than the clamped spline: the positions at u_1 and u_{N-1} are left free (every other
// knot is interpolated). In the moment form (M_k = r''(u_k); de Boor, A Practical Guide to
// Splines, ch. IV) the piece on [u_k, u_k+1] is fixed by r_k, r_k+1, M_k, M_k+1 and its end
// slopes are (r_k+1 - r_k)/h - h (2 M_k + M_k+1)/6 and (r_k+1 - r_k)/h + h (M_k + 2 M_k+1)/6;
// C^1 at the interior knots and the two end slopes give N + 1 linear equations for the N - 1
// moments and the two free positions.
std::vector<CubicCurve> endClampedSpline(const std::vector<Eigen::Vector2d>& r, double h,
                                         const Eigen::Vector2d& t0, const Eigen::Vector2d& t1) {
  const int N = static_cast<int>(r.size()) - 1;
  if (N < 4) throw std::invalid_argument("endClampedSpline: needs at least 5 samples");
  const int n = N + 1;  // unknowns: M_1..M_{N-1} (index k - 1), r_1 (N - 1), r_{N-1} (N)
  const int i_r1 = N - 1, i_rn = N;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, 2);
  auto addPos = [&](int row, int k, double coeff) {  // coeff * r_k
    if (k == 1) {
      A(row, i_r1) += coeff;
    } else if (k == N - 1) {
      A(row, i_rn) += coeff;
    } else {
      b.row(row) -= coeff * r[static_cast<std::size_t>(k)].transpose();
    }
  };
  auto addMoment = [&](int row, int k, double coeff) {  // M_0 = M_N = 0
    if (k >= 1 && k <= N - 1) A(row, k - 1) += coeff;
  };
  for (int k = 1; k <= N - 1; ++k) {  // C^1 at u_k
    const int row = k - 1;
    addMoment(row, k - 1, h / 6.0);
    addMoment(row, k, 4.0 * h / 6.0);
    addMoment(row, k + 1, h / 6.0);
    addPos(row, k - 1, -1.0 / h);
    addPos(row, k, 2.0 / h);
    addPos(row, k + 1, -1.0 / h);
  }
  // (r_1 - r_0)/h - h M_1/6 = t0;  (r_N - r_{N-1})/h + h M_{N-1}/6 = t1.
  addPos(N - 1, 1, 1.0 / h);
  addPos(N - 1, 0, -1.0 / h);
  addMoment(N - 1, 1, -h / 6.0);
  b.row(N - 1) += t0.transpose();
  addPos(N, N, 1.0 / h);
  addPos(N, N - 1, -1.0 / h);
  addMoment(N, N - 1, h / 6.0);
  b.row(N) += t1.transpose();
  const Eigen::MatrixXd x = A.fullPivLu().solve(b);
  std::vector<Eigen::Vector2d> pos = r, m(r.size(), Eigen::Vector2d::Zero());
  for (int k = 1; k <= N - 1; ++k) m[static_cast<std::size_t>(k)] = x.row(k - 1).transpose();
  pos[1] = x.row(i_r1).transpose();
  pos[static_cast<std::size_t>(N - 1)] = x.row(i_rn).transpose();
  std::vector<CubicCurve> pieces(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const auto j = static_cast<std::size_t>(k);
    const Eigen::Vector2d slope = (pos[j + 1] - pos[j]) / h - h * (2.0 * m[j] + m[j + 1]) / 6.0;
    CubicCurve& c = pieces[j];
    c.c0 = pos[j];
    c.c1 = h * slope;
    c.c2 = 0.5 * h * h * m[j];
    c.c3 = h * h * (m[j + 1] - m[j]) / 6.0;
    c.c3 += pos[j + 1] - (c.c0 + c.c1 + c.c2 + c.c3);  // exact end point, free of rounding
  }
  return pieces;
}

}  // namespace

SepticOffset septicOffset(double x_m, double length_m, double offset_m) noexcept {
  const double t = std::clamp(x_m / length_m, 0.0, 1.0), u = 1.0 - t;
  const double w = offset_m, x = length_m;
  SepticOffset o;
  o.y = w * t * t * t * t * (35.0 - 84.0 * t + 70.0 * t * t - 20.0 * t * t * t);
  o.dy = w / x * 140.0 * t * t * t * u * u * u;
  o.d2y = w / (x * x) * 420.0 * t * t * u * u * (1.0 - 2.0 * t);
  o.d3y = w / (x * x * x) * 840.0 * t * u * (1.0 - 5.0 * t + 5.0 * t * t);
  return o;
}

Path makeSmoothLaneChange(const LaneChangeSpec& spec) {
  spec.validate();
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  const double xl = spec.speed_mps * spec.lane_change_time_s;
  const double w = spec.side == Side::kLeft ? spec.lane_width_m : -spec.lane_width_m;
  const int N = std::max(16, static_cast<int>(std::ceil(xl / 1.0)));
  const double h = xl / N;
  std::vector<Eigen::Vector2d> r(static_cast<std::size_t>(N) + 1);
  for (int k = 0; k <= N; ++k) {
    r[static_cast<std::size_t>(k)] = f(spec.lead_in_m + k * h, septicOffset(k * h, xl, w).y);
  }
  std::vector<CubicCurve> pieces;
  if (spec.lead_in_m > 0.0) pieces.push_back(CubicCurve::line(f(0.0, 0.0), r.front()));
  const int first = static_cast<int>(pieces.size());
  for (const CubicCurve& c : endClampedSpline(r, h, f.t, f.t)) pieces.push_back(c);
  const int last = static_cast<int>(pieces.size()) - 1;
  if (spec.lead_out_m > 0.0) {
    pieces.push_back(CubicCurve::line(r.back(), r.back() + spec.lead_out_m * f.t));
  }
  return Path(std::move(pieces), first, last);
}

double ClothoidTurnSpec::curveLength() const noexcept {
  return 2.0 * clothoid_length_m + (turn_angle_rad - clothoid_length_m / radius_m) * radius_m;
}

double ClothoidTurnSpec::curvature(double u_m) const noexcept {
  const double total = curveLength(), k = 1.0 / radius_m, lc = clothoid_length_m;
  const double sign = side == Side::kLeft ? 1.0 : -1.0;
  if (!(u_m > 0.0 && u_m < total)) return 0.0;
  if (u_m < lc) return sign * k * u_m / lc;
  if (u_m > total - lc) return sign * k * (total - u_m) / lc;
  return sign * k;
}

void ClothoidTurnSpec::validate() const {
  const char* w = "ClothoidTurnSpec";
  if (!std::isfinite(start_x_m)) bad(w, "start_x_m", start_x_m, "finite");
  if (!std::isfinite(start_y_m)) bad(w, "start_y_m", start_y_m, "finite");
  if (!std::isfinite(heading_rad)) bad(w, "heading_rad", heading_rad, "finite");
  if (!(turn_angle_rad > 0.0 && turn_angle_rad < kPi)) {
    bad(w, "turn_angle_rad", turn_angle_rad, "(0, pi)");
  }
  if (!(radius_m > 0.0 && radius_m < 1e5)) bad(w, "radius_m", radius_m, "(0, 1e5)");
  if (!(clothoid_length_m > 0.0 && clothoid_length_m < 1e4)) {
    bad(w, "clothoid_length_m", clothoid_length_m, "(0, 1e4)");
  }
  if (clothoid_length_m > turn_angle_rad * radius_m) {
    bad(w, "clothoid_length_m", clothoid_length_m,
        "<= turn_angle_rad * radius_m (the two clothoids alone must not turn further than the "
        "turn)");
  }
  if (!(approach_length_m >= 0.0 && std::isfinite(approach_length_m))) {
    bad(w, "approach_length_m", approach_length_m, ">= 0");
  }
  if (!(exit_length_m >= 0.0 && std::isfinite(exit_length_m))) {
    bad(w, "exit_length_m", exit_length_m, ">= 0");
  }
}

Path makeClothoidTurn(const ClothoidTurnSpec& spec) {
  spec.validate();
  const Frame f(spec.start_x_m, spec.start_y_m, spec.heading_rad);
  const double total = spec.curveLength();
  const int N = std::max(16, static_cast<int>(std::ceil(total / 0.5)));
  const double h = total / N;
  // The exact heading is the integral of the piecewise-linear curvature; positions by Simpson's
  // rule on cos/sin of it, 20 sub-steps per knot interval (error ~ (h/20)^4 kappa'^2).
  auto heading = [&spec](double u) {
    const double k = 1.0 / spec.radius_m, lc = spec.clothoid_length_m, total = spec.curveLength();
    const double sign = spec.side == Side::kLeft ? 1.0 : -1.0;
    const double u0 = std::clamp(u, 0.0, total);
    double th = 0.0;
    if (u0 <= lc) {
      th = 0.5 * k * u0 * u0 / lc;
    } else if (u0 <= total - lc) {
      th = 0.5 * k * lc + k * (u0 - lc);
    } else {
      const double rest = total - u0;
      th = spec.turn_angle_rad - 0.5 * k * rest * rest / lc;
    }
    return spec.heading_rad + sign * th;
  };
  std::vector<Eigen::Vector2d> r(static_cast<std::size_t>(N) + 1);
  Eigen::Vector2d p = f(spec.approach_length_m, 0.0);
  r[0] = p;
  constexpr int kSub = 20;
  for (int k = 0; k < N; ++k) {
    const double d = h / kSub;
    for (int j = 0; j < kSub; ++j) {
      const double u = k * h + j * d;
      auto dir = [&heading](double s) {
        return Eigen::Vector2d(std::cos(heading(s)), std::sin(heading(s)));
      };
      p += d / 6.0 * (dir(u) + 4.0 * dir(u + 0.5 * d) + dir(u + d));
    }
    r[static_cast<std::size_t>(k) + 1] = p;
  }
  const double th1 = heading(total);
  const Eigen::Vector2d t1(std::cos(th1), std::sin(th1));
  std::vector<CubicCurve> pieces;
  if (spec.approach_length_m > 0.0) pieces.push_back(CubicCurve::line(f(0.0, 0.0), r.front()));
  const int first = static_cast<int>(pieces.size());
  for (const CubicCurve& c : endClampedSpline(r, h, f.t, t1)) pieces.push_back(c);
  const int last = static_cast<int>(pieces.size()) - 1;
  if (spec.exit_length_m > 0.0) {
    pieces.push_back(CubicCurve::line(r.back(), r.back() + spec.exit_length_m * t1));
  }
  return Path(std::move(pieces), first, last);
}

}  // namespace truckmpc::reference
