#!/usr/bin/env python3
"""climb's climbing controller driving a whole planned climb in MuJoCo, an independent
physics engine.

The scenario (default scenarios/lemur_climb.yaml: Lemur, 1 m up holds/lemur_climb_wall.yaml,
38 limb moves planned by `climb plan`) is loaded by climb (`climb.Scenario`), and
`climb.Controller(scenario, "cfc")` is the controller `climb sim` runs: each step shifts the
chassis, unloads the limb, breaks it away, swings it along the plan's path, comes down onto
the new hold feeling for it, loads it; a step that does not find its hold stops the climb.
Here it is stepped on MuJoCo's measured state and the contact forces MuJoCo computes, and its
torques drive MuJoCo.

The MuJoCo model (as examples/mujoco_cfc.py builds the maneuver's, with every hold of the
climb): the robot's URDF by MuJoCo's own compiler with a free joint on its root link, a
motor per joint at the scenario's torque limit (or the URDF's effort), each end effector a
0.1 mm sphere at its link origin (its contact point), and every hold a limb of the plan goes
to a box pad (40 × 40 × 10 mm: half-sizes `PAD_HALF`) whose top face holds the hold point,
normal to the hold's normal, with the hold's μ (elliptic cones, condim 3, stiff solref/solimp, impratio 100). A
tip collides only with the pads of its own limb's holds (contype/conaffinity bits): passing
another limb's hold it is not caught, as in climb's simulator. The wall itself is not
modelled. 2 kHz, implicitfast, Newton; the controller at the scenario's rate, its torques held
between ticks.

Figures (at every controller tick): completed (the controller finished its climb within the
scenario's duration, the chassis within 2 cm of the plan's last pose, nothing fell), touches
(a tip starting contact with one of its pads), chatter (a touch within 20 ms of the same
tip's release: MuJoCo's soft contact flickering under a light load), releases, slips (a tip that moves
more than 5 mm from where it touched a pad while touching it), the chassis's height gained,
the peak torque ratio.

Usage:  python examples/mujoco_climb.py [SCENARIO] [--duration S] [--blind]
(`--blind`: no force sensing; touch-downs by position.)  As a module: `run(path) -> dict`.
Requirements: mujoco (tested 4.1), numpy, pyyaml, and climb's Python bindings.
"""

import argparse
import importlib.util
import math
import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import yaml

import climb

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "scenarios" / "lemur_climb.yaml"
SLIP_TOL = 0.005  # m: a tip this far from where it touched, still touching
CHATTER = 0.02  # s: a touch this soon after the same tip let go is chatter, not a new touch
PAD_HALF = (0.02, 0.02, 0.005)


def _cfc_example():
    spec = importlib.util.spec_from_file_location("mujoco_cfc", REPO / "examples" / "mujoco_cfc.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _robot_and_gravity(path):
    """The robot's URDF and the gravity of a climb's scenario (its plan names both)."""
    path = Path(path)
    sc = yaml.safe_load(path.read_text())
    plan_path = (path.parent / sc["plan"]) if "plan" in sc else path
    plan = yaml.safe_load(plan_path.read_text())
    holds = yaml.safe_load((plan_path.parent / plan["holds"]).read_text())
    last = plan["steps"][-1]["base"] if plan["steps"] else plan["start"]["base"]
    return plan_path.parent / plan["robot"], holds.get("gravity", [0, 0, -9.81]), sc, np.array(last[:3])


def build(ctrl, urdf, gravity, rate, torque_limit, ex):
    """The MuJoCo model of the climb: robot, motors, tip spheres, pads. Returns (model, tips,
    pads) with tips[i] the geom id of end effector i and pads a list of (end effector index,
    geom id, hold point, normal)."""
    names = ctrl.end_effector_names
    model = climb.Model.from_urdf(str(urdf))
    # The end effectors' orientations at the start, on their first holds: each tip sphere
    # is centred r along that hold's normal from the link origin, so that its point nearest
    # the pad is the origin (the contact point), as in examples/mujoco_cfc.py.
    m0 = ex.robot_spec(str(urdf), gravity).compile()
    d0 = mujoco.MjData(m0)
    ex.set_climb_state(m0, d0, ex.JointMap(m0, list(model.joint_names)), ctrl.start_base, ctrl.start_q)
    mujoco.mj_kinematics(m0, d0)
    first = {}
    for e, _, _, n, _ in ctrl.holds:
        first.setdefault(e, np.asarray(n, float))
    spec = ex.robot_spec(str(urdf), gravity)
    o = spec.option
    o.timestep = 1.0 / rate
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = ex.IMPRATIO
    if len(names) > 30:
        raise ValueError("more end effectors than contype bits")

    def contact(g, mu, contype, conaffinity):
        g.friction = [mu, 0.0, 0.0]
        g.condim = 3
        g.contype, g.conaffinity = contype, conaffinity
        g.solref, g.solimp = list(ex.SOLREF), list(ex.SOLIMP)
        g.margin = 0.0

    for i, e in enumerate(names):
        tip = spec.body(e).add_geom()
        tip.name = f"tip_{e}"
        tip.type = mujoco.mjtGeom.mjGEOM_SPHERE
        tip.size = [ex.TIP_RADIUS, 0.0, 0.0]
        n = first.get(e, np.array([0.0, 0.0, 1.0]))
        R = d0.xmat[m0.body(e).id].reshape(3, 3)
        tip.pos = (R.T @ (n * (ex.TIP_RADIUS - ex.INITIAL_OVERLAP))).tolist()
        contact(tip, 1.0, 1 << i, 0)
    pads = []
    for e, hold, p, n, mu in ctrl.holds:
        p, n = np.asarray(p, float), np.asarray(n, float)
        pad = spec.worldbody.add_geom()
        pad.name = f"pad_{e}_{hold}"
        pad.type = mujoco.mjtGeom.mjGEOM_BOX
        pad.size = list(PAD_HALF)
        pad.pos = (p - n * PAD_HALF[2]).tolist()
        pad.quat = ex.R_to_quat(ex.frame_with_z(n)).tolist()
        contact(pad, mu, 0, 1 << names.index(e))
        pads.append((names.index(e), f"pad_{e}_{hold}", p, n))
    efforts = dict(zip(model.joint_names, model.torque_limits))
    for name in model.joint_names:
        a = spec.add_actuator()
        a.name = f"motor_{name}"
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.target = name
        a.gear = [1.0, 0, 0, 0, 0, 0]
        a.gainprm = [1.0] + [0.0] * 9
        a.biasprm = [0.0] * 10
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        lim = torque_limit if torque_limit else (efforts[name] or 1e6)
        a.ctrlrange = [-lim, lim]
    m = spec.compile()
    tips = [m.geom(f"tip_{e}").id for e in names]
    pads = [(i, m.geom(g).id, p, n) for i, g, p, n in pads]
    return m, tips, pads, list(model.joint_names)


def tip_forces(m, d, tips, pads, out, where):
    """World force of the pads on each tip (N) into out; where[i] = the pad geom touched."""
    out[:] = 0.0
    where.clear()
    f6 = np.zeros(6)
    tip_of = {g: i for i, g in enumerate(tips)}
    pad_ids = {g for _, g, _, _ in pads}
    for k in range(d.ncon):
        c = d.contact[k]
        g0, g1 = int(c.geom[0]), int(c.geom[1])
        if g0 in tip_of and g1 in pad_ids:
            i, pad, sign = tip_of[g0], g1, -1.0
        elif g1 in tip_of and g0 in pad_ids:
            i, pad, sign = tip_of[g1], g0, 1.0
        else:
            continue
        mujoco.mj_contactForce(m, d, k, f6)  # contact frame (normal first): geom0 on geom1
        out[i] += sign * (c.frame.reshape(3, 3).T @ f6[:3])
        where[i] = pad


def run(path=SCENARIO, duration=None, blind=False):
    ex = _cfc_example()
    sc_loaded = climb.Scenario(str(path))
    ctrl = climb.Controller(sc_loaded, "cfc")
    urdf, gravity, sc_yaml, last_base = _robot_and_gravity(path)
    rate = float(sc_loaded.physics_rate)
    per_tick = max(1, round(rate / float(sc_loaded.controller_rate)))
    m, tips, pads, joint_names = build(ctrl, urdf, gravity, rate, sc_yaml.get("torque_limit"), ex)
    d = mujoco.MjData(m)
    jmap = ex.JointMap(m, joint_names)
    ex.set_climb_state(m, d, jmap, ctrl.start_base, ctrl.start_q)
    mujoco.mj_forward(m, d)
    duration = float(duration if duration is not None else sc_loaded.duration)
    steps = int(round(duration * rate))
    n_ee = len(tips)
    forces = np.zeros((n_ee, 3))
    where, was = {}, {}
    touched_at = {}
    tau = np.zeros(len(joint_names))
    limits = np.array([m.actuator_ctrlrange[i][1] for i in range(m.nu)])
    touches = releases = slips = chatter = 0
    released_at = {}
    slipped = set()
    peak = 0.0
    z0 = float(d.qpos[2])
    fell, stopped = False, None
    lost = 0
    wall0 = time.perf_counter()
    k = 0
    while k < steps:
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            fell, stopped = True, f"non-finite state at t = {d.time:.3f} s"
            break
        tip_forces(m, d, tips, pads, forces, where)
        for i in range(n_ee):
            now, before = where.get(i), was.get(i)
            p = d.geom_xpos[tips[i]].copy()
            if now is not None and before is None:
                if d.time - released_at.get(i, -1.0) < CHATTER:
                    chatter += 1
                else:
                    touches += 1
                touched_at[i] = p
            elif now is None and before is not None:
                releases += 1
                released_at[i] = d.time
                touched_at.pop(i, None)
            elif now is not None and np.linalg.norm(p - touched_at[i]) > SLIP_TOL:
                if (i, now) not in slipped:
                    slips += 1
                    slipped.add((i, now))
                touched_at[i] = p
        was = dict(where)
        # climb's holds are caught only from above: a pad is solid for its limb's tip while
        # the tip is above the pad's top face (or within 0.5 mm under it), and not while it
        # is further under it (climb's holds have no volume: a limb may pass beside or under
        # one, as the plan's paths do).
        for i, g, p, n in pads:
            above = float(n @ (d.geom_xpos[tips[i]] - p)) >= -5e-4
            m.geom_conaffinity[g] = (1 << i) if above else 0
        base7, q, v = ex.read_climb_state(d, jmap)
        ctrl.step(d.time, base7, q, v, forces=None if blind else forces, out=tau)
        d.ctrl[:] = tau
        peak = max(peak, float(np.max(np.abs(tau) / limits)))
        if not where:
            lost = lost + 1
            if lost * per_tick / rate > 0.05:
                fell, stopped = True, f"no tip on a pad since t = {d.time - 0.05:.3f} s"
                break
        else:
            lost = 0
        if ctrl.finished:
            break
        mujoco.mj_step(m, d, per_tick)
        k += per_tick
    end = np.array(d.qpos[0:3])
    off = float(np.linalg.norm(end - last_base))
    completed = bool(ctrl.finished and not fell and off < 0.02)
    return dict(
        engine=f"mujoco {mujoco.__version__}",
        scenario=str(path),
        completed=completed,
        fell=fell,
        stopped=stopped,
        simulated=float(d.time),
        height_gain=float(end[2] - z0),
        end=end.tolist(),
        end_off_plan=off,
        touches=touches,
        chatter=chatter,
        releases=releases,
        slips=slips,
        peak_torque_ratio=peak,
        wall_time=time.perf_counter() - wall0,
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", nargs="?", default=str(SCENARIO))
    ap.add_argument("--duration", type=float)
    ap.add_argument("--blind", action="store_true")
    a = ap.parse_args(argv)
    r = run(a.scenario, a.duration, a.blind)
    for key, value in r.items():
        if isinstance(value, float):
            print(f"{key:18} {value:.4g}")
        elif key == "end":
            print(f"{key:18} [{', '.join(f'{x:.4f}' for x in value)}]")
        else:
            print(f"{key:18} {value}")
    return 0 if r["completed"] else 1


if __name__ == "__main__":
    sys.exit(main())
