//! A dense, warm-started, bounded-variable primal simplex for the linear force programs of a
//! control tick: `min cᵀx s.t. A·x = b` (equality rows), `A·x ≤ b` (inequality rows), `x`
//! free, in the same compressed-column form as [`Solver`](super::Solver) takes.
//!
//! Why by hand: a control tick re-solves a small LP (Lemur: 18 rows, 40 columns) whose numbers
//! move a little between ticks. clarabel is an interior-point method: it cannot warm-start,
//! spends ~9 factorisations of the KKT system per solve (150 µs on Lemur) and allocates on
//! every solve (its timers), and no maintained Rust LP crate (microlp, good_lp's backends,
//! highs) re-solves allocation-free from the previous basis. This is the textbook method
//! (the paper's own controller used GLPK's simplex), kept small:
//!
//! - Inequality rows with one constant coefficient in their pattern become bounds of their
//!   variable; every other row gets a logical variable (`[0, 0]` for equalities, `[0, ∞)` for
//!   inequalities), so the first basis is the identity.
//! - The basis inverse is kept explicitly (the bases are small and dense) and updated by
//!   one Gauss–Jordan pivot per iteration; it is recomputed from scratch at the start of a
//!   solve whose matrix changed (kept when only `b` or `c` moved), every [`REFACTOR`]
//!   pivots, and before an optimum is accepted after more than a few pivots (after fewer,
//!   the basic values are recomputed on the updated inverse); singleton columns (logicals,
//!   split torques) are eliminated first, so only the rest of the basis is inverted densely.
//! - One composite phase: while some basic variable is out of its bounds the cost is the
//!   gradient of the sum of infeasibilities (phase 1), then `c` (phase 2). A warm basis that
//!   the new numbers left slightly infeasible is repaired by a few phase-1 pivots.
//! - Dantzig pricing, the two-pass ratio test of Harris with bound flips, Bland's rule after a
//!   run of degenerate pivots (anti-cycling), and an iteration cap.
//!
//! Every buffer is allocated in [`Simplex::new`]; [`Simplex::solve`] does not allocate.

use super::Status;

/// Pivots between two fresh inversions of the basis.
pub const REFACTOR: usize = 32;

/// Pivots since the last fresh inversion beyond which an optimum is confirmed on a fresh
/// inverse (fewer: on the updated one, its basic values recomputed).
const CONFIRM_FRESH: usize = 4;

/// Degenerate pivots in a row before Bland's rule takes over.
const DEGENERATE_RUN: usize = 30;

/// Tolerances and limits of the simplex.
#[derive(Clone, Debug, PartialEq)]
pub struct SimplexSettings {
    /// Largest bound violation of a basic variable still taken as feasible, relative to
    /// `1 + max |b|` (default 1e-9).
    pub primal_tolerance: f64,
    /// Smallest reduced cost taken as an improving direction (default 1e-9).
    pub dual_tolerance: f64,
    /// Smallest pivot element (default 1e-9).
    pub pivot_tolerance: f64,
    /// Iteration limit (default: 50 × (rows + columns)).
    pub max_iterations: Option<usize>,
}

impl Default for SimplexSettings {
    fn default() -> Self {
        SimplexSettings {
            primal_tolerance: 1e-9,
            dual_tolerance: 1e-9,
            pivot_tolerance: 1e-9,
            max_iterations: None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Basic,
    AtLower,
    AtUpper,
    /// Nonbasic free variable, held at zero.
    Zero,
}

/// The simplex over one fixed pattern (see the module docs).
#[derive(Clone, Debug)]
pub struct Simplex {
    /// Working rows (equalities and general inequalities).
    m: usize,
    /// Structural columns.
    n: usize,
    /// Program row of each working row.
    row_src: Vec<usize>,
    /// Working row is an equality.
    row_eq: Vec<bool>,
    /// Structural column `j`'s entries: `col_start[j]..col_start[j + 1]` into `ent_row`
    /// (working row) and `ent_src` (index into the caller's values).
    col_start: Vec<usize>,
    ent_row: Vec<usize>,
    ent_src: Vec<usize>,
    /// Bound rows: `(column, value index, program row)` for `a·x_col ≤ b`.
    bound_rows: Vec<(usize, usize, usize)>,
    lo: Vec<f64>,
    up: Vec<f64>,
    x: Vec<f64>,
    state: Vec<State>,
    /// Basic column of each working row position.
    head: Vec<usize>,
    /// Basis inverse, row-major `m × m`.
    binv: Vec<f64>,
    /// Scratch for the inversion.
    bmat: Vec<f64>,
    /// The inversion's split into singleton and general columns (see `invert`): per row its
    /// singleton position, per position its row and value, the general positions, the
    /// uncovered rows and each row's index among them, `B[row, C]` of singleton rows, and
    /// `C_R⁻¹`.
    row_single: Vec<usize>,
    pos_row: Vec<usize>,
    pos_d: Vec<f64>,
    cpos: Vec<usize>,
    crow: Vec<usize>,
    crow_index: Vec<usize>,
    bsing: Vec<f64>,
    cinv: Vec<f64>,
    rhs: Vec<f64>,
    y: Vec<f64>,
    alpha: Vec<f64>,
    cb: Vec<f64>,
    /// The values of the last solve's column entries (copied from the caller).
    val: Vec<f64>,
    /// `binv` is the inverse of the basis `head` over `val` (the last solve ended optimal or
    /// infeasible): a solve with the same values keeps it.
    factored: bool,
    /// Pivots applied to `binv` since it was last inverted from scratch.
    updates: usize,
    settings: SimplexSettings,
    iterations: usize,
    status: Status,
}

impl Simplex {
    /// Sets up the simplex for `m_total` program rows of which the first `n_eq` are
    /// equalities and the rest inequalities `A·x ≤ b`, over the columns of `A` given by
    /// `colptr`/`rowval` (compressed columns). `const_entry[k]` says that entry `k` of the
    /// pattern has a constant value: an inequality row with a single, constant entry becomes a
    /// bound of its variable.
    pub fn new(
        m_total: usize,
        n_eq: usize,
        colptr: &[usize],
        rowval: &[usize],
        const_entry: &[bool],
        settings: SimplexSettings,
    ) -> Simplex {
        let n = colptr.len() - 1;
        let mut count = vec![0usize; m_total];
        let mut only = vec![usize::MAX; m_total];
        for (k, &r) in rowval.iter().enumerate() {
            count[r] += 1;
            only[r] = k;
        }
        let mut col_of = vec![0usize; rowval.len()];
        for j in 0..n {
            for k in colptr[j]..colptr[j + 1] {
                col_of[k] = j;
            }
        }
        let mut work = vec![usize::MAX; m_total];
        let mut row_src = Vec::new();
        let mut row_eq = Vec::new();
        let mut bound_rows = Vec::new();
        for r in 0..m_total {
            let bound = r >= n_eq && count[r] == 1 && const_entry[only[r]];
            if bound {
                bound_rows.push((col_of[only[r]], only[r], r));
            } else {
                work[r] = row_src.len();
                row_src.push(r);
                row_eq.push(r < n_eq);
            }
        }
        let m = row_src.len();
        let mut col_start = vec![0usize; n + 1];
        let mut ent_row = Vec::new();
        let mut ent_src = Vec::new();
        for j in 0..n {
            for k in colptr[j]..colptr[j + 1] {
                if work[rowval[k]] != usize::MAX {
                    ent_row.push(work[rowval[k]]);
                    ent_src.push(k);
                }
            }
            col_start[j + 1] = ent_row.len();
        }
        let mut s = Simplex {
            m,
            n,
            row_src,
            row_eq,
            col_start,
            ent_row,
            ent_src,
            bound_rows,
            lo: vec![f64::NEG_INFINITY; n + m],
            up: vec![f64::INFINITY; n + m],
            x: vec![0.0; n + m],
            state: vec![State::Zero; n + m],
            head: vec![0; m],
            binv: vec![0.0; m * m],
            bmat: vec![0.0; m * m],
            row_single: vec![usize::MAX; m],
            pos_row: vec![usize::MAX; m],
            pos_d: vec![0.0; m],
            cpos: vec![0; m],
            crow: vec![0; m],
            crow_index: vec![0; m],
            bsing: vec![0.0; m * m],
            cinv: vec![0.0; m * m],
            rhs: vec![0.0; m],
            y: vec![0.0; m],
            alpha: vec![0.0; m],
            cb: vec![0.0; m],
            val: vec![0.0; rowval.len()],
            factored: false,
            updates: 0,
            settings,
            iterations: 0,
            status: Status::Failed,
        };
        s.slack_basis();
        s
    }

    /// Working rows and structural columns (the size of the basis and of the pricing).
    pub fn dimensions(&self) -> (usize, usize) {
        (self.m, self.n)
    }

    /// Pivots of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Status of the last solve.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The structural solution of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.x[..self.n]
    }

    /// Forgets the warm basis: the next solve starts from the logical basis.
    pub fn reset(&mut self) {
        self.slack_basis();
    }

    fn slack_basis(&mut self) {
        self.factored = false;
        for j in 0..self.n {
            self.state[j] = State::AtLower;
        }
        for r in 0..self.m {
            self.head[r] = self.n + r;
            self.state[self.n + r] = State::Basic;
        }
    }

    /// Solves `min cᵀx` with the pattern's values `values` (one per entry of `rowval`, in
    /// order), right-hand sides `b` (one per program row) and costs `c`, starting from the
    /// last solve's basis. Does not allocate.
    pub fn solve(&mut self, values: &[f64], b: &[f64], c: &[f64]) -> Status {
        self.iterations = 0;
        self.status = self.run(values, b, c);
        if self.status == Status::Failed {
            // Leave a clean start for the next call.
            self.slack_basis();
        }
        self.status
    }

    fn run(&mut self, values: &[f64], b: &[f64], c: &[f64]) -> Status {
        let (m, n) = (self.m, self.n);
        // Branch-free folds (vectorised): a solve's fixed costs are most of a warm re-solve.
        let finite = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
        if !(finite(values) && finite(b) && finite(c)) {
            return Status::Failed;
        }
        // Feasibility relative to the size of the equality right-hand sides (the balance:
        // forces of a 90 kg robot are held to the same relative accuracy as a 7 kg one's).
        // Not of the inequalities': a hold limit of 1e9 N that never binds must not loosen
        // the tolerance to 1 N (it did, and the min-max ratio came out 0.44 for 0.133).
        let eq_max = (0..self.m)
            .filter(|&r| self.row_eq[r])
            .fold(0.0f64, |a, r| a.max(b[self.row_src[r]].abs()));
        let scale = 1.0
            + if eq_max > 0.0 {
                eq_max
            } else {
                b.iter().fold(0.0f64, |a, v| a.max(v.abs()))
            };
        let tol = self.settings.primal_tolerance * scale;
        // The matrix unchanged (only b or c moved: a desired wrench, a bound, a cost): the
        // last inverse still holds, as a simplex keeps its factorisation.
        let keep = self.factored
            && self
                .val
                .iter()
                .zip(values)
                .fold(true, |same, (a, b)| same & (a.to_bits() == b.to_bits()));
        self.factored = false;
        self.val.copy_from_slice(values);
        // Bounds.
        for j in 0..n {
            self.lo[j] = f64::NEG_INFINITY;
            self.up[j] = f64::INFINITY;
        }
        for &(j, k, r) in &self.bound_rows {
            let a = values[k];
            let bound = b[r] / a;
            if a > 0.0 {
                self.up[j] = self.up[j].min(bound);
            } else if a < 0.0 {
                self.lo[j] = self.lo[j].max(bound);
            } else if b[r] < -tol {
                return Status::Infeasible;
            }
        }
        for j in 0..n {
            if self.lo[j] > self.up[j] + tol {
                return Status::Infeasible;
            }
            if self.lo[j] > self.up[j] {
                self.up[j] = self.lo[j];
            }
        }
        for r in 0..m {
            self.lo[n + r] = 0.0;
            self.up[n + r] = if self.row_eq[r] { 0.0 } else { f64::INFINITY };
            self.rhs[r] = b[self.row_src[r]];
        }
        // Nonbasic values at (possibly moved) bounds.
        for j in 0..n + m {
            if self.state[j] != State::Basic {
                self.place_nonbasic(j);
            }
        }
        if !keep && !self.invert() {
            self.slack_basis();
            for j in 0..n + m {
                if self.state[j] != State::Basic {
                    self.place_nonbasic(j);
                }
            }
            if !self.invert() {
                return Status::Failed;
            }
        }
        self.basic_values();
        let limit = self.settings.max_iterations.unwrap_or(50 * (m + n + 1));
        let mut degenerate = 0;
        // Basic values straight from a fresh inverse (no pivot since).
        let mut fresh = true;
        loop {
            if self.iterations >= limit {
                return Status::Failed;
            }
            // Phase: the infeasibility gradient of the basic variables, or the real costs.
            let mut phase1 = false;
            for r in 0..m {
                let j = self.head[r];
                let v = self.x[j];
                self.cb[r] = if v < self.lo[j] - tol {
                    phase1 = true;
                    -1.0
                } else if v > self.up[j] + tol {
                    phase1 = true;
                    1.0
                } else {
                    0.0
                };
            }
            if !phase1 {
                for r in 0..m {
                    let j = self.head[r];
                    self.cb[r] = if j < n { c[j] } else { 0.0 };
                }
            }
            // y = B⁻ᵀ c_B = Σ_r c_B[r] · (row r of B⁻¹): contiguous rows, zero costs skipped
            // (the edge weights of J1 cost nothing).
            self.y.fill(0.0);
            for r in 0..m {
                let c = self.cb[r];
                if c != 0.0 {
                    let row = &self.binv[r * m..(r + 1) * m];
                    for (y, b) in self.y.iter_mut().zip(row) {
                        *y += c * b;
                    }
                }
            }
            // Pricing.
            let bland = degenerate >= DEGENERATE_RUN;
            let mut best = None;
            let mut best_score = 0.0;
            for j in 0..n + m {
                let st = self.state[j];
                if st == State::Basic || self.lo[j] == self.up[j] {
                    continue;
                }
                let cj = if phase1 || j >= n { 0.0 } else { c[j] };
                let d = cj - self.column_dot(j);
                let dir = match st {
                    State::AtLower if d < -self.settings.dual_tolerance => 1.0,
                    State::AtUpper if d > self.settings.dual_tolerance => -1.0,
                    State::Zero if d.abs() > self.settings.dual_tolerance => -d.signum(),
                    _ => continue,
                };
                if bland {
                    best = Some((j, dir));
                    break;
                }
                if d.abs() > best_score {
                    best_score = d.abs();
                    best = Some((j, dir));
                }
            }
            let Some((q, dir)) = best else {
                // Optimal for the current phase: confirm once with basic values recomputed
                // from the basis (on a fresh inverse after more than a few pivots).
                if !fresh {
                    if self.updates > CONFIRM_FRESH && !self.invert() {
                        return Status::Failed;
                    }
                    self.basic_values();
                    fresh = true;
                    continue;
                }
                self.factored = true;
                return if phase1 {
                    Status::Infeasible
                } else {
                    Status::Solved { almost: false }
                };
            };
            fresh = false;
            self.ftran(q);
            // Ratio test (Harris, two passes) with the entering variable's bound flip.
            let flip = self.up[q] - self.lo[q];
            let ptol = self.settings.pivot_tolerance;
            let mut t_harris = f64::INFINITY;
            for r in 0..m {
                if let Some((_, relaxed, _)) = self.ratio(r, dir, ptol, tol) {
                    t_harris = t_harris.min(relaxed);
                }
            }
            let mut leave = None;
            let mut leave_upper = false;
            let mut step = f64::INFINITY;
            if flip <= t_harris {
                step = flip;
            } else if t_harris.is_finite() {
                let mut best_pivot = 0.0;
                for r in 0..m {
                    if let Some((t, _, upper)) = self.ratio(r, dir, ptol, tol) {
                        let a = self.alpha[r].abs();
                        let pick = if bland {
                            t <= t_harris
                                && leave.is_none_or(|l: usize| self.head[r] < self.head[l])
                        } else {
                            t <= t_harris && a > best_pivot
                        };
                        if pick {
                            best_pivot = a;
                            leave = Some(r);
                            leave_upper = upper;
                            step = t.max(0.0);
                        }
                    }
                }
            }
            if !step.is_finite() {
                // Unbounded in phase 2 (or a numerical dead end in phase 1).
                return Status::Failed;
            }
            self.iterations += 1;
            degenerate = if step <= 1e-12 { degenerate + 1 } else { 0 };
            // Move.
            self.x[q] += dir * step;
            for r in 0..m {
                let j = self.head[r];
                self.x[j] -= dir * step * self.alpha[r];
            }
            match leave {
                None => {
                    self.state[q] = if dir > 0.0 {
                        self.x[q] = self.up[q];
                        State::AtUpper
                    } else {
                        self.x[q] = self.lo[q];
                        State::AtLower
                    };
                }
                Some(p) => {
                    let out = self.head[p];
                    if leave_upper {
                        self.x[out] = self.up[out];
                        self.state[out] = State::AtUpper;
                    } else {
                        self.x[out] = self.lo[out];
                        self.state[out] = State::AtLower;
                    }
                    self.pivot(p);
                    self.head[p] = q;
                    self.state[q] = State::Basic;
                    self.updates += 1;
                    if self.updates >= REFACTOR {
                        if !self.invert() {
                            return Status::Failed;
                        }
                        self.basic_values();
                    }
                }
            }
        }
    }

    /// The ratio of basic row `r` along the entering direction: the exact and relaxed steps
    /// to the bound it moves to and whether that is its upper bound, or `None` when it does
    /// not block.
    fn ratio(&self, r: usize, dir: f64, ptol: f64, tol: f64) -> Option<(f64, f64, bool)> {
        let a = self.alpha[r];
        if a.abs() <= ptol {
            return None;
        }
        let j = self.head[r];
        let (v, l, u) = (self.x[j], self.lo[j], self.up[j]);
        let rate = -dir * a;
        if rate < 0.0 {
            let (bound, upper) = if v > u + tol {
                (u, true)
            } else if v >= l - tol && l.is_finite() {
                (l, false)
            } else {
                return None;
            };
            Some(((v - bound) / -rate, (v - bound + tol) / -rate, upper))
        } else {
            let (bound, upper) = if v < l - tol {
                (l, false)
            } else if v <= u + tol && u.is_finite() {
                (u, true)
            } else {
                return None;
            };
            Some(((bound - v) / rate, (bound - v + tol) / rate, upper))
        }
    }

    #[inline]
    fn place_nonbasic(&mut self, j: usize) {
        let (l, u) = (self.lo[j], self.up[j]);
        let st = match self.state[j] {
            State::AtUpper if u.is_finite() => State::AtUpper,
            _ if l.is_finite() => State::AtLower,
            _ if u.is_finite() => State::AtUpper,
            _ => State::Zero,
        };
        self.state[j] = st;
        self.x[j] = match st {
            State::AtLower => l,
            State::AtUpper => u,
            _ => 0.0,
        };
    }

    /// `a_jᵀ y` for column `j` (structural or logical).
    fn column_dot(&self, j: usize) -> f64 {
        if j >= self.n {
            return self.y[j - self.n];
        }
        let mut s = 0.0;
        for e in self.col_start[j]..self.col_start[j + 1] {
            s += self.val[self.ent_src[e]] * self.y[self.ent_row[e]];
        }
        s
    }

    /// `alpha = B⁻¹ a_q`.
    fn ftran(&mut self, q: usize) {
        let m = self.m;
        if q >= self.n {
            let k = q - self.n;
            for r in 0..m {
                self.alpha[r] = self.binv[r * m + k];
            }
            return;
        }
        self.alpha.fill(0.0);
        for e in self.col_start[q]..self.col_start[q + 1] {
            let (k, a) = (self.ent_row[e], self.val[self.ent_src[e]]);
            for r in 0..m {
                self.alpha[r] += self.binv[r * m + k] * a;
            }
        }
    }

    /// Basis change in row `p` with pivot column `alpha` (row operations on contiguous rows
    /// of the inverse).
    fn pivot(&mut self, p: usize) {
        let m = self.m;
        let alpha = &self.alpha;
        let inv = 1.0 / alpha[p];
        let (before, rest) = self.binv.split_at_mut(p * m);
        let (prow, after) = rest.split_at_mut(m);
        for v in prow.iter_mut() {
            *v *= inv;
        }
        let rows = before
            .chunks_exact_mut(m)
            .zip(&alpha[..p])
            .chain(after.chunks_exact_mut(m).zip(&alpha[p + 1..]));
        for (row, &a) in rows {
            if a != 0.0 {
                for (x, y) in row.iter_mut().zip(prow.iter()) {
                    *x -= a * y;
                }
            }
        }
    }

    /// `x_B = B⁻¹ (b − N x_N)`.
    fn basic_values(&mut self) {
        let (m, n) = (self.m, self.n);
        // r = b − N x_N, in `cb` as scratch.
        self.cb.copy_from_slice(&self.rhs);
        for j in 0..n + m {
            if self.state[j] == State::Basic || self.x[j] == 0.0 {
                continue;
            }
            let xj = self.x[j];
            if j >= n {
                self.cb[j - n] -= xj;
            } else {
                for e in self.col_start[j]..self.col_start[j + 1] {
                    self.cb[self.ent_row[e]] -= self.val[self.ent_src[e]] * xj;
                }
            }
        }
        for r in 0..m {
            let row = &self.binv[r * m..(r + 1) * m];
            let s: f64 = row.iter().zip(&self.cb).map(|(a, b)| a * b).sum();
            self.x[self.head[r]] = s;
        }
    }

    /// Inverts the basis from scratch; false when it is singular.
    ///
    /// The bases of force programs are mostly singleton columns (logicals, split torques,
    /// bounds' slacks: one nonzero each). With the positions `S` of singleton columns (each in
    /// a row of its own, `B[ρ(p), p] = d_p`) and the rest `C` square on the rows `R` that no
    /// singleton covers, `B x = y` splits into `x_C = C_R⁻¹ y_R` and
    /// `x_p = (y_ρ(p) − B[ρ(p), C] x_C) / d_p`: only `C_R` is inverted (Gauss–Jordan, partial
    /// pivoting), `2c³ + s·c²` operations for `2m³` (Lemur's J1 basis: c ≈ 10 of 18).
    /// Anything else falls back to the dense inversion.
    fn invert(&mut self) -> bool {
        let ok = self.invert_structured();
        if ok {
            self.updates = 0;
        }
        ok
    }

    fn invert_structured(&mut self) -> bool {
        let m = self.m;
        // Singleton positions and their rows (`usize::MAX`: a general column).
        self.row_single.fill(usize::MAX);
        let mut s = 0;
        for pos in 0..m {
            let j = self.head[pos];
            let (row, d) = if j >= self.n {
                (j - self.n, 1.0)
            } else {
                let mut found = (usize::MAX, 0.0);
                let mut count = 0;
                for e in self.col_start[j]..self.col_start[j + 1] {
                    let v = self.val[self.ent_src[e]];
                    if v != 0.0 {
                        count += 1;
                        found = (self.ent_row[e], v);
                    }
                }
                if count != 1 {
                    self.pos_row[pos] = usize::MAX;
                    continue;
                }
                found
            };
            if d.abs() < 1e-11 || self.row_single[row] != usize::MAX {
                self.pos_row[pos] = usize::MAX;
                continue;
            }
            self.row_single[row] = pos;
            self.pos_row[pos] = row;
            self.pos_d[pos] = d;
            s += 1;
        }
        let c = m - s;
        if s == 0 || 2 * c > m + m / 2 {
            return self.invert_dense();
        }
        // The general positions and the uncovered rows, in order.
        let (mut nc, mut nr) = (0, 0);
        for pos in 0..m {
            if self.pos_row[pos] == usize::MAX {
                self.cpos[nc] = pos;
                nc += 1;
            }
        }
        for row in 0..m {
            if self.row_single[row] == usize::MAX {
                self.crow_index[row] = nr;
                self.crow[nr] = row;
                nr += 1;
            } else {
                self.crow_index[row] = usize::MAX;
            }
        }
        if nc != c || nr != c {
            return self.invert_dense();
        }
        // C_R (c × c, row-major in `bmat`) and, for the singleton rows, B[ρ(p), C] (row
        // `ρ(p)` of the m × c `bsing`).
        self.bmat[..c * c].fill(0.0);
        self.bsing[..m * c].fill(0.0);
        for (k, &pos) in self.cpos[..c].iter().enumerate() {
            let j = self.head[pos];
            if j >= self.n {
                let row = j - self.n;
                match self.crow_index[row] {
                    usize::MAX => self.bsing[row * c + k] = 1.0,
                    i => self.bmat[i * c + k] = 1.0,
                }
            } else {
                for e in self.col_start[j]..self.col_start[j + 1] {
                    let row = self.ent_row[e];
                    let v = self.val[self.ent_src[e]];
                    match self.crow_index[row] {
                        usize::MAX => self.bsing[row * c + k] += v,
                        i => self.bmat[i * c + k] += v,
                    }
                }
            }
        }
        // C_R⁻¹ into `cinv` (c × c): rows are general positions (in `cpos` order), columns
        // uncovered rows (in `crow` order).
        if !gauss_jordan(&mut self.bmat[..c * c], &mut self.cinv[..c * c], c) {
            return false;
        }
        self.binv.fill(0.0);
        for (k, &pos) in self.cpos[..c].iter().enumerate() {
            for (i, &row) in self.crow[..c].iter().enumerate() {
                self.binv[pos * m + row] = self.cinv[k * c + i];
            }
        }
        for pos in 0..m {
            let row = self.pos_row[pos];
            if row == usize::MAX {
                continue;
            }
            let inv = 1.0 / self.pos_d[pos];
            self.binv[pos * m + row] = inv;
            // acc = B[ρ(p), C] · C_R⁻¹, row by row of C_R⁻¹ (contiguous), zeros skipped
            // (`alpha` is scratch here: every pivot recomputes it).
            let acc = &mut self.alpha[..c];
            acc.fill(0.0);
            for k in 0..c {
                let f = self.bsing[row * c + k];
                if f != 0.0 {
                    for (a, v) in acc.iter_mut().zip(&self.cinv[k * c..(k + 1) * c]) {
                        *a += f * v;
                    }
                }
            }
            for (&r, a) in self.crow[..c].iter().zip(acc.iter()) {
                self.binv[pos * m + r] = -inv * a;
            }
        }
        true
    }

    /// Inverts the basis from scratch (Gauss–Jordan, partial pivoting); false when it is
    /// singular.
    fn invert_dense(&mut self) -> bool {
        let m = self.m;
        self.bmat.fill(0.0);
        for (pos, &j) in self.head.iter().enumerate() {
            if j >= self.n {
                self.bmat[(j - self.n) * m + pos] = 1.0;
            } else {
                for e in self.col_start[j]..self.col_start[j + 1] {
                    self.bmat[self.ent_row[e] * m + pos] = self.val[self.ent_src[e]];
                }
            }
        }
        gauss_jordan(&mut self.bmat, &mut self.binv, m)
    }
}

/// `inv = a⁻¹` for the row-major `k × k` matrix `a` (destroyed), by Gauss–Jordan with
/// partial pivoting on `[a | I]`; false when a pivot is below 1e-11 (singular). Column `p` of
/// `a` becomes row `p` of `inv`.
fn gauss_jordan(a: &mut [f64], inv: &mut [f64], m: usize) -> bool {
    inv.fill(0.0);
    for r in 0..m {
        inv[r * m + r] = 1.0;
    }
    for k in 0..m {
        let mut p = k;
        let mut best = a[k * m + k].abs();
        for r in k + 1..m {
            let v = a[r * m + k].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        if best < 1e-11 {
            return false;
        }
        if p != k {
            for c in 0..m {
                a.swap(p * m + c, k * m + c);
                inv.swap(p * m + c, k * m + c);
            }
        }
        let piv = 1.0 / a[k * m + k];
        for c in 0..m {
            a[k * m + c] *= piv;
            inv[k * m + c] *= piv;
        }
        for r in 0..m {
            let f = a[r * m + k];
            if r == k || f == 0.0 {
                continue;
            }
            for c in 0..m {
                a[r * m + c] -= f * a[k * m + c];
                inv[r * m + c] -= f * inv[k * m + c];
            }
        }
    }
    true
}
