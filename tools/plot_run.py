# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Plot one simulator run, DIR/trace.csv, into PNGs in DIR (thesis figs 6.1-6.13).

Usage: /usr/bin/python3 tools/plot_run.py DIR   (gap.png only if some gap_m is finite;
solve_time.png from DIR/timing.csv, when present)
"""
import csv
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLUMNS = ("t_s,X_m,Y_m,psi_rad,vx_mps,vy_mps,yaw_rate_rad_s,X_ref_m,Y_ref_m,"
           "psi_ref_rad,vx_ref_mps,yaw_rate_ref_rad_s,a_cmd_mps2,delta_cmd_rad,"
           "a_ref_mps2,delta_ref_rad,lateral_error_m,longitudinal_error_m,"
           "lateral_accel_mps2,long_accel_mps2,gap_m,d_safe_m,"
           "qp_status,qp_iterations,fallback,gear,in_manoeuvre").split(",")
TIMING_COLUMNS = ("t_s", "controller_step_us")
GCDC_LAT_ACCEL = 2.0  # m/s^2, GCDC comfort limit on lateral acceleration
DPI = 110


class TraceError(Exception):
    """trace.csv is missing or malformed."""


def load_trace(path, columns=COLUMNS):
    """Return {column: float ndarray}; raise TraceError if missing/malformed."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise TraceError(f"cannot read {path}: {e.strerror}")
    if not rows:
        raise TraceError(f"{path} is empty")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        more = f" (+{len(missing) - 4} more)" if len(missing) > 4 else ""
        raise TraceError(f"{path}: header lacks {', '.join(missing[:4])}{more}")
    data = [r for r in rows[1:] if r]
    if not data:
        raise TraceError(f"{path} has a header but no data rows")
    values = np.empty((len(data), len(header)))
    for i, row in enumerate(data):
        if len(row) != len(header):
            raise TraceError(f"{path} line {i + 2}: {len(row)} fields, "
                             f"expected {len(header)}")
        for j, v in enumerate(row):
            try:
                values[i, j] = float(v)
            except ValueError:
                raise TraceError(f"{path} line {i + 2}: bad {header[j]} value {v!r}")
    return {c: values[:, header.index(c)] for c in columns}


def run_title(run_dir):
    """'scenario (plant)' from summary.json if usable, else the directory name."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
        return f"{s['scenario']} ({s['plant']})"
    except (OSError, ValueError, KeyError, TypeError):
        return os.path.basename(os.path.normpath(os.path.abspath(run_dir)))


def _span(*arrays):
    v = np.concatenate(arrays)
    v = v[np.isfinite(v)]
    return float(v.max() - v.min()) if v.size else 0.0


def set_time_xlim(ax, t):
    if _span(t) > 0:
        ax.set_xlim(np.nanmin(t), np.nanmax(t))


def shade_manoeuvre(ax, d):
    """Shade the time spans where in_manoeuvre == 1 (labelled once)."""
    t, on = d["t_s"], d["in_manoeuvre"] > 0.5
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
    dt = np.nanmedian(np.diff(t)) if len(t) > 1 else 0.0
    for k, (i0, i1) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(t[i0], t[i1 - 1] + dt, color="tab:orange", alpha=0.15,
                   lw=0, label="manoeuvre" if k == 0 else None)


def new_fig(nrows, title, t, height=3.0):
    """Stacked time-series axes sharing a time axis spanning the whole run."""
    fig, axes = plt.subplots(nrows, 1, figsize=(8, height * nrows),
                             sharex=True, squeeze=False)
    fig.suptitle(title)
    set_time_xlim(axes[0, 0], t)
    return fig, axes[:, 0]


def finish(fig, axes, run_dir, name, written, xlabel="time [s]"):
    for ax in axes:
        ax.grid(True, alpha=0.4)
        ax.ticklabel_format(axis="y", useOffset=False)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel(xlabel)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, name), dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    written.append(name)


def _load_columns(path):
    """A small numeric CSV with a header as {column: array}, or None when absent or malformed."""
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 3:
        return None
    try:
        cols = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float)
    except ValueError:
        print(f"plot_run.py: warning: {path} is malformed; not drawn", file=sys.stderr)
        return None
    return {name: cols[:, i] for i, name in enumerate(rows[0]) if i < cols.shape[1]}


def load_map_lane(run_dir):
    """Map roads: DIR/map_lane.csv (the map's lane centre) and DIR/map_lane_edges.csv (its
    edges, where the map has them)."""
    lane = _load_columns(os.path.join(run_dir, "map_lane.csv"))
    if lane is not None:
        edges = _load_columns(os.path.join(run_dir, "map_lane_edges.csv"))
        if edges is not None:
            lane.update(edges)
    return lane


def plot_path(d, title, run_dir, written):
    x, y, xr, yr = d["X_m"], d["Y_m"], d["X_ref_m"], d["Y_ref_m"]
    lane = load_map_lane(run_dir)
    sx, sy = _span(x, xr), _span(y, yr)
    flat = max(sx, sy) > 5 * max(min(sx, sy), 1e-9)  # equal aspect hides detail:
    # then add a second, stretched panel (a 3.5 m lane change over 200 m is flat)
    fig, axes = plt.subplots(2 if flat else 1, 1, figsize=(8, 7 if flat else 6),
                             squeeze=False)
    axes = axes[:, 0]
    fig.suptitle(f"Path vs reference: {title}")
    for ax in axes:
        if lane is not None:
            ax.plot(lane["x_m"], lane["y_m"], color="0.55", lw=0.9, label="map lane centre")
            if "left_x_m" in lane:
                for side in ("left", "right"):
                    ax.plot(lane[f"{side}_x_m"], lane[f"{side}_y_m"], color="0.3", lw=0.7,
                            ls=":", label="map lane edges" if side == "left" else None)
        ax.plot(xr, yr, "k--", lw=1.2, label="reference")
        ax.plot(x, y, "tab:blue", lw=1.5, label="vehicle")
        ax.plot(x[:1], y[:1], "go", ms=5, label="start")
        ax.set_xlabel("X [m]")
        ax.set_ylabel("Y [m]")
    axes[0].set_aspect("equal", adjustable="datalim")
    if flat:
        axes[0].set_title("equal aspect", fontsize="small")
        axes[1].set_title("axes stretched to show detail", fontsize="small")
    finish(fig, axes, run_dir, "path.png", written, xlabel="X [m]")


def series_fig(d, title, panels, height=3.0):
    """One stacked panel per (ylabel, [(column, fmt, label), ...]) vs time."""
    fig, axes = new_fig(len(panels), title, d["t_s"], height)
    for ax, (ylabel, lines) in zip(axes, panels):
        for key, fmt, label in lines:
            ax.plot(d["t_s"], d[key], fmt, label=label)
        ax.set_ylabel(ylabel)
        shade_manoeuvre(ax, d)
    return fig, axes


def plot_all(d, title, run_dir):
    written = []
    t = d["t_s"]
    plot_path(d, title, run_dir, written)

    fig, ax = series_fig(d, f"Tracking error: {title}", [
        ("lateral error [m]", [("lateral_error_m", "C0", "lateral error")]),
        ("longitudinal error [m]", [("longitudinal_error_m", "C3", "longitudinal error")])])
    for a in ax:
        a.axhline(0, color="k", lw=0.6)
    finish(fig, ax, run_dir, "lateral_error.png", written)

    fig, ax = series_fig(d, f"Speed and acceleration: {title}", [
        ("speed [m/s]", [("vx_ref_mps", "k--", "$v_{x,ref}$"), ("vx_mps", "C0", "$v_x$")]),
        ("acceleration [m/s²]", [("a_ref_mps2", "k--", "$a_{ref}$"),
                                 ("a_cmd_mps2", "C0", "$a_{cmd}$ (MPC output)"),
                                 ("long_accel_mps2", "C2", "plant long. accel.")])])
    finish(fig, ax, run_dir, "speed_accel.png", written)

    fig, ax = series_fig(d, f"Steering and yaw: {title}", [
        (f"${sym}$ [{unit}]", [(ref, "k--", f"${sym}_{{ref}}$"), (key, "C0", f"${sym}$")])
        for key, ref, sym, unit in (
            ("delta_cmd_rad", "delta_ref_rad", r"\delta", "rad"),
            ("psi_rad", "psi_ref_rad", r"\psi", "rad"),
            ("yaw_rate_rad_s", "yaw_rate_ref_rad_s", r"\dot\psi", "rad/s"))], height=2.6)
    ax[0].set_title("front wheel angle, yaw angle, yaw rate", fontsize="small")
    finish(fig, ax, run_dir, "steering.png", written)

    fig, ax = series_fig(d, f"Lateral acceleration: {title}", [
        ("lateral acceleration [m/s²]", [("lateral_accel_mps2", "C0", "plant lateral accel.")])],
        height=4)
    for sign in (1, -1):
        ax[0].axhline(sign * GCDC_LAT_ACCEL, color="C3", ls=":",
                      label=f"GCDC limit ±{GCDC_LAT_ACCEL:g} m/s²" if sign > 0 else None)
    finish(fig, ax, run_dir, "lateral_accel.png", written)

    if np.isfinite(d["gap_m"]).any():
        fig, ax = series_fig(d, f"Gap to preceding vehicle: {title}", [
            ("distance [m]", [("gap_m", "C0", "gap"), ("d_safe_m", "C3--", "$d_{safe}$")])],
            height=4)
        with np.errstate(invalid="ignore"):
            ax[0].fill_between(t, 0, 1, where=d["gap_m"] < d["d_safe_m"], color="C3",
                               transform=ax[0].get_xaxis_transform(), alpha=0.15,
                               lw=0, label="gap < $d_{safe}$")
        finish(fig, ax, run_dir, "gap.png", written)

    if "controller_step_us" not in d or d["controller_step_us"].shape != t.shape:
        return written
    st = d["controller_step_us"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [2, 1]})
    fig.suptitle(f"QP solve time: {title}")
    ax[0].plot(t, st, "tab:blue", lw=0.8, label="solve time")
    set_time_xlim(ax[0], t)
    bad = (d["fallback"] > 0.5) | (d["qp_status"] != 0)
    ax[0].plot(t[bad], st[bad], "rx", ms=5, label="fallback / not solved")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("solve time [µs]")
    fin = st[np.isfinite(st)]
    if fin.size:
        ax[1].hist(fin, bins=40, color="tab:blue", alpha=0.8,
                   label=f"median {np.median(fin):.0f} µs\n"
                         f"p99 {np.percentile(fin, 99):.0f} µs\nmax {fin.max():.0f} µs")
    ax[1].set_xlabel("solve time [µs]")
    ax[1].set_ylabel("control steps")
    finish(fig, ax, run_dir, "solve_time.png", written, xlabel=ax[1].get_xlabel())
    return written


def main(argv):
    if len(argv) < 2:
        print("usage: plot_run.py DIR [DIR ...]", file=sys.stderr)
        return 2
    status = 0
    for run_dir in argv[1:]:
        try:
            d = load_trace(os.path.join(run_dir, "trace.csv"))
        except TraceError as e:
            print(f"plot_run.py: error: {e}", file=sys.stderr)
            status = 1
            continue
        timing = os.path.join(run_dir, "timing.csv")
        if os.path.exists(timing):  # wall-clock solve times, apart from the trace
            try:
                d["controller_step_us"] = load_trace(timing, TIMING_COLUMNS)["controller_step_us"]
            except TraceError as e:
                print(f"plot_run.py: warning: {e}; no solve_time.png", file=sys.stderr)
        plt.rcdefaults()  # ignore any user matplotlibrc: deterministic output
        written = plot_all(d, run_title(run_dir), run_dir)
        print("wrote " + ", ".join(os.path.join(run_dir, w) for w in written))
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
