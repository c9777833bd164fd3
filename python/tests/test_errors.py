# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Bad input raises truckmpc.Error (a ValueError) with exactly the CLI's message."""
import numpy as np
import pytest

import truckmpc as tm
from conftest import source


def cli_message(process, command):
    """The CLI's message: its one stderr line after 'truckmpc <command>: error: '."""
    assert process.returncode == 2, (process.returncode, process.stderr)
    prefix = f"truckmpc {command}: error: "
    assert process.stderr.startswith(prefix) and process.stderr.endswith("\n"), process.stderr
    line = process.stderr[len(prefix):-1]
    assert "\n" not in line
    return line


def edited(tmp_path, relative, old, new):
    """A copy of a shipped file with one text replacement."""
    with open(source(relative)) as f:
        text = f.read()
    assert old in text, old
    path = tmp_path / relative.split("/")[-1]
    path.write_text(text.replace(old, new, 1))
    return path


def test_error_is_value_error():
    assert issubclass(tm.Error, ValueError)
    assert tm.Error.__module__ == "truckmpc" and tm.Error.__name__ == "Error"


def test_missing_scenario_file(cli, tmp_path):
    path = tmp_path / "missing.yaml"
    with pytest.raises(tm.Error) as e:
        tm.load_scenario(str(path))
    assert str(e.value) == cli_message(cli("run", path, "--out", tmp_path / "o"), "run")
    assert str(path) in str(e.value)


def test_scenario_field_out_of_range(cli, tmp_path):
    path = edited(tmp_path, "scenarios/straight.yaml", "controller:",
                  "controller:\n  horizon: 0")
    with pytest.raises(tm.Error) as e:
        tm.load_scenario(str(path))
    message = str(e.value)
    assert message == cli_message(cli("run", path, "--out", tmp_path / "o"), "run")
    assert str(path) in message and "controller.horizon" in message


def test_scenario_unknown_key(cli, tmp_path):
    path = edited(tmp_path, "scenarios/turn.yaml", "speed:", "sped: 3\nspeed:")
    with pytest.raises(ValueError) as e:
        tm.load_scenario(str(path))
    assert str(e.value) == cli_message(cli("run", path, "--out", tmp_path / "o"), "run")
    assert "sped" in str(e.value)


def test_scenario_nested_wrong_type(cli, tmp_path):
    path = edited(tmp_path, "scenarios/lane_change.yaml", "lane_width_m: 3.5",
                  "lane_width_m: wide")
    with pytest.raises(tm.Error) as e:
        tm.load_scenario(str(path))
    assert str(e.value) == cli_message(cli("run", path, "--out", tmp_path / "o"), "run")
    assert "road.lane_width_m" in str(e.value)


def test_vehicle_field_out_of_range(cli, tmp_path):
    path = edited(tmp_path, "vehicles/thesis_truck.yaml", "mass_kg: 17130", "mass_kg: -1")
    with pytest.raises(tm.Error) as e:
        tm.load_vehicle(str(path))
    message = str(e.value)
    assert message == cli_message(cli("demo", "--vehicle", path), "demo")
    assert str(path) in message and "mass_kg" in message


def test_missing_vehicle_file(cli, tmp_path):
    path = tmp_path / "none.yaml"
    with pytest.raises(tm.Error) as e:
        tm.load_vehicle(str(path))
    assert str(e.value) == cli_message(cli("demo", "--vehicle", path), "demo")


def test_malformed_qps(cli, tmp_path):
    path = tmp_path / "bad.QPS"
    path.write_text("NAME BAD\nROWS\n N obj\nCOLUMNS\n x obj notanumber\nENDATA\n")
    with pytest.raises(tm.Error) as e:
        tm.read_qps(str(path))
    message = str(e.value)
    assert message == cli_message(cli("qp", path), "qp")
    assert message.startswith(f"{path}:5:")


def test_bad_settings_name_the_field():
    with pytest.raises(tm.Error, match="horizon"):
        tm.MpcController(tm.default_truck(), tm.MpcSettings(horizon=0))
    with pytest.raises(tm.Error, match="unknown setting 'horizn'"):
        tm.MpcSettings(horizn=3)
    with pytest.raises(tm.Error, match="plant"):
        tm.load_scenario(source("scenarios/straight.yaml"), plant="tricycle")
    with pytest.raises(tm.Error, match="seed"):
        tm.load_scenario(source("scenarios/straight.yaml"), seed=-1)


def test_bad_arrays_name_the_argument():
    controller = tm.MpcController(tm.default_truck(), tm.MpcSettings(horizon=5))
    with pytest.raises(tm.Error, match=r"z_ref must have shape \(6, 6\), got \(5, 6\)"):
        controller.step(np.zeros(6), np.zeros((5, 6)), np.zeros((6, 2)))
    with pytest.raises(tm.Error, match="f must have n = 2 entries"):
        tm.solve_qp(np.eye(2), [1.0, 2.0, 3.0])
    with pytest.raises(tm.Error, match="H must be square"):
        tm.solve_qp(np.ones((2, 3)))


def test_four_wheel_bad_time_step():
    model = tm.FourWheelModel(tm.default_truck())
    state = model.initial_state(np.array([0, 0, 0, 10.0, 0, 0]))
    before = state.z.copy()
    with pytest.raises(tm.Error, match="dt_s"):
        model.step(state, dt_s=-1e-3)
    np.testing.assert_array_equal(state.z, before)
