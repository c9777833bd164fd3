#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The Python path's cost over the CLI on the shipped scenarios, both measured in one run.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--repeat 3] [--cpu 1]

For every scenario file (default: every scenarios/*.yaml, i.e. the suite's scenario runs), each
repetition measures, in alternating order:
  cli        `truckmpc run FILE --out DIR --no-plots` as a process (load, simulate, write);
  python     in this interpreter: tm.run_file(FILE) and RunResult.write for every run (what a
             notebook or script that has imported truckmpc pays);
  python-proc the same as a fresh `/usr/bin/python3 -c ...` process (interpreter start and
             `import truckmpc` included).
The minimum over the repetitions of each file is kept (the least disturbed by other load), and
the totals are compared. Wall-clock; pin to one core (--cpu) on a shared machine. Prints a
Markdown table (docs/python.md, "Cost over the CLI").
"""
import argparse
import datetime
import glob
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

PYTHON_RUN = ("import sys, truckmpc as tm\n"
              "for i, r in enumerate(tm.run_file(sys.argv[1])): r.write(sys.argv[2] + '/' + str(i))\n")


def timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cli", default=os.path.join(ROOT, "build", "truckmpc"))
    p.add_argument("--scenarios", nargs="*",
                   default=sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.yaml"))))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--cpu", type=int, default=None, help="pin this process and children")
    args = p.parse_args(argv)
    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})
    import truckmpc as tm

    env = dict(os.environ)
    env["PYTHONPATH"] = os.path.dirname(os.path.dirname(tm.__file__))
    scratch = tempfile.mkdtemp(prefix="truckmpc_overhead_")
    best = {}
    try:
        for rep in range(args.repeat):
            for path in args.scenarios:
                name = os.path.basename(path)
                out = os.path.join(scratch, name)

                def cli():
                    subprocess.run([args.cli, "run", path, "--out", out + "_cli", "--no-plots"],
                                   check=True, stdout=subprocess.DEVNULL, env=env)

                def py():
                    for i, r in enumerate(tm.run_file(path)):
                        r.write(f"{out}_py/{i}")

                def py_proc():
                    subprocess.run([sys.executable, "-c", PYTHON_RUN, path, out + "_pp"],
                                   check=True, env=env)

                order = [("cli", cli), ("python", py), ("python-proc", py_proc)]
                if rep % 2 == 1:
                    order.reverse()
                for key, fn in order:
                    t = timed(fn)
                    b = best.setdefault(name, {})
                    b[key] = min(b.get(key, float("inf")), t)
                print(f"rep {rep + 1}/{args.repeat} {name}: " +
                      ", ".join(f"{k} {v:.3f} s" for k, v in best[name].items()),
                      file=sys.stderr, flush=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

    total = {k: sum(b[k] for b in best.values()) for k in ("cli", "python", "python-proc")}
    print(f"Measured {datetime.date.today().isoformat()} on {platform.node()} "
          f"({os.cpu_count()} cores, {'pinned to CPU ' + str(args.cpu) if args.cpu is not None else 'not pinned'}), "
          f"minimum of {args.repeat} alternating repetitions per file:\n")
    print("| scenario file | CLI [s] | Python in-process [s] | overhead | Python process [s] | overhead |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, b in best.items():
        print(f"| {name} | {b['cli']:.3f} | {b['python']:.3f} | "
              f"{100 * (b['python'] / b['cli'] - 1):+.1f} % | {b['python-proc']:.3f} | "
              f"{100 * (b['python-proc'] / b['cli'] - 1):+.1f} % |")
    print(f"| **total** | **{total['cli']:.2f}** | **{total['python']:.2f}** | "
          f"**{100 * (total['python'] / total['cli'] - 1):+.1f} %** | "
          f"**{total['python-proc']:.2f}** | "
          f"**{100 * (total['python-proc'] / total['cli'] - 1):+.1f} %** |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
