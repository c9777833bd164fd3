// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
#include "mpc/detail/mpc_stages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace truckmpc::mpc::detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using Block = Eigen::Matrix<double, kNumStates, kNumInputs>;
}  // namespace

QpLayout QpLayout::make(int horizon, int max_vehicles) noexcept {
  QpLayout l;
  l.H = horizon;
  l.max_vehicles = max_vehicles;
  l.nu = kNumInputs * horizon;
  l.n = l.nu + kNumSlacks + 2 + max_vehicles;
  l.row_rate = 0;
  l.row_state = 2 * horizon;
  l.row_ay = l.row_state + 2 * kNumStates * horizon;
  l.row_long = l.row_ay + 2 * horizon;
  l.row_dist = l.row_long + 2 * horizon;
  l.m = l.row_dist + l.distanceRowsPerVehicle() * max_vehicles;
  return l;
}

void Condensed::resize(const QpLayout& l, const MpcSettings& s) {
  Gamma.setZero(kNumStates * l.H, l.nu);
  e.setZero(kNumStates * l.H);
  qbar.resize(kNumStates * l.H);
  for (int i = 0; i < l.H; ++i)
    qbar.segment<kNumStates>(kNumStates * i) = (i == l.H - 1) ? s.qf_diag : s.q_diag;
}

void linearise(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
               std::vector<Linearisation>& lin, std::vector<State>& c) noexcept {
  const int H = static_cast<int>(lin.size());
  for (int i = 0; i < H; ++i) {
    model.linearise(in.z_ref[i], in.u_ref[i], s.dt_s, lin[i]);
    if (s.affine_residual) {
      c[i] = lin[i].z_next - in.z_ref[i + 1];
      c[i][kPsi] = wrapAngle(c[i][kPsi]);
    } else {
      c[i].setZero();
    }
  }
}

// z~_{k+1} = A_k z~_k + B_k u~_k + c_k  ->  z~ = Gamma u~ + e (block rows k = 1..H), in
// fixed-size 6x2 blocks: block (k, j) = A_{k-1} block (k-1, j), block (k, k-1) = B_{k-1}.
void condensePrediction(const std::vector<Linearisation>& lin, const std::vector<State>& c,
                        const MpcInput& in, Condensed& cd) noexcept {
  const int H = static_cast<int>(lin.size());
  cd.zt0 = in.z0 - in.z_ref[0];
  cd.zt0[kPsi] = wrapAngle(cd.zt0[kPsi]);
  State ek = cd.zt0;
  for (int k = 0; k < H; ++k) {
    const int r = kNumStates * k;  // block row of z~_{k+1}
    for (int j = 0; j < k; ++j) {
      cd.Gamma.block<kNumStates, kNumInputs>(r, kNumInputs * j).noalias() =
          lin[k].A_d * cd.Gamma.block<kNumStates, kNumInputs>(r - kNumStates, kNumInputs * j);
    }
    cd.Gamma.block<kNumStates, kNumInputs>(r, kNumInputs * k) = lin[k].B_d;
    ek = lin[k].A_d * ek + c[k];
    cd.e.segment<kNumStates>(r) = ek;
  }
}

// By backward recursions (Riccati-like condensing): with S_m = Q_m Gamma_{m,j} + A_m' S_{m+1}
// (S_{H+1} = 0), H_ij = 2 B_i' S_{i+1} for i >= j; with lambda_m = Q_m e_m + A_m' lambda_{m+1},
// f_j = 2 B_j' lambda_{j+1}. Index m runs over the predicted states z~_m, m = 1..H; A_m = A_d of
// lin[m] maps z~_m to z~_{m+1}.
void condenseCost(const MpcSettings& s, const MpcInput& in, const std::vector<Linearisation>& lin,
                  const Condensed& cd, qp::QpProblem& q) noexcept {
  const int H = static_cast<int>(lin.size());
  for (int j = 0; j < H; ++j) {
    Block S = Block::Zero();
    for (int m = H; m >= j + 1; --m) {
      const int r = kNumStates * (m - 1);
      if (m < H) S = (lin[m].A_d.transpose() * S).eval();
      if (m == H && cd.full_terminal) {
        S.noalias() += cd.Pf * cd.Gamma.block<kNumStates, kNumInputs>(r, kNumInputs * j);
      } else {
        S.noalias() += cd.qbar.segment<kNumStates>(r).asDiagonal() *
                       cd.Gamma.block<kNumStates, kNumInputs>(r, kNumInputs * j);
      }
      const int i = m - 1;  // H_ij = 2 B_i' S_{i+1}
      Eigen::Matrix2d hij = 2.0 * lin[i].B_d.transpose() * S;
      if (i == j) {
        hij.diagonal() += 2.0 * s.r_diag;
        q.H.block<2, 2>(kNumInputs * i, kNumInputs * j) = 0.5 * (hij + hij.transpose());
      } else {
        q.H.block<2, 2>(kNumInputs * i, kNumInputs * j) = hij;
        q.H.block<2, 2>(kNumInputs * j, kNumInputs * i) = hij.transpose();
      }
    }
  }
  State lambda = State::Zero();
  for (int m = H; m >= 1; --m) {
    const int r = kNumStates * (m - 1);
    if (m < H) lambda = (lin[m].A_d.transpose() * lambda).eval();
    if (m == H && cd.full_terminal) {
      lambda.noalias() += cd.Pf * cd.e.segment<kNumStates>(r);
    } else {
      lambda += cd.qbar.segment<kNumStates>(r).cwiseProduct(cd.e.segment<kNumStates>(r));
    }
    q.f.segment<kNumInputs>(kNumInputs * (m - 1)).noalias() =
        2.0 * lin[m - 1].B_d.transpose() * lambda;
  }
  // Input-change weight: H += 2 D' R_d D, f += 2 D' R_d d with (D u~)_i = u~_i - u~_{i-1} and
  // d_i = u_ref,i - u_ref,i-1 (d_0 = u_ref,0 - u_prev).
  if (!(s.rate_weight_diag.array() > 0.0).any()) return;
  for (int i = 0; i < H; ++i) {
    const Input d = i == 0 ? Input(in.u_ref[0] - in.u_prev) : Input(in.u_ref[i] - in.u_ref[i - 1]);
    const Input rd = s.rate_weight_diag.cwiseProduct(d);
    for (int j = 0; j < kNumInputs; ++j) {
      const int a = kNumInputs * i + j;
      q.H(a, a) += 2.0 * s.rate_weight_diag[j];
      q.f(a) += 2.0 * rd[j];
      if (i > 0) {
        const int b = a - kNumInputs;
        q.H(b, b) += 2.0 * s.rate_weight_diag[j];
        q.H(a, b) -= 2.0 * s.rate_weight_diag[j];
        q.H(b, a) -= 2.0 * s.rate_weight_diag[j];
        q.f(b) -= 2.0 * rd[j];
      }
    }
  }
}

void inputBounds(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                 qp::QpProblem& q) noexcept {
  for (int i = 0; i < l.H; ++i) {
    const Input& ur = in.u_ref[i];
    const double a_min = s.emergency_braking ? -s.emergency_decel_mps2 : s.accel_min_mps2;
    q.l(kNumInputs * i + kAccel) = a_min - ur[kAccel];
    q.u(kNumInputs * i + kAccel) = s.accel_max_mps2 - ur[kAccel];
    q.l(kNumInputs * i + kSteer) = -s.steer_max_rad - ur[kSteer];
    q.u(kNumInputs * i + kSteer) = s.steer_max_rad - ur[kSteer];
  }
}

// The rows u~_i - u~_{i-1} (u~_0 alone) are constant; the first change is relative to the input
// applied last.
void inputRateRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                   qp::QpProblem& q) noexcept {
  const Input rate(s.jerk_max_mps3 * s.dt_s, s.steer_rate_max_rad_s * s.dt_s);
  for (int i = 0; i < l.H; ++i) {
    const Input shift =
        i == 0 ? Input(in.u_prev - in.u_ref[0]) : Input(in.u_ref[i - 1] - in.u_ref[i]);
    for (int j = 0; j < kNumInputs; ++j) {
      const int r = l.row_rate + kNumInputs * i + j;
      q.l_c(r) = shift[j] - rate[j];
      q.u_c(r) = shift[j] + rate[j];
    }
  }
}

// |z~_{k,c}| <= Delta_c + eps_c, one slack per component shared over the horizon. Without soft
// bounds the rows stay zero and free. With soft_bound_course the heading's row bounds the course
// error instead: chi~ = psi~ + beta(v) - beta(v_ref), beta = atan(v_y / v_x) the side slip,
// linearised at the reference, d beta = (v_x dv_y - v_y dv_x) / |v|^2 (|v| at least
// kCourseMinSpeed_mps: at standstill the course is undefined and the row is the heading's).
void stateErrorRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                    const Condensed& cd, qp::QpProblem& q) noexcept {
  if (!s.soft_state_bounds) return;
  constexpr double kCourseMinSpeed_mps = 1.0;
  for (int k = 1; k <= l.H; ++k) {
    const int gr = kNumStates * (k - 1);
    for (int c = 0; c < kNumStates; ++c) {
      const int r_up = l.row_state + 2 * (kNumStates * (k - 1) + c), r_lo = r_up + 1;
      auto up = q.C.row(r_up).head(kNumInputs * k);
      up = cd.Gamma.row(gr + c).head(kNumInputs * k);
      double e = cd.e(gr + c);
      if (c == kPsi && s.soft_bound_course) {
        const State& zr = in.z_ref[k];
        const double v2 = std::max(zr[kVx] * zr[kVx] + zr[kVy] * zr[kVy],
                                   kCourseMinSpeed_mps * kCourseMinSpeed_mps);
        const double d_vx = -zr[kVy] / v2, d_vy = zr[kVx] / v2;
        up += d_vx * cd.Gamma.row(gr + kVx).head(kNumInputs * k) +
              d_vy * cd.Gamma.row(gr + kVy).head(kNumInputs * k);
        e += d_vx * cd.e(gr + kVx) + d_vy * cd.e(gr + kVy);
      }
      q.C.row(r_lo).head(kNumInputs * k) = up;
      q.C(r_up, l.nu + c) = -1.0;
      q.C(r_lo, l.nu + c) = 1.0;
      q.u_c(r_up) = s.state_error_max[c] - e;
      q.l_c(r_lo) = -s.state_error_max[c] - e;
    }
  }
}

// Lateral acceleration a_y = v_y_dot + v_x psi_dot, soft, linearised at the reference. Its value
// there is taken as the steady v_x psi_dot (a consistent reference has v_y_dot = 0; at an
// inconsistent one, e.g. v_y,ref = 0, the model's v_y_dot there is far off and would bind the
// limit where the truck is nowhere near it); its variation includes v_y_dot unless the steady
// model is chosen, so the transient of a steering change is limited too.
// The weight on v_y_dot in the a_y row at reference speed v: 1 with lateral_accel_transient, else
// 0 below lateral_accel_transient_from_mps, 1 from lateral_accel_transient_full_mps, a C^1
// smoothstep between.
double transientWeight(const MpcSettings& s, double v) noexcept {
  if (s.lateral_accel_transient) return 1.0;
  const double a = s.lateral_accel_transient_from_mps, b = s.lateral_accel_transient_full_mps;
  if (!(v > a)) return 0.0;
  if (v >= b) return 1.0;
  const double x = (v - a) / (b - a);
  return x * x * (3.0 - 2.0 * x);
}

void lateralAccelRows(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
                      const QpLayout& l, const std::vector<Linearisation>& lin, const Condensed& cd,
                      const Plan& prev, qp::QpProblem& q) noexcept {
  if (!s.lateral_accel_limit) return;
  const int H = l.H;
  for (int i = 0; i < H; ++i) {
    const int r_up = l.row_ay + 2 * i, r_lo = r_up + 1;
    const State& zr = in.z_ref[i];
    Eigen::Matrix<double, 1, kNumStates> gz;
    Eigen::Matrix<double, 1, kNumInputs> gu;
    Eigen::Matrix<double, 1, kNumStates> gz_t;  // the v_y_dot part of gz
    State plan_minus_ref = State::Zero();
    double g_steer = lin[i].B_c(kVy, kSteer);  // d v_y_dot / d delta where the row is linearised
    double a0 = 0.0;
    const double w = transientWeight(s, zr[kVx]);  // on v_y_dot: 0 = the steady part alone
    if (w > 0.0 && prev.fresh()) {
      // The complete a_y, linearised along the previous plan shifted by one step (the motion the
      // truck is actually on), expressed in the errors to the reference:
      // a_y ~= a_y(z_p, u_p) + g_z (z_ref - z_p + z~) + g_u (u_ref - u_p + u~).
      const State& zp = prev.z[std::min(i + 1, H)];
      const Input& up = prev.u[std::min(i + 1, H - 1)];
      StateMatrix Ap;
      InputMatrix Bp;
      State fp;
      model.continuous(zp, up, Ap, Bp, fp);
      gz_t = w * Ap.row(kVy);
      gz = gz_t + zp[kVx] * Ap.row(kPsi);
      gz(kVx) += fp[kPsi];
      gu = w * Bp.row(kVy) + zp[kVx] * Bp.row(kPsi);
      g_steer = Bp(kVy, kSteer);
      State dz = zr - zp;
      dz[kPsi] = wrapAngle(dz[kPsi]);
      plan_minus_ref = -dz;
      a0 = w * fp[kVy] + zp[kVx] * fp[kPsi] + gz.dot(dz) + gu.dot(in.u_ref[i] - up);
    } else {
      const double vx = zr[kVx];
      gz_t = w * lin[i].A_c.row(kVy);
      gz = gz_t + vx * lin[i].A_c.row(kPsi);
      gz(kVx) += lin[i].f_c[kPsi];
      gu = w * lin[i].B_c.row(kVy) + vx * lin[i].B_c.row(kPsi);
      a0 = vx * lin[i].f_c[kPsi];
    }
    // The jump of v_y_dot a steering step under the zero-order hold gives, g (delta_i -
    // delta_{i-1}) with g = d v_y_dot / d delta, delta = delta_ref + delta~, delta_{-1} = u_prev:
    // of it the vehicle reaches the share p within the hold (its actuator and tyre lags), and the
    // row already holds w g delta_i through v_y_dot, so it adds (p - w) g (delta_i - delta_{i-1}).
    double c_step = 0.0;
    if (s.lateral_accel_steering_step) {
      c_step = (model.steeringStepShare(zr[kVx], s.dt_s) - w) * g_steer;
    }
    const double steer_before = i == 0 ? in.u_prev[kSteer] : in.u_ref[i - 1][kSteer];
    gu(kSteer) += c_step;
    a0 += c_step * (in.u_ref[i][kSteer] - steer_before);
    auto row_up = q.C.row(r_up);
    if (i == 0 && in.lateral_velocity_estimated) {
      a0 += gz.dot(cd.zt0);
    } else if (i == 0) {
      // z0's v_y is a guess (l_r r of a noisy gyro); d v_y_dot / d(v_y, r), about -25 1/s at
      // 10 m/s, would put its noise into the row of the step being commanded: v_y_dot at the
      // previous plan's state for now (at the reference on a cold start), the steady part at z0.
      a0 += (gz - gz_t).dot(cd.zt0) + gz_t.dot(plan_minus_ref);
    } else {
      const int gr = kNumStates * (i - 1);
      row_up.head(kNumInputs * i).noalias() =
          gz * cd.Gamma.block(gr, 0, kNumStates, kNumInputs * i);
      row_up(kNumInputs * (i - 1) + kSteer) -= c_step;
      a0 += gz.dot(cd.e.segment<kNumStates>(gr));
    }
    row_up.segment<kNumInputs>(kNumInputs * i) = gu;
    q.C.row(r_lo).head(kNumInputs * (i + 1)) = row_up.head(kNumInputs * (i + 1));
    q.C(r_up, l.nu + kNumStates) = -1.0;
    q.C(r_lo, l.nu + kNumStates) = 1.0;
    q.u_c(r_up) = s.lateral_accel_max_mps2 - a0;
    q.l_c(r_lo) = -s.lateral_accel_max_mps2 - a0;
  }
}

// Comfort deceleration (coefficients constant: C(r, a_i) = 1, C(r, eps_dec) = 1) and v_x >= 0.
// The v_x rows are imposed only where the horizon can reach standstill: from v_0, braking at the
// emergency deceleration plus 0.5 m/s^2 for the resistances and the linearisation.
void longitudinalRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l,
                      const Condensed& cd, qp::QpProblem& q) noexcept {
  if (!s.emergency_braking) return;
  const double v0 = in.z0[kVx];
  for (int i = 0; i < l.H; ++i) {
    const int r_dec = l.row_long + 2 * i, r_v = r_dec + 1;
    q.l_c(r_dec) = s.accel_min_mps2 - in.u_ref[i][kAccel];
    const int k = i + 1;  // v_x,k
    const int gr = kNumStates * (k - 1) + kVx;
    auto row = q.C.row(r_v);
    if (v0 - (s.emergency_decel_mps2 + 0.5) * k * s.dt_s < 0.5) {
      row.head(kNumInputs * k) = cd.Gamma.row(gr).head(kNumInputs * k);
      row(l.slackSafety()) = 1.0;
      q.l_c(r_v) = -in.z_ref[k][kVx] - cd.e(gr);
    } else if (std::isfinite(q.l_c(r_v))) {
      row.setZero();
      q.l_c(r_v) = -kInf;
    }
  }
}

double brakingDistance(double v, double decel, double t) noexcept {
  // A vehicle that is not moving forward (reversing towards us) is predicted at its speed: its
  // braking is not counted on.
  if (decel <= 0.0 || v <= 0.0) return v * t;
  const double t_stop = v / decel;
  return t < t_stop ? v * t - 0.5 * decel * t * t : 0.5 * v * t_stop;
}
double brakingSpeed(double v, double decel, double t) noexcept {
  return std::max(v - std::max(decel, 0.0) * t, 0.0);
}

int nearestVehicles(const MpcInput& in, int max_vehicles, std::span<int> order) noexcept {
  std::array<double, 16> dist{};
  int nveh = 0;
  for (int j = 0; j < static_cast<int>(in.vehicles.size()); ++j) {
    const double d = std::hypot(in.vehicles[j].x_m - in.z0[kX], in.vehicles[j].y_m - in.z0[kY]);
    int pos = nveh < max_vehicles ? nveh++ : max_vehicles;
    if (pos == max_vehicles && !(max_vehicles > 0 && d < dist[max_vehicles - 1])) continue;
    if (pos == max_vehicles) pos = max_vehicles - 1;
    while (pos > 0 && dist[pos - 1] > d) {
      order[pos] = order[pos - 1];
      dist[pos] = dist[pos - 1];
      --pos;
    }
    order[pos] = j;
    dist[pos] = d;
  }
  return nveh;
}

namespace {
// Frees row r and zeroes its coefficients if an earlier step wrote them.
void freeRow(const QpLayout& l, int r, std::span<std::uint8_t> written, qp::QpProblem& q) noexcept {
  q.l_c(r) = -kInf;
  std::uint8_t& w = written[r - l.row_dist];
  if (w != 0) q.C.row(r).setZero();
  w = 0;
}

// Writes row r = coefficients `row` on the inputs (the first 2k) plus `slack_coef` on column
// `slack`, with lower bound lo.
template <typename Row>
void setRow(const QpLayout& l, int r, const Row& row, int slack, double slack_coef, double lo,
            std::span<std::uint8_t> written, qp::QpProblem& q) noexcept {
  auto c = q.C.row(r);
  c.head(row.size()) = row;
  c(slack) = slack_coef;
  q.l_c(r) = lo;
  written[r - l.row_dist] = 1;
}

// Another vehicle over the horizon, seen from the reference point k: its along-track position
// ahead of z_ref,k (nominal: its braking continued, accelerations not; worst case: braking at
// lead_brake_decel_mps2 from now), across-track offset from a pose, and speed along the track.
// Straight frame of the reference heading at k, or our path's coordinates when it has them.
class Track {
 public:
  Track(const MpcSettings& s, const MpcInput& in, const OtherVehicle& o) noexcept
      : o_(o),
        z_ref_(in.z_ref),
        dt_(s.dt_s),
        decel_nom_(std::max(-o.accel_mps2, 0.0)),
        // The worst case is never milder than the braking measured now.
        decel_worst_(s.emergency_braking ? std::max(s.lead_brake_decel_mps2, decel_nom_)
                                         : decel_nom_),
        dir_(std::cos(o.heading_rad), std::sin(o.heading_rad)) {}
  /// Advances the path's arc length to reference point k (call for k = 1, 2, .. in order): the
  /// arc through both points with the heading change between them (exact on a circular arc, the
  /// chord on a straight line).
  void advance(int k) noexcept {
    const State& a = z_ref_[k - 1];
    const State& b = z_ref_[k];
    const double chord = std::hypot(b[kX] - a[kX], b[kY] - a[kY]);
    const double h = 0.5 * wrapAngle(b[kPsi] - a[kPsi]);
    path_s_ += std::abs(h) > 1e-6 ? chord * h / std::sin(h) : chord * (1.0 + h * h / 6.0);
  }
  /// Nominal: the prediction when given, else its measured braking continued (accelerations
  /// not). Worst case: the nearer of that and braking at decel_worst from now.
  double along(int k, bool worst) const noexcept {
    const double nominal = alongNominal(k);
    return worst ? std::min(nominal, alongBraking(k)) : nominal;
  }
  /// The worst-case stopping point along the track ahead of z_ref,k were it to brake at
  /// decel_worst from step k: the nearer of the nominal and the braking motion's.
  double stop(int k) const noexcept {
    const double vn = speedNominal(k), vb = speedBraking(k);
    return std::min(alongNominal(k) + vn * vn / (2.0 * decel_worst_),
                    alongBraking(k) + vb * vb / (2.0 * decel_worst_));
  }
  double across(int k, const State& pose) const noexcept {
    const double c = std::cos(z_ref_[k][kPsi]), sn = std::sin(z_ref_[k][kPsi]);
    if (o_.has_path_coordinates) {
      return o_.path_d_m - (-sn * (pose[kX] - z_ref_[k][kX]) + c * (pose[kY] - z_ref_[k][kY]));
    }
    const Eigen::Vector2d p = position(k);
    return -sn * (p.x() - pose[kX]) + c * (p.y() - pose[kY]);
  }
  double speed(int k, bool worst) const noexcept {
    if (!worst) return speedNominal(k);
    return alongBraking(k) <= alongNominal(k) ? speedBraking(k) : speedNominal(k);
  }

 private:
  double speedNominal(int k) const noexcept {
    if (o_.has_path_coordinates && !o_.predicted_path_s.empty()) {
      return std::max(o_.predicted_path_s[k] - o_.predicted_path_s[k - 1], 0.0) / dt_;
    }
    if (!o_.has_path_coordinates && !o_.predicted_xy.empty()) {
      const Eigen::Vector2d d = Eigen::Vector2d(o_.predicted_xy[k]) - o_.predicted_xy[k - 1];
      const double c = std::cos(z_ref_[k][kPsi]), sn = std::sin(z_ref_[k][kPsi]);
      return std::max(c * d.x() + sn * d.y(), 0.0) / dt_;
    }
    return speedBraking(k, decel_nom_);
  }
  // Braking at decel from now (the prediction not used), along the track.
  double speedBraking(int k, double decel) const noexcept {
    const double v = brakingSpeed(o_.speed_mps, decel, k * dt_);
    return o_.has_path_coordinates ? v : v * std::cos(o_.heading_rad - z_ref_[k][kPsi]);
  }
  double speedBraking(int k) const noexcept { return speedBraking(k, decel_worst_); }
  double alongBraking(int k, double decel) const noexcept {
    const double d = brakingDistance(o_.speed_mps, decel, k * dt_);
    if (o_.has_path_coordinates) return o_.path_s_m + d - path_s_;
    return alongOf(Eigen::Vector2d(o_.x_m, o_.y_m) + d * dir_, k);
  }
  double alongBraking(int k) const noexcept { return alongBraking(k, decel_worst_); }
  double alongNominal(int k) const noexcept {
    if (o_.has_path_coordinates) {
      return !o_.predicted_path_s.empty() ? o_.predicted_path_s[k] - path_s_
                                          : alongBraking(k, decel_nom_);
    }
    return !o_.predicted_xy.empty() ? alongOf(o_.predicted_xy[k], k) : alongBraking(k, decel_nom_);
  }
  double alongOf(const Eigen::Vector2d& p, int k) const noexcept {
    const double c = std::cos(z_ref_[k][kPsi]), sn = std::sin(z_ref_[k][kPsi]);
    return c * (p.x() - z_ref_[k][kX]) + sn * (p.y() - z_ref_[k][kY]);
  }
  Eigen::Vector2d position(int k) const noexcept {
    if (!o_.predicted_xy.empty()) return o_.predicted_xy[k];
    return Eigen::Vector2d(o_.x_m, o_.y_m) +
           brakingDistance(o_.speed_mps, decel_nom_, k * dt_) * dir_;
  }
  const OtherVehicle& o_;
  std::span<const State> z_ref_;
  double dt_, decel_nom_, decel_worst_;
  Eigen::Vector2d dir_;
  double path_s_ = 0.0;
};

// Its along-track position ahead of us now (the test for "preceding").
double aheadNow(const MpcInput& in, const OtherVehicle& o) noexcept {
  if (o.has_path_coordinates) {
    const State& r = in.z_ref[0];
    return o.path_s_m -
           (std::cos(r[kPsi]) * (in.z0[kX] - r[kX]) + std::sin(r[kPsi]) * (in.z0[kY] - r[kY]));
  }
  return std::cos(in.z0[kPsi]) * (o.x_m - in.z0[kX]) + std::sin(in.z0[kPsi]) * (o.y_m - in.z0[kY]);
}

double halfLength(const MpcSettings& s, const OtherVehicle& o) noexcept {
  return s.gap_between_bumpers ? 0.5 * o.length_m : 0.0;
}

}  // namespace

void GapReference::resize(int horizon) {
  const auto n = static_cast<std::size_t>(horizon + 1);
  z.assign(n, State::Zero());
  u.assign(n, Input::Zero());
  s_ref.assign(n, 0.0);
  s.assign(n, 0.0);
  v.assign(n, 0.0);
  cap.assign(n, 0.0);
  v_lead.assign(n, 0.0);
}

// The reference's arc length s_ref,k from z_ref,0 (Track::advance's arc), the nearest
// constraining position of each step (cap_k: where our CoG may be at most for our front bumper to
// touch the rear of the nearest preceding vehicle in our lane, in the same arc length) and that
// vehicle's speed; then a constant-time-gap law integrated along the horizon from the reference
// at step 0, and the reference resampled at the slowed arc lengths.
bool gapReference(const MpcSettings& s, const MpcInput& in, const Footprint& own,
                  GapReference& g) noexcept {
  const int H = s.horizon;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  g.s_ref[0] = 0.0;
  for (int k = 1; k <= H; ++k) {
    const State& a = in.z_ref[k - 1];
    const State& b = in.z_ref[k];
    const double chord = std::hypot(b[kX] - a[kX], b[kY] - a[kY]);
    const double h = 0.5 * wrapAngle(b[kPsi] - a[kPsi]);
    g.s_ref[k] = g.s_ref[k - 1] +
                 (std::abs(h) > 1e-6 ? chord * h / std::sin(h) : chord * (1.0 + h * h / 6.0));
  }
  std::fill(g.cap.begin(), g.cap.end(), kNone);
  std::array<int, 16> order{};
  const int nveh = nearestVehicles(in, s.max_vehicles, order);
  bool any = false;
  for (int j = 0; j < nveh; ++j) {
    const OtherVehicle& o = in.vehicles[order[j]];
    const double half_len = halfLength(s, o);
    if (!(aheadNow(in, o) + half_len + own.rear > 0.0)) continue;
    Track track(s, in, o);
    for (int k = 0; k <= H; ++k) {
      if (k > 0) track.advance(k);
      const bool overlaps = std::abs(track.across(k, in.z_ref[k])) <
                            0.5 * o.width_m + own.half_width + s.lateral_clearance_m;
      if (!overlaps) continue;
      const double cap = g.s_ref[k] + track.along(k, false) - half_len - own.front;
      if (cap < g.cap[k]) {
        g.cap[k] = cap;
        g.v_lead[k] = track.speed(k, false);
        any = true;
      }
    }
  }
  if (!any) return false;
  const double dt = s.dt_s;
  auto desired = [&](double v) {
    return std::max(s.min_distance_m, s.standstill_distance_m + s.headway_s * v) +
           s.distance_margin_m + s.follow_extra_gap_m + s.follow_extra_headway_s * v;
  };
  g.s[0] = 0.0;
  g.v[0] = in.z_ref[0][kVx];
  bool changed = false;
  for (int k = 0; k < H; ++k) {
    double v_next = in.z_ref[k + 1][kVx];
    if (g.cap[k] < kNone) {
      const double target =
          g.v_lead[k] + (g.cap[k] - g.s[k] - desired(g.v[k])) / s.follow_time_constant_s;
      v_next = std::min(v_next, target);
    }
    v_next = std::clamp(v_next, g.v[k] + s.accel_min_mps2 * dt, g.v[k] + s.accel_max_mps2 * dt);
    v_next = std::max(std::min(v_next, std::max(in.z_ref[k + 1][kVx], 0.0)), 0.0);
    g.v[k + 1] = v_next;
    g.s[k + 1] = std::min(g.s[k] + 0.5 * (g.v[k] + v_next) * dt, g.s_ref[k + 1]);
    changed = changed || g.s[k + 1] < g.s_ref[k + 1] - 1e-9 ||
              std::abs(v_next - in.z_ref[k + 1][kVx]) > 1e-9;
  }
  if (!changed) return false;
  // Resample: the reference between its samples j, j+1 around s_k (linear; the heading wrapped),
  // at the slowed speed; the yaw rate and side velocity scale with the speed (v kappa, v beta).
  int j = 0;
  for (int k = 0; k <= H; ++k) {
    while (j + 1 < H && g.s_ref[j + 1] <= g.s[k]) ++j;
    const double ds = g.s_ref[j + 1] - g.s_ref[j];
    const double t = ds > 1e-12 ? std::clamp((g.s[k] - g.s_ref[j]) / ds, 0.0, 1.0) : 0.0;
    const State& a = in.z_ref[j];
    const State& b = in.z_ref[j + 1];
    State z = a + t * (b - a);
    z[kPsi] = a[kPsi] + t * wrapAngle(b[kPsi] - a[kPsi]);
    const double v_at = z[kVx];
    const double ratio = v_at > 1e-6 ? g.v[k] / v_at : 0.0;
    z[kVx] = g.v[k];
    z[kVy] *= ratio;
    z[kYawRate] *= ratio;
    g.z[k] = z;
    const Input& ua = in.u_ref[j];
    const Input& ub = in.u_ref[j + 1];
    g.u[k][kSteer] = ua[kSteer] + t * (ub[kSteer] - ua[kSteer]);
    g.u[k][kAccel] = k < H ? (g.v[k + 1] - g.v[k]) / dt : 0.0;
  }
  g.z[0] = in.z_ref[0];  // step 0 exactly as given (the errors of the present state)
  g.z[0][kVx] = g.v[0];
  return true;
}

// The terminal braking set (safety layer). Our backup manoeuvre from step H ramps at the jerk
// limit J from a_{H-1} <= a_max to -a_s and holds it, a_s = min(a_b, a_P): braking no harder than
// the lead keeps the gap unimodal, so stopping behind its stopping point keeps the gap at every
// time in between. Its stopping distance from (v, a_0) is (a_0 + a_s)^2 v / (2 J a_s) + v^2 /
// (2 a_s) + c(a_0), c <= 0: at most tau v + v^2 / (2 a_s), tau = (a_max + a_s)^2 / (2 J a_s) (the
// half ramp (a_max + a_s) / (2 J) is the delay from a_0 = 0 only). On the speeds the horizon can
// reach, [v_lo, v_ub], v^2 is bounded above by its chord (v_lo + v_ub) v - v_lo v_ub, so the
// stopping distance is at most beta v_H - gamma, linear in the QP's variables.
BrakingChord brakingChord(const MpcSettings& s, double v0) noexcept {
  const double th = s.horizon * s.dt_s, ab = s.emergency_decel_mps2;
  const double as = std::min(ab, s.lead_brake_decel_mps2);
  BrakingChord c;
  c.v_ub = std::max(v0, 0.0) + s.accel_max_mps2 * th + 0.5;
  c.v_lo = std::max(0.0, v0 - (ab + 0.5) * th);
  c.decel = as;
  c.tau = (s.accel_max_mps2 + as) * (s.accel_max_mps2 + as) / (2.0 * s.jerk_max_mps3 * as);
  c.beta = (c.v_lo + c.v_ub) / (2.0 * as) + c.tau;
  c.gamma = c.v_lo * c.v_ub / (2.0 * as);
  return c;
}

// Our predicted pose for the lateral-overlap test is the previous plan shifted by one step
// (else the reference). The frame of eq. 3.30 is turned by the reference heading (the lane's
// direction), not by our own predicted heading: a heading that moves with the plan would couple
// steering into the gap and let the QP "gain distance" by yawing.
int distanceRows(const MpcSettings& s, const MpcInput& in, const QpLayout& l, const Condensed& cd,
                 const Plan& prev, const Footprint& own, std::span<std::uint8_t> written,
                 qp::QpProblem& q) noexcept {
  const int H = l.H;
  const bool safety = s.emergency_braking;
  std::array<int, 16> order{};
  const int nveh = nearestVehicles(in, s.max_vehicles, order);
  const BrakingChord chord = brakingChord(s, in.z0[kVx]);
  int constrained_vehicles = 0;
  for (int v = 0; v < s.max_vehicles; ++v) {
    bool constrained = false, terminal = false;
    const OtherVehicle* o = v < nveh ? &in.vehicles[order[v]] : nullptr;
    const double half_len = o != nullptr ? halfLength(s, *o) : 0.0;
    // Preceding: its front ahead of our rear now (its centre ahead of ours without bumpers).
    const bool ahead = o != nullptr && aheadNow(in, *o) + half_len + own.rear > 0.0;
    const int sd = l.slackDistance(v), ss = l.slackSafety();
    const double soft = safety ? 1.0 : 0.0;
    if (ahead) {
      Track track(s, in, *o);
      for (int k = 1; k <= H; ++k) {
        track.advance(k);
        const int r1 = l.distanceRow(v, k);
        const State& pose = prev.fresh() ? prev.z[std::min(k + 1, H)] : in.z_ref[k];
        const bool overlaps = std::abs(track.across(k, pose)) <
                              0.5 * o->width_m + own.half_width + s.lateral_clearance_m;
        // The first predicted gap is fixed by the present state (the inputs move it by O(T_s^2)
        // mm at most): constraining it could only make the QP infeasible, never safer. The
        // margin applies from the second step on, so the step that becomes the first one next
        // time has it.
        if (!overlaps || k < 2) {
          for (int j = 0; j < 3; ++j) freeRow(l, r1 + j, written, q);
          continue;
        }
        constrained = true;
        terminal = k == H;
        // gap_k = along_k - (our front + its rear) - [c s] z~_k,XY; rows: gap_k >= d_min,
        // gap_k - h v_k >= r_safe (soft with the safety layer), worst-case gap_k >= collision.
        const State& zr = in.z_ref[k];
        const double cpsi = std::cos(zr[kPsi]), spsi = std::sin(zr[kPsi]);
        const int gr = kNumStates * (k - 1), nk = kNumInputs * k;
        const double shift = cpsi * cd.e(gr + kX) + spsi * cd.e(gr + kY) + own.front + half_len;
        const double free_nom = track.along(k, false) - shift;
        const double free_worst = track.along(k, true) - shift;
        const double v_free = zr[kVx] + cd.e(gr + kVx);
        const auto gx = cd.Gamma.row(gr + kX).head(nk), gy = cd.Gamma.row(gr + kY).head(nk);
        const auto gv = cd.Gamma.row(gr + kVx).head(nk);
        const double margin = s.distance_margin_m;
        setRow(l, r1, -cpsi * gx - spsi * gy, sd, soft, s.min_distance_m + margin - free_nom,
               written, q);
        setRow(l, r1 + 1, -cpsi * gx - spsi * gy - s.headway_s * gv, sd, soft,
               s.standstill_distance_m + margin + s.headway_s * v_free - free_nom, written, q);
        if (safety) {
          setRow(l, r1 + 2, -cpsi * gx - spsi * gy, ss, 1.0, s.collision_gap_m - free_worst,
                 written, q);
        } else {
          freeRow(l, r1 + 2, written, q);
        }
        if (!terminal) continue;
        // Recursive feasibility of the safe distance: whatever closing speed is left at the end
        // of the horizon must be removable in the remaining gap, gap_H - T_term (v_H - v_P) >=
        // d_min + m.
        const double T = s.terminal_closing_time_s;
        setRow(l, l.terminalRow(v), -cpsi * gx - spsi * gy - T * gv, sd, soft,
               s.min_distance_m + margin - free_nom + T * (v_free - track.speed(k, false)), written,
               q);
        // The braking set: from step H we can stop behind it even if it brakes at a_P (worst
        // case): gap_H - (beta v_H - gamma) >= collision_gap - v_P,H^2 / (2 a_P).
        if (safety) {
          setRow(l, l.brakingRow(v), -cpsi * gx - spsi * gy - chord.beta * gv, ss, 1.0,
                 s.collision_gap_m - (track.stop(k) - shift) - chord.gamma + chord.beta * v_free,
                 written, q);
        }
      }
    } else {
      for (int k = 1; k <= H; ++k)
        for (int j = 0; j < 3; ++j) freeRow(l, l.distanceRow(v, k) + j, written, q);
    }
    if (!terminal) freeRow(l, l.terminalRow(v), written, q);
    if (!terminal || !safety) freeRow(l, l.brakingRow(v), written, q);
    if (constrained) ++constrained_vehicles;
  }
  return constrained_vehicles;
}

// What was active at step i+1 becomes active at step i; the last step keeps its own (a guess,
// corrected by the dual iterations).
void shiftWorkingSet(const QpLayout& l, const qp::WorkingSet& prev, qp::WorkingSet& out) noexcept {
  const int H = l.H;
  auto shiftBlock = [&](const std::vector<qp::ActiveSide>& src, std::vector<qp::ActiveSide>& dst,
                        int begin, int per_step) {
    for (int k = 0; k < H; ++k) {
      const int from = k + 1 < H ? k + 1 : k;
      for (int j = 0; j < per_step; ++j)
        dst[begin + per_step * k + j] = src[begin + per_step * from + j];
    }
  };
  shiftBlock(prev.bounds, out.bounds, 0, kNumInputs);
  for (int sidx = l.nu; sidx < l.n; ++sidx) out.bounds[sidx] = prev.bounds[sidx];
  shiftBlock(prev.rows, out.rows, l.row_rate, kNumInputs);
  shiftBlock(prev.rows, out.rows, l.row_state, 2 * kNumStates);
  shiftBlock(prev.rows, out.rows, l.row_ay, 2);
  shiftBlock(prev.rows, out.rows, l.row_long, 2);
  for (int v = 0; v < l.max_vehicles; ++v) {
    const int begin = l.distanceRow(v, 1);
    shiftBlock(prev.rows, out.rows, begin, 3);
    out.rows[l.terminalRow(v)] = prev.rows[l.terminalRow(v)];
    out.rows[l.brakingRow(v)] = prev.rows[l.brakingRow(v)];
  }
}

const qp::QpResult& solve(const QpLayout& l, qp::QpSolver& solver, const qp::QpProblem& q,
                          bool warm, bool shift, qp::WorkingSet& warm_set) noexcept {
  if (!warm) return solver.solve(q);
  if (shift) {
    shiftWorkingSet(l, solver.result().working_set, warm_set);
  } else {
    warm_set = solver.result().working_set;  // same sizes: copies without allocating
  }
  return solver.solve(q, warm_set);
}

void unpack(const QpLayout& l, const MpcInput& in, const Condensed& cd, const qp::QpResult& r,
            MpcResult& out) noexcept {
  const int H = l.H, nu = l.nu;
  out.status = MpcStatus::kOptimal;
  out.fallback = false;
  out.diagnostics_valid = true;
  out.objective = r.objective;
  for (int i = 0; i < H; ++i) out.u_pred[i] = r.x.segment<kNumInputs>(kNumInputs * i) + in.u_ref[i];
  out.u = out.u_pred[0];
  out.z_pred[0] = in.z0;
  for (int k = 1; k <= H; ++k) {
    State zt = cd.e.segment<kNumStates>(kNumStates * (k - 1));
    zt.noalias() += cd.Gamma.block(kNumStates * (k - 1), 0, kNumStates, nu) * r.x.head(nu);
    out.z_pred[k] = in.z_ref[k] + zt;
  }
  out.state_slack = r.x.segment<kNumStates>(nu);
  out.lateral_accel_slack = r.x(nu + kNumStates);
  out.safety_slack = r.x(l.slackSafety());
  out.safe_distance_slack = 0.0;
  for (int v = 0; v < l.max_vehicles; ++v)
    out.safe_distance_slack = std::max(out.safe_distance_slack, r.x(l.slackDistance(v)));
  int active = 0;
  out.distance_constraint_binding = false;
  for (int i = 0; i < r.y_c.size(); ++i) {
    active += r.y_c(i) != 0.0;
    if (i >= l.row_dist && r.y_c(i) != 0.0) out.distance_constraint_binding = true;
  }
  for (int i = 0; i < r.y_bounds.size(); ++i) active += r.y_bounds(i) != 0.0;
  out.active_constraints = active;
}

double requiredDecel(const MpcSettings& s, const MpcInput& in, const Footprint& own) noexcept {
  const double v = std::max(in.z0[kVx], 0.0);
  const double cp = std::cos(in.z0[kPsi]), sp = std::sin(in.z0[kPsi]);
  double need = 0.0;
  for (const auto& o : in.vehicles) {
    const double half_len = halfLength(s, o);
    const double ahead = aheadNow(in, o);
    const State& r = in.z_ref[0];
    const double across = o.has_path_coordinates
                              ? o.path_d_m - (-std::sin(r[kPsi]) * (in.z0[kX] - r[kX]) +
                                              std::cos(r[kPsi]) * (in.z0[kY] - r[kY]))
                              : -sp * (o.x_m - in.z0[kX]) + cp * (o.y_m - in.z0[kY]);
    if (ahead + half_len + own.rear <= 0.0 ||
        std::abs(across) >= 0.5 * o.width_m + own.half_width + s.lateral_clearance_m)
      continue;
    const double vp = std::max(o.speed_mps, 0.0);
    const double a_p = std::max(s.lead_brake_decel_mps2, -o.accel_mps2);  // as Track's worst case
    const double room = ahead - half_len - own.front - s.collision_gap_m + vp * vp / (2.0 * a_p);
    need = std::max(need, room > 1e-3 ? v * v / (2.0 * room) : kInf);
  }
  return need;
}

// Never accelerating: from min(last a, 0) towards the deceleration the traffic requires (at least
// the comfort one, at most the emergency one) at the jerk limit, and no braking once the predicted
// speed is zero. The steering follows the plan shifted by age + 1 steps (rate-limited), and once
// the plan has run out (or without one) is held. The QP's diagnostics do not exist: NaN
// objective and slacks, nothing active.
void fallback(const PredictionModel& model, const MpcSettings& s, const MpcInput& in,
              const Footprint& own, const Input& last_u, const Plan& plan, bool predict,
              MpcResult& out) noexcept {
  const int H = static_cast<int>(out.u_pred.size());
  const double da = s.jerk_max_mps3 * s.dt_s, dd = s.steer_rate_max_rad_s * s.dt_s;
  const double emergency = s.emergency_braking
                               ? s.emergency_decel_mps2
                               : std::min(s.emergency_decel_mps2, -s.accel_min_mps2);
  const double need = predict ? requiredDecel(s, in, own) : emergency;
  const double decel = std::clamp(need, std::min(-s.accel_min_mps2, emergency), emergency);
  double a = std::isfinite(last_u[kAccel]) ? std::min(last_u[kAccel], 0.0) : 0.0;
  double steer = std::isfinite(last_u[kSteer]) ? last_u[kSteer] : 0.0;
  double v = predict ? std::max(in.z0[kVx], 0.0) : kInf;
  for (int i = 0; i < H; ++i) {
    const int j = plan.age + 1 + i;  // the plan's index for this step
    const double target = plan.available && j < H ? plan.u[j][kSteer] : steer;
    steer =
        std::clamp(std::clamp(target, steer - dd, steer + dd), -s.steer_max_rad, s.steer_max_rad);
    a = std::max(a - da, -decel);
    // At standstill the brake holds (a plant cannot brake itself backwards); do not plan a
    // negative speed.
    const double a_step = std::max(a, -v / s.dt_s);
    v = std::max(v + a_step * s.dt_s, 0.0);
    out.u_pred[i] = Input(a_step, steer);
  }
  out.u = out.u_pred[0];
  out.z_pred[0] = predict ? in.z0 : State::Constant(kNaN);
  for (int k = 1; k <= H; ++k) {
    out.z_pred[k] =
        predict ? model.step(out.z_pred[k - 1], out.u_pred[k - 1], s.dt_s) : State::Constant(kNaN);
  }
  out.fallback = true;
  out.diagnostics_valid = false;
  out.objective = kNaN;
  out.state_slack.setConstant(kNaN);
  out.lateral_accel_slack = kNaN;
  out.safety_slack = kNaN;
  out.safe_distance_slack = kNaN;
  out.active_constraints = 0;
  out.distance_constraint_binding = false;
  out.emergency_braking = out.u[kAccel] < s.accel_min_mps2 - 1e-9;
  out.standstill_hold = false;
}

}  // namespace truckmpc::mpc::detail
