// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// QP solver timings on MPC-shaped problems: a condensed LTV-MPC QP of a 6-state, 2-input truck
// model (lateral dynamic bicycle in path coordinates + longitudinal gap/speed), built here.
//   decision variables: U = (delta_0, a_0, ..., delta_{N-1}, a_{N-1}) and 6 slacks s >= 0;
//   cost: sum_k (x_k - r_k)'Q(x_k - r_k) + u_k'R u_k + w_s ||s||^2 + w_l 1's, condensed
//         H = Bbar'Qbar Bbar + Rbar (Bbar: the stacked step responses of the LTV model);
//   variable bounds: input bounds and s >= 0;
//   rows: 2N two-sided input-rate rows |u_k - u_{k-1}| <= rate dt, and 12N one-sided soft
//         state-bound rows x_k,i - s_i <= x_max,i, x_k,i + s_i >= x_min,i.
// n = 2N + 6, m = 14N rows: N = 18 gives n = 42, m = 252.
// Cold: every problem solved from scratch. Warm: each problem of a slowly varying closed-loop
// sequence (the speed, hence the model and H, changes every step; new x0, curvature, f, bounds)
// solved from the working set of the previous one. Same-Hessian: an LTI sequence where only f
// and the row bounds change, via resolve(kUpdateF | kUpdateBounds) with the last working set;
// SameHessianChecked the same with the checksum of the unchanged H and C (UnchangedCheck::kAlways).
// The controller builds each QP right before solving it, so its data are in cache: every
// benchmark copies the next problem of the sequence into one QpProblem (same sizes, no
// allocation), then times the solve alone with a steady clock (manual time: the pause and resume
// of the benchmark timer read the process CPU clock, a system call that would be counted too).
// The reported time is the mean over the solves of a repetition; medians are over repetitions.
// Traffic: the controller's own QPs of the follow-a-slower-vehicle scenario (n = 43, m = 362,
// tests/data/traffic_qps/), cold, and the second step of each consecutive pair warm-started from
// the first one's working set; counters: active-set additions, removals and the final size.
// Run with --benchmark_repetitions=10 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "truckmpc/qp/qp_solver.hpp"
#include "truckmpc/qp/qps_file.hpp"

namespace {

using truckmpc::qp::QpProblem;
using truckmpc::qp::QpResult;
using truckmpc::qp::QpSolver;
using truckmpc::qp::QpStatus;
using truckmpc::qp::WorkingSet;

constexpr int kNx = 6;        // e_y [m], e_psi [rad], v_y [m/s], yaw rate [rad/s], gap error [m],
                              // speed error [m/s]
constexpr int kNu = 2;        // steering [rad], acceleration [m/s^2]
constexpr int kNs = 6;        // one slack per softened state bound
constexpr double kDt = 0.05;  // [s]
constexpr int kSequence = 120;
using Clock = std::chrono::steady_clock;

using MatX = Eigen::Matrix<double, kNx, kNx>;
using MatU = Eigen::Matrix<double, kNx, kNu>;
using VecX = Eigen::Matrix<double, kNx, 1>;
using VecU = Eigen::Matrix<double, kNu, 1>;

struct Model {
  MatX A;
  MatU B;
  VecX e;  // affine term from the road curvature
};

// Truck lateral error dynamics (linear tyres) at speed vx, curvature kappa; zero-order hold by a
// 4th-order Taylor series of the matrix exponential.
Model truckModel(double vx, double kappa) {
  const double m = 12000.0, iz = 60000.0, lf = 1.9, lr = 3.5, cf = 3.0e5, cr = 4.0e5;
  Eigen::Matrix<double, kNx, kNx> ac = Eigen::Matrix<double, kNx, kNx>::Zero();
  Eigen::Matrix<double, kNx, kNu> bc = Eigen::Matrix<double, kNx, kNu>::Zero();
  VecX ec = VecX::Zero();
  ac(0, 1) = vx;
  ac(0, 2) = 1.0;
  ac(1, 3) = 1.0;
  ac(2, 2) = -(cf + cr) / (m * vx);
  ac(2, 3) = (lr * cr - lf * cf) / (m * vx) - vx;
  ac(3, 2) = (lr * cr - lf * cf) / (iz * vx);
  ac(3, 3) = -(lf * lf * cf + lr * lr * cr) / (iz * vx);
  bc(2, 0) = cf / m;
  bc(3, 0) = lf * cf / iz;
  ac(4, 5) = 1.0;  // gap error grows with the speed error
  bc(5, 1) = 1.0;
  ec(1) = -vx * kappa;
  MatX term = MatX::Identity();
  MatX phi = MatX::Identity();  // sum (A dt)^k / (k+1)!
  MatX ad = MatX::Identity();
  for (int k = 1; k <= 4; ++k) {
    term = term * ac * kDt / k;
    ad += term;
    phi += term / (k + 1);
  }
  Model out;
  out.A = ad;
  out.B = phi * bc * kDt;
  out.e = phi * ec * kDt;
  return out;
}

struct MpcQpBuilder {
  int N;
  Eigen::Matrix<double, kNx, 1> q_diag, x_min, x_max;
  VecU r_diag, u_min, u_max, rate;
  double w_s = 1e3, w_l = 1e2;

  explicit MpcQpBuilder(int horizon) : N(horizon) {
    q_diag << 2.0, 5.0, 0.1, 0.5, 0.05, 0.5;
    r_diag << 50.0, 0.5;
    x_min << -1.0, -0.15, -1.0, -0.25, -6.0, -4.0;
    x_max << 1.0, 0.15, 1.0, 0.25, 6.0, 4.0;
    u_min << -0.12, -3.0;
    u_max << 0.12, 1.5;
    rate << 0.15 * kDt, 2.0 * kDt;  // [rad/s] and [m/s^3] times dt
  }

  int n() const { return kNu * N + kNs; }
  int m() const { return 2 * N + 2 * kNx * N; }

  // The condensed QP for initial state x0, previous input u_prev, speeds vx[k], curvatures
  // kappa[k] along the horizon (an LTV model).
  QpProblem build(const VecX& x0, const VecU& u_prev, const std::vector<double>& vx,
                  const std::vector<double>& kappa) const {
    const int nu_total = kNu * N;
    Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(kNx * N, nu_total);  // x_{k+1} = ... + G U
    Eigen::VectorXd free = Eigen::VectorXd::Zero(kNx * N);             // response to x0, e
    VecX xf = x0;
    Eigen::MatrixXd prev_rows = Eigen::MatrixXd::Zero(kNx, nu_total);
    for (int k = 0; k < N; ++k) {
      const Model md = truckModel(vx[k], kappa[k]);
      xf = md.A * xf + md.e;
      Eigen::MatrixXd rows = md.A * prev_rows;
      rows.middleCols(kNu * k, kNu) += md.B;
      gamma.middleRows(kNx * k, kNx) = rows;
      free.segment(kNx * k, kNx) = xf;
      prev_rows = rows;
    }
    QpProblem p;
    const int n = this->n();
    p.H = Eigen::MatrixXd::Zero(n, n);
    p.f = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd qbar(kNx * N);
    for (int k = 0; k < N; ++k) qbar.segment(kNx * k, kNx) = q_diag;
    p.H.topLeftCorner(nu_total, nu_total) = gamma.transpose() * qbar.asDiagonal() * gamma;
    for (int k = 0; k < N; ++k) {
      for (int i = 0; i < kNu; ++i) p.H(kNu * k + i, kNu * k + i) += r_diag[i];
    }
    // reference: zero errors; f = Gamma' Qbar (free - ref)
    p.f.head(nu_total) = gamma.transpose() * (qbar.asDiagonal() * free);
    for (int i = 0; i < kNs; ++i) {
      p.H(nu_total + i, nu_total + i) = w_s;
      p.f[nu_total + i] = w_l;
    }
    p.A_eq.resize(0, n);
    p.b_eq.resize(0);
    const int m = this->m();
    p.C = Eigen::MatrixXd::Zero(m, n);
    p.l_c.resize(m);
    p.u_c.resize(m);
    const double inf = std::numeric_limits<double>::infinity();
    int row = 0;
    for (int k = 0; k < N; ++k) {
      for (int i = 0; i < kNu; ++i) {
        p.C(row, kNu * k + i) = 1.0;
        double shift = 0.0;
        if (k > 0) {
          p.C(row, kNu * (k - 1) + i) = -1.0;
        } else {
          shift = u_prev[i];
        }
        p.l_c[row] = -rate[i] + shift;
        p.u_c[row] = rate[i] + shift;
        ++row;
      }
    }
    for (int k = 0; k < N; ++k) {
      for (int i = 0; i < kNx; ++i) {
        const int r = kNx * k + i;
        p.C.row(row).head(nu_total) = gamma.row(r);
        p.C(row, nu_total + i) = -1.0;
        p.l_c[row] = -inf;
        p.u_c[row] = x_max[i] - free[r];
        ++row;
        p.C.row(row).head(nu_total) = gamma.row(r);
        p.C(row, nu_total + i) = 1.0;
        p.l_c[row] = x_min[i] - free[r];
        p.u_c[row] = inf;
        ++row;
      }
    }
    p.l.resize(n);
    p.u.resize(n);
    for (int k = 0; k < N; ++k) {
      p.l.segment(kNu * k, kNu) = u_min;
      p.u.segment(kNu * k, kNu) = u_max;
    }
    p.l.tail(kNs).setZero();
    p.u.tail(kNs).setConstant(inf);
    return p;
  }
};

struct Sequence {
  std::vector<QpProblem> problems;
  std::vector<WorkingSet> previous_ws;  // the optimal working set of the problem before
  double active = 0.0;                  // mean size of the optimal working set
};

// A closed loop: an offset of 0.8 m and a speed deficit of 3 m/s to recover, on a road whose
// curvature varies slowly; lti = true keeps the speed (hence H and C) constant.
Sequence makeSequence(int horizon, bool lti) {
  const MpcQpBuilder builder(horizon);
  QpSolver solver(builder.n(), 0, builder.m());
  Sequence seq;
  VecX x;
  x << 0.8, 0.02, 0.0, 0.0, 4.0, -3.0;
  VecU u_prev = VecU::Zero();
  WorkingSet last(builder.n(), builder.m());
  for (int t = 0; t < kSequence; ++t) {
    std::vector<double> vx(horizon), kappa(horizon);
    for (int k = 0; k < horizon; ++k) {
      const double time = (t + k) * kDt;
      vx[k] = lti ? 20.0 : 20.0 + 2.0 * std::sin(0.3 * time) + 0.3 * k * kDt;
      kappa[k] = 0.004 * std::sin(0.5 * time);
    }
    seq.problems.push_back(builder.build(x, u_prev, vx, kappa));
    const QpResult& r = solver.solve(seq.problems.back());
    if (r.status != QpStatus::kSolved) {
      std::fprintf(stderr, "bench_qp: sequence problem %d: %s\n", t, toString(r.status));
      std::abort();
    }
    seq.previous_ws.push_back(last);
    last = r.working_set;
    seq.active += r.working_set.size();
    const VecU u0 = r.x.head<kNu>();
    const Model md = truckModel(vx[0], kappa[0]);
    x = md.A * x + md.B * u0 + md.e;
    u_prev = u0;
  }
  seq.active /= kSequence;
  return seq;
}

// Copies src into dst without allocating (the sizes match).
void load(QpProblem& dst, const QpProblem& src) {
  dst.H = src.H;
  dst.f = src.f;
  dst.A_eq = src.A_eq;
  dst.b_eq = src.b_eq;
  dst.C = src.C;
  dst.l_c = src.l_c;
  dst.u_c = src.u_c;
  dst.l = src.l;
  dst.u = src.u;
  dst.objective_constant = src.objective_constant;
}

void setCounters(benchmark::State& state, const MpcQpBuilder& b, double iterations, double solves,
                 double active) {
  state.counters["n"] = b.n();
  state.counters["m"] = b.m();
  state.counters["qp_iterations"] = iterations / std::max(1.0, solves);
  state.counters["active"] = active;
}

// Cycles through the sequence from problem `first` (back to `first` at the end), timing
// solve(solver, k) alone for problem k, which is loaded into `current` first.
template <class Solve>
void runSequence(benchmark::State& state, bool lti, std::size_t first, Solve solve,
                 const truckmpc::qp::QpSettings& settings = {}) {
  const int horizon = static_cast<int>(state.range(0));
  const Sequence seq = makeSequence(horizon, lti);
  const MpcQpBuilder b(horizon);
  QpSolver solver(b.n(), 0, b.m(), settings);
  QpProblem current = seq.problems[0];
  if (first > 0) solver.solve(current);
  std::size_t k = first;
  double iterations = 0, solves = 0;
  for (auto _ : state) {
    load(current, seq.problems[k]);
    const auto t0 = Clock::now();
    const QpResult& r = solve(solver, current, seq, k);
    benchmark::DoNotOptimize(r.x.data());
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    iterations += r.iterations;
    ++solves;
    k = k + 1 < seq.problems.size() ? k + 1 : first;
  }
  setCounters(state, b, iterations, solves, seq.active);
}

const QpResult& coldSolve(QpSolver& solver, const QpProblem& p, const Sequence&, std::size_t) {
  return solver.solve(p);
}

void BM_Cold(benchmark::State& state) {
  runSequence(state, false, 0, coldSolve);
}

// Each problem from the working set of the previous one.
void BM_Warm(benchmark::State& state) {
  runSequence(state, false, 1,
              [](QpSolver& solver, const QpProblem& p, const Sequence& seq,
                 std::size_t k) -> const QpResult& { return solver.solve(p, seq.previous_ws[k]); });
}

// Same H, A_eq, C; only f and the row bounds change (an LTI model): the factorisation of H and
// of the working set of the previous solve are reused.
const QpResult& sameHessianSolve(QpSolver& solver, const QpProblem& p, const Sequence&,
                                 std::size_t) {
  return solver.resolve(p, truckmpc::qp::kUpdateF | truckmpc::qp::kUpdateBounds,
                        &solver.result().working_set);
}

void BM_SameHessian(benchmark::State& state) {
  runSequence(state, true, 1, sameHessianSolve);
}

// BM_SameHessian with the checksum test of the data declared unchanged.
void BM_SameHessianChecked(benchmark::State& state) {
  truckmpc::qp::QpSettings checked;
  checked.unchanged_check = truckmpc::qp::UnchangedCheck::kAlways;
  runSequence(state, true, 1, sameHessianSolve, checked);
}

// The LTI sequence solved cold, for comparison with BM_SameHessian.
void BM_ColdLti(benchmark::State& state) {
  runSequence(state, true, 0, coldSolve);
}

// The traffic QPs, in pairs of consecutive control steps (see tests/data/traffic_qps/README.md).
std::vector<QpProblem> trafficProblems() {
  std::vector<QpProblem> out;
  for (const char* step : {"0400", "0401", "0500", "0501", "0950", "0951", "1100", "1101"}) {
    const std::string path =
        std::string(TRUCKMPC_SOURCE_DIR) + "/tests/data/traffic_qps/step_" + step + ".QPS";
    out.push_back(truckmpc::qp::readQpsFile(path).problem);
  }
  return out;
}

// Solves problem k of `problems` (cycling) with solve(solver, k), timing the solve alone; the
// counters are per solve. For a cold solve without equalities and proximal iterations, the
// additions and removals follow from the iterations and the final working-set size.
template <class Solve>
void runTraffic(benchmark::State& state, const std::vector<QpProblem>& problems,
                const std::vector<std::size_t>& which, Solve solve) {
  const QpProblem& p0 = problems[0];
  QpSolver solver(p0.numVariables(), p0.numEqualities(), p0.numInequalities());
  QpProblem current = p0;
  std::size_t k = 0;
  double iterations = 0, active = 0, solves = 0;
  for (auto _ : state) {
    const std::size_t i = which[k];
    const WorkingSet* warm = solve.prepare(solver, problems, i);
    load(current, problems[i]);
    const auto t0 = Clock::now();
    const QpResult& r = warm != nullptr ? solver.solve(current, *warm) : solver.solve(current);
    benchmark::DoNotOptimize(r.x.data());
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    if (r.status != QpStatus::kSolved) state.SkipWithError(toString(r.status));
    iterations += r.iterations;
    active += r.working_set.size();
    ++solves;
    k = k + 1 < which.size() ? k + 1 : 0;
  }
  state.counters["n"] = p0.numVariables();
  state.counters["m"] = p0.numInequalities();
  state.counters["qp_iterations"] = iterations / std::max(1.0, solves);
  state.counters["active"] = active / std::max(1.0, solves);
  if (solve.kCold) {
    state.counters["additions"] = 0.5 * (iterations + active) / std::max(1.0, solves);
    state.counters["removals"] = 0.5 * (iterations - active) / std::max(1.0, solves);
  }
}

struct ColdTraffic {
  static constexpr bool kCold = true;
  const WorkingSet* prepare(QpSolver&, const std::vector<QpProblem>&, std::size_t) {
    return nullptr;
  }
};

// Solves the first step of the pair (untimed) and returns its working set for the second.
struct WarmTraffic {
  static constexpr bool kCold = false;
  WorkingSet previous;
  const WorkingSet* prepare(QpSolver& solver, const std::vector<QpProblem>& problems,
                            std::size_t i) {
    previous = solver.solve(problems[i - 1]).working_set;
    return &previous;
  }
};

void BM_ColdTraffic(benchmark::State& state) {
  const std::vector<QpProblem> problems = trafficProblems();
  std::vector<std::size_t> all(problems.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  runTraffic(state, problems, all, ColdTraffic{});
}

void BM_WarmTraffic(benchmark::State& state) {
  const std::vector<QpProblem> problems = trafficProblems();
  std::vector<std::size_t> second;
  for (std::size_t i = 1; i < problems.size(); i += 2) second.push_back(i);
  runTraffic(state, problems, second, WarmTraffic{});
}

#define HORIZONS ->Arg(5)->Arg(10)->Arg(18)->Arg(25)->Arg(30)->Arg(40)->Arg(50)
BENCHMARK(BM_Cold) HORIZONS->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_Warm) HORIZONS->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_SameHessian) HORIZONS->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_SameHessianChecked) HORIZONS->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_ColdLti) HORIZONS->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_ColdTraffic)->Unit(benchmark::kMicrosecond)->UseManualTime();
BENCHMARK(BM_WarmTraffic)->Unit(benchmark::kMicrosecond)->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
