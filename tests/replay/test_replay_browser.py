#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""The browser replay (docs/replay.md) in headless Chromium, driven by Selenium.

Runs `truckmpc run SCENARIO --html`, opens replay.html from disk and checks that:
  - the page loads without a SEVERE console entry (errors, failed requests);
  - moving the time slider to the frame of time t (its `input` event, and the arrow key on the
    focused slider) draws the truck where trace.csv has it at t: its position, heading and the
    four corners of its footprint, computed here from trace.csv and the vehicle file
    (ChassisParams::frontBumperM/rearBumperM), within the replay's quantisation (1 cm, 1e-4 rad);
  - the other vehicles are drawn with their scenario's footprint;
and reports the file size and the load time (navigation start to the page's first drawing; a
figure, not a pass/fail criterion: timings belong to benchmarks) and saves a screenshot.

Exit code 77 (ctest's SKIP_RETURN_CODE) only when Chromium or its driver is not installed.
"""

import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

# Debian's packages; the environment may name others.
CHROMIUM = os.environ.get("TRUCKMPC_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("TRUCKMPC_CHROMEDRIVER", "/usr/bin/chromedriver")
SKIP = 77
# The replay's quantisation: positions to 1 cm (0.5 cm per coordinate, 0.71 cm as a distance),
# headings to 1e-4 rad (0.5e-4 rad: 0.24 mm at the 4.8 m rear bumper); 0.1 mm for the rest.
POS_TOL_M = math.hypot(0.005, 0.005) + 0.5e-4 * 4.8 + 0.0001


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def yaml_numbers(path, section):
    """The `key: number` lines of one top-level section (or list item) of a YAML file: enough for
    the flat vehicle and scenario fields read here, without a YAML package."""
    out, inside, indent = {}, False, None
    with open(path) as f:
        for line in f:
            text = line.split("#", 1)[0].rstrip()
            if not text.strip():
                continue
            lead = len(text) - len(text.lstrip())
            if text.strip() == section or text.strip().startswith(section + " "):
                inside, indent = True, lead
                continue
            if inside and lead <= indent and not text.strip().startswith(section):
                break
            m = re.match(r"\s*([A-Za-z_]\w*):\s*([-+0-9.eE]+)\s*$", text)
            if inside and m:
                out.setdefault(m.group(1), float(m.group(2)))
    return out


def chassis(vehicle_file):
    """Front and rear bumper from the CoG and the width, by the vehicle file's documented rule
    (include/truckmpc/vehicle/vehicle_params.hpp: l_f + front overhang, or l_f + 1 m without a
    length_m; rear = length - front, or l_r + 1 m)."""
    c = yaml_numbers(vehicle_file, "chassis:")
    length = c.get("length_m", 0.0)
    if length > 0:
        front = c["lf_m"] + c.get("front_overhang_m", 0.0)
        rear = length - front
    else:
        front, rear = c["lf_m"] + 1.0, c["lr_m"] + 1.0
    return front, rear, c["width_m"]


def footprint(x, y, psi, front, rear, half):
    cs, sn = math.cos(psi), math.sin(psi)
    return [(x + a * cs - b * sn, y + a * sn + b * cs)
            for a, b in ((front, half), (-rear, half), (-rear, -half), (front, -half))]


def read_trace(path):
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def start_browser(width=1400, height=900):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--no-first-run", "--disable-extensions", f"--window-size={width},{height}"):
        opts.add_argument(a)
    profile = tempfile.mkdtemp(prefix="truckmpc_chromium_")
    opts.add_argument("--user-data-dir=" + profile)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    return driver, profile


def severe(driver):
    return [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]


def run_cli(cli, scenario, variant, plant, out):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [cli, "run", scenario, "--plant", plant, "--out", out, "--no-plots", "--html"]
    if variant:
        cmd += ["--variant", variant]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)} exited with {p.returncode}: {p.stderr.strip()}")
    for name in ("replay.html", "trace.csv"):
        if not os.path.isfile(os.path.join(out, name)):
            fail(f"{' '.join(cmd)} wrote no {name} in {out}")


def open_page(driver, html):
    from selenium.webdriver.support.ui import WebDriverWait

    t0 = time.perf_counter()
    driver.get("file://" + os.path.abspath(html))
    WebDriverWait(driver, 60).until(
        lambda d: d.execute_script("return !!window.truckmpcReplay"))
    wall = time.perf_counter() - t0
    ready_ms = driver.execute_script("return window.truckmpcReplay.readyMs")
    return wall, ready_ms / 1000.0


def check_slider(driver, trace, front, rear, width, label):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    frames = driver.execute_script("return window.truckmpcReplay.frames")
    frame_dt = driver.execute_script("return window.truckmpcReplay.frameDt")
    dt = trace[1]["t_s"] - trace[0]["t_s"]
    decimation = round(frame_dt / dt)
    if frames != (len(trace) + decimation - 1) // decimation:
        fail(f"{label}: the page has {frames} frames for {len(trace)} trace rows "
             f"(every {decimation}th)")
    slider = driver.find_element(By.ID, "slider")
    t_end = trace[-1]["t_s"]
    checked = 0

    def expect_at(row, how):
        nonlocal checked
        s = driver.execute_script("return window.truckmpcReplay.state()")
        if abs(s["t"] - row["t_s"]) > 1e-3 + 1e-9:
            fail(f"{label} ({how}): the page shows t = {s['t']} s, the slider asked for "
                 f"t = {row['t_s']} s")
        dx, dy = s["x"] - row["X_m"], s["y"] - row["Y_m"]
        if math.hypot(dx, dy) > POS_TOL_M:
            fail(f"{label} ({how}): truck drawn at ({s['x']:.4f}, {s['y']:.4f}) at t = "
                 f"{row['t_s']} s, trace.csv has ({row['X_m']:.4f}, {row['Y_m']:.4f})")
        if abs(s["heading"] - row["psi_rad"]) > 0.5e-4 + 1e-9:
            fail(f"{label} ({how}): heading {s['heading']} against {row['psi_rad']}")
        want = footprint(row["X_m"], row["Y_m"], row["psi_rad"], front, rear, width / 2)
        for (px, py), (wx, wy) in zip(s["footprint"], want):
            if math.hypot(px - wx, py - wy) > POS_TOL_M:
                fail(f"{label} ({how}): footprint corner ({px:.4f}, {py:.4f}) against "
                     f"({wx:.4f}, {wy:.4f}) at t = {row['t_s']} s")
        checked += 1
        return s

    # Times spread over the run, not on round numbers only.
    for frac in (0.0, 0.137, 0.5, 0.731, 1.0):
        t = frac * t_end
        frame = min(frames - 1, round(t / frame_dt))
        driver.execute_script(
            "const s = arguments[0]; s.value = String(arguments[1]);"
            "s.dispatchEvent(new Event('input', {bubbles: true}));", slider, frame)
        expect_at(trace[frame * decimation], f"slider to t = {t:.2f} s")
    # The keyboard on the focused slider (the browser's own input event).
    frame = round(0.25 * (frames - 1))
    driver.execute_script(
        "const s = arguments[0]; s.value = String(arguments[1]);"
        "s.dispatchEvent(new Event('input', {bubbles: true})); s.focus();", slider, frame)
    slider.send_keys(Keys.ARROW_RIGHT)
    expect_at(trace[(frame + 1) * decimation], "arrow key")
    return checked


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--source", required=True, help="the source tree (scenarios/, vehicles/)")
    ap.add_argument("--out", required=True, help="a folder for the runs and the screenshots")
    args = ap.parse_args()

    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not os.access(p, os.X_OK)]
    if missing:
        print("SKIP: Chromium is not installed (missing " + ", ".join(missing) +
              "; Debian: apt-get install chromium chromium-driver python3-selenium)")
        sys.exit(SKIP)
    try:
        import selenium  # noqa: F401
    except ImportError:
        fail("Chromium is installed but selenium is not (Debian: python3-selenium); run with "
             "/usr/bin/python3")

    os.makedirs(args.out, exist_ok=True)
    scen = os.path.join(args.source, "scenarios")
    front, rear, width = chassis(os.path.join(args.source, "vehicles", "thesis_truck.yaml"))
    figures = {}
    driver, profile = start_browser()
    try:
        # 1. The longest run of the suite: the Hhr racetrack real road, four-wheel plant.
        out = os.path.join(args.out, "hhr_racetrack")
        run_cli(args.cli, os.path.join(scen, "real_road.yaml"), "hhr_racetrack", "four-wheel", out)
        html = os.path.join(out, "replay.html")
        size = os.path.getsize(html)
        # Three loads: the first in a browser just started, two more (the figures vary with the
        # machine's load; the median is reported).
        loads = []
        for _ in range(3):
            loads.append(open_page(driver, html))
            errors = severe(driver)
            if errors:
                fail("console errors on loading " + html + ": " + json.dumps(errors))
        wall = sorted(w for w, _ in loads)[1]
        ready = sorted(r for _, r in loads)[1]
        startup = driver.execute_script("return window.truckmpcReplay.startup")
        trace = read_trace(os.path.join(out, "trace.csv"))
        checked = check_slider(driver, trace, front, rear, width, "hhr_racetrack")
        # A screenshot at a quarter of the run, the plots' window at 120 s.
        driver.execute_script(
            "const w = document.getElementById('window'); w.value = '120';"
            "w.dispatchEvent(new Event('change')); window.truckmpcReplay.setFrame("
            "Math.round(0.3 * (window.truckmpcReplay.frames - 1)));")
        shot = os.path.join(args.out, "replay_hhr_racetrack.png")
        driver.save_screenshot(shot)
        # Play for a moment: the animation must run without errors and move time forward.
        driver.execute_script("window.truckmpcReplay.setFrame(0); window.truckmpcReplay.play();")
        time.sleep(0.5)
        t_played = driver.execute_script("return window.truckmpcReplay.state().t")
        driver.execute_script("window.truckmpcReplay.pause();")
        if not t_played > 0:
            fail("play did not advance the time")
        errors = severe(driver)
        if errors:
            fail("console errors while moving the slider and playing: " + json.dumps(errors))
        figures["hhr_racetrack"] = {
            "html_bytes": size, "frames": len(trace), "load_wall_s": round(wall, 3),
            "first_draw_s": round(ready, 3),
            "first_draw_s_each_load": [round(r, 3) for _, r in loads],
            "last_load_startup_ms": {k: round(v, 1) for k, v in startup.items()},
            "load_average": os.getloadavg()[0], "cpus": os.cpu_count(),
            "slider_positions_checked": checked,
            "screenshot": shot}

        # 2. Traffic: the cut-in, whose other vehicle is drawn with its footprint.
        out = os.path.join(args.out, "cut_in")
        run_cli(args.cli, os.path.join(scen, "cut_in.yaml"), "", "four-wheel", out)
        html = os.path.join(out, "replay.html")
        open_page(driver, html)
        trace = read_trace(os.path.join(out, "trace.csv"))
        checked = check_slider(driver, trace, front, rear, width, "cut_in")
        spec = yaml_numbers(os.path.join(scen, "cut_in.yaml"), "- name: cutter")
        driver.execute_script("window.truckmpcReplay.setFrame(Math.round(0.5 * "
                              "(window.truckmpcReplay.frames - 1)));")
        s = driver.execute_script("return window.truckmpcReplay.state()")
        if len(s["vehicles"]) != 1:
            fail(f"cut_in: {len(s['vehicles'])} vehicles drawn, the scenario has 1")
        fp = s["vehicles"][0]["footprint"]
        side = [math.dist(fp[i], fp[(i + 1) % 4]) for i in range(4)]
        want_len, want_w = spec.get("length_m", 4.5), spec.get("width_m", 2.55)
        if abs(side[0] - want_len) > 0.002 or abs(side[1] - want_w) > 0.002:
            fail(f"cut_in: vehicle footprint {side[0]:.3f} x {side[1]:.3f} m, the scenario's "
                 f"is {want_len} x {want_w} m")
        shot2 = os.path.join(args.out, "replay_cut_in.png")
        driver.save_screenshot(shot2)
        errors = severe(driver)
        if errors:
            fail("console errors on the cut-in replay: " + json.dumps(errors))
        figures["cut_in"] = {"slider_positions_checked": checked, "screenshot": shot2}
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)

    h = figures["hhr_racetrack"]
    print(f"hhr_racetrack replay: {h['html_bytes'] / 1e6:.2f} MB "
          f"(target <= 5 MB: {'holds' if h['html_bytes'] <= 5e6 else 'missed'}), "
          f"{h['frames']} frames; median of 3 loads: loaded in {h['load_wall_s']:.2f} s, first "
          f"drawing at {h['first_draw_s']:.2f} s (target <= 2 s: "
          f"{'holds' if h['first_draw_s'] <= 2.0 else 'missed'}; each load "
          f"{h['first_draw_s_each_load']} s; load average {h['load_average']:.1f} on "
          f"{h['cpus']} cpus)")
    print("screenshots: " + h["screenshot"] + ", " + figures["cut_in"]["screenshot"])
    with open(os.path.join(args.out, "figures.json"), "w") as f:
        json.dump(figures, f, indent=2)
    if h["html_bytes"] > 5e6:
        # The size is a property of the file, not a timing: a budget the test holds.
        fail(f"the Hhr replay is {h['html_bytes']} bytes, over the 5 MB budget")
    print("PASS")


if __name__ == "__main__":
    main()
