#!/usr/bin/env python3
"""Cross-check `climb check --json --export-lp` against HiGHS, GLPK and a Pinocchio-built LP.

For ~50 stances of public robot models (example-robot-data quadrupeds: solo12, anymal_b,
anymal_c, hyq, a1, go1, go2; plus Lemur with its bundled wall stances) this script

 1. writes a hold-set YAML with a hold exactly where each contact foot touches it, at a chosen
    base pose and joint vector: climb's contact point, re-implemented here (FootGeometry), is
    the support point of the foot link's own collision shapes toward the hold's −n (n: the
    hold normal; sphere c − r·n, box corner, cylinder rim + cap, capsule end, mesh extreme
    vertices; the deepest shape), from Pinocchio's collision model and forward kinematics
    (a robot whose foot geometry cannot be read is pinned at its link origins with a
    generated --sidecar, and says so), and runs

        climb check URDF HOLDS --contacts=LINK=HOLD,... --base=x,y,z,r,p,y --q=NAME=VALUE,...
              --torque-limit=T --centering=W --json --export-lp=FILE [--package-path=DIR]

    (every joint is given, so climb runs no inverse kinematics; value flags are written
    `--flag=value` so that a leading minus sign is never read as a flag).  Lemur's bundled
    stances use `--stance NAME` on holds/lemur_wall.yaml instead.
    climb exit codes: 0 feasible, 1 infeasible, 2 error, 3 solver failure.
 2. re-solves the exported LP file with HiGHS (highspy) and GLPK (glpsol, if installed) and
    compares objective values (relative, --tol, default 1e-6) and verdicts (LP infeasible
    <=> climb exit 1);
 3. builds the same floating-base statics LP independently of climb, from Pinocchio
    (Jacobians/gravity converted to climb's conventions by pinocchio_kinematics.PinRobot:
    J_climb = J_pin(LOCAL_WORLD_ALIGNED)·B, g_climb = Bᵀ·g_pin, B = blockdiag(Rᵀ, Rᵀ, I);
    the contact Jacobian is that of the body point at the support point, J_lin − [r]ₓ J_ang):
        variables   λ_ij ≥ 0 (4-edge pyramid per contact: e_ij = n + μ(cos θ_j t1 + sin θ_j t2),
                    θ_j = 2πj/4, t1 = normalise(a − (a·n)n), a = e_x (e_y if |n·e_x| > 0.9),
                    t2 = n × t1), f_i = Σ_j λ_ij e_ij;
        balance     Σ_i J_base,iᵀ f_i = g_base;
        torques     τ = g_joints − Σ_i J_joints,iᵀ f_i,  |τ_j| ≤ T  (every joint, lifted legs too);
        objective   J1 + W·J2,  J1 = Σ_j |τ_j|/T,  J2 = Σ_i Σ_j |λ_ij − mean_j λ_ij|;
    and the min-max torque ratio LP (min s: |τ_j| ≤ s·T, balance, cones), solved by HiGHS
    (scipy.optimize.linprog(method="highs")); compares objective, verdict and
    `min_max_torque_ratio`;
 3b. re-solves min_max_torque_ratio from climb's OWN exported data (the LP file's balance,
    cone and torque rows, abs_tau_J replaced by s·T_J, min s; HiGHS), which separates "climb's
    data differ" from "climb's solver is inaccurate";
 2b. GLPK also on a cleaned copy of the LP file (terms with |a| <= 1e-14·row max dropped):
    climb writes round-off coefficients (μ·sin π ≈ 1e-16 for 4-edge pyramids) that derail
    GLPK's scaling (wrong optima, false verdicts, endless "numerical instability" loops:
    glpsol runs with --tmlim 20).  Column d_glpk = raw file, d_glpkc = cleaned copy;
    --glpk-raw-advisory turns raw-file GLPK disagreements into advisories;
 4. checks climb's reported solution in Pinocchio's world: joints equal to the ones given,
    contact positions equal to the support points computed here, balance residual
    Σ J_base,iᵀ f_i − g_base, cone membership |f·t1| + |f·t2| ≤ μ f·n, reported torques equal
    g − Σ Jᵀ f, |τ| ≤ T, and the reported objective recomputed from the reported torques and
    forces.

Torque limits are chosen per stance as T = factor · τ*, τ* = min over force distributions of
max_j |τ_j| (from the Pinocchio LP), factor in [0.5, 0.92] ∪ [1.08, 3], so that both verdicts
appear and none is borderline; some stances (steep slopes, low μ, 3 feet) are infeasible for
every T (friction / balance).

Usage:
    python3 scripts/crosscheck/highs_check.py [--climb /tmp/climb-bin] [--seed 1] [--workdir DIR]
        [--tol 1e-6] [--ratio-tol 1e-6] [--glpk-raw-advisory] [--no-glpk]
        [--only solo12,hyq/flat4_1,lemur/feasible] [-v]
Table columns: d_highs / d_glpk / d_glpkc / d_pin = relative objective difference to climb
(HiGHS on the LP file, GLPK on it, GLPK on the cleaned copy, the Pinocchio LP); ratio =
climb's min_max_torque_ratio, d_ratio = |climb − Pinocchio LP|; resid = max |balance
residual| of climb's forces in Pinocchio's world (N, N·m).
Exit status: 0 when everything agrees, 1 on any disagreement, 2 on an error (a climb run
exiting 2/3, missing tools, ...).  On a disagreement the exact climb command is printed; the
hold sets and LP files stay in --workdir (default: a fresh directory under /tmp).

Requirements: pip install pin example-robot-data highspy scipy pyyaml numpy;
optional: apt-get install glpk-utils (glpsol).
"""

import argparse
import json
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # no __pycache__ in the source tree

from common import support_point, tangent_basis  # noqa: E402

try:
    import pinocchio_kinematics as pk  # noqa: E402  (Pinocchio -> climb conventions)
except SystemExit as e:  # pinocchio missing
    sys.exit(str(e))
pin = pk.pin
import highspy  # noqa: E402
import yaml  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

GRAVITY = [0.0, 0.0, -9.81]

QUADRUPEDS = {
    # label: (srdf path relative to example-robot-data/robots)
    "solo12": "solo_description/srdf/solo.srdf",
    "anymal_b": "anymal_b_simple_description/srdf/anymal.srdf",
    "anymal_c": "anymal_c_simple_description/srdf/anymal.srdf",
    "hyq": "hyq_description/srdf/hyq.srdf",
    "a1": "a1_description/srdf/a1.srdf",
    "go1": "go1_description/srdf/go1.srdf",
    "go2": "go2_description/srdf/go2.srdf",
}
LEMUR_URDF = os.path.join(REPO, "robots", "lemur.urdf")
LEMUR_HOLDS = os.path.join(REPO, "holds", "lemur_wall.yaml")

# per-robot scenario list: (kind, number of feet, W)
SCENARIOS = [
    ("flat", 4, 0.0),
    ("flat", 4, 0.01),
    ("rough", 4, 0.0),
    ("incline", 4, 0.0),
    ("flat", 3, 0.0),
    ("rough", 3, 0.01),
]
# torque-limit factors (T = factor * tau*), cycled over the stances
FACTORS = [1.5, 0.8, 2.5, 0.6, 1.15, 0.9, 3.0, 0.7, 1.3, 0.5, 1.1, 0.85]


# ----------------------------------------------------------------------------
# geometry of the friction pyramid (conventions.md)
# ----------------------------------------------------------------------------
def pyramid_edges(n, mu, k=4):
    n, t1, t2 = tangent_basis(n)
    return np.column_stack([n + mu * (math.cos(2 * math.pi * j / k) * t1 + math.sin(2 * math.pi * j / k) * t2)
                            for j in range(k)])


def rot_to(n_from, n_to):
    """Rotation taking unit n_from to unit n_to."""
    a, b = np.asarray(n_from, float), np.asarray(n_to, float)
    v = np.cross(a, b)
    c = float(a @ b)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3)
    K = pk.skew(v)
    return np.eye(3) + K + K @ K / (1 + c)


# ----------------------------------------------------------------------------
# the independent LP (Pinocchio quantities, scipy/HiGHS)
def hlinprog(*a, **k):
    """scipy's HiGHS; when the default (dual simplex after presolve) ends without a verdict
    (status 4: HiGHS' model status `Unknown`, seen on Lemur at T = 2), retry with the
    interior-point method, then with plain dual simplex."""
    res = None
    for method in ("highs", "highs-ipm", "highs-ds"):
        res = linprog(*a, method=method, **k)
        if res.status in (0, 2):
            return res
    return res


# ----------------------------------------------------------------------------
# contact points: support points of the feet's collision geometry (Pinocchio's GeometryModel)
# ----------------------------------------------------------------------------
def point_jacobian(pr, base, q, link, point):
    """Climb-convention Jacobian (3 x nv) of the point of `link`'s body that is at world
    `point`: J = (J_lin − [r]ₓ J_ang)·B, r = point − link origin, Pinocchio's frame Jacobian in
    LOCAL_WORLD_ALIGNED (ṗ = v_origin + ω × r)."""
    m, d = pr.model, pr.data
    fid = m.getFrameId(link, pin.BODY)
    J6 = pin.computeFrameJacobian(m, d, pr.pin_q(base, q), fid, pin.LOCAL_WORLD_ALIGNED)
    pin.updateFramePlacement(m, d, fid)
    r = np.asarray(point, float) - d.oMf[fid].translation
    return (J6[:3] - pk.skew(r) @ J6[3:]) @ pr.B(base)


class FootGeometry:
    """climb's contact-point convention, re-implemented from Pinocchio's collision model (not
    from climb): an end effector touches a hold of normal n at the support point of its link's
    OWN collision shapes toward −n (sphere c + r·d; box: farthest corner, mean on ties;
    cylinder: rim + cap; capsule: segment end + r·d; mesh: extreme vertices' mean), the
    deepest shape along d = −n (mean on ties), at the current pose; a link without collision
    geometry touches at its origin.  Geometry objects are kept when their parent frame is the
    link's own BODY frame; their number must equal the link's <collision> count in the URDF
    (Pinocchio must not have merged or dropped any).  Raises RuntimeError when a shape (or a
    mesh file) cannot be read: the caller then pins the contacts with a sidecar."""

    def __init__(self, pr, urdf, pkgs, links):
        self.pr = pr
        try:
            self.gm = pin.buildGeomFromUrdf(pr.model, urdf, pin.GeometryType.COLLISION, package_dirs=list(pkgs))
        except Exception as e:  # a mesh assimp/coal cannot load, ...
            raise RuntimeError(f"Pinocchio cannot build the collision model: {e}")
        self.gd = pin.GeometryData(self.gm)
        root = ET.parse(urdf).getroot()
        ncoll = {l.get("name"): len(l.findall("collision")) for l in root.findall("link")}
        self.objs = {}
        for link in links:
            fid = pr.model.getFrameId(link, pin.BODY)
            ids = [i for i, o in enumerate(self.gm.geometryObjects) if o.parentFrame == fid]
            if len(ids) != ncoll.get(link, 0):
                raise RuntimeError(f"{link}: {len(ids)} Pinocchio collision objects, {ncoll.get(link, 0)} in the URDF")
            self.objs[link] = [(i, self.shape(self.gm.geometryObjects[i])) for i in ids]

    @staticmethod
    def shape(o):
        g = o.geometry
        t = type(g).__name__
        if t == "Sphere":
            return "sphere", dict(r=g.radius)
        if t == "Box":
            return "box", dict(half=np.array(g.halfSide, float))
        if t == "Cylinder":
            return "cylinder", dict(r=g.radius, L=2 * g.halfLength)
        if t == "Capsule":
            return "capsule", dict(r=g.radius, L=2 * g.halfLength)
        if hasattr(g, "vertices"):  # BVH mesh, vertices scaled by the loader (meshScale)
            V = np.asarray(g.vertices(), float)
            if V.ndim != 2 or len(V) == 0:
                raise RuntimeError(f"{o.name}: mesh without vertices ({o.meshPath})")
            return "mesh", dict(V=V)
        raise RuntimeError(f"{o.name}: collision geometry {t} not handled")

    def point(self, base, q, link, n):
        m, d = self.pr.model, self.pr.data
        pin.updateGeometryPlacements(m, d, self.gm, self.gd, self.pr.pin_q(base, q))
        if not self.objs[link]:  # no collision geometry: the link origin
            return pin.updateFramePlacement(m, d, m.getFrameId(link, pin.BODY)).translation.copy()
        # world poses of the shapes (oMg), the deepest support point along −n (mean on ties)
        shapes = [(k, prm, self.gd.oMg[i].rotation, self.gd.oMg[i].translation) for i, (k, prm) in self.objs[link]]
        return support_point(shapes, np.eye(3), np.zeros(3), n)


# ----------------------------------------------------------------------------
class StaticsLP:
    def __init__(self, pr, base, q, contacts, geom=None):
        """contacts: list of (link, normal, mu).  All in climb coordinates via PinRobot.
        geom: the end effectors' collision geometry (FootGeometry): each contact is at the
        support point of its link's collision shapes toward −n, with the Jacobian of the
        body-fixed point there; None: at the link origins (contact points pinned there)."""
        self.pr = pr
        nb = pr.u.nb
        self.nb = nb
        self.joints = list(pr.u.coords)
        links = [c[0] for c in contacts]
        P = pr.compute(base, q, np.zeros(len(pr.coords)), links)
        self.P = P
        self.g = P["g"]  # climb coordinate order (pr.coords)
        self.mass = P["mass"]
        if geom is None:
            self.J = {l: P["ee"][l]["J"] for l in links}
            self.pos = {l: P["ee"][l]["position"] for l in links}
        else:
            self.pos, self.J = {}, {}
            for l, n, _ in contacts:
                self.pos[l] = geom.point(base, q, l, n)
                self.J[l] = point_jacobian(pr, base, q, l, self.pos[l])
        self.contacts = contacts
        m = len(contacts)
        self.E = [pyramid_edges(n, mu) for (_, n, mu) in contacts]
        # A (nv x 4m): generalized force of the contact forces, Σ Jᵀ E λ
        nv = len(pr.coords)
        self.A = np.zeros((nv, 4 * m))
        for i, (l, _, _) in enumerate(contacts):
            self.A[:, 4 * i:4 * i + 4] = self.J[l].T @ self.E[i]
        self.m = m

    def solve_torque(self, T, W):
        """min Σ|τ|/T + W·J2.  -> (status, objective)"""
        nb, nj, m = self.nb, len(self.joints), self.m
        nl = 4 * m
        nc = nl if W > 0 else 0
        nx = nl + nj + nc
        cost = np.zeros(nx)
        cost[nl:nl + nj] = 1.0 / T
        if nc:
            cost[nl + nj:] = W
        Ab, gb = self.A[:nb], self.g[:nb]
        Aj, gj = self.A[nb:], self.g[nb:]
        A_eq = np.zeros((nb, nx))
        A_eq[:, :nl] = Ab
        rows, rhs = [], []
        for j in range(nj):  # τ_j = gj - Aj λ ; τ ≤ t, -τ ≤ t
            r1 = np.zeros(nx)
            r1[:nl] = -Aj[j]
            r1[nl + j] = -1.0
            rows.append(r1)
            rhs.append(-gj[j])
            r2 = np.zeros(nx)
            r2[:nl] = Aj[j]
            r2[nl + j] = -1.0
            rows.append(r2)
            rhs.append(gj[j])
        for i in range(m if nc else 0):
            for j in range(4):
                k = 4 * i + j
                d = np.zeros(nx)
                d[4 * i:4 * i + 4] = -0.25
                d[k] += 1.0
                r = np.zeros(nx)
                r[:] = d
                r[nl + nj + k] = -1.0
                rows.append(r)
                rhs.append(0.0)
                r = -d
                r[nl + nj + k] = -1.0
                rows.append(r)
                rhs.append(0.0)
        bounds = [(0, None)] * nl + [(0, T)] * nj + [(0, None)] * nc
        res = hlinprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=A_eq if nb else None,
                      b_eq=gb if nb else None, bounds=bounds)
        return res.status, (res.fun if res.status == 0 else None)

    def solve_minmax(self, T=1.0):
        """min s: |τ_j| ≤ s·T.  -> (status, s)"""
        nb, nj, nl = self.nb, len(self.joints), 4 * self.m
        nx = nl + 1
        cost = np.zeros(nx)
        cost[-1] = 1.0
        Aj, gj = self.A[nb:], self.g[nb:]
        rows, rhs = [], []
        for j in range(nj):
            r = np.zeros(nx)
            r[:nl] = -Aj[j]
            r[-1] = -T
            rows.append(r)
            rhs.append(-gj[j])
            r = np.zeros(nx)
            r[:nl] = Aj[j]
            r[-1] = -T
            rows.append(r)
            rhs.append(gj[j])
        A_eq = np.zeros((nb, nx))
        A_eq[:, :nl] = self.A[:nb]
        res = hlinprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=A_eq if nb else None,
                      b_eq=self.g[:nb] if nb else None, bounds=[(0, None)] * nx)
        return res.status, (res.fun if res.status == 0 else None)

    def check_forces(self, js, T, W, q_given):
        """Validate climb's reported solution in Pinocchio's world. -> dict of errors."""
        out = {}
        nb = self.nb
        forces = {c["link"]: np.array(c["force"], float) for c in js.get("contacts", [])}
        f_gen = np.zeros(len(self.pr.coords))
        cone_viol = 0.0
        pos_err = 0.0
        fmax = 1.0
        for i, (l, n, mu) in enumerate(self.contacts):
            f = forces.get(l)
            if f is None:
                raise ValueError(f"climb JSON has no force for contact {l}")
            fmax = max(fmax, float(np.linalg.norm(f)))
            nn, t1, t2 = tangent_basis(n)
            cone_viol = max(cone_viol, abs(f @ t1) + abs(f @ t2) - mu * (f @ nn))
            f_gen += self.J[l].T @ f
            cp = next((c.get("position") for c in js["contacts"] if c["link"] == l), None)
            if cp is not None:
                pos_err = max(pos_err, float(np.abs(np.array(cp) - self.pos[l]).max()))
        resid = f_gen[:nb] - self.g[:nb]
        out["balance_residual"] = float(np.abs(resid).max()) if nb else 0.0
        out["balance_scale"] = max(1.0, self.mass * 9.81)
        out["cone_violation"] = max(0.0, cone_viol) / fmax
        out["contact_position"] = pos_err
        tau = self.g[nb:] - f_gen[nb:]
        jt = js.get("torques", {})
        out["torque_vs_reported"] = max(abs(jt.get(jn, float("nan")) - tau[k]) for k, jn in enumerate(self.joints))
        out["torque_limit_excess"] = max(0.0, float(np.abs(tau).max()) - T) / T
        jq = js.get("joints", {})
        out["joint_diff"] = max(abs(jq.get(jn, float("nan")) - q_given[jn]) for jn in self.joints)
        # objective recomputed from the reported solution: J1 from Pinocchio torques of
        # climb's forces; J2 needs λ: recover λ_i from f_i (4 edges, 3 equations: take the
        # one climb reports as centering_term instead, and check J1 only)
        out["J1_recomputed"] = float(np.abs(tau).sum() / T)
        return out


# ----------------------------------------------------------------------------
# LP-file solvers
# ----------------------------------------------------------------------------
_HIGHS = None


def _highs():
    global _HIGHS
    if _HIGHS is None:
        _HIGHS = highspy.Highs()
        _HIGHS.setOptionValue("output_flag", False)
    return _HIGHS


def highs_lp(path):
    h = _highs()
    h.clearModel()
    h.setOptionValue("presolve", "choose")
    st = h.readModel(path)
    if st == highspy.HighsStatus.kError:
        raise RuntimeError(f"HiGHS cannot read {path}")
    h.run()
    ms = h.getModelStatus()
    if ms == highspy.HighsModelStatus.kUnboundedOrInfeasible:
        h.setOptionValue("presolve", "off")
        h.run()
        ms = h.getModelStatus()
    if ms == highspy.HighsModelStatus.kOptimal:
        return "feasible", h.getInfo().objective_function_value
    if ms == highspy.HighsModelStatus.kInfeasible:
        return "infeasible", None
    return f"other:{h.modelStatusToString(ms)}", None


def lp_file_minmax(path):
    """min_max_torque_ratio from climb's OWN data: the exported J1 program (read by HiGHS)
    turned into  min s  s.t. its balance and cone rows, and its torque rows
    (`tau_le_t_J`, `neg_tau_le_t_J`: ±τ_J − abs_tau_J ≤ ..., τ_J either eliminated into λ
    terms or a column `tau_J` defined by an equality row `torque_J`) with abs_tau_J replaced by
    s·T_J (T_J = the upper bound of row `limit_J`).  Solved by scipy/HiGHS.
    Relies on climb's row and column names.  -> (status, s)"""
    h = _highs()
    h.clearModel()
    if h.readModel(path) == highspy.HighsStatus.kError:
        raise RuntimeError(f"HiGHS cannot read {path}")
    lp = h.getLp()
    nc, nr = lp.num_col_, lp.num_row_
    A = np.zeros((nr, nc))
    st, ix, va = list(lp.a_matrix_.start_), list(lp.a_matrix_.index_), list(lp.a_matrix_.value_)
    for c in range(nc):
        for k in range(st[c], st[c + 1]):
            A[ix[k], c] = va[k]
    cols = list(lp.col_names_)
    rows = list(lp.row_names_)
    lo, up = np.array(lp.row_lower_), np.array(lp.row_upper_)
    # Edge weights, and the joint torques when climb keeps them as variables (its default:
    # rows `torque_J`: tau_J + Σ a·λ = c).
    lam = [i for i, n in enumerate(cols) if n.startswith("lam_") or n.startswith("tau_")]
    absn = {n[len("abs_tau_"):]: i for i, n in enumerate(cols) if n.startswith("abs_tau_")}
    limit = {rows[r][len("limit_"):]: up[r] for r in range(nr) if rows[r].startswith("limit_")}
    nx = len(lam) + 1
    A_eq, b_eq, A_ub, b_ub = [], [], [], []
    for r, name in enumerate(rows):
        if name.startswith("limit_") or name.startswith("center_"):
            continue
        a = np.zeros(nx)
        a[:-1] = A[r, lam]
        if name.startswith("tau_le_t_") or name.startswith("neg_tau_le_t_"):
            j = name.split("tau_le_t_", 1)[1]
            a[-1] = A[r, absn[j]] * limit[j]
        elif np.any(A[r, [i for i in range(nc) if i not in lam]] != 0):
            raise RuntimeError(f"{path}: row {name} has non-λ terms")
        if lo[r] == up[r]:
            A_eq.append(a)
            b_eq.append(lo[r])
            continue
        if up[r] < highspy.kHighsInf:
            A_ub.append(a)
            b_ub.append(up[r])
        if lo[r] > -highspy.kHighsInf:
            A_ub.append(-a)
            b_ub.append(-lo[r])
    cost = np.zeros(nx)
    cost[-1] = 1.0
    inf = highspy.kHighsInf
    bounds = [(None if lp.col_lower_[i] <= -inf else lp.col_lower_[i],
               None if lp.col_upper_[i] >= inf else lp.col_upper_[i]) for i in lam] + [(0, None)]
    res = hlinprog(cost, A_ub=np.array(A_ub) if A_ub else None, b_ub=np.array(b_ub) if b_ub else None,
                   A_eq=np.array(A_eq) if A_eq else None, b_eq=np.array(b_eq) if b_eq else None, bounds=bounds)
    return res.status, (res.fun if res.status == 0 else None)


_TERM = re.compile(r"([+-]) ([0-9.]+(?:[eE][+-]?[0-9]+)?) ([A-Za-z_][A-Za-z0-9_.]*)")


def clean_lp(path, out, rel_drop=1e-14):
    """Copy of an LP file without terms whose |coefficient| <= rel_drop·(largest in its row):
    climb writes round-off values (e.g. μ·sin(π) ≈ 1e-16 for a 4-edge pyramid) that GLPK's
    scaling does not survive.  Returns the number of terms dropped."""
    dropped = 0
    lines = []
    for ln in open(path):
        terms = [(m, float(m.group(2))) for m in _TERM.finditer(ln)]
        if terms and not ln.lstrip().startswith("\\"):
            big = max(abs(v) for _, v in terms)
            for m, v in reversed(terms):
                if abs(v) <= rel_drop * big and v != 0.0:
                    ln = ln[:m.start()] + ln[m.end():]
                    dropped += 1
        lines.append(ln)
    with open(out, "w") as f:
        f.writelines(lines)
    return dropped


def glpk_lp(path):
    sol = path + ".glpk.sol"
    log = path + ".glpk.out"
    if os.path.exists(sol):
        os.remove(sol)
    # GLPK can loop for ever on climb's raw files ("numerical instability (primal simplex,
    # phase II)" repeated): time limit, and the log goes to a file, not to memory.
    try:
        with open(log, "w") as lf:
            r = subprocess.run(["glpsol", "--lp", path, "--nopresol", "--tmlim", "20", "-w", sol],
                               stdout=lf, stderr=subprocess.STDOUT, timeout=60)
        rc = r.returncode
    except subprocess.TimeoutExpired:
        return "other:glpsol timeout", None
    with open(log, "rb") as lf:
        lf.seek(max(0, os.path.getsize(log) - 20000))
        txt = lf.read().decode("utf-8", "replace")
    if "TIME LIMIT EXCEEDED" in txt:
        return "other:glpsol time limit (20 s) exceeded", None
    if rc != 0 or not os.path.exists(sol):
        return f"error:{txt.strip()[-200:]}", None
    sline = next((ln.split() for ln in open(sol) if ln.startswith("s ")), None)
    # s bas ROWS COLS PRIM DUAL OBJ   (PRIM: f feasible, n no feasible, i infeasible, u undefined)
    if "PROBLEM HAS NO PRIMAL FEASIBLE SOLUTION" in txt or "LP HAS NO PRIMAL FEASIBLE SOLUTION" in txt:
        return "infeasible", None
    if "OPTIMAL LP SOLUTION FOUND" in txt and sline and sline[4] == "f" and sline[5] == "f":
        return "feasible", float(sline[6])
    return f"other:{sline}", None


# ----------------------------------------------------------------------------
# stances
# ----------------------------------------------------------------------------
def srdf_standing(path):
    root = ET.parse(path).getroot()
    gs = [g for g in root.findall("group_state")]
    g = next((g for g in gs if g.get("name") == "standing"), gs[0])
    q = {}
    for j in g.findall("joint"):
        if j.get("name") == "root_joint":
            continue
        q[j.get("name")] = float(j.get("value").split()[0])
    return q


def fmt(x):
    return repr(float(x))


class Stance:
    def __init__(self, **kw):
        self.__dict__.update(kw)


def climb_robot(args, path, pkgs):
    cmd = [args.climb, "robot", path, "--json"] + [f"--package-path={d}" for d in pkgs[:1]]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    if r.returncode != 0:
        raise RuntimeError(f"climb robot failed ({r.returncode}): {r.stderr.strip()[:300]}")
    return json.loads(r.stdout)


def make_quadruped_stances(args, rng, label, counter):
    _, path, pkgs = pk.resolve_target(label)
    share = pk.erd_share_dir()
    q0 = srdf_standing(os.path.join(share, "example-robot-data", "robots", QUADRUPEDS[label]))
    pr = pk.PinRobot(path, GRAVITY)
    info = climb_robot(args, path, pkgs)
    ees = [e["link"] for e in info["end_effectors"]]
    for e in info["end_effectors"]:
        if any(abs(x) > 0 for x in e.get("offset", [0, 0, 0])):
            raise RuntimeError(f"{label}: end effector {e['link']} has an offset (not handled)")
    if len(ees) != 4:
        raise RuntimeError(f"{label}: climb finds {len(ees)} end effectors: {ees}")
    # Contact points (climb's convention): the support point of each foot link's collision
    # geometry toward the hold's −n at the generated pose (FootGeometry, from Pinocchio's
    # collision model), where the hold is put; if that geometry cannot be read, the feet are
    # pinned at their link origins with a sidecar (offset [0, 0, 0]) given to climb.
    geom, sidecar = None, None
    kinds = {e.get("contact", "geometry") for e in info["end_effectors"]}
    try:
        if kinds == {"offset"}:  # a sidecar next to the URDF pins them already (at the origins)
            pass
        elif len(kinds) > 1:
            raise RuntimeError(f"{label}: contact kinds {sorted(kinds)} mixed (not handled)")
        else:
            geom = FootGeometry(pr, path, pkgs, ees)
    except RuntimeError as e:
        sidecar = os.path.join(args.workdir, f"{label}_pinned.yaml")
        with open(sidecar, "w") as f:
            f.write("# generated by scripts/crosscheck/highs_check.py: contacts pinned at the link origins\n"
                    "end_effectors:\n" + "".join(f"  - {{link: {l}, offset: [0, 0, 0]}}\n" for l in ees))
        print(f"note: {label}: foot collision geometry not read ({e}); contacts pinned at the link "
              f"origins with --sidecar={sidecar}")
    u = pr.u
    out = []
    for si, (kind, nfeet, W) in enumerate(SCENARIOS):
        q = {}
        for jn in u.coords:
            v = q0.get(jn, 0.0) + rng.normal(0.0, 0.12)
            j = u.joints[jn]
            if j["lower"] is not None and j["upper"] is not None and j["upper"] > j["lower"]:
                v = min(max(v, j["lower"] + 1e-3), j["upper"] - 1e-3)
            q[jn] = float(v)
        slope_n = np.array([0.0, 0.0, 1.0])
        rp = rng.uniform(-0.12, 0.12, 2)
        yaw = rng.uniform(-math.pi, math.pi)
        if kind == "incline":
            ang = math.radians(rng.uniform(12, 30))
            az = rng.uniform(-math.pi, math.pi)
            slope_n = np.array([math.sin(ang) * math.cos(az), math.sin(ang) * math.sin(az), math.cos(ang)])
            # base follows the slope: R = Rslope · Rz(yaw)
            Rb = rot_to([0, 0, 1], slope_n) @ pk.rpy_to_R(0, 0, yaw)
            roll = math.atan2(Rb[2, 1], Rb[2, 2])
            pitch = -math.asin(max(-1.0, min(1.0, Rb[2, 0])))
            yawb = math.atan2(Rb[1, 0], Rb[0, 0])
            base = [*rng.uniform(-0.5, 0.5, 2), 0.5, roll, pitch, yawb]
        else:
            base = [*rng.uniform(-0.5, 0.5, 2), 0.5, rp[0], rp[1], yaw]
        P = pr.compute(base, q, np.zeros(len(pr.coords)), ees)
        feet = list(ees)
        if nfeet == 3:
            feet.pop(int(rng.integers(0, 4)))
        holds, contacts = [], []
        for f in feet:
            if kind == "flat":
                n = np.array([0.0, 0.0, 1.0])
                mu = 0.7 if si == 0 else float(rng.uniform(0.3, 1.2))
            elif kind == "incline":
                n = slope_n
                mu = float(rng.uniform(0.3, 1.2))
            else:  # rough: random tilt up to 35 deg
                ang = math.radians(rng.uniform(0, 35))
                az = rng.uniform(-math.pi, math.pi)
                n = np.array([math.sin(ang) * math.cos(az), math.sin(ang) * math.sin(az), math.cos(ang)])
                mu = float(rng.uniform(0.3, 1.2))
            # the hold is where the foot touches it: the support point toward −n (or the origin)
            p = geom.point(base, q, f, n) if geom is not None else P["ee"][f]["position"]
            hid = f"h_{f}"
            holds.append(dict(id=hid, position=[float(x) for x in p], normal=[float(x) for x in n], friction=mu))
            contacts.append((f, n, mu))
        lp = StaticsLP(pr, base, q, contacts, geom)
        st, tstar = lp.solve_minmax(1.0)
        if st == 0:
            factor = FACTORS[counter[0] % len(FACTORS)]
            counter[0] += 1
            T = float(tstar * factor)
        else:
            factor = None
            T = float(rng.uniform(5, 50))
        out.append(Stance(robot=label, name=f"{kind}{nfeet}_{si}", urdf=path, pkgs=pkgs[:1], pr=pr, lp=lp,
                          base=[float(x) for x in base], q=q, holds=holds, contacts=contacts, T=T, W=W,
                          factor=factor, stance=None, holds_file=None, sidecar=sidecar))
    return out


def make_lemur_stances(args):
    pr = pk.PinRobot(LEMUR_URDF, GRAVITY)
    hs = yaml.safe_load(open(LEMUR_HOLDS))
    holds = {h["id"]: h for h in hs["holds"]}
    stances = {s["name"]: s for s in hs["stances"]}
    variants = [("feasible", 3.0, 0.0), ("feasible", 3.0, 0.01), ("feasible", 2.0, 0.0),
                ("overloaded", 3.0, 0.0), ("overloaded", 6.0, 0.0), ("overloaded", 6.0, 0.01),
                ("three_limbs", 3.0, 0.0), ("three_limbs", 4.5, 0.0), ("three_limbs", 4.5, 0.01)]
    out = []
    for name, T, W in variants:
        s = stances[name]
        q = {jn: float(s.get("joints", {}).get(jn, 0.0)) for jn in pr.u.coords}
        contacts = []
        for link, hid in s["contacts"].items():
            h = holds[hid]
            n = np.array(h["normal"], float)
            contacts.append((link, n / np.linalg.norm(n), float(h["friction"])))
        lp = StaticsLP(pr, s["base"], q, contacts)
        out.append(Stance(robot="lemur", name=name, urdf=LEMUR_URDF, pkgs=[], pr=pr, lp=lp,
                          base=[float(x) for x in s["base"]], q=q, holds=None, contacts=contacts,
                          T=T, W=W, factor=None, stance=name, holds_file=LEMUR_HOLDS, sidecar=None))
    return out


# ----------------------------------------------------------------------------
# one stance
# ----------------------------------------------------------------------------
def write_holds(path, st):
    lines = ["# generated by scripts/crosscheck/highs_check.py", "gravity: [0.0, 0.0, -9.81]", "holds:"]
    for h in st.holds:
        lines += [f"  - id: {h['id']}",
                  f"    position: [{', '.join(fmt(x) for x in h['position'])}]",
                  f"    normal: [{', '.join(fmt(x) for x in h['normal'])}]",
                  f"    friction: {fmt(h['friction'])}"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def climb_check_cmd(args, st, holds_path, lp_path):
    cmd = [args.climb, "check", st.urdf, holds_path]
    if st.stance:
        cmd.append(f"--stance={st.stance}")
    else:
        cmd.append("--contacts=" + ",".join(f"{c[0]}=h_{c[0]}" for c in st.contacts))
        cmd.append("--base=" + ",".join(fmt(x) for x in st.base))
        cmd.append("--q=" + ",".join(f"{jn}={fmt(v)}" for jn, v in st.q.items()))
    # J1 + W·J2, the objective HiGHS re-solves from the exported LP (not the default margins).
    cmd += [f"--torque-limit={fmt(st.T)}", f"--centering={fmt(st.W)}", "--objective=torque", "--json",
            f"--export-lp={lp_path}"]
    cmd += [f"--package-path={d}" for d in st.pkgs]
    if st.sidecar:
        cmd.append(f"--sidecar={st.sidecar}")
    return cmd


def rel(a, b):
    return abs(a - b) / max(abs(a), abs(b), 1e-12)


def run_stance(args, idx, st, have_glpk):
    tag = f"{idx:02d}_{st.robot}_{st.name}"
    if st.holds_file:
        holds_path = st.holds_file
    else:
        holds_path = os.path.join(args.workdir, tag + ".yaml")
        write_holds(holds_path, st)
    lp_path = os.path.join(args.workdir, tag + ".lp")
    if os.path.exists(lp_path):
        os.remove(lp_path)
    cmd = climb_check_cmd(args, st, holds_path, lp_path)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    row = dict(tag=tag, robot=st.robot, name=st.name, n=len(st.contacts), T=st.T, W=st.W,
               factor=st.factor, cmd=cmd, rc=r.returncode, problems=[], errors=[])
    if r.returncode not in (0, 1):
        row["errors"].append(f"climb exit {r.returncode}: {r.stderr.strip()[:400]}")
        return row
    with open(os.path.join(args.workdir, tag + ".json"), "w") as f:
        f.write(r.stdout)
    try:
        js = json.loads(r.stdout)
    except json.JSONDecodeError as e:
        row["errors"].append(f"climb stdout is not one JSON document: {e}")
        return row
    if bool(js.get("feasible")) != (r.returncode == 0):
        row["problems"].append(f"JSON feasible={js.get('feasible')} but exit code {r.returncode}")
    row["collisions"] = js.get("collisions") or []
    # The LPs compared here know nothing of collisions: compare climb's statics verdict
    # (`statics_feasible`; a stance can balance and still collide, which climb reports as
    # infeasible with the collisions listed).
    climb_feas = bool(js.get("statics_feasible", r.returncode == 0))
    row["climb_feasible"] = climb_feas
    if row["collisions"] and r.returncode != 1:
        row["problems"].append("collisions listed but not infeasible")
    row["climb_obj"] = js.get("objective")
    row["climb_ratio"] = js.get("min_max_torque_ratio")
    if climb_feas and row["climb_obj"] is None:
        row["problems"].append("feasible but objective null")
    if not climb_feas and row["climb_obj"] is not None:
        row["problems"].append(f"infeasible but objective {row['climb_obj']}")
    verdict_climb = "feasible" if climb_feas else "infeasible"

    def cmp_obj(label, verdict, obj):
        row[label + "_verdict"] = verdict
        row[label + "_obj"] = obj
        if verdict != verdict_climb:
            row["problems"].append(f"verdict: climb {verdict_climb}, {label} {verdict}")
            return
        if verdict == "feasible":
            d = rel(obj, row["climb_obj"])
            row[label + "_rel"] = d
            if d > args.tol:
                row["problems"].append(f"objective: climb {row['climb_obj']!r}, {label} {obj!r} (rel {d:.2e})")

    # 2. the exported LP, with HiGHS and GLPK
    if not os.path.exists(lp_path):
        row["problems"].append("no LP file written")
    else:
        cmp_obj("highs", *highs_lp(lp_path))
        if have_glpk:
            cmp_obj("glpk", *glpk_lp(lp_path))
            clean = lp_path[:-3] + ".clean.lp"
            row["lp_tiny_terms"] = clean_lp(lp_path, clean)
            nprob = len(row["problems"])
            cmp_obj("glpkc", *glpk_lp(clean))
            if args.glpk_raw_advisory:
                for p in row["problems"]:
                    if ", glpk " in p:
                        row.setdefault("advisories", []).append(p)
                row["problems"] = [p for p in row["problems"] if ", glpk " not in p]
    # min_max_torque_ratio re-solved from climb's own exported data
    if os.path.exists(lp_path):
        stl, sl = lp_file_minmax(lp_path)
        row["lpratio"] = sl
        cr = row["climb_ratio"]
        if (sl is None) != (cr is None):
            row["problems"].append(f"min_max_torque_ratio: climb {cr}, from the LP file {sl}")
        elif sl is not None:
            row["lpratio_rel"] = rel(sl, cr)
            if row["lpratio_rel"] > args.ratio_tol:
                row["problems"].append(f"min_max_torque_ratio: climb {cr!r}, HiGHS on the LP file's data "
                                       f"{sl!r} (rel {row['lpratio_rel']:.2e})")
    # 3. the independent Pinocchio LP
    status, obj = st.lp.solve_torque(st.T, st.W)
    if status not in (0, 2):
        row["errors"].append(f"linprog status {status} on the Pinocchio LP")
    cmp_obj("pin", "feasible" if status == 0 else "infeasible", obj)
    status, s = st.lp.solve_minmax(st.T)
    row["pin_ratio"] = s
    cr = row["climb_ratio"]
    if (s is None) != (cr is None):
        row["problems"].append(f"min_max_torque_ratio: climb {cr}, pinocchio {s}")
    elif s is not None:
        row["ratio_diff"] = abs(s - cr)
        row["ratio_signed"] = cr - s
        row["ratio_rel"] = rel(s, cr)
        if row["ratio_rel"] > args.ratio_tol:
            row["problems"].append(f"min_max_torque_ratio: climb {cr!r}, pinocchio {s!r} (rel {row['ratio_rel']:.2e})")
        # consistency: ratio <= 1 <=> feasible
        if (s <= 1.0 + 1e-9) != (row["pin_verdict"] == "feasible"):
            row["problems"].append(f"pinocchio ratio {s} vs pinocchio verdict {row['pin_verdict']} (internal)")
    # 4. climb's forces in Pinocchio's world
    if climb_feas:
        try:
            e = st.lp.check_forces(js, st.T, st.W, st.q)
        except ValueError as ex:
            row["problems"].append(str(ex))
            return row
        row.update({"chk_" + k: v for k, v in e.items()})
        bs = e["balance_scale"]
        if e["balance_residual"] > 1e-6 * bs:
            row["problems"].append(f"balance residual of climb's forces {e['balance_residual']:.3e} (m·g = {bs:.3g})")
        if e["cone_violation"] > 1e-6:
            row["problems"].append(f"climb's forces leave the pyramid by {e['cone_violation']:.3e}·|f|")
        if e["contact_position"] > 1e-6:
            row["problems"].append(f"contact position differs from Pinocchio by {e['contact_position']:.3e} m")
        if e["torque_vs_reported"] > 1e-6 * max(1.0, st.T):
            row["problems"].append(f"reported torques differ from g − Σ Jᵀf by {e['torque_vs_reported']:.3e} N·m")
        if e["torque_limit_excess"] > 1e-6:
            row["problems"].append(f"torques exceed T by {e['torque_limit_excess']:.3e}·T")
        if not (e["joint_diff"] <= 1e-9):
            row["problems"].append(f"climb's joints differ from the given ones by {e['joint_diff']}")
        tt = js.get("torque_term")
        if tt is not None and rel(tt, e["J1_recomputed"]) > args.tol:
            row["problems"].append(f"torque_term {tt!r} vs Σ|τ|/T of climb's forces {e['J1_recomputed']!r}")
        ct = js.get("centering_term")
        if tt is not None and ct is not None and rel(tt + st.W * ct, row["climb_obj"]) > args.tol:
            row["problems"].append(f"objective {row['climb_obj']!r} != torque_term + W·centering_term")
    return row


# ----------------------------------------------------------------------------
def fnum(x, w=10, p=6):
    if x is None:
        return "-".rjust(w)
    return f"{x:{w}.{p}g}"


def fexp(x, w=8):
    return "-".rjust(w) if x is None else f"{x:{w}.1e}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--climb", default=None, help="climb binary (default: /tmp/climb-bin if present, "
                    "else target/release/climb)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tol", type=float, default=1e-6, help="relative tolerance on objectives and ratios")
    ap.add_argument("--ratio-tol", type=float, default=None,
                    help="relative tolerance on min_max_torque_ratio (default: --tol)")
    ap.add_argument("--workdir", default=None, help="where hold sets and LP files go (kept)")
    ap.add_argument("--only", default=None, help="comma-separated robots or robot/stance (solo12,hyq/flat4_0,lemur/feasible,...)")
    ap.add_argument("--timeout", type=float, default=120)
    ap.add_argument("--no-glpk", action="store_true")
    ap.add_argument("--glpk-raw-advisory", action="store_true",
                    help="report GLPK disagreements on climb's LP file as it is written as advisories "
                         "(not failures); GLPK on the cleaned copy still counts")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every climb command")
    args = ap.parse_args(argv)
    if args.ratio_tol is None:
        args.ratio_tol = args.tol
    if args.climb is None:
        args.climb = "/tmp/climb-bin" if os.path.isfile("/tmp/climb-bin") else os.path.join(REPO, "target", "release", "climb")
    if not os.path.isfile(args.climb):
        print(f"climb binary not found: {args.climb}", file=sys.stderr)
        return 2
    if args.workdir is None:
        args.workdir = tempfile.mkdtemp(prefix="climb_highs_check_")
    os.makedirs(args.workdir, exist_ok=True)
    have_glpk = (not args.no_glpk) and shutil.which("glpsol") is not None
    if not have_glpk and not args.no_glpk:
        print("note: glpsol not found (apt-get install glpk-utils): GLPK column skipped")
    only = [o.split("/", 1) for o in args.only.split(",")] if args.only else None
    stances = []
    for ri, label in enumerate(QUADRUPEDS):
        if only and not any(o[0] == label for o in only):
            continue
        # one random stream per robot, so that --only reproduces the same stances
        rng = np.random.default_rng([args.seed, ri])
        stances += make_quadruped_stances(args, rng, label, [ri * 5])
    if not only or any(o[0] == "lemur" for o in only):
        stances += make_lemur_stances(args)
    if only:
        stances = [st for st in stances
                   if any(o[0] == st.robot and (len(o) == 1 or o[1] == st.name) for o in only)]

    rows = [run_stance(args, i, st, have_glpk) for i, st in enumerate(stances)]

    hdr = (f"{'#':>2} {'robot':9} {'stance':12} {'n':>1} {'T':>8} {'W':>4} {'climb':>5} {'objective':>10} "
           f"{'d_highs':>8} {'d_glpk':>8} {'d_glpkc':>8} {'d_pin':>8} {'ratio':>9} {'d_ratio':>8} {'resid':>8} {'ok':>4}")
    print(hdr)
    print("-" * len(hdr))
    for i, r in enumerate(rows):
        ok = "ok" if not r["problems"] and not r["errors"] else ("ERR" if r["errors"] else "FAIL")
        verdict = "-" if "climb_feasible" not in r else ("feas" if r["climb_feasible"] else "inf")
        print(f"{i:2d} {r['robot']:9} {r['name']:12} {r['n']:1d} {r['T']:8.3g} {r['W']:4.2g} {verdict:>5} "
              f"{fnum(r.get('climb_obj'))} {fexp(r.get('highs_rel'))} {fexp(r.get('glpk_rel'))} {fexp(r.get('glpkc_rel'))} "
              f"{fexp(r.get('pin_rel'))} {fnum(r.get('climb_ratio'), 9, 5)} {fexp(r.get('ratio_diff'))} "
              f"{fexp(r.get('chk_balance_residual'))} {ok:>4}")
        for p in r["errors"] + r["problems"]:
            print(f"     ! {p}")
        for p in r.get("advisories", []):
            print(f"     ~ (advisory) {p}")
        if r["errors"] or r["problems"] or args.verbose:
            print("     $ " + " ".join(shlex.quote(c) for c in r["cmd"]))
        if r.get("collisions"):
            print(f"     (climb reports collisions: {r['collisions'][:3]})")

    def mx(key):
        v = [r[key] for r in rows if r.get(key) is not None]
        return max(v) if v else None

    def mn(key):
        v = [r[key] for r in rows if r.get(key) is not None]
        return min(v) if v else None

    n = len(rows)
    nerr = sum(1 for r in rows if r["errors"])
    nfeas = sum(1 for r in rows if r.get("climb_feasible") is True)
    ninf = sum(1 for r in rows if r.get("climb_feasible") is False)
    agree = {k: sum(1 for r in rows if r.get(k + "_verdict") is not None
                    and r[k + "_verdict"] == ("feasible" if r.get("climb_feasible") else "infeasible"))
             for k in ("highs", "glpk", "glpkc", "pin")}
    ntried = {k: sum(1 for r in rows if r.get(k + "_verdict") is not None) for k in ("highs", "glpk", "glpkc", "pin")}
    nfric = sum(1 for r in rows if r.get("pin_ratio") is None and "climb_feasible" in r)
    nbad = sum(1 for r in rows if r["problems"] or r["errors"])
    print()
    print(f"stances: {n} ({nfeas} feasible, {ninf} infeasible by climb, of which {nfric} infeasible for "
          f"every torque limit; {nerr} errors); W = 0.01 on {sum(1 for r in rows if r['W'] > 0)}")
    print(f"verdict agreement: HiGHS on exported LP {agree['highs']}/{ntried['highs']}, "
          f"GLPK {agree['glpk']}/{ntried['glpk']}{'' if have_glpk else ' (glpsol missing)'}, "
          f"GLPK on cleaned LP {agree['glpkc']}/{ntried['glpkc']}, "
          f"Pinocchio LP {agree['pin']}/{ntried['pin']}")
    print(f"max rel objective diff: vs HiGHS(LP file) {fexp(mx('highs_rel'), 0)}, vs GLPK(LP file) "
          f"{fexp(mx('glpk_rel'), 0)}, vs GLPK(cleaned LP) {fexp(mx('glpkc_rel'), 0)}, vs Pinocchio LP {fexp(mx('pin_rel'), 0)}")
    print(f"max |min_max_torque_ratio diff| vs Pinocchio: {fexp(mx('ratio_diff'), 0)} "
          f"(rel {fexp(mx('ratio_rel'), 0)}; climb − Pinocchio in [{fexp(mn('ratio_signed'), 0)}, "
          f"{fexp(mx('ratio_signed'), 0)}])")
    print(f"max rel min_max_torque_ratio diff vs HiGHS on the LP file's data: {fexp(mx('lpratio_rel'), 0)}")
    print(f"round-off terms (|a| <= 1e-14·row max, nonzero) in climb's LP files: "
          f"{sum(r.get('lp_tiny_terms', 0) for r in rows)} in "
          f"{sum(1 for r in rows if r.get('lp_tiny_terms'))} of {n} files")
    print(f"climb's solutions in Pinocchio's world: max balance residual {fexp(mx('chk_balance_residual'), 0)} "
          f"(N, N·m), max cone violation {fexp(mx('chk_cone_violation'), 0)}·|f|, max torque mismatch "
          f"{fexp(mx('chk_torque_vs_reported'), 0)} N·m, max contact position diff "
          f"{fexp(mx('chk_contact_position'), 0)} m")
    print(f"files: {args.workdir}")
    print("RESULT:", "all agree" if nbad == 0 else f"{nbad} stance(s) disagree or failed")
    if nerr:
        return 2
    return 1 if nbad else 0


if __name__ == "__main__":
    sys.exit(main())
