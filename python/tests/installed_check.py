# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Run by the test python_install: the installed package is the one imported, and it works."""
import json
import os
import sys

import truckmpc as tm

site = os.path.realpath(sys.argv[1])
where = os.path.realpath(tm.__file__)
if not where.startswith(site + os.sep):
    sys.exit(f"imported {where}, not the installed package under {site}")
core = os.path.realpath(tm._core.__file__)
if not core.startswith(site + os.sep):
    sys.exit(f"imported the extension {core}, not the installed one under {site}")
truck = tm.default_truck()
scenario = tm.load_scenario(tm.data_path("scenarios/straight.yaml"), plant="bicycle")
result = tm.run(scenario.runs[0])
if result.end != "completed" or result.summary["control_steps"] <= 0:
    sys.exit(f"the installed package ran {result.name}: end {result.end}")
# What a Dask worker with the installed module runs (docs/sweeps.md).
record = json.loads(tm.sweep_record(tm.data_path("tests/data/sweeps/small_sweep.yaml"), 3))
if record["kind"] != "sweep" or record["run_index"] != 3:
    sys.exit(f"the installed package's sweep_record gave {record}")
print(f"installed truckmpc at {where} ran {result.name} ({truck.name}) and run 3 of a sweep")
