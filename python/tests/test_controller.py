# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The controller from Python: limiting cases, its QP against the QP solver and numpy, its
prediction against the condensed matrices, and a closed loop written in Python."""
import numpy as np
import pytest

import truckmpc as tm

H = 10
DT = 0.05


def straight_reference(v=10.0, y=0.0, steps=H + 1, t0=0.0):
    t = t0 + DT * np.arange(steps)
    z = np.zeros((steps, 6))
    z[:, 0] = v * t
    z[:, 1] = y
    z[:, 3] = v
    return z, np.zeros((steps, 2))


def circle_reference(v=10.0, radius=100.0, wheelbase=1.0):
    """A left circle at constant speed from (0, 0) heading +X, kinematic steering."""
    t = DT * np.arange(H + 1)
    psi = v * t / radius
    z = np.zeros((H + 1, 6))
    z[:, 0] = radius * np.sin(psi)
    z[:, 1] = radius * (1 - np.cos(psi))
    z[:, 2] = psi
    z[:, 3] = v
    z[:, 5] = v / radius
    u = np.zeros((H + 1, 2))
    u[:, 1] = np.arctan(wheelbase / radius)
    return z, u


@pytest.fixture
def controller():
    return tm.MpcController(tm.default_truck(), tm.MpcSettings(horizon=H, dt_s=DT))


def test_on_a_straight_reference_the_command_is_the_reference(controller):
    z_ref, u_ref = straight_reference()
    r = controller.step(z_ref[0], z_ref, u_ref)
    assert r.status == "optimal" and r.qp_status == "solved"
    assert abs(r.u[1]) < 1e-12 and abs(r.u[0]) < 1e-12
    assert r.z_pred.shape == (H + 1, 6) and r.u_pred.shape == (H, 2)


def test_left_of_the_lane_steers_right(controller):
    z_ref, u_ref = straight_reference()
    z0 = z_ref[0].copy()
    z0[1] = 0.5
    assert controller.step(z0, z_ref, u_ref).u[1] < 0


def test_left_curve_steers_left():
    truck = tm.default_truck()
    controller = tm.MpcController(truck, tm.MpcSettings(horizon=H, dt_s=DT))
    z_ref, u_ref = circle_reference(wheelbase=truck.wheelbase_m)
    r = controller.step(z_ref[0], z_ref, u_ref)
    assert r.status == "optimal" and r.u[1] > 0


def test_last_qp_solved_from_python_gives_the_command(controller):
    z_ref, u_ref = straight_reference()
    z0 = z_ref[0] + np.array([0.0, 0.3, 0.02, -0.5, 0.0, 0.0])
    r = controller.step(z0, z_ref, u_ref, u_prev=np.array([0.1, 0.0]))
    qp = controller.last_qp()
    assert qp.n == controller.num_qp_variables and qp.n_ineq == controller.num_qp_rows
    s = tm.solve_qp(qp)
    assert s.status == "solved"
    # The QP's variables are the input errors u_i - u_ref,i first (then slacks).
    np.testing.assert_allclose(r.u, u_ref[0] + s.x[:2], atol=1e-9)
    assert r.objective == pytest.approx(s.objective, rel=1e-9, abs=1e-9)
    # KKT of the returned solution, recomputed with numpy (lower triangle of H is the data).
    Hs = np.tril(qp.H) + np.tril(qp.H, -1).T
    stationarity = Hs @ s.x + qp.f + qp.C.T @ s.y_c + s.y_bounds
    scale = max(1.0, np.abs(Hs @ s.x).max(), np.abs(qp.f).max())
    assert np.abs(stationarity).max() <= 1e-8 * scale
    cx = qp.C @ s.x
    assert np.all(cx >= qp.l_c - 1e-7 * np.maximum(1, np.abs(qp.l_c)))
    assert np.all(cx <= qp.u_c + 1e-7 * np.maximum(1, np.abs(qp.u_c)))


def test_prediction_is_the_condensed_model(controller):
    z_ref, u_ref = straight_reference()
    z0 = z_ref[0] + np.array([0.0, 0.3, 0.02, -0.5, 0.0, 0.0])
    r = controller.step(z0, z_ref, u_ref)
    z_plan, u_plan = controller.predicted_plan()
    np.testing.assert_array_equal(z_plan, r.z_pred)
    np.testing.assert_array_equal(u_plan, r.u_pred)
    gamma, e = controller.prediction_matrix, controller.free_response
    u_err = (u_plan - u_ref[:H]).ravel()
    z_err = gamma @ u_err + e
    np.testing.assert_allclose(r.z_pred[1:] - z_ref[1:], z_err.reshape(H, 6), atol=1e-9)
    np.testing.assert_allclose(r.z_pred[0], z0, atol=1e-12)


def test_closed_loop_in_python_returns_to_the_lane():
    """The controller and the bicycle plant, stepped from Python: a 0.5 m offset decays."""
    truck = tm.default_truck()
    settings = tm.MpcSettings(horizon=H, dt_s=DT)
    controller = tm.MpcController(truck, settings)
    plant = tm.BicycleModel(truck, integrator="rk4")
    z = np.array([0.0, 0.5, 0.0, 10.0, 0.0, 0.0])
    u = np.zeros(2)
    for k in range(200):  # 10 s
        z_ref, u_ref = straight_reference(t0=k * DT)
        r = controller.step(z, z_ref, u_ref, u_prev=u)
        assert r.status == "optimal", (k, r.status)
        u = r.u
        for _ in range(5):
            z = plant.step(z, u, DT / 5)
    assert abs(z[1]) < 0.02 and abs(z[2]) < 0.01


def test_settings_round_trip_and_nested():
    s = tm.MpcSettings(horizon=7, r_diag=[2.0, 20.0])
    assert s.horizon == 7
    np.testing.assert_array_equal(s.r_diag, [2.0, 20.0])
    s.model.integrator = "rk4"
    s.qp.max_iterations = 77
    c = tm.MpcController(tm.default_truck(), s)
    assert c.settings.model.integrator == "rk4" and c.settings.qp.max_iterations == 77
    assert c.settings.horizon == 7


def test_other_vehicle_ahead_slows_us():
    truck = tm.default_truck()
    z_ref, u_ref = straight_reference()
    free = tm.MpcController(truck, tm.MpcSettings(horizon=H)).step(z_ref[0], z_ref, u_ref)
    lead = tm.OtherVehicle(x_m=25.0, y_m=0.0, speed_mps=5.0, length_m=4.5)
    ctrl = tm.MpcController(truck, tm.MpcSettings(horizon=H))
    r = ctrl.step(z_ref[0], z_ref, u_ref, vehicles=[lead])
    assert r.distance_constraint_active
    assert r.u[0] < free.u[0] - 0.1
