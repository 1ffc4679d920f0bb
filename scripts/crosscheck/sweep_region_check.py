#!/usr/bin/env python3
"""Cross-check `climb sweep` and `climb region` against HiGHS (scipy.optimize.linprog).

Both commands are re-derived here from climb's kinematics alone (`climb kinematics --json`:
contact positions, contact Jacobians per coordinate, generalized gravity, mass, CoM), with
the statics program rebuilt independently (conventions, README "Conventions"):

    variables   λ_ij ≥ 0, 4-edge pyramid per contact: e_ij = n + μ(cos θ_j t1 + sin θ_j t2),
                θ_j = 2πj/4, (t1, t2) = common.tangent_basis(n); f_i = Σ_j λ_ij e_ij;
    balance     Σ_i J_base,iᵀ f_i = g_base (+ the region's extra moment, below);
    torques     τ = g_joints − Σ_i J_joints,iᵀ f_i,  |τ_j| ≤ τmax_j (URDF effort, or
                --torque-limit / the sweep's torque_limit for every joint).

1. `climb sweep URDF HOLDS --stance NAME --vary ... --no-collision --objective torque --jsonl F`
   For every JSONL line with status feasible/infeasible: the point's base pose (the stance's,
   with the varied base.* components replaced), its friction factor (every μ times it), its
   torque limit and hold positions (hold.ID.x|y|z); the joints climb solved (the line's
   "joints"). Then `climb kinematics URDF --base=... --q=... --gravity=... --json` at that
   configuration (Lemur's sidecar pins the contact points at the finger link origins, which
   are what kinematics reports), a check that every contact point is on its hold (≤ 1e-4 m,
   climb's reach tolerance), and with HiGHS:
     (a) min s: |τ_j| ≤ s·τmax_j, balance, cones          → "min_max_torque_ratio" (rel --tol;
         null exactly when no forces balance);
     (b) min Σ_j |τ_j|/τmax_j under |τ_j| ≤ τmax_j (J1)    → verdict "feasible" and, when
         feasible, "objective" (rel --tol).
   A verdict disagreement where HiGHS' ratio is within 1e-6 of 1 is reported as borderline
   (not a failure). unreachable points have no configuration: counted, not compared;
   error / solver_failure lines are failures.

2. `climb region URDF HOLDS --stance NAME --json`
   A CoM shift δ = a·u + b·v ("axes" u, v ⊥ gravity; "origin" the stance's CoM) moves the
   robot's weight with joints, Jacobians and joint gravity torques fixed: the base's gravity
   moment about its origin becomes −(c + δ − p_base) × m·g, i.e. the balance rows get
   [0; −δ × m·g] added to g_base (the stance plus an external pure moment δ × m·g). The
   script first verifies that climb's g_base is [−m·g; −(c − p_base) × m·g] with c its CoM
   (the convention used for the shift), then on a 25 × 25 grid over the outer polygon's
   bounding box (padded 11.37 %, off the edges) plus boundary probes (every inner vertex and edge midpoint
   moved 1e-5 m inward, every outer one 1e-5 m outward) solves the feasibility LP with HiGHS:
     inside the inner polygon by more than 1e-6 m  → must be feasible;
     outside the outer polygon by more than 1e-6 m → must be infeasible;
   for "torque_limited" (cones + balance + |τ| ≤ τmax) and "friction_only" (cones + balance).
   Also: polygons convex, inner ⊂ outer, "area"/"outer_area" = shoelace, origin = CoM of
   `climb kinematics`, axes orthonormal and ⊥ g; on flat ground (every hold normal parallel
   to −g) the friction-only region must be the convex hull of the contact points: hull
   vertices inside the outer polygon, inner vertices inside the hull (1e-6 m).

Usage:
    /tmp/xvenv/bin/python scripts/crosscheck/sweep_region_check.py --climb /tmp/xbin/climb
        [--tol 1e-6] [--max-points N] [--grid 25] [--only wall_yz,region_wall,...]
        [--workdir DIR] [-v]
Exit status 0 when everything agrees, 1 on any disagreement, 2 on an error (climb failed, a
hold set this script does not model, ...). Requirements: numpy, scipy (HiGHS), pyyaml.
"""

import argparse
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ in the source tree

from common import tangent_basis  # noqa: E402
import yaml  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

LEMUR = os.path.join(REPO, "robots", "lemur.urdf")
WALL = os.path.join(REPO, "holds", "lemur_wall.yaml")
FLAT = os.path.join(REPO, "holds", "flat.yaml")
REACH_TOL = 1e-4     # climb's contact-to-hold tolerance (m)
REGION_TOL = 1e-6    # distance to a polygon's boundary below which a grid point is not judged
PROBE = 1e-5         # boundary probes: this far inside the inner / outside the outer polygon

# label, hold set, stance, --vary list, extra flags
SWEEPS = [
    ("wall_yz", WALL, "feasible", ["base.y=-0.06:0.06:9", "base.z=0.44:0.56:9"], []),
    ("wall_yz_T2.4", WALL, "feasible", ["base.y=-0.06:0.06:9", "base.z=0.44:0.56:9"], ["--torque-limit=2.4"]),
    ("wall_xyz", WALL, "feasible", ["base.x=0.02:0.08:4", "base.y=-0.06:0.06:5", "base.z=0.44:0.56:5"], []),
    ("wall_rpy", WALL, "feasible", ["base.roll=1.47:1.67:3", "base.pitch=-0.1:0.1:3", "base.yaw=1.47:1.67:3"], []),
    ("wall_holds", WALL, "feasible", ["hold.fl_jug.z=0.78:0.86:5", "hold.rr_ledge.y=-0.34:-0.26:5"], []),
    ("wall_mu_T", WALL, "feasible", ["friction=0.2:1.2:11", "torque_limit=2:4:5"], []),
    ("flat_xy_T0.6", FLAT, "stand", ["base.x=-0.1:0.1:7", "base.y=-0.1:0.1:7"], ["--torque-limit=0.6"]),
    ("flat_z_yaw_roll", FLAT, "stand", ["base.z=0.04:0.1:4", "base.yaw=-0.3:0.3:5", "base.roll=-0.1:0.1:3"], []),
    ("flat_mu_T", FLAT, "stand", ["friction=0.05:1:6", "torque_limit=0.3:1.5:5"], []),
]
REGIONS = [("region_wall", WALL, "feasible"), ("region_flat", FLAT, "stand")]


# ----------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------
def fmt(x):
    return repr(float(x))


def rel(a, b, floor=1e-9):
    return abs(a - b) / max(abs(a), abs(b), floor)


def run(cmd, timeout=300):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    return r


def quat_to_rpy(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    R = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                  [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                  [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
    roll = math.atan2(R[2, 1], R[2, 2])
    pitch = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    yaw = math.atan2(R[1, 0], R[0, 0])
    return [roll, pitch, yaw]


def pose6(base):
    base = [float(x) for x in base]
    if len(base) == 7:
        return base[:3] + quat_to_rpy(*base[3:])
    if len(base) != 6:
        raise ValueError(f"base pose {base}: 6 or 7 values expected")
    return base


def hlinprog(*a, **k):
    """scipy's HiGHS; when the default ends without a verdict (status 4), retry with the
    interior-point method, then plain dual simplex (as highs_check.py)."""
    res = None
    for method in ("highs", "highs-ipm", "highs-ds"):
        res = linprog(*a, method=method, **k)
        if res.status in (0, 2):
            return res
    return res


def pyramid_edges(n, mu, k=4):
    n, t1, t2 = tangent_basis(n)
    return np.column_stack([n + mu * (math.cos(2 * math.pi * j / k) * t1 + math.sin(2 * math.pi * j / k) * t2)
                            for j in range(k)])


# ----------------------------------------------------------------------------
# hold sets and robot
# ----------------------------------------------------------------------------
class HoldSet:
    UNSUPPORTED_TOP = ("cone_edges", "external_wrench")
    UNSUPPORTED_HOLD = ("cone_edges", "cone", "max_normal_force", "max_pull_force")

    def __init__(self, path):
        d = yaml.safe_load(open(path))
        for k in self.UNSUPPORTED_TOP:
            if k in d:
                raise SystemExit(f"{path}: '{k}' is not modelled by this script")
        self.path = path
        self.gravity = np.array(d.get("gravity", [0.0, 0.0, -9.81]), float)
        self.holds = {}
        for h in d["holds"]:
            for k in self.UNSUPPORTED_HOLD:
                if k in h:
                    raise SystemExit(f"{path}: hold {h['id']}: '{k}' is not modelled by this script")
            n = np.array(h["normal"], float)
            self.holds[h["id"]] = dict(position=np.array(h["position"], float), normal=n / np.linalg.norm(n),
                                       mu=float(h["friction"]))
        self.stances = {s["name"]: s for s in d.get("stances", [])}


class Robot:
    def __init__(self, climb, urdf):
        r = run([climb, "robot", urdf, "--json"])
        if r.returncode != 0:
            raise SystemExit(f"climb robot failed: {r.stderr.strip()[:300]}")
        js = json.loads(r.stdout)
        if js["base"]["type"] != "floating":
            raise SystemExit(f"{urdf}: base {js['base']['type']}: only floating bases are modelled here")
        self.urdf = urdf
        self.mass = float(js["mass"])
        self.joints = [j["name"] for j in js["joints"]]
        self.effort = {j["name"]: (0.0 if j.get("passive") else j.get("effort")) for j in js["joints"]}
        self.passive = {j["name"]: bool(j.get("passive")) for j in js["joints"]}

    def limits(self, T=None):
        """τmax per joint (None: unlimited); T overrides every motor's limit."""
        out = {}
        for jn in self.joints:
            if self.passive[jn]:
                out[jn] = 0.0
            elif T is not None:
                out[jn] = float(T)
            else:
                e = self.effort[jn]
                out[jn] = None if e is None else float(e)
        return out


def kinematics(climb, robot, base, q, gravity):
    cmd = [climb, "kinematics", robot.urdf, "--base=" + ",".join(fmt(x) for x in base),
           "--q=" + ",".join(f"{jn}={fmt(v)}" for jn, v in q.items()),
           "--gravity=" + ",".join(fmt(x) for x in gravity), "--json"]
    r = run(cmd)
    if r.returncode != 0:
        raise RuntimeError(f"climb kinematics failed ({r.returncode}): {r.stderr.strip()[:300]}\n  $ {shlex.join(cmd)}")
    js = json.loads(r.stdout)
    ee = {}
    for e in js["end_effectors"]:
        Jb = np.array(e["base_jacobian"], float)
        Jj = np.array([e["jacobian"][jn] for jn in robot.joints], float).T
        ee[e["link"]] = dict(position=np.array(e["position"], float), J=np.hstack([Jb, Jj]))
    g = np.concatenate([np.array(js["gravity"]["base"], float),
                        np.array([js["gravity"]["joints"][jn] for jn in robot.joints], float)])
    return dict(ee=ee, g=g, mass=float(js["mass"]), com=np.array(js["com"], float), cmd=cmd)


# ----------------------------------------------------------------------------
# the statics LP (HiGHS)
# ----------------------------------------------------------------------------
class Statics:
    NB = 6

    def __init__(self, robot, kin, contacts, limits):
        """contacts: list of (link, normal, mu); limits: {joint: τmax or None}."""
        self.robot = robot
        self.contacts = contacts
        m = len(contacts)
        nv = self.NB + len(robot.joints)
        self.A = np.zeros((nv, 4 * m))  # generalized force of the edge weights: Σ Jᵀ E λ
        for i, (link, n, mu) in enumerate(contacts):
            self.A[:, 4 * i:4 * i + 4] = kin["ee"][link]["J"].T @ pyramid_edges(n, mu)
        self.g = kin["g"].copy()
        self.nl = 4 * m
        self.lim = [(k, limits[jn]) for k, jn in enumerate(robot.joints) if limits[jn] is not None]
        self.phase1_used = 0
        self.phase1_log = []

    def _rows(self, extra_base, nx, tcol):
        """Balance (equalities) and torque rows. tcol(k, T) -> (column, coefficient) of the
        right-hand side variable of |τ_k| ≤ ...; None: the constant T."""
        Ab, gb = self.A[:self.NB], self.g[:self.NB] + (0 if extra_base is None else extra_base)
        A_eq = np.zeros((self.NB, nx))
        A_eq[:, :self.nl] = Ab
        rows, rhs = [], []
        for k, T in self.lim:
            aj, gj = self.A[self.NB + k], self.g[self.NB + k]
            c = tcol(k, T)
            for sgn in (1.0, -1.0):  # sgn·τ = sgn·(gj − aj λ) ≤ rhs
                r = np.zeros(nx)
                r[:self.nl] = -sgn * aj
                b = -sgn * gj
                if c is None:
                    b += T
                else:
                    r[c[0]] = -c[1]
                rows.append(r)
                rhs.append(b)
        return A_eq, gb, rows, rhs

    def minmax(self):
        """min s: |τ_j| ≤ s·τmax_j. -> (linprog status, s or None)"""
        nx = self.nl + 1
        A_eq, b_eq, rows, rhs = self._rows(None, nx, lambda k, T: (nx - 1, T))
        cost = np.zeros(nx)
        cost[-1] = 1.0
        res = hlinprog(cost, A_ub=np.array(rows) if rows else None, b_ub=np.array(rhs) if rows else None,
                       A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * nx)
        return res.status, (float(res.fun) if res.status == 0 else None)

    def j1(self):
        """min Σ |τ_j|/τmax_j under |τ_j| ≤ τmax_j. -> (status, J1 or None)"""
        nt = len(self.lim)
        nx = self.nl + nt
        idx = {k: self.nl + i for i, (k, _) in enumerate(self.lim)}
        A_eq, b_eq, rows, rhs = self._rows(None, nx, lambda k, T: (idx[k], 1.0))
        cost = np.zeros(nx)
        bounds = [(0, None)] * self.nl
        for k, T in self.lim:
            cost[idx[k]] = 1.0 / T if T > 0 else 0.0
            bounds.append((0, T))
        res = hlinprog(cost, A_ub=np.array(rows) if rows else None, b_ub=np.array(rhs) if rows else None,
                       A_eq=A_eq, b_eq=b_eq, bounds=bounds)
        return res.status, (float(res.fun) if res.status == 0 else None)

    def feasible(self, extra_base, torque_limited):
        """Is there λ ≥ 0 with balance (g_base + extra_base) [and |τ| ≤ τmax]? -> status"""
        nx = self.nl
        if torque_limited:
            A_eq, b_eq, rows, rhs = self._rows(extra_base, nx, lambda k, T: None)
        else:
            A_eq = self.A[:self.NB].copy()
            b_eq = self.g[:self.NB] + extra_base
            rows, rhs = [], []
        res = hlinprog(np.zeros(nx), A_ub=np.array(rows) if rows else None, b_ub=np.array(rhs) if rows else None,
                       A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * nx)
        if res.status in (0, 2):
            return res.status
        # HiGHS sometimes ends a pure feasibility problem with model status "Unknown" (seen on
        # flat ground, δ outside the support polygon, every method): decide by phase 1
        # instead, min Σ slack on every row (always feasible; 0 <=> the program is).
        self.phase1_used += 1
        ne, ni = A_eq.shape[0], len(rows)
        Ae = np.hstack([A_eq, np.eye(ne), -np.eye(ne), np.zeros((ne, ni))])
        Ai = np.hstack([np.array(rows).reshape(ni, nx), np.zeros((ni, 2 * ne)), -np.eye(ni)]) if ni else None
        cost = np.concatenate([np.zeros(nx), np.ones(2 * ne + ni)])
        res = hlinprog(cost, A_ub=Ai, b_ub=np.array(rhs) if ni else None, A_eq=Ae, b_eq=b_eq,
                       bounds=[(0, None)] * (nx + 2 * ne + ni))
        if res.status != 0:
            return res.status
        scale = max(1.0, float(np.abs(b_eq).max()), float(np.abs(rhs).max()) if ni else 0.0)
        self.phase1_log.append(float(res.fun))
        return 0 if res.fun <= 1e-9 * scale else 2


# ----------------------------------------------------------------------------
# 1. sweeps
# ----------------------------------------------------------------------------
def point_setup(robot, hs, stance, params, flag_T):
    """-> (base pose, hold positions {id: p}, friction factor, torque limit or None)"""
    base = pose6(stance["base"])
    keys = ["x", "y", "z", "roll", "pitch", "yaw"]
    fac, T = 1.0, flag_T
    hpos = {h: v["position"].copy() for h, v in hs.holds.items()}
    for name, val in params.items():
        if name.startswith("base."):
            base[keys.index(name[5:])] = float(val)
        elif name == "friction":
            fac = float(val)
        elif name == "torque_limit":
            T = float(val)
        elif name.startswith("hold."):
            _, hid, ax = name.split(".")
            hpos[hid]["xyz".index(ax)] = float(val)
        else:
            raise SystemExit(f"sweep parameter {name} is not modelled by this script")
    return base, hpos, fac, T


def run_sweep(args, label, holds_path, stance_name, vary, extra, robot):
    hs = HoldSet(holds_path)
    stance = hs.stances[stance_name]
    flag_T = None
    for e in extra:
        if e.startswith("--torque-limit="):
            flag_T = float(e.split("=", 1)[1])
    jsonl = os.path.join(args.workdir, label + ".jsonl")
    cmd = [args.climb, "sweep", robot.urdf, holds_path, f"--stance={stance_name}"] + \
          [f"--vary={v}" for v in vary] + extra + ["--no-collision", "--objective=torque", f"--jsonl={jsonl}"]
    row = dict(label=label, cmd=cmd, problems=[], errors=[], borderline=[], n=0, compared=0,
               status={}, ratio_rel=[], obj_rel=[], reach=[])
    r = run(cmd)
    if args.verbose:
        print("$ " + shlex.join(cmd))
    if r.returncode != 0:
        row["errors"].append(f"climb sweep exit {r.returncode}: {r.stderr.strip()[:300]}")
        return row
    lines = [json.loads(ln) for ln in open(jsonl) if ln.strip()]
    row["n"] = len(lines)
    for ln in lines:
        row["status"][ln["status"]] = row["status"].get(ln["status"], 0) + 1
    pick = list(range(len(lines)))
    if args.max_points and len(pick) > args.max_points:
        pick = sorted(np.random.default_rng(args.seed).choice(len(lines), args.max_points, replace=False))
    for i in pick:
        ln = lines[i]
        st = ln["status"]
        tag = f"#{ln['index']} {json.dumps(ln['params'])}"
        if st in ("error", "solver_failure"):
            row["problems"].append(f"{tag}: status {st}: {ln.get('message', '')}")
            continue
        if st == "unreachable":
            if ln.get("feasible") or ln.get("min_max_torque_ratio") is not None:
                row["problems"].append(f"{tag}: unreachable but feasible/ratio given")
            continue
        if st not in ("feasible", "infeasible"):
            row["problems"].append(f"{tag}: unknown status {st!r}")
            continue
        if bool(ln["feasible"]) != (st == "feasible"):
            row["problems"].append(f"{tag}: status {st} but feasible={ln['feasible']}")
        base, hpos, fac, T = point_setup(robot, hs, stance, ln["params"], flag_T)
        q = {jn: float(ln["joints"][jn]) for jn in robot.joints}
        kin = kinematics(args.climb, robot, base, q, hs.gravity)
        contacts = []
        res = 0.0
        for link, hid in stance["contacts"].items():
            h = hs.holds[hid]
            res = max(res, float(np.linalg.norm(kin["ee"][link]["position"] - hpos[hid])))
            contacts.append((link, h["normal"], h["mu"] * fac))
        row["reach"].append(res)
        if res > REACH_TOL * (1 + 1e-6):
            row["problems"].append(f"{tag}: a contact point is {res:.3e} m from its hold")
        lp = Statics(robot, kin, contacts, robot.limits(T))
        s_st, s = lp.minmax()
        j_st, j1 = lp.j1()
        if s_st not in (0, 2) or j_st not in (0, 2):
            row["errors"].append(f"{tag}: linprog status {s_st}/{j_st}")
            continue
        row["compared"] += 1
        cr, cf, co = ln.get("min_max_torque_ratio"), bool(ln["feasible"]), ln.get("objective")
        if (cr is None) != (s is None):
            row["problems"].append(f"{tag}: min_max_torque_ratio climb {cr}, HiGHS {s}")
        elif s is not None:
            d = rel(cr, s)
            row["ratio_rel"].append(d)
            if abs(cr - s) > args.tol * max(abs(cr), abs(s)) + 1e-9:
                row["problems"].append(f"{tag}: min_max_torque_ratio climb {cr!r}, HiGHS {s!r} (rel {d:.2e})")
        hf = j_st == 0
        if hf != cf:
            msg = f"{tag}: verdict climb {'feasible' if cf else 'infeasible'}, HiGHS {'feasible' if hf else 'infeasible'} (ratio climb {cr}, HiGHS {s})"
            if s is not None and abs(s - 1.0) < 1e-6:
                row["borderline"].append(msg)
            else:
                row["problems"].append(msg)
        elif hf:
            if co is None:
                row["problems"].append(f"{tag}: feasible but objective null")
            else:
                d = rel(co, j1)
                row["obj_rel"].append(d)
                if abs(co - j1) > args.tol * max(abs(co), abs(j1)) + 1e-9:
                    row["problems"].append(f"{tag}: objective (J1) climb {co!r}, HiGHS {j1!r} (rel {d:.2e})")
        if s is not None and (s <= 1 + 1e-9) != hf and abs(s - 1) > 1e-6:
            row["problems"].append(f"{tag}: HiGHS ratio {s} vs HiGHS J1 verdict {hf} (internal)")
        row.setdefault("verdicts", []).append((cf, hf))
    return row


# ----------------------------------------------------------------------------
# 2. regions: polygon helpers
# ----------------------------------------------------------------------------
def shoelace(P):
    P = np.asarray(P, float)
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def ccw(P):
    P = np.asarray(P, float)
    return P if shoelace(P) >= 0 else P[::-1].copy()


def edges(P):
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        if np.linalg.norm(b - a) > 1e-15:
            yield a, b


def convex_defect(P):
    """Largest inward turn (≥ 0 means convex up to that much): -min cross of consecutive unit edges."""
    E = [(b - a) / np.linalg.norm(b - a) for a, b in edges(P)]
    worst = 0.0
    for i in range(len(E)):
        e1, e2 = E[i], E[(i + 1) % len(E)]
        worst = max(worst, -(e1[0] * e2[1] - e1[1] * e2[0]))
    return worst


def seg_dist(p, a, b):
    ab = b - a
    t = max(0.0, min(1.0, float((p - a) @ ab / (ab @ ab))))
    return float(np.linalg.norm(p - (a + t * ab)))


def signed_dist(P, p):
    """Convex CCW polygon P: > 0 inside (distance to the boundary), < 0 outside (minus the
    Euclidean distance to the polygon)."""
    inward = min(((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / np.linalg.norm(b - a)
                 for a, b in edges(P))
    if inward >= 0:
        return inward
    return -min(seg_dist(p, a, b) for a, b in edges(P))


def convex_hull(P):
    P = sorted(map(tuple, np.asarray(P, float)))
    if len(P) <= 2:
        return np.array(P)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lo, up = [], []
    for p in P:
        while len(lo) >= 2 and cross(lo[-2], lo[-1], p) <= 0:
            lo.pop()
        lo.append(p)
    for p in reversed(P):
        while len(up) >= 2 and cross(up[-2], up[-1], p) <= 0:
            up.pop()
        up.append(p)
    return np.array(lo[:-1] + up[:-1])


def probes(P, inward):
    """Vertices and edge midpoints of convex CCW P moved PROBE along the bisector / normal,
    inward (True) or outward."""
    out = []
    c = P.mean(axis=0)
    for a, b in edges(P):
        e = (b - a) / np.linalg.norm(b - a)
        nin = np.array([-e[1], e[0]])  # inward normal of a CCW polygon
        out.append(0.5 * (a + b) + (PROBE if inward else -PROBE) * nin)
    for v in P:
        d = (c - v) / max(np.linalg.norm(c - v), 1e-15)
        # along the direction to the centroid: inward by at least PROBE·sin(half-angle);
        # 2·PROBE keeps it clear of the 1e-6 band for any vertex angle here
        out.append(v + (2 * PROBE if inward else -2 * PROBE) * d)
    return out


def run_region(args, label, holds_path, stance_name, robot):
    hs = HoldSet(holds_path)
    stance = hs.stances[stance_name]
    row = dict(label=label, problems=[], errors=[], info=[], parts={})
    cmd = [args.climb, "region", robot.urdf, holds_path, f"--stance={stance_name}", "--json"]
    row["cmd"] = cmd
    r = run(cmd)
    if args.verbose:
        print("$ " + shlex.join(cmd))
    if r.returncode != 0:
        row["errors"].append(f"climb region exit {r.returncode}: {r.stderr.strip()[:300]}")
        return row
    js = json.loads(r.stdout)
    # the configuration climb uses: `climb check` reports the stance's joints and base
    ccmd = [args.climb, "check", robot.urdf, holds_path, f"--stance={stance_name}", "--json", "--no-collision"]
    c = run(ccmd)
    if c.returncode not in (0, 1):
        row["errors"].append(f"climb check exit {c.returncode}: {c.stderr.strip()[:300]}")
        return row
    cj = json.loads(c.stdout)
    q = {jn: float(cj["joints"][jn]) for jn in robot.joints}
    for jn, v in (stance.get("joints") or {}).items():
        if abs(q[jn] - float(v)) > 1e-12:
            row["info"].append(f"joint {jn}: climb check {q[jn]!r}, stance {v!r}")
    base = pose6(cj["base"]) if cj.get("base") is not None else pose6(stance["base"])
    kin = kinematics(args.climb, robot, base, q, hs.gravity)
    m, gv = kin["mass"], hs.gravity
    if abs(m - robot.mass) > 1e-12 * m:
        row["problems"].append(f"mass: kinematics {m}, robot {robot.mass}")
    origin = np.array(js["origin"], float)
    U = np.array(js["axes"], float)
    if np.abs(origin - kin["com"]).max() > 1e-9:
        row["problems"].append(f"origin {origin.tolist()} != kinematics CoM {kin['com'].tolist()}")
    gh = gv / np.linalg.norm(gv)
    ax_err = max(abs(U[0] @ U[1]), abs(np.linalg.norm(U[0]) - 1), abs(np.linalg.norm(U[1]) - 1),
                 abs(U[0] @ gh), abs(U[1] @ gh))
    if ax_err > 1e-12:
        row["problems"].append(f"axes not orthonormal or not ⊥ gravity (err {ax_err:.2e})")
    # the gravity convention the shift relies on: g_base = [−m g; −(c − p_base) × m g]
    W = m * gv
    g_expect = np.concatenate([-W, -np.cross(kin["com"] - np.array(base[:3]), W)])
    gerr = float(np.abs(kin["g"][:6] - g_expect).max())
    row["g_base_err"] = gerr
    if gerr > 1e-9 * max(1.0, np.linalg.norm(W)):
        row["problems"].append(f"g_base {kin['g'][:6].tolist()} != [−mg; −(c−p)×mg] {g_expect.tolist()}")
    contacts, pts = [], []
    for link, hid in stance["contacts"].items():
        h = hs.holds[hid]
        contacts.append((link, h["normal"], h["mu"]))
        p = kin["ee"][link]["position"]
        pts.append(p)
        if np.linalg.norm(p - h["position"]) > REACH_TOL:
            row["problems"].append(f"contact {link} is {np.linalg.norm(p - h['position']):.2e} m from {hid}")
    lp = Statics(robot, kin, contacts, robot.limits(None))
    flat = all(abs(abs(h["normal"] @ gh) - 1) < 1e-12 and h["normal"] @ gh < 0
               for h in (hs.holds[hid] for hid in stance["contacts"].values()))

    for part, tl in (("torque_limited", True), ("friction_only", False)):
        pr = dict(n_in=0, n_out=0, n_between=0, feas_between=0, fails=[], probes_in=0, probes_out=0)
        row["parts"][part] = pr
        R = js.get(part) or {}
        pr["status"] = R.get("status")
        if R.get("status") != "found" or not R.get("bounded", True):
            row["problems"].append(f"{part}: status {R.get('status')}, bounded {R.get('bounded')} (not checked)")
            continue
        inner, outer = ccw(R["vertices"]), ccw(R["outer"])
        pr.update(area=R.get("area"), outer_area=R.get("outer_area"), margin=R.get("margin"),
                  nv_in=len(inner), nv_out=len(outer))
        for nm, P, key in (("inner", inner, "area"), ("outer", outer, "outer_area")):
            d = convex_defect(P)
            if d > 1e-9:
                row["problems"].append(f"{part}: {nm} polygon not convex (inward turn {d:.2e})")
            if R.get(key) is not None and abs(shoelace(P) - R[key]) > 1e-9 * max(1.0, abs(R[key])):
                row["problems"].append(f"{part}: {key} {R[key]} != shoelace {shoelace(P)}")
        worst = min(signed_dist(outer, v) for v in inner)
        if worst < -1e-9:
            row["problems"].append(f"{part}: inner polygon leaves the outer one by {-worst:.2e} m")
        # margin: distance from δ = 0 (the stance's own CoM) to the inner polygon's boundary
        pr["margin_mine"] = signed_dist(inner, np.zeros(2))

        def feas(ab):
            delta = ab[0] * U[0] + ab[1] * U[1]
            extra = np.concatenate([np.zeros(3), -np.cross(delta, W)])
            st = lp.feasible(extra, tl)
            if st not in (0, 2):
                raise RuntimeError(f"{label}/{part}: linprog status {st} at δ = {ab}")
            return st == 0

        lo, hi = outer.min(axis=0), outer.max(axis=0)
        pad = 0.1137 * (hi - lo)  # not a round fraction: keeps grid lines off the polygons' edges
        A = np.linspace(lo[0] - pad[0], hi[0] + pad[0], args.grid)
        B = np.linspace(lo[1] - pad[1], hi[1] + pad[1], args.grid)
        pts_grid = [np.array([a, b]) for a in A for b in B] + [np.zeros(2)]
        for p in pts_grid:
            di, do = signed_dist(inner, p), signed_dist(outer, p)
            if di > REGION_TOL:
                pr["n_in"] += 1
                if not feas(p):
                    pr["fails"].append(f"grid δ(a,b) = {p.tolist()} is {di:.3e} m inside the inner polygon: HiGHS infeasible")
            elif do < -REGION_TOL:
                pr["n_out"] += 1
                if feas(p):
                    pr["fails"].append(f"grid δ(a,b) = {p.tolist()} is {-do:.3e} m outside the outer polygon: HiGHS feasible")
            else:
                pr["n_between"] += 1
                pr["feas_between"] += feas(p)
        for p in probes(inner, True):
            if signed_dist(inner, p) > REGION_TOL:
                pr["probes_in"] += 1
                if not feas(p):
                    pr["fails"].append(f"probe δ = {p.tolist()} ({signed_dist(inner, p):.2e} m inside inner): HiGHS infeasible")
        for p in probes(outer, False):
            if signed_dist(outer, p) < -REGION_TOL:
                pr["probes_out"] += 1
                if feas(p):
                    pr["fails"].append(f"probe δ = {p.tolist()} ({-signed_dist(outer, p):.2e} m outside outer): HiGHS feasible")
        row["problems"] += [f"{part}: {f}" for f in pr["fails"]]
        pr["phase1"] = lp.phase1_used
        pr["phase1_min"] = min(lp.phase1_log, default=None)
        lp.phase1_used, lp.phase1_log = 0, []
        # on flat ground, the friction-only region is the contact points' convex hull
        if part == "friction_only" and flat:
            P2 = np.array([[(p - origin) @ U[0], (p - origin) @ U[1]] for p in pts])
            H = ccw(convex_hull(P2))
            h_out = min(signed_dist(outer, v) for v in H)
            i_out = min(signed_dist(H, v) for v in inner)
            haus = max(max(abs(signed_dist(H, v)) for v in inner), max(abs(signed_dist(inner, v)) for v in H))
            pr.update(hull_area=shoelace(H), hull_in_outer=h_out, inner_in_hull=i_out, hull_hausdorff=haus)
            if h_out < -1e-6:
                row["problems"].append(f"{part}: a hull vertex is {-h_out:.2e} m outside the outer polygon")
            if i_out < -1e-6:
                row["problems"].append(f"{part}: an inner vertex is {-i_out:.2e} m outside the contact hull")
    return row


# ----------------------------------------------------------------------------
def fexp(x, w=8):
    return "-".rjust(w) if x is None else f"{x:{w}.1e}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--climb", default=os.path.join(REPO, "target", "release", "climb"))
    ap.add_argument("--tol", type=float, default=1e-6, help="relative tolerance on ratios and objectives")
    ap.add_argument("--max-points", type=int, default=0, help="compare a random sample of this many points per sweep (0: all)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--grid", type=int, default=25, help="region grid points per axis")
    ap.add_argument("--only", default=None, help="comma-separated labels (" + ",".join(
        [s[0] for s in SWEEPS] + [r[0] for r in REGIONS]) + ")")
    ap.add_argument("--workdir", default=None)
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    if not os.path.isfile(args.climb):
        print(f"climb binary not found: {args.climb}", file=sys.stderr)
        return 2
    args.workdir = args.workdir or tempfile.mkdtemp(prefix="climb_sweep_region_")
    os.makedirs(args.workdir, exist_ok=True)
    only = set(args.only.split(",")) if args.only else None
    robot = Robot(args.climb, LEMUR)

    nerr = 0
    srows = []
    for label, hp, st, vary, extra in SWEEPS:
        if only and label not in only:
            continue
        try:
            srows.append(run_sweep(args, label, hp, st, vary, extra, robot))
        except RuntimeError as e:
            srows.append(dict(label=label, errors=[str(e)], problems=[], borderline=[], n=0, compared=0,
                              status={}, ratio_rel=[], obj_rel=[], reach=[], cmd=[]))
    rrows = []
    for label, hp, st in REGIONS:
        if only and label not in only:
            continue
        try:
            rrows.append(run_region(args, label, hp, st, robot))
        except RuntimeError as e:
            rrows.append(dict(label=label, errors=[str(e)], problems=[], info=[], parts={},
                              cmd=[args.climb, "region", LEMUR, hp, f"--stance={st}", "--json"]))

    nbad = 0
    if srows:
        hdr = (f"{'sweep':16} {'pts':>4} {'feas':>4} {'inf':>4} {'unr':>4} {'other':>5} {'cmp':>4} {'verdict':>8} "
               f"{'max d_ratio':>11} {'max d_obj':>9} {'max reach':>9} {'ok':>4}")
        print(hdr)
        print("-" * len(hdr))
        for r in srows:
            s = r["status"]
            other = sum(v for k, v in s.items() if k not in ("feasible", "infeasible", "unreachable"))
            v = r.get("verdicts", [])
            agree = sum(1 for a, b in v if a == b)
            ok = "ERR" if r["errors"] else ("FAIL" if r["problems"] else "ok")
            print(f"{r['label']:16} {r['n']:4d} {s.get('feasible', 0):4d} {s.get('infeasible', 0):4d} "
                  f"{s.get('unreachable', 0):4d} {other:5d} {r['compared']:4d} {f'{agree}/{len(v)}':>8} "
                  f"{fexp(max(r['ratio_rel'], default=None), 11)} {fexp(max(r['obj_rel'], default=None), 9)} "
                  f"{fexp(max(r['reach'], default=None), 9)} {ok:>4}")
            for p in r["errors"] + r["problems"]:
                print(f"     ! {p}")
            for p in r["borderline"]:
                print(f"     ~ (borderline, ratio within 1e-6 of 1) {p}")
            if r["errors"] or r["problems"] or args.verbose:
                print("     $ " + shlex.join(r["cmd"]))
            nerr += bool(r["errors"])
            nbad += bool(r["errors"] or r["problems"])
        print()
    if rrows:
        hdr = (f"{'region':12} {'part':15} {'nv':>7} {'area':>9} {'outer':>9} {'margin':>8} {'d_margin':>8} "
               f"{'in':>4} {'out':>4} {'betw':>5} {'p_in':>4} {'p_out':>5} {'fails':>5}")
        print(hdr)
        print("-" * len(hdr))
        for r in rrows:
            for part, pr in r["parts"].items():
                if "area" not in pr:
                    print(f"{r['label']:12} {part:15} status {pr.get('status')}")
                    continue
                dm = None if pr["margin"] is None else abs(pr["margin"] - pr["margin_mine"])
                print(f"{r['label']:12} {part:15} {pr['nv_in']:3d}/{pr['nv_out']:<3d} {pr['area']:9.5f} "
                      f"{pr['outer_area']:9.5f} {pr['margin']:8.5f} {fexp(dm)} {pr['n_in']:4d} {pr['n_out']:4d} "
                      f"{pr['n_between']:5d} {pr['probes_in']:4d} {pr['probes_out']:5d} {len(pr['fails']):5d}")
                if "hull_area" in pr:
                    print(f"     flat ground: contact hull area {pr['hull_area']:.6f} (inner {pr['area']:.6f}, "
                          f"outer {pr['outer_area']:.6f}); hull vertices in outer by ≥ {pr['hull_in_outer']:.2e} m, "
                          f"inner vertices in hull by ≥ {pr['inner_in_hull']:.2e} m, Hausdorff(inner, hull) "
                          f"{pr['hull_hausdorff']:.2e} m")
            for part, pr in r["parts"].items():
                if pr.get("phase1"):
                    print(f"     ~ {part}: HiGHS ended {pr['phase1']} feasibility LP(s) with status Unknown: decided "
                          f"by phase 1 (min Σ slack; smallest slack found {pr['phase1_min']:.3g})")
            if "g_base_err" in r:
                print(f"     g_base vs [−mg; −(c−p)×mg]: max diff {r['g_base_err']:.1e}")
            for p in r["errors"] + r["problems"]:
                print(f"     ! {p}")
            for p in r["info"]:
                print(f"     ~ {p}")
            if r["errors"] or r["problems"] or args.verbose:
                print("     $ " + shlex.join(r["cmd"]))
            nerr += bool(r["errors"])
            nbad += bool(r["errors"] or r["problems"])
        print()

    npts = sum(r["n"] for r in srows)
    ncmp = sum(r["compared"] for r in srows)
    nv = sum(len(r.get("verdicts", [])) for r in srows)
    nagree = sum(sum(1 for a, b in r.get("verdicts", []) if a == b) for r in srows)
    nfe = sum(sum(1 for a, _ in r.get("verdicts", []) if a) for r in srows)
    mr = max((x for r in srows for x in r["ratio_rel"]), default=None)
    mo = max((x for r in srows for x in r["obj_rel"]), default=None)
    ngrid = sum(pr["n_in"] + pr["n_out"] for r in rrows for pr in r["parts"].values() if "n_in" in pr)
    nprobe = sum(pr["probes_in"] + pr["probes_out"] for r in rrows for pr in r["parts"].values() if "n_in" in pr)
    nfail = sum(len(pr["fails"]) for r in rrows for pr in r["parts"].values() if "fails" in pr)
    print(f"sweeps: {len(srows)}, {npts} points, {ncmp} compared with HiGHS ({nfe} feasible, {ncmp - nfe} "
          f"infeasible by climb); verdicts agree {nagree}/{nv}; max rel diff min_max_torque_ratio "
          f"{fexp(mr, 0)}, objective (J1) {fexp(mo, 0)}; "
          f"{sum(len(r['borderline']) for r in srows)} borderline")
    print(f"regions: {len(rrows)} stances x 2 regions, {ngrid} judged grid points + {nprobe} boundary probes, "
          f"{nfail} disagreements")
    print(f"files: {args.workdir}")
    print("RESULT:", "PASS" if nbad == 0 else f"FAIL ({nbad} sweep(s)/region(s) disagree or failed)")
    if nerr:
        return 2
    return 1 if nbad else 0


if __name__ == "__main__":
    sys.exit(main())
