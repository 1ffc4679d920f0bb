#!/usr/bin/env python3
"""Design check for robots/lemur.urdf and robots/free_flyer.urdf.

Loads both URDFs with pinocchio, prints their masses, solves the paper's static force program
(Miller/Bretl/Rock CFC paper, eqs. 1-4, generalised as in shared/docs/conventions.md) with
scipy.optimize.linprog for a few stances, prints them, and writes the hold sets
holds/lemur_wall.yaml, holds/chimney.yaml and holds/flat.yaml.

  pip install pin scipy numpy
  python3 scripts/design/check_designs.py          (from anywhere; paths are repo-relative)

Program (static check, w_des = 0), unknowns: cone-edge coefficients lam >= 0, joint torques tau:
  f_i = E_i lam_i                                   (friction pyramid, conventions.md)
  base rows:  sum_i [f_i ; (p_i - p_base) x f_i] = g_base      (world axes, moment about the
              base origin; g_base = [-m g_vec ; -(c - p_base) x m g_vec], i.e. +m*9.81 upward)
  joint rows: tau = g_joints - sum_i J_joints,i^T f_i
  J1 LP:      min sum_j |tau_j|/tau_max_j  s.t. |tau_j| <= tau_max_j
  min-max LP: min t  s.t. |tau_j| <= t tau_max_j   (limits lifted) -> min_max_torque_ratio
Planar base (free-flyer): base rows (fx, fy, mz), 2-D contact forces, 2-edge cones.
Joint rows use pinocchio's generalized gravity and LOCAL_WORLD_ALIGNED frame Jacobians; the
base rows are built directly in world axes and cross-checked against pinocchio's.
"""
import math
import os
import sys

import numpy as np
import pinocchio as pin
from scipy.optimize import least_squares, linprog

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
LEMUR = os.path.join(ROOT, "robots", "lemur.urdf")
FREE_FLYER = os.path.join(ROOT, "robots", "free_flyer.urdf")
G0 = 9.81


# ----------------------------------------------------------------------------- helpers
def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll) (URDF / conventions.md)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch),
                              math.sin(pitch), math.cos(yaw), math.sin(yaw))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def pyramid(n, mu, k=4):
    """Edge rays n + mu (cos th t1 + sin th t2), th = 2 pi j / k (conventions.md)."""
    n = unit(n)
    a = np.array([1.0, 0, 0]) if abs(n[0]) <= 0.9 else np.array([0, 1.0, 0])
    t1 = unit(a - a.dot(n) * n)
    t2 = np.cross(n, t1)
    return np.array([n + mu * (math.cos(2 * math.pi * j / k) * t1 +
                               math.sin(2 * math.pi * j / k) * t2) for j in range(k)]).T


def planar_cone(n, mu):
    """2-edge in-plane cone: n rotated by +-atan(mu) about z."""
    n = unit(n)[:2]
    a = math.atan(mu)
    rot = lambda t: np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return np.column_stack([rot(a) @ n, rot(-a) @ n])


class Robot:
    def __init__(self, path, planar=False):
        self.planar = planar
        if planar:
            self.model = pin.buildModelFromUrdf(path)          # world -> base_planar (Planar)
        else:
            self.model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        m = self.model
        self.mass = sum(i.mass for i in m.inertias)
        self.joints = [n for n in m.names[1:] if n not in ("root_joint", "base_planar")]
        self.jid = {n: m.getJointId(n) for n in self.joints}
        self.nb = 3 if planar else 6                          # base velocity coordinates
        self.tau_max = np.array([m.effortLimit[m.joints[self.jid[n]].idx_v] for n in self.joints])
        self.lower = np.array([m.lowerPositionLimit[m.joints[self.jid[n]].idx_q] for n in self.joints])
        self.upper = np.array([m.upperPositionLimit[m.joints[self.jid[n]].idx_q] for n in self.joints])

    def q_of(self, base, joints):
        """base: [x, y, z, roll, pitch, yaw]; joints: {name: angle}."""
        m = self.model
        q = pin.neutral(m)
        if self.planar:
            assert abs(base[2]) < 1e-12 and abs(base[3]) < 1e-12 and abs(base[4]) < 1e-12
            q[:4] = [base[0], base[1], math.cos(base[5]), math.sin(base[5])]
        else:
            q[:3] = base[:3]
            q[3:7] = pin.Quaternion(rpy_matrix(*base[3:])).coeffs()   # x, y, z, w
        for n, v in joints.items():
            q[m.joints[self.jid[n]].idx_q] = v
        return q

    def frame_pos(self, q, link):
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.model.getFrameId(link)].translation.copy()

    def ik(self, base, link, target, names, guess, signs=None):
        """Joint angles of `names` putting `link`'s origin on `target` (numerical, bounded
        least squares). signs: optional {joint: +1/-1} restricting a joint to one side of 0
        (picks the IK branch: elbow in/out, finger tilted in/out)."""
        lo = np.array([self.lower[self.joints.index(n)] for n in names])
        hi = np.array([self.upper[self.joints.index(n)] for n in names])
        for i, n in enumerate(names):
            if signs and n in signs:
                if signs[n] > 0:
                    lo[i] = 0.0
                else:
                    hi[i] = 0.0

        def res(x):
            return self.frame_pos(self.q_of(base, dict(zip(names, x))), link) - target
        sol = least_squares(res, np.clip(guess, lo + 1e-6, hi - 1e-6), bounds=(lo, hi),
                            xtol=1e-15, ftol=1e-15, gtol=1e-15)
        err = np.linalg.norm(res(sol.x))
        if err > 1e-9:
            raise RuntimeError(f"IK failed for {link} -> {target}: residual {err:.2e} m")
        return dict(zip(names, sol.x))

    def statics(self, base, joints, contacts, gravity):
        """Matrices of the static program.  contacts: list of (link, position, cone edges E)."""
        m, d = self.model, self.data
        q = self.q_of(base, joints)
        m.gravity.linear = np.asarray(gravity, float)
        gvec = np.asarray(gravity, float)
        pin.computeJointJacobians(m, d, q)
        pin.framesForwardKinematics(m, d, q)
        g_full = pin.computeGeneralizedGravity(m, d, q)
        c = pin.centerOfMass(m, d, q)
        pb = np.array(base[:3], float)
        vcols = [m.joints[self.jid[n]].idx_v for n in self.joints]
        g_j = g_full[vcols]
        # base rows in world axes: force, then moment about the base origin
        Fg = self.mass * gvec
        g_b = np.concatenate([-Fg, -np.cross(c - pb, Fg)])
        # cross-check with pinocchio's base rows (free flyer: local frame; planar: local x,y + z)
        R = rpy_matrix(*base[3:])
        if self.planar:
            exp = np.concatenate([R.T @ g_b[:3], R.T @ g_b[3:]])[[0, 1, 5]]
        else:
            exp = np.concatenate([R.T @ g_b[:3], R.T @ g_b[3:]])
        assert np.allclose(g_full[:self.nb], exp, atol=1e-9), (g_full[:self.nb], exp)
        rows = [0, 1, 5] if self.planar else list(range(6))
        g_b = g_b[rows]
        blocks_b, blocks_j, pos = [], [], []
        for link, p_hold, E in contacts:
            fid = m.getFrameId(link)
            p = d.oMf[fid].translation.copy()
            assert np.linalg.norm(p - p_hold) < 1e-6, f"{link} is {np.linalg.norm(p - p_hold):.2e} m off its hold"
            J = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
            Jj = J[:, vcols]
            if self.planar:
                E3 = np.vstack([E, np.zeros((1, E.shape[1]))])
            else:
                E3 = E
            r = p - pb
            Bf = np.vstack([E3, np.cross(r, E3.T).T])[rows]      # base rows of J^T f, per edge
            blocks_b.append(Bf)
            blocks_j.append(Jj.T @ E3)
            pos.append(p)
        return dict(A_b=np.hstack(blocks_b), g_b=g_b, A_j=np.hstack(blocks_j), g_j=g_j,
                    E=[b for _, _, b in contacts], pos=pos, com=c, q=q)

    def solve(self, S, limits=True, minmax=False):
        """Paper's J1 LP (minmax=False) or the min-max torque-ratio LP (minmax=True).
        Variables: lam (ne), tau (nj), s (nj) [, t]."""
        ne, nj = S["A_b"].shape[1], len(self.joints)
        tm = self.tau_max
        nvar = ne + 2 * nj + (1 if minmax else 0)
        Aeq = np.zeros((S["A_b"].shape[0] + nj, nvar))
        beq = np.concatenate([S["g_b"], S["g_j"]])
        Aeq[:S["A_b"].shape[0], :ne] = S["A_b"]
        Aeq[S["A_b"].shape[0]:, :ne] = S["A_j"]               # tau + J^T f = g_joints
        Aeq[S["A_b"].shape[0]:, ne:ne + nj] = np.eye(nj)
        Aub, bub = [], []
        for j in range(nj):                                     # s_j >= |tau_j|
            for sg in (1, -1):
                r = np.zeros(nvar); r[ne + j] = sg; r[ne + nj + j] = -1
                Aub.append(r); bub.append(0)
            if minmax:                                          # s_j <= t tau_max_j
                r = np.zeros(nvar); r[ne + nj + j] = 1; r[-1] = -tm[j]
                Aub.append(r); bub.append(0)
        cost = np.zeros(nvar)
        if minmax:
            cost[-1] = 1
            cost[ne + nj:ne + 2 * nj] = 1e-6 / tm               # tie-break: small J1
        else:
            cost[ne + nj:ne + 2 * nj] = 1 / tm
        bounds = [(0, None)] * ne
        bounds += [((-t, t) if limits and not minmax else (None, None)) for t in tm]
        bounds += [(0, None)] * nj + ([(0, None)] if minmax else [])
        res = linprog(cost, A_ub=np.array(Aub), b_ub=bub, A_eq=Aeq, b_eq=beq,
                      bounds=bounds, method="highs")
        if res.status != 0:
            return None
        x = res.x
        lam, tau = x[:ne], x[ne:ne + nj]
        forces, k = [], 0
        for E in S["E"]:
            forces.append(E @ lam[k:k + E.shape[1]]); k += E.shape[1]
        return dict(objective=float(cost[ne + nj:ne + 2 * nj] @ x[ne + nj:ne + 2 * nj]) if not minmax
                    else float(np.sum(np.abs(tau) / tm)),
                    tau=tau, forces=forces, ratio=float(np.max(np.abs(tau) / tm)))


# ----------------------------------------------------------------------------- stances
HALF_PI = 1.5707963268            # pi/2 as written to the YAML files (10 decimals)
LIMBS = {"fl": 45, "fr": -45, "rl": 135, "rr": -135}
LEMUR_MU = 0.9                    # rubber finger tip on rock: 0.8-1.0 is typical; 0.9 chosen

# Lemur on a vertical wall. The wall is the plane x = 0, free space at x > 0; gravity -z.
# Chassis pose [0.07, 0, 0.5, pi/2, 0, pi/2]: chassis z = world +x (away from the wall), chassis
# x (front) = world +y (horizontal), chassis y (left) = world +z (up); the chassis plane is 0.07 m
# from the wall (0.045 m clearance under the 0.05 m thick disc). So fl / rl reach UP (+y / -y side),
# fr / rr reach DOWN. (The front-up pose would be pitch = -pi/2, a gimbal-lock rpy; avoided.)
# Holds are features on the wall with tilted normals: a flat wall with every normal = +x can
# never be climbed (sum of normal forces must be 0 -> all forces 0), whatever the torques.
WALL_BASE = [0.07, 0.0, 0.5, HALF_PI, 0.0, HALF_PI]
JUG = [-0.28, 0.0, 0.96]          # incut jug: faces up, 16.3 deg into the wall (exact unit vector)
LEDGE = [0.8, 0.0, 0.6]           # foot ledge: faces out of the wall, 36.9 deg above horizontal
WALL_HOLDS = {                    # id: (position, normal); tips sit exactly on the wall plane
    "fl_jug": ([0.0, 0.30, 0.82], JUG),
    "rl_jug": ([0.0, -0.32, 0.80], JUG),
    "fr_ledge": ([0.0, 0.33, 0.17], LEDGE),
    "rr_ledge": ([0.0, -0.30, 0.19], LEDGE),
    # far holds, 15 deg above / below horizontal at 0.53 m from the chassis centre (reach 0.55 m)
    "fl_far": ([0.0, 0.512, 0.637], JUG),
    "rl_far": ([0.0, -0.512, 0.637], JUG),
    "fr_far": ([0.0, 0.512, 0.363], LEDGE),
    "rr_far": ([0.0, -0.512, 0.363], LEDGE),
}
# IK branch per limb: elbow sign (knees bulge up for the upper limbs, down for the lower ones)
# and wrist sign (+1 = finger tilted inward, under the body; -1 = outward).
WALL_STANCES = [
    ("feasible", {"fl": "fl_jug", "rl": "rl_jug", "fr": "fr_ledge", "rr": "rr_ledge"},
     {"fl": (-1, 1), "rl": (1, 1), "fr": (1, 1), "rr": (-1, 1)}, {}),
    ("overloaded", {"fl": "fl_far", "rl": "rl_far", "fr": "fr_far", "rr": "rr_far"},
     {"fl": (-1, -1), "rl": (1, -1), "fr": (1, -1), "rr": (-1, -1)}, {}),
    # rr lifted off the wall (finger turned out, tip 0.041 m clear); it holds its own weight
    ("three_limbs", {"fl": "fl_jug", "rl": "rl_jug", "fr": "fr_ledge"},
     {"fl": (-1, 1), "rl": (1, 1), "fr": (1, 1)},
     {"rr_shoulder": 0.0, "rr_elbow": 0.0, "rr_wrist": -1.2}),
]

# Lemur standing on flat ground (z = 0, normal +z), chassis plane 0.07 m up, tips at 0.45 m.
FLAT_BASE = [0.0, 0.0, 0.07, 0.0, 0.0, 0.0]
FLAT_MU = 0.8
FLAT_HOLDS = {f"g_{L}": ([round(0.45 * math.cos(math.radians(d)), 4),
                          round(0.45 * math.sin(math.radians(d)), 4), 0.0], [0.0, 0.0, 1.0])
              for L, d in LIMBS.items()}
FLAT_STANCES = [("stand", {L: f"g_{L}" for L in LIMBS},
                 {L: (1 if d > 0 else -1, 1) for L, d in LIMBS.items()}, {})]

# Free-Flyer chimney: walls x = -d and x = +d (hold = wheel centre seated in a 90 deg V hold,
# d = 0.65 m for the wheel centres), normals horizontal into the chimney, mu = 1 (45 deg).
# Gravity is the pull of a 2.0 kg hanging weight, F = 2.0 * 9.81 = 19.62 N along -y, written as
# a uniform field on the 12.0 kg robot: g_eff = 19.62 / 12.0 = 1.635 m/s^2.
HANGING_MASS = 2.0
CHIMNEY_BASE = [0.0, 0.0, 0.0, 0.0, 0.0, HALF_PI]     # front = world +y (up the chimney)
CHIMNEY_HOLDS = {"left_wall": ([-0.65, -0.15, 0.0], [1.0, 0.0, 0.0]),
                 "right_wall": ([0.65, -0.15, 0.0], [-1.0, 0.0, 0.0])}
CHIMNEY_MU = 1.0


def r8(x):
    return float(f"{x:.8f}")


def lemur_stance(rob, base, holds, mu, contacts, branch, extra, gravity):
    joints = dict(extra)
    cts = []
    for L, hid in contacts.items():
        p, n = holds[hid]
        el, wr = branch[L]
        names = [f"{L}_shoulder", f"{L}_elbow", f"{L}_wrist"]
        sol = rob.ik(base, f"{L}_finger", np.array(p, float), names, [0.0, 0.5 * el, 0.3 * wr],
                     {names[1]: el, names[2]: wr})
        joints.update({k: r8(v) for k, v in sol.items()})
        cts.append((f"{L}_finger", np.array(p, float), pyramid(n, mu)))
    for n in rob.joints:
        joints.setdefault(n, 0.0)
    return joints, rob.statics(base, joints, cts, gravity), cts


def ff_stance(rob, base, holds, mu, contacts, branch, gravity):
    joints, cts = {}, []
    for A, hid in contacts.items():
        p, n = holds[hid]
        names = [f"{A}_shoulder", f"{A}_elbow"]
        sol = rob.ik(base, f"{A}_wheel", np.array(p, float), names, [0.0, 0.5 * branch[A]],
                     {names[1]: branch[A]})
        joints.update({k: r8(v) for k, v in sol.items()})
        cts.append((f"{A}_wheel", np.array(p, float), planar_cone(n, mu)))
    return joints, rob.statics(base, joints, cts, gravity), cts


def friction_usage(f, n, mu):
    """max over the pyramid's two tangent directions of (|f.t1|+|f.t2|)/(mu f.n) (1 = on edge)."""
    n = unit(n)[:len(f)]
    fn = f @ n
    ft = f - fn * n
    if len(f) == 3:
        a = np.array([1.0, 0, 0]) if abs(n[0]) <= 0.9 else np.array([0, 1.0, 0])
        t1 = unit(a - a.dot(n) * n); t2 = np.cross(n, t1)
        return (abs(f @ t1) + abs(f @ t2)) / (mu * fn) if fn > 1e-12 else float("inf")
    return np.linalg.norm(ft) / (mu * fn) if fn > 1e-12 else float("inf")


def run_and_print(rob, name, joints, S, cts, holds_by_link, normals_by_link, mu):
    a = rob.solve(S, minmax=True)                  # limits lifted
    b = rob.solve(S, limits=True)                  # the paper's J1 LP with |tau| <= tau_max
    print(f"\n  stance '{name}':  com = {np.round(S['com'], 4).tolist()}")
    print(f"    min_max_torque_ratio = {a['ratio']:.4f}   (max |tau| needed = "
          f"{a['ratio'] * rob.tau_max.max():.3f} N*m vs limit {rob.tau_max.max():g})")
    if b is None:
        print("    J1 LP with torque limits: INFEASIBLE")
    else:
        print(f"    J1 LP: FEASIBLE, J1 = sum|tau|/tau_max = {b['objective']:.4f}, "
              f"max |tau|/tau_max at the J1 optimum = {b['ratio']:.4f}")
    print("    joint           angle [rad]   tau(min-max) [N*m]   tau(J1) [N*m]")
    for j, n in enumerate(rob.joints):
        tj = "       -" if b is None else f"{b['tau'][j]:+8.3f}"
        print(f"    {n:15s} {joints[n]:+11.6f}   {a['tau'][j]:+10.3f}          {tj}")
    print("    contact      hold        force(min-max) [N]  use    force(J1) [N]  use")
    for i, (link, p, E) in enumerate(cts):
        cols = []
        for r in (a, b):
            if r is None:
                cols.append(f"{'-':30s}")
                continue
            f = r["forces"][i]
            cols.append(f"{fmt(np.round(f, 3) + 0.0):24s} {friction_usage(f, normals_by_link[link], mu):.3f}")
        print(f"    {link:12s} {holds_by_link[link]:11s} " + "  ".join(cols))
    return a, b


def fmt(v):
    """YAML flow list, every entry written as a float (0.0, 1.5707963268)."""
    return "[" + ", ".join(repr(float(round(float(x), 12)) + 0.0) for x in v) + "]"


def write_yaml(path, header, gravity, holds, mu, stances):
    """stances: list of (name, base, {link: hold}, {joint: angle})."""
    lines = ["# " + l if l else "#" for l in header.strip("\n").split("\n")]
    lines.append(f"gravity: {fmt(gravity)}")
    lines.append("holds:")
    for hid, (p, n) in holds.items():
        lines += [f"  - id: {hid}", f"    position: {fmt(p)}", f"    normal: {fmt(n)}",
                  f"    friction: {float(mu)!r}"]
    lines.append("stances:")
    for name, base, contacts, joints in stances:
        lines += [f"  - name: {name}", f"    base: {fmt(base)}",
                  "    contacts: {" + ", ".join(f"{k}: {v}" for k, v in contacts.items()) + "}",
                  "    joints: {" + ", ".join(f"{k}: {v:.8f}" if v else f"{k}: 0.0"
                                              for k, v in joints.items()) + "}"]
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"  wrote {os.path.relpath(path, ROOT)}")


def lemur_case(lem, title, base, holds, mu, stances, gravity):
    print(f"\n=== Lemur: {title}   base = {base}  mu = {mu}  gravity = {gravity}")
    for hid, (p, n) in holds.items():
        print(f"  hold {hid:9s} position {p}  normal {n}")
    out, figures = [], {}
    for name, contacts, branch, extra in stances:
        joints, S, cts = lemur_stance(lem, base, holds, mu, contacts, branch, extra, gravity)
        hb = {f"{L}_finger": h for L, h in contacts.items()}
        nb = {f"{L}_finger": holds[h][1] for L, h in contacts.items()}
        a, b = run_and_print(lem, name, joints, S, cts, hb, nb, mu)
        figures[name] = (a, b)
        out.append((name, base, hb, {n: joints[n] for n in lem.joints}))
    return out, figures


ADJACENT = {("chassis", f"{L}_upper") for L in LIMBS} | {
    (f"{L}_{a}", f"{L}_{b}") for L in LIMBS for a, b in (("upper", "fore"), ("fore", "hand"),
                                                         ("hand", "finger"))} | {
    ("base", f"{A}_upper") for A in ("left", "right")} | {
    (f"{A}_{a}", f"{A}_{b}") for A in ("left", "right") for a, b in (("upper", "fore"),
                                                                    ("fore", "wheel"))}


def clearance(rob, path, q, planes):
    """Smallest distance between non-adjacent links (self) and from every link except the
    contact links to each environment plane (point, outward normal). Uses coal via pinocchio."""
    import coal
    gm = pin.buildGeomFromUrdf(rob.model, path, pin.COLLISION)
    gd = gm.createData()
    pin.updateGeometryPlacements(rob.model, rob.data, gm, gd, q)
    link = [rob.model.frames[g.parentFrame].name for g in gm.geometryObjects]
    best_self = (np.inf, None)
    for i in range(len(link)):
        for j in range(i + 1, len(link)):
            a, b = link[i], link[j]
            if a == b or (a, b) in ADJACENT or (b, a) in ADJACENT:
                continue
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            d = coal.distance(gm.geometryObjects[i].geometry, gd.oMg[i],
                              gm.geometryObjects[j].geometry, gd.oMg[j], req, res)
            if d < best_self[0]:
                best_self = (d, f"{a}/{b}")
    best_env = (np.inf, None)
    for p0, n in planes:
        n = unit(n)
        hs = coal.Halfspace(n, float(n @ np.asarray(p0, float)))   # solid: n.x <= n.p0
        for i, g in enumerate(gm.geometryObjects):
            if link[i].endswith(("_finger", "_wheel")):
                continue
            req, res = coal.DistanceRequest(), coal.DistanceResult()
            d = coal.distance(g.geometry, gd.oMg[i], hs, pin.SE3.Identity(), req, res)
            if d < best_env[0]:
                best_env = (d, link[i])
    return best_self, best_env


def roundtrip(rob, path, cone, planar=False):
    """Re-read a written hold file and re-solve every stance from its text alone."""
    import yaml
    doc = yaml.safe_load(open(path))
    holds = {h["id"]: h for h in doc["holds"]}
    out = {}
    for st in doc["stances"]:
        cts = [(link, np.array(holds[h]["position"], float),
                cone(holds[h]["normal"], holds[h]["friction"]))
               for link, h in st["contacts"].items()]
        S = rob.statics(st["base"], st["joints"], cts, doc["gravity"])
        out[st["name"]] = rob.solve(S, minmax=True)["ratio"]
    return out


def main():
    np.set_printoptions(suppress=True)
    lem = Robot(LEMUR)
    ff = Robot(FREE_FLYER, planar=True)
    print(f"lemur.urdf:      total mass {lem.mass:.4f} kg, {len(lem.joints)} joints, "
          f"tau_max {sorted(set(lem.tau_max.tolist()))} N*m")
    print(f"free_flyer.urdf: total mass {ff.mass:.4f} kg, {len(ff.joints)} joints, "
          f"tau_max {sorted(set(ff.tau_max.tolist()))} N*m")
    assert abs(lem.mass - 7.0) < 1e-12, lem.mass
    for rob in (lem, ff):                                    # physically valid inertias
        for i, inert in enumerate(rob.model.inertias[1:], 1):
            ev = np.linalg.eigvalsh(inert.inertia)
            assert ev.min() > 0 and ev.sum() - 2 * ev.max() >= -1e-12, (rob.model.names[i], ev)

    g = [0.0, 0.0, -9.81]
    wall, wf = lemur_case(lem, "vertical wall x = 0 (normal +x)", WALL_BASE, WALL_HOLDS,
                          LEMUR_MU, WALL_STANCES, g)
    flat, ff_ = lemur_case(lem, "flat ground z = 0 (normal +z)", FLAT_BASE, FLAT_HOLDS,
                           FLAT_MU, FLAT_STANCES, g)

    geff = HANGING_MASS * G0 / ff.mass
    gch = [0.0, -round(geff, 6), 0.0]
    print(f"\n=== Free-Flyer: chimney, walls x = -/+0.65 (wheel centres), mu = {CHIMNEY_MU}, "
          f"hanging weight {HANGING_MASS} kg -> {HANGING_MASS * G0:.2f} N -> "
          f"gravity {gch} on {ff.mass} kg")
    for hid, (p, n) in CHIMNEY_HOLDS.items():
        print(f"  hold {hid:10s} position {p}  normal {n}")
    contacts = {"left": "left_wall", "right": "right_wall"}
    branch = {"left": 1, "right": -1}                   # elbows bent upward, wheels below them
    joints, S, cts = ff_stance(ff, CHIMNEY_BASE, CHIMNEY_HOLDS, CHIMNEY_MU, contacts, branch, gch)
    hb = {f"{A}_wheel": h for A, h in contacts.items()}
    nb = {f"{A}_wheel": CHIMNEY_HOLDS[h][1] for A, h in contacts.items()}
    ca, cb = run_and_print(ff, "start", joints, S, cts, hb, nb, CHIMNEY_MU)
    sweep = []
    for dy in (-0.09, -0.045, 0.045, 0.09):              # the paper's 9 cm sinusoid in y
        base = list(CHIMNEY_BASE); base[1] = dy
        _, Sd, _ = ff_stance(ff, base, CHIMNEY_HOLDS, CHIMNEY_MU, contacts, branch, gch)
        sweep.append((dy, ff.solve(Sd, minmax=True)["ratio"]))
    print("    base y offset -> min_max_torque_ratio: " +
          ", ".join(f"{dy:+.3f} m: {r:.3f}" for dy, r in sweep))
    chim = [("start", CHIMNEY_BASE, hb, {n: joints[n] for n in ff.joints})]

    print("\n=== clearances (coal): closest non-adjacent link pair; closest non-contact link to the "
          "wall/ground planes")
    cases = [(lem, LEMUR, s, [([0, 0, 0], [1, 0, 0])]) for s in wall] + \
            [(lem, LEMUR, s, [([0, 0, 0], [0, 0, 1])]) for s in flat] + \
            [(ff, FREE_FLYER, chim[0], [([-0.68, 0, 0], [1, 0, 0]), ([0.68, 0, 0], [-1, 0, 0])])]
    for rob, path, (name, base, _, jts), planes in cases:
        (ds, ps), (de, pe) = clearance(rob, path, rob.q_of(base, jts), planes)
        print(f"  {name:12s} self {ds * 1000:7.1f} mm ({ps}),  environment {de * 1000:7.1f} mm ({pe})")

    def fig(a, b):
        return (f"min_max_torque_ratio {a['ratio']:.3f} (max |tau| {a['ratio'] * 3:.2f} N*m), "
                + ("J1 LP infeasible at 3 N*m" if b is None else
                   f"J1 LP feasible, J1 = {b['objective']:.3f}"))
    print()
    write_yaml(os.path.join(ROOT, "holds", "lemur_wall.yaml"), f"""
Lemur (robots/lemur.urdf) on a vertical wall: the plane x = 0, free space x > 0, gravity -z.
Holds are wall features (tips exactly on x = 0): jugs with normal [-0.28, 0, 0.96] (facing up,
16 deg into the wall) for the upper limbs, ledges with normal [0.8, 0, 0.6] for the lower ones;
mu = {LEMUR_MU} (rubber on rock). A flat wall with every normal = +x is never feasible.
Base [0.07, 0, 0.5, pi/2, 0, pi/2]: chassis plane 0.07 m off the wall, chassis z = world +x,
front = world +y, left = world +z (fl, rl reach up; fr, rr reach down).
Joint angles by numerical IK (scripts/design/check_designs.py); torque limits 3 N*m.
LP figures (scipy linprog / HiGHS, 4-edge pyramids):
  feasible:    {fig(*wf['feasible'])}
  overloaded:  {fig(*wf['overloaded'])}
  three_limbs: {fig(*wf['three_limbs'])} (rr lifted, holds its own weight)
""", g, WALL_HOLDS, LEMUR_MU, wall)
    write_yaml(os.path.join(ROOT, "holds", "flat.yaml"), f"""
Lemur (robots/lemur.urdf) standing on flat ground z = 0 (normals +z), mu = {FLAT_MU}, gravity -z.
Base [0, 0, 0.07, 0, 0, 0]: chassis plane 0.07 m up, finger tips at 0.45 m radius on the limb
diagonals, fingers tilted ~29 deg inward. Joint angles by numerical IK.
LP figures: stand: {fig(*ff_['stand'])}
""", g, FLAT_HOLDS, FLAT_MU, flat)
    write_yaml(os.path.join(ROOT, "holds", "chimney.yaml"), f"""
Stanford Free-Flyer (robots/free_flyer.urdf) chimney climb (CFC paper, sec. 4.2), planar base.
Walls x = -0.65 and x = +0.65 (hold positions are the WHEEL CENTRES seated in 90 deg V holds,
normals horizontal into the chimney), 45 deg half-angle = mu 1 (2-edge in-plane cones).
Gravity: a {HANGING_MASS} kg hanging weight pulls {HANGING_MASS * G0:.2f} N along -y; written as a uniform
field on the {ff.mass:g} kg robot: {HANGING_MASS * G0:.2f} / {ff.mass:g} = {geff:.6f} m/s^2.
Base [0, 0, 0, 0, 0, pi/2]: front = world +y (up), left arm to -x, right arm to +x;
wheels 0.15 m below the base centre, elbows bent upward. Torque limits 5 N*m.
LP figures: start: min_max_torque_ratio {ca['ratio']:.3f} (max |tau| {ca['ratio'] * 5:.2f} N*m),
J1 LP feasible, J1 = {cb['objective']:.3f}; over the paper's +-9 cm sinusoid in y (holds fixed)
the ratio stays in [{min([ca['ratio']] + [r for _, r in sweep]):.3f}, {max([ca['ratio']] + [r for _, r in sweep]):.3f}].
""", gch, CHIMNEY_HOLDS, CHIMNEY_MU, chim)

    print("\n=== round trip: the YAML files re-read and re-solved (min_max_torque_ratio)")
    for rob, f, cone in ((lem, "lemur_wall.yaml", pyramid), (lem, "flat.yaml", pyramid),
                         (ff, "chimney.yaml", planar_cone)):
        print(f"  {f:16s} " + ", ".join(f"{k}: {v:.4f}" for k, v in
                                        roundtrip(rob, os.path.join(ROOT, "holds", f), cone).items()))


if __name__ == "__main__":
    sys.exit(main())
