#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Sweeps one controller weight over a scenario and plots what it does (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/sweep_weight.py \
        --scenario scenarios/lane_change.yaml --plant bicycle --out sweep.png

For each value of the steering weight R[1] (default) or another diagonal weight, the scenario
runs once (in threads: the runs release the GIL); the figure shows the lane-change metrics
against the weight and the lateral error over time of every run.
"""
import argparse
import concurrent.futures
import sys

import numpy as np

import truckmpc as tm

WEIGHTS = {  # name -> (MpcSettings field, index)
    "r_steer": ("r_diag", 1),
    "r_accel": ("r_diag", 0),
    "q_y": ("q_diag", 1),
    "q_psi": ("q_diag", 2),
    "rate_steer": ("rate_weight_diag", 1),
}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=tm.data_path("scenarios/lane_change.yaml"))
    p.add_argument("--plant", default="bicycle", choices=["bicycle", "four-wheel"])
    p.add_argument("--weight", default="r_steer", choices=sorted(WEIGHTS))
    p.add_argument("--values", type=float, nargs="+",
                   default=[1.0, 3.0, 10.0, 30.0, 100.0, 300.0])
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (threads)")
    p.add_argument("--out", default="sweep_weight.png", help="the PNG to write")
    return p.parse_args(argv)


def sweep(scenario, plant, weight, values, jobs):
    """One run per value: the scenario's first run with the weight set to the value."""
    field, index = WEIGHTS[weight]
    runs = []
    for value in values:
        run = tm.load_scenario(scenario, plant=plant).runs[0]
        diag = np.array(getattr(run.spec.controller, field), dtype=float)
        diag[index] = value
        setattr(run.spec.controller, field, diag)
        runs.append(run)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(tm.run, runs))


def plot(results, weight, values, out, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summaries = [r.summary for r in results]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    ax = axes[0]
    ax.semilogx(values, [s["manoeuvre"]["lateral_error_max_m"] for s in summaries], "o-",
                label="max |lateral error|, manoeuvre")
    ax.semilogx(values, [s["manoeuvre"]["lateral_error_mean_m"] for s in summaries], "s-",
                label="mean |lateral error|, manoeuvre")
    ax.set_xlabel(weight)
    ax.set_ylabel("[m]")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    ax = axes[1]
    ax.semilogx(values, [s["max_lateral_accel_mps2"] for s in summaries], "o-")
    ax.set_xlabel(weight)
    ax.set_ylabel("max |a_y| [m/s^2]")
    ax.grid(True, which="both", alpha=0.3)
    ax = axes[2]
    for value, result in zip(values, results):
        trace = result.trace_arrays()
        ax.plot(trace["t_s"], trace["lateral_error_m"], label=f"{weight} = {value:g}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("lateral error [m]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main(argv):
    args = parse_args(argv)
    results = sweep(args.scenario, args.plant, args.weight, args.values, args.jobs)
    for value, result in zip(args.values, results):
        s = result.summary
        print(f"{args.weight} = {value:8g}: lateral max {s['lateral_error_max_m']:.3f} m, "
              f"|a_y| max {s['max_lateral_accel_mps2']:.2f} m/s^2, QP failures "
              f"{s['qp_failures']}, end {result.end}")
    plot(results, args.weight, args.values, args.out, results[0].name.rsplit("/", 1)[0])
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
