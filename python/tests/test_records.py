# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""truckmpc.sweep_record and truckmpc.montecarlo_record (what a Dask task runs in its worker's
process) against the CLI's `--index I --record`, byte for byte; the per-process cache notices an
edited file; bad input raises truckmpc.Error."""
import json
import shutil

import pytest

import truckmpc as tm
from conftest import source

SWEEP = source("tests/data/sweeps/small_sweep.yaml")
SCENARIO = source("scenarios/randomized_traffic.yaml")


@pytest.mark.parametrize("index", [0, 5, 23])
def test_sweep_record_is_the_clis_record(cli, index):
    done = cli("sweep", SWEEP, "--index", index, "--record")
    assert done.returncode == 0, done.stderr
    assert tm.sweep_record(SWEEP, index) + "\n" == done.stdout
    # Cached: a second call gives the same text.
    assert tm.sweep_record(SWEEP, index) + "\n" == done.stdout


def test_montecarlo_record_is_the_clis_record(cli):
    done = cli("montecarlo", SCENARIO, "--runs", 5, "--seed", 4, "--plant", "bicycle",
               "--index", 3, "--record")
    assert done.returncode == 0, done.stderr
    assert tm.montecarlo_record(SCENARIO, 4, 3, "bicycle") + "\n" == done.stdout
    record = json.loads(done.stdout)
    assert record["batch"] == "montecarlo:randomized_traffic/bicycle/seed=4"
    assert record["software_version"] == tm.software_version()


def test_an_edited_sweep_file_is_loaded_again(tmp_path):
    sweep = tmp_path / "sweep.yaml"
    text = open(SWEEP).read()
    shutil.copy(source("scenarios/straight.yaml"), tmp_path / "straight.yaml")
    sweep.write_text(text.replace("../../../scenarios/straight.yaml", "straight.yaml"))
    first = json.loads(tm.sweep_record(str(sweep), 0))
    sweep.write_text(text.replace("../../../scenarios/straight.yaml", "straight.yaml")
                     .replace("name: small_sweep", "name: edited_sweep"))
    second = json.loads(tm.sweep_record(str(sweep), 0))
    assert first["batch"] == "small_sweep" and second["batch"] == "edited_sweep"
    # The scenario it names is watched too: its hash is part of the record's key.
    (tmp_path / "straight.yaml").write_text(open(source("scenarios/straight.yaml")).read() + "\n")
    third = json.loads(tm.sweep_record(str(sweep), 0))
    assert third["scenario_sha256"] != second["scenario_sha256"]
    assert third["run_key"] != second["run_key"]


def test_bad_input_raises_the_clis_message(tmp_path):
    with pytest.raises(tm.Error, match=r"index 24 is out of range; allowed \[0, 23\]"):
        tm.sweep_record(SWEEP, 24)
    with pytest.raises(tm.Error, match="missing.yaml"):
        tm.sweep_record(str(tmp_path / "missing.yaml"), 0)
    with pytest.raises(tm.Error, match="field 'randomize' is missing"):
        tm.montecarlo_record(source("scenarios/straight.yaml"), 1, 0)
    with pytest.raises(tm.Error, match="--plant 'tricycle'"):
        tm.montecarlo_record(SCENARIO, 1, 0, "tricycle")
