//! The program builder: variables (with costs and names), rows as sparse entries whose
//! coefficients and right-hand sides are *recipes* evaluated at every update (constants,
//! entries of `Jᵢᵀ Fᵢ`, gravity, wrenches), and the one compressed-column layout that both
//! solvers read. Every variable a variant makes is handed back as a typed handle
//! ([`VarId`], [`VarRange`]); readers find variables through them, never by name.

use std::ops::Range;

use super::cones::ContactCone;
use crate::solve::ConeBlock;

/// A variable of a force program (a column), as handed back by the builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VarId(pub(crate) usize);

impl VarId {
    /// The column index.
    pub fn index(self) -> usize {
        self.0
    }
}

/// A contiguous run of variables (a contact's cone variables, its slack generators).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct VarRange {
    pub(crate) start: usize,
    pub(crate) end: usize,
}

impl VarRange {
    /// The column indices.
    pub fn columns(&self) -> Range<usize> {
        self.start..self.end
    }
    /// Number of variables.
    pub fn len(&self) -> usize {
        self.end - self.start
    }
    /// Whether the run is empty.
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
    /// The values of these variables in a solution `x`.
    pub fn values<'a>(&self, x: &'a [f64]) -> &'a [f64] {
        &x[self.start..self.end]
    }
}

/// A coefficient of `A`, evaluated each update.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Coef {
    Const(f64),
    /// `scale · (Jᵢᵀ Fᵢ)[q, gen]`.
    G {
        contact: usize,
        q: usize,
        gen: usize,
        scale: f64,
    },
    /// `−μ·ρ·n_k` of an exact cone's first row.
    MuN {
        contact: usize,
        k: usize,
    },
}

/// Where an entry of `b` takes its numbers from.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Src {
    /// Generalized gravity `g[i]`.
    Gq(usize),
    /// `Σ Jᵢᵀ f0ᵢ` (the adhesion offsets) at `i`.
    F0q(usize),
    /// Desired base wrench (base coordinates).
    Wdes(usize),
    /// External base wrench (base coordinates).
    Wext(usize),
    /// The program's torque-limit scale (1 unless set).
    TorqueScale,
    /// Contact `i`'s normal-force limit (its hold's, or one set per solve).
    NormalLimit(usize),
    /// The least normal force asked of contact `i` (set per solve; 0 unless set).
    LeastNormal(usize),
}

/// A right-hand side: a constant plus up to three scaled sources.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rhs {
    pub(crate) constant: f64,
    pub(crate) terms: [(Src, f64); 3],
    pub(crate) len: usize,
}

impl Rhs {
    pub(crate) fn c(v: f64) -> Rhs {
        Rhs {
            constant: v,
            terms: [(Src::Gq(0), 0.0); 3],
            len: 0,
        }
    }
    pub(crate) fn with(mut self, s: Src, k: f64) -> Rhs {
        self.terms[self.len] = (s, k);
        self.len += 1;
        self
    }
    /// The same sources with another constant.
    pub(crate) fn constant(self, c: f64) -> Rhs {
        Rhs {
            constant: c,
            ..self
        }
    }
}

/// How a row constrains `A·x` against `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RowKind {
    Eq,
    Le,
    Soc,
}

pub(crate) type Entries = Vec<(usize, Coef)>;

struct Row {
    kind: RowKind,
    name: String,
    entries: Entries,
    rhs: Rhs,
}

/// Variables, then rows as sparse entries; [`finish`](Self::finish) lays them out.
#[derive(Default)]
pub(crate) struct Builder {
    names: Vec<String>,
    cost: Vec<f64>,
    rows: Vec<Row>,
}

impl Builder {
    /// A new variable.
    pub(crate) fn var(&mut self, name: String, cost: f64) -> VarId {
        self.names.push(name);
        self.cost.push(cost);
        VarId(self.names.len() - 1)
    }
    /// Number of variables so far.
    pub(crate) fn num_vars(&self) -> usize {
        self.names.len()
    }
    /// A new row.
    pub(crate) fn row(&mut self, kind: RowKind, name: String, entries: Entries, rhs: Rhs) {
        self.rows.push(Row {
            kind,
            name,
            entries,
            rhs,
        });
    }
    /// The row `−v ≤ 0`, named `nonneg_<v>`.
    pub(crate) fn nonneg(&mut self, v: VarId) {
        let name = format!("nonneg_{}", self.names[v.0]);
        self.row(
            RowKind::Le,
            name,
            vec![(v.0, Coef::Const(-1.0))],
            Rhs::c(0.0),
        );
    }
    /// The row `v ≤ rhs`, named `limit_<v>`.
    pub(crate) fn upper_rhs(&mut self, v: VarId, rhs: Rhs) {
        let name = format!("limit_{}", self.names[v.0]);
        self.row(RowKind::Le, name, vec![(v.0, Coef::Const(1.0))], rhs);
    }

    /// Orders rows (equalities, inequalities, then second-order cones of 3 in order) and
    /// compresses the entries into columns, merging duplicates.
    pub(crate) fn finish(self) -> Layout {
        let mut order: Vec<usize> = (0..self.rows.len()).collect();
        // Stable: rows keep their order within a kind.
        order.sort_by_key(|&r| match self.rows[r].kind {
            RowKind::Eq => 0,
            RowKind::Le => 1,
            RowKind::Soc => 2,
        });
        let neq = self.rows.iter().filter(|r| r.kind == RowKind::Eq).count();
        let nle = self.rows.iter().filter(|r| r.kind == RowKind::Le).count();
        let nsoc = self.rows.len() - neq - nle;
        let mut cones = Vec::new();
        if neq > 0 {
            cones.push(ConeBlock::Zero(neq));
        }
        if nle > 0 {
            cones.push(ConeBlock::Nonnegative(nle));
        }
        for _ in 0..nsoc / 3 {
            cones.push(ConeBlock::SecondOrder(3));
        }
        let n = self.names.len();
        let m = self.rows.len();
        let mut rows = self.rows;
        let mut trip: Vec<(usize, usize, usize, Coef)> =
            Vec::with_capacity(rows.iter().map(|r| r.entries.len()).sum());
        let mut rhs = Vec::with_capacity(m);
        let mut row_names = Vec::with_capacity(m);
        let mut row_kinds = Vec::with_capacity(m);
        for (newr, &r) in order.iter().enumerate() {
            let row = &mut rows[r];
            for &(col, coef) in &row.entries {
                trip.push((col, newr, trip.len(), coef));
            }
            rhs.push(row.rhs);
            row_names.push(std::mem::take(&mut row.name));
            row_kinds.push(row.kind);
        }
        // Column-major; duplicates keep the order they were written in (the index).
        trip.sort_unstable_by_key(|t| (t.0, t.1, t.2));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(trip.len());
        let mut terms = Vec::with_capacity(trip.len());
        let mut last: Option<(usize, usize)> = None;
        for (col, row, _, coef) in trip {
            if last != Some((col, row)) {
                rowval.push(row);
                colptr[col + 1] += 1;
                last = Some((col, row));
            }
            terms.push((rowval.len() - 1, coef));
        }
        for c in 0..n {
            colptr[c + 1] += colptr[c];
        }
        Layout {
            var_names: self.names,
            cost: self.cost,
            row_names,
            row_kinds,
            cones,
            neq,
            nsoc,
            colptr,
            rowval,
            terms,
            rhs,
        }
    }
}

/// The program's fixed structure in compressed-column form (`A` is rows × variables).
#[derive(Debug)]
pub(crate) struct Layout {
    pub(crate) var_names: Vec<String>,
    pub(crate) cost: Vec<f64>,
    pub(crate) row_names: Vec<String>,
    pub(crate) row_kinds: Vec<RowKind>,
    pub(crate) cones: Vec<ConeBlock>,
    pub(crate) neq: usize,
    pub(crate) nsoc: usize,
    pub(crate) colptr: Vec<usize>,
    pub(crate) rowval: Vec<usize>,
    /// `(index into the nonzeros, recipe)`: several recipes may add into one nonzero.
    pub(crate) terms: Vec<(usize, Coef)>,
    pub(crate) rhs: Vec<Rhs>,
}

impl Layout {
    /// Which nonzeros never change (constants only): the simplex factors them once.
    pub(crate) fn constant_entries(&self) -> Vec<bool> {
        let mut constant = vec![true; self.rowval.len()];
        for &(k, coef) in &self.terms {
            if !matches!(coef, Coef::Const(_)) {
                constant[k] = false;
            }
        }
        constant
    }
}

/// Joint torques as affine expressions of the contact variables: `τ_j = c_j − D_j·y` with
/// `D_j y = Σᵢ (Jᵢᵀ Fᵢ)[j] yᵢ` and `c_j = g_j − (Σ Jᵢᵀ f0ᵢ)_j` (gravity minus the adhesion
/// offsets). The statics' `τ = g − Σ Jᵀ f` as program rows.
pub(crate) struct TorqueExpr<'a> {
    pub(crate) cones: &'a [ContactCone],
    pub(crate) y: &'a [VarRange],
    /// Index of the first joint coordinate in a velocity vector.
    pub(crate) offset: usize,
    /// Per contact, the joint coordinates that move its end effector: `(Jᵢᵀ Fᵢ)[j]` is
    /// structurally zero for the others, which get no entry (Lemur: 3 of 12 per foot).
    pub(crate) chains: &'a [Vec<bool>],
}

impl TorqueExpr<'_> {
    /// The y-coefficients of `k·τ_j` (that is, of `−k·D_j·y`).
    pub(crate) fn terms(&self, j: usize, k: f64) -> Entries {
        let mut v = Vec::new();
        for (ci, c) in self.cones.iter().enumerate() {
            if !self.chains[ci][j] {
                continue;
            }
            for gen in 0..c.ngen() {
                v.push((
                    self.y[ci].start + gen,
                    Coef::G {
                        contact: ci,
                        q: self.offset + j,
                        gen,
                        scale: -k,
                    },
                ));
            }
        }
        v
    }
    /// `k·c_j`.
    pub(crate) fn rhs(&self, j: usize, k: f64) -> Rhs {
        Rhs::c(0.0)
            .with(Src::Gq(self.offset + j), k)
            .with(Src::F0q(self.offset + j), -k)
    }
    /// The base-row entries `Σᵢ (Jᵢᵀ Fᵢ)[r] yᵢ` of the balance.
    pub(crate) fn base_terms(&self, r: usize) -> Entries {
        let mut e = Vec::new();
        for (ci, c) in self.cones.iter().enumerate() {
            for gen in 0..c.ngen() {
                e.push((
                    self.y[ci].start + gen,
                    Coef::G {
                        contact: ci,
                        q: r,
                        gen,
                        scale: 1.0,
                    },
                ));
            }
        }
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_orders_rows_by_kind_and_merges_duplicates() {
        let mut b = Builder::default();
        let x = b.var("x".into(), 1.0);
        let y = b.var("y".into(), 0.0);
        b.nonneg(x);
        // x + x + y = 3: the two x entries merge into one nonzero.
        b.row(
            RowKind::Eq,
            "sum".into(),
            vec![
                (x.0, Coef::Const(1.0)),
                (x.0, Coef::Const(1.0)),
                (y.0, Coef::Const(1.0)),
            ],
            Rhs::c(3.0),
        );
        b.upper_rhs(y, Rhs::c(2.0));
        let l = b.finish();
        assert_eq!(l.row_names, ["sum", "nonneg_x", "limit_y"]);
        assert_eq!(l.row_kinds, [RowKind::Eq, RowKind::Le, RowKind::Le]);
        assert_eq!(l.neq, 1);
        // Column x: rows 0 (merged) and 1; column y: rows 0 and 2.
        assert_eq!(l.colptr, [0, 2, 4]);
        assert_eq!(l.rowval, [0, 1, 0, 2]);
        // Five recipes into four nonzeros: the merged one twice.
        assert_eq!(l.terms.len(), 5);
        assert_eq!(l.terms[0].0, 0);
        assert_eq!(l.terms[1].0, 0);
        assert!(l.constant_entries().iter().all(|c| *c));
        assert!(matches!(
            l.cones[..],
            [ConeBlock::Zero(1), ConeBlock::Nonnegative(2)]
        ));
    }
}
