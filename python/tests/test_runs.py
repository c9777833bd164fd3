# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Runs from Python against the CLI's outputs for the same inputs: summary.json identical,
trace.csv identical, and the trace's arrays equal to trace.csv's values."""
import json
import sys

import numpy as np
import pytest

import truckmpc as tm
from conftest import source

# (scenario file, plant): the road types of the suite's families, both plants, traffic.
CASES = [
    ("scenarios/straight.yaml", "bicycle"),
    ("scenarios/lane_change.yaml", "four-wheel"),
    ("scenarios/turn.yaml", "bicycle"),
    ("scenarios/cut_in.yaml", "bicycle"),
]

CSV_SIGNIFICANT_DIGITS = 9  # io::traceCsv prints with precision 9


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.genfromtxt(path, delimiter=",", skip_header=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def cli_run(cli, tmp_path, scenario, plant, *extra):
    out = tmp_path / "cli"
    p = cli("run", scenario, "--plant", plant, "--out", out, "--no-plots", *extra)
    assert p.returncode == 0, p.stderr
    return out


@pytest.mark.parametrize("scenario,plant", CASES)
def test_run_matches_cli(cli, tmp_path, scenario, plant):
    path = source(scenario)
    out = cli_run(cli, tmp_path, path, plant)
    loaded = tm.load_scenario(path, plant=plant)
    assert len(loaded.runs) == 1
    result = tm.run(loaded.runs[0])

    with open(out / "summary.json") as f:
        cli_summary_text = f.read()
    assert result.summary == json.loads(cli_summary_text)
    assert result.summary_json() == cli_summary_text
    with open(out / "trace.csv") as f:
        assert result.trace_csv() == f.read()

    # The arrays are the trace at full precision; trace.csv rounds to 9 significant digits.
    cli_trace = read_csv(out / "trace.csv")
    arrays = result.trace_arrays()
    assert set(cli_trace) <= set(arrays)
    rel = 0.5 * 10.0 ** (1 - CSV_SIGNIFICANT_DIGITS)
    for name, values in cli_trace.items():
        ours = np.asarray(arrays[name], dtype=float)
        assert ours.shape == values.shape, name
        np.testing.assert_array_equal(np.isnan(ours), np.isnan(values), err_msg=name)
        ok = ~np.isnan(values)
        np.testing.assert_allclose(ours[ok], values[ok], rtol=rel, atol=0, err_msg=name)


def test_written_outputs_identical_to_cli(cli, tmp_path):
    path = source("scenarios/turn.yaml")
    out = cli_run(cli, tmp_path, path, "bicycle")
    result = tm.run_file(path, plant="bicycle")[0]
    result.write(str(tmp_path / "py"))
    for name in ("summary.json", "trace.csv"):
        with open(out / name, "rb") as a, open(tmp_path / "py" / name, "rb") as b:
            assert a.read() == b.read(), name
    for name in ("timing.json", "timing.csv"):
        assert (tmp_path / "py" / name).stat().st_size > 0


def test_edited_weight_equals_cli_on_edited_file(cli, tmp_path):
    """A weight set from Python gives the run of a scenario file with that weight."""
    path = source("scenarios/lane_change.yaml")
    edited = tmp_path / "lane_change.yaml"
    with open(path) as f:
        text = f.read()
    assert "\ncontroller:\n" in text
    edited.write_text(text.replace("\ncontroller:\n", "\ncontroller:\n  r_diag: [1, 40]\n", 1))
    out = cli_run(cli, tmp_path, edited, "bicycle")

    run = tm.load_scenario(path, plant="bicycle").runs[0]
    default = tm.run(run).summary
    run.spec.controller.r_diag = np.array([1.0, 40.0])
    ours = tm.run(run).summary
    with open(out / "summary.json") as f:
        assert ours == json.load(f)
    assert ours["parameters"]["r_diag"] == [1.0, 40.0]
    assert ours["lateral_error_max_m"] != default["lateral_error_max_m"]


def test_variants_and_plants_in_file_order(cli, tmp_path):
    path = source("scenarios/offset_start.yaml")
    loaded = tm.load_scenario(path, plant="bicycle")
    assert len(loaded.runs) > 1
    runs = loaded.runs[:2]
    results = tm.run_all(runs)
    out = tmp_path / "cli"
    for run, result in zip(runs, results):
        p = cli("run", path, "--plant", "bicycle", "--variant", run.variant, "--out",
                out / run.variant, "--no-plots")
        assert p.returncode == 0, p.stderr
        with open(out / run.variant / "summary.json") as f:
            assert result.summary == json.load(f)
        assert result.name == run.name


def test_seed_and_horizon_overrides_as_cli(cli, tmp_path):
    path = source("scenarios/noise.yaml")
    variant = "sigma_0.2_seed_1"
    out = cli_run(cli, tmp_path, path, "four-wheel", "--seed", "7", "--horizon", "12",
                  "--variant", variant)
    run = tm.load_scenario(path, plant="four-wheel", seed=7, horizon=12, variant=variant).runs[0]
    assert run.spec.seed == 7 and run.spec.controller.horizon == 12
    with open(out / "summary.json") as f:
        assert tm.run(run).summary == json.load(f)


def test_trace_is_a_dict_without_pandas(monkeypatch):
    result = tm.run_file(source("scenarios/straight.yaml"), plant="bicycle")[0]
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` raises ImportError
    trace = result.trace
    assert isinstance(trace, dict)
    assert set(trace) == set(result.trace_arrays())


def test_trace_frame_or_dict():
    result = tm.run_file(source("scenarios/straight.yaml"), plant="bicycle")[0]
    arrays = result.trace_arrays()
    assert arrays["t_s"].dtype == np.float64 and arrays["gear"].dtype.kind == "i"
    assert arrays["fallback"].dtype == np.bool_
    n = result.summary["control_steps"]
    assert all(len(v) == n for v in arrays.values())
    trace = result.trace
    try:
        import pandas
    except ImportError:
        assert isinstance(trace, dict)
    else:
        assert isinstance(trace, pandas.DataFrame)
        assert list(trace.columns) == list(arrays)
        np.testing.assert_array_equal(trace["X_m"].to_numpy(), arrays["X_m"])


def test_vehicle_override():
    """vehicle= replaces the scenario's vehicle file (ScenarioOverrides::vehicle_file)."""
    path = source("scenarios/straight.yaml")
    vehicle = "vehicles/generic_4x2_rigid_truck.yaml"
    run = tm.load_scenario(path, plant="bicycle", vehicle=vehicle).runs[0]
    assert run.vehicle.name == tm.load_vehicle(tm.data_path(vehicle)).name
    assert run.vehicle.name != tm.load_scenario(path, plant="bicycle").runs[0].vehicle.name
    assert run.vehicle.mass_kg != tm.default_truck().mass_kg
