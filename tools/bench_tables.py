#!/usr/bin/python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Runs the Google Benchmark executables and writes docs/benchmarks.md.

Every figure in the generated file is the median over --repetitions repetitions
(Google Benchmark's own aggregate), read from --benchmark_format=json; the file
also records the machine (nproc, CPU model from /proc/cpuinfo), whether the run
was pinned to one core (taskset, when installed) and the date. Other documents
refer to docs/benchmarks.md instead of copying numbers by hand.

    /usr/bin/python3 tools/bench_tables.py [--build build] [--out docs/benchmarks.md]
        [--repetitions 5] [--cpu 1] [--only bench_qp ...]
"""

import argparse
import datetime
import json
import os
import re
import shutil
import subprocess
import sys

BENCHES = ["bench_vehicle_bicycle", "bench_vehicle_four_wheel", "bench_qp", "bench_mpc",
           "bench_experiments_traffic"]
# Keys of a Google Benchmark JSON entry that are not user counters.
STANDARD_KEYS = {
    "name", "family_index", "per_family_instance_index", "run_name", "run_type",
    "repetitions", "threads", "aggregate_name", "aggregate_unit", "iterations",
    "real_time", "cpu_time", "time_unit", "repetition_index", "error_occurred",
    "error_message", "label",
}


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def git_commit(root):
    try:
        out = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return out + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_bench(path, repetitions, cpu, raw_path, reuse):
    if reuse:
        with open(raw_path, encoding="utf-8") as f:
            out = f.read()
    else:
        cmd = [path, "--benchmark_format=json", f"--benchmark_repetitions={repetitions}",
               "--benchmark_report_aggregates_only=true"]
        if cpu is not None:
            cmd = ["taskset", "-c", str(cpu)] + cmd
        print("running:", " ".join(cmd), file=sys.stderr, flush=True)
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
        with open(raw_path, "w", encoding="utf-8") as f:
            f.write(out)
    data = json.loads(out)
    medians = {}
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median":
            medians[b["run_name"]] = b
    return data.get("context", {}), medians


def counters(entry):
    return {k: v for k, v in entry.items() if k not in STANDARD_KEYS}


def num(v, digits=None):
    if v is None:
        return "—"
    if digits is None:
        digits = 1 if abs(v) >= 10 else 2
    return f"{v:.{digits}f}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def by_arg(medians, family):
    """{arg: entry} for the benchmarks family/arg (e.g. BM_Warm/18)."""
    out = {}
    for name, e in medians.items():
        m = re.fullmatch(re.escape(family) + r"/(\d+)(/manual_time)?", name)
        if m:
            out[int(m.group(1))] = e
    return out


def qp_table(medians):
    cold, warm = by_arg(medians, "BM_Cold"), by_arg(medians, "BM_Warm")
    same, cold_lti = by_arg(medians, "BM_SameHessian"), by_arg(medians, "BM_ColdLti")
    rows = []
    for h in sorted(set(cold) | set(warm) | set(same)):
        def t(d):
            return num(d[h]["real_time"]) if h in d else "—"

        def it(d):
            return num(d[h].get("qp_iterations"), 1) if h in d else "—"
        ref = cold.get(h) or warm.get(h) or same.get(h)
        bold = (lambda s: f"**{s}**") if h == 18 else (lambda s: s)
        rows.append([bold(str(h)), num(ref.get("n"), 0), num(ref.get("m"), 0), bold(t(cold)),
                     bold(t(warm)), bold(t(same)), t(cold_lti),
                     f"{it(cold)} / {it(warm)} / {it(same)}"])
    unit = next(iter(medians.values()))["time_unit"] if medians else "us"
    u = "µs" if unit == "us" else unit
    return table(["H", "n", "m", f"cold [{u}]", f"warm [{u}]", f"same H, only f/bounds [{u}]",
                  f"cold, LTI sequence [{u}]", "iterations cold / warm / same-H"], rows)


def traffic_table(medians):
    """The controller's follow-a-slower-vehicle QPs (BM_ColdTraffic, BM_WarmTraffic)."""
    rows = []
    for family, what in (("BM_ColdTraffic", "cold"), ("BM_WarmTraffic", "warm")):
        e = next((v for k, v in medians.items() if re.fullmatch(family + r"(/manual_time)?", k)),
                 None)
        if e is None:
            continue
        u = "µs" if e["time_unit"] == "us" else e["time_unit"]
        rows.append([what, f"{num(e['real_time'])} {u}", num(e.get("qp_iterations"), 1),
                     num(e.get("additions"), 1), num(e.get("removals"), 1),
                     num(e.get("active"), 1)])
    if not rows:
        return ""
    return ("The controller's own QPs of `scenarios/follow_slower.yaml` (tests/data/traffic_qps/: "
            "n = 43, m = 362, distance rows active): cold over the 8 files, warm for the second "
            "step of each pair from the first one's working set. Means per solve; additions and "
            "removals of a cold solve (a warm solve's working set is added without counting).\n\n"
            + table(["traffic QPs", "solve time", "active-set changes", "additions", "removals",
                     "active at the end"], rows))


def qp_tables(medians):
    traffic = traffic_table(medians)
    return qp_table(medians) + ("\n\n" + traffic if traffic else "")


def mpc_table(medians):
    rows = []
    for name, e in medians.items():
        c = counters(e)
        u = "µs" if e["time_unit"] == "us" else e["time_unit"]
        shares = " / ".join(num(100.0 * c[k], 0) for k in
                            ("share_linearise", "share_condense", "share_constraints",
                             "share_solve") if k in c)
        rows.append([f"`{name}`", f"{num(e['real_time'])} {u}", num(c.get("median_us")),
                     num(c.get("p99_us")), num(c.get("max_us")), shares or "—"])
    return table(["benchmark", "mean step (median of repetitions)", "median step [µs]",
                  "p99 [µs]", "max [µs]", "linearise / condense / constraints / solve [%]"], rows)


def generic_table(medians):
    rows = []
    for name, e in medians.items():
        c = counters(e)
        extra = ", ".join(f"{k} = {num(v)}" for k, v in c.items())
        rows.append([f"`{name}`", f"{num(e['real_time'])} {e['time_unit']}",
                     f"{num(e['cpu_time'])} {e['time_unit']}", extra or "—"])
    return table(["benchmark", "real time", "CPU time", "counters"], rows)


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(root, "build"), help="the CMake build folder")
    ap.add_argument("--out", default=os.path.join(root, "docs", "benchmarks.md"))
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--cpu", type=int, default=None,
                    help="core to pin to with taskset (default: the last core; none without taskset)")
    ap.add_argument("--only", nargs="*", default=None, help="run only these benchmark executables")
    ap.add_argument("--reuse", action="store_true",
                    help="rebuild the tables from the JSON of the last run (BUILD/bench_json/)")
    args = ap.parse_args()

    ncpu = os.cpu_count() or 1
    load_start = os.getloadavg()[0]
    cpu = None
    if shutil.which("taskset"):
        cpu = args.cpu if args.cpu is not None else ncpu - 1
    benches = args.only if args.only else BENCHES
    raw_dir = os.path.join(args.build, "bench_json")
    os.makedirs(raw_dir, exist_ok=True)
    results, context = {}, {}
    for name in benches:
        path = os.path.join(args.build, "bench", name)
        if not args.reuse and not os.access(path, os.X_OK):
            sys.exit(f"{path}: not built (cmake --build {args.build})")
        context, results[name] = run_bench(path, args.repetitions, cpu,
                                           os.path.join(raw_dir, name + ".json"), args.reuse)

    load_file = os.path.join(raw_dir, "load.json")
    if args.reuse:
        with open(load_file, encoding="utf-8") as f:
            load_start, load_end = json.load(f)
    else:
        load_end = os.getloadavg()[0]
        with open(load_file, "w", encoding="utf-8") as f:
            json.dump([load_start, load_end], f)
    build_type = "unknown"
    try:
        with open(os.path.join(args.build, "CMakeCache.txt"), encoding="utf-8") as f:
            for line in f:
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    build_type = line.split("=", 1)[1].strip() or "none"
    except OSError:
        pass
    when = context.get("date", "")
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    md = [
        "# Benchmarks",
        "",
        "Generated by `/usr/bin/python3 tools/bench_tables.py` — do not edit by hand; rerun it "
        "after a change that moves the figures. Each figure is the **median over "
        f"{args.repetitions} repetitions** (Google Benchmark's aggregate, "
        "`--benchmark_repetitions` with `--benchmark_report_aggregates_only`) of the mean time per "
        "iteration within a repetition.",
        "",
        f"- Date: {now}" + (f" (benchmarks run from {when})" if when else ""),
        f"- Machine: {ncpu} logical CPUs (`nproc`), {cpu_model()}",
        "- Pinned: " + (f"`taskset -c {cpu}`" if cpu is not None else "no (taskset not found)"),
        f"- Load average (1 min) at the start and the end of the run: {load_start:.1f}, "
        f"{load_end:.1f}",
        f"- Commit: {git_commit(root)}; CMake build type: {build_type}",
        "",
        "**The machine is shared and noisy**: its cores are shared with other jobs and its speed "
        "moves in phases of minutes (≈ 1.35× between fast and slow phases has been seen), and an "
        "unpinned process migrating between cores can be ≈ 1.3× slower again. Compare builds in "
        "alternating pinned runs, not against this file. Where the real time is well above the "
        "CPU time (the vehicle tables show both), other jobs had the pinned core for part of "
        "the run.",
        "",
    ]
    if max(load_start, load_end) > ncpu:
        md += [f"**This run was made with a load average above the {ncpu} CPUs** (other jobs "
               "were running): its figures are slower than the code is, by up to several times; "
               "rerun the script on a quiet machine before quoting them.", ""]
    sections = {
        "bench_qp": ("QP solver (`bench/bench_qp.cpp`)",
                     "Condensed LTV-MPC QP of a 6-state, 2-input truck model; n = 2H + 6, "
                     "m = 14H rows (see docs/qp_solver.md, Benchmark). Solve time only (manual "
                     "steady-clock timing); iterations are the mean per solve. Targets at "
                     "H = 18: warm ≤ 25 µs, cold ≤ 75 µs.", qp_tables),
        "bench_mpc": ("Whole control step (`bench/bench_mpc.cpp`)",
                      "Linearise, condense, constraints, solve, in a closed loop on the bicycle "
                      "plant (the analogue of thesis figure 5.2); the counters are the medians over "
                      "repetitions of each repetition's per-step median, p99 and maximum.",
                      mpc_table),
        "bench_experiments_traffic": (
            "Control step in the shipped traffic scenarios (`bench/bench_experiments_traffic.cpp`)",
            "The controller's per-step time over whole simulated runs on the bicycle plant, as "
            "`truckmpc run` runs them (re-anchored reference, path coordinates, the safety "
            "layer): `BM_Step` with the gap-keeping reference (the default), "
            "`BM_StepOnSafeDistance` without it (riding on the safe distance); `straight` has no "
            "traffic. The time column is one whole run (plant included).", mpc_table),
        "bench_vehicle_bicycle": ("Bicycle model (`bench/bench_vehicle_bicycle.cpp`)",
                                  "One step with its Jacobians.", generic_table),
        "bench_vehicle_four_wheel": ("Four-wheel plant (`bench/bench_vehicle_four_wheel.cpp`)",
                                     "One 1 ms plant step.", generic_table),
    }
    for name in ["bench_qp", "bench_mpc", "bench_experiments_traffic", "bench_vehicle_bicycle",
                 "bench_vehicle_four_wheel"]:
        if name not in results:
            continue
        title, text, fn = sections[name]
        md += [f"## {title}", "", text, "", fn(results[name]), ""]
    with open(args.out, "w", encoding="utf-8") as f:
        f.write("\n".join(md))
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
