# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The models from Python: equal to the C++ values (model_values.cpp), Jacobians against
central finite differences of f and of the discrete step, and limiting cases."""
import json
import os
import subprocess

import numpy as np
import pytest

import truckmpc as tm
from conftest import source

VEHICLES = ["vehicles/thesis_truck.yaml", "vehicles/generic_4x2_rigid_truck.yaml"]
# The points and inputs of model_values.cpp.
POINTS = [np.array([1.0, -2.0, 0.3, 15.0, 0.4, 0.1]), np.array([-3.0, 5.0, -1.2, 2.0, -0.1, 0.05])]
INPUTS = [np.array([0.5, 0.05]), np.array([-0.8, -0.2])]


@pytest.fixture(scope="module", params=VEHICLES)
def reference(request):
    """(vehicle file, the C++ program's values for it)."""
    exe = os.environ.get("TRUCKMPC_MODEL_VALUES")
    if not exe:
        pytest.fail("TRUCKMPC_MODEL_VALUES is not set (run the tests through ctest)")
    path = source(request.param)
    out = subprocess.run([exe, path], capture_output=True, text=True, check=True).stdout
    return path, json.loads(out)


def test_bicycle_equals_cpp(reference):
    path, values = reference
    vehicle = tm.load_vehicle(path)
    assert len(values["bicycle"]) == 8
    for case in values["bicycle"]:
        model = tm.BicycleModel(vehicle, heading=case["heading"], integrator=case["integrator"])
        z, u = POINTS[case["point"]], INPUTS[case["point"]]
        np.testing.assert_array_equal(model.f(z, u), np.ravel(case["f"]))
        A, B = model.jacobians(z, u)
        np.testing.assert_array_equal(A, case["A"])
        np.testing.assert_array_equal(B, case["B"])
        np.testing.assert_array_equal(model.step(z, u, 0.05), np.ravel(case["step"]))
        nxt, Ad, Bd = model.step_with_jacobians(z, u, 0.05)
        np.testing.assert_array_equal(nxt, np.ravel(case["next"]))
        np.testing.assert_array_equal(Ad, case["Ad"])
        np.testing.assert_array_equal(Bd, case["Bd"])


def test_four_wheel_equals_cpp(reference):
    path, values = reference
    model = tm.FourWheelModel(tm.load_vehicle(path))
    state = model.initial_state(POINTS[0])
    for _ in range(2000):
        diag = model.step(state, throttle=0.3, brake=0.0, steer_cmd_rad=0.02, dt_s=1e-3)
    cpp = values["four_wheel"]
    np.testing.assert_array_equal(state.z, np.ravel(cpp["z"]))
    np.testing.assert_array_equal(state.omega, cpp["omega"])
    assert state.gear == cpp["gear"] and state.time_s == cpp["time_s"]
    assert diag["lateral_accel_mps2"] == cpp["lateral_accel_mps2"]
    assert diag["engine_rpm"] == cpp["engine_rpm"]


def central_difference(fun, x, h):
    """Columns d fun / d x_j by central differences with steps h_j."""
    cols = []
    for j in range(len(x)):
        e = np.zeros_like(x)
        e[j] = h[j]
        cols.append((fun(x + e) - fun(x - e)) / (2 * h[j]))
    return np.column_stack(cols)


# Central differences: truncation O(h^2 f''') and rounding O(eps |f| / h); h = 1e-5 (1 + |x|)
# puts both near 1e-10 relative, so 1e-6 relative to the largest entry is a wide margin.
FD_RTOL = 1e-6


def check_jacobian(analytic, numeric):
    scale = max(1.0, np.abs(numeric).max())
    np.testing.assert_allclose(analytic, numeric, rtol=0, atol=FD_RTOL * scale)


@pytest.mark.parametrize("heading", ["yaw_rate_state", "kinematic"])
@pytest.mark.parametrize("k", [0, 1])
def test_bicycle_jacobians_against_finite_differences(heading, k):
    model = tm.BicycleModel(tm.default_truck(), heading=heading)
    z, u = POINTS[k], INPUTS[k]
    A, B = model.jacobians(z, u)
    hz = 1e-5 * (1 + np.abs(z))
    hu = 1e-5 * (1 + np.abs(u))
    check_jacobian(A, central_difference(lambda x: model.f(x, u), z, hz))
    check_jacobian(B, central_difference(lambda x: model.f(z, x), u, hu))


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_discrete_jacobians_against_finite_differences(integrator):
    model = tm.BicycleModel(tm.default_truck(), integrator=integrator)
    z, u, dt = POINTS[0], INPUTS[0], 0.05
    nxt, Ad, Bd = model.step_with_jacobians(z, u, dt)
    np.testing.assert_array_equal(nxt, model.step(z, u, dt))
    hz = 1e-5 * (1 + np.abs(z))
    hu = 1e-5 * (1 + np.abs(u))
    check_jacobian(Ad, central_difference(lambda x: model.step(x, u, dt), z, hz))
    check_jacobian(Bd, central_difference(lambda x: model.step(z, x, dt), u, hu))


def test_euler_step_is_z_plus_dt_f():
    model = tm.BicycleModel(tm.default_truck(), integrator="euler")
    z, u = POINTS[0], INPUTS[0]
    np.testing.assert_allclose(model.step(z, u, 0.05), z + 0.05 * model.f(z, u), rtol=1e-15,
                               atol=1e-15)


def test_bicycle_straight_ahead_has_no_lateral_motion():
    """No steering, no lateral speed or yaw: no lateral force, the truck goes straight."""
    model = tm.BicycleModel(tm.default_truck())
    z = np.array([0, 0, 0, 12.0, 0, 0])
    f = model.f(z, np.array([0.3, 0.0]))
    assert f[0] == pytest.approx(12.0) and f[1] == 0.0 and f[2] == 0.0
    assert f[4] == 0.0 and f[5] == 0.0
    assert f[3] == pytest.approx(0.3)  # eq. 5.1: F_x = m a + F_r + F_a, so v_x_dot = a


def test_left_steer_turns_left():
    model = tm.BicycleModel(tm.default_truck())
    f = model.f(np.array([0, 0, 0, 12.0, 0, 0]), np.array([0.0, 0.05]))
    assert f[5] > 0  # yaw acceleration to the left


def test_four_wheel_loads_and_rest():
    vehicle = tm.default_truck()
    model = tm.FourWheelModel(vehicle)
    state = model.initial_state(np.zeros(6))
    assert sum(model.wheel_loads(state)) == pytest.approx(vehicle.mass_kg * 9.81, rel=1e-12)
    for _ in range(500):
        model.step(state, brake=0.2)
    np.testing.assert_allclose(state.z, np.zeros(6), atol=1e-9)
    assert state.time_s == pytest.approx(0.5)


def test_four_wheel_state_copy_is_independent():
    model = tm.FourWheelModel(tm.default_truck())
    state = model.initial_state(POINTS[0])
    saved = state.copy()
    model.step(state, throttle=0.5)
    assert state.time_s > saved.time_s
    assert saved.time_s == 0.0
