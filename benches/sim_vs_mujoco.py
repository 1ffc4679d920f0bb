#!/usr/bin/env python3
"""climb's simulator against MuJoCo on the same robot at the same physics rate, in one run.

    python benches/sim_vs_mujoco.py [--repeats 5]

(from the repository root, in a Python with `climb` (pip install ./python) and `mujoco`.)

  * MuJoCo: robots/lemur.urdf compiled by MuJoCo's URDF reader with a free joint on the
    chassis (examples/mujoco_cfc.py `build_robot_only`: no collision geometry, the robot's
    inertias as written), timestep 0.5 ms (2000 Hz), implicitfast, zero controls: `mj_step`
    timed over 7000 steps (3.5 simulated s) from the scenario's start — the engine's bare
    step, no contacts and no controller (the cheapest MuJoCo can be on this robot).
  * climb: scenarios/lemur_maneuver.yaml under CFC (2000 Hz physics, 200 Hz controller),
    loaded once (`climb.Scenario`, as MuJoCo's model is compiled once), then
    `climb.simulate(scenario, "cfc")` timed: contacts with slip detection, the controller's
    linear program every tick, the recording of every tick and its conversion to numpy
    included.

Prints both in µs per physics step and simulated seconds per wall second (best of the
repeats, and the median), and their ratio. The paper claims of the run (completes, peak
torque ratio 1.0, no slip) are checked on every climb run (exit 1 otherwise).
"""

import argparse
import importlib.util
import pathlib
import platform
import statistics
import sys
import time

import mujoco
import numpy as np

import climb

ROOT = pathlib.Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "lemur_maneuver.yaml"


def load_example():
    spec = importlib.util.spec_from_file_location("mujoco_cfc", ROOT / "examples" / "mujoco_cfc.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    ex = load_example()
    m = ex.build_robot_only(str(SCENARIO))
    m.opt.timestep = 0.0005
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    d = mujoco.MjData(m)
    steps = 7000
    mj = []
    for _ in range(args.repeats):
        mujoco.mj_resetData(m, d)
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        mj.append((time.perf_counter() - t0) / steps)
    # Loaded once, as MuJoCo's model is compiled once above: the runs are timed, not the
    # file's parsing and validation (about 1.5 ms).
    sc = climb.Scenario(SCENARIO)
    cl = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        r = climb.simulate(sc, "cfc")
        dt = time.perf_counter() - t0
        s = r["summary"]
        if not (s["completed"] and not s["slips"] and abs(s["peak_torque_ratio"] - 1.0) < 1e-6):
            print(f"climb's run does not reproduce the paper's claims: {s}", file=sys.stderr)
            return 1
        cl.append(dt / (s["duration"] * 2000.0))
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"mujoco {mujoco.__version__}")
    print(f"{'':44} {'µs/step best':>12} {'median':>8} {'sim s/wall s':>13}")
    for name, t in (("MuJoCo, bare robot, no contacts (2000 Hz)", mj),
                    ("climb, lemur_maneuver under CFC (2000 Hz)", cl)):
        print(f"{name:44} {1e6 * min(t):12.2f} {1e6 * statistics.median(t):8.2f} "
              f"{1 / (2000 * min(t)):13.1f}")
    print(f"climb / MuJoCo speed: {min(mj) / min(cl):.2f}x (best), "
          f"{statistics.median(mj) / statistics.median(cl):.2f}x (median)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
