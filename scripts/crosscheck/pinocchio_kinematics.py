#!/usr/bin/env python3
"""Cross-check `climb kinematics --dynamics --json` against Pinocchio.

For each robot (an example-robot-data name from ROBOTS below, or a URDF path) and
N random configurations, run

    climb kinematics URDF --base=x,y,z,roll,pitch,yaw --q=name=value,...
          --dynamics --v=name=value,... --base-velocity=vx,vy,vz,wx,wy,wz
          --gravity=gx,gy,gz --json [--package-path=DIR]

(value flags are written `--flag=value` so that a leading minus sign is never read
as a flag; `--base`/`--base-velocity` are omitted for fixed-base robots), compute the
same quantities with Pinocchio, convert them to climb's conventions and print the
max abs error per quantity.  Exit 0 when every error is <= --tol (default 1e-9),
1 when some error exceeds it, 2 on an error (climb failed, JSON malformed, ...).

`--self-test` does not need climb: it checks the Pinocchio side *and the
conversions below* against an independent numpy model of the URDF (own URDF
parser + forward kinematics, no Pinocchio) differentiated numerically.  Run it
after any change to this file.

Requirements: `pip install pin example-robot-data numpy` (tested: pin 4.1.0,
example-robot-data 6.0.0; the PyPI example-robot-data ships data only, no Python module:
URDFs are in <site-packages>/cmeel.prefix/share/example-robot-data/robots/, and their meshes
are `package://example-robot-data/robots/...`, so `--package-path` is
<site-packages>/cmeel.prefix/share).

Usage:
    python3 scripts/crosscheck/pinocchio_kinematics.py --self-test          # no climb needed
    python3 scripts/crosscheck/pinocchio_kinematics.py [-n 5] [--climb target/release/climb]
    python3 scripts/crosscheck/pinocchio_kinematics.py solo12 talos_full path/to/robot.urdf \
        --package-path DIR --tol 1e-9 --gravity=0,0,-9.81
    python3 scripts/crosscheck/pinocchio_kinematics.py --list / --dry-run

Self-test: for every robot (ROBOTS plus three synthetic URDFs exercising a non-unit axis,
continuous and prismatic joints, a mimic chain with offsets, a `floating` root joint with an
<origin>, a fixed base with a massive link welded to world) and random (pose, q, nu), the
Pinocchio-derived climb quantities are compared with a numpy model: link positions, mass
and CoM from its own FK; Jacobians and g = dV/dq by 4th-order finite differences of FK
along each climb velocity coordinate (base translation p += eps·e_k, base rotation
R <- exp(eps·[e_k]) R: world axes); M = sum_b m_b Jc^T Jc + Jw^T I_b Jw from those FD body
Jacobians; h from Newton-Euler along the trajectory with constant climb velocity
(p = p0 + v t, R = exp([w] t) R0, q = q0 + qdot t):
h = sum_b Jc^T m_b (c_ddot - g) + Jw^T (I_b w_dot + w x I_b w), accelerations by FD in time.

Conventions (climb, /work/shared/docs/conventions.md) and how Pinocchio is mapped to them
-----------------------------------------------------------------------------------------
Base.
  * URDF root link named `world` (joined to the robot by fixed/1-DoF joints): fixed base,
    Pinocchio model built without a root joint, nbase = 0.
  * URDF root joint `floating`: Pinocchio turns it into a free-flyer itself; the base link
    is that joint's child (its pose is what `--base` gives).
  * otherwise (no joint to a `world` link): 6-DoF floating base AT THE ROOT LINK, Pinocchio
    `buildModelFromUrdf(path, pin.JointModelFreeFlyer())`.  This includes root links that
    are massless dummies (a1 `base` -fixed-> `trunk`, anymal_c `base`), and arms that have
    no world link (panda, kinova): climb treats those as floating too.
  * `planar` root joints are not supported here (none in example-robot-data).
  * Base pose `[x,y,z,roll,pitch,yaw]` is the base link's pose in world,
    R = Rz(yaw)·Ry(pitch)·Rx(roll).  Pinocchio free-flyer q = [p; quaternion(R)] (times
    the inverse of the floating joint's <origin> when the URDF has one).

Velocity coordinates.
  climb's base velocity is nu_b = [v; w]: velocity of the base-frame origin and angular
  velocity, BOTH IN WORLD AXES.  Pinocchio's free-flyer velocity is the body twist in the
  base frame: v_pin_b = [R^T v; R^T w].  Joint velocities: climb has one coordinate per
  non-mimic 1-DoF joint; mimic joints follow q_m = a·q_s + b (chains resolved), so the
  Pinocchio model is built with mimic joints as ordinary joints (mimic=False: Pinocchio
  4.1's own mimic support refuses talos_full_v2 / romeo, whose source joint is parsed
  after the mimic joint) and folded:  v_pin_j = G·nu_j, G = d q_full / d q_indep
  (rows of mimic joints = a·e_source).  Altogether

      v_pin = B(q)·nu,   B = blockdiag(R^T, R^T, G),
      d/dt(B)·nu = [-R^T (w x v); 0; 0]      (dR/dt = [w]x R, so d(R^T)/dt = -R^T [w]x;
                                               the w-row term is -R^T(w x w) = 0; G const).

  Continuous joints: climb takes the angle theta, Pinocchio's q holds (cos theta, sin theta),
  one velocity coordinate.

Quantities (J_pin = Pinocchio frame Jacobian, LOCAL_WORLD_ALIGNED, linear rows, of the
end-effector LINK ORIGIN frame; the names are the ones climb reports):
  * Jacobian:   J_climb = J_pin·B   (p_dot = J_pin v_pin = J_pin B nu);
                `jacobian` = joint columns keyed by joint name, `base_jacobian` = 3 x nbase.
  * Mass matrix: T = 1/2 v_pin^T M_pin v_pin = 1/2 nu^T (B^T M_pin B) nu, so
                M_climb = B^T M_pin B.
  * Bias:       by virtual power, generalized forces transform with B^T; with nu_dot = 0,
                v_pin_dot = B_dot nu, so
                h_climb(q, nu) = B^T (M_pin B_dot nu + h_pin(q, v_pin))
                               = B^T · rnea(q, v_pin, a = B_dot nu)
                (without the B_dot term the base-translation rows are wrong by
                 m·(w x v)-like terms; --self-test checks this).
  * Gravity:    g = dV/dq, g_climb = B^T g_pin (base rows: force, then moment about the base
                origin, world axes; +m·9.81 on base_vz for a robot at rest).
  * mass / com: ALL links of the URDF (for a fixed base, this includes the links that are
                fixed to `world`, which Pinocchio puts in `model.inertias[0]` and leaves out
                of computeTotalMass; `--fixed-base-mass moving` drops them).
  * coordinates: base_vx, base_vy, base_vz, base_wx, base_wy, base_wz, then joint names:
                Pinocchio's quantities are reordered to climb's `coordinates` by name.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import erd_share_dir, rpy_to_R  # noqa: E402

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    sys.exit("pinocchio missing: pip install pin example-robot-data numpy")

BASE_COORDS = ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]

# Robots run by default (paths relative to example-robot-data's `robots/` folder).
ROBOTS = {
    # quadrupeds
    "solo12": "solo_description/robots/solo12.urdf",
    "anymal_b": "anymal_b_simple_description/robots/anymal.urdf",
    "anymal_c": "anymal_c_simple_description/urdf/anymal.urdf",  # massless root `base`
    "hyq": "hyq_description/robots/hyq_no_sensors.urdf",
    "a1": "a1_description/urdf/a1.urdf",  # massless root `base` -fixed-> `trunk`
    "go1": "go1_description/urdf/go1.urdf",
    "go2": "go2_description/urdf/go2.urdf",
    "laikago": "laikago_description/urdf/laikago.urdf",
    # humanoids
    "talos": "talos_data/robots/talos_reduced.urdf",  # mimic tags on FIXED joints only
    "talos_full": "talos_data/robots/talos_full_v2.urdf",  # 10 revolute mimic joints (gripper)
    "g1": "g1_description/urdf/g1_29dof_rev_1_0.urdf",
    # arms
    "panda": "panda_description/urdf/panda.urdf",  # prismatic mimic finger; no world link -> floating
    "kinova": "kinova_description/robots/kinova.urdf",  # continuous joints; floating
    "ur5": "ur_description/urdf/ur5_robot.urdf",  # world -fixed-> base_link: fixed base
    "z1": "z1_description/urdf/z1.urdf",  # world root: fixed base
    # small
    "double_pendulum_continuous": "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
}


# ----------------------------------------------------------------------------
# example-robot-data location
# ----------------------------------------------------------------------------
SYNTH_BODY = """
  <link name="base"><inertial><origin xyz="0.01 0.02 -0.03" rpy="0.1 0.2 0.3"/><mass value="3"/>
    <inertia ixx="0.1" ixy="0.01" ixz="-0.02" iyy="0.2" iyz="0.015" izz="0.3"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0.1 0 0.05" rpy="-0.4 0.1 0.2"/><mass value="1.2"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="-0.002" izz="0.015"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0 0.2 0"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.005"/></inertial></link>
  <link name="l3"><inertial><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0.0003" iyy="0.002" iyz="0" izz="0.001"/></inertial></link>
  <link name="tip"/>
  <link name="l4"><inertial><origin xyz="0 0 0.1"/><mass value="0.7"/>
    <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0.05 0 0"/><mass value="0.4"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <link name="l6"><inertial><origin xyz="0 0 0.02"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.2 0.1 -0.05" rpy="0.3 -0.2 0.5"/><axis xyz="1 2 3"/><!-- not unit: normalised -->
    <limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 1.2 0"/><axis xyz="0 0 -1"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.25 0"/><axis xyz="0 1 0"/><limit lower="-0.1" upper="0.2" effort="10" velocity="1"/></joint>
  <joint name="tip_fixed" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0.05 0.01 -0.02" rpy="0.5 0.5 0.5"/></joint>
  <joint name="m1" type="revolute"><parent link="base"/><child link="l4"/>
    <origin xyz="-0.2 0 0.1" rpy="0 0 1.0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="-0.7" offset="0.3"/></joint>
  <joint name="m2" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.2"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="m1" multiplier="2.0" offset="-0.1"/></joint>
  <joint name="m3" type="prismatic"><parent link="l1"/><child link="l6"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j3" multiplier="1.5" offset="0.02"/></joint>
"""
SYNTH = {
    # floating base at the root link `base`
    "synthetic": '<robot name="synth">' + SYNTH_BODY + "</robot>",
    # world -floating (with an origin)-> base
    "synthetic_floating_joint": '<robot name="synth"><link name="world"/>'
    '<joint name="float" type="floating"><parent link="world"/><child link="base"/>'
    '<origin xyz="0.1 -0.2 0.3" rpy="0.2 0.1 -0.3"/></joint>' + SYNTH_BODY + "</robot>",
    # world -fixed-> massive pedestal -revolute-> base: fixed base
    "synthetic_fixed": '<robot name="synth"><link name="world"/>'
    '<link name="pedestal"><inertial><origin xyz="0 0 0.2"/><mass value="5"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'
    '<joint name="weld" type="fixed"><parent link="world"/><child link="pedestal"/>'
    '<origin xyz="0.3 0.1 0.5" rpy="0.1 0.2 0.3"/></joint>'
    '<joint name="j0" type="revolute"><parent link="pedestal"/><child link="base"/>'
    '<origin xyz="0 0 0.4"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
    + SYNTH_BODY + "</robot>",
}


def resolve_target(name):
    """-> (label, urdf_path, [package dirs])"""
    if name in SYNTH:
        import tempfile
        d = os.path.join(tempfile.gettempdir(), "climb_crosscheck")
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, name + ".urdf")
        with open(path, "w") as f:
            f.write('<?xml version="1.0"?>\n' + SYNTH[name])
        return name, path, []
    if name in ROBOTS:
        share = erd_share_dir()
        if share is None:
            raise SystemExit("example-robot-data not found (pip install example-robot-data)")
        robots = os.path.join(share, "example-robot-data", "robots")
        path = os.path.join(robots, ROBOTS[name])
        # package://example-robot-data/robots/... -> share; a few URDFs (b1) also use
        # package://<x>_description/..., which live in robots/.
        return name, path, [share, robots]
    if os.path.isfile(name):
        return os.path.splitext(os.path.basename(name))[0], name, []
    raise SystemExit(f"unknown robot or missing file: {name} (known: {', '.join(ROBOTS)})")


# ----------------------------------------------------------------------------
# Rotation helpers (independent of Pinocchio)
# ----------------------------------------------------------------------------
def skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def expm_so3(phi):
    th = np.linalg.norm(phi)
    K = skew(phi)
    if th < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + math.sin(th) / th * K + (1 - math.cos(th)) / th**2 * K @ K


def log_so3(A):
    w = 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
    s = np.linalg.norm(w)
    c = 0.5 * (np.trace(A) - 1.0)
    th = math.atan2(s, c)
    if s < 1e-12:
        return w
    return w * (th / s)


def axis_rot(axis, q):
    return expm_so3(np.asarray(axis) * q)


def floats(s, n, default):
    if s is None:
        return np.array(default, dtype=float)
    v = np.array([float(x) for x in s.split()], dtype=float)
    assert len(v) == n
    return v


# ----------------------------------------------------------------------------
# Independent URDF model (numpy only) -- used by --self-test and for the joint list
# ----------------------------------------------------------------------------
class Urdf:
    MOVING = ("revolute", "continuous", "prismatic")

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.links = {}
        for l in root.findall("link"):
            inert = l.find("inertial")
            m, c, I = 0.0, np.zeros(3), np.zeros((3, 3))
            if inert is not None:
                mel = inert.find("mass")
                m = float(mel.get("value")) if mel is not None else 0.0
                o = inert.find("origin")
                c = floats(o.get("xyz") if o is not None else None, 3, [0, 0, 0])
                rpy = floats(o.get("rpy") if o is not None else None, 3, [0, 0, 0])
                ie = inert.find("inertia")
                g = (lambda k: float(ie.get(k, 0.0))) if ie is not None else (lambda k: 0.0)
                Ii = np.array([[g("ixx"), g("ixy"), g("ixz")],
                               [g("ixy"), g("iyy"), g("iyz")],
                               [g("ixz"), g("iyz"), g("izz")]])
                Rr = rpy_to_R(*rpy)
                I = Rr @ Ii @ Rr.T
            self.links[l.get("name")] = dict(mass=m, com=c, inertia=I)
        self.joints = {}
        self.joint_order = []
        for j in root.findall("joint"):
            o = j.find("origin")
            ax = j.find("axis")
            axis = floats(ax.get("xyz") if ax is not None else None, 3, [1, 0, 0])
            if np.linalg.norm(axis) > 0:
                axis = axis / np.linalg.norm(axis)
            lim = j.find("limit")
            mim = j.find("mimic")
            d = dict(
                name=j.get("name"), type=j.get("type"),
                parent=j.find("parent").get("link"), child=j.find("child").get("link"),
                xyz=floats(o.get("xyz") if o is not None else None, 3, [0, 0, 0]),
                R=rpy_to_R(*floats(o.get("rpy") if o is not None else None, 3, [0, 0, 0])),
                axis=axis,
                lower=float(lim.get("lower")) if lim is not None and lim.get("lower") else None,
                upper=float(lim.get("upper")) if lim is not None and lim.get("upper") else None,
                mimic=None,
            )
            if mim is not None and d["type"] in self.MOVING:
                d["mimic"] = (mim.get("joint"), float(mim.get("multiplier", 1.0)),
                              float(mim.get("offset", 0.0)))
            self.joints[d["name"]] = d
            self.joint_order.append(d["name"])
        children = {j["child"] for j in self.joints.values()}
        roots = [l for l in self.links if l not in children]
        if len(roots) != 1:
            raise ValueError(f"URDF has {len(roots)} root links: {roots}")
        self.root = roots[0]
        self.child_joints = {}
        for jn in self.joint_order:
            self.child_joints.setdefault(self.joints[jn]["parent"], []).append(jn)
        root_js = [self.joints[j] for j in self.child_joints.get(self.root, [])]
        if any(j["type"] == "planar" for j in root_js):
            raise NotImplementedError("planar root joint: not supported by this cross-check")
        fl = [j for j in root_js if j["type"] == "floating"]
        if fl:
            self.base_kind, self.base_link, self.floating_joint = "floating_joint", fl[0]["child"], fl[0]
        elif self.root == "world":
            self.base_kind, self.base_link, self.floating_joint = "fixed", "world", None
        else:
            self.base_kind, self.base_link, self.floating_joint = "root", self.root, None
        for j in self.joints.values():
            if j["type"] in ("floating", "planar") and j is not self.floating_joint:
                raise NotImplementedError(f"joint {j['name']} of type {j['type']} not at the root")
        # independent coordinates: non-mimic 1-DoF joints, URDF order
        self.coords = [jn for jn in self.joint_order
                       if self.joints[jn]["type"] in self.MOVING and self.joints[jn]["mimic"] is None]
        for jn in self.joint_order:
            mm = self.joints[jn]["mimic"]
            if mm is not None and mm[0] not in self.joints:
                raise ValueError(f"mimic joint {jn} refers to unknown joint {mm[0]}")
        self.nb = 0 if self.base_kind == "fixed" else 6

    @property
    def floating(self):
        return self.nb == 6

    def full_q(self, qind):
        q = {}
        for jn in self.joint_order:
            j = self.joints[jn]
            if j["type"] not in self.MOVING:
                continue
            if j["mimic"] is None:
                q[jn] = qind.get(jn, 0.0)
            else:
                src, a, b = self.mimic_resolved[jn]
                q[jn] = a * qind.get(src, 0.0) + b
        return q

    def full_q_direct(self, qind):
        """Same as full_q, evaluated straight from the raw <mimic> tags (recursively), so
        that the self-test does not share the chain resolution with the Pinocchio side."""
        q = {}

        def val(jn, depth=0):
            if depth > 100:
                raise ValueError("mimic cycle")
            mm = self.joints[jn]["mimic"]
            if mm is None:
                return qind.get(jn, 0.0)
            return mm[1] * val(mm[0], depth + 1) + mm[2]

        for jn in self.joint_order:
            if self.joints[jn]["type"] in self.MOVING:
                q[jn] = val(jn)
        return q

    def fk(self, p, R, qind):
        """World poses of all links: name -> (position, rotation)."""
        q = self.full_q_direct(qind)
        poses = {}
        if self.base_kind == "fixed":
            poses[self.root] = (np.zeros(3), np.eye(3))
        elif self.base_kind == "root":
            poses[self.root] = (np.asarray(p, float), np.asarray(R, float))
        else:
            poses[self.root] = (np.zeros(3), np.eye(3))
        stack = [self.root]
        while stack:
            l = stack.pop()
            pl, Rl = poses[l]
            for jn in self.child_joints.get(l, []):
                j = self.joints[jn]
                if j is self.floating_joint:
                    poses[j["child"]] = (np.asarray(p, float), np.asarray(R, float))
                else:
                    po = pl + Rl @ j["xyz"]
                    Ro = Rl @ j["R"]
                    if j["type"] in ("revolute", "continuous"):
                        Ro = Ro @ axis_rot(j["axis"], q[jn])
                    elif j["type"] == "prismatic":
                        po = po + Ro @ (j["axis"] * q[jn])
                    poses[j["child"]] = (po, Ro)
                stack.append(j["child"])
        return poses


def _resolve_mimics(u):
    u.mimic_resolved = {}
    for jn in u.joint_order:
        if u.joints[jn]["type"] in Urdf.MOVING and u.joints[jn]["mimic"] is not None:
            a, b, cur, seen = 1.0, 0.0, jn, set()
            while u.joints[cur]["mimic"] is not None:
                if cur in seen:
                    raise ValueError(f"mimic cycle at {jn}")
                seen.add(cur)
                src, m, o = u.joints[cur]["mimic"]
                # q_jn = a*q_cur + b, q_cur = m*q_src + o
                a, b = a * m, a * o + b
                cur = src
            u.mimic_resolved[jn] = (cur, a, b)


def load_urdf(path):
    u = Urdf(path)
    _resolve_mimics(u)
    return u


# ----------------------------------------------------------------------------
# Pinocchio side, in climb's conventions
# ----------------------------------------------------------------------------
class PinRobot:
    def __init__(self, urdf_path, gravity):
        self.u = load_urdf(urdf_path)
        u = self.u
        if u.base_kind == "root":
            self.model = pin.buildModelFromUrdf(urdf_path, pin.JointModelFreeFlyer())
        else:  # fixed, or floating URDF joint (Pinocchio makes it a free-flyer)
            self.model = pin.buildModelFromUrdf(urdf_path)
        self.model.gravity = pin.Motion(np.r_[np.asarray(gravity, float), 0, 0, 0])
        self.data = self.model.createData()
        m = self.model
        self.coords = (BASE_COORDS if u.floating else []) + list(u.coords)
        self.cidx = {c: i for i, c in enumerate(self.coords)}
        nb = u.nb
        # B (without the rotation blocks): v_pin = B nu
        self.G = np.zeros((m.nv, len(self.coords)))
        self.jinfo = []  # (pin joint id, urdf joint name)
        for jid in range(1, m.njoints):
            jm = m.joints[jid]
            name = m.names[jid]
            if jm.shortname() == "JointModelFreeFlyer":
                if jm.idx_v != 0 or not u.floating:
                    raise RuntimeError("unexpected free-flyer")
                continue
            if jm.nv != 1:
                raise NotImplementedError(f"joint {name}: {jm.shortname()}")
            if name in u.mimic_resolved:
                src, a, _ = u.mimic_resolved[name]
                self.G[jm.idx_v, self.cidx[src]] = a
            else:
                self.G[jm.idx_v, self.cidx[name]] = 1.0
            self.jinfo.append((jid, name))
        if nb:
            self.G[:6, :6] = np.eye(6)
        names = {n for _, n in self.jinfo}
        assert names == {jn for jn in u.joint_order if u.joints[jn]["type"] in Urdf.MOVING}, "joint sets differ"
        self.fixed_to_world_mass = None

    def pin_q(self, base, qind):
        m, u = self.model, self.u
        q = pin.neutral(m)
        qfull = u.full_q(qind)
        if u.floating:
            p = np.asarray(base[:3], float)
            R = rpy_to_R(*base[3:6])
            X = pin.SE3(R, p)
            if u.base_kind == "floating_joint":
                j = u.floating_joint
                X = pin.SE3(j["R"], j["xyz"]).inverse() * X
            q[:7] = pin.SE3ToXYZQUAT(X)
        for jid, name in self.jinfo:
            jm = m.joints[jid]
            th = qfull[name]
            if jm.nq == 2:  # continuous: (cos, sin)
                q[jm.idx_q:jm.idx_q + 2] = [math.cos(th), math.sin(th)]
            else:
                q[jm.idx_q] = th
        return q

    def B(self, base):
        Bm = self.G.copy()
        if self.u.floating:
            R = rpy_to_R(*base[3:6])
            Bm[0:3, 0:3] = R.T
            Bm[3:6, 3:6] = R.T
        return Bm

    def compute(self, base, qind, nu, ee_links, fixed_base_mass="all"):
        """All climb quantities. base: 6 pose values (ignored when fixed);
        qind: {joint: angle}; nu: vector in self.coords order."""
        m, d, u = self.model, self.data, self.u
        q = self.pin_q(base, qind)
        Bm = self.B(base)
        nu = np.asarray(nu, float)
        v = Bm @ nu
        a = np.zeros(m.nv)
        if u.floating:
            R = rpy_to_R(*base[3:6])
            a[0:3] = -R.T @ np.cross(nu[3:6], nu[0:3])
        pin.forwardKinematics(m, d, q, v)
        pin.updateFramePlacements(m, d)
        pin.computeJointJacobians(m, d, q)
        out = {}
        # mass / com over all links, including those fixed to the universe (inertias[0])
        mt, mc = 0.0, np.zeros(3)
        for jid in range(0, m.njoints):
            if jid == 0 and (fixed_base_mass == "moving" and not u.floating):
                continue
            I = m.inertias[jid]
            mt += I.mass
            mc += I.mass * d.oMi[jid].act(I.lever)
        out["mass"] = mt
        out["com"] = mc / mt if mt > 0 else np.zeros(3)
        out["ee"] = {}
        for link in ee_links:
            fid = m.getFrameId(link, pin.BODY)
            if fid >= m.nframes:
                raise KeyError(f"link {link} not in Pinocchio model")
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3] @ Bm
            out["ee"][link] = dict(position=d.oMf[fid].translation.copy(), J=J)
        g = pin.computeGeneralizedGravity(m, d, q)
        out["g"] = Bm.T @ g
        M = pin.crba(m, d, q)
        M = np.triu(M) + np.triu(M, 1).T
        out["M"] = Bm.T @ M @ Bm
        out["h"] = Bm.T @ pin.rnea(m, d, q, v, a)
        out["h_no_Bdot"] = Bm.T @ pin.nonLinearEffects(m, d, q, v)
        out["KE_pin"] = pin.computeKineticEnergy(m, d, q, v)
        out["link_pos"] = {}
        for f in m.frames:
            if f.type == pin.FrameType.BODY:
                out["link_pos"][f.name] = d.oMf[m.getFrameId(f.name, pin.BODY)].translation.copy()
        return out


# ----------------------------------------------------------------------------
# random configurations
# ----------------------------------------------------------------------------
def random_config(u, rng):
    qind = {}
    for jn in u.coords:
        j = u.joints[jn]
        lo, hi = j["lower"], j["upper"]
        if j["type"] == "continuous" or lo is None or hi is None or hi <= lo:
            lo, hi = (-math.pi, math.pi) if j["type"] != "prismatic" else (-0.1, 0.1)
        qind[jn] = float(rng.uniform(lo, hi))
    base = np.r_[rng.uniform(-1, 1, 3), rng.uniform(-math.pi, math.pi), rng.uniform(-1.4, 1.4),
                 rng.uniform(-math.pi, math.pi)]
    nu = rng.normal(size=u.nb + len(u.coords))
    return base, qind, nu


# ----------------------------------------------------------------------------
# self-test: independent numpy model + finite differences
# ----------------------------------------------------------------------------
D1 = [(-2, 1 / 12), (-1, -8 / 12), (1, 8 / 12), (2, -1 / 12)]  # 4th-order first derivative
D2 = [(-2, -1 / 12), (-1, 16 / 12), (0, -30 / 12), (1, 16 / 12), (2, -1 / 12)]  # second


def fd_state(u, base, qind, k, eps):
    """State moved by eps along climb velocity coordinate k (u.nb base coords first)."""
    p = np.asarray(base[:3], float).copy()
    R = rpy_to_R(*base[3:6])
    q = dict(qind)
    if k < u.nb:
        e = np.zeros(3)
        e[k % 3] = eps
        if k < 3:
            p = p + e
        else:
            R = expm_so3(e) @ R
    else:
        jn = u.coords[k - u.nb]
        q[jn] = q[jn] + eps
    return p, R, q


def bodies(u, poses):
    out = {}
    for l, L in u.links.items():
        if L["mass"] <= 0 and not np.any(L["inertia"]):
            continue
        pl, Rl = poses[l]
        out[l] = (L["mass"], pl + Rl @ L["com"], Rl @ L["inertia"] @ Rl.T, Rl)
    return out


def self_test_one(pr, base, qind, nu, gravity, h_step=1e-3, eps=1e-3):
    u = pr.u
    nv = u.nb + len(u.coords)
    gvec = np.asarray(gravity, float)
    ee = [l for l in u.links if l != "world"]
    P = pr.compute(base, qind, nu, ee)
    R0 = rpy_to_R(*base[3:6])
    p0 = np.asarray(base[:3], float)
    poses0 = u.fk(p0, R0, qind)
    errs = {}
    # positions of all link origins, mass, com
    errs["link_position"] = max(np.abs(P["ee"][l]["position"] - poses0[l][0]).max() for l in ee)
    b0 = bodies(u, poses0)
    mt = sum(b[0] for b in b0.values())
    com = sum(b[0] * b[1] for b in b0.values()) / mt
    errs["mass"] = abs(P["mass"] - mt)
    errs["com"] = np.abs(P["com"] - com).max()
    # FD Jacobians of every link origin, body CoM, body rotation, along each climb coordinate
    Jp = {l: np.zeros((3, nv)) for l in ee}
    Jc = {l: np.zeros((3, nv)) for l in b0}
    Jw = {l: np.zeros((3, nv)) for l in b0}
    dV = np.zeros(nv)
    for k in range(nv):
        for s, c in D1:
            pp, RR, qq = fd_state(u, base, qind, k, s * eps)
            ps = u.fk(pp, RR, qq)
            for l in ee:
                Jp[l][:, k] += c * ps[l][0] / eps
            bs = bodies(u, ps)
            for l, (mb, cb, Ib, Rb) in bs.items():
                Jc[l][:, k] += c * cb / eps
                Jw[l][:, k] += c * log_so3(Rb @ b0[l][3].T) / eps
                dV[k] += c * (-mb * gvec @ cb) / eps
    errs["jacobian"] = max(np.abs(P["ee"][l]["J"] - Jp[l]).max() for l in ee)
    errs["gravity"] = np.abs(P["g"] - dV).max()
    M = np.zeros((nv, nv))
    for l, (mb, cb, Ib, Rb) in b0.items():
        M += mb * Jc[l].T @ Jc[l] + Jw[l].T @ Ib @ Jw[l]
    errs["mass_matrix"] = np.abs(P["M"] - M).max()
    errs["kinetic_energy"] = abs(0.5 * nu @ P["M"] @ nu - P["KE_pin"])
    # bias: Newton-Euler along the trajectory with constant climb velocity nu
    nbv = u.nb
    v_w, w_w = (nu[0:3], nu[3:6]) if nbv else (np.zeros(3), np.zeros(3))
    qd = {jn: nu[nbv + i] for i, jn in enumerate(u.coords)}

    def state(t):
        return (p0 + v_w * t, expm_so3(w_w * t) @ R0,
                {jn: qind[jn] + qd[jn] * t for jn in u.coords})

    def bod(t):
        return bodies(u, u.fk(*state(t)))

    def omega(t, hh=1e-4):
        Rt = {l: b[3] for l, b in bod(t).items()}
        w = {l: np.zeros(3) for l in Rt}
        for s, c in D1:
            bs = bod(t + s * hh)
            for l in w:
                w[l] += c * log_so3(bs[l][3] @ Rt[l].T) / hh
        return w

    acc = {l: np.zeros(3) for l in b0}
    for s, c in D2:
        bs = bod(s * h_step)
        for l in acc:
            acc[l] += c * bs[l][1] / h_step**2
    w0 = omega(0.0)
    wd = {l: np.zeros(3) for l in b0}
    for s, c in D1:
        ws = omega(s * h_step)
        for l in wd:
            wd[l] += c * ws[l] / h_step
    h = np.zeros(nv)
    for l, (mb, cb, Ib, Rb) in b0.items():
        h += Jc[l].T @ (mb * (acc[l] - gvec)) + Jw[l].T @ (Ib @ wd[l] + np.cross(w0[l], Ib @ w0[l]))
    errs["bias"] = np.abs(P["h"] - h).max()
    errs["bias_without_Bdot_term(should_be_large)"] = np.abs(P["h_no_Bdot"] - h).max()
    scale = dict(link_position=1, mass=mt, com=1, jacobian=1, gravity=mt * 9.81,
                 mass_matrix=max(1.0, np.abs(M).max()), kinetic_energy=max(1.0, P["KE_pin"]),
                 bias=max(1.0, np.abs(h).max()))
    return errs, scale


def run_self_test(targets, args):
    rng = np.random.default_rng(args.seed)
    gravity = parse_vec(args.gravity, 3)
    worst_all = 0.0
    failed = False
    # exact quantities vs FD ones: FD with 4th-order stencils is good to ~1e-8 relative
    tol = {"link_position": 1e-10, "mass": 1e-10, "com": 1e-10, "kinetic_energy": 1e-9}
    for _ in range(20):  # our R = Rz(yaw) Ry(pitch) Rx(roll) == Pinocchio's rpyToMatrix
        rpy = rng.uniform(-3, 3, 3)
        if np.abs(rpy_to_R(*rpy) - pin.rpy.rpyToMatrix(*rpy)).max() > 1e-14:
            print("rpy_to_R disagrees with pinocchio.rpy.rpyToMatrix")
            failed = True
    for t in targets:
        label, path, _ = resolve_target(t)
        try:
            pr = PinRobot(path, gravity)
        except Exception as e:
            print(f"{label}: SKIP ({e})")
            continue
        u = pr.u
        worst = {}
        for _ in range(args.samples):
            base, qind, nu = random_config(u, rng)
            errs, scale = self_test_one(pr, base, qind, nu, gravity)
            for k, e in errs.items():
                rel = e / scale.get(k, 1.0) if k in scale else e
                worst[k] = max(worst.get(k, 0.0), rel)
        nmim = len(u.mimic_resolved)
        ncont = sum(1 for jn in u.coords if u.joints[jn]["type"] == "continuous")
        print(f"{label}: base={u.base_kind} base_link={u.base_link} nv={len(pr.coords)} "
              f"mimic={nmim} continuous={ncont}")
        for k, e in worst.items():
            if "should_be_large" in k:
                if not u.floating:
                    continue
                ok = True
                flag = "(info)"
            else:
                lim = tol.get(k, args.self_test_tol)
                ok = e <= lim
                flag = "ok" if ok else f"FAIL (> {lim:g})"
                worst_all = max(worst_all, e)
            failed |= not ok
            print(f"    {k:42s} {e:10.3e} {flag}")
    print("self-test:", "FAILED" if failed else "passed", f"(worst relative error {worst_all:.2e})")
    return 1 if failed else 0


# ----------------------------------------------------------------------------
# climb comparison
# ----------------------------------------------------------------------------
def parse_vec(s, n):
    v = [float(x) for x in s.split(",")]
    if len(v) != n:
        raise SystemExit(f"expected {n} comma-separated numbers, got {s!r}")
    return v


def fmt(x):
    return repr(float(x))


def climb_cmd(args, path, pkgs, u, base, qind, nu, gravity):
    cmd = [args.climb, "kinematics", path]
    if u.floating:
        cmd.append("--base=" + ",".join(fmt(x) for x in base))
    if u.coords:
        cmd.append("--q=" + ",".join(f"{jn}={fmt(qind[jn])}" for jn in u.coords))
    cmd.append("--dynamics")
    if u.coords:
        cmd.append("--v=" + ",".join(f"{jn}={fmt(nu[u.nb + i])}" for i, jn in enumerate(u.coords)))
    if u.floating:
        cmd.append("--base-velocity=" + ",".join(fmt(x) for x in nu[:6]))
    cmd.append("--gravity=" + ",".join(fmt(x) for x in gravity))
    cmd.append("--json")
    for d in (args.package_path or pkgs[:1]):
        cmd.append("--package-path=" + d)
    return cmd


def compare(pr, js, base, qind, nu, args):
    """-> dict quantity -> max abs error; raises ValueError on structural mismatch."""
    u = pr.u
    errs = {}
    coords = js.get("coordinates")
    if coords is None:
        raise ValueError("no `coordinates` in climb JSON (was --dynamics honoured?)")
    if sorted(coords) != sorted(pr.coords):
        raise ValueError(f"coordinates differ: climb-only {sorted(set(coords) - set(pr.coords))}, "
                         f"pinocchio-only {sorted(set(pr.coords) - set(coords))}")
    perm = [pr.cidx[c] for c in coords]
    links = [e["link"] for e in js["end_effectors"]]
    P = pr.compute(base, qind, nu, links, args.fixed_base_mass)
    errs["mass"] = abs(js["mass"] - P["mass"])
    errs["com"] = float(np.abs(np.array(js["com"]) - P["com"]).max())
    ep, ej, eb = 0.0, 0.0, 0.0
    for e in js["end_effectors"]:
        Pe = P["ee"][e["link"]]
        ep = max(ep, float(np.abs(np.array(e["position"]) - Pe["position"]).max()))
        jac = e["jacobian"]
        extra = set(jac) - set(u.coords)
        if extra:
            raise ValueError(f"{e['link']}: jacobian has non-coordinate joints {sorted(extra)}")
        for jn in u.coords:  # a joint climb leaves out (off the limb's chain) counts as a 0 column
            col = np.array(jac.get(jn, [0.0, 0.0, 0.0]), float)
            ej = max(ej, float(np.abs(col - Pe["J"][:, pr.cidx[jn]]).max()))
        if u.nb:
            bj = np.array(e.get("base_jacobian"), float)
            if bj.shape != (3, u.nb):
                raise ValueError(f"{e['link']}: base_jacobian shape {bj.shape}")
            eb = max(eb, float(np.abs(bj - Pe["J"][:, :u.nb]).max()))
    errs["ee_position"], errs["ee_jacobian"], errs["ee_base_jacobian"] = ep, ej, eb
    gj = js["gravity"]["joints"]
    if sorted(gj) != sorted(u.coords):
        raise ValueError("gravity.joints names differ from the joint coordinates")
    errs["gravity_joints"] = max([abs(gj[jn] - P["g"][pr.cidx[jn]]) for jn in gj] or [0.0])
    if u.nb:
        gb = np.array(js["gravity"].get("base"), float)
        errs["gravity_base"] = float(np.abs(gb - P["g"][:u.nb]).max())
    M = np.array(js["mass_matrix"], float)
    errs["mass_matrix"] = float(np.abs(M - P["M"][np.ix_(perm, perm)]).max())
    errs["bias"] = float(np.abs(np.array(js["bias"], float) - P["h"][perm]).max())
    return errs


def run_climb(targets, args):
    rng = np.random.default_rng(args.seed)
    gravity = parse_vec(args.gravity, 3)
    climb = args.climb
    if not args.dry_run and not os.path.isfile(climb):
        here = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", climb))
        if os.path.isfile(here):
            climb = here
        else:
            print(f"climb binary not found: {args.climb} (build it, or pass --climb)", file=sys.stderr)
            return 2
    args.climb = climb
    status = 0
    for t in targets:
        label, path, pkgs = resolve_target(t)
        try:
            pr = PinRobot(path, gravity)
        except Exception as e:
            print(f"{label}: SKIP (cannot model with Pinocchio: {e})")
            continue
        u = pr.u
        worst = {}
        note = f"base={u.base_kind} nv={len(pr.coords)} mimic={len(u.mimic_resolved)}"
        try:
            for _ in range(args.samples):
                base, qind, nu = random_config(u, rng)
                cmd = climb_cmd(args, path, pkgs, u, base, qind, nu, gravity)
                if args.dry_run:
                    print(" ".join(cmd))
                    continue
                r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
                if r.returncode != 0:
                    raise RuntimeError(f"climb exit {r.returncode}: {r.stderr.strip()[:500]}\n  cmd: {' '.join(cmd)}")
                try:
                    js = json.loads(r.stdout)
                except json.JSONDecodeError as e:
                    raise RuntimeError(f"climb stdout is not one JSON document: {e}")
                for k, e in compare(pr, js, base, qind, nu, args).items():
                    worst[k] = max(worst.get(k, 0.0), e)
                if args.verbose and r.stderr.strip():
                    print(f"  [climb stderr] {r.stderr.strip()[:300]}")
        except (RuntimeError, ValueError, KeyError, subprocess.TimeoutExpired) as e:
            print(f"{label}: ERROR {e}")
            status = max(status, 2)
            continue
        if args.dry_run:
            continue
        bad = [k for k, e in worst.items() if e > args.tol]
        print(f"{label}: {'FAIL' if bad else 'ok'}  ({note}, {args.samples} configs)")
        for k, e in worst.items():
            print(f"    {k:18s} {e:10.3e}{'  > tol' if e > args.tol else ''}")
        if bad:
            status = max(status, 1)
    return status


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Conventions: see the module docstring (python3 -m pydoc).")
    ap.add_argument("targets", nargs="*", help="example-robot-data names (see --list) or URDF paths; "
                    "default: all of ROBOTS")
    ap.add_argument("--climb", default="target/release/climb", help="climb binary")
    ap.add_argument("-n", "--samples", type=int, default=5, help="random configurations per robot")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tol", type=float, default=1e-9, help="max abs error allowed (climb mode)")
    ap.add_argument("--gravity", default="0,0,-9.81", help="gx,gy,gz")
    ap.add_argument("--package-path", action="append",
                    help="passed to climb (repeatable); default for example-robot-data robots: "
                         "<site-packages>/cmeel.prefix/share")
    ap.add_argument("--fixed-base-mass", choices=["all", "moving"], default="all",
                    help="fixed-base mass/com: all URDF links (default) or only links that move")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--self-test", action="store_true",
                    help="check the Pinocchio side against an independent numpy model + finite differences")
    ap.add_argument("--self-test-tol", type=float, default=1e-6, help="relative tolerance of FD checks")
    ap.add_argument("--dry-run", action="store_true", help="print the climb commands only")
    ap.add_argument("--list", action="store_true", help="list default robots with URDF paths")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    targets = args.targets or list(ROBOTS) + list(SYNTH)
    if args.list:
        share = erd_share_dir()
        print(f"example-robot-data share dir (--package-path): {share}")
        for n in list(ROBOTS) + list(SYNTH):
            _, p, _ = resolve_target(n)
            print(f"{n:28s} {p}")
        return 0
    if args.self_test:
        return run_self_test(args.targets or list(SYNTH) + list(ROBOTS), args)
    return run_climb(targets, args)


if __name__ == "__main__":
    sys.exit(main())
