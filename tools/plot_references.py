#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Plots the references written by `truckmpc references --out DIR`.

Usage: plot_references.py DIR
Reads DIR/reference_{paths,waypoints,control_points,roads,road_points}.csv and writes
DIR/reference_scenarios.png (paths, waypoints and Bezier control points of the straight, lane
change and turn, like thesis figures 4.2 and 6.1), DIR/reference_turn_speed.png (speed and
acceleration of the turn, like figure 4.4) and DIR/reference_roads.png (the smoothed real roads,
their curvature and speed profile).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    by = {}
    key = "scenario" if rows and "scenario" in rows[0] else "road"
    for r in rows:
        by.setdefault(r[key], []).append(r)
    return by


def col(rows, name):
    return [float(r[name]) for r in rows]


def main(out):
    paths = read(os.path.join(out, "reference_paths.csv"))
    wps = read(os.path.join(out, "reference_waypoints.csv"))
    cps = read(os.path.join(out, "reference_control_points.csv"))

    names = list(paths)
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 3.2 * len(names)))
    for ax, name in zip(axes, names):
        p, w = paths[name], wps[name]
        ax.plot(col(p, "x_m"), col(p, "y_m"), "k-", lw=1, label="path")
        step = max(1, len(w) // 60)  # every waypoint would be a solid line
        ax.plot(col(w, "x_m")[::step], col(w, "y_m")[::step], "o", ms=3, mfc="none",
                label=f"waypoints (every {step}th, T_s = 0.05 s)")
        inside = [r for r in w if r["in_manoeuvre"] == "1"]
        if inside:
            ax.plot(col(inside, "x_m"), col(inside, "y_m"), "-", color="tab:orange", lw=3,
                    alpha=0.5, label="manoeuvre window")
        if name in cps:
            ax.plot(col(cps[name], "x_m"), col(cps[name], "y_m"), "rs--", ms=5, lw=0.8,
                    label="Bezier control points")
        ax.set_title(name)
        ax.set_xlabel("X [m]")
        ax.set_ylabel("Y [m]")
        if name != "lane_change":
            ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "reference_scenarios.png"), dpi=110)
    plt.close(fig)

    if "turn" in wps:
        w = wps["turn"]
        t = col(w, "t_s")
        fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
        ax[0].plot(t, col(w, "vx_mps"))
        ax[0].set_ylabel("v_ref [m/s]")
        ax[1].plot(t, col(w, "a_mps2"))
        ax[1].set_ylabel("a_ref [m/s^2]")
        ax[2].plot(t, [v * v * abs(k) for v, k in zip(col(w, "vx_mps"), col(w, "curvature_1pm"))])
        ax[2].axhline(2.0, color="r", ls=":", lw=1)
        ax[2].set_ylabel("a_lat [m/s^2]")
        ax[3].plot(t, col(w, "delta_rad"))
        ax[3].set_ylabel("delta_ref [rad]")
        ax[3].set_xlabel("t [s]")
        inside = [float(r["t_s"]) for r in w if r["in_manoeuvre"] == "1"]
        for a in ax:
            a.grid(True, alpha=0.3)
            if inside:
                a.axvspan(inside[0], inside[-1], color="tab:orange", alpha=0.15)
        ax[0].set_title("turn: speed and acceleration references (shaded: the curve)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "reference_turn_speed.png"), dpi=110)
        plt.close(fig)

    roads_file = os.path.join(out, "reference_roads.csv")
    if os.path.exists(roads_file):
        roads = read(roads_file)
        raw = read(os.path.join(out, "reference_road_points.csv"))
        fig, axes = plt.subplots(len(roads), 2, figsize=(13, 4.2 * len(roads)))
        for row, name in zip(axes, roads):
            r = roads[name]
            row[0].plot(col(raw[name], "x_m"), col(raw[name], "y_m"), ".", ms=3, color="0.6",
                        label="CSV points")
            row[0].plot(col(r, "x_m"), col(r, "y_m"), "-", lw=1, label="smoothed")
            row[0].set_aspect("equal", adjustable="datalim")
            row[0].set_title(name)
            row[0].legend(fontsize=8)
            s = col(r, "s_m")
            row[1].plot(s, col(r, "curvature_1pm"), lw=0.8, label="curvature [1/m]")
            row[1].set_ylabel("curvature [1/m]")
            tw = row[1].twinx()
            tw.plot(s, col(r, "v_mps"), color="tab:green", lw=0.8)
            tw.set_ylabel("v_ref [m/s]", color="tab:green")
            row[1].set_xlabel("s [m]")
            row[1].grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "reference_roads.png"), dpi=90)
        plt.close(fig)
    print(f"wrote {out}/reference_*.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
