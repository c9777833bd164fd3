// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The reference fitted to the map's lane centre (issue 11 item 2) and the lane error against the
// map (item 3). Formulation: docs/references.md, "A reference that stays in the lane".
#include "truckmpc/reference/lane_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "detail/smoothing_spline.hpp"
#include "truckmpc/qp/qp_solver.hpp"

namespace truckmpc::reference {

using V2 = Eigen::Vector2d;

Polyline::Polyline(std::vector<Eigen::Vector2d> points) : points_(std::move(points)) {
  if (points_.size() < 2) throw std::invalid_argument("a map lane needs at least two points");
  s_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const double l = (points_[i] - points_[i - 1]).norm();
    if (!(l > 1e-9)) {
      throw std::invalid_argument("a map lane repeats its point " + std::to_string(i - 1));
    }
    s_[i] = s_[i - 1] + l;
  }
  closed_ = points_.size() >= 4 && (points_.back() - points_.front()).norm() < 1e-6;
}

PolylineProjection Polyline::project(const Eigen::Vector2d& p, int hint,
                                     double window_m) const noexcept {
  PolylineProjection best;
  const int segments = static_cast<int>(points_.size()) - 1;
  if (segments < 1) return best;
  const double L = s_.back();
  double best_d2 = std::numeric_limits<double>::infinity();
  auto consider = [&](int k) {
    const V2 a = points_[k], ab = points_[k + 1] - a;
    const double len2 = ab.squaredNorm();
    double t = (p - a).dot(ab) / len2;
    // Past the two ends of an open polyline, the end segments continue straight (as Path does).
    const double lo = k == 0 && !closed_ ? -std::numeric_limits<double>::infinity() : 0.0;
    const double hi = k == segments - 1 && !closed_ ? std::numeric_limits<double>::infinity() : 1.0;
    t = std::clamp(t, lo, hi);
    const V2 foot = a + t * ab;
    const double d2 = (p - foot).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      const double len = std::sqrt(len2);
      const double cross = ab.x() * (p - a).y() - ab.y() * (p - a).x();
      best.segment = k;
      best.s_m = s_[k] + t * len;
      best.offset_m = std::copysign(std::sqrt(d2), cross);
    }
  };
  if (hint < 0 || hint >= segments || 2.0 * window_m >= L) {
    for (int k = 0; k < segments; ++k) consider(k);
    return best;
  }
  // The segments within window_m of arc length of the hint (around the seam of a loop).
  consider(hint);
  for (int dir : {-1, 1}) {
    for (int step = 1; step < segments; ++step) {
      int k = hint + dir * step;
      if (closed_) {
        k = (k % segments + segments) % segments;
      } else if (k < 0 || k >= segments) {
        break;
      }
      double gap = dir > 0 ? s_[k] - s_[hint + 1] : s_[hint] - s_[k + 1];
      if (closed_ && gap < 0.0) gap += L;
      if (gap > window_m) break;
      consider(k);
    }
  }
  return best;
}

LaneErrorStats laneErrors(const Polyline& centre, const std::vector<Eigen::Vector2d>& points,
                          std::span<const MapInterval> excluded) {
  LaneErrorStats out;
  if (centre.points().size() < 2) return out;
  int hint = -1;
  double sum = 0.0;
  for (const V2& p : points) {
    const PolylineProjection q = centre.project(p, hint);
    hint = q.segment;
    const double e = std::abs(q.offset_m);
    sum += e;
    out.max_m = std::max(out.max_m, e);
    bool inside = false;
    for (const MapInterval& x : excluded)
      inside = inside || (q.s_m >= x.first && q.s_m <= x.second);
    if (!inside) out.max_drivable_m = std::max(out.max_drivable_m, e);
    ++out.samples;
  }
  if (out.samples > 0) out.mean_m = sum / out.samples;
  return out;
}

void LaneFitOptions::validate() const {
  auto check = [](bool ok, const char* field, double v, const char* allowed) {
    if (!ok) {
      throw std::invalid_argument(std::string("LaneFitOptions: '") + field + "' = " +
                                  std::to_string(v) + " is not allowed; allowed: " + allowed);
    }
  };
  check(tolerance_m > 0.0 && tolerance_m <= 10.0, "tolerance_m", tolerance_m, "(0, 10]");
  check(kappa_max_1pm > 0.0 && kappa_max_1pm < 10.0, "kappa_max_1pm", kappa_max_1pm, "(0, 10)");
  check(kappa_rate_max_1pm2 > 0.0 && kappa_rate_max_1pm2 < 100.0, "kappa_rate_max_1pm2",
        kappa_rate_max_1pm2, "(0, 100)");
  check(station_spacing_m >= 0.25 && station_spacing_m <= 5.0, "station_spacing_m",
        station_spacing_m, "[0.25, 5]");
  check(follow_wavelength_m >= 5.0 && follow_wavelength_m <= 1e4, "follow_wavelength_m",
        follow_wavelength_m, "[5, 10000]");
  check(noise_std_m >= 0.0 && noise_std_m < 10.0, "noise_std_m", noise_std_m, "[0, 10)");
}

namespace {

// Signed curvature of the circle through three points (Menger curvature), left positive.
double menger(const V2& p0, const V2& p1, const V2& p2) {
  const V2 a = p1 - p0, b = p2 - p1, c = p2 - p0;
  const double den = a.norm() * b.norm() * c.norm();
  if (!(den > 0.0)) return 0.0;
  return 2.0 * (a.x() * b.y() - a.y() * b.x()) / den;
}

// The stations: base points b_j and normals n_j, the map's offset e_j along n_j, the map's arc
// length of each station and the base curve's curvature there.
struct Stations {
  std::vector<V2> b, n;
  std::vector<double> e, map_s, kappa_base;
  /// The band |d_j - e_j| <= band_j the fit keeps at each station: the tolerance less a margin
  /// for the spline between stations (tightened where the fitted path left the tolerance there).
  std::vector<double> band;
  double h = 1.0;
  int keep_first = 0, keep_last = 0;  // the stations of the reference (closed: one lap)
  int count() const { return static_cast<int>(b.size()); }
  V2 point(int j, double d) const { return b[j] + d * n[j]; }
};

Stations makeStations(const Path& base, const Polyline& map, bool closed, double spacing) {
  Stations st;
  const double L = base.length();
  const int N = std::max(4, static_cast<int>(std::ceil(L / spacing)));
  st.h = L / N;
  // A loop is padded by up to 150 m on either side (periodically), so that its seam is fitted as
  // any other stretch.
  const int P = closed ? std::min(N, static_cast<int>(std::ceil(150.0 / st.h))) : 0;
  st.keep_first = P;
  st.keep_last = P + N;
  int hint = -1;
  double previous_s = -1.0;
  for (int j = -P; j <= N + P; ++j) {
    double s = j * st.h;
    if (closed) s = std::fmod(std::fmod(s, L) + L, L);
    const PathPoint q = base.at(s);
    const V2 b(q.x_m, q.y_m), n(-std::sin(q.heading_rad), std::cos(q.heading_rad));
    // Search near the previous station, except at a loop's seam (s wraps to 0).
    if (s < previous_s) hint = -1;
    previous_s = s;
    const PolylineProjection m = map.project(b, hint, 30.0);
    hint = m.segment;
    st.b.push_back(b);
    st.n.push_back(n);
    // The map lies at -offset from b (the offset is b's, left of the map positive).
    st.e.push_back(-m.offset_m);
    st.map_s.push_back(m.s_m);
  }
  // The map's curvature at each station: the circle through the base points 2 m behind, here and
  // 2 m ahead (the interpolating spline alone rings where a map's curvature jumps).
  const int M = st.count(), k = std::max(1, static_cast<int>(std::round(2.0 / st.h)));
  for (int j = 0; j < M; ++j) {
    const int a = std::max(0, j - k), c = std::min(M - 1, j + k);
    st.kappa_base.push_back(a < j && j < c ? menger(st.b[a], st.b[j], st.b[c]) : 0.0);
  }
  return st;
}

constexpr double kStationMargin_m = 0.005;
// Out-of-band stations closer than this along the map form one undrivable section (the
// least-deviation path may cross the lane centre inside it) [m].
constexpr double kSectionMergeGap_m = 20.0;

enum class WindowOutcome { kHard, kSoft, kFailed };

// One window [k0, k0 + W) of the sequential QP: d (all stations) is updated in place. The first
// `fixed` offsets are held (they continue the previous window: position, heading and curvature
// are continuous across). soft = the band is a penalty (least-squares deviation beyond it) at
// the stations where soft_mask is set (all of them when it is null), a hard bound elsewhere.
WindowOutcome solveWindow(const Stations& st, const LaneFitOptions& o, int k0, int W, int fixed,
                          bool soft, const std::vector<char>* soft_mask, std::vector<double>& d,
                          int& solves) {
  const double h = st.h;
  const double eps = std::pow(2.0 * 3.14159265358979323846 / o.follow_wavelength_m, 6.0);
  // Leaving the band costs far more than any curvature change it buys (lexicographic in effect).
  const double w_dev = 1e3;
  // The largest excess tau over the band (|d_i - e_i| <= band_i + tau) costs far more again than
  // the excesses' squares summed over the window: the least-deviation path is the minimax one (a
  // lane is left at its worst point), the least squares only choose among paths of the same largest
  // excess.
  const double w_max = 10.0 * w_dev * h * W;
  const int R = W - 2;  // curvature rows: local stations 1 .. W-2
  const bool minimax = soft && o.minimax_undrivable;
  const int nt = soft ? W + (minimax ? 1 : 0) : 0;  // the excesses t_i (and tau)
  const int n = W + nt, n_eq = fixed, n_ineq = R + (R - 1) + (soft ? W : 0) + (minimax ? 2 * W : 0);
  qp::QpSettings settings;
  settings.max_iterations = 50 * (n + n_ineq);
  qp::QpSolver solver(n, n_eq, n_ineq, settings);
  qp::QpProblem qp;
  const double trust_m = soft ? 1.0 : 2.0 * o.tolerance_m + 1.0;
  Eigen::MatrixXd G(R, W);
  Eigen::VectorXd k0v(R);
  for (int iter = 0; iter < 40; ++iter) {
    // Linearise kappa_j(d) (three neighbours each) by central differences.
    G.setZero();
    constexpr double kEta = 1e-6;
    for (int r = 0; r < R; ++r) {
      const int j = k0 + r + 1;
      V2 p[3] = {st.point(j - 1, d[j - 1]), st.point(j, d[j]), st.point(j + 1, d[j + 1])};
      k0v(r) = menger(p[0], p[1], p[2]);
      for (int c = 0; c < 3; ++c) {
        const int jj = j - 1 + c;
        V2 plus[3] = {p[0], p[1], p[2]}, minus[3] = {p[0], p[1], p[2]};
        plus[c] = st.point(jj, d[jj] + kEta);
        minus[c] = st.point(jj, d[jj] - kEta);
        G(r, r + c) =
            (menger(plus[0], plus[1], plus[2]) - menger(minus[0], minus[1], minus[2])) / (2 * kEta);
      }
    }
    const Eigen::MatrixXd DG = G.bottomRows(R - 1) - G.topRows(R - 1);
    const Eigen::VectorXd Dk = k0v.tail(R - 1) - k0v.head(R - 1);
    qp.H = Eigen::MatrixXd::Zero(n, n);
    qp.f = Eigen::VectorXd::Zero(n);
    qp.H.topLeftCorner(W, W) = (2.0 / h) * DG.transpose() * DG;
    qp.H.topLeftCorner(W, W).diagonal().array() += 2.0 * eps * h;
    qp.f.head(W) = (2.0 / h) * DG.transpose() * Dk;
    for (int i = 0; i < W; ++i) qp.f(i) += 2.0 * eps * h * (d[k0 + i] - st.e[k0 + i]);
    if (soft) {
      qp.H.block(W, W, W, W).diagonal().array() = 2.0 * w_dev * h;
      if (minimax) qp.H(n - 1, n - 1) = 2.0 * w_max;
    }
    qp.A_eq = Eigen::MatrixXd::Zero(n_eq, n);
    qp.b_eq = Eigen::VectorXd::Zero(n_eq);
    for (int i = 0; i < fixed; ++i) qp.A_eq(i, i) = 1.0;
    qp.C = Eigen::MatrixXd::Zero(n_ineq, n);
    qp.l_c.resize(n_ineq);
    qp.u_c.resize(n_ineq);
    qp.C.block(0, 0, R, W) = G;
    qp.l_c.head(R) = -o.kappa_max_1pm - k0v.array();
    qp.u_c.head(R) = o.kappa_max_1pm - k0v.array();
    qp.C.block(R, 0, R - 1, W) = DG;
    qp.l_c.segment(R, R - 1) = -o.kappa_rate_max_1pm2 * h - Dk.array();
    qp.u_c.segment(R, R - 1) = o.kappa_rate_max_1pm2 * h - Dk.array();
    qp.l = Eigen::VectorXd::Constant(n, -1e30);
    qp.u = Eigen::VectorXd::Constant(n, 1e30);
    for (int i = 0; i < W; ++i) {
      const double lo = st.e[k0 + i] - st.band[k0 + i] - d[k0 + i];
      const double hi = st.e[k0 + i] + st.band[k0 + i] - d[k0 + i];
      if (soft) {
        const int row = 2 * R - 1 + i;  // (d + delta - e) - t in [-tol, tol]
        qp.C(row, i) = 1.0;
        qp.C(row, W + i) = -1.0;
        qp.l_c(row) = lo;
        qp.u_c(row) = hi;
      }
      if (minimax) {
        // |d + delta - e| <= band + tau where the band is soft (free rows elsewhere).
        const int plus = 2 * R - 1 + W + i, minus = plus + W;
        qp.l_c(plus) = qp.l_c(minus) = -1e30;
        qp.u_c(plus) = qp.u_c(minus) = 1e30;
        if (!soft_mask || (*soft_mask)[k0 + i]) {
          qp.C(plus, i) = qp.C(minus, i) = 1.0;
          qp.C(plus, n - 1) = -1.0;
          qp.C(minus, n - 1) = 1.0;
          qp.u_c(plus) = hi;
          qp.l_c(minus) = lo;
        }
      }
      if (soft && (!soft_mask || (*soft_mask)[k0 + i])) {
        qp.l(i) = -trust_m;
        qp.u(i) = trust_m;
      } else {
        qp.l(i) = std::max(lo, -trust_m);
        qp.u(i) = std::min(hi, trust_m);
      }
    }
    const qp::QpResult& res = solver.solve(qp);
    ++solves;
    if (res.status == qp::QpStatus::kInfeasible && !soft) return WindowOutcome::kFailed;
    if (res.status != qp::QpStatus::kSolved && res.status != qp::QpStatus::kSolvedInaccurate) {
      return WindowOutcome::kFailed;
    }
    double step = 0.0;
    for (int i = 0; i < W; ++i) {
      d[k0 + i] += res.x(i);
      step = std::max(step, std::abs(res.x(i)));
    }
    if (step < 1e-7) break;
  }
  return soft ? WindowOutcome::kSoft : WindowOutcome::kHard;
}

}  // namespace

Polyline mapCentreLine(const RoadCsv& raw, double spacing_m, std::vector<double>* point_s_m) {
  CsvRoadOptions interpolate;
  interpolate.noise_std_m = 0.0;
  const Road r = smoothRoad(raw, interpolate);
  std::vector<V2> pts;
  const auto& starts = r.path.pieceStarts();
  for (std::size_t k = 0; k + 1 < starts.size(); ++k) {
    const int n = std::max(1, static_cast<int>(std::ceil((starts[k + 1] - starts[k]) / spacing_m)));
    for (int i = 0; i < n; ++i) {
      const PathPoint p = r.path.at(starts[k] + (starts[k + 1] - starts[k]) * i / n);
      pts.emplace_back(p.x_m, p.y_m);
    }
  }
  const PathPoint end = r.path.at(r.path.length());
  pts.emplace_back(end.x_m, end.y_m);
  if (r.path.closed()) pts.back() = pts.front();
  if (point_s_m) {
    point_s_m->assign(starts.begin(), starts.end());
    point_s_m->resize(raw.x_m.size(), r.path.length());
  }
  return Polyline(std::move(pts));
}

namespace {

// The sequential QP over the stations, window by window: the fitted offsets d and, per station,
// 0 (inside the band), 1 (the band soft: undrivable) or 2 (no path found: refused).
void fitOffsets(const Stations& st, const LaneFitOptions& options, std::vector<double>& d,
                std::vector<char>& soft_mask, LaneFit& fit) {
  const int M = st.count();
  d.assign(M, 0.0);
  soft_mask.assign(M, 0);
  for (int j = 0; j < M; ++j) {
    d[j] = std::clamp(0.0, st.e[j] - options.tolerance_m, st.e[j] + options.tolerance_m);
  }
  constexpr int kWindow = 200, kOverlap = 60;
  for (int k0 = 0;;) {
    const int W = std::min(kWindow, M - k0);
    const int fixed = k0 == 0 ? 0 : 3;
    const std::vector<double> before = d;
    WindowOutcome out = solveWindow(st, options, k0, W, fixed, false, nullptr, d, fit.qp_solves);
    if (out == WindowOutcome::kFailed) {
      // Not drivable within the band: the least-deviation path with the band soft everywhere,
      // then hard again except where that path had to leave it (widened until feasible).
      d = before;
      out = solveWindow(st, options, k0, W, fixed, true, nullptr, d, fit.qp_solves);
      if (out == WindowOutcome::kFailed) {
        // No least-deviation path found: the whole window is an undrivable section with no
        // drivable path (the loader refuses it), never a silent reshaping.
        ++fit.qp_failures;
        d = before;
        for (int j = k0; j < k0 + W; ++j) soft_mask[j] = 2;
      } else {
        const std::vector<double> all_soft = d;
        for (int widen = 3, attempt = 0; attempt < 4; ++attempt, widen *= 3) {
          for (int j = k0; j < k0 + W; ++j) {
            if (std::abs(all_soft[j] - st.e[j]) <= st.band[j] + 1e-3) continue;
            for (int k = std::max(k0, j - widen); k < std::min(k0 + W, j + widen + 1); ++k)
              soft_mask[k] = 1;
          }
          d = all_soft;
          if (solveWindow(st, options, k0, W, fixed, true, &soft_mask, d, fit.qp_solves) !=
              WindowOutcome::kFailed)
            break;
          d = all_soft;
        }
      }
    }
    if (k0 + W >= M) break;
    k0 += kWindow - kOverlap;
  }
}

// The reference: the interpolating cubic spline of the fitted points q (C^2), one piece per
// station interval of the kept stations.
Path referencePath(const Stations& st, const std::vector<V2>& q, bool closed,
                   const std::string& file) {
  const int M = st.count();
  std::vector<double> u(M, 0.0);
  for (int j = 1; j < M; ++j) u[j] = u[j - 1] + (q[j] - q[j - 1]).norm();
  const detail::PlanarSpline sp = detail::smoothingSpline(u, q, 0.0);
  std::vector<CubicCurve> pieces;
  for (int j = st.keep_first; j < st.keep_last; ++j) {
    const double hu = u[j + 1] - u[j];
    CubicCurve c;
    c.c0 = sp.g[j];
    c.c1 = (sp.g[j + 1] - sp.g[j]) - hu * hu * (2.0 * sp.gamma[j] + sp.gamma[j + 1]) / 6.0;
    c.c2 = 0.5 * hu * hu * sp.gamma[j];
    c.c3 = hu * hu * (sp.gamma[j + 1] - sp.gamma[j]) / 6.0;
    pieces.push_back(c);
  }
  for (std::size_t j = 1; j < pieces.size(); ++j) {
    pieces[j - 1].c1 += pieces[j].c0 - pieces[j - 1].point(1.0);
  }
  try {
    return Path(std::move(pieces), -1, -1, closed);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(file + ": fitting the reference failed: " + e.what());
  }
}

// Undrivable sections: stations where the reference left the band (fit.undrivable, in the map's
// arc lengths).
void collectUndrivable(const Stations& st, const Polyline& map, const std::vector<V2>& q,
                       const std::vector<char>& soft_mask, LaneFit& fit) {
  fit.undrivable.clear();
  for (int j = st.keep_first; j <= st.keep_last; ++j) {
    if (!soft_mask[j]) continue;
    const double dev = std::abs(map.project(q[j]).offset_m);
    const double rate = j > 0 ? std::abs(st.kappa_base[j] - st.kappa_base[j - 1]) / st.h : 0.0;
    const int merge = static_cast<int>(std::ceil(kSectionMergeGap_m / st.h));
    if (fit.undrivable.empty() || j - merge > static_cast<int>(fit.undrivable.back().s_end_m)) {
      UndrivableSection fresh;
      fresh.s_begin_m = fresh.s_end_m = static_cast<double>(j);
      fit.undrivable.push_back(fresh);
    }
    UndrivableSection& sec = fit.undrivable.back();
    sec.s_end_m = j;
    if (soft_mask[j] == 2) sec.deviation_max_m = std::numeric_limits<double>::infinity();
    sec.map_curvature_1pm = std::max(sec.map_curvature_1pm, std::abs(st.kappa_base[j]));
    sec.map_curvature_rate_1pm2 = std::max(sec.map_curvature_rate_1pm2, rate);
    sec.deviation_max_m = std::max(sec.deviation_max_m, dev);
  }
  // (Station indices were used while collecting; now the map's arc lengths.)
  for (UndrivableSection& sec : fit.undrivable) {
    sec.s_begin_m = st.map_s[static_cast<int>(sec.s_begin_m)];
    sec.s_end_m = st.map_s[static_cast<int>(sec.s_end_m)];
    sec.excluded_begin_m = sec.s_begin_m - 2.0 * st.h;
    sec.excluded_end_m = sec.s_end_m + 2.0 * st.h;
  }
}

// Reference-to-map deviation, measured on the fitted path every 0.1 m. Returns the pieces
// (station intervals, from keep_first) where a drivable sample is farther than the tolerance from
// the map, with that excess [m].
std::vector<std::pair<int, double>> measureDeviation(const Polyline& map, double tolerance_m,
                                                     LaneFit& fit) {
  std::vector<std::pair<int, double>> excess;
  double sum = 0.0, sum2 = 0.0;
  int count = 0, hint = -1;
  fit.deviation_max_m = fit.deviation_max_drivable_m = fit.max_curvature_1pm = 0.0;
  const std::vector<double>& piece_s = fit.road.path.pieceStarts();
  for (const PathPoint& p : fit.road.path.sample(0.1)) {
    const PolylineProjection m = map.project(V2(p.x_m, p.y_m), hint, 30.0);
    hint = m.segment;
    const double dev = std::abs(m.offset_m);
    sum += dev;
    sum2 += dev * dev;
    ++count;
    fit.deviation_max_m = std::max(fit.deviation_max_m, dev);
    fit.max_curvature_1pm = std::max(fit.max_curvature_1pm, std::abs(p.curvature_1pm));
    bool inside = false;
    for (const UndrivableSection& sec : fit.undrivable) {
      inside = inside || sec.excludes(m.s_m);
    }
    if (inside) continue;
    fit.deviation_max_drivable_m = std::max(fit.deviation_max_drivable_m, dev);
    if (dev > tolerance_m) {
      const auto it = std::upper_bound(piece_s.begin(), piece_s.end(), p.s_m);
      const int piece = std::clamp(static_cast<int>(it - piece_s.begin()) - 1, 0,
                                   static_cast<int>(piece_s.size()) - 2);
      excess.emplace_back(piece, dev - tolerance_m);
    }
  }
  fit.deviation_mean_m = count > 0 ? sum / count : 0.0;
  fit.road.residual_rms_m = count > 0 ? std::sqrt(sum2 / count) : 0.0;
  return excess;
}

}  // namespace

LaneFit fitLane(const RoadCsv& raw, const LaneFitOptions& options) {
  options.validate();
  const int n_raw = static_cast<int>(raw.x_m.size());
  if (n_raw < 2 || raw.y_m.size() != raw.x_m.size()) {
    throw std::invalid_argument(raw.file + ": a road needs at least two points");
  }
  std::vector<double> raw_map_s;
  Polyline map;
  try {
    map = mapCentreLine(raw, 0.25, &raw_map_s);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(raw.file + ": " + e.what());
  }
  CsvRoadOptions base_options;
  base_options.noise_std_m = options.noise_std_m;
  base_options.detect_closed = options.detect_closed;
  const Road base = smoothRoad(raw, base_options);
  const bool closed = base.path.closed();
  Stations st = makeStations(base.path, map, closed, options.station_spacing_m);
  const int M = st.count();
  // The band holds at the stations; between them the spline and the map's polyline may differ by
  // a few millimetres: the stations keep a margin inside the tolerance, and where the fitted
  // path still leaves the tolerance between two stations, their band is narrowed by that excess
  // and the fit repeated (at most kTightenings times; what remains is reported as the deviation).
  st.band.assign(M, options.tolerance_m - std::min(kStationMargin_m, 0.1 * options.tolerance_m));
  constexpr int kTightenings = 3;
  LaneFit fit;
  std::vector<double> d;
  std::vector<char> soft_mask;
  std::vector<V2> q(M);
  int pass = 0;
  for (;; ++pass) {
    fitOffsets(st, options, d, soft_mask, fit);
    for (int j = 0; j < M; ++j) q[j] = st.point(j, d[j]);
    if (closed) q[st.keep_last] = q[st.keep_first];
    fit.road.path = referencePath(st, q, closed, raw.file);
    collectUndrivable(st, map, q, soft_mask, fit);
    const auto excess = measureDeviation(map, options.tolerance_m, fit);
    if (excess.empty() || pass == kTightenings) break;
    const int N = st.keep_last - st.keep_first;
    for (const auto& [piece, e] : excess) {
      for (int j : {st.keep_first + piece, st.keep_first + piece + 1}) {
        // A loop's padding repeats its stations a lap before and after.
        for (int jj : {j, j - N, j + N}) {
          if (jj < 0 || jj >= M || (jj != j && !closed)) continue;
          st.band[jj] = std::max(0.1 * options.tolerance_m, st.band[jj] - e - 1e-3);
        }
      }
    }
  }
  fit.tightening_passes = pass;
  const std::vector<double>& piece_s = fit.road.path.pieceStarts();

  // Where each map point lies on the reference: its map arc length, through the stations.
  std::vector<double> station_map_s, station_path_s;
  for (int j = st.keep_first; j <= st.keep_last; ++j) {
    double s = st.map_s[j];
    if (closed && j == st.keep_last) s = map.length();
    if (!station_map_s.empty()) s = std::max(s, station_map_s.back());
    station_map_s.push_back(s);
    station_path_s.push_back(piece_s[j - st.keep_first]);
  }
  fit.road.point_s_m.resize(n_raw);
  for (int i = 0; i < n_raw; ++i) {
    const double s = raw_map_s[i];
    const auto it = std::upper_bound(station_map_s.begin(), station_map_s.end(), s);
    const int k = std::clamp(static_cast<int>(it - station_map_s.begin()) - 1, 0,
                             static_cast<int>(station_map_s.size()) - 2);
    const double span = station_map_s[k + 1] - station_map_s[k];
    const double t = span > 0.0 ? std::clamp((s - station_map_s[k]) / span, 0.0, 1.0) : 0.0;
    fit.road.point_s_m[i] = station_path_s[k] + t * (station_path_s[k + 1] - station_path_s[k]);
  }
  fit.road.v_mps = raw.v_mps;
  fit.road.psi_rad = raw.psi_rad;
  fit.map = std::move(map);
  return fit;
}

std::string describeUndrivable(const std::string& file, const UndrivableSection& sec,
                               const LaneFitOptions& o) {
  char line[512];
  if (!std::isfinite(sec.deviation_max_m)) {
    std::snprintf(line, sizeof line,
                  "%s: the map is not drivable at s = %.1f-%.1f m: curvature %.4f 1/m against "
                  "the truck's limit %.4f 1/m (rate %.4f against %.4f 1/m^2), and the fit found "
                  "no drivable path there",
                  file.c_str(), sec.s_begin_m, sec.s_end_m, sec.map_curvature_1pm, o.kappa_max_1pm,
                  sec.map_curvature_rate_1pm2, o.kappa_rate_max_1pm2);
  } else if (sec.map_curvature_1pm > o.kappa_max_1pm) {
    std::snprintf(line, sizeof line,
                  "%s: the map is not drivable at s = %.1f-%.1f m: curvature %.4f 1/m against "
                  "the truck's limit %.4f 1/m; the reference leaves the lane centre by up to "
                  "%.3f m there",
                  file.c_str(), sec.s_begin_m, sec.s_end_m, sec.map_curvature_1pm, o.kappa_max_1pm,
                  sec.deviation_max_m);
  } else {
    std::snprintf(line, sizeof line,
                  "%s: the map is not drivable at s = %.1f-%.1f m: curvature %.4f 1/m (limit "
                  "%.4f 1/m) changing at %.4f 1/m^2 against the steering-rate limit %.4f 1/m^2; "
                  "the reference leaves the lane centre by up to %.3f m there",
                  file.c_str(), sec.s_begin_m, sec.s_end_m, sec.map_curvature_1pm, o.kappa_max_1pm,
                  sec.map_curvature_rate_1pm2, o.kappa_rate_max_1pm2, sec.deviation_max_m);
  }
  return line;
}

}  // namespace truckmpc::reference
