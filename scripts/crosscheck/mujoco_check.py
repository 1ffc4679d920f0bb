#!/usr/bin/env python3
"""Cross-check climb's dynamics and stance statics against MuJoCo, an independent physics engine.

Part 1, dynamics (`climb kinematics --dynamics --json`).  For Lemur (robots/lemur.urdf) and the
example-robot-data quadrupeds solo12, ANYmal B/C, A1, Go1, Go2 and HyQ, at -n random states
(base pose, joint angles in their limits, joint and base velocities) run

    climb kinematics URDF --base=x,y,z,r,p,y --q=NAME=V,... --dynamics --v=NAME=V,...
          --base-velocity=vx,vy,vz,wx,wy,wz --gravity=gx,gy,gz --json [--package-path=DIR]

(value flags written `--flag=value`, so that a leading minus is never read as a flag) and
compare mass, CoM, end-effector positions and Jacobians (joint and base columns), the gravity
vector, the mass matrix and the bias forces with MuJoCo's (`body_subtreemass`, `subtree_com`,
`mj_jac`, `qfrc_bias` at v = 0 and at v, `mj_fullM`), max absolute differences, --tol 1e-9.
MuJoCo reads the same URDF with its own parser, visual and collision elements removed (geoms
play no part in the dynamics), with
    <mujoco><compiler discardvisual="true" fusestatic="false" balanceinertia="false"
            inertiafromgeom="false" boundmass="0" boundinertia="0"/></mujoco>
(no inertia is altered, links behind fixed joints stay separate welded bodies), a free joint
added to the root link with MjSpec, and URDF <dynamics> damping/friction zeroed (climb's
rigid-body model has neither; go1 and hyq have them).
Velocity conventions:
    MuJoCo free joint qpos = [p; quaternion (w,x,y,z) of R], qvel = [v; ω_b]: v = velocity of the
    root-body origin in WORLD axes, ω_b = angular velocity in the BODY frame.
    climb nu = [v; ω]: the same v, ω in WORLD axes (conventions.md).  So
        nu = B·qvel,  B = blockdiag(I3, R, I_joints),
    and since d/dt(R ω_b) = ω×ω + R ω̇_b = R ω̇_b, also nu_dot = B·qacc (no Ḃ term).  Hence
        M_climb = B⁻ᵀ M_mj B⁻¹,  h_climb = B⁻ᵀ h_mj,  g_climb = B⁻ᵀ g_mj,  J_climb = J_mj B⁻¹
    (B⁻¹ = blockdiag(I, Rᵀ, I); generalized forces transform with B⁻ᵀ: base moment rows
    m_climb = R·m_mj).  Joint coordinates are matched by URDF name.  Control column `ctrl`:
    the bias MuJoCo gives when ω is (wrongly) passed in world axes must differ (> 1e3·tol),
    which shows the velocity terms are exercised.
MuJoCo refuses some URDF inertias that climb accepts (ANYmal B's, Go1's and HyQ's 1e-6 dummy
tensors with all six entries equal: singular; ANYmal C's camera links: principal moments
violating the triangle inequality).  Such a tensor is replaced by the isotropic one with the
same trace in a copy of the URDF (in --workdir), and BOTH climb and MuJoCo run on that copy
(column `fixes`; listed with -v).

Part 2, holding still (`climb check --json`).  For every stance climb reports feasible:
Lemur's bundled stances (holds/lemur_wall.yaml `feasible`; `overloaded` and `three_limbs`,
infeasible at 3 N·m, again at --torque-limit=6; holds/flat.yaml `stand`), `feasible` with the
other force distributions of --centering=1, --objective=min_max_torque_ratio,
--objective=max_friction_margin and --cone=exact, and two generated 4-foot stances per
quadruped (holds where the feet touch them at MuJoCo's forward kinematics, flat ground μ = 0.7, and
rough ground with normals tilted up to 25°, μ in [0.6, 1]; every joint given, --torque-limit=1000),
the stance's `base`, `joints`, `torques` and `contacts[i].force` are put into MuJoCo at zero
velocity.  Contact point (climb's convention, re-implemented here from the URDF, not taken from
climb): the support point toward the hold's −n of the end-effector link's own <collision> shapes
(sphere c − r·n, box corner, cylinder rim + cap, capsule end, mesh extreme vertices; the deepest
shape) at the stance's pose, for links `climb robot --json` reports `contact: geometry`; else
(a sidecar pins it, or no collision geometry) link origin + climb's offset.  A robot whose
collision mesh cannot be read is pinned at its link origins with a generated --sidecar.
(`climb kinematics`, part 1, reports link origins + offsets, with no hold.)
Table 1, exact statics in MuJoCo's model:
  pos     max |MuJoCo contact point − climb's contacts[i].position| (m);
  resF/M  base-wrench residual Σ Jᵢᵀfᵢ + Sᵀτ − qfrc_bias of climb's forces and torques, base
          rows (force N; moment N·m about the base origin, world axes);
  dtau    max |τ_climb − (qfrc_bias − Σ Jᵢᵀfᵢ)_joints| (N·m);
  cone    distance of each force from its hold's cone relative to |f| (the k-edge pyramid of
          conventions.md by non-negative least squares, or the circular cone for --cone=exact;
          μ, normals, k from the YAML); usage = max |f_t|/(μ f_n) (circular cone);
  q̈, df  the exactly pinned dynamics, [M −Jᵀ; J 0][q̈; f] = [Sᵀτ − qfrc_bias; 0] at v = 0 with
          MuJoCo's M, bias and Jacobians: max |q̈| (m/s², rad/s²) and max |f − f_climb| (N).
          The robot is held still exactly when q̈ = 0, and then the pinned forces are climb's
          (the 3n forces are determined by the 6 + n_joints equations).  q̈(τ×0), q̈(τ×½): the
          same with zero or halved torques (controls: must be large).
Table 2, MuJoCo simulations (Newton solver, tolerance 1e-12, dt 0.5 ms, implicitfast; joint
limits off; solref 0.002, solimp 0.9999):
  connect  end effectors held by `connect` equality constraints (a site at the contact point to
          a world site: a ball joint, no moment); f0 = max |MuJoCo's constraint forces at t=0 −
          climb's| (N; MuJoCo's constraints are soft, so ~1e-4 of the weight);
          λ = largest growth rate of the linearised open-loop motion (1/s, mjd_transitionFD):
          every stance is an UNSTABLE equilibrium under constant torques (a mechanism balanced
          like an inverted pendulum: λ ≈ 6–18 /s), so open-loop runs are --open-time (0.3 s) long;
          open / open0 / open½ = max base-origin drift (mm) with τ, zero torques, τ/2;
          servo: climb's τ as feed-forward plus a joint servo (MuJoCo joint springs at the
          stance angles, kp = max|τ|/0.02 rad raised ×4 until the linearisation is stable,
          critically damped, implicit) for --sim-time (1 s): base drift (mm) and the largest
          servo torque / max|τ| with τ, 0, τ/2 (eff, eff0, eff½): ≈ 0 with climb's torques,
          ≈ 1 and ≈ ½ in the controls;
  fric     (unless --no-friction) real frictional contacts instead of the constraints: a sphere
          (r = 5 mm) on each end effector whose lowest point along the hold normal is the
          contact point (10 nm overlap), a box hold geom under it with its face ⊥ n; condim 3,
          elliptic cones, friction μ of the hold on both geoms, impratio 100: f0 (forces from
          mj_contactForce at t = 0), open-loop drift, servo drift and effort with climb's
          torques, open-loop drift with zero torques; then μ scaled to 0.9× and 1.1× the
          friction climb's forces need (μ·usage): below, MuJoCo cannot exert climb's forces
          (μ−f0) and the robot slips (μ−open); above, it holds (μ+open, μ+eff).  A force ON the
          circular cone (usage 1: --cone=exact, a pyramid edge) is the limit of static friction,
          where MuJoCo's soft friction creeps: the nominal frictional run is then an advisory
          only, and the μ+ run decides.
Pass: pos ≤ 1e-9 m; resF, resM ≤ tol·m·g; dtau ≤ 1e3·tol·max|τ|; cone ≤ 1e-9; q̈ ≤ 1e-7,
df ≤ 1e-7·m·g; f0 ≤ 1e-3·m·g; drift ≤ --drift-tol (0.01 mm) and servo effort ≤ --servo-tol
(0.01); controls: open-loop drift ≥ --control-drift (0.5 mm) and servo effort ≥ 0.1 (torque
controls), drift ≥ --control-drift or μ−f0 ≥ max(0.01·m·g, 100·f0) (friction control).

Usage:
    python3 scripts/crosscheck/mujoco_check.py [--climb /tmp/climb-bin] [-n 8] [--seed 0]
        [--only lemur,solo12,...|URDF] [--gravity=0,0,-9.81] [--no-dynamics] [--no-stances]
        [--no-quadruped-stances] [--no-friction] [--sim-time 1] [--open-time 0.3]
        [--tol 1e-9] [--drift-tol 0.01] [--servo-tol 0.01] [--control-drift 0.5] [-v]
(a stance's hold set gives its gravity; generated hold sets take --gravity).  Runtime ≈ 20 s.
Exit status: 0 when everything agrees, 1 on any disagreement (the exact climb command is
printed), 2 on an error (mujoco/numpy/scipy/pyyaml missing, climb exiting 2 or 3, malformed
JSON, ...).  Generated hold sets and URDF copies stay in --workdir (default: a fresh
directory under /tmp).

Requirements: pip install mujoco numpy scipy pyyaml example-robot-data (tested: mujoco 4.0.1;
without example-robot-data only Lemur runs).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

sys.dont_write_bytecode = True

try:
    import numpy as np
    import yaml
except ImportError as e:  # pragma: no cover
    print(f"mujoco_check.py: {e}: pip install numpy pyyaml", file=sys.stderr)
    sys.exit(2)
try:
    from scipy.optimize import nnls
except ImportError:  # pragma: no cover
    print("mujoco_check.py: scipy is missing: pip install scipy", file=sys.stderr)
    sys.exit(2)
try:
    import mujoco
except ImportError:  # pragma: no cover
    print("mujoco_check.py: the `mujoco` Python package is missing: pip install mujoco", file=sys.stderr)
    sys.exit(2)

MJ_WARNINGS = []  # MuJoCo's warnings (instead of stdout and a MUJOCO_LOG.TXT in the cwd)
if hasattr(mujoco, "set_mju_user_warning"):
    mujoco.set_mju_user_warning(lambda msg: MJ_WARNINGS.append(str(msg).strip()))

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
from common import MeshError, erd_share_dir, rpy_to_R, support_point, tangent_basis, urdf_link_collisions  # noqa: E402

LEMUR_URDF = os.path.join(REPO, "robots", "lemur.urdf")
LEMUR_WALL = os.path.join(REPO, "holds", "lemur_wall.yaml")
LEMUR_FLAT = os.path.join(REPO, "holds", "flat.yaml")

# label: (urdf, srdf) relative to example-robot-data/robots
QUADRUPEDS = {
    "solo12": ("solo_description/robots/solo12.urdf", "solo_description/srdf/solo.srdf"),
    "anymal_b": ("anymal_b_simple_description/robots/anymal.urdf", "anymal_b_simple_description/srdf/anymal.srdf"),
    "anymal_c": ("anymal_c_simple_description/urdf/anymal.urdf", "anymal_c_simple_description/srdf/anymal.srdf"),
    "a1": ("a1_description/urdf/a1.urdf", "a1_description/srdf/a1.srdf"),
    "go1": ("go1_description/urdf/go1.urdf", "go1_description/srdf/go1.srdf"),
    "go2": ("go2_description/urdf/go2.urdf", "go2_description/srdf/go2.srdf"),
    "hyq": ("hyq_description/robots/hyq_no_sensors.urdf", "hyq_description/srdf/hyq.srdf"),
}
DEFAULT_ROBOTS = ["lemur", "solo12", "anymal_b", "anymal_c", "a1", "go1", "go2", "hyq"]
BASE_COORDS = ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]


class CheckError(Exception):
    """An error (exit 2), not a disagreement."""


# ----------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------
def fmt(x):
    return repr(float(x))


def contact_props(geom, mu, contype, conaffinity):
    """The frictional-contact settings both sides of a hold contact share: condim 3, μ,
    stiff (solref 2 ms) and hard (solimp 0.9999), no margin."""
    geom.friction = [mu, 0.0, 0.0]
    geom.condim = 3
    geom.contype = contype
    geom.conaffinity = conaffinity
    geom.solref = [0.002, 1.0]
    geom.solimp = [0.9999, 0.9999, 0.001, 0.5, 2.0]
    geom.margin = 0.0


def R_to_quat(R):
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).reshape(9))
    return q


def quat_to_R(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, float))
    return m.reshape(3, 3)


def rot_z_to(n):
    """A rotation whose z axis is unit n."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    x = a - (a @ n) * n
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


def run_json(cmd, timeout, ok=(0,)):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise CheckError(f"climb timed out after {timeout} s\n  cmd: {' '.join(cmd)}")
    except OSError as e:
        raise CheckError(f"cannot run climb: {e}")
    if r.returncode not in ok:
        raise CheckError(f"climb exit {r.returncode}: {r.stderr.strip()[:600]}\n  cmd: {' '.join(cmd)}")
    try:
        return r.returncode, json.loads(r.stdout)
    except json.JSONDecodeError as e:
        raise CheckError(f"climb stdout is not one JSON document ({e})\n  cmd: {' '.join(cmd)}")


# ----------------------------------------------------------------------------
# the robot in MuJoCo
# ----------------------------------------------------------------------------
def _inertia_ok(I):
    """MuJoCo's acceptance test of a URDF inertia: positive eigenvalues and triangle inequality."""
    ev = np.linalg.eigvalsh(I)
    if ev.min() <= 0:  # MuJoCo's mjMINVAL is 1e-15; a 0 eigenvalue is always refused
        return False
    a, b, c = sorted(ev)
    return a + b >= c * (1 - 1e-12)


def prepare_urdf(label, path, workdir):
    """-> (urdf path for climb, ET root, fixes).  Invalid-for-MuJoCo inertias are replaced by
    isotropic tensors of equal trace in a copy written to workdir."""
    tree = ET.parse(path)
    root = tree.getroot()
    fixes = []
    for link in root.findall("link"):
        inert = link.find("inertial")
        if inert is None:
            continue
        it = inert.find("inertia")
        m = inert.find("mass")
        if it is None or m is None or float(m.get("value", 0)) <= 0:
            continue
        g = lambda k: float(it.get(k, 0.0))  # noqa: E731
        I = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]])
        if not _inertia_ok(I):
            t = float(np.trace(I)) / 3.0
            if t <= 0:
                t = 1e-9
            for k in ("ixy", "ixz", "iyz"):
                it.set(k, "0")
            for k in ("ixx", "iyy", "izz"):
                it.set(k, repr(t))
            fixes.append(f"{link.get('name')}: eig {np.round(np.linalg.eigvalsh(I), 9).tolist()} -> isotropic {t:.6g}")
    if not fixes:
        return path, root, fixes
    # the copy lives in workdir: package:// URIs still resolve (--package-path), relative mesh
    # paths are made absolute
    d = os.path.dirname(os.path.abspath(path))
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename", "")
        if fn and "://" not in fn and not os.path.isabs(fn):
            mesh.set("filename", os.path.join(d, fn))
    out = os.path.join(workdir, f"{label}_mjfixed.urdf")
    tree.write(out, xml_declaration=True, encoding="unicode")
    return out, root, fixes


def mujoco_xml(root):
    """URDF string for MuJoCo's parser: no visual/collision elements, inertias kept exactly."""
    r = ET.fromstring(ET.tostring(root))
    for link in r.findall("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    for e in r.findall("mujoco"):
        r.remove(e)
    mj = ET.SubElement(r, "mujoco")
    ET.SubElement(mj, "compiler", dict(discardvisual="true", fusestatic="false", balanceinertia="false",
                                       inertiafromgeom="false", boundmass="0", boundinertia="0",
                                       strippath="false", angle="radian"))
    return ET.tostring(r, encoding="unicode")


class MjRobot:
    def __init__(self, label, urdf_root, gravity):
        self.label = label
        self.urdf_root = urdf_root
        self.xml = mujoco_xml(urdf_root)
        self.gravity = np.asarray(gravity, float)
        self.zeroed = set()
        self.offsets = {}  # end-effector link -> contact-point offset in the link frame (climb robot)
        # end-effector link -> its own URDF <collision> shapes (link frame), for the links climb
        # reports `contact: geometry`; the others touch at origin + offset (set_contacts)
        self.shapes = {}
        self.sidecar = None  # a sidecar given to climb check that pins the contacts (unreadable meshes)
        links = {l.get("name") for l in urdf_root.findall("link")}
        if "world" in links:
            raise CheckError(f"{label}: fixed-base URDFs (a `world` link) are not handled")
        self.model = self.build()
        m = self.model
        if m.nq - m.nv != 1 or int(m.jnt_type[0]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise CheckError(f"{label}: expected a free joint first, then 1-DoF joints")
        self.joints = {}
        for j in range(1, m.njnt):
            if int(m.jnt_type[j]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise CheckError(f"{label}: joint {m.joint(j).name} is not 1-DoF")
            self.joints[m.joint(j).name] = (int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j]), j)
        for arr, what in ((m.dof_damping, "damping"), (m.dof_frictionloss, "frictionloss"),
                          (m.dof_armature, "armature"), (m.jnt_stiffness, "stiffness")):
            if np.any(arr != 0):
                raise CheckError(f"{label}: MuJoCo model still has nonzero joint {what}")
        self.root_body = 1

    def spec(self):
        spec = mujoco.MjSpec.from_string(self.xml)
        root = spec.worldbody.first_body()
        root.add_freejoint()
        # URDF <dynamics damping friction> become MuJoCo damping / frictionloss; climb's rigid-body
        # model has neither (nor armature, stiffness): zero them
        for j in spec.joints:
            for attr in ("damping", "frictionloss", "armature", "stiffness"):
                val = getattr(j, attr)
                if np.any(np.asarray(val) != 0):
                    self.zeroed.add(f"{attr} of {j.name}")
                    setattr(j, attr, np.zeros_like(np.asarray(val)) if np.ndim(val) else 0.0)
        spec.option.gravity = self.gravity
        return spec

    def build(self, edit=None):
        spec = self.spec()
        if edit:
            edit(spec)
        try:
            return spec.compile()
        except Exception as e:
            raise CheckError(f"{self.label}: MuJoCo cannot compile the URDF: {e}")

    def set_contacts(self, other):
        """Take the end effectors' contact data (offsets, shapes, sidecar) of another MjRobot."""
        self.offsets, self.shapes, self.sidecar = other.offsets, other.shapes, other.sidecar

    def ee_point(self, model, data, link):
        """World position of end effector `link`'s reference point (link origin + climb's offset):
        what `climb kinematics` reports (no holds)."""
        b = self.body_id(model, link)
        off = np.asarray(self.offsets.get(link, [0.0, 0.0, 0.0]), float)
        return b, data.xpos[b] + data.xmat[b].reshape(3, 3) @ off

    def contact_point(self, model, data, link, n):
        """Where end effector `link` touches a hold of normal n, at the current pose (climb's
        convention, re-implemented here from the URDF, common.support_point): the support point
        of the link's own collision shapes toward −n (deepest shape; sphere c + r·d, box corner,
        cylinder rim + cap, capsule end + r·d, mesh extreme vertices), or origin + climb's
        offset when climb pins it (a sidecar) or the link has no collision geometry.
        -> (body id, world point, the point in the body (= URDF link) frame)."""
        b = self.body_id(model, link)
        Rb, pb = data.xmat[b].reshape(3, 3).copy(), data.xpos[b].copy()
        if self.shapes.get(link):
            p = support_point(self.shapes[link], Rb, pb, n)
        else:
            p = pb + Rb @ np.asarray(self.offsets.get(link, [0.0, 0.0, 0.0]), float)
        return b, p, Rb.T @ (p - pb)

    def body_id(self, model, name):
        i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise CheckError(f"{self.label}: no MuJoCo body {name!r}")
        return i

    def set_state(self, model, data, base, q, v_base=None, v_joints=None):
        """climb state -> MuJoCo qpos/qvel.  Returns R of the base."""
        R = rpy_to_R(*base[3:6])
        data.qpos[:] = 0
        data.qvel[:] = 0
        data.qpos[0:3] = base[0:3]
        data.qpos[3:7] = R_to_quat(R)
        for jn, val in q.items():
            if jn not in self.joints:
                raise CheckError(f"{self.label}: climb joint {jn!r} is not a MuJoCo joint")
            data.qpos[self.joints[jn][0]] = val
        if v_base is not None:
            data.qvel[0:3] = v_base[0:3]
            data.qvel[3:6] = R.T @ np.asarray(v_base[3:6], float)  # MuJoCo: body-frame ω
        for jn, val in (v_joints or {}).items():
            data.qvel[self.joints[jn][1]] = val
        return R

    def perm(self, coords):
        """MuJoCo dof index of each climb coordinate."""
        out = []
        for c in coords:
            if c in BASE_COORDS:
                out.append(BASE_COORDS.index(c))
            elif c in self.joints:
                out.append(self.joints[c][1])
            else:
                raise CheckError(f"{self.label}: climb coordinate {c!r} has no MuJoCo dof")
        if sorted(out) != list(range(self.model.nv)):
            raise CheckError(f"{self.label}: climb coordinates {coords} do not cover MuJoCo's {self.model.nv} dofs")
        return out


def full_M(m, d):
    """Dense joint-space inertia (mj_fullM takes (m, dst, d.qM) in older MuJoCo, (m, d, dst) in 4.x)."""
    M = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):
        mujoco.mj_fullM(m, M, d.qM)
    else:
        mujoco.mj_fullM(m, d, M)
    return M


def Binv(R, nv):
    """qvel = B⁻¹·nu."""
    B = np.eye(nv)
    B[3:6, 3:6] = R.T
    return B


# ----------------------------------------------------------------------------
# part 1: dynamics
# ----------------------------------------------------------------------------
def random_state(rob, rng):
    m = rob.model
    q, v = {}, {}
    for jn, (_, _, j) in rob.joints.items():
        if m.jnt_limited[j] and m.jnt_range[j, 1] > m.jnt_range[j, 0]:
            lo, hi = m.jnt_range[j]
            q[jn] = float(rng.uniform(lo, hi))
        else:
            q[jn] = float(rng.uniform(-math.pi, math.pi))
        v[jn] = float(rng.normal(0, 1.5))
    base = [*rng.uniform(-1, 1, 3), rng.uniform(-math.pi, math.pi), rng.uniform(-1.4, 1.4), rng.uniform(-math.pi, math.pi)]
    vb = list(rng.normal(0, 1.0, 6))
    return [float(x) for x in base], q, [float(x) for x in vb], v


def dynamics_check(args, label, path, pkgs, rob, rng):
    m = rob.model
    d = mujoco.MjData(m)
    worst = {}
    for _ in range(args.samples):
        base, q, vb, vj = random_state(rob, rng)
        cmd = [args.climb, "kinematics", path, "--base=" + ",".join(fmt(x) for x in base),
               "--q=" + ",".join(f"{jn}={fmt(x)}" for jn, x in q.items()), "--dynamics",
               "--v=" + ",".join(f"{jn}={fmt(x)}" for jn, x in vj.items()),
               "--base-velocity=" + ",".join(fmt(x) for x in vb),
               "--gravity=" + ",".join(fmt(x) for x in rob.gravity), "--json"]
        cmd += [f"--package-path={p}" for p in pkgs]
        _, js = run_json(cmd, args.timeout)
        coords = js.get("coordinates")
        if coords is None:
            raise CheckError(f"{label}: no `coordinates` in the JSON (--dynamics ignored?)")
        P = rob.perm(coords)
        nv = m.nv
        R = rob.set_state(m, d, base, q, vb, vj)
        mujoco.mj_forward(m, d)
        Bi = Binv(R, nv)
        Mf = full_M(m, d)
        M_c = (Bi.T @ Mf @ Bi)[np.ix_(P, P)]
        h_c = (Bi.T @ d.qfrc_bias)[P]
        # gravity: bias at zero velocity
        d0 = mujoco.MjData(m)
        rob.set_state(m, d0, base, q)
        mujoco.mj_forward(m, d0)
        g_c = (Bi.T @ d0.qfrc_bias)[P]
        # control: the same bias with ω wrongly given to MuJoCo in world axes (must differ)
        dw = mujoco.MjData(m)
        rob.set_state(m, dw, base, q, vb, vj)
        dw.qvel[3:6] = vb[3:6]
        mujoco.mj_forward(m, dw)
        e = {}
        ctrl = float(np.abs(np.array(js["bias"], float) - (Bi.T @ dw.qfrc_bias)[P]).max())
        worst["ctrl"] = min(worst.get("ctrl", math.inf), ctrl)
        e["mass"] = abs(js["mass"] - m.body_subtreemass[rob.root_body])
        e["com"] = float(np.abs(np.array(js["com"]) - d.subtree_com[rob.root_body]).max())
        e["mass_matrix"] = float(np.abs(np.array(js["mass_matrix"], float) - M_c).max())
        e["bias"] = float(np.abs(np.array(js["bias"], float) - h_c).max())
        gj = js["gravity"]["joints"]
        gb = js["gravity"].get("base")
        cidx = {c: i for i, c in enumerate(coords)}
        e["gravity"] = max([abs(gj[jn] - g_c[cidx[jn]]) for jn in gj] +
                           ([float(np.abs(np.array(gb) - g_c[:6]).max())] if gb is not None else []))
        ep, ej = 0.0, 0.0
        for ee in js["end_effectors"]:
            b, p = rob.ee_point(m, d, ee["link"])
            ep = max(ep, float(np.abs(np.array(ee["position"]) - p).max()))
            jp = np.zeros((3, nv))
            mujoco.mj_jac(m, d, jp, None, p, b)
            Jc = (jp @ Bi)[:, P]
            for jn in rob.joints:
                col = np.array(ee["jacobian"].get(jn, [0.0, 0.0, 0.0]), float)
                ej = max(ej, float(np.abs(col - Jc[:, cidx[jn]]).max()))
            if "base_jacobian" in ee:
                ej = max(ej, float(np.abs(np.array(ee["base_jacobian"], float) - Jc[:, :6]).max()))
        e["ee_position"], e["ee_jacobian"] = ep, ej
        for k, x in e.items():
            worst[k] = max(worst.get(k, 0.0), x)
        worst.setdefault("|M|", 0.0)
        worst["|M|"] = max(worst["|M|"], float(np.abs(M_c).max()))
        worst.setdefault("|h|", 0.0)
        worst["|h|"] = max(worst["|h|"], float(np.abs(h_c).max()))
    return worst


# ----------------------------------------------------------------------------
# part 2: stances
# ----------------------------------------------------------------------------
class Stance:
    def __init__(self, **kw):
        self.__dict__.update(kw)


def lemur_stances():
    out = []
    wall = yaml.safe_load(open(LEMUR_WALL))
    for s in wall.get("stances", []):
        out.append(Stance(robot="lemur", name=s["name"], holds_file=LEMUR_WALL, extra=[], alt=[
            (f"{s['name']}@6Nm", ["--torque-limit=6"])]))
    flat = yaml.safe_load(open(LEMUR_FLAT))
    for s in flat.get("stances", []):
        out.append(Stance(robot="lemur", name=s["name"], holds_file=LEMUR_FLAT, extra=[], alt=[]))
    # other force distributions of the same stance
    for lab, flag in (("W=1", "--centering=1"), ("J1", "--objective=torque"),
                      ("minmax", "--objective=min_max_torque_ratio"),
                      ("maxmargin", "--objective=max_friction_margin"), ("exactcone", "--cone=exact")):
        out.append(Stance(robot="lemur", name="feasible", label="feasible/" + lab, holds_file=LEMUR_WALL,
                          extra=[flag], alt=[]))
    return out


def srdf_standing(path):
    root = ET.parse(path).getroot()
    gs = root.findall("group_state")
    if not gs:
        return {}
    g = next((g for g in gs if g.get("name") == "standing"), gs[0])
    return {j.get("name"): float(j.get("value").split()[0]) for j in g.findall("joint") if j.get("name") != "root_joint"}


def write_holds(path, holds, gravity):
    lines = ["# generated by scripts/crosscheck/mujoco_check.py", f"gravity: [{', '.join(fmt(x) for x in gravity)}]", "holds:"]
    for h in holds:
        lines += [f"  - id: {h['id']}",
                  f"    position: [{', '.join(fmt(x) for x in h['position'])}]",
                  f"    normal: [{', '.join(fmt(x) for x in h['normal'])}]",
                  f"    friction: {fmt(h['friction'])}"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def quadruped_stances(args, label, rob, srdf, rng):
    ees = list(rob.offsets)
    if len(ees) != 4:
        raise CheckError(f"{label}: climb finds {len(ees)} end effectors {ees}")
    q0 = srdf_standing(srdf) if srdf and os.path.isfile(srdf) else {}
    m = rob.model
    d = mujoco.MjData(m)
    out = []
    for kind in ("flat", "rough"):
        q = {}
        for jn, (_, _, j) in rob.joints.items():
            v = q0.get(jn, 0.0) + rng.normal(0.0, 0.1)
            if m.jnt_limited[j]:
                v = min(max(v, m.jnt_range[j, 0] + 1e-3), m.jnt_range[j, 1] - 1e-3)
            q[jn] = float(v)
        base = [*rng.uniform(-0.5, 0.5, 2), 0.5, *rng.uniform(-0.1, 0.1, 2), rng.uniform(-math.pi, math.pi)]
        base = [float(x) for x in base]
        rob.set_state(m, d, base, q)
        mujoco.mj_kinematics(m, d)
        holds = []
        for f in ees:
            if kind == "flat":
                n, mu = np.array([0.0, 0.0, 1.0]), 0.7
            else:
                ang, az = math.radians(rng.uniform(0, 25)), rng.uniform(-math.pi, math.pi)
                n = np.array([math.sin(ang) * math.cos(az), math.sin(ang) * math.sin(az), math.cos(ang)])
                mu = float(rng.uniform(0.6, 1.0))
            # the hold goes where the foot touches it: the support point toward −n
            p = rob.contact_point(m, d, f, n)[1]
            holds.append(dict(id=f"h_{f}", position=[float(x) for x in p], normal=[float(x) for x in n], friction=mu))
        hp = os.path.join(args.workdir, f"{label}_{kind}4.yaml")
        write_holds(hp, holds, rob.gravity)
        extra = ["--contacts=" + ",".join(f"{f}=h_{f}" for f in ees), "--base=" + ",".join(fmt(x) for x in base),
                 "--q=" + ",".join(f"{jn}={fmt(v)}" for jn, v in q.items()), "--torque-limit=1000"]
        out.append(Stance(robot=label, name=f"{kind}4", holds_file=hp, extra=extra, alt=[]))
    return out


def contact_jac(m, d, body, point):
    jp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jp, None, np.asarray(point, float), body)
    return jp


def cone_edges(h, hs):
    """Edge vectors of hold h's friction pyramid (conventions.md), or None for the exact cone."""
    cone = h.get("cone", hs.get("cone", "pyramid"))
    if cone == "exact":
        return None
    if isinstance(cone, list):
        return np.array(cone, float).T
    n, t1, t2 = tangent_basis(h["normal"])
    mu = float(h["friction"])
    k = int(h.get("cone_edges", hs.get("cone_edges", 4)))
    return np.column_stack([n + mu * (math.cos(2 * math.pi * j / k) * t1 + math.sin(2 * math.pi * j / k) * t2)
                            for j in range(k)])


def cone_violation(f, h, hs, exact=False):
    """Distance of f (+ adhesion·n) from hold h's cone, relative to |f|: the pyramid of its edge
    vectors (non-negative least squares), or the circular cone when exact."""
    n, _, _ = tangent_basis(h["normal"])
    fa = np.asarray(f, float) + float(h.get("max_pull_force", 0.0)) * n
    scale = max(1e-9, float(np.linalg.norm(f)))
    E = None if exact else cone_edges(h, hs)
    if E is None:
        fn = fa @ n
        ft = np.linalg.norm(fa - fn * n)
        return max(0.0, ft - float(h["friction"]) * fn) / scale
    lam, res = nnls(E, fa)
    return float(res) / scale


def statics_check(rob, js, holds, hs, cone_exact=False):
    """(a)(b)(c) and the pinned KKT.  -> dict"""
    m = rob.model
    d = mujoco.MjData(m)
    base = js["base"]
    q = {jn: float(v) for jn, v in js["joints"].items()}
    R = rob.set_state(m, d, base, q)
    mujoco.mj_forward(m, d)
    nv = m.nv
    Bi = Binv(R, nv)
    bias = d.qfrc_bias.copy()
    tau_full = np.zeros(nv)
    for jn, t in js["torques"].items():
        tau_full[rob.joints[jn][1]] = t
    out = dict(pos=0.0, cone=0.0, usage=0.0)
    Js, fs = [], []
    for c in js["contacts"]:
        h = holds[c["hold"]]
        # the contact point (support point toward −n) and the Jacobian of the body point there
        b, p, _ = rob.contact_point(m, d, c["link"], np.asarray(h["normal"], float))
        out["pos"] = max(out["pos"], float(np.abs(p - np.array(c["position"])).max()))
        J = contact_jac(m, d, b, p)
        f = np.array(c["force"], float)
        Js.append(J)
        fs.append(f)
        out["cone"] = max(out["cone"], cone_violation(f, h, hs, cone_exact))
        n, _, _ = tangent_basis(h["normal"])
        fn = f @ n + float(h.get("max_pull_force", 0.0))
        ft = np.linalg.norm(f - (f @ n) * n)
        out["usage"] = max(out["usage"], ft / (float(h["friction"]) * fn) if fn > 0 else math.inf)
    Jall = np.vstack(Js) if Js else np.zeros((0, nv))
    fall = np.concatenate(fs) if fs else np.zeros(0)
    gen = Jall.T @ fall + tau_full - bias  # = M q̈ with the contacts exerting climb's forces
    res_c = Bi.T @ gen  # climb coordinates (base rows: force; moment about origin, world axes)
    out["resF"] = float(np.abs(res_c[0:3]).max())
    out["resM"] = float(np.abs(res_c[3:6]).max())
    needed = bias - Jall.T @ fall
    out["dtau"] = max(abs(needed[rob.joints[jn][1]] - t) for jn, t in js["torques"].items())
    # exactly pinned contacts (3 rows each), climb's torques × scale
    Mf = full_M(m, d)
    for key, scale in (("", 1.0), ("_0", 0.0), ("_half", 0.5)):
        k = len(fall)
        K = np.zeros((nv + k, nv + k))
        K[:nv, :nv] = Mf
        K[:nv, nv:] = -Jall.T
        K[nv:, :nv] = Jall
        rhs = np.concatenate([scale * tau_full - bias, np.zeros(k)])
        sol = np.linalg.lstsq(K, rhs, rcond=None)[0] if k else np.linalg.solve(Mf, rhs)
        # q̈ in climb coordinates: nu_dot = B·qacc (base angular rows: R·ω̇_b)
        qc = sol[:nv].copy()
        qc[3:6] = R @ qc[3:6]
        out["qacc" + key] = float(np.abs(qc).max())
        out["df" + key] = float(np.abs(sol[nv:] - fall).max()) if k else 0.0
    return out


def make_sim_model(rob, js, holds, mode, mu_scale=1.0, radius=0.005):
    """The stance's MuJoCo model: mode 'connect' (equality constraints at the contact points) or
    'friction' (a sphere on each end effector touching a box hold geom at the contact point)."""
    base = js["base"]
    q = {jn: float(v) for jn, v in js["joints"].items()}
    Rf = {}
    # contact points (world, and in the link frame) and finger orientations (for the sphere
    # offsets): from a kinematics pass on the plain model
    m0 = rob.model
    d0 = mujoco.MjData(m0)
    rob.set_state(m0, d0, base, q)
    mujoco.mj_kinematics(m0, d0)
    for c in js["contacts"]:
        b, p, loc = rob.contact_point(m0, d0, c["link"], np.asarray(holds[c["hold"]]["normal"], float))
        Rf[c["link"]] = (p, d0.xmat[b].reshape(3, 3).copy(), loc)

    def edit(spec):
        spec.option.timestep = 5e-4
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
        spec.option.iterations = 200
        spec.option.tolerance = 1e-12
        spec.option.ls_tolerance = 1e-6
        dis = mujoco.mjtDisableBit.mjDSBL_LIMIT
        if mode == "connect":
            dis |= mujoco.mjtDisableBit.mjDSBL_CONTACT
        spec.option.disableflags = int(dis)
        if mode == "friction":
            spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
            spec.option.impratio = 100.0
        for i, c in enumerate(js["contacts"]):
            link = c["link"]
            p, Rl, loc = Rf[link]
            body = spec.body(link)
            h = holds[c["hold"]]
            n = np.asarray(h["normal"], float)
            n = n / np.linalg.norm(n)
            if mode == "connect":
                s1 = body.add_site()
                s1.name = f"ee_{i}"
                s1.pos = list(map(float, loc))  # the contact point, fixed to the link
                s2 = spec.worldbody.add_site()
                s2.name = f"hold_{i}"
                s2.pos = p.tolist()
                e = spec.add_equality()
                e.type = mujoco.mjtEq.mjEQ_CONNECT
                e.objtype = mujoco.mjtObj.mjOBJ_SITE
                e.name1 = f"ee_{i}"
                e.name2 = f"hold_{i}"
                e.solref = [0.002, 1.0]
                e.solimp = [0.9999, 0.9999, 0.001, 0.5, 2.0]
            else:
                mu = float(h["friction"]) * mu_scale
                pen = 1e-8  # a 10 nm overlap, so that the contact exists at t = 0 (margin 0)
                g1 = body.add_geom()
                g1.type = mujoco.mjtGeom.mjGEOM_SPHERE
                g1.size = [radius, 0, 0]
                g1.pos = (loc + Rl.T @ (n * (radius - pen))).tolist()
                contact_props(g1, mu, 1, 0)
                g2 = spec.worldbody.add_geom()
                g2.type = mujoco.mjtGeom.mjGEOM_BOX
                hs = 0.03
                g2.size = [hs, hs, 0.01]
                g2.pos = (p - n * 0.01).tolist()
                g2.quat = R_to_quat(rot_z_to(n)).tolist()
                contact_props(g2, mu, 0, 1)
    m = rob.build(edit)
    if abs(m.body_subtreemass[1] - rob.model.body_subtreemass[1]) > 1e-12:
        raise CheckError(f"{rob.label}: added geoms changed MuJoCo's mass (inertiafromgeom?)")
    return m


def growth_rate(m, d):
    """Largest exponential growth rate (1/s) of MuJoCo's linearised one-step map at this state
    (mjd_transitionFD; > 0: the equilibrium is unstable)."""
    nv = m.nv
    A = np.zeros((2 * nv + m.na, 2 * nv + m.na))
    mujoco.mjd_transitionFD(m, d, 1e-7, 1, A, None, None, None)
    ev = np.abs(np.linalg.eigvals(A))
    return float(np.log(max(ev.max(), 1e-300)) / m.opt.timestep)


class Sim:
    """One MuJoCo run of a stance: mode 'connect' (equality constraints at the contact points)
    or 'friction' (sphere-on-box frictional contacts); climb's torques × tau_scale applied as
    qfrc_applied; optionally a joint servo (MuJoCo joint springs at the stance angles with
    stiffness kp and damping, integrated implicitly) on top."""

    def __init__(self, rob, js, holds, mode, tau_scale=1.0, mu_scale=1.0, kp=0.0):
        self.rob, self.js, self.mode = rob, js, mode
        m = make_sim_model(rob, js, holds, mode, mu_scale)
        d = mujoco.MjData(m)
        q = {jn: float(v) for jn, v in js["joints"].items()}
        self.R0 = rob.set_state(m, d, js["base"], q)
        for jn, t in js["torques"].items():
            d.qfrc_applied[rob.joints[jn][1]] = tau_scale * t
        m.qpos_spring[:] = d.qpos
        if kp > 0:
            mujoco.mj_forward(m, d)
            Mf = full_M(m, d)
            for jn, (qa, da, j) in rob.joints.items():
                m.jnt_stiffness[j] = kp
                m.dof_damping[da] = 2.0 * math.sqrt(kp * Mf[da, da])
        mujoco.mj_forward(m, d)
        self.m, self.d = m, d
        self.links = [c["link"] for c in js["contacts"]]
        self.bodies = [rob.body_id(m, l) for l in self.links]

    def forces(self):
        """World forces ON the robot at each contact, from MuJoCo's constraint solver, and the
        number of active MuJoCo contacts (friction mode)."""
        m, d = self.m, self.d
        out = [np.zeros(3) for _ in self.links]
        if self.mode == "connect":
            for i in range(m.neq):
                rows = [r for r in range(d.nefc)
                        if d.efc_type[r] == mujoco.mjtConstraint.mjCNSTR_EQUALITY and d.efc_id[r] == i]
                out[i] = d.efc_force[rows].copy()  # efc_J = J(site1 on the robot) − J(world site)
            return out, m.neq
        f6 = np.zeros(6)
        for k in range(d.ncon):
            c = d.contact[k]
            mujoco.mj_contactForce(m, d, k, f6)
            fw = c.frame.reshape(3, 3).T @ f6[:3]  # force of geom1 on geom2, world axes
            for i, b in enumerate(self.bodies):
                if m.geom_bodyid[c.geom[1]] == b:
                    out[i] += fw
                elif m.geom_bodyid[c.geom[0]] == b:
                    out[i] -= fw
        return out, d.ncon

    def qacc_climb(self):
        qa = self.d.qacc.copy()
        qa[3:6] = quat_to_R(self.d.qpos[3:7]) @ qa[3:6]
        return float(np.abs(qa).max())

    def run(self, T):
        """-> (max base-origin drift m, max base rotation rad, max |servo torque| N·m)"""
        m, d = self.m, self.d
        p0 = d.qpos[0:3].copy()
        dp = dr = servo = 0.0
        bad = int(mujoco.mjtWarning.mjWARN_BADQACC)
        for _ in range(int(round(T / m.opt.timestep))):
            mujoco.mj_step(m, d)
            if not np.all(np.isfinite(d.qpos)) or d.warning[bad].number > 0:
                return math.inf, math.inf, math.inf  # diverged (MuJoCo resets the state)
            dp = max(dp, float(np.linalg.norm(d.qpos[0:3] - p0)))
            Rt = quat_to_R(d.qpos[3:7])
            dr = max(dr, float(np.arccos(np.clip((np.trace(self.R0.T @ Rt) - 1) / 2, -1, 1))))
            servo = max(servo, float(np.abs(d.qfrc_spring[6:] + d.qfrc_damper[6:]).max()))
        return dp, dr, servo


def servo_gain(rob, js, holds, mode, kp0):
    """Smallest kp0·4^k (k ≤ 6) that makes the servoed stance stable -> (kp, growth rate)."""
    kp = kp0
    for _ in range(7):
        s = Sim(rob, js, holds, mode, kp=kp)
        lam = growth_rate(s.m, s.d)
        if lam < 1e-3:
            return kp, lam
        kp *= 4.0
    return kp / 4.0, lam


def stance_runs(args, rob, st, path, pkgs):
    """-> list of (label, json) of feasible climb checks."""
    runs = [(getattr(st, "label", st.name), st.extra)] + list(st.alt)
    out = []
    for lab, extra in runs:
        cmd = [args.climb, "check", path, st.holds_file]
        if not any(e.startswith("--contacts=") for e in extra):
            cmd.append(f"--stance={st.name}")
        if not any(e.startswith("--objective") for e in extra):
            cmd.append(f"--objective={args.objective}")
        cmd += list(extra) + ["--json"] + [f"--package-path={p}" for p in pkgs]
        if rob.sidecar:
            cmd.append(f"--sidecar={rob.sidecar}")
        rc, js = run_json(cmd, args.timeout, ok=(0, 1))
        if rc == 0 and js.get("feasible"):
            out.append((lab, js, cmd))
            break  # the first feasible variant (the alternatives are for infeasible stances)
        out.append((lab, None, cmd))
    return out


def check_stance(args, rob, js, hs, cone_exact=False):
    """-> (figures, problems)"""
    holds = {h["id"]: h for h in hs["holds"]}
    g = np.asarray(hs.get("gravity", [0, 0, -9.81]), float)
    if np.abs(g - rob.gravity).max() > 0:  # the hold set's gravity rules its stances
        rob0 = rob
        rob = MjRobot(rob.label, rob.urdf_root, g)
        rob.set_contacts(rob0)
    r = statics_check(rob, js, holds, hs, cone_exact)
    mg = float(rob.model.body_subtreemass[1] * np.linalg.norm(rob.gravity))
    fc = [np.array(c["force"], float) for c in js["contacts"]]
    tmax = max([abs(t) for t in js["torques"].values()] + [1e-9])
    r["mg"], r["tmax"] = mg, tmax

    def dforce(sim):
        f, nc = sim.forces()
        return max(float(np.abs(a - b).max()) for a, b in zip(f, fc)), nc

    # connect constraints: MuJoCo's own solver at t = 0, open loop, servo
    s = Sim(rob, js, holds, "connect")
    r["c_f0"], _ = dforce(s)
    r["c_qacc"] = s.qacc_climb()
    r["lam"] = growth_rate(s.m, s.d)
    r["c_open"] = s.run(args.open_time)[0]
    r["c_open0"] = Sim(rob, js, holds, "connect", tau_scale=0.0).run(args.open_time)[0]
    r["c_openh"] = Sim(rob, js, holds, "connect", tau_scale=0.5).run(args.open_time)[0]
    kp, lam_s = servo_gain(rob, js, holds, "connect", max(tmax, 0.05) / 0.02)
    r["kp"], r["lam_servo"] = kp, lam_s
    for key, sc in (("", 1.0), ("0", 0.0), ("h", 0.5)):
        dp, dr, eff = Sim(rob, js, holds, "connect", tau_scale=sc, kp=kp).run(args.sim_time)
        r["c_servo" + key], r["c_eff" + key] = dp, eff / tmax
    # frictional contacts
    if not args.no_friction:
        s = Sim(rob, js, holds, "friction")
        r["f_f0"], r["f_ncon"] = dforce(s)
        r["f_open"] = s.run(args.open_time)[0]
        dp, dr, eff = Sim(rob, js, holds, "friction", kp=kp).run(args.sim_time)
        r["f_servo"], r["f_eff"] = dp, eff / tmax
        r["f_open0"] = Sim(rob, js, holds, "friction", tau_scale=0.0).run(args.open_time)[0]
        u = r["usage"]
        r["mu_ctrl"] = u >= 0.05
        if r["mu_ctrl"]:
            for key, ms in (("lo", 0.9 * u), ("hi", 1.1 * u)):
                sm = Sim(rob, js, holds, "friction", mu_scale=ms)
                r["f_f0_" + key] = dforce(sm)[0]
                r["f_open_" + key] = sm.run(args.open_time)[0]
                dp, dr, eff = Sim(rob, js, holds, "friction", mu_scale=ms, kp=kp).run(args.sim_time)
                r["f_servo_" + key], r["f_eff_" + key] = dp, eff / tmax
    # verdicts
    tol, dt, ct = args.tol, args.drift_tol * 1e-3, args.control_drift * 1e-3
    P, N = [], []  # problems, advisories
    if r["pos"] > 1e-9:
        P.append(f"contact position differs from MuJoCo's by {r['pos']:.3g} m")
    if r["resF"] > tol * max(1, mg) or r["resM"] > tol * max(1, mg):
        P.append(f"base wrench residual {r['resF']:.3g} N / {r['resM']:.3g} N·m in MuJoCo's model")
    if r["dtau"] > 1e3 * tol * max(1, tmax):
        P.append(f"joint torques differ from MuJoCo's statics by {r['dtau']:.3g} N·m")
    if r["cone"] > 1e-9:
        P.append(f"a force leaves its friction cone by {r['cone']:.3g} (relative to |f|)")
    if r["qacc"] > 1e-7 or r["df"] > 1e-7 * max(1, mg):
        P.append(f"pinned dynamics: |q̈| {r['qacc']:.3g}, |f − f_climb| {r['df']:.3g} N")
    if r["c_f0"] > 1e-3 * max(1, mg):
        P.append(f"MuJoCo's connect-constraint forces differ from climb's by {r['c_f0']:.3g} N")
    if not r["c_open"] <= dt:
        P.append(f"open-loop connect simulation drifts {r['c_open'] * 1e3:.3g} mm in {args.open_time:g} s")
    if not (r["c_servo"] <= dt and r["c_eff"] <= args.servo_tol):
        P.append(f"servoed connect simulation drifts {r['c_servo'] * 1e3:.3g} mm, servo torque "
                 f"{r['c_eff']:.3g} × max|τ|")
    if r["lam_servo"] > 1e-3:
        P.append(f"servo does not stabilise the stance (growth rate {r['lam_servo']:.3g}/s)")
    for k, what in (("0", "zero torques"), ("h", "torques × 0.5")):
        if r["c_open" + k] < ct:
            P.append(f"CONTROL FAILED: open loop with {what} drifts only {r['c_open' + k] * 1e3:.3g} mm")
        if r["c_eff" + k] < 0.1:
            P.append(f"CONTROL FAILED: servo with {what} adds only {r['c_eff' + k]:.3g} × max|τ|")
    if not args.no_friction:
        n = len(js["contacts"])
        if r["f_ncon"] != n:
            P.append(f"{r['f_ncon']} MuJoCo contacts for {n} holds")
        if r["f_f0"] > 1e-3 * max(1, mg):
            P.append(f"MuJoCo's frictional contact forces differ from climb's by {r['f_f0']:.3g} N")
        # a force ON the circular cone (usage 1: --cone exact, or a pyramid edge) is the limit of
        # static friction; MuJoCo's soft friction creeps there: advisory only (μ+ decides)
        Q = N if r["usage"] > 1 - 1e-3 else P
        why = (f" (usage {r['usage']:.4f}: the force is on the friction cone, where MuJoCo's soft friction creeps)"
               if Q is N else "")
        if not r["f_open"] <= dt:
            Q.append(f"open-loop frictional simulation drifts {r['f_open'] * 1e3:.3g} mm in {args.open_time:g} s" + why)
        if not (r["f_servo"] <= dt and r["f_eff"] <= args.servo_tol):
            Q.append(f"servoed frictional simulation drifts {r['f_servo'] * 1e3:.3g} mm, servo torque "
                     f"{r['f_eff']:.3g} × max|τ|" + why)
        if r["f_open0"] < ct:
            P.append(f"CONTROL FAILED: frictional contacts, zero torques: drift only {r['f_open0'] * 1e3:.3g} mm")
        if r["mu_ctrl"]:
            if not (r["f_open_hi"] <= dt and r["f_servo_hi"] <= dt and r["f_eff_hi"] <= args.servo_tol):
                P.append(f"with μ × {1.1 * r['usage']:.3g} (above the need) the robot moves: open loop "
                         f"{r['f_open_hi'] * 1e3:.3g} mm, servo {r['f_servo_hi'] * 1e3:.3g} mm / {r['f_eff_hi']:.3g}")
            # below the need MuJoCo cannot exert climb's forces (they are fixed by the torques):
            # the robot must slip, or at least MuJoCo's forces at t = 0 must differ clearly
            if r["f_open_lo"] < ct and r["f_f0_lo"] < max(0.01 * max(1, mg), 100 * r["f_f0"]):
                P.append(f"CONTROL FAILED: with μ × {0.9 * r['usage']:.3g} (below the need) open loop drifts "
                         f"only {r['f_open_lo'] * 1e3:.3g} mm, and MuJoCo's forces at t = 0 differ from climb's "
                         f"by only {r['f_f0_lo']:.3g} N")
    return r, P, N


# ----------------------------------------------------------------------------
def resolve(label, share, workdir):
    """-> (climb urdf path, package dirs, ET root, fixes, srdf path)"""
    if label == "lemur":
        p, root, fixes = prepare_urdf(label, LEMUR_URDF, workdir)
        return p, [], root, fixes, None
    if label in QUADRUPEDS:
        if share is None:
            raise CheckError("example-robot-data not found (pip install example-robot-data)")
        robots = os.path.join(share, "example-robot-data", "robots")
        u, s = QUADRUPEDS[label]
        p, root, fixes = prepare_urdf(label, os.path.join(robots, u), workdir)
        return p, [share], root, fixes, os.path.join(robots, s)
    if os.path.isfile(label):
        p, root, fixes = prepare_urdf(os.path.splitext(os.path.basename(label))[0], label, workdir)
        return p, [], root, fixes, None
    raise CheckError(f"unknown robot {label!r} (known: lemur, {', '.join(QUADRUPEDS)}, or a URDF path)")


def mm(x):
    return "inf" if not math.isfinite(x) else f"{x * 1e3:.3g}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Details: python3 -m pydoc scripts/crosscheck/mujoco_check.py")
    ap.add_argument("--climb", default="/tmp/climb-bin", help="climb binary (default /tmp/climb-bin)")
    ap.add_argument("--only", help="comma-separated robots (lemur, " + ", ".join(QUADRUPEDS) + ", or URDF paths)")
    ap.add_argument("-n", "--samples", type=int, default=8, help="random states per robot (dynamics)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--gravity", default="0,0,-9.81")
    ap.add_argument("--tol", type=float, default=1e-9,
                    help="dynamics: max abs difference; statics: base residual relative to m·g")
    ap.add_argument("--sim-time", type=float, default=1.0, help="simulated seconds of the servoed runs")
    ap.add_argument("--open-time", type=float, default=0.3,
                    help="simulated seconds of the open-loop runs (the stances are unstable equilibria)")
    ap.add_argument("--drift-tol", type=float, default=0.01, help="max base drift (mm) with climb's torques")
    ap.add_argument("--servo-tol", type=float, default=0.01,
                    help="max servo torque (relative to max|τ|) with climb's torques")
    ap.add_argument("--control-drift", type=float, default=0.5,
                    help="min open-loop base drift (mm) the controls (wrong torques, too little friction) must show")
    ap.add_argument("--no-dynamics", action="store_true")
    ap.add_argument("--no-stances", action="store_true")
    ap.add_argument("--no-friction", action="store_true", help="skip the frictional-contact simulations")
    ap.add_argument("--no-quadruped-stances", action="store_true")
    ap.add_argument("--workdir")
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--objective", default="margins",
                    help="climb check's objective (margins, the default, or torque: the paper's J1)")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    try:
        return run(args)
    except CheckError as e:
        sys.stdout.flush()
        print(f"ERROR: {e}", file=sys.stderr)
        sys.stderr.flush()
        print("RESULT: ERROR")
        return 2


def run(args):
    t_start = time.time()
    if not os.path.isfile(args.climb) or not os.access(args.climb, os.X_OK):
        raise CheckError(f"climb binary not found or not executable: {args.climb} (pass --climb)")
    args.workdir = args.workdir or tempfile.mkdtemp(prefix="climb_mujoco_")
    os.makedirs(args.workdir, exist_ok=True)
    gravity = [float(x) for x in args.gravity.split(",")]
    if len(gravity) != 3:
        raise CheckError(f"--gravity wants gx,gy,gz, got {args.gravity!r}")
    share = erd_share_dir()
    labels = args.only.split(",") if args.only else list(DEFAULT_ROBOTS)
    rng = np.random.default_rng(args.seed)
    print(f"mujoco {mujoco.__version__}, climb {args.climb}, workdir {args.workdir}")
    bad, advisories = [], []
    robots = {}
    for label in labels:
        if label in QUADRUPEDS and share is None:
            print(f"{label}: SKIP (example-robot-data not installed)")
            continue
        path, pkgs, root, fixes, srdf = resolve(label, share, args.workdir)
        rob = MjRobot(label, root, gravity)
        _, info = run_json([args.climb, "robot", path, "--json"] + [f"--package-path={p}" for p in pkgs], args.timeout)
        rob.offsets = {e["link"]: e.get("offset", [0.0, 0.0, 0.0]) for e in info.get("end_effectors", [])}
        # contact points: links climb reports `contact: geometry` touch at the support point of
        # their own URDF collision shapes (read here, not taken from climb); a mesh this script
        # cannot read -> the robot's contacts are pinned at the link origins with a sidecar
        try:
            rob.shapes = {e["link"]: urdf_link_collisions(path, e["link"], pkgs)
                          for e in info.get("end_effectors", []) if e.get("contact", "geometry") == "geometry"}
        except MeshError as e:
            rob.sidecar = os.path.join(args.workdir, f"{label}_pinned.yaml")
            with open(rob.sidecar, "w") as f:
                f.write("# generated by scripts/crosscheck/mujoco_check.py: contacts pinned at the link origins\n"
                        "end_effectors:\n" + "".join(f"  - {{link: {l}, offset: [0, 0, 0]}}\n" for l in rob.offsets))
            rob.shapes = {}
            rob.offsets = {l: [0.0, 0.0, 0.0] for l in rob.offsets}
            print(f"note: {label}: collision geometry not read ({e}); contacts pinned at the link origins "
                  f"with --sidecar={rob.sidecar}")
        robots[label] = (path, pkgs, rob, srdf, fixes)
        if fixes and args.verbose:
            for f in fixes:
                print(f"  {label}: inertia replaced (MuJoCo refuses it): {f}")
        if rob.zeroed and args.verbose:
            print(f"  {label}: zeroed in MuJoCo (from URDF <dynamics>): {', '.join(sorted(rob.zeroed))}")

    # ------------------------------------------------------------ dynamics
    if not args.no_dynamics:
        print(f"\n== dynamics: climb kinematics --dynamics vs MuJoCo ({args.samples} random states per robot; "
              f"max abs differences) ==")
        keys = ["mass", "com", "ee_position", "ee_jacobian", "gravity", "mass_matrix", "bias"]
        print(f"{'robot':10s} {'nv':>3s} {'fixes':>5s} " + " ".join(f"{k:>11s}" for k in keys) + f" {'max|M|':>8s} {'max|h|':>8s} {'ctrl':>8s}")
        for label, (path, pkgs, rob, srdf, fixes) in robots.items():
            w = dynamics_check(args, label, path, pkgs, rob, rng)
            fl = [k for k in keys if not w[k] <= args.tol]
            ctrl_bad = not w["ctrl"] > 1e3 * args.tol
            print(f"{label:10s} {rob.model.nv:3d} {len(fixes):5d} " + " ".join(f"{w[k]:11.2e}" for k in keys)
                  + f" {w['|M|']:8.3g} {w['|h|']:8.3g} {w['ctrl']:8.2g}" + ("  FAIL" if fl or ctrl_bad else ""))
            if fl:
                bad.append(f"{label}: dynamics differ from MuJoCo: " + ", ".join(f"{k} {w[k]:.3g}" for k in fl))
            if ctrl_bad:
                bad.append(f"{label}: CONTROL FAILED: bias with the wrong ω convention differs only by {w['ctrl']:.3g}")

    # ------------------------------------------------------------ stances
    if not args.no_stances:
        stances = []
        for label, (path, pkgs, rob, srdf, fixes) in robots.items():
            if label == "lemur":
                stances += [(label, s) for s in lemur_stances()]
            elif not args.no_quadruped_stances and label in QUADRUPEDS:
                stances += [(label, s) for s in quadruped_stances(args, label, rob, srdf, rng)]
        results = []
        for label, st in stances:
            path, pkgs, rob, srdf, fixes = robots[label]
            hs = yaml.safe_load(open(st.holds_file))
            for lab, js, cmd in stance_runs(args, rob, st, path, pkgs):
                name = f"{label}/{lab}"
                if js is None:
                    results.append((name, None, None, cmd))
                    continue
                r, probs, notes = check_stance(args, rob, js, hs, any(e == "--cone=exact" for e in st.extra))
                r["n"] = len(js["contacts"])
                results.append((name, r, probs, cmd))
                if probs:
                    bad.append(f"{name}: " + "; ".join(probs) + "\n    cmd: " + " ".join(cmd))
                if notes:
                    advisories.append(f"{name}: " + "; ".join(notes))
        if not any(r for _, r, _, _ in results):
            raise CheckError("no feasible stance was checked")
        print("\n== holding still (1): climb check's solution in MuJoCo's model, exact statics ==")
        print("pos: |MuJoCo contact point − climb's| (m); resF/resM: base-wrench residual Σ Jᵀf + Sᵀτ − bias (N, N·m);")
        print("dtau: |τ_climb − (bias − Σ Jᵀf)_joints| (N·m); cone: distance from the hold's cone / |f|; usage: max |f_t|/(μ f_n);")
        print("pinned: [M −Jᵀ; J 0] solve with climb's τ: max |q̈| (m/s², rad/s²), |f − f_climb| (N); and |q̈| with τ × 0, × 0.5")
        print(f"{'stance':24s} {'n':>1s} {'m·g':>6s} {'pos':>7s} {'resF':>7s} {'resM':>7s} {'dtau':>7s} {'cone':>7s} "
              f"{'usage':>5s} {'q̈':>7s} {'df':>7s} {'q̈(τ×0)':>8s} {'q̈(τ×½)':>8s}")
        for name, r, probs, cmd in results:
            if r is None:
                print(f"{name:24s} (climb: infeasible, not checked)")
                continue
            print(f"{name:24s} {r['n']:1d} {r['mg']:6.1f} {r['pos']:7.1e} {r['resF']:7.1e} {r['resM']:7.1e} "
                  f"{r['dtau']:7.1e} {max(r['cone'], 0.0):7.1e} {r['usage']:5.3f} {r['qacc']:7.1e} {r['df']:7.1e} "
                  f"{r['qacc_0']:8.3g} {r['qacc_half']:8.3g}" + ("  FAIL" if probs else ""))
        print(f"\n== holding still (2): MuJoCo simulations with climb's torques (open loop {args.open_time:g} s, "
              f"servo {args.sim_time:g} s) ==")
        print("connect: end effectors held by equality constraints; f0: |MuJoCo's constraint forces at t=0 − climb's| (N);")
        print("  λ: open-loop instability rate (1/s, linearised); open, open0, open½: base drift (mm) with τ, 0, τ/2;")
        print("  servo (joint springs at the stance, kp N·m/rad): drift (mm) and max servo torque / max|τ| with τ, 0, τ/2")
        hdr = (f"{'stance':24s} {'f0':>7s} {'λ':>5s} {'open':>7s} {'open0':>6s} {'open½':>6s} {'kp':>6s} "
               f"{'servo':>7s} {'eff':>7s} {'eff0':>5s} {'eff½':>5s}")
        if not args.no_friction:
            print("fric: frictional sphere-on-box contacts (condim 3, elliptic, μ of the hold): f0, open-loop drift, servo")
            print("  drift / effort; open0: zero torques; μ−/μ+: μ = 0.9 / 1.1 × μ·usage: f0 (μ− only), open-loop")
            print("  drift, servo effort")
            hdr += (f" | {'f0':>7s} {'open':>7s} {'servo':>7s} {'eff':>7s} {'open0':>6s} {'μ−f0':>6s} {'μ−open':>6s} {'μ−eff':>5s} "
                    f"{'μ+open':>7s} {'μ+eff':>7s}")
        print(hdr)
        for name, r, probs, cmd in results:
            if r is None:
                continue
            line = (f"{name:24s} {r['c_f0']:7.1e} {r['lam']:5.1f} {mm(r['c_open']):>7s} {mm(r['c_open0']):>6s} "
                    f"{mm(r['c_openh']):>6s} {r['kp']:6.3g} {mm(r['c_servo']):>7s} {r['c_eff']:7.1e} "
                    f"{r['c_eff0']:5.2f} {r['c_effh']:5.2f}")
            if not args.no_friction:
                line += (f" | {r['f_f0']:7.1e} {mm(r['f_open']):>7s} {mm(r['f_servo']):>7s} {r['f_eff']:7.1e} "
                         f"{mm(r['f_open0']):>6s}")
                if r["mu_ctrl"]:
                    line += (f" {r['f_f0_lo']:6.2g} {mm(r['f_open_lo']):>6s} {r['f_eff_lo']:5.2f} "
                             f"{mm(r['f_open_hi']):>7s} {r['f_eff_hi']:7.1e}")
                else:
                    line += f" {'-':>6s} {'-':>6s} {'-':>5s} {'-':>7s} {'-':>7s}"
            print(line + ("  FAIL" if probs else ""))
    print(f"\n({time.time() - t_start:.0f} s)")
    if MJ_WARNINGS:
        print(f"\nMuJoCo warnings: {len(MJ_WARNINGS)}" + (":" if args.verbose else " (-v lists them)"))
        if args.verbose:
            for w in sorted(set(MJ_WARNINGS)):
                print("  " + w)
    if advisories:
        print("\nADVISORIES (not failures):")
        for a in advisories:
            print("  " + a)
    if bad:
        print("\nDISAGREEMENTS:")
        for b in bad:
            print("  " + b)
        print(f"RESULT: FAIL ({len(bad)} disagreements)")
        return 1
    print("RESULT: OK (climb agrees with MuJoCo)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
