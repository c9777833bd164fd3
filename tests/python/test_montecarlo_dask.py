# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""`truckmpc montecarlo` on a Dask LocalCluster against the local thread pool, and a batch killed
mid-way resumed (docs/montecarlo.md, docs/sweeps.md): same runs.csv, summary.json and database
rows, bit for bit, with no run lost or repeated.

Run by ctest (montecarlo_dask): /usr/bin/python3 -m pytest tests/python/test_montecarlo_dask.py,
with TRUCKMPC_CLI naming the built executable.
"""
import os
import signal
import sqlite3
import subprocess
import time

import pytest
from distributed import LocalCluster

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "..", "scenarios", "randomized_traffic.yaml")
RUNS = 12
CLI = os.environ.get("TRUCKMPC_CLI", os.path.join(HERE, "..", "..", "build", "truckmpc"))
MODULE = os.environ.get("TRUCKMPC_PYTHON_MODULE", "1") == "1"
IN_PROCESS = (f"{RUNS} in the workers' processes)" if MODULE
              else f"0 in the workers' processes, {RUNS} as subprocesses)")


def montecarlo(out, *extra, check=True):
    done = subprocess.run([CLI, "montecarlo", SCENARIO, "--plant", "bicycle", "--seed", "2",
                           "--runs", str(RUNS), "--out", str(out), *extra],
                          capture_output=True, text=True, check=False)
    if check:
        assert done.returncode in (0, 4), done.stdout + done.stderr  # 4: a run collided
    return done


def outputs(out):
    """runs.csv, summary.json and every stored run (without its creation time)."""
    con = sqlite3.connect(out / "results.sqlite")
    stored = []
    for rid, idx, key, f, params, summary in con.execute(
            "SELECT r.id, b.run_index, r.run_key, r.scenario_file, r.params_json, r.summary_json "
            "FROM batch_members b JOIN runs r ON r.id = b.run_id ORDER BY b.run_index"):
        metrics = con.execute("SELECT name, value FROM metrics WHERE run_id = ? ORDER BY name",
                              (rid,)).fetchall()
        stored.append((idx, key, f, params, summary, metrics))
    n = con.execute("SELECT count(*) FROM runs").fetchone()[0]
    con.close()
    assert n == len(stored)  # every stored run is one of the batch, none twice
    return (out / "runs.csv").read_bytes(), (out / "summary.json").read_bytes(), stored


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    montecarlo(out, "--jobs", "2", "--quiet")
    got = outputs(out)
    assert [r[0] for r in got[2]] == list(range(RUNS))
    return got


@pytest.fixture(scope="module")
def cluster():
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield c
    c.close()


def test_dask_outputs_equal_local_bit_for_bit(local, cluster, tmp_path):
    done = montecarlo(tmp_path, "--scheduler", cluster.scheduler_address)
    assert f"({RUNS} run now, 0 already stored)" in done.stdout, done.stdout + done.stderr
    assert IN_PROCESS in done.stdout, done.stdout
    assert outputs(tmp_path) == local


def test_a_killed_batch_resumes_without_loss_or_repeat(local, cluster, tmp_path):
    db = tmp_path / "results.sqlite"
    proc = subprocess.Popen([CLI, "montecarlo", SCENARIO, "--plant", "bicycle", "--seed", "2",
                             "--runs", str(RUNS), "--out", str(tmp_path), "--jobs", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    stored = 0
    while time.time() < deadline and proc.poll() is None:
        if db.exists():
            try:
                con = sqlite3.connect(db)
                stored = con.execute("SELECT count(*) FROM runs").fetchone()[0]
                con.close()
            except sqlite3.OperationalError:  # the schema is being created
                stored = 0
            if stored >= 3:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (tmp_path / "runs.csv").exists(), "the batch was not interrupted mid-way"
    con = sqlite3.connect(db)
    n_before = con.execute("SELECT count(*) FROM runs").fetchone()[0]
    con.close()
    assert 3 <= n_before < RUNS
    # Resumed on the cluster: the stored runs are read back, the others run on the workers.
    done = montecarlo(tmp_path, "--scheduler", cluster.scheduler_address)
    assert f"({RUNS - n_before} run now, {n_before} already stored)" in done.stdout, done.stdout
    assert outputs(tmp_path) == local
    # Once more, locally: nothing left to run, the same files.
    done = montecarlo(tmp_path, "--jobs", "2")
    assert f"(0 run now, {RUNS} already stored)" in done.stdout, done.stdout
    assert outputs(tmp_path) == local
