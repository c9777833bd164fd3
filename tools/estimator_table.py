#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Estimator comparison table: five seeds per group of variants of a scenario file.

Runs `truckmpc run FILE --variant V --plant four-wheel` for each group's variants (the group
name with SEED replaced by 1 ... 5), reads summary.json and trace.csv, and prints one Markdown
row per group: Δy mean (seeds' mean / worst), Δy max, max |a_y| (every plant step), max |a_y| of
the control instants from 5 s on, max |a_x|, the estimate's cross-track, heading and yaw-rate
RMS, and the NIS ranges of the GNSS positions and the gyro (docs/estimator.md, "Results"):
  /usr/bin/python3 tools/estimator_table.py scenarios/noise.yaml OUT \\
      ekf_sigma_0.5_seed_SEED ekfdyn_sigma_0.5_seed_SEED
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys


def measure(exe, scenario, variant, out):
    subprocess.run([exe, "run", scenario, "--variant", variant, "--plant", "four-wheel",
                    "--out", out, "--no-plots"], check=True, capture_output=True)
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    e = s["estimation"]
    ay5 = 0.0
    with open(os.path.join(out, "trace.csv")) as f:
        for r in csv.DictReader(f):
            if float(r["t_s"]) >= 5.0:
                ay5 = max(ay5, abs(float(r["lateral_accel_mps2"])))
    nan = float("nan")
    return dict(mean=s["lateral_error_mean_m"], max=s["lateral_error_max_m"],
                ay=s["max_lateral_accel_mps2"], ay5=ay5, ax=s["max_abs_long_accel_mps2"],
                cross=e["cross_track_rms_m"], psi=e["heading_rms_rad"], r=e["yaw_rate_rms_rad_s"],
                nis=e.get("gnss_position", {}).get("nis_mean", nan),
                gnis=e.get("gyro", {}).get("nis_mean", nan),
                grej=e.get("gyro", {}).get("rejected", 0))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("out", help="folder for the runs' outputs")
    ap.add_argument("groups", nargs="+", help="variant names with SEED for the seed")
    ap.add_argument("--truckmpc", default="./build/truckmpc")
    a = ap.parse_args()
    print("| group | Δy mean | Δy max | max \\|a_y\\| | \\|a_y\\| after 5 s | max \\|a_x\\| | "
          "cross-track RMS | heading RMS | yaw-rate RMS | NIS position | NIS gyro | gyro rejected |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for g in a.groups:
        rs = [measure(a.truckmpc, a.scenario, g.replace("SEED", str(k)),
                      os.path.join(a.out, g.replace("SEED", str(k)))) for k in range(1, 6)]
        m = lambda k: sum(r[k] for r in rs) / len(rs)
        w = lambda k: max(r[k] for r in rs)
        lo = lambda k: min(r[k] for r in rs)
        gyro = "–" if math.isnan(w("gnis")) else f"{lo('gnis'):.2f}–{w('gnis'):.2f}"
        print(f"| {g} | {m('mean'):.3f} / {w('mean'):.3f} m | {w('max'):.3f} m | {w('ay'):.2f} | "
              f"{w('ay5'):.2f} | {w('ax'):.2f} | {m('cross'):.3f} / {w('cross'):.3f} m | "
              f"{m('psi'):.4f} / {w('psi'):.4f} rad | {m('r'):.4f} rad/s | "
              f"{lo('nis'):.2f}–{w('nis'):.2f} | {gyro} | {sum(r['grej'] for r in rs)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
