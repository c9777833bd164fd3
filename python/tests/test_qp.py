# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The QP solver on numpy arrays against closed forms, and QPS read/write."""
import json

import numpy as np
import pytest

import truckmpc as tm
from conftest import source


def test_unconstrained_is_newton_step():
    rng = np.random.default_rng(3)
    M = rng.standard_normal((5, 5))
    H = M @ M.T + 5 * np.eye(5)
    f = rng.standard_normal(5)
    r = tm.solve_qp(H, f)
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, np.linalg.solve(H, -f), rtol=1e-10, atol=1e-12)
    x = r.x
    assert r.objective == pytest.approx(0.5 * x @ H @ x + f @ x, rel=1e-12)


def test_bound_active_closed_form():
    """min (x1 - 1)^2 + 2 (x2 - 2)^2 s.t. x2 <= 1: x = (1, 1), the bound's multiplier is 4."""
    H = np.diag([2.0, 4.0])
    f = np.array([-2.0, -8.0])
    r = tm.solve_qp(H, f, u=[np.inf, 1.0])
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-12)
    # H x + f + y_bounds = 0; an active upper bound has y >= 0.
    np.testing.assert_allclose(r.y_bounds, [0.0, 4.0], atol=1e-12)
    assert r.working_set["bounds"] == [0, 2]


def test_equality_is_projection():
    """min 1/2 ||x - c||^2 s.t. a'x = b: x = c + a (b - a'c) / a'a, y = -(b - a'c) / a'a."""
    c = np.array([1.0, -2.0, 0.5])
    a = np.array([1.0, 2.0, -1.0])
    b = 3.0
    r = tm.solve_qp(np.eye(3), -c, A_eq=a, b_eq=[b])
    t = (b - a @ c) / (a @ a)
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, c + t * a, atol=1e-12)
    np.testing.assert_allclose(r.y_eq, [-t], atol=1e-12)


def test_two_sided_row_closed_form():
    """min 1/2 ||x||^2 - (3, 3)'x s.t. 1 <= x1 + x2 <= 2: on the upper side, x = (1, 1)."""
    r = tm.solve_qp(np.eye(2), [-3.0, -3.0], C=[[1.0, 1.0]], l_c=[1.0], u_c=[2.0])
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, [1.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(r.y_c, [2.0], atol=1e-12)  # x - (3, 3) + (1, 1) y = 0
    assert r.working_set["rows"] == [2]


def test_infeasible_bounds():
    r = tm.solve_qp(np.eye(2), [0.0, 0.0], C=[[1.0, 0.0], [1.0, 0.0]], l_c=[1.0, -np.inf],
                    u_c=[np.inf, 0.0])
    assert r.status == "infeasible"


def test_settings_keywords_and_iteration_limit():
    n = 6
    r = tm.solve_qp(np.eye(n), -10 * np.ones(n), u=np.ones(n), max_iterations=2)
    assert r.status == "iteration_limit"
    r = tm.solve_qp(np.eye(n), -10 * np.ones(n), u=np.ones(n),
                    settings=tm.QpSettings(max_iterations=100))
    assert r.status == "solved"
    np.testing.assert_allclose(r.x, np.ones(n), atol=1e-12)


def test_qps_round_trip(tmp_path):
    rng = np.random.default_rng(5)
    M = rng.standard_normal((4, 4))
    problem = tm.QpProblem(M @ M.T + np.eye(4), rng.standard_normal(4),
                           C=rng.standard_normal((2, 4)), l_c=[-1.0, -np.inf], u_c=[1.0, 0.5],
                           l=-2 * np.ones(4), u=2 * np.ones(4))
    path = tmp_path / "p.QPS"
    tm.write_qps(str(path), problem, "ROUNDTRIP")
    back = tm.read_qps(str(path))
    assert back.name == "ROUNDTRIP"
    p = back.problem
    np.testing.assert_allclose(p.H, problem.H, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(p.f, problem.f, rtol=1e-15)
    np.testing.assert_allclose(p.C, problem.C, rtol=1e-15)
    np.testing.assert_allclose(tm.solve_qp(p).x, tm.solve_qp(problem).x, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name", ["HS21", "HS35", "GENHS28", "QAFIRO"])
def test_maros_meszaros_as_cli(cli, name):
    """A published test problem read and solved from Python gives the CLI's result."""
    path = source(f"tests/data/maros_meszaros/{name}.QPS")
    p = cli("qp", path)
    assert p.returncode == 0, p.stderr
    expected = json.loads(p.stdout)
    r = tm.solve_qp(tm.read_qps(path).problem)
    assert r.status == expected["status"] == "solved"
    assert r.objective == expected["objective"]
    assert r.iterations == expected["iterations"]
