#!/usr/bin/python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Throughput of `truckmpc sweep`: one thread, the local pool of N threads, a LocalCluster.

Runs the throughput sweep (default scenarios/sweeps/throughput_sweep.yaml, 1,000 runs) with
`--jobs 1`, with `--jobs N` and with `--scheduler` on a Dask LocalCluster of N worker processes
(one thread each), REPEATS times each, interleaved (single, pool, Dask, single, ...), each into a
new folder, and prints the median wall time of each mode, its runs/s, its ratio to the single
thread's runs/s x N, the CPU time per run (of the command with its children; for Dask also of
the workers and of the scheduler) and the load average around the measurements (docs/sweeps.md,
"Throughput"): on a shared machine the CPU times say what the design costs, the wall times
what the other sessions left. The wall time is that of the whole command (loading and checking the sweep, the
database, and for Dask the driver's start and the workers' import of the truckmpc module: the
workers are restarted before each Dask repeat, so no repeat finds them warm). The cluster itself
is started once, before the first measurement (a cluster is started once and serves many sweeps),
with the Dask settings docs/sweeps.md advises (tools/dask/truckmpc.yaml: no statistical profiler,
slower monitors).

    /usr/bin/python3 tools/sweep_throughput.py [--truckmpc build/truckmpc] [--repeats 3]
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def cpu_s(times):
    return times.user + times.system


def run_sweep(exe, sweep, out, extra):
    """The command's wall time [s], its CPU time with its children's (the Dask driver) [s] and
    its summary line."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([exe, "sweep", sweep, "--out", out, "--no-plots", *extra],
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"sweep_throughput.py: {' '.join(extra)} failed: {done.stderr.strip()}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, done.stdout.strip()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--truckmpc", default=os.path.join(ROOT, "build", "truckmpc"))
    ap.add_argument("--sweep", default=os.path.join(ROOT, "scenarios", "sweeps",
                                                    "throughput_sweep.yaml"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2, help="N: threads and Dask workers")
    args = ap.parse_args()
    # The Dask settings docs/sweeps.md gives for the scheduler and the workers (no statistical
    # profiler, slower monitors), read by Dask at import; the driver inherits them.
    os.environ["DASK_CONFIG"] = os.path.join(HERE, "dask")
    import dask
    import psutil  # a dependency of python3-distributed
    from distributed import Client, LocalCluster

    if dask.config.get("distributed.admin.tick.interval") != "200ms":
        sys.exit(f"sweep_throughput.py: {os.environ['DASK_CONFIG']} was not read")

    n = args.workers
    modes = [("`--jobs 1` (single process, one thread)", ["--jobs", "1"]),
             (f"`--jobs {n}` (local thread pool)", ["--jobs", str(n)]),
             (f"`--scheduler`, LocalCluster {n} workers x 1 thread", None)]
    walls = {name: [] for name, _ in modes}
    cpus = {name: [] for name, _ in modes}  # [command, workers, scheduler] CPU seconds
    loads = [os.getloadavg()]
    runs = None
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client, \
            tempfile.TemporaryDirectory(prefix="sweep_throughput_") as tmp:
        for rep in range(args.repeats):
            for k, (name, extra) in enumerate(modes):
                workers = []
                if extra is None:
                    client.restart()  # cold workers: the module is imported within the sweep
                    extra = ["--scheduler", cluster.scheduler_address]
                    workers = [psutil.Process(p) for p in client.run(os.getpid).values()]
                w0 = [cpu_s(w.cpu_times()) for w in workers]
                s0 = cpu_s(os.times())
                wall, cpu, line = run_sweep(args.truckmpc, args.sweep,
                                            os.path.join(tmp, f"r{rep}m{k}"), extra)
                # The scheduler lives in this process (LocalCluster), with the tool's Client.
                cpus[name].append([cpu, sum(cpu_s(w.cpu_times()) for w in workers) - sum(w0),
                                   cpu_s(os.times()) - s0 if workers else 0.0])
                runs = int(line.split(": ")[1].split(" runs")[0].replace(",", ""))
                if " 0 run now" in line or f"({runs} run now" not in line:
                    sys.exit(f"sweep_throughput.py: not a fresh sweep: {line}")
                walls[name].append(wall)
                loads.append(os.getloadavg())
                print(f"repeat {rep + 1}, {name}: {wall:.2f} s; {line}", file=sys.stderr)
    single = runs / statistics.median(walls[modes[0][0]])
    one_min = [x[0] for x in loads]
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {runs} runs "
          f"({os.path.relpath(args.sweep, ROOT)}), {args.repeats} repeats interleaved, "
          f"{os.cpu_count()} cores; load average (1 min) {min(one_min):.2f}-{max(one_min):.2f} "
          f"over the measurements")
    print()
    print(f"| mode | wall times [s] | median [s] | runs/s | of single x {n} | CPU per run "
          "[ms]: command, workers, scheduler (medians) |")
    print("|---|---|---|---|---|---|")
    for name, _ in modes:
        med = statistics.median(walls[name])
        rate = runs / med
        ratio = "(reference)" if name == modes[0][0] else f"{100.0 * rate / (single * n):.0f} %"
        cpu = [1e3 * statistics.median(c[j] for c in cpus[name]) / runs for j in range(3)]
        cpu_text = f"{cpu[0]:.1f}" if name != modes[2][0] else (
            f"{cpu[0]:.1f}, {cpu[1]:.1f}, {cpu[2]:.1f} (total {sum(cpu):.1f})")
        print(f"| {name} | {', '.join(f'{w:.2f}' for w in walls[name])} | {med:.2f} | "
              f"{rate:.1f} | {ratio} | {cpu_text} |")


if __name__ == "__main__":
    main()
