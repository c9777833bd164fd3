#!/usr/bin/env python3
# Copyright 2026 The truckmpc authors. SPDX-License-Identifier: Apache-2.0
"""Lateral-acceleration response of the four-wheel plant to a small steering step.

Prints, per vehicle file and speed, the peak |a_y| at the CoG after a step of STEP rad in the
road-wheel angle (1 ms plant steps, no throttle) against |a_y| after 4 s, and their ratio: how
much a steering correction overshoots the steady lateral acceleration it asks for
(docs/four_wheel_plant.md, "Lateral transient"). Run with Debian's python from the build tree:
  PYTHONPATH=build/python /usr/bin/python3 tools/steer_step_response.py
"""
import argparse

import numpy as np
import truckmpc as tm


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.02, help="steering step [rad]")
    ap.add_argument("--speeds", type=float, nargs="+", default=[3.5, 10.0, 20.0])
    ap.add_argument("vehicles", nargs="*",
                    default=["vehicles/thesis_truck.yaml", "vehicles/generic_4x2_rigid_truck.yaml"])
    args = ap.parse_args()
    print("| vehicle | v [m/s] | peak a_y [m/s²] | at [ms] | a_y after 4 s [m/s²] | ratio |")
    print("|---|---|---|---|---|---|")
    for path in args.vehicles:
        vehicle = tm.load_vehicle(path)
        for v in args.speeds:
            model = tm.FourWheelModel(vehicle)
            x = model.initial_state(np.array([0.0, 0.0, 0.0, v, 0.0, 0.0]))
            ay = np.array([model.step(x, steer_cmd_rad=args.step)["lateral_accel_mps2"]
                           for _ in range(4000)])
            peak, steady = np.max(np.abs(ay)), np.mean(np.abs(ay[-500:]))
            print(f"| {path} | {v:.1f} | {peak:.3f} | {int(np.argmax(np.abs(ay))) + 1} | "
                  f"{steady:.3f} | {peak / steady:.2f} |")


if __name__ == "__main__":
    main()
