#!/usr/bin/env python3
"""climb's CFC controller driving Lemur in MuJoCo, an independent physics engine.

The scenario is scenarios/lemur_maneuver.yaml (read from the file): Lemur on the vertical
wall of holds/lemur_wall.yaml in its stance `feasible`, raising its chassis 4 cm while
translating 4 cm to the left in 2.5 s (then holding), 3 N·m joint torque limits, physics at
2000 Hz, controller at 200 Hz. `climb.CfcController` is built from the scenario's trajectory,
gains, centering and friction margin exactly as `climb sim` builds it; here it is stepped on
MuJoCo's measured state instead of climb's own simulator, and its torques drive MuJoCo.

The MuJoCo model
    * The robot: robots/lemur.urdf read by MuJoCo's own URDF compiler (visual and collision
      elements removed, no inertia altered: `inertiafromgeom="false"`, `fusestatic="false"`,
      so the finger links stay bodies of their own), plus a free joint on the root link
      `chassis` (MjSpec `add_freejoint`): the floating base. URDF joint limits are kept
      (MuJoCo enforces them; the run never reaches them). No joint damping or friction (the
      URDF has none, nor has climb's rigid-body model).
    * Motors: one `motor`-like actuator per joint (gear 1, ctrlrange ±τmax = ±3 N·m), created
      in climb's joint order, so `data.ctrl[i]` is the torque of `model.joint_names[i]`.
    * Holds: real MuJoCo contacts, no weld or connect constraint. Each hold of the stance is a
      small fixed box pad (half sizes 20 × 20 × 5 mm) whose top face contains the hold point
      and is perpendicular to the hold's normal n. Each fingertip is a sphere of radius
      TIP_RADIUS = 0.1 mm fixed to the finger link, centred at origin + r·n (n expressed in the
      finger frame of the start configuration): at the start the sphere's point nearest the
      pad — where MuJoCo's sphere-box contact acts — IS the finger link origin, Lemur's
      contact point (robots/lemur.yaml pins it there), sitting on the hold point. Together: a
      point contact at the hold with a friction cone about n, condim 3 (no torsional or
      rolling friction), elliptic cones, μ = the hold's friction (0.9) on both geoms.
      Why so small a sphere: the fingers turn by 8–21° during the manoeuvre, and a sticking
      sphere then rolls: the point where the force acts moves r·θ across the pad from the
      finger origin where climb's controller applies it (the origin itself, a point of the
      sphere's surface, only lifts r(1 − cos θ), a cycloid's cusp). With r = 2 mm that is
      0.2–0.5 mm, and enough to push the controller's linear program over the edge of
      feasibility (it runs at the torque limits): 96 degraded ticks and an orientation error
      20 times larger while holding after the move. With 0.1 mm it is ≤ 0.03 mm and the run
      matches climb's. Only tip spheres and pads collide (contype/conaffinity); the rest of
      the robot has no collision geometry, and the wall itself is not modelled (nothing but
      the fingertips comes near it).
    * Contact softness: solref (2 ms, damping ratio 1), solimp (0.9999, 0.9999, 1 mm): a stiff,
      nearly hard contact (the tips sink by ~0.05 µm); impratio 100 makes the frictional
      constraint stiff as well (MuJoCo's friction is soft: with a low impratio a sticking
      contact creeps under a tangential load). The spheres overlap the pads by 10 nm at t = 0
      so that the contacts exist from the first step (geom margin 0).
    * timestep 0.5 ms (the scenario's 2000 Hz physics), implicitfast integrator, Newton solver.
      Gravity (0, 0, −9.81) from the hold set.

Conventions (the glue between the two)
    * Frames: both use the world frame of the hold set (x out of the wall, z up) and the URDF
      link frames; the base is the root link `chassis`.
    * Quaternions: MuJoCo's qpos[3:7] is (w, x, y, z); climb's base pose is
      (x, y, z, qx, qy, qz, qw), scalar LAST.
    * Velocities: MuJoCo's free joint qvel[0:3] is the linear velocity of the body ORIGIN in
      WORLD axes — climb's v_base — and qvel[3:6] is the angular velocity in the BODY frame;
      climb wants ω in world axes: ω = R·ω_body with R the base rotation.
      `verify_free_joint_velocity` checks both against finite differences of MuJoCo's own
      position integration (and mj_objectVelocity).
    * Joints are matched by name (MuJoCo's qpos/dof addresses of each climb joint name).
    * Each controller tick (every 10 physics steps) the controller gets MuJoCo's time and
      state; its torques go to data.ctrl and are held (zero-order hold) until the next tick.

Metrics (as `climb sim` computes them, at every controller tick)
    tracking error: |base origin − desired|, desired = start position + the trajectory's
        offset (waypoints blended with the smoothstep s = 3u² − 2u³, held after the last);
    peak torque ratio: max |τ| / τmax of the torques the controller commands (those applied:
        they are within ctrlrange); peak demand ratio: before the controller's clipping;
    slip: a fingertip (finger link origin) more than 5 mm from its hold point;
    force vs plan: |MuJoCo's contact force − ctrl.planned_force(i)| (the plan of the tick that
        commanded the torques), per hold, in climb's end-effector order;
    fell: tracking error > 0.2 m (climb's rule), no fingertip touching, or a diverged state.

Usage:  python examples/mujoco_cfc.py [--duration S] [--climb PATH]
It prints MuJoCo's figures next to `climb sim scenarios/lemur_maneuver.yaml --controller cfc
--json` (binary: --climb, $CLIMB_BIN, target/release/climb, target/debug/climb or `climb` on
PATH). As a module: `run(duration=3.5) -> dict`, `climb_reference(duration) -> dict`.
Requirements: mujoco (tested 4.1), numpy, pyyaml, and climb's Python bindings.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import yaml

import climb

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "scenarios" / "lemur_maneuver.yaml"

TIP_RADIUS = 1e-4  # m, fingertip sphere (0.1 mm: a point, see the module docstring)
PAD_HALF = (0.02, 0.02, 0.005)  # m, hold pad half sizes (the last along the hold normal)
INITIAL_OVERLAP = 1e-8  # m, so that the contacts exist at t = 0 (geom margin 0)
SOLREF = (0.002, 1.0)  # time constant (s), damping ratio
SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
IMPRATIO = 100.0
SLIP_TOL = 0.005  # m: a fingertip farther than this from its hold has slipped
FALL_TOL = 0.2  # m: climb's "left the plan" distance


# ----------------------------------------------------------------------------------------
# the scenario
# ----------------------------------------------------------------------------------------
def load_scenario(path=SCENARIO):
    """The scenario YAML with its robot and hold-set paths resolved, the stance's
    end-effector → hold map and the holds (id → dict)."""
    path = Path(path)
    sc = yaml.safe_load(path.read_text())
    sc["robot"] = (path.parent / sc["robot"]).resolve()
    sc["holds"] = (path.parent / sc["holds"]).resolve()
    hs = yaml.safe_load(sc["holds"].read_text())
    stance = next(s for s in hs["stances"] if s["name"] == sc["stance"])
    sc["contacts"] = dict(stance["contacts"])  # finger link -> hold id
    sc["hold_data"] = {h["id"]: h for h in hs["holds"]}
    sc["gravity"] = hs.get("gravity", [0.0, 0.0, -9.81])
    sc["waypoints"] = [(float(w[0]), [float(x) for x in w[1:7]]) for w in sc["trajectory"]["waypoints"]]
    return sc


def trajectory_offset(waypoints, t):
    """[dx, dy, dz, droll, dpitch, dyaw] at time t: smoothstep between waypoints (s = 3u² − 2u³,
    u the normalised time in the segment), the first before it, the last after it (as climb)."""
    if t <= waypoints[0][0]:
        return np.array(waypoints[0][1])
    for (t0, a), (t1, b) in zip(waypoints[:-1], waypoints[1:]):
        if t <= t1:
            u = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
            s = u * u * (3.0 - 2.0 * u)
            return np.array(a) + (np.array(b) - np.array(a)) * s
    return np.array(waypoints[-1][1])


# ----------------------------------------------------------------------------------------
# conventions
# ----------------------------------------------------------------------------------------
def quat_wxyz_to_xyzw(q):
    return np.array([q[1], q[2], q[3], q[0]])


def quat_xyzw_to_wxyz(q):
    return np.array([q[3], q[0], q[1], q[2]])


def quat_to_R(q_wxyz):
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q_wxyz, float))
    return R.reshape(3, 3)


def R_to_quat(R):
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).reshape(9))
    return q


def frame_with_z(n):
    """A rotation matrix whose z axis is the unit vector n."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = a - (a @ n) * n
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


# ----------------------------------------------------------------------------------------
# the MuJoCo model
# ----------------------------------------------------------------------------------------
def robot_spec(urdf, gravity):
    """MjSpec of the URDF as MuJoCo's compiler reads it (no visual/collision geoms, inertias
    untouched, fixed-joint links kept as bodies), with a free joint on the root link."""
    root = ET.parse(urdf).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", dict(discardvisual="true", fusestatic="false", balanceinertia="false",
                                        inertiafromgeom="false", boundmass="0", boundinertia="0",
                                        angle="radian"))
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    spec.worldbody.first_body().add_freejoint()
    spec.option.gravity = np.asarray(gravity, float)
    return spec


class JointMap:
    """MuJoCo qpos / dof addresses of climb's joints (by name)."""

    def __init__(self, m, joint_names):
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names]
        missing = [n for n, i in zip(joint_names, ids) if i < 0]
        if missing:
            raise ValueError(f"climb joints missing from the MuJoCo model: {missing}")
        if int(m.jnt_type[0]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise ValueError("MuJoCo's first joint is not the free joint of the base")
        self.qadr = np.array([m.jnt_qposadr[i] for i in ids])
        self.dadr = np.array([m.jnt_dofadr[i] for i in ids])


def set_climb_state(m, d, jmap, base7, q):
    """climb base pose (x, y, z, qx, qy, qz, qw) and q -> MuJoCo qpos, zero velocity."""
    d.qpos[:] = 0.0
    d.qvel[:] = 0.0
    d.qpos[0:3] = base7[0:3]
    d.qpos[3:7] = quat_xyzw_to_wxyz(base7[3:7])
    d.qpos[jmap.qadr] = q


def read_climb_state(d, jmap):
    """MuJoCo state -> climb's (base7, q, v), v = [v_origin (world), ω (world), q̇]."""
    base7 = np.concatenate([d.qpos[0:3], quat_wxyz_to_xyzw(d.qpos[3:7])])
    R = quat_to_R(d.qpos[3:7])
    v = np.concatenate([d.qvel[0:3], R @ d.qvel[3:6], d.qvel[jmap.dadr]])
    return base7, d.qpos[jmap.qadr].copy(), v


def build_model(sc, start_base, start_q, joint_names, torque_limit):
    """The scenario's MuJoCo model (robot + motors + hold pads + fingertip spheres) and the
    finger body ids / hold points, in the order of sc["contacts"]."""
    # 1. the bare robot at the start configuration: the fingers' orientations there
    spec = robot_spec(sc["robot"], sc["gravity"])
    m0 = spec.compile()
    d0 = mujoco.MjData(m0)
    set_climb_state(m0, d0, JointMap(m0, joint_names), start_base, start_q)
    mujoco.mj_kinematics(m0, d0)
    finger_R = {f: d0.xmat[m0.body(f).id].reshape(3, 3).copy() for f in sc["contacts"]}
    finger_p = {f: d0.xpos[m0.body(f).id].copy() for f in sc["contacts"]}

    # 2. the simulation model
    spec = robot_spec(sc["robot"], sc["gravity"])
    o = spec.option
    o.timestep = 1.0 / float(sc["physics_rate"])
    o.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    o.solver = mujoco.mjtSolver.mjSOL_NEWTON
    o.iterations, o.tolerance = 100, 1e-10
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    o.impratio = IMPRATIO

    def contact_geom(g, mu, contype, conaffinity):
        g.friction = [mu, 0.0, 0.0]
        g.condim = 3
        g.contype, g.conaffinity = contype, conaffinity
        g.solref, g.solimp = list(SOLREF), list(SOLIMP)
        g.margin = 0.0

    holds = []
    for finger, hold_id in sc["contacts"].items():
        h = sc["hold_data"][hold_id]
        p = np.asarray(h["position"], float)
        n = np.asarray(h["normal"], float)
        n /= np.linalg.norm(n)
        mu = float(h["friction"])
        if np.linalg.norm(finger_p[finger] - p) > 1e-6:
            raise ValueError(f"{finger} is {np.linalg.norm(finger_p[finger] - p):.3g} m from {hold_id} at the start")
        # the pad: top face through the hold point, perpendicular to n
        pad = spec.worldbody.add_geom()
        pad.name = f"pad_{hold_id}"
        pad.type = mujoco.mjtGeom.mjGEOM_BOX
        pad.size = list(PAD_HALF)
        pad.pos = (p - n * PAD_HALF[2]).tolist()
        pad.quat = R_to_quat(frame_with_z(n)).tolist()
        pad.rgba = [0.6, 0.4, 0.2, 1.0]
        contact_geom(pad, mu, 0, 1)
        # the fingertip: a sphere tangent to the pad at the finger origin (start configuration)
        tip = spec.body(finger).add_geom()
        tip.name = f"tip_{finger}"
        tip.type = mujoco.mjtGeom.mjGEOM_SPHERE
        tip.size = [TIP_RADIUS, 0.0, 0.0]
        tip.pos = (finger_R[finger].T @ (n * (TIP_RADIUS - INITIAL_OVERLAP))).tolist()
        contact_geom(tip, mu, 1, 0)
        holds.append(dict(finger=finger, hold=hold_id, position=p, normal=n, mu=mu))

    for name in joint_names:  # motors in climb's joint order
        a = spec.add_actuator()
        a.name = f"motor_{name}"
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.target = name
        a.gear = [1.0, 0, 0, 0, 0, 0]
        a.gainprm = [1.0] + [0.0] * 9
        a.biasprm = [0.0] * 10
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.ctrlrange = [-torque_limit, torque_limit]

    m = spec.compile()
    if abs(m.body_subtreemass[1] - m0.body_subtreemass[1]) > 1e-12:
        raise RuntimeError("the contact geoms changed the robot's mass")
    for hd in holds:
        hd["body"] = m.body(hd["finger"]).id
        hd["tip_geom"] = m.geom(f"tip_{hd['finger']}").id
        hd["pad_geom"] = m.geom(f"pad_{hd['hold']}").id
    return m, holds


def build_robot_only(scenario=SCENARIO):
    """The bare robot model (free joint, no contacts) of the scenario."""
    sc = load_scenario(scenario)
    return robot_spec(sc["robot"], sc["gravity"]).compile()


def verify_free_joint_velocity(m, seed=0, h=1e-6):
    """Checks MuJoCo's free-joint velocity convention on model m at a random state:
    qvel[0:3] = velocity of the root body ORIGIN in world axes, qvel[3:6] = angular velocity in
    the BODY frame (so ω_world = R·qvel[3:6]). Returns the largest disagreement with central
    finite differences of MuJoCo's own position integration (mj_integratePos) and with
    mj_objectVelocity (~1e-9: the differences' truncation and rounding)."""
    rng = np.random.default_rng(seed)
    d = mujoco.MjData(m)
    d.qpos[0:3] = rng.normal(size=3)
    d.qpos[3:7] = rng.normal(size=4)
    d.qpos[3:7] /= np.linalg.norm(d.qpos[3:7])
    d.qvel[:] = rng.normal(size=m.nv)
    q0 = d.qpos.copy()
    qp, qm = q0.copy(), q0.copy()
    mujoco.mj_integratePos(m, qp, d.qvel, h)
    mujoco.mj_integratePos(m, qm, d.qvel, -h)
    R = quat_to_R(q0[3:7])
    v_fd = (qp[0:3] - qm[0:3]) / (2 * h)  # origin velocity, world axes
    W = (quat_to_R(qp[3:7]) - quat_to_R(qm[3:7])) / (2 * h) @ R.T  # Ṙ Rᵀ = [ω_world]×
    w_fd = np.array([W[2, 1], W[0, 2], W[1, 0]])
    mujoco.mj_forward(m, d)
    ov = np.zeros(6)  # [ω; v] of the body frame (origin), world axes
    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, 1, ov, 0)
    return max(float(np.abs(v_fd - d.qvel[0:3]).max()),
               float(np.abs(w_fd - R @ d.qvel[3:6]).max()),
               float(np.abs(ov[3:6] - d.qvel[0:3]).max()),
               float(np.abs(ov[0:3] - R @ d.qvel[3:6]).max()))


# ----------------------------------------------------------------------------------------
# the run
# ----------------------------------------------------------------------------------------
def make_controller(sc, cmodel, choldset):
    cfc = sc["cfc"]
    return climb.CfcController(
        cmodel, choldset, stance=sc["stance"], trajectory=sc["waypoints"],
        kp=cfc["kp"], kd=cfc["kd"], centering=cfc["centering"], friction_margin=cfc["friction_margin"],
        torque_limit=sc["torque_limit"])


def contact_forces(m, d, holds):
    """World force of each hold ON the robot (N), from MuJoCo's tip-pad contacts (zero when
    the fingertip does not touch its pad)."""
    out = np.zeros((len(holds), 3))
    f6 = np.zeros(6)
    for k in range(d.ncon):
        c = d.contact[k]
        g = (int(c.geom[0]), int(c.geom[1]))
        for i, hd in enumerate(holds):
            if set(g) == {hd["tip_geom"], hd["pad_geom"]}:
                mujoco.mj_contactForce(m, d, k, f6)  # contact frame (normal first): geom1 on geom2
                f = c.frame.reshape(3, 3).T @ f6[:3]
                out[i] += f if g[1] == hd["tip_geom"] else -f
    return out


def friction_usage(f, hd):
    """|f_t| / (μ f_n) of force f on hold hd (the exact cone; inf when not pressing)."""
    fn = float(f @ hd["normal"])
    ft = float(np.linalg.norm(f - fn * hd["normal"]))
    return ft / (hd["mu"] * fn) if fn > 0 else math.inf


def run(duration=3.5, scenario=SCENARIO):
    """Runs the scenario in MuJoCo for `duration` s with climb's CFC controller; returns the
    metrics (see the module docstring) as a dict."""
    wall0 = time.perf_counter()
    sc = load_scenario(scenario)
    cmodel = climb.Model.from_urdf(str(sc["robot"]))
    choldset = climb.HoldSet.from_yaml(str(sc["holds"]))
    ctrl = make_controller(sc, cmodel, choldset)
    tau_max = float(sc["torque_limit"])
    start_base, start_q = ctrl.start_base.copy(), ctrl.start_q.copy()
    joint_names = list(cmodel.joint_names)
    # the contacts in climb's end-effector order, the order of ctrl.planned_force(i)
    sc["contacts"] = {f: sc["contacts"][f] for f in cmodel.end_effector_names if f in sc["contacts"]}

    m, holds = build_model(sc, start_base, start_q, joint_names, tau_max)
    d = mujoco.MjData(m)
    jmap = JointMap(m, joint_names)
    set_climb_state(m, d, jmap, start_base, start_q)
    mujoco.mj_forward(m, d)
    ncon0 = d.ncon

    per_tick = max(1, round(float(sc["physics_rate"]) / float(sc["controller_rate"])))
    steps = round(duration * float(sc["physics_rate"]))
    p0 = start_base[0:3].copy()
    R0 = quat_to_R(quat_xyzw_to_wxyz(start_base[3:7]))
    tau = np.zeros(len(joint_names))
    bad_qacc = int(mujoco.mjtWarning.mjWARN_BADQACC)

    errs, peak_tau, peak_demand, max_usage, max_rot, max_df = [], 0.0, 0.0, 0.0, 0.0, 0.0
    drift = np.zeros(len(holds))
    degraded, lost, limit_rows = 0, 0, 0
    fell, stopped = False, None
    for k in range(steps):
        if k % per_tick == 0:  # a controller tick, on MuJoCo's measured state
            if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
                fell, stopped = True, f"non-finite state at t = {d.time:.4f} s"
                break
            base7, q, v = read_climb_state(d, jmap)
            ctrl.step(d.time, base7, q, v, out=tau)
            d.ctrl[:] = tau  # held until the next tick
            if k == 0:
                mujoco.mj_forward(m, d)  # the contact forces under the first command
            degraded += bool(ctrl.degraded)
            peak_tau = max(peak_tau, float(np.abs(tau).max()) / tau_max)
            peak_demand = max(peak_demand, float(np.abs(ctrl.demand).max()) / tau_max)
            # tracking (as climb sim: base origin vs the planned position at this tick)
            desired = p0 + trajectory_offset(sc["waypoints"], d.time)[0:3]
            err = float(np.linalg.norm(d.qpos[0:3] - desired))
            errs.append(err)
            Rt = quat_to_R(d.qpos[3:7])
            max_rot = max(max_rot, float(np.arccos(np.clip((np.trace(R0.T @ Rt) - 1.0) / 2.0, -1.0, 1.0))))
            # the holds: fingertip drift, MuJoCo's contact forces (those of the last step, under
            # the command being replaced) against the plan and the true friction cone
            forces = contact_forces(m, d, holds)
            for i, hd in enumerate(holds):
                drift[i] = max(drift[i], float(np.linalg.norm(d.xpos[hd["body"]] - hd["position"])))
            touching = [float(f @ hd["normal"]) > 0 for f, hd in zip(forces, holds)]
            lost += touching.count(False)
            max_usage = max([max_usage] + [friction_usage(f, hd) for f, hd, t in zip(forces, holds, touching) if t])
            if k > 0:
                max_df = max(max_df, max(float(np.linalg.norm(f - planned)) for f, planned in zip(forces, planned_prev)))
            planned_prev = [ctrl.planned_force(i).copy() for i in range(len(holds))]
            limit_rows = max(limit_rows, int(np.sum(d.efc_type[:d.nefc] == mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)))
            if err > FALL_TOL or not any(touching):
                fell, stopped = True, f"fell at t = {d.time:.4f} s"
                break
        mujoco.mj_step(m, d)
        if d.warning[bad_qacc].number > 0:
            fell, stopped = True, f"MuJoCo diverged at t = {d.time:.4f} s"
            break
    if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
        fell, stopped = True, "non-finite state at the end"

    errs = np.array(errs)
    slipped = [hd["finger"] for hd, x in zip(holds, drift) if x > SLIP_TOL]
    return dict(
        engine=f"mujoco {mujoco.__version__}",
        duration=float(d.time),
        ticks=len(errs),
        max_tracking_error=float(errs.max()) if len(errs) else math.nan,
        rms_tracking_error=float(np.sqrt(np.mean(errs ** 2))) if len(errs) else math.nan,
        final_tracking_error=float(errs[-1]) if len(errs) else math.nan,
        max_orientation_error=max_rot,
        peak_torque_ratio=peak_tau,
        peak_demand_ratio=peak_demand,
        slips=slipped,
        fingertip_drift={hd["finger"]: float(x) for hd, x in zip(holds, drift)},
        max_fingertip_drift=float(drift.max()),
        max_friction_usage=max_usage,
        max_force_vs_plan=max_df,
        contacts_at_start=int(ncon0),
        contact_lost_ticks=int(lost),
        joint_limit_rows=limit_rows,
        degraded_ticks=degraded,
        fell=fell,
        stopped=stopped,
        wall_time=time.perf_counter() - wall0,
    )


# ----------------------------------------------------------------------------------------
# climb's own simulator, for comparison
# ----------------------------------------------------------------------------------------
def find_climb(explicit=None):
    """The climb CLI: `explicit`, $CLIMB_BIN, target/release/climb, target/debug/climb, PATH."""
    for c in (explicit, os.environ.get("CLIMB_BIN"), REPO / "target" / "release" / "climb",
              REPO / "target" / "debug" / "climb", shutil.which("climb")):
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return str(c)
    raise FileNotFoundError("no climb binary (set CLIMB_BIN or build target/release/climb)")


def climb_reference(duration=3.5, scenario=SCENARIO, climb_bin=None):
    """`climb sim SCENARIO --controller cfc --json` (from the repository root), as a dict."""
    cmd = [find_climb(climb_bin), "sim", str(Path(scenario).resolve()), "--controller", "cfc",
           "--duration", repr(float(duration)), "--json"]
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def comparison_table(mj, ref):
    rows = [
        ("max tracking error (mm)", 1e3 * ref["max_tracking_error"], 1e3 * mj["max_tracking_error"]),
        ("rms tracking error (mm)", 1e3 * ref["rms_tracking_error"], 1e3 * mj["rms_tracking_error"]),
        ("peak |τ|/τmax", ref["peak_torque_ratio"], mj["peak_torque_ratio"]),
        ("peak demand |τ|/τmax", ref.get("peak_demand_ratio", math.nan), mj["peak_demand_ratio"]),
        ("degraded ticks", ref.get("degraded_ticks", math.nan), mj["degraded_ticks"]),
    ]
    lines = [f"{'':28s} {'climb sim':>12s} {'MuJoCo':>12s}"]
    lines += [f"{name:28s} {a:12.4f} {b:12.4f}" for name, a, b in rows]
    slips_ref = ", ".join(s["link"] for s in ref["slips"]) or "none"
    lines.append(f"{'slips':28s} {slips_ref:>12s} {', '.join(mj['slips']) or 'none':>12s}")
    lines.append(f"{'fell':28s} {str(ref['fell']):>12s} {str(mj['fell']):>12s}")
    return "\n".join(lines)


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=3.5)
    ap.add_argument("--climb", help="climb binary (default: $CLIMB_BIN, target/release/climb, ...)")
    args = ap.parse_args(argv)
    mj = run(args.duration)
    print(f"Lemur, {SCENARIO.relative_to(REPO)}, {mj['duration']:.3f} s simulated, {mj['ticks']} controller ticks")
    try:
        ref = climb_reference(args.duration, climb_bin=args.climb)
    except (FileNotFoundError, RuntimeError) as e:
        print(f"(no comparison with climb's simulator: {e})")
        ref = None
    if ref is not None:
        print(comparison_table(mj, ref))
    drift = ", ".join(f"{f} {1e3 * x:.4f}" for f, x in mj["fingertip_drift"].items())
    print(f"MuJoCo only: fingertip drift from the holds (mm): {drift}")
    print(f"  max friction usage {mj['max_friction_usage']:.3f} (the controller plans within μ × {load_scenario()['cfc']['friction_margin']}), "
          f"max |f_MuJoCo − f_planned| {mj['max_force_vs_plan']:.3f} N")
    print(f"  max chassis rotation {math.degrees(mj['max_orientation_error']):.4f}°, final tracking error "
          f"{1e3 * mj['final_tracking_error']:.4f} mm")
    print(f"  contacts at t = 0: {mj['contacts_at_start']}, fingertip-ticks without contact: "
          f"{mj['contact_lost_ticks']}, joint-limit constraints active (max): {mj['joint_limit_rows']}")
    print(f"free-joint velocity convention check: max error {verify_free_joint_velocity(build_robot_only()):.2e}")
    print(f"wall time of the MuJoCo run: {mj['wall_time']:.2f} s")
    if mj["stopped"]:
        print(f"MuJoCo run stopped: {mj['stopped']}")
    return 0 if not mj["fell"] and not mj["slips"] else 1


if __name__ == "__main__":
    sys.exit(main())
