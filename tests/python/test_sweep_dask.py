# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""`truckmpc sweep` on a Dask LocalCluster against the local thread pool, a worker killed
mid-sweep, and an interrupted local sweep resumed (docs/sweeps.md).

Run by ctest (sweep_dask): /usr/bin/python3 -m pytest tests/python/test_sweep_dask.py, with
TRUCKMPC_CLI naming the built executable.
"""
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import pytest
from distributed import Client, LocalCluster

HERE = os.path.dirname(os.path.abspath(__file__))
SWEEP = os.path.join(HERE, "..", "data", "sweeps", "small_sweep.yaml")
RUNS = 24  # 3 x 2 x 4
CLI = os.environ.get("TRUCKMPC_CLI", os.path.join(HERE, "..", "..", "build", "truckmpc"))


def rows(db):
    """Every stored run: (run_index, run_key, params_json, summary_json, metrics)."""
    con = sqlite3.connect(db)
    out = []
    for rid, idx, key, params, summary in con.execute(
            "SELECT r.id, b.run_index, r.run_key, r.params_json, r.summary_json "
            "FROM batch_members b JOIN runs r ON r.id = b.run_id ORDER BY b.run_index"):
        metrics = con.execute("SELECT name, value FROM metrics WHERE run_id = ? ORDER BY name",
                              (rid,)).fetchall()
        out.append((idx, key, params, summary, metrics))
    n_runs = con.execute("SELECT count(*) FROM runs").fetchone()[0]
    con.close()
    return out, n_runs


def sweep(out, *extra, check=True):
    return subprocess.run([CLI, "sweep", SWEEP, "--out", str(out), "--no-plots", *extra],
                          capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def local_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    sweep(out, "--jobs", "2")
    got, n = rows(out / "results.sqlite")
    assert n == RUNS and [r[0] for r in got] == list(range(RUNS))
    return got


@pytest.fixture
def cluster():
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    yield c
    c.close()


# Built with the Python module (build/python next to the executable): every task runs in the
# worker's own process.
MODULE = os.environ.get("TRUCKMPC_PYTHON_MODULE", "1") == "1"
IN_PROCESS = (f"{RUNS} in the workers' processes)" if MODULE
              else f"0 in the workers' processes, {RUNS} as subprocesses)")


def test_dask_results_equal_local_bit_for_bit(local_rows, cluster, tmp_path):
    done = sweep(tmp_path, "--scheduler", cluster.scheduler_address)
    assert "24 run now" in done.stdout, done.stdout + done.stderr
    assert IN_PROCESS in done.stdout, done.stdout
    got, n = rows(tmp_path / "results.sqlite")
    assert n == RUNS
    # The summaries are the text the runs wrote (doubles in round-trip form) and the metrics the
    # REAL columns: equal as text and as floats, so equal bit for bit.
    assert got == local_rows


def test_a_killed_worker_loses_no_run_and_repeats_none(local_rows, cluster, tmp_path):
    proc = subprocess.Popen([CLI, "sweep", SWEEP, "--out", str(tmp_path), "--no-plots",
                             "--scheduler", cluster.scheduler_address],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    with Client(cluster.scheduler_address) as client:
        # Wait until a worker is running a task of the sweep, then kill that worker's process.
        victim = None
        deadline = time.time() + 60
        while victim is None and time.time() < deadline and proc.poll() is None:
            for addr, tasks in client.processing().items():
                if tasks:
                    victim = addr
                    break
            time.sleep(0.02)
        assert victim is not None, "no task ever ran"
        pid = client.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
    out, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, out + err
    # At least the victim's task ran twice; the runs that completed ran in the workers.
    assert IN_PROCESS in out, out
    got, n = rows(tmp_path / "results.sqlite")
    assert n == RUNS  # the unique run_key would make a second insert fail the sweep
    assert [r[0] for r in got] == list(range(RUNS))
    assert got == local_rows


def _leaves(tree, prefix=""):
    """The dotted keys of a nested configuration and their values."""
    for k, v in tree.items():
        if isinstance(v, dict):
            yield from _leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


def test_the_advised_dask_settings_are_dasks_and_change_no_result(local_rows, tmp_path):
    # tools/dask/truckmpc.yaml, read as DASK_CONFIG=tools/dask would have Dask read it: every key
    # is one Dask has (a misspelt key would be ignored silently), the workers run with it, and
    # the results stay bit for bit those of the local pool.
    import dask
    folder = os.path.join(HERE, "..", "..", "tools", "dask")
    settings = dict(_leaves(dask.config.collect(paths=[folder], env={})))
    assert settings, folder
    missing = object()
    unknown = [k for k in settings if dask.config.get(k, default=missing) is missing]
    assert not unknown, unknown
    with dask.config.set(settings), LocalCluster(n_workers=2, threads_per_worker=1,
                                                 processes=True, dashboard_address=None) as c:
        with Client(c) as client:
            for key, value in settings.items():
                assert set(client.run(dask.config.get, key).values()) == {value}, key
        done = sweep(tmp_path, "--scheduler", c.scheduler_address)
    assert IN_PROCESS in done.stdout, done.stdout
    got, n = rows(tmp_path / "results.sqlite")
    assert n == RUNS and got == local_rows


def test_without_the_module_the_tasks_run_the_executable(local_rows, tmp_path, monkeypatch):
    # An executable without build/python beside it and workers that cannot import truckmpc
    # (started without PYTHONPATH): each task runs `truckmpc sweep FILE --index I --record`,
    # with the same results.
    # (Spawned workers get this process's sys.path: none of its folders may hold the module.)
    monkeypatch.delenv("PYTHONPATH", raising=False)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if not os.path.exists(
        os.path.join(p, "truckmpc", "__init__.py"))])
    exe = tmp_path / "bin" / "truckmpc"
    exe.parent.mkdir()
    shutil.copy2(CLI, exe)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        done = subprocess.run([str(exe), "sweep", SWEEP, "--out", str(tmp_path / "out"),
                               "--no-plots", "--scheduler", cluster.scheduler_address],
                              capture_output=True, text=True, check=True)
    assert f"0 in the workers' processes, {RUNS} as subprocesses)" in done.stdout, done.stdout
    got, n = rows(tmp_path / "out" / "results.sqlite")
    assert n == RUNS and got == local_rows


def test_an_interrupted_sweep_resumes_without_loss_or_repeat(local_rows, tmp_path):
    db = tmp_path / "results.sqlite"
    proc = subprocess.Popen([CLI, "sweep", SWEEP, "--out", str(tmp_path), "--no-plots",
                             "--jobs", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    stored = 0
    while time.time() < deadline and proc.poll() is None:
        if db.exists():
            try:
                stored = rows(db)[1]
            except sqlite3.OperationalError:  # the schema is being created
                stored = 0
            if stored >= 3:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before, n_before = rows(db)
    assert 3 <= n_before < RUNS, "the sweep was not interrupted mid-way"
    done = sweep(tmp_path, "--jobs", "2")
    assert f"{RUNS - n_before} run now, {n_before} already stored" in done.stdout, done.stdout
    got, n = rows(db)
    assert n == RUNS
    assert got == local_rows
    # A third run of the unchanged sweep runs nothing.
    assert f"0 run now, {RUNS} already stored" in sweep(tmp_path).stdout


def test_progress_bar_on_a_terminal_only_and_quiet_is_silent(tmp_path):
    import pty
    master, slave = pty.openpty()
    proc = subprocess.run([CLI, "sweep", SWEEP, "--out", str(tmp_path / "tty"), "--no-plots"],
                          stdout=subprocess.PIPE, stderr=slave, check=True)
    os.close(slave)
    bar = b""
    try:
        while True:
            chunk = os.read(master, 4096)
            if not chunk:
                break
            bar += chunk
    except OSError:  # the terminal's other end is closed
        pass
    os.close(master)
    text = bar.decode()
    assert f"{RUNS}/{RUNS} runs" in text and "runs/s" in text and "s left" in text, text
    assert b"24 run now" in proc.stdout
    # Not a terminal: no bar; --quiet: nothing at all.
    plain = sweep(tmp_path / "plain")
    assert plain.stderr == ""
    quiet = sweep(tmp_path / "quiet", "--quiet")
    assert quiet.stdout == "" and quiet.stderr == ""
