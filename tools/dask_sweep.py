#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The Dask driver of `truckmpc sweep --scheduler` and `truckmpc montecarlo --scheduler`.

Reads the run indices to do from stdin (one a line), connects to the Dask scheduler, submits one
task per run and prints each run's record (one JSON line) on stdout as it comes back (a batch of
finished tasks at a time), then one line `#tasks in_process=N subprocess=M`. A task runs in the
worker's own process through the Python module truckmpc (`truckmpc.sweep_record` /
`truckmpc.montecarlo_record`, the file loaded once per worker), imported from `--python-path`
(the build tree's python folder) or from the worker's own sys.path (an installed module). Only
where that import fails does a task run the executable instead (`truckmpc sweep FILE --index I
--record`, a process per run). Either way the files must be at the same paths on every worker
(docs/sweeps.md).

Scheduling, retries and the loss of a worker are Dask's: a task whose worker dies is re-run on
another one (the scheduler's allowed-failures), a task that fails is retried `--retries` times.
truckmpc stores the records (one writer) and refuses a record whose key is not that of its
index.
"""
import argparse
import os
import subprocess
import sys
import time

# The driver's pause between two gathers of finished tasks [s] (docs/sweeps.md, "Throughput").
GATHER_PAUSE_S = 0.2


def _module(python_path):
    """The truckmpc module in this worker's process, or None where it cannot be imported (or a
    module from another folder than `python_path` is already imported)."""
    if python_path and python_path not in sys.path:
        sys.path.insert(0, python_path)
    try:
        import truckmpc
    except ImportError:
        return None
    if python_path and not os.path.abspath(truckmpc.__file__).startswith(
            os.path.join(os.path.abspath(python_path), "")):
        return None
    return truckmpc


def run_task(task, python_path, exe, spec, index):
    """One run on a worker: ("in-process" or "subprocess", its record as JSON text)."""
    mod = _module(python_path)
    if mod is not None:
        if task == "sweep":
            return "in-process", mod.sweep_record(spec["file"], index)
        return "in-process", mod.montecarlo_record(spec["file"], spec["seed"], index,
                                                   spec["plant"])
    if task == "sweep":
        cmd = [exe, "sweep", spec["file"], "--index", str(index), "--record"]
    else:
        cmd = [exe, "montecarlo", spec["file"], "--runs", str(index + 1), "--seed",
               str(spec["seed"]), "--index", str(index), "--record"]
        if spec["plant"]:
            cmd += ["--plant", spec["plant"]]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"run {index}: {done.stderr.strip()}")
    return "subprocess", done.stdout.strip()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheduler", required=True, help="tcp://HOST:8786")
    ap.add_argument("--truckmpc", required=True, help="the truckmpc executable on the workers")
    ap.add_argument("--python-path", default="",
                    help="the folder holding the truckmpc Python package on the workers")
    ap.add_argument("--retries", type=int, default=2, help="retries of a failed task")
    sub = ap.add_subparsers(dest="task", required=True)
    sw = sub.add_parser("sweep")
    sw.add_argument("file", help="the sweep file (same path on the workers)")
    mc = sub.add_parser("montecarlo")
    mc.add_argument("file", help="the scenario file (same path on the workers)")
    mc.add_argument("--seed", type=int, required=True)
    mc.add_argument("--plant", default="")
    args = ap.parse_args()
    spec = {"file": args.file}
    if args.task == "montecarlo":
        spec.update(seed=args.seed, plant=args.plant)
    indices = [int(line) for line in sys.stdin if line.strip()]
    try:
        from distributed import Client, as_completed
    except ImportError:
        sys.exit("dask_sweep.py: needs Debian's python3-distributed (/usr/bin/python3)")
    modes = {"in-process": 0, "subprocess": 0}
    with Client(args.scheduler, timeout="30s") as client:
        # pure=False: a task is a run, never deduplicated by Dask; its key names the run.
        tag = f"{args.task}-{args.file}" + (f"-{args.seed}-{args.plant}"
                                            if args.task == "montecarlo" else "")
        futures = client.map(run_task, [args.task] * len(indices),
                             [args.python_path] * len(indices), [args.truckmpc] * len(indices),
                             [spec] * len(indices), indices, pure=False, retries=args.retries,
                             key=[f"truckmpc-run-{i}-{tag}" for i in indices])
        # The records as they come back, a batch of finished tasks at a time: one gather per
        # batch (with_results=True would gather each future on its own, a request to the
        # scheduler and one from it to a worker per task), then a pause for the next batch to
        # fill. A record reaches the database at most GATHER_PAUSE_S later than it could.
        finished = as_completed(futures)
        for batch in finished.batches():
            lines = []
            for mode, record in client.gather(batch):
                modes[mode] += 1
                lines.append(record + "\n")
            for future in batch:
                future.release()
            sys.stdout.write("".join(lines))
            sys.stdout.flush()
            if not finished.is_empty():
                time.sleep(GATHER_PAUSE_S)
    print(f"#tasks in_process={modes['in-process']} subprocess={modes['subprocess']}", flush=True)


if __name__ == "__main__":
    main()
