#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The Dask driver of `truckmpc sweep --scheduler` (docs/sweeps.md).

Reads the run indices to do from stdin (one a line), connects to the Dask scheduler, submits one
task per run and prints each run's record (one JSON line) on stdout as it completes. A task runs
`truckmpc sweep SWEEP --index I --record` on its worker: the truckmpc executable and the sweep
file (and the scenario and vehicle files it names) must be at the same paths on every worker.
Scheduling, retries and the loss of a worker are Dask's: a task whose worker dies is re-run on
another one (the scheduler's allowed-failures), a task whose command fails is retried `--retries`
times. truckmpc stores the records (one writer) and refuses a record whose key is not that of
its index.
"""
import argparse
import subprocess
import sys


def run_one(truckmpc, sweep, index):
    """One run on a worker: its record (JSON text)."""
    done = subprocess.run([truckmpc, "sweep", sweep, "--index", str(index), "--record"],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"run {index}: {done.stderr.strip()}")
    return done.stdout.strip()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheduler", required=True, help="tcp://HOST:8786")
    ap.add_argument("--truckmpc", required=True, help="the truckmpc executable on the workers")
    ap.add_argument("--sweep", required=True, help="the sweep file (same path on the workers)")
    ap.add_argument("--retries", type=int, default=2, help="retries of a failed command")
    args = ap.parse_args()
    indices = [int(line) for line in sys.stdin if line.strip()]
    try:
        from distributed import Client, as_completed
    except ImportError:
        sys.exit("dask_sweep.py: needs Debian's python3-distributed (/usr/bin/python3)")
    with Client(args.scheduler, timeout="30s") as client:
        # pure=False: a task is a run, never deduplicated by Dask; key = the run's index.
        futures = [client.submit(run_one, args.truckmpc, args.sweep, i, pure=False,
                                 retries=args.retries, key=f"truckmpc-run-{i}-{args.sweep}")
                   for i in indices]
        for future in as_completed(futures):
            print(future.result(), flush=True)
            future.release()


if __name__ == "__main__":
    main()
