# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Plot each metric of a sweep against each swept parameter, from DIR/results.sqlite.

Usage: /usr/bin/python3 tools/plot_sweep.py DB --batch NAME --out DIR
           --param KEY [--param KEY ...] --metric NAME [--metric NAME ...]

Writes DIR/<metric>__<param>.png: every run of the batch as a point at (parameter, metric), and
for a numeric parameter the mean over the other parameters' values as a line. A non-numeric
parameter (a list, a name) is plotted by the order of its values. Exit code 1 with one line on
stderr when the database or the batch is missing.
"""
import argparse
import os
import sqlite3
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 110


def load(db, batch):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    runs = con.execute("SELECT r.id FROM batch_members b JOIN runs r ON r.id = b.run_id "
                       "WHERE b.batch = ? ORDER BY b.run_index", (batch,)).fetchall()
    params, metrics = {}, {}
    for (rid,) in runs:
        params[rid] = {k: (v, t) for k, v, t in con.execute(
            "SELECT key, value, text FROM params WHERE run_id = ?", (rid,))}
        metrics[rid] = dict(con.execute("SELECT name, value FROM metrics WHERE run_id = ?", (rid,)))
    return [rid for (rid,) in runs], params, metrics


def safe(name):
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("db")
    ap.add_argument("--batch", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--param", action="append", default=[])
    ap.add_argument("--metric", action="append", default=[])
    a = ap.parse_args()
    if not os.path.isfile(a.db):
        sys.exit(f"plot_sweep.py: {a.db}: no such database")
    ids, params, metrics = load(a.db, a.batch)
    if not ids:
        sys.exit(f"plot_sweep.py: {a.db}: no runs of batch '{a.batch}'")
    os.makedirs(a.out, exist_ok=True)
    for key in a.param:
        texts = []
        for rid in ids:
            t = params[rid].get(key, (None, ""))[1]
            if t not in texts:
                texts.append(t)
        numeric = all(params[rid].get(key, (None,))[0] is not None for rid in ids)
        for m in a.metric:
            xs, ys = [], []
            for rid in ids:
                y = metrics[rid].get(m)
                if y is None:
                    continue
                v, t = params[rid].get(key, (None, ""))
                xs.append(v if numeric else texts.index(t))
                ys.append(y)
            if not ys:
                continue
            fig, ax = plt.subplots(figsize=(6, 4))
            ax.plot(xs, ys, "o", alpha=0.5, label="runs")
            groups = {}
            for x, y in zip(xs, ys):
                groups.setdefault(x, []).append(y)
            gx = sorted(groups)
            ax.plot(gx, [sum(groups[x]) / len(groups[x]) for x in gx], "-", label="mean")
            if not numeric:
                ax.set_xticks(range(len(texts)))
                ax.set_xticklabels(texts, rotation=30, fontsize=7)
            ax.set_xlabel(key)
            ax.set_ylabel(m)
            ax.set_title(f"{a.batch}: {m} against {key}", fontsize=9)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(a.out, f"{safe(m)}__{safe(key)}.png"), dpi=DPI)
            plt.close(fig)


if __name__ == "__main__":
    main()
