//! The variants of the force program: what it optimises and which limits it relaxes. Each
//! writes its variables and rows through the [`Builder`] and hands back [`Handles`] to the
//! variables a reader needs (the diagnosis reads excess torques, overloads and missing wrench
//! through them, never by name).
//!
//! Every variant shares the contact variables, the base balance and the hold rows
//! (`λ ≥ 0`, normal-force limits); exact cones add their second-order rows.

use super::builder::{Builder, Coef, Rhs, RowKind, Src, TorqueExpr, VarId, VarRange};
use super::cones::ContactCone;
use crate::error::{Error, Result};
use crate::model::Model;

/// What the program optimises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Variant {
    /// The paper's J1 + W·J2 under every limit.
    Torque {
        /// W, the weight of the centering term J2 (per newton).
        centering: f64,
    },
    /// `min s` with `|τ_j| ≤ s·τmax_j`: the smallest achievable max torque ratio.
    MinMaxTorqueRatio,
    /// Diagnosis: torque limits (and hold force limits) relaxed elastically, with every
    /// `|τ_j|` kept below `cap·τmax_j` (the min-max ratio; `f64::INFINITY` for none).
    TorqueElastic {
        /// Largest allowed torque ratio.
        cap: f64,
    },
    /// Diagnosis: tangential force beyond the cones allowed at a cost; no torque limits.
    FrictionElastic,
    /// Diagnosis: unlimited friction, no torque limits, base balance relaxed at a cost.
    WrenchElastic,
    /// Control fallback: the achievable base wrench nearest (1-norm) to the desired one
    /// under every cone and torque limit.
    NearestWrench,
    /// Support regions: two free variables `δ` (the centre of mass moved by `δ₀·u₀ + δ₁·u₁`
    /// in a plane) whose gravity moment enters the base balance through `columns` (the
    /// base rows of the pure moment `u_k × m·g`), each within `±reach`; every cone, the
    /// torque limits when `torque_limits`; no cost until [`ForceProgram::set_cost`] gives
    /// one (the direction a region is probed in).
    ///
    /// [`ForceProgram::set_cost`]: super::ForceProgram::set_cost
    ComShift {
        /// The base rows of the moment of each unit shift.
        columns: [[f64; 6]; 2],
        /// Largest |δ_k| (m).
        reach: f64,
        /// Torque limits kept (the torque-limited region) or dropped (friction only).
        torque_limits: bool,
    },
}

impl Variant {
    /// Checks the variant's numbers.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a negative or non-finite centering weight.
    pub fn validate(&self) -> Result<()> {
        if let Variant::Torque { centering } = *self {
            if !(centering.is_finite() && centering >= 0.0) {
                return Err(Error::invalid(
                    "centering weight",
                    format!("{centering} (it must be finite and non-negative)"),
                ));
            }
        }
        if let Variant::ComShift { columns, reach, .. } = self {
            if !(reach.is_finite() && *reach > 0.0) {
                return Err(Error::invalid(
                    "centre-of-mass reach",
                    format!("{reach} (it must be finite and positive)"),
                ));
            }
            if columns.iter().flatten().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    "centre-of-mass shift columns",
                    format!("{columns:?} (they must be finite)"),
                ));
            }
        }
        Ok(())
    }
    /// Whether the contacts carry tangential slack generators (the friction and wrench
    /// diagnoses).
    pub(crate) fn has_slip(&self) -> bool {
        matches!(self, Variant::FrictionElastic | Variant::WrenchElastic)
    }
    /// W of J2 (0 for the variants without it).
    pub(crate) fn centering(&self) -> f64 {
        match *self {
            Variant::Torque { centering } => centering,
            _ => 0.0,
        }
    }
}

/// Typed handles to the variables a program made, for the readers of its solution.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Handles {
    /// Per contact, in the order given: its cone variables (edge weights `λ`, or the force
    /// itself for an exact cone).
    pub cone: Vec<VarRange>,
    /// Per contact: its tangential slack generators (friction and wrench diagnoses; empty
    /// otherwise).
    pub slip: Vec<VarRange>,
    /// Per contact: the slack of its hold's normal-force limit (torque and friction
    /// diagnoses, holds with a limit).
    pub overload: Vec<Option<VarId>>,
    /// Per torque-limited joint coordinate `(index, slack)`: torque over the limit (torque
    /// diagnosis).
    pub excess: Vec<(usize, VarId)>,
    /// Per base coordinate `(positive, negative)` parts of the missing wrench (wrench
    /// diagnosis, nearest wrench).
    pub wrench_slack: Vec<(VarId, VarId)>,
    /// The max torque ratio `s` (min-max ratio).
    pub ratio: Option<VarId>,
    /// The centre-of-mass shift `δ₀, δ₁` ([`Variant::ComShift`]; empty otherwise).
    pub com: Vec<VarId>,
}

/// How torques are written: split `τ = τ⁺ − τ⁻` for the simplex, as variables (`explicit`)
/// or eliminated for the interior point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Form {
    pub(crate) simplex: bool,
    pub(crate) explicit: bool,
    /// Every contact gets a normal-force limit row (not only those whose hold has one).
    pub(crate) normal_limits: bool,
    /// Every contact gets a least-normal-force row.
    pub(crate) least_normal: bool,
}

/// Writes the whole program of `variant` over `cones`; `limited` lists the torque-limited
/// coordinates `(index, τmax)`.
pub(crate) fn build(
    model: &Model,
    cones: &[ContactCone],
    limited: &[(usize, f64)],
    variant: Variant,
    form: Form,
) -> (Builder, Handles) {
    let mut b = Builder::default();
    let mut h = Handles::default();
    let ee = |c: &ContactCone| model.end_effector_name(c.contact.end_effector).to_string();
    // Contact variables: cone then slack, contiguous per contact.
    let mut y = Vec::new();
    for c in cones {
        let e = ee(c);
        let start = b.num_vars();
        if c.exact {
            for a in ["x", "y", "z"] {
                b.var(format!("f_{e}_{a}"), 0.0);
            }
        } else {
            for j in 0..c.edges.len() {
                b.var(format!("lam_{e}_{j}"), 0.0);
            }
        }
        let mid = b.num_vars();
        let slack_cost = if variant == Variant::FrictionElastic {
            1.0
        } else {
            0.0
        };
        for j in 0..c.slack.len() {
            b.var(format!("slip_{e}_{j}"), slack_cost);
        }
        let end = b.num_vars();
        h.cone.push(VarRange { start, end: mid });
        h.slip.push(VarRange { start: mid, end });
        y.push(VarRange { start, end });
    }
    let chains: Vec<Vec<bool>> = cones
        .iter()
        .map(|c| {
            let ee = &model.end_effectors()[c.contact.end_effector.idx()];
            model.chain_coordinates(ee.body)
        })
        .collect();
    let tq = TorqueExpr {
        cones,
        y: &y,
        offset: model.joint_offset(),
        chains: &chains,
    };
    let jname = |i: usize| model.coordinate_name(i).to_string();

    if matches!(variant, Variant::WrenchElastic | Variant::NearestWrench) {
        for r in 0..model.base.nv() {
            let p = b.var(format!("wrench_pos_{r}"), 1.0);
            let m = b.var(format!("wrench_neg_{r}"), 1.0);
            b.nonneg(p);
            b.nonneg(m);
            h.wrench_slack.push((p, m));
        }
    }
    let mut shift = Vec::new();
    if let Variant::ComShift { columns, reach, .. } = variant {
        for (k, col) in columns.iter().enumerate() {
            let d = b.var(format!("com_shift_{k}"), 0.0);
            b.upper_rhs(d, Rhs::c(reach));
            b.row(
                RowKind::Le,
                format!("com_shift_low_{k}"),
                vec![(d.0, Coef::Const(-1.0))],
                Rhs::c(reach),
            );
            h.com.push(d);
            shift.push((d, *col));
        }
    }
    balance_rows(&mut b, model, &tq, &h.wrench_slack, &shift);
    h.overload = hold_rows(&mut b, cones, &y, variant, form, &ee);
    match variant {
        Variant::Torque { centering } => {
            torque_rows(&mut b, &tq, limited, form, &jname, 1.0);
            if centering > 0.0 {
                centering_rows(&mut b, cones, &y, centering, form, &ee);
            }
        }
        Variant::MinMaxTorqueRatio => {
            h.ratio = Some(min_max_ratio_rows(&mut b, &tq, limited, form, &jname));
        }
        Variant::ComShift { torque_limits, .. } => {
            if torque_limits {
                torque_rows(&mut b, &tq, limited, form, &jname, 0.0);
            }
        }
        Variant::TorqueElastic { cap } => {
            h.excess = torque_elastic_rows(&mut b, &tq, limited, cap, &jname);
        }
        // Their slack rows are made with their variables.
        Variant::FrictionElastic | Variant::WrenchElastic => {}
        Variant::NearestWrench => {
            for &(j, tmax) in limited {
                torque_bound_rows(&mut b, &tq, j, tmax, &jname(j), &[]);
            }
        }
    }
    exact_cone_rows(&mut b, cones, &y, variant.centering(), &ee);
    (b, h)
}

/// Base balance `Σ J_base,iᵀ fᵢ (+ slack) (+ Σ_k col_k δ_k) = g_base + w_des − w_ext` (6, 3
/// or 0 rows); `−Σ J_baseᵀ f0` (adhesion offsets) is subtracted at each update. A centre of
/// mass moved by `δ` adds the gravity moment `δ × m·g` to the robot, so the contacts must
/// supply its opposite: `col_k`, the rows of `u_k × m·g`, moves to the left.
fn balance_rows(
    b: &mut Builder,
    model: &Model,
    tq: &TorqueExpr,
    slack: &[(VarId, VarId)],
    shift: &[(VarId, [f64; 6])],
) {
    let names = model.base.coordinate_names();
    for r in 0..model.base.nv() {
        let mut e = tq.base_terms(r);
        if let Some(&(p, m)) = slack.get(r) {
            e.push((p.0, Coef::Const(1.0)));
            e.push((m.0, Coef::Const(-1.0)));
        }
        for (d, col) in shift {
            if col[r] != 0.0 {
                e.push((d.0, Coef::Const(col[r])));
            }
        }
        let rhs = Rhs::c(0.0)
            .with(Src::Gq(r), 1.0)
            .with(Src::Wdes(r), 1.0)
            .with(Src::Wext(r), -1.0);
        b.row(RowKind::Eq, format!("balance_{}", names[r]), e, rhs);
    }
}

/// Per contact: `λ ≥ 0` (slack generators too) and the hold's normal-force limit
/// `f_n ≤ f_max` (apex shifted by the adhesion; its value a source of the right-hand side,
/// so that it can change per solve), relaxed by an overload slack in the torque and friction
/// diagnoses; the wrench diagnosis drops the limit. With `form.normal_limits` every contact
/// gets the row, its limit [`NO_NORMAL_LIMIT`](super::NO_NORMAL_LIMIT) unless its hold has
/// one; with `form.least_normal` every contact also gets `f_n ≥ least` (`least` a source of
/// the right-hand side, 0 unless set; not in the wrench diagnosis).
fn hold_rows(
    b: &mut Builder,
    cones: &[ContactCone],
    y: &[VarRange],
    variant: Variant,
    form: Form,
    ee: &dyn Fn(&ContactCone) -> String,
) -> Vec<Option<VarId>> {
    let all_limits = form.normal_limits;
    let mut overload = Vec::with_capacity(cones.len());
    for (ci, (c, yr)) in cones.iter().zip(y).enumerate() {
        let first = if c.exact { c.ncone() } else { 0 };
        for gen in first..c.ngen() {
            b.nonneg(VarId(yr.start + gen));
        }
        let mut slack = None;
        let limit = c
            .max_normal
            .or(all_limits.then_some(super::NO_NORMAL_LIMIT));
        if let (Some(fmax), false) = (limit, variant == Variant::WrenchElastic) {
            let mut e: Vec<(usize, Coef)> = (0..c.ncone())
                .map(|gen| (yr.start + gen, Coef::Const(c.normal_coefficient(gen))))
                .collect();
            if matches!(
                variant,
                Variant::TorqueElastic { .. } | Variant::FrictionElastic
            ) {
                let s = b.var(format!("overload_{}", ee(c)), 1.0 / fmax);
                e.push((s.0, Coef::Const(-1.0)));
                b.nonneg(s);
                slack = Some(s);
            }
            b.row(
                RowKind::Le,
                format!("max_normal_{}", ee(c)),
                e,
                Rhs::c(c.adhesion).with(Src::NormalLimit(ci), 1.0),
            );
        }
        if form.least_normal && variant != Variant::WrenchElastic {
            // −Σ (n·F) y ≤ −(least + adhesion): f_n = Σ (n·F) y − adhesion ≥ least.
            let e: Vec<(usize, Coef)> = (0..c.ncone())
                .map(|gen| (yr.start + gen, Coef::Const(-c.normal_coefficient(gen))))
                .collect();
            b.row(
                RowKind::Le,
                format!("least_normal_{}", ee(c)),
                e,
                Rhs::c(-c.adhesion).with(Src::LeastNormal(ci), -1.0),
            );
        }
        overload.push(slack);
    }
    overload
}

/// J1 = Σ_j |τ_j|/τmax_j (times `cost`; 0: the limits alone) under `|τ_j| ≤ k·τmax_j` (`k`
/// the program's torque scale), in the solver's form.
fn torque_rows(
    b: &mut Builder,
    tq: &TorqueExpr,
    limited: &[(usize, f64)],
    form: Form,
    jname: &dyn Fn(usize) -> String,
    cost: f64,
) {
    for &(j, tmax) in limited {
        let w = if tmax > 0.0 { cost / tmax } else { 0.0 };
        let name = jname(j);
        if form.simplex {
            // τ_j = τ⁺ − τ⁻, 0 ≤ τ± ≤ τmax, cost (τ⁺ + τ⁻)/τmax: at the optimum one of them
            // is zero, so the cost is |τ_j|/τmax and the bounds are |τ_j| ≤ τmax; every row
            // but the torque equality is a bound.
            let tp = b.var(format!("tau_pos_{name}"), w);
            let tn = b.var(format!("tau_neg_{name}"), w);
            let mut e = tq.terms(j, -1.0);
            e.push((tp.0, Coef::Const(1.0)));
            e.push((tn.0, Coef::Const(-1.0)));
            b.row(RowKind::Eq, format!("torque_{name}"), e, tq.rhs(j, 1.0));
            for v in [tp, tn] {
                b.nonneg(v);
                b.upper_rhs(v, Rhs::c(0.0).with(Src::TorqueScale, tmax));
            }
            continue;
        }
        let t = b.var(format!("abs_tau_{name}"), w);
        if form.explicit {
            // τ_j as a variable: τ_j + D_j y = c_j, then |τ_j| ≤ t_j ≤ τmax.
            let tv = b.var(format!("tau_{name}"), 0.0);
            let mut e = tq.terms(j, -1.0);
            e.push((tv.0, Coef::Const(1.0)));
            b.row(RowKind::Eq, format!("torque_{name}"), e, tq.rhs(j, 1.0));
            for (row, s) in [("tau_le_t", 1.0), ("neg_tau_le_t", -1.0)] {
                b.row(
                    RowKind::Le,
                    format!("{row}_{name}"),
                    vec![(tv.0, Coef::Const(s)), (t.0, Coef::Const(-1.0))],
                    Rhs::c(0.0),
                );
            }
        } else {
            // ±τ − t ≤ 0  ⇔  ∓D y − t ≤ ∓c
            for (row, s) in [("tau_le_t", 1.0), ("neg_tau_le_t", -1.0)] {
                let mut e = tq.terms(j, s);
                e.push((t.0, Coef::Const(-1.0)));
                b.row(RowKind::Le, format!("{row}_{name}"), e, tq.rhs(j, -s));
            }
        }
        b.row(
            RowKind::Le,
            format!("limit_{name}"),
            vec![(t.0, Coef::Const(1.0))],
            Rhs::c(0.0).with(Src::TorqueScale, tmax),
        );
    }
}

/// J2 = Σ_i Σ_j |λ_ij − λ̄_i| at weight W for the polyhedral cones (exact cones: in
/// [`exact_cone_rows`]).
fn centering_rows(
    b: &mut Builder,
    cones: &[ContactCone],
    y: &[VarRange],
    centering: f64,
    form: Form,
    ee: &dyn Fn(&ContactCone) -> String,
) {
    for (c, yr) in cones.iter().zip(y) {
        if c.exact {
            continue;
        }
        let k = c.edges.len();
        let e = ee(c);
        let deviation = |j: usize, sign: f64| -> Vec<(usize, Coef)> {
            let mut v: Vec<(usize, Coef)> = (0..k)
                .map(|l| (yr.start + l, Coef::Const(-sign / k as f64)))
                .collect();
            v.push((yr.start + j, Coef::Const(sign)));
            v
        };
        for j in 0..k {
            if form.simplex {
                // λ_j − λ̄ = u⁺ − u⁻, u± ≥ 0 at cost W: one equality row and two bounds
                // instead of two general rows.
                let up = b.var(format!("center_pos_{e}_{j}"), centering);
                let un = b.var(format!("center_neg_{e}_{j}"), centering);
                let mut r = deviation(j, 1.0);
                r.push((up.0, Coef::Const(-1.0)));
                r.push((un.0, Coef::Const(1.0)));
                b.row(RowKind::Eq, format!("center_{e}_{j}"), r, Rhs::c(0.0));
                b.nonneg(up);
                b.nonneg(un);
                continue;
            }
            let u = b.var(format!("center_{e}_{j}"), centering);
            for (sign, tag) in [(1.0, "p"), (-1.0, "m")] {
                let mut r = deviation(j, sign);
                r.push((u.0, Coef::Const(-1.0)));
                b.row(RowKind::Le, format!("center_{e}_{j}_{tag}"), r, Rhs::c(0.0));
            }
        }
    }
}

/// `min s` with `|τ_j|/τmax_j ≤ s`: rows scaled by 1/τmax so joints of very different
/// limits stay well conditioned; a zero-authority joint keeps τ_j = 0.
fn min_max_ratio_rows(
    b: &mut Builder,
    tq: &TorqueExpr,
    limited: &[(usize, f64)],
    form: Form,
    jname: &dyn Fn(usize) -> String,
) -> VarId {
    let s = b.var("max_torque_ratio".into(), 1.0);
    b.row(
        RowKind::Le,
        "nonneg_ratio".into(),
        vec![(s.0, Coef::Const(-1.0))],
        Rhs::c(0.0),
    );
    for &(j, tmax) in limited {
        let name = jname(j);
        let (k, cs) = if tmax > 0.0 {
            (1.0 / tmax, -1.0)
        } else {
            (1.0, 0.0)
        };
        if form.explicit {
            // u_j = τ_j/τmax_j as a variable: u_j + D_j y/τmax = c_j/τmax, |u_j| ≤ s.
            let u = b.var(format!("tau_ratio_{name}"), 0.0);
            let mut e = tq.terms(j, -k);
            e.push((u.0, Coef::Const(1.0)));
            b.row(RowKind::Eq, format!("torque_ratio_{name}"), e, tq.rhs(j, k));
            for (row, sg) in [("tau_le_s", 1.0), ("neg_tau_le_s", -1.0)] {
                b.row(
                    RowKind::Le,
                    format!("{row}_{name}"),
                    vec![(u.0, Coef::Const(sg)), (s.0, Coef::Const(cs))],
                    Rhs::c(0.0),
                );
            }
            continue;
        }
        for (row, sg) in [("tau_le_s", 1.0), ("neg_tau_le_s", -1.0)] {
            let mut e = tq.terms(j, sg * k);
            e.push((s.0, Coef::Const(cs)));
            b.row(RowKind::Le, format!("{row}_{name}"), e, tq.rhs(j, -sg * k));
        }
    }
    s
}

/// The rows `τ_j − σ ≤ bound` and `−τ_j − σ ≤ bound` (`tau_le_<joint>`,
/// `neg_tau_le_<joint>`): `|τ_j| ≤ bound + σ`, with `extra` the entries of σ (none: `|τ_j| ≤
/// bound`).
fn torque_bound_rows(
    b: &mut Builder,
    tq: &TorqueExpr,
    j: usize,
    bound: f64,
    name: &str,
    extra: &[(usize, Coef)],
) {
    for (row, s) in [("tau_le", 1.0), ("neg_tau_le", -1.0)] {
        let mut e = tq.terms(j, s);
        e.extend_from_slice(extra);
        b.row(
            RowKind::Le,
            format!("{row}_{name}"),
            e,
            tq.rhs(j, -s).constant(bound),
        );
    }
}

/// Torque limits relaxed elastically: `|τ_j| ≤ τmax_j + σ_j`, σ ≥ 0 at cost σ/τmax, every
/// `|τ_j|` capped at `cap·τmax_j`.
fn torque_elastic_rows(
    b: &mut Builder,
    tq: &TorqueExpr,
    limited: &[(usize, f64)],
    cap: f64,
    jname: &dyn Fn(usize) -> String,
) -> Vec<(usize, VarId)> {
    let mut excess = Vec::with_capacity(limited.len());
    for &(j, tmax) in limited {
        let name = jname(j);
        if cap.is_finite() {
            for (row, s) in [("tau_cap", 1.0), ("neg_tau_cap", -1.0)] {
                b.row(
                    RowKind::Le,
                    format!("{row}_{name}"),
                    tq.terms(j, s),
                    tq.rhs(j, -s).constant(cap * tmax),
                );
            }
        }
        let sg = b.var(format!("excess_{name}"), 1.0 / tmax.max(1e-3));
        b.nonneg(sg);
        torque_bound_rows(b, tq, j, tmax, &name, &[(sg.0, Coef::Const(-1.0))]);
        excess.push((j, sg));
    }
    excess
}

/// Exact cones as second-order cones `‖f_t‖ ≤ μρ f_n` (rows `[μρ n·f; −t1·f; −t2·f]`), and
/// for J2 the epigraph `u ≥ ‖f_t‖/μ` at weight W.
fn exact_cone_rows(
    b: &mut Builder,
    cones: &[ContactCone],
    y: &[VarRange],
    centering: f64,
    ee: &dyn Fn(&ContactCone) -> String,
) {
    for (ci, (c, yr)) in cones.iter().zip(y).enumerate() {
        if !c.exact {
            continue;
        }
        let e = ee(c);
        let s = yr.start;
        let row0 = (0..3)
            .map(|k| (s + k, Coef::MuN { contact: ci, k }))
            .collect();
        b.row(RowKind::Soc, format!("cone_{e}_n"), row0, Rhs::c(0.0));
        for (a, t) in c.tangents.iter().enumerate() {
            let r = (0..3).map(|k| (s + k, Coef::Const(-t[k]))).collect();
            b.row(RowKind::Soc, format!("cone_{e}_t{}", a + 1), r, Rhs::c(0.0));
        }
        if centering > 0.0 {
            let mu = c.mu.unwrap_or(1.0);
            let u = b.var(format!("center_{e}"), centering);
            b.row(
                RowKind::Soc,
                format!("center_{e}_u"),
                vec![(u.0, Coef::Const(-1.0))],
                Rhs::c(0.0),
            );
            for (a, t) in c.tangents.iter().enumerate() {
                let r = (0..3).map(|k| (s + k, Coef::Const(-t[k] / mu))).collect();
                b.row(
                    RowKind::Soc,
                    format!("center_{e}_t{}", a + 1),
                    r,
                    Rhs::c(0.0),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Data;
    use crate::holds::HoldSet;
    use crate::solve::Status;
    use crate::statics::{ForceProgram, Method, ProgramSettings};

    const INR: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

    /// The kinematics of a one-joint `model` at q = 0 under standard gravity.
    fn at_rest(model: &Model) -> Data {
        let mut data = Data::new(model);
        let g = crate::math::Vec3::new(0.0, 0.0, -9.81);
        crate::kinematics::update_kinematics(
            model,
            &mut data,
            &model.default_base_pose,
            &[0.0],
            &g,
        )
        .unwrap();
        data
    }

    /// A horizontal revolute arm (axis y) bolted to the world, limit `effort` N·m: 1 kg at
    /// 0.5 m and its 1 kg tip (the end effector) at 1 m, over a floor hold, normal up. Gravity
    /// needs 9.81 · (0.5 + 1) = 14.715 N·m at the shoulder.
    fn arm(effort: f64) -> (Model, HoldSet, Data) {
        let urdf = format!(
            r#"<robot name="arm"><link name="world"/>
  <link name="upper"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tip">{INR}</link>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint>
  <link name="base">{INR}</link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="{effort}" velocity="1"/></joint>
  <joint name="wrist" type="fixed"><origin xyz="1 0 0"/><parent link="upper"/><child link="tip"/></joint>
</robot>"#
        );
        let model = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
        assert_eq!(model.base.nv(), 0);
        let holds = HoldSet::from_yaml(
            "holds:\n  - {id: floor, position: [1, 0, 0], normal: [0, 0, 1], friction: 0.5}\n",
            std::path::Path::new("floor.yaml"),
        )
        .unwrap();
        let data = at_rest(&model);
        (model, holds, data)
    }

    fn tip_on_floor(m: &Model) -> Vec<crate::contact::Contact> {
        vec![crate::contact::Contact {
            end_effector: m.end_effector("tip").unwrap(),
            hold: crate::holds::HoldId(0),
        }]
    }

    #[test]
    fn torque_variant_balances_gravity_with_the_cheapest_force() {
        // Gravity pulls the arm down with 14.715 N·m about the shoulder; the floor pushing
        // up at 1 m supplies it: J1 = 0 with f_n = 14.715 N.
        let (m, h, d) = arm(10.0);
        for method in [Method::InteriorPoint, Method::Simplex] {
            let ps = ProgramSettings {
                method,
                ..Default::default()
            };
            let v = Variant::Torque { centering: 0.0 };
            let mut p = ForceProgram::build(&m, &h, &tip_on_floor(&m), v, &ps, &d).unwrap();
            assert!(matches!(p.solve(), Status::Solved { .. }));
            let f = p.force(0);
            assert!((f.z - 14.715).abs() < 1e-6, "{method:?}: {f}");
            assert!(p.objective().abs() < 1e-6);
            let mut tau = [0.0];
            p.joint_torques(&d, &mut tau);
            assert!(tau[0].abs() < 1e-6, "{tau:?}");
            assert_eq!(p.handles().cone[0].len(), 4);
            assert!(p.handles().slip[0].is_empty());
        }
    }

    #[test]
    fn torque_elastic_excess_is_what_the_limit_lacks() {
        // No contact: the shoulder alone holds 14.715 N·m against a 1 N·m limit.
        let (m, h, d) = arm(1.0);
        let v = Variant::TorqueElastic { cap: f64::INFINITY };
        let mut p = ForceProgram::build(&m, &h, &[], v, &ProgramSettings::default(), &d).unwrap();
        assert!(matches!(p.solve(), Status::Solved { .. }));
        let [(j, excess)] = p.handles().excess[..] else {
            panic!("one excess per limited joint: {:?}", p.handles().excess)
        };
        assert_eq!(j, 0);
        assert_eq!(p.variable_name(excess.index()), "excess_shoulder");
        assert!((p.value_of(excess) - 13.715).abs() < 1e-6);
    }

    #[test]
    fn min_max_ratio_and_its_handle() {
        let (m, h, d) = arm(2.0);
        let v = Variant::MinMaxTorqueRatio;
        let mut p = ForceProgram::build(&m, &h, &[], v, &ProgramSettings::default(), &d).unwrap();
        assert!(matches!(p.solve(), Status::Solved { .. }));
        let s = p.handles().ratio.expect("the ratio variable");
        // |τ|/τmax = 14.715 / 2.
        assert!((p.value_of(s) - 7.3575).abs() < 1e-6, "{}", p.value_of(s));
        assert!(p.handles().excess.is_empty() && p.handles().wrench_slack.is_empty());
    }

    /// A free-floating 1 kg body on a 1 kg foot (the end effector, at the body's origin) that
    /// a prismatic leg moves along z.
    fn floating_point_mass() -> (Model, Data) {
        let urdf = format!(
            r#"<robot name="puck"><link name="body">{INR}</link><link name="foot">{INR}</link>
  <joint name="leg" type="prismatic"><parent link="body"/><child link="foot"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint></robot>"#
        );
        let model = Model::from_urdf_str(&urdf, &Default::default()).unwrap();
        assert_eq!(model.base.nv(), 6);
        let data = at_rest(&model);
        (model, data)
    }

    #[test]
    fn friction_elastic_slack_carries_the_tangential_force_beyond_the_cone() {
        // Standing on a 60° slope with μ = 0.1: the 19.62 N the robot needs straight up is far
        // outside the cone; the slack supplies the tangential part the cone cannot.
        let (m, d) = floating_point_mass();
        let h = HoldSet::from_yaml(
            "holds:\n  - {id: slope, position: [0, 0, 0], normal: [0.8660254037844386, 0, 0.5], friction: 0.1}\n",
            std::path::Path::new("slope.yaml"),
        )
        .unwrap();
        let c = vec![crate::contact::Contact {
            end_effector: m.end_effector("foot").unwrap(),
            hold: crate::holds::HoldId(0),
        }];
        let v = Variant::FrictionElastic;
        let mut p = ForceProgram::build(&m, &h, &c, v, &ProgramSettings::default(), &d).unwrap();
        assert!(matches!(p.solve(), Status::Solved { .. }));
        assert_eq!(p.handles().slip[0].len(), 4);
        let f = p.force(0);
        assert!(
            (f - crate::math::Vec3::new(0.0, 0.0, 19.62)).norm() < 1e-6,
            "{f}"
        );
        let slip = p.slip(0);
        let hold = &h.holds()[0];
        let (fnrm, ft) = hold.split(&(f - slip));
        assert!(
            ft.norm() <= 0.1 * fnrm + 1e-6,
            "inside the cone without the slip"
        );
        assert!(slip.dot(&hold.normal).abs() < 1e-9);
        // |f_t| = 19.62 · sin 60° = 16.99 N, of which the cone gives at most μ·f_n = 0.981 N.
        assert!(slip.norm() > 16.99 - 0.981 - 1e-3, "{slip}");
        // The wrench diagnosis of the same stance finds nothing missing (friction unlimited).
        let v = Variant::WrenchElastic;
        let mut p = ForceProgram::build(&m, &h, &c, v, &ProgramSettings::default(), &d).unwrap();
        assert!(matches!(p.solve(), Status::Solved { .. }));
        let w = &p.handles().wrench_slack;
        assert_eq!(w.len(), 6);
        assert!(w
            .iter()
            .all(|&(a, b)| (p.value_of(a) - p.value_of(b)).abs() < 1e-7));
    }
}
