# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The example sweep runs and writes its PNG; its runs are the ones of the edited settings."""
import os
import subprocess
import sys

import pytest

import truckmpc as tm
from conftest import SOURCE_DIR, source

EXAMPLE = os.path.join(SOURCE_DIR, "python", "examples", "sweep_weight.py")


def test_sweep_example_writes_png(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "sweep.png"
    p = subprocess.run([sys.executable, EXAMPLE, "--scenario", source("scenarios/lane_change.yaml"),
                        "--values", "3", "30", "--jobs", "2", "--out", str(out)],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    lines = [l for l in p.stdout.splitlines() if l.startswith("r_steer =")]
    assert len(lines) == 2
    with open(out, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_sweep_threads_equal_sequential_runs():
    """Runs in threads (the GIL released) give the same results as one after the other."""
    sys.path.insert(0, os.path.dirname(EXAMPLE))
    import sweep_weight
    values = [5.0, 50.0]
    threaded = sweep_weight.sweep(source("scenarios/turn.yaml"), "bicycle", "r_steer", values, 2)
    for value, result in zip(values, threaded):
        run = tm.load_scenario(source("scenarios/turn.yaml"), plant="bicycle").runs[0]
        run.spec.controller.r_diag = [run.spec.controller.r_diag[0], value]
        assert tm.run(run).summary == result.summary
    assert threaded[0].summary != threaded[1].summary
