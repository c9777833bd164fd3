# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""truckmpc: Model Predictive Control of an autonomous heavy truck, from Python.

The C++ library (vehicle models, controller, QP solver, scenario files, simulator) through
pybind11, with numpy arrays in and out. See docs/python.md.

    import truckmpc as tm
    scenario = tm.load_scenario(tm.data_path("scenarios/turn.yaml"), plant="bicycle")
    result = tm.run(scenario.runs[0])
    result.summary          # dict: summary.json
    result.trace            # pandas DataFrame if pandas is installed, else dict of numpy arrays

Bad input raises truckmpc.Error (a ValueError) whose message is the CLI's: the file, the
dotted field and what is allowed.
"""

import json as _json

import numpy as _np

from ._core import (  # noqa: F401  (the public API)
    BicycleModel,
    BicycleOptions,
    Error,
    FourWheelModel,
    FourWheelState,
    MpcController,
    MpcResult,
    MpcSettings,
    OtherVehicle,
    QpProblem,
    QpResult,
    QpSettings,
    QpsModel,
    RunResult,
    RunSpec,
    ScenarioFile,
    ScenarioRun,
    Vehicle,
    data_path,
    default_truck,
    load_scenario,
    load_vehicle,
    montecarlo_record,
    read_qps,
    run,
    run_all,
    software_version,
    sweep_record,
    write_qps,
)
from . import _core

Error.__module__ = "truckmpc"

__all__ = [
    "BicycleModel", "BicycleOptions", "Error", "FourWheelModel", "FourWheelState",
    "MpcController", "MpcResult", "MpcSettings", "OtherVehicle", "QpProblem", "QpResult",
    "QpSettings", "QpsModel", "RunResult", "RunSpec", "ScenarioFile", "ScenarioRun", "Vehicle",
    "data_path", "default_truck", "load_scenario", "load_vehicle", "montecarlo_record", "read_qps",
    "run", "run_all", "run_file", "software_version", "solve_qp", "sweep_record", "write_qps",
]


def _summary(self):
    """summary.json as a dict (the same keys and values as the CLI's file)."""
    return _json.loads(self.summary_json())


def _timing(self):
    """timing.json as a dict (wall-clock figures; not deterministic)."""
    return _json.loads(self.timing_json())


def _trace(self):
    """The trace: a pandas DataFrame when pandas is importable, else a dict of numpy arrays."""
    arrays = self.trace_arrays()
    try:
        import pandas
    except ImportError:
        return arrays
    return pandas.DataFrame(arrays)


RunResult.summary = property(_summary)
RunResult.timing = property(_timing)
RunResult.trace = property(_trace)


def run_file(path, plant=None, horizon=0, seed=None, variant="", vehicle=""):
    """Loads a scenario file (the options of `truckmpc run`) and runs every run in it.

    Returns the list of RunResult, in the file's order (variants x plants).
    """
    scenario = load_scenario(path, plant=plant, horizon=horizon, seed=seed, variant=variant,
                             vehicle=vehicle)
    return run_all(scenario.runs)


def solve_qp(H, f=None, C=None, l_c=None, u_c=None, l=None, u=None, A_eq=None, b_eq=None,
             settings=None, **settings_kwargs):
    """Solves min 1/2 x'Hx + f'x s.t. A_eq x = b_eq, l_c <= C x <= u_c, l <= x <= u.

    H may also be a QpProblem (then the arrays must be omitted). Omitted arrays mean no
    constraint; +-inf bounds are no bound. Settings: a QpSettings or its fields as keywords.
    Returns a QpResult (status, x, y_eq, y_c, y_bounds, objective, residuals, iterations).
    """
    if isinstance(H, QpProblem):
        if any(a is not None for a in (f, C, l_c, u_c, l, u, A_eq, b_eq)):
            raise Error("solve_qp: give a QpProblem or the arrays, not both")
        problem = H
    else:
        def arr(a):
            return None if a is None else _np.asarray(a, dtype=float)

        def rows(a):  # a single row may be given as a 1-D array
            return None if a is None else _np.atleast_2d(arr(a))
        problem = QpProblem(_np.atleast_2d(arr(H)), arr(f), rows(C), arr(l_c), arr(u_c), arr(l),
                            arr(u), rows(A_eq), arr(b_eq))
    if settings is None:
        settings = QpSettings(**settings_kwargs)
    elif settings_kwargs:
        raise Error("solve_qp: give settings or keywords, not both")
    return _core.solve_qp(problem, settings)
