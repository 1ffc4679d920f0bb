#!/usr/bin/env python3
"""climb's simulator against MuJoCo on the same robot at the same physics rate, in one run.

    python benches/sim_vs_mujoco.py [--repeats 5]

(from the repository root, in a Python with `climb` (pip install ./python) and `mujoco`.)

Three runs, interleaved in each repeat so that they share the machine's state:

  * MuJoCo, the same scenario: scenarios/lemur_maneuver.yaml in MuJoCo as
    examples/mujoco_cfc.py builds it (robots/lemur.urdf by MuJoCo's URDF reader, free joint on
    the chassis, a motor per joint at the torque limit, the four holds as real contacts:
    fingertip spheres on box pads, elliptic cones with the holds' μ), timestep 0.5 ms
    (2000 Hz), implicitfast, Newton with MuJoCo's default tolerance and iterations, driven by
    climb's CFC controller at 200 Hz. Only MuJoCo's stepping is timed (`mj_step(m, d, 10)`
    between controller ticks): the controller's time, and Python's, are left out of
    MuJoCo's figure. The run must hold (tracking error under 1 mm, every contact kept).
  * MuJoCo, the bare robot: the same model without the holds or motors
    (`build_robot_only`), zero controls, 7000 steps in one `mj_step(m, d, 7000)` call: no
    contacts and no controller, the cheapest MuJoCo can be on this robot, and a floor, not
    the same work.
  * climb: the same scenario under CFC (2000 Hz physics, 200 Hz controller), loaded once
    (`climb.Scenario`, as MuJoCo's model is compiled once), then `climb.simulate(scenario,
    "cfc")` timed: contacts with slip detection, the controller's linear program every tick,
    the recording of every tick and its conversion to numpy included.

Prints each in µs per physics step and simulated seconds per wall second (best of the
repeats, and the median), and climb's speed against each MuJoCo run. The paper claims of the
run (completes, peak torque ratio 1.0, no slip) are checked on every climb run (exit 1
otherwise).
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


def mujoco_scenario(ex):
    """The scenario's MuJoCo model with its holds and motors, the controller maker and the
    state setter: `run()` times one 3.5 s run under CFC (mj_step only) and checks it holds."""
    sc = ex.load_scenario(SCENARIO)
    cmodel = climb.Model.from_urdf(str(sc["robot"]))
    choldset = climb.HoldSet.from_yaml(str(sc["holds"]))
    names = list(cmodel.joint_names)
    sc["contacts"] = {f: sc["contacts"][f] for f in cmodel.end_effector_names if f in sc["contacts"]}
    ctrl = ex.make_controller(sc, cmodel, choldset)
    start_base, start_q = ctrl.start_base.copy(), ctrl.start_q.copy()
    m, holds = ex.build_model(sc, start_base, start_q, names, float(sc["torque_limit"]))
    default = mujoco.MjModel.from_xml_string("<mujoco/>").opt
    m.opt.tolerance, m.opt.iterations = default.tolerance, default.iterations
    d = mujoco.MjData(m)
    jmap = ex.JointMap(m, names)
    per_tick = round(float(sc["physics_rate"]) / float(sc["controller_rate"]))
    steps = round(3.5 * float(sc["physics_rate"]))
    p0 = start_base[0:3].copy()

    def run():
        c = ex.make_controller(sc, cmodel, choldset)
        mujoco.mj_resetData(m, d)
        ex.set_climb_state(m, d, jmap, start_base, start_q)
        mujoco.mj_forward(m, d)
        tau = np.zeros(len(names))
        stepping, worst, fewest = 0.0, 0.0, len(holds)
        for _ in range(0, steps, per_tick):
            base7, q, v = ex.read_climb_state(d, jmap)
            c.step(d.time, base7, q, v, out=tau)
            d.ctrl[:] = tau
            desired = p0 + ex.trajectory_offset(sc["waypoints"], d.time)[0:3]
            worst = max(worst, float(np.linalg.norm(d.qpos[0:3] - desired)))
            t0 = time.perf_counter()
            mujoco.mj_step(m, d, per_tick)
            stepping += time.perf_counter() - t0
            fewest = min(fewest, d.ncon)
        if worst > 1e-3 or fewest < len(holds):
            raise RuntimeError(f"MuJoCo's run does not hold: error {worst:.3g} m, {fewest} contacts")
        return stepping / steps

    return run


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    ex = load_example()
    mb = ex.build_robot_only(str(SCENARIO))
    mb.opt.timestep = 0.0005
    mb.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    db = mujoco.MjData(mb)
    steps = 7000
    mj_run = mujoco_scenario(ex)
    # Loaded once, as MuJoCo's model is compiled once above: the runs are timed, not the
    # file's parsing and validation (about 1.5 ms).
    sc = climb.Scenario(SCENARIO)
    mj, bare, cl = [], [], []
    for _ in range(args.repeats):
        mj.append(mj_run())
        mujoco.mj_resetData(mb, db)
        t0 = time.perf_counter()
        mujoco.mj_step(mb, db, steps)
        bare.append((time.perf_counter() - t0) / steps)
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
    print(f"{'':52} {'µs/step best':>12} {'median':>8} {'sim s/wall s':>13}")
    for name, t in (("MuJoCo, lemur_maneuver's holds (4 contacts, CFC)", mj),
                    ("MuJoCo, bare robot (no contacts, no controller)", bare),
                    ("climb, lemur_maneuver under CFC", cl)):
        print(f"{name:52} {1e6 * min(t):12.2f} {1e6 * statistics.median(t):8.2f} "
              f"{1 / (2000 * min(t)):13.1f}")
    for name, t in (("the same scenario", mj), ("the bare robot", bare)):
        print(f"climb / MuJoCo on {name}: {min(t) / min(cl):.2f}x (best), "
              f"{statistics.median(t) / statistics.median(cl):.2f}x (median)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
