#!/usr/bin/env python3
"""GLPK against climb's simplex on the per-tick re-solve of the Lemur J1 force program.

    python benches/glpk_resolve.py [--climb PATH] [--batches 20] [--batch 2000]

(from the repository root, in a Python with `climb` (pip install ./python or the wheel),
`swiglpk` and `numpy`; PATH is the climb CLI, by default $CLIMB_BIN, target/release/climb or
`climb` on PATH.)

The program is the paper's LP (J1 = sum |tau_j|/tau_max, W = 0) of stance `feasible` of
holds/lemur_wall.yaml, as the CLI exports it (`climb check robots/lemur.urdf
holds/lemur_wall.yaml --stance feasible --objective torque --export-lp FILE`, CPLEX LP format,
every variable free and every bound written as a row). GLPK reads it with glp_read_lp; rows
with a single coefficient (`nonneg_*`, `limit_*`) are turned into column bounds and deleted, so
GLPK solves the same small LP climb does (the epigraph rows |tau| <= t stay rows: climb's
simplex instead splits tau = tau+ - tau-, see README "The force program"). Presolve off,
messages off. Every tick changes the desired base wrench: the right-hand side of the six
`balance_*` rows alternates between the original and original + w2, w2 = [3, -2, 8, 0.2,
-0.3, 0.1] (forces N, moments N*m, in the base velocity coordinates vx vy vz wx wy wz).

Timed, per solve (Python loop over swiglpk / climb calls; batches of the methods interleaved,
so that machine noise hits all of them alike):

  (a)  GLPK warm:   glp_set_row_bnds on the 6 balance rows + glp_simplex (primal, the
                    default), the previous basis and its factorisation kept;
  (a') GLPK warm, dual simplex (meth = GLP_DUALP), the natural method for a new right-hand
                    side (extra, for reference);
  (b)  GLPK reload: glp_load_matrix with the same values + the new bounds + glp_simplex: the
                    basis statuses are kept but the factorisation is rebuilt, as a control tick
                    whose Jacobians changed needs;
  (c)  GLPK cold:   glp_std_basis + the new bounds + glp_simplex;
  (e)  climb warm, wrench only: p.set_desired_wrench(w) + p.solve(): only the right-hand
                    side changes and climb keeps its factorisation, as (a) does (the
                    like-for-like of (a));
  (d)  climb warm:  climb.ForceProgram(..., variant="torque", solver="simplex"), then
                    p.update(base, q, w) + p.solve(): this recomputes the kinematics and every
                    coefficient from (base, q) each call and includes the Python call overhead,
                    so it is conservative for climb (it does more work than (a), about what (b)
                    does).

Two more rows split the warm figures: the 6 glp_set_row_bnds calls of (a) alone (the Python
and swig part of a GLPK tick) and climb's p.update alone (kinematics, coefficients, Python).

Prints machine info, GLPK's LP size, the objective of both solvers at w = 0 and at w2
(checked to agree within 1e-6 relative, also after every timed batch; exit 1 otherwise), then
a table of the median and mean over batches of the µs per solve, with GLPK pivots per solve,
and the ratios GLPK warm / climb warm (wrench only: the like-for-like), GLPK reload / climb
update+solve, and GLPK warm / climb update+solve.
"""

import argparse
import importlib.metadata
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
import swiglpk as glp

import climb

ROBOT = "robots/lemur.urdf"
HOLDS = "holds/lemur_wall.yaml"
STANCE = "feasible"
W2 = np.array([3.0, -2.0, 8.0, 0.2, -0.3, 0.1])
RTOL = 1e-6


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def climb_cli(arg):
    for cand in (arg, os.environ.get("CLIMB_BIN"), "target/release/climb"):
        if cand and os.path.isfile(cand) and os.access(cand, os.X_OK):
            return cand
    found = shutil.which("climb")
    if not found:
        sys.exit("no climb CLI: pass --climb PATH (or set CLIMB_BIN)")
    return found


def export_lp(cli, path):
    cmd = [cli, "check", ROBOT, HOLDS, "--stance", STANCE, "--objective", "torque",
           "--export-lp", path]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or not os.path.isfile(path):
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return " ".join(cmd)


class Glpk:
    """The exported LP in GLPK, single-variable rows made bounds, ready to re-solve."""

    def __init__(self, path, velocity_names):
        glp.glp_term_out(glp.GLP_OFF)
        lp = glp.glp_create_prob()
        if glp.glp_read_lp(lp, None, path) != 0:
            sys.exit(f"glp_read_lp could not read {path}")
        self.lp = lp
        self.rows_read, self.cols_read = glp.glp_get_num_rows(lp), glp.glp_get_num_cols(lp)
        self._rows_to_bounds()
        self.rows, self.cols = glp.glp_get_num_rows(lp), glp.glp_get_num_cols(lp)
        self.nnz = glp.glp_get_num_nz(lp)

        # The balance rows, in the order of the base velocity coordinates (w's order).
        names = {glp.glp_get_row_name(lp, i): i for i in range(1, self.rows + 1)}
        self.balance = []
        for v in velocity_names[:6]:
            i = names.get("balance_" + v)
            if i is None:
                sys.exit(f"no row balance_{v} in {path}")
            if glp.glp_get_row_type(lp, i) != glp.GLP_FX:
                sys.exit(f"row balance_{v} is not an equality")
            self.balance.append(i)
        self.rhs0 = np.array([glp.glp_get_row_lb(lp, i) for i in self.balance])

        # The whole matrix, to reload it as a tick with new Jacobians would.
        ne = self.nnz
        self.ia, self.ja, self.ar = glp.intArray(ne + 1), glp.intArray(ne + 1), glp.doubleArray(ne + 1)
        ind, val = glp.intArray(self.cols + 1), glp.doubleArray(self.cols + 1)
        k = 0
        for i in range(1, self.rows + 1):
            for t in range(1, glp.glp_get_mat_row(lp, i, ind, val) + 1):
                k += 1
                self.ia[k], self.ja[k], self.ar[k] = i, ind[t], val[t]
        assert k == ne

        self.parm = glp.glp_smcp()
        glp.glp_init_smcp(self.parm)
        self.parm.presolve = glp.GLP_OFF
        self.parm.msg_lev = glp.GLP_MSG_OFF
        self.dual = glp.glp_smcp()
        glp.glp_init_smcp(self.dual)
        self.dual.presolve = glp.GLP_OFF
        self.dual.msg_lev = glp.GLP_MSG_OFF
        self.dual.meth = glp.GLP_DUALP

    def _rows_to_bounds(self):
        lp = self.lp
        ind, val = glp.intArray(2), glp.doubleArray(2)
        inf = float("inf")
        gone = []
        for i in range(1, glp.glp_get_num_rows(lp) + 1):
            if glp.glp_get_mat_row(lp, i, None, None) != 1:
                continue
            glp.glp_get_mat_row(lp, i, ind, val)
            j, a = ind[1], val[1]
            rt = glp.glp_get_row_type(lp, i)
            rlo = glp.glp_get_row_lb(lp, i) if rt in (glp.GLP_LO, glp.GLP_DB, glp.GLP_FX) else -inf
            rup = glp.glp_get_row_ub(lp, i) if rt in (glp.GLP_UP, glp.GLP_DB, glp.GLP_FX) else inf
            lo, up = (rlo / a, rup / a) if a > 0 else (rup / a, rlo / a)   # a*x in [rlo, rup]
            ct = glp.glp_get_col_type(lp, j)
            clo = glp.glp_get_col_lb(lp, j) if ct in (glp.GLP_LO, glp.GLP_DB, glp.GLP_FX) else -inf
            cup = glp.glp_get_col_ub(lp, j) if ct in (glp.GLP_UP, glp.GLP_DB, glp.GLP_FX) else inf
            lo, up = max(lo, clo) + 0.0, min(up, cup) + 0.0      # + 0.0: no -0.0 bounds
            if lo > up:
                sys.exit(f"row {glp.glp_get_row_name(lp, i)} makes column {j} empty")
            if lo == -inf and up == inf:
                kind = glp.GLP_FR
            elif up == inf:
                kind = glp.GLP_LO
            elif lo == -inf:
                kind = glp.GLP_UP
            elif lo == up:
                kind = glp.GLP_FX
            else:
                kind = glp.GLP_DB
            glp.glp_set_col_bnds(lp, j, kind, 0.0 if lo == -inf else lo, 0.0 if up == inf else up)
            gone.append(i)
        if gone:
            idx = glp.intArray(len(gone) + 1)
            for k, i in enumerate(gone, 1):
                idx[k] = i
            glp.glp_del_rows(lp, len(gone), idx)

    def set_rhs(self, rhs):
        for i, b in zip(self.balance, rhs):
            glp.glp_set_row_bnds(self.lp, i, glp.GLP_FX, b, b)

    def solve(self, parm=None):
        if glp.glp_simplex(self.lp, parm or self.parm) != 0 or glp.glp_get_status(self.lp) != glp.GLP_OPT:
            sys.exit("GLPK did not solve the program")
        return glp.glp_get_obj_val(self.lp)


def agree(a, b):
    return abs(a - b) <= RTOL * max(1.0, abs(a), abs(b))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--climb", help="the climb CLI (default: $CLIMB_BIN, target/release/climb, PATH)")
    ap.add_argument("--batches", type=int, default=20)
    ap.add_argument("--batch", type=int, default=2000, help="solves per batch (even)")
    args = ap.parse_args()
    n = args.batch + args.batch % 2          # even: every batch ends at w = 0

    print(f"python {platform.python_version()} ({sys.executable})")
    print(f"swiglpk {importlib.metadata.version('swiglpk')}, GLPK {glp.glp_version()}; "
          f"climb {importlib.metadata.version('climb')} ({os.path.dirname(climb.__file__)})")
    print(f"CPU: {cpu_model()}, {os.cpu_count()} logical; load average "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")

    # climb's program and the stance's configuration.
    model = climb.Model.from_urdf(ROBOT)
    holds = climb.HoldSet.from_yaml(HOLDS)
    ctl = climb.CfcController(model, holds, stance=STANCE, centering=0.0)
    base, q = ctl.start_base, ctl.start_q
    prog = climb.ForceProgram(model, holds, stance=STANCE, variant="torque", solver="simplex")
    w0, w2 = np.zeros(6), W2.copy()

    def climb_obj(w):
        prog.update(base, q, w)
        if prog.solve() != "solved":
            sys.exit(f"climb did not solve the program at w = {w}")
        return prog.objective

    # GLPK's program, from the CLI's export.
    cli = climb_cli(args.climb)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "lemur_feasible.lp")
        cmd = export_lp(cli, path)
        g = Glpk(path, model.velocity_names)
    print(f"LP: {cmd}")
    print(f"GLPK reads {g.rows_read} rows x {g.cols_read} columns; single-variable rows made "
          f"bounds: solves {g.rows} rows x {g.cols} columns, {g.nnz} nonzeros")

    rhs = [g.rhs0, g.rhs0 + w2]                # tick k uses rhs[(k + 1) % 2]: w2, 0, w2, ...
    ws = [w0, w2]
    ref = []
    ok = True
    for k in range(2):
        g.set_rhs(rhs[k])
        go = g.solve()
        co = climb_obj(ws[k])
        ref.append(go)
        same = agree(go, co)
        ok &= same
        print(f"objective at w = {'0 ' if k == 0 else 'w2'}: GLPK {go:.10f}  climb {co:.10f}  "
              f"rel diff {abs(go - co) / abs(go):.1e}  {'ok' if same else 'DISAGREE'}")
    if not ok:
        print("the objective values disagree", file=sys.stderr)
        return 1
    g.set_rhs(rhs[0])
    g.solve()
    climb_obj(w0)

    lp, parm, dual = g.lp, g.parm, g.dual
    set_row_bnds, simplex, FX = glp.glp_set_row_bnds, glp.glp_simplex, glp.GLP_FX
    bal = list(g.balance)
    rhs_l = [list(r) for r in rhs]
    seq = [(rhs_l[(k + 1) % 2]) for k in range(n)]
    wseq = [ws[(k + 1) % 2] for k in range(n)]
    ia, ja, ar, nnz = g.ia, g.ja, g.ar, g.nnz

    def warm(p):
        def run():
            bad = 0
            for r in seq:
                for i, b in zip(bal, r):
                    set_row_bnds(lp, i, FX, b, b)
                bad |= simplex(lp, p)
            return bad
        return run

    def reload():
        bad = 0
        for r in seq:
            glp.glp_load_matrix(lp, nnz, ia, ja, ar)
            for i, b in zip(bal, r):
                set_row_bnds(lp, i, FX, b, b)
            bad |= simplex(lp, parm)
        return bad

    def cold():
        bad = 0
        for r in seq:
            glp.glp_std_basis(lp)
            for i, b in zip(bal, r):
                set_row_bnds(lp, i, FX, b, b)
            bad |= simplex(lp, parm)
        return bad

    update, solve = prog.update, prog.solve

    def climb_warm():
        bad = 0
        for w in wseq:
            update(base, q, w)
            bad |= solve() != "solved"
        return bad

    set_wrench = prog.set_desired_wrench

    def climb_wrench():
        # The like-for-like of (a): only the right-hand side changes (the kinematics of the
        # last update kept), and climb keeps its factorisation as GLPK does.
        bad = 0
        for w in wseq:
            set_wrench(w)
            bad |= solve() != "solved"
        return bad

    def bounds_only():
        for r in seq:
            for i, b in zip(bal, r):
                set_row_bnds(lp, i, FX, b, b)
        set_row_bnds(lp, bal[0], FX, rhs_l[0][0], rhs_l[0][0])
        return simplex(lp, parm)            # once, so that the batch ends solved at w = 0

    def update_only():
        for w in wseq:
            update(base, q, w)
        return solve() != "solved"

    methods = [
        ("(a) GLPK warm (primal)", warm(parm), True),
        ("(a') GLPK warm (dual)", warm(dual), True),
        ("(b) GLPK reload", reload, True),
        ("(c) GLPK cold", cold, True),
        ("(d) climb warm (update+solve)", climb_warm, False),
        ("(e) climb warm (wrench+solve)", climb_wrench, False),
        ("  of (a): 6 set_row_bnds alone", bounds_only, True),
        ("  of (d): update alone", update_only, False),
    ]
    times = {m[0]: [] for m in methods}
    pivots = {m[0]: 0 for m in methods}
    for name, f, _ in methods:                 # warm-up, and a first correctness pass
        f()
    for _ in range(args.batches):
        for name, f, is_glpk in methods:
            it0 = glp.glp_get_it_cnt(lp)
            t0 = time.perf_counter()
            bad = f()
            dt = time.perf_counter() - t0
            if is_glpk:
                pivots[name] += glp.glp_get_it_cnt(lp) - it0
                obj = glp.glp_get_obj_val(lp) if glp.glp_get_status(lp) == glp.GLP_OPT else float("nan")
            else:
                obj = prog.objective
            if bad or not agree(obj, ref[0]):
                print(f"{name}: a solve failed or ended at {obj} (expected {ref[0]})", file=sys.stderr)
                return 1
            times[name].append(dt / n * 1e6)

    print(f"\n{args.batches} batches x {n} solves, w alternating w2 / 0; µs per solve "
          f"(median and mean over batches, min-max)")
    print(f"{'what':32} {'µs median':>10} {'µs mean':>9} {'min-max':>13} {'pivots/solve':>13}")
    for name, _, is_glpk in methods:
        t = times[name]
        piv = f"{pivots[name] / (args.batches * n):.2f}" if is_glpk else "-"
        print(f"{name:32} {statistics.median(t):10.2f} {statistics.mean(t):9.2f} "
              f"{min(t):6.1f}-{max(t):<6.1f} {piv:>13}")
    med = {k: statistics.median(v) for k, v in times.items()}
    mean = {k: statistics.mean(v) for k, v in times.items()}
    for g, c in (("(a) GLPK warm (primal)", "(e) climb warm (wrench+solve)"),
                 ("(a') GLPK warm (dual)", "(e) climb warm (wrench+solve)"),
                 ("(b) GLPK reload", "(d) climb warm (update+solve)"),
                 ("(a) GLPK warm (primal)", "(d) climb warm (update+solve)")):
        print(f"{g} / {c}: median {med[g] / med[c]:.2f}x, mean {mean[g] / mean[c]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
