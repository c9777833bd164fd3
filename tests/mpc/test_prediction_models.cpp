// Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
// The shared tests of every registered prediction model (prediction_model_registry.hpp): its
// Jacobians against central finite differences, and the controller built on it against closed
// forms (a straight road gives zero steering, an offset to the right gives left steering, the
// unconstrained MPC equals the LQ solution of the condensed problem).
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "mpc/prediction_model_registry.hpp"
#include "truckmpc/mpc/mpc_controller.hpp"
#include "truckmpc/vehicle/vehicle_file.hpp"

namespace truckmpc::mpc {
namespace {

using testing::PredictionModelEntry;

class PredictionModelTest : public ::testing::TestWithParam<PredictionModelEntry> {
 protected:
  vehicle::VehicleParams params_ = vehicle::loadDefaultTruck();
  std::shared_ptr<const PredictionModel> model() const {
    return GetParam().make(params_, GetParam().settings);
  }
  // A reference that is a trajectory of the model itself, driven by a smooth input.
  void reference(const PredictionModel& m, int n, double accel_amp, double steer_amp,
                 std::vector<State>& z, std::vector<Input>& u) const {
    const double dt = GetParam().settings.dt_s;
    State zk = State::Zero();
    zk[kVx] = 10.0;
    for (int i = 0; i < n; ++i) {
      const Input uk(accel_amp * std::sin(0.3 * i * dt), steer_amp * std::sin(0.5 * i * dt));
      z.push_back(zk);
      u.push_back(uk);
      zk = m.step(zk, uk, dt);
    }
  }
  MpcInput window(const std::vector<State>& z, const std::vector<Input>& u, const State& z0) const {
    MpcInput in;
    const int H = GetParam().settings.horizon;
    in.z0 = z0;
    in.z_ref = std::span<const State>(z).first(H + 1);
    in.u_ref = std::span<const Input>(u).first(H + 1);
    in.u_prev = u[0];
    return in;
  }
};

// Central differences with step h have truncation error h^2/6 |f'''|, rounding eps |f| / h;
// h = 1e-6 (scaled per component) balances them near 1e-9 relative, so 1e-6 leaves a margin.
TEST_P(PredictionModelTest, JacobiansMatchCentralDifferences) {
  const auto m = model();
  const double dt = GetParam().settings.dt_s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    State z;
    z << 10 * uni(rng), 5 * uni(rng), 0.5 * uni(rng), 4.0 + 16.0 * (0.5 + 0.5 * uni(rng)),
        0.3 * uni(rng), 0.2 * uni(rng);
    const Input u(0.8 * uni(rng), 0.1 * uni(rng));
    Linearisation lin;
    m->linearise(z, u, dt, lin);
    StateMatrix A;
    InputMatrix B;
    State f;
    m->continuous(z, u, A, B, f);
    EXPECT_EQ(A, lin.A_c);
    EXPECT_EQ(B, lin.B_c);
    EXPECT_EQ(f, lin.f_c);
    EXPECT_LT((lin.z_next - m->step(z, u, dt)).cwiseAbs().maxCoeff(), 1e-12);
    auto fd = [&](auto fun, auto& J, bool wrt_state) {
      const int cols = wrt_state ? kNumStates : kNumInputs;
      for (int j = 0; j < cols; ++j) {
        State zp = z, zm = z;
        Input up = u, um = u;
        const double h = 1e-6 * std::max(1.0, std::abs(wrt_state ? z[j] : u[j]));
        if (wrt_state) {
          zp[j] += h;
          zm[j] -= h;
        } else {
          up[j] += h;
          um[j] -= h;
        }
        J.col(j) = (fun(zp, up) - fun(zm, um)) / (2 * h);
      }
    };
    StateMatrix Afd;
    InputMatrix Bfd;
    auto f_c = [&](const State& a, const Input& b) {
      StateMatrix A_;
      InputMatrix B_;
      State f_;
      m->continuous(a, b, A_, B_, f_);
      return f_;
    };
    fd(f_c, Afd, true);
    fd(f_c, Bfd, false);
    const double sa = std::max(1.0, A.cwiseAbs().maxCoeff()),
                 sb = std::max(1.0, B.cwiseAbs().maxCoeff());
    EXPECT_LT((Afd - A).cwiseAbs().maxCoeff() / sa, 1e-6) << trial;
    EXPECT_LT((Bfd - B).cwiseAbs().maxCoeff() / sb, 1e-6) << trial;
    // The discrete step: exact Jacobians against FD of step(); a frozen-Jacobian sub-stepped map
    // against FD of N Euler steps of the dynamics linearised at (z, u) (a plain loop, not the
    // doubling of the implementation).
    const int N = GetParam().frozen_jacobian_substeps;
    auto F = [&](const State& a, const Input& b) {
      if (N == 0) return m->step(a, b, dt);
      State x = a;
      for (int n = 0; n < N; ++n) x += (dt / N) * (f + A * (x - z) + B * (b - u));
      return x;
    };
    fd(F, Afd, true);
    fd(F, Bfd, false);
    EXPECT_LT((Afd - lin.A_d).cwiseAbs().maxCoeff(), 1e-6) << trial;
    EXPECT_LT((Bfd - lin.B_d).cwiseAbs().maxCoeff(), 1e-6) << trial;
  }
}

// On a straight road driven straight, nothing lateral is excited: the plan's steering is zero
// (by symmetry; 1e-12 rad allows the rounding of the QP's mixed rows), also with a speed error
// that moves the longitudinal inputs.
TEST_P(PredictionModelTest, StraightRoadGivesZeroSteering) {
  const auto m = model();
  MpcController mpc(params_, GetParam().settings, m);
  std::vector<State> z;
  std::vector<Input> u;
  reference(*m, 40, 0.0, 0.0, z, u);
  State z0 = z[0];
  z0[kVx] += 0.3;
  const auto& r = mpc.step(window(z, u, z0));
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  EXPECT_LT(r.u[kAccel], -1e-3);  // it does brake back to the reference speed
  for (const auto& ui : r.u_pred) EXPECT_LT(std::abs(ui[kSteer]), 1e-12);
}

// Right of the path (negative Y in the path frame): steer left, positive delta.
TEST_P(PredictionModelTest, OffsetToTheRightGivesLeftSteering) {
  const auto m = model();
  MpcController mpc(params_, GetParam().settings, m);
  std::vector<State> z;
  std::vector<Input> u;
  reference(*m, 40, 0.0, 0.0, z, u);
  State z0 = z[0];
  z0[kY] -= 0.1;
  const auto& r = mpc.step(window(z, u, z0));
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  EXPECT_GT(r.u[kSteer], 1e-4);
}

// Without active constraints the MPC is the LQ problem min 1/2 u' H u + f' u of the condensed
// prediction: u = -H^-1 f, with Gamma and e from a column-by-column simulation of the model's
// own linearisation (independent of the controller's condensing).
TEST_P(PredictionModelTest, UnconstrainedMpcEqualsLqSolution) {
  const auto m = model();
  MpcSettings s = GetParam().settings;
  s.horizon = 10;
  MpcController mpc(params_, s, m);
  std::vector<State> z;
  std::vector<Input> u;
  reference(*m, 40, 0.1, 0.02, z, u);
  State z0 = z[0];
  z0[kY] += 0.02;
  z0[kVx] += 0.05;
  MpcInput in;
  in.z0 = z0;
  in.z_ref = std::span<const State>(z).first(s.horizon + 1);
  in.u_ref = std::span<const Input>(u).first(s.horizon + 1);
  in.u_prev = u[0];
  const auto& r = mpc.step(in);
  ASSERT_EQ(r.status, MpcStatus::kOptimal);
  ASSERT_EQ(r.active_constraints, 7 + 2 + s.max_vehicles);  // only the slack bounds eps >= 0
  const int H = s.horizon, nu = 2 * H;
  std::vector<Linearisation> lin(H);
  std::vector<State> c(H);
  for (int i = 0; i < H; ++i) {
    m->linearise(z[i], u[i], s.dt_s, lin[i]);
    c[i] = lin[i].z_next - z[i + 1];
  }
  auto simulate = [&](const Eigen::VectorXd& ut, const State& zt0, bool affine) {
    Eigen::VectorXd out(6 * H);
    State zt = zt0;
    for (int i = 0; i < H; ++i) {
      zt = lin[i].A_d * zt + lin[i].B_d * ut.segment<2>(2 * i) + (affine ? c[i] : State::Zero());
      out.segment<6>(6 * i) = zt;
    }
    return out;
  };
  Eigen::MatrixXd Gamma(6 * H, nu);
  for (int j = 0; j < nu; ++j)
    Gamma.col(j) = simulate(Eigen::VectorXd::Unit(nu, j), State::Zero(), false);
  const Eigen::VectorXd e = simulate(Eigen::VectorXd::Zero(nu), z0 - z[0], true);
  EXPECT_LT((Gamma - mpc.predictionMatrix()).cwiseAbs().maxCoeff(), 1e-10);
  Eigen::VectorXd qbar(6 * H), rbar(nu), rdbar(nu), dvec(nu);
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(nu, nu);
  for (int i = 0; i < H; ++i) {
    qbar.segment<6>(6 * i) = i == H - 1 ? s.qf_diag : s.q_diag;
    rbar.segment<2>(2 * i) = s.r_diag;
    rdbar.segment<2>(2 * i) = s.rate_weight_diag;
    D.block<2, 2>(2 * i, 2 * i).setIdentity();
    if (i > 0) D.block<2, 2>(2 * i, 2 * (i - 1)) = -Eigen::Matrix2d::Identity();
    dvec.segment<2>(2 * i) = i == 0 ? Input::Zero() : Input(u[i] - u[i - 1]);
  }
  const Eigen::MatrixXd Hq =
      2.0 * (Gamma.transpose() * qbar.asDiagonal() * Gamma + Eigen::MatrixXd(rbar.asDiagonal()) +
             D.transpose() * rdbar.asDiagonal() * D);
  const Eigen::VectorXd fq =
      2.0 * (Gamma.transpose() * qbar.asDiagonal() * e + D.transpose() * rdbar.asDiagonal() * dvec);
  const Eigen::VectorXd lq = -Hq.llt().solve(fq);
  for (int i = 0; i < H; ++i) {
    EXPECT_NEAR(r.u_pred[i][kAccel], lq(2 * i) + u[i][kAccel], 1e-8);
    EXPECT_NEAR(r.u_pred[i][kSteer], lq(2 * i + 1) + u[i][kSteer], 1e-8);
  }
}

// BicyclePrediction::steeringStepShare against the two lags integrated numerically: a unit step
// of the command through the actuator lag d(delta)/dt = (1 - delta) / tau_a, then the tyre's
// d(s)/dt = (delta - s) v / sigma (RK4, 1e-5 s steps), at t = T_s; one lag alone, both equal,
// neither, and standstill (the relaxation never completes).
TEST(BicyclePredictionShare, SteeringStepShareIsTheStepResponseOfBothLags) {
  auto share = [](double tau_a, double sigma, double v, double dt) {
    auto p = vehicle::loadDefaultTruck();
    p.steering.time_constant_s = tau_a;
    p.tyre.relaxation_length_m = sigma;
    return BicyclePrediction(p, vehicle::BicycleOptions{}, 1).steeringStepShare(v, dt);
  };
  auto integrated = [](double tau_a, double sigma, double v, double dt) {
    auto rhs = [&](const Eigen::Vector2d& x) {
      const double d = tau_a > 0.0 ? (1.0 - x[0]) / tau_a : 0.0;
      const double delta = tau_a > 0.0 ? x[0] : 1.0;
      const double s = sigma > 0.0 ? (delta - x[1]) * v / sigma : 0.0;
      return Eigen::Vector2d(d, s);
    };
    Eigen::Vector2d x(tau_a > 0.0 ? 0.0 : 1.0, 0.0);
    const int n = static_cast<int>(std::lround(dt / 1e-5));
    const double h = dt / n;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d k1 = rhs(x), k2 = rhs(x + 0.5 * h * k1), k3 = rhs(x + 0.5 * h * k2),
                            k4 = rhs(x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return sigma > 0.0 ? x[1] : (tau_a > 0.0 ? x[0] : 1.0);
  };
  for (const auto& [tau_a, sigma, v] : std::vector<std::array<double, 3>>{{0.0, 0.6, 10.0},
                                                                          {0.0, 0.6, 3.5},
                                                                          {0.15, 0.0, 10.0},
                                                                          {0.15, 0.6, 10.0},
                                                                          {0.15, 0.6, 25.0},
                                                                          {0.06, 0.6, 10.0},
                                                                          {0.1, 0.3, 2.0}}) {
    EXPECT_NEAR(share(tau_a, sigma, v, 0.05), integrated(tau_a, sigma, v, 0.05), 1e-9)
        << tau_a << " " << sigma << " " << v;
  }
  EXPECT_EQ(share(0.0, 0.0, 10.0, 0.05), 1.0);
  EXPECT_EQ(share(0.0, 0.6, 0.0, 0.05), 0.0);
  EXPECT_EQ(share(0.15, 0.6, 0.0, 0.05), 0.0);     // the tyre never responds at standstill
  EXPECT_EQ(share(0.15, 0.6, 1e-310, 0.05), 0.0);  // nor at a denormal speed (no inf / inf)
  EXPECT_EQ(share(0.15, 0.6, 10.0, 0.0), 0.0);
  EXPECT_EQ(share(0.15, 0.6, -10.0, 0.05), share(0.15, 0.6, 10.0, 0.05));  // reversing
  // Lags equal and nearly equal (tau_r = 0.6 / 4 = 0.15 s): the closed form's limit.
  EXPECT_NEAR(share(0.15, 0.6, 4.0, 0.05), integrated(0.15, 0.6, 4.0, 0.05), 1e-9);
  EXPECT_NEAR(share(0.15, 0.6, 4.0 * (1.0 + 1e-7), 0.05), integrated(0.15, 0.6, 4.0, 0.05), 1e-8);
  EXPECT_NEAR(share(0.15, 0.6, 4.0 * (1.0 + 1e-4), 0.05),
              integrated(0.15, 0.6, 4.0 * (1.0 + 1e-4), 0.05), 1e-9);
  // The single lag in closed form: 1 - exp(-v T / sigma).
  EXPECT_NEAR(share(0.0, 0.6, 10.0, 0.05), 1.0 - std::exp(-10.0 * 0.05 / 0.6), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Registered, PredictionModelTest,
                         ::testing::ValuesIn(testing::registeredPredictionModels()),
                         [](const ::testing::TestParamInfo<PredictionModelEntry>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace truckmpc::mpc
