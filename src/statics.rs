//! The force program of Cartesian Force Convex control (the paper's eqs. 1–4 and objective
//! J1 + W·J2), generalised to 3D floating, planar and fixed bases.
//!
//! Variables: per contact the weights `λ ≥ 0` of its friction-cone edges (or, for an exact
//! cone, the force itself), then auxiliaries of the chosen variant. Joint torques
//! `τ = g − Σ Jᵢᵀ fᵢ` are affine in the contact variables: the J1 program keeps them as
//! variables by default (faster with clarabel, see [`ProgramSettings::explicit_torques`]);
//! the other variants eliminate them.
//!
//! Rows: base balance `Σ J_base,iᵀ fᵢ = g_base + w_des − w_ext` (6, 3 or 0 equalities);
//! `λ ≥ 0`; hold normal-force limits; per torque-limited joint the epigraph of `|τ_j|` and its
//! bound; exact cones as second-order cones. For the simplex ([`Method::Simplex`]) the J1
//! program writes `τ_j = τ⁺ − τ⁻` with `0 ≤ τ± ≤ τmax` and J2's `|λ − λ̄|` alike, so that
//! every inequality is a bound and the basis is as small as the equality rows.
//!
//! Objective J1 = Σ_j |τ_j|/τmax_j; J2 (the paper's cone centering) = Σ_i Σ_j |λ_ij − λ̄_i|,
//! the distance of every edge weight from its contact's mean (for the paper's 2-edge cones
//! this is exactly its `|f_i2 − f_i1|`; equal weights put the force on the cone axis); for an
//! exact cone J2 adds `‖f_t‖/μ`. The structure is fixed per stance; [`ForceProgram::update`]
//! only refreshes numbers, so a control tick is arithmetic over fixed buffers.

use std::ops::Range;

use nalgebra::{DMatrix, DVector};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::{ConeSpec, HoldSet};
use crate::math::Vec3;
use crate::model::{Base, Model};
use crate::solve::simplex::{Simplex, SimplexSettings};
use crate::solve::{ConeBlock, SolveSettings, Solver, Status};
use crate::stance::Contact;

/// Which friction cones to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ConeMode {
    /// Each hold's own (`cone:` in the hold set; pyramid by default).
    #[default]
    AsWritten,
    /// k-edge pyramids for every hold with μ (explicit edges stay as written).
    Pyramid,
    /// Exact circular cones for every hold with μ (planar robots: the 2-edge cone is exact).
    Exact,
}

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
}

/// Which solver a force program uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// clarabel's interior-point method (default): any program, exact cones included; on a
    /// non-unique optimum it returns the centre of the optimal face.
    #[default]
    InteriorPoint,
    /// The warm-started simplex of [`crate::solve::simplex`] (linear programs only: pyramid
    /// or explicit-edge cones): allocation-free re-solves from the last basis, for control
    /// ticks; returns a vertex of the optimal face. Torques are written as `τ = τ⁺ − τ⁻`
    /// with `0 ≤ τ± ≤ τmax` (no epigraph rows), so the basis is as small as the equality
    /// rows (Lemur: 18).
    Simplex,
}

/// Settings of the force program.
#[derive(Clone, Debug, PartialEq)]
pub struct ProgramSettings {
    /// Friction cones (default: as written).
    pub cone: ConeMode,
    /// Torque limit for every joint, overriding URDF and sidecar (N·m or N; default: none).
    pub torque_limit: Option<f64>,
    /// Keep joint torques as variables (the paper's form, `τ + Σ Jᵀf = g` as equality rows)
    /// instead of eliminating them into the epigraph rows (default: true: on Lemur it solves
    /// in 149 µs against 174 µs, because eliminated torques couple both epigraph rows of
    /// every joint to the edge weights and fill the KKT factorisation).
    /// Interior point only: the simplex always eliminates them (or splits them, in J1).
    pub explicit_torques: bool,
    /// Interior-point settings.
    pub solve: SolveSettings,
    /// The solver (default: interior point).
    pub method: Method,
}

impl Default for ProgramSettings {
    fn default() -> Self {
        ProgramSettings {
            cone: ConeMode::AsWritten,
            torque_limit: None,
            explicit_torques: true,
            solve: SolveSettings::default(),
            method: Method::InteriorPoint,
        }
    }
}

/// A coefficient of `A`, evaluated each update.
#[derive(Clone, Copy, Debug)]
enum Coef {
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
enum Src {
    /// Generalized gravity `g[i]`.
    Gq(usize),
    /// `Σ Jᵢᵀ f0ᵢ` (the adhesion offsets) at `i`.
    F0q(usize),
    /// Desired base wrench (base coordinates).
    Wdes(usize),
    /// External base wrench (base coordinates).
    Wext(usize),
}

#[derive(Clone, Copy, Debug)]
struct Rhs {
    constant: f64,
    terms: [(Src, f64); 3],
    len: usize,
}

impl Rhs {
    fn c(v: f64) -> Rhs {
        Rhs {
            constant: v,
            terms: [(Src::Gq(0), 0.0); 3],
            len: 0,
        }
    }
    fn with(mut self, s: Src, k: f64) -> Rhs {
        self.terms[self.len] = (s, k);
        self.len += 1;
        self
    }
}

/// The cone of one contact.
#[derive(Clone, Debug)]
pub(crate) struct ContactCone {
    pub(crate) contact: Contact,
    pub(crate) normal: Vec3,
    pub(crate) tangents: [Vec3; 2],
    pub(crate) mu: Option<f64>,
    pub(crate) exact: bool,
    /// Polyhedral edges at friction scale 1 (empty for an exact cone).
    pub(crate) edges: Vec<Vec3>,
    pub(crate) adhesion: f64,
    pub(crate) max_normal: Option<f64>,
    /// Tangential slack generators (diagnosis variants).
    pub(crate) slack: Vec<Vec3>,
}

impl ContactCone {
    /// Number of cone variables (edges, or 3 for an exact cone).
    pub(crate) fn ncone(&self) -> usize {
        if self.exact {
            3
        } else {
            self.edges.len()
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum RowKind {
    Eq,
    Le,
    Soc,
}

/// The force program of one stance: structure fixed at construction, numbers refreshed by
/// [`ForceProgram::update`], solved by clarabel or the simplex ([`Method`]).
#[derive(Debug)]
pub struct ForceProgram {
    /// The variant.
    pub variant: Variant,
    pub(crate) contacts: Vec<ContactCone>,
    /// Torque-limited coordinates and their limits `(joint coordinate index, τmax)`.
    pub limited: Vec<(usize, f64)>,
    nb: usize,
    nv: usize,
    pub(crate) y: Vec<Range<usize>>,
    var_names: Vec<String>,
    row_names: Vec<String>,
    row_kinds: Vec<RowKind>,
    cones: Vec<ConeBlock>,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    terms: Vec<(usize, Coef)>,
    rhs: Vec<Rhs>,
    q: Vec<f64>,
    nz: Vec<f64>,
    b: Vec<f64>,
    gens: Vec<DMatrix<f64>>,
    g: Vec<DMatrix<f64>>,
    gq: DVector<f64>,
    f0q: DVector<f64>,
    wdes: [f64; 6],
    wext: [f64; 6],
    friction_scale: f64,
    settings: SolveSettings,
    solver: Option<Solver>,
    simplex: Option<Simplex>,
    used_simplex: bool,
    status: Status,
    xsol: Vec<f64>,
}

/// Builder: variables, then rows as sparse triplets.
struct Builder {
    names: Vec<String>,
    cost: Vec<f64>,
    rows: Vec<Row>,
}

struct Row {
    kind: RowKind,
    name: String,
    entries: Vec<(usize, Coef)>,
    rhs: Rhs,
}

impl Builder {
    fn var(&mut self, name: String, cost: f64) -> usize {
        self.names.push(name);
        self.cost.push(cost);
        self.names.len() - 1
    }
    fn row(&mut self, kind: RowKind, name: String, entries: Vec<(usize, Coef)>, rhs: Rhs) {
        self.rows.push(Row {
            kind,
            name,
            entries,
            rhs,
        });
    }
}

/// Base coordinates of a world wrench `[F; M about the base origin]`.
pub(crate) fn base_wrench(model: &Model, w: &[f64; 6]) -> [f64; 6] {
    let f = Vec3::new(w[0], w[1], w[2]);
    let m = Vec3::new(w[3], w[4], w[5]);
    match &model.base {
        Base::Floating => *w,
        Base::Planar { normal, tangents } => [
            tangents[0].dot(&f),
            tangents[1].dot(&f),
            normal.dot(&m),
            0.0,
            0.0,
            0.0,
        ],
        Base::Fixed => [0.0; 6],
    }
}

impl ForceProgram {
    /// Builds the program of `contacts` on `holds` for `model` (structure only; call
    /// [`update`](Self::update) before solving).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a hold normal out of a planar robot's plane, a negative or
    /// non-finite torque limit or centering weight.
    pub fn new(
        model: &Model,
        holds: &HoldSet,
        contacts: &[Contact],
        variant: Variant,
        settings: &ProgramSettings,
    ) -> Result<ForceProgram> {
        settings.solve.validate()?;
        if let Variant::Torque { centering } = variant {
            if !(centering.is_finite() && centering >= 0.0) {
                return Err(Error::invalid("--centering", centering.to_string()));
            }
        }
        if let Some(t) = settings.torque_limit {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::invalid("--torque-limit", t.to_string()));
            }
        }
        let nb = model.base.nv();
        let nv = model.nv();
        let off = model.joint_offset();
        let plane = match &model.base {
            Base::Planar { normal, .. } => Some(*normal),
            _ => None,
        };
        let use_simplex = settings.method == Method::Simplex;
        let explicit = settings.explicit_torques && !use_simplex;
        let diag_slack = matches!(variant, Variant::FrictionElastic | Variant::WrenchElastic);
        let mut cones = Vec::new();
        for c in contacts {
            let h = &holds.holds[c.hold];
            let n = h.normal;
            let (tangents, planar) = match plane {
                Some(pn) => {
                    if n.dot(&pn).abs() > 1e-6 {
                        return Err(Error::invalid(
                            format!("hold '{}' normal", h.id),
                            format!(
                                "[{}, {}, {}] leaves the plane of robot '{}' (normal [{}, {}, {}])",
                                n.x, n.y, n.z, model.name, pn.x, pn.y, pn.z
                            ),
                        ));
                    }
                    ([pn.cross(&n).normalize(), Vec3::zeros()], true)
                }
                None => (crate::model::plane_tangents(&n), false),
            };
            let (exact, edges) = match (&h.cone, settings.cone, planar) {
                (ConeSpec::Edges(e), _, _) => (false, e.clone()),
                (_, _, true) => {
                    let mu = h.friction.unwrap_or(0.0);
                    (false, vec![n + tangents[0] * mu, n - tangents[0] * mu])
                }
                (ConeSpec::Exact, ConeMode::AsWritten | ConeMode::Exact, false)
                | (ConeSpec::Pyramid { .. }, ConeMode::Exact, false) => (true, Vec::new()),
                (ConeSpec::Pyramid { .. } | ConeSpec::Exact, _, false) => {
                    let k = if let ConeSpec::Pyramid { edges } = h.cone {
                        edges
                    } else {
                        4
                    };
                    let mu = h.friction.unwrap_or(0.0);
                    let e = (0..k)
                        .map(|j| {
                            let th = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
                            // Exact zeros where cos/sin vanish (multiples of π/2), so no
                            // 1e-16 round-off coefficients reach the program (they derail
                            // GLPK's simplex on the exported LP).
                            let snap = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
                            n + (tangents[0] * snap(th.cos()) + tangents[1] * snap(th.sin())) * mu
                        })
                        .collect();
                    (false, e)
                }
            };
            let slack = if diag_slack {
                if planar {
                    vec![tangents[0], -tangents[0]]
                } else {
                    vec![tangents[0], tangents[1], -tangents[0], -tangents[1]]
                }
            } else {
                Vec::new()
            };
            cones.push(ContactCone {
                contact: *c,
                normal: n,
                tangents,
                mu: h.friction,
                exact,
                edges,
                adhesion: h.max_pull_force,
                max_normal: h.max_normal_force,
                slack,
            });
        }
        let limited: Vec<(usize, f64)> = model
            .coordinates
            .iter()
            .enumerate()
            .filter_map(|(i, j)| {
                settings
                    .torque_limit
                    .or(model.joints[j.idx()].effort)
                    .map(|t| (i, t))
            })
            .collect();

        // ---- variables ----
        let mut bld = Builder {
            names: Vec::new(),
            cost: Vec::new(),
            rows: Vec::new(),
        };
        let mut y = Vec::new();
        for c in &cones {
            let ee = model.end_effector_name(c.contact.end_effector).to_string();
            let start = bld.names.len();
            if c.exact {
                for a in ["x", "y", "z"] {
                    bld.var(format!("f_{ee}_{a}"), 0.0);
                }
            } else {
                for j in 0..c.edges.len() {
                    bld.var(format!("lam_{ee}_{j}"), 0.0);
                }
            }
            let slack_cost = if variant == Variant::FrictionElastic {
                1.0
            } else {
                0.0
            };
            for j in 0..c.slack.len() {
                bld.var(format!("slip_{ee}_{j}"), slack_cost);
            }
            y.push(start..bld.names.len());
        }
        let jname = |i: usize| model.joints[model.coordinates[i].idx()].name.clone();
        // Joint torque τ_j = c_j − D_j·y: `tau_terms(j, k)` are the y-coefficients of k·τ_j
        // (that is, of −k·D_j·y) and `tau_rhs(j, k)` is k·c_j; both linear in k (a sign, a
        // scale).
        let tau_terms = |j: usize, sign: f64| -> Vec<(usize, Coef)> {
            // sign·(−D_j y): coefficients −sign·G
            let mut v = Vec::new();
            for (ci, c) in cones.iter().enumerate() {
                for gen in 0..(c.ncone() + c.slack.len()) {
                    v.push((
                        y[ci].start + gen,
                        Coef::G {
                            contact: ci,
                            q: off + j,
                            gen,
                            scale: -sign,
                        },
                    ));
                }
            }
            v
        };
        let tau_rhs = |j: usize, sign: f64| {
            Rhs::c(0.0)
                .with(Src::Gq(off + j), sign)
                .with(Src::F0q(off + j), -sign)
        };

        // ---- equality rows: base balance ----
        let mut wslack = Vec::new();
        if matches!(variant, Variant::WrenchElastic | Variant::NearestWrench) {
            for r in 0..nb {
                let p = bld.var(format!("wrench_pos_{r}"), 1.0);
                let m = bld.var(format!("wrench_neg_{r}"), 1.0);
                wslack.push((p, m));
                for v in [p, m] {
                    bld.row(
                        RowKind::Le,
                        format!("nonneg_{}", bld.names[v]),
                        vec![(v, Coef::Const(-1.0))],
                        Rhs::c(0.0),
                    );
                }
            }
        }
        let base_names = model.base.coordinate_names();
        for r in 0..nb {
            let mut e = Vec::new();
            for (ci, c) in cones.iter().enumerate() {
                for gen in 0..(c.ncone() + c.slack.len()) {
                    e.push((
                        y[ci].start + gen,
                        Coef::G {
                            contact: ci,
                            q: r,
                            gen,
                            scale: 1.0,
                        },
                    ));
                }
            }
            if let Some(&(p, m)) = wslack.get(r) {
                e.push((p, Coef::Const(1.0)));
                e.push((m, Coef::Const(-1.0)));
            }
            let rhs = Rhs::c(0.0)
                .with(Src::Gq(r), 1.0)
                .with(Src::Wdes(r), 1.0)
                .with(Src::Wext(r), -1.0);
            // −Σ J_baseᵀ f0 (adhesion offsets) is subtracted in `update`.
            bld.row(RowKind::Eq, format!("balance_{}", base_names[r]), e, rhs);
        }

        // ---- inequality rows ----
        for (ci, c) in cones.iter().enumerate() {
            let ee = model.end_effector_name(c.contact.end_effector).to_string();
            let nonneg = if c.exact {
                c.ncone()..c.ncone() + c.slack.len()
            } else {
                0..c.ncone() + c.slack.len()
            };
            for gen in nonneg {
                bld.row(
                    RowKind::Le,
                    format!("nonneg_{}", bld.names[y[ci].start + gen]),
                    vec![(y[ci].start + gen, Coef::Const(-1.0))],
                    Rhs::c(0.0),
                );
            }
            if let Some(fmax) = c.max_normal {
                if variant != Variant::WrenchElastic {
                    let mut e: Vec<(usize, Coef)> = (0..c.ncone())
                        .map(|gen| {
                            let v = if c.exact {
                                c.normal[gen]
                            } else {
                                c.edges[gen].dot(&c.normal)
                            };
                            (y[ci].start + gen, Coef::Const(v))
                        })
                        .collect();
                    if matches!(
                        variant,
                        Variant::TorqueElastic { .. } | Variant::FrictionElastic
                    ) {
                        let s = bld.var(format!("overload_{ee}"), 1.0 / fmax);
                        e.push((s, Coef::Const(-1.0)));
                        bld.row(
                            RowKind::Le,
                            format!("nonneg_overload_{ee}"),
                            vec![(s, Coef::Const(-1.0))],
                            Rhs::c(0.0),
                        );
                    }
                    bld.row(
                        RowKind::Le,
                        format!("max_normal_{ee}"),
                        e,
                        Rhs::c(fmax + c.adhesion),
                    );
                }
            }
        }
        match variant {
            Variant::Torque { centering } => {
                for &(j, tmax) in &limited {
                    if use_simplex {
                        // τ_j = τ⁺ − τ⁻, 0 ≤ τ± ≤ τmax, cost (τ⁺ + τ⁻)/τmax: at the optimum
                        // one of them is zero, so the cost is |τ_j|/τmax and the bounds are
                        // |τ_j| ≤ τmax; every row but the torque equality is a bound.
                        let w = if tmax > 0.0 { 1.0 / tmax } else { 0.0 };
                        let tp = bld.var(format!("tau_pos_{}", jname(j)), w);
                        let tn = bld.var(format!("tau_neg_{}", jname(j)), w);
                        let mut e = tau_terms(j, -1.0);
                        e.push((tp, Coef::Const(1.0)));
                        e.push((tn, Coef::Const(-1.0)));
                        bld.row(
                            RowKind::Eq,
                            format!("torque_{}", jname(j)),
                            e,
                            tau_rhs(j, 1.0),
                        );
                        for v in [tp, tn] {
                            bld.row(
                                RowKind::Le,
                                format!("nonneg_{}", bld.names[v]),
                                vec![(v, Coef::Const(-1.0))],
                                Rhs::c(0.0),
                            );
                            bld.row(
                                RowKind::Le,
                                format!("limit_{}", bld.names[v]),
                                vec![(v, Coef::Const(1.0))],
                                Rhs::c(tmax),
                            );
                        }
                        continue;
                    }
                    let t = bld.var(
                        format!("abs_tau_{}", jname(j)),
                        if tmax > 0.0 { 1.0 / tmax } else { 0.0 },
                    );
                    if explicit {
                        // τ_j as a variable: τ_j + D_j y = c_j, then |τ_j| ≤ t_j ≤ τmax.
                        let tv = bld.var(format!("tau_{}", jname(j)), 0.0);
                        let mut e = tau_terms(j, -1.0);
                        e.push((tv, Coef::Const(1.0)));
                        bld.row(
                            RowKind::Eq,
                            format!("torque_{}", jname(j)),
                            e,
                            tau_rhs(j, 1.0),
                        );
                        bld.row(
                            RowKind::Le,
                            format!("tau_le_t_{}", jname(j)),
                            vec![(tv, Coef::Const(1.0)), (t, Coef::Const(-1.0))],
                            Rhs::c(0.0),
                        );
                        bld.row(
                            RowKind::Le,
                            format!("neg_tau_le_t_{}", jname(j)),
                            vec![(tv, Coef::Const(-1.0)), (t, Coef::Const(-1.0))],
                            Rhs::c(0.0),
                        );
                        bld.row(
                            RowKind::Le,
                            format!("limit_{}", jname(j)),
                            vec![(t, Coef::Const(1.0))],
                            Rhs::c(tmax),
                        );
                        continue;
                    }
                    // τ − t ≤ 0  ⇔  −D y − t ≤ −c
                    let mut e = tau_terms(j, 1.0);
                    e.push((t, Coef::Const(-1.0)));
                    bld.row(
                        RowKind::Le,
                        format!("tau_le_t_{}", jname(j)),
                        e,
                        tau_rhs(j, -1.0),
                    );
                    // −τ − t ≤ 0  ⇔  D y − t ≤ c
                    let mut e = tau_terms(j, -1.0);
                    e.push((t, Coef::Const(-1.0)));
                    bld.row(
                        RowKind::Le,
                        format!("neg_tau_le_t_{}", jname(j)),
                        e,
                        tau_rhs(j, 1.0),
                    );
                    bld.row(
                        RowKind::Le,
                        format!("limit_{}", jname(j)),
                        vec![(t, Coef::Const(1.0))],
                        Rhs::c(tmax),
                    );
                }
                if centering > 0.0 {
                    for (ci, c) in cones.iter().enumerate() {
                        if c.exact {
                            continue;
                        }
                        let k = c.edges.len();
                        let ee = model.end_effector_name(c.contact.end_effector).to_string();
                        for j in 0..k {
                            if use_simplex {
                                // λ_j − λ̄ = u⁺ − u⁻, u± ≥ 0 at cost W: one equality row and
                                // two bounds instead of two general rows.
                                let up = bld.var(format!("center_pos_{ee}_{j}"), centering);
                                let un = bld.var(format!("center_neg_{ee}_{j}"), centering);
                                let mut e: Vec<(usize, Coef)> = (0..k)
                                    .map(|l| (y[ci].start + l, Coef::Const(-1.0 / k as f64)))
                                    .collect();
                                e.push((y[ci].start + j, Coef::Const(1.0)));
                                e.push((up, Coef::Const(-1.0)));
                                e.push((un, Coef::Const(1.0)));
                                bld.row(RowKind::Eq, format!("center_{ee}_{j}"), e, Rhs::c(0.0));
                                for v in [up, un] {
                                    bld.row(
                                        RowKind::Le,
                                        format!("nonneg_{}", bld.names[v]),
                                        vec![(v, Coef::Const(-1.0))],
                                        Rhs::c(0.0),
                                    );
                                }
                                continue;
                            }
                            let u = bld.var(format!("center_{ee}_{j}"), centering);
                            for sign in [1.0, -1.0] {
                                let mut e: Vec<(usize, Coef)> = (0..k)
                                    .map(|l| (y[ci].start + l, Coef::Const(-sign / k as f64)))
                                    .collect();
                                e.push((y[ci].start + j, Coef::Const(sign)));
                                e.push((u, Coef::Const(-1.0)));
                                bld.row(
                                    RowKind::Le,
                                    format!(
                                        "center_{ee}_{j}_{}",
                                        if sign > 0.0 { "p" } else { "m" }
                                    ),
                                    e,
                                    Rhs::c(0.0),
                                );
                            }
                        }
                    }
                }
            }
            Variant::MinMaxTorqueRatio => {
                let s = bld.var("max_torque_ratio".into(), 1.0);
                bld.row(
                    RowKind::Le,
                    "nonneg_ratio".into(),
                    vec![(s, Coef::Const(-1.0))],
                    Rhs::c(0.0),
                );
                for &(j, tmax) in &limited {
                    // Rows scaled by 1/τmax (|τ_j|/τmax_j ≤ s), so joints of very different
                    // limits stay well conditioned; a zero-authority joint keeps τ_j = 0.
                    let (k, cs) = if tmax > 0.0 {
                        (1.0 / tmax, -1.0)
                    } else {
                        (1.0, 0.0)
                    };
                    if explicit {
                        // u_j = τ_j/τmax_j as a variable: u_j + D_j y/τmax = c_j/τmax, |u_j| ≤ s.
                        let u = bld.var(format!("tau_ratio_{}", jname(j)), 0.0);
                        let mut e: Vec<(usize, Coef)> = tau_terms(j, -k);
                        e.push((u, Coef::Const(1.0)));
                        bld.row(
                            RowKind::Eq,
                            format!("torque_ratio_{}", jname(j)),
                            e,
                            tau_rhs(j, k),
                        );
                        bld.row(
                            RowKind::Le,
                            format!("tau_le_s_{}", jname(j)),
                            vec![(u, Coef::Const(1.0)), (s, Coef::Const(cs))],
                            Rhs::c(0.0),
                        );
                        bld.row(
                            RowKind::Le,
                            format!("neg_tau_le_s_{}", jname(j)),
                            vec![(u, Coef::Const(-1.0)), (s, Coef::Const(cs))],
                            Rhs::c(0.0),
                        );
                        continue;
                    }
                    for sign in [1.0, -1.0] {
                        let mut e: Vec<(usize, Coef)> = tau_terms(j, sign * k);
                        e.push((s, Coef::Const(cs)));
                        let r2 = tau_rhs(j, -sign * k);
                        let name = if sign > 0.0 {
                            "tau_le_s"
                        } else {
                            "neg_tau_le_s"
                        };
                        bld.row(RowKind::Le, format!("{name}_{}", jname(j)), e, r2);
                    }
                }
            }
            Variant::TorqueElastic { cap } => {
                for &(j, tmax) in &limited {
                    if cap.is_finite() {
                        let c = cap * tmax;
                        let r = tau_rhs(j, -1.0);
                        bld.row(
                            RowKind::Le,
                            format!("tau_cap_{}", jname(j)),
                            tau_terms(j, 1.0),
                            Rhs { constant: c, ..r },
                        );
                        let r = tau_rhs(j, 1.0);
                        bld.row(
                            RowKind::Le,
                            format!("neg_tau_cap_{}", jname(j)),
                            tau_terms(j, -1.0),
                            Rhs { constant: c, ..r },
                        );
                    }
                    let sg = bld.var(format!("excess_{}", jname(j)), 1.0 / tmax.max(1e-3));
                    bld.row(
                        RowKind::Le,
                        format!("nonneg_excess_{}", jname(j)),
                        vec![(sg, Coef::Const(-1.0))],
                        Rhs::c(0.0),
                    );
                    // τ ≤ τmax + σ  ⇔  −D y − σ ≤ τmax − c
                    let mut e = tau_terms(j, 1.0);
                    e.push((sg, Coef::Const(-1.0)));
                    let r = tau_rhs(j, -1.0);
                    bld.row(
                        RowKind::Le,
                        format!("tau_le_{}", jname(j)),
                        e,
                        Rhs {
                            constant: tmax,
                            ..r
                        },
                    );
                    let mut e = tau_terms(j, -1.0);
                    e.push((sg, Coef::Const(-1.0)));
                    let r = tau_rhs(j, 1.0);
                    bld.row(
                        RowKind::Le,
                        format!("neg_tau_le_{}", jname(j)),
                        e,
                        Rhs {
                            constant: tmax,
                            ..r
                        },
                    );
                }
            }
            // Their slack rows are made with their variables.
            Variant::FrictionElastic | Variant::WrenchElastic => {}
            Variant::NearestWrench => {
                for &(j, tmax) in &limited {
                    let r = tau_rhs(j, -1.0);
                    bld.row(
                        RowKind::Le,
                        format!("tau_le_{}", jname(j)),
                        tau_terms(j, 1.0),
                        Rhs {
                            constant: tmax,
                            ..r
                        },
                    );
                    let r = tau_rhs(j, 1.0);
                    bld.row(
                        RowKind::Le,
                        format!("neg_tau_le_{}", jname(j)),
                        tau_terms(j, -1.0),
                        Rhs {
                            constant: tmax,
                            ..r
                        },
                    );
                }
            }
        }
        // ---- second-order cones ----
        let centering = if let Variant::Torque { centering } = variant {
            centering
        } else {
            0.0
        };
        for (ci, c) in cones.iter().enumerate() {
            if !c.exact {
                continue;
            }
            let ee = model.end_effector_name(c.contact.end_effector).to_string();
            let s = y[ci].start;
            let row0: Vec<(usize, Coef)> = (0..3)
                .map(|k| (s + k, Coef::MuN { contact: ci, k }))
                .collect();
            bld.row(RowKind::Soc, format!("cone_{ee}_n"), row0, Rhs::c(0.0));
            for (a, t) in c.tangents.iter().enumerate() {
                let e = (0..3).map(|k| (s + k, Coef::Const(-t[k]))).collect();
                bld.row(
                    RowKind::Soc,
                    format!("cone_{ee}_t{}", a + 1),
                    e,
                    Rhs::c(0.0),
                );
            }
            if centering > 0.0 {
                let mu = c.mu.unwrap_or(1.0);
                let u = bld.var(format!("center_{ee}"), centering);
                bld.row(
                    RowKind::Soc,
                    format!("center_{ee}_u"),
                    vec![(u, Coef::Const(-1.0))],
                    Rhs::c(0.0),
                );
                for (a, t) in c.tangents.iter().enumerate() {
                    let e = (0..3).map(|k| (s + k, Coef::Const(-t[k] / mu))).collect();
                    bld.row(
                        RowKind::Soc,
                        format!("center_{ee}_t{}", a + 1),
                        e,
                        Rhs::c(0.0),
                    );
                }
            }
        }
        // Order rows: equalities, inequalities, then SOC groups of 3 in order.
        let mut order: Vec<usize> = (0..bld.rows.len()).collect();
        order.sort_by_key(|&r| match bld.rows[r].kind {
            RowKind::Eq => 0,
            RowKind::Le => 1,
            RowKind::Soc => 2,
        });
        let neq = bld.rows.iter().filter(|r| r.kind == RowKind::Eq).count();
        let nle = bld.rows.iter().filter(|r| r.kind == RowKind::Le).count();
        let nsoc = bld.rows.len() - neq - nle;
        let mut cone_blocks = Vec::new();
        if neq > 0 {
            cone_blocks.push(ConeBlock::Zero(neq));
        }
        if nle > 0 {
            cone_blocks.push(ConeBlock::Nonnegative(nle));
        }
        for _ in 0..nsoc / 3 {
            cone_blocks.push(ConeBlock::SecondOrder(3));
        }
        let n = bld.names.len();
        let m = bld.rows.len();
        // Triplets -> CSC with merged duplicates.
        let mut trip: Vec<(usize, usize, Coef)> = Vec::new();
        let mut rhs = Vec::with_capacity(m);
        let mut row_names = Vec::with_capacity(m);
        let mut row_kinds = Vec::with_capacity(m);
        for (newr, &r) in order.iter().enumerate() {
            let row = &bld.rows[r];
            for &(col, coef) in &row.entries {
                trip.push((col, newr, coef));
            }
            rhs.push(row.rhs);
            row_names.push(row.name.clone());
            row_kinds.push(row.kind);
        }
        trip.sort_by_key(|t| (t.0, t.1));
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::new();
        let mut terms = Vec::new();
        let mut last: Option<(usize, usize)> = None;
        for (col, row, coef) in trip {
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
        let nnz = rowval.len();
        let simplex = if use_simplex {
            if nsoc > 0 {
                return Err(Error::invalid(
                    "solver",
                    "the simplex solves linear programs only: exact (second-order) friction cones need the interior-point method",
                ));
            }
            let mut constant = vec![true; nnz];
            for &(k, coef) in &terms {
                if !matches!(coef, Coef::Const(_)) {
                    constant[k] = false;
                }
            }
            Some(Simplex::new(
                m,
                neq,
                &colptr,
                &rowval,
                &constant,
                SimplexSettings::default(),
            ))
        } else {
            None
        };
        let gens: Vec<DMatrix<f64>> = cones
            .iter()
            .map(|c| DMatrix::zeros(3, c.ncone() + c.slack.len()))
            .collect();
        let g: Vec<DMatrix<f64>> = cones
            .iter()
            .map(|c| DMatrix::zeros(nv, c.ncone() + c.slack.len()))
            .collect();
        let mut p = ForceProgram {
            variant,
            contacts: cones,
            limited,
            nb,
            nv,
            y,
            var_names: bld.names,
            row_names,
            row_kinds,
            cones: cone_blocks,
            colptr,
            rowval,
            terms,
            rhs,
            q: bld.cost,
            nz: vec![0.0; nnz],
            b: vec![0.0; m],
            gens,
            g,
            gq: DVector::zeros(nv),
            f0q: DVector::zeros(nv),
            wdes: [0.0; 6],
            wext: base_wrench(model, &holds.external_wrench),
            friction_scale: 1.0,
            settings: settings.solve.clone(),
            solver: None,
            simplex,
            used_simplex: false,
            status: Status::Failed,
            xsol: vec![0.0; n],
        };
        p.fill_generators();
        Ok(p)
    }

    /// Number of variables.
    pub fn num_variables(&self) -> usize {
        self.var_names.len()
    }
    /// Number of rows (equalities, inequalities, cone rows).
    pub fn num_rows(&self) -> usize {
        self.row_names.len()
    }

    /// Scales every friction coefficient by `rho` (> 0) from the next update on (used by the
    /// friction-margin search; 1 by default).
    pub fn set_friction_scale(&mut self, rho: f64) {
        self.friction_scale = rho;
        self.fill_generators();
    }

    fn fill_generators(&mut self) {
        let rho = self.friction_scale;
        for (c, f) in self.contacts.iter().zip(self.gens.iter_mut()) {
            let mut col = 0;
            if c.exact {
                for k in 0..3 {
                    for r in 0..3 {
                        f[(r, k)] = if r == k { 1.0 } else { 0.0 };
                    }
                }
                col = 3;
            } else {
                for e in &c.edges {
                    let en = c.normal * e.dot(&c.normal);
                    let v = en + (e - en) * rho;
                    f.fixed_view_mut::<3, 1>(0, col).copy_from(&v);
                    col += 1;
                }
            }
            for s in &c.slack {
                f.fixed_view_mut::<3, 1>(0, col).copy_from(s);
                col += 1;
            }
        }
    }

    /// Refreshes every number from the kinematics in `data` (contact Jacobians and
    /// generalized gravity of [`update_kinematics`](crate::update_kinematics)) and the desired
    /// base wrench `w_des` (base coordinates: 6, 3 or 0 values). Does not allocate after the
    /// first call.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `w_des` has the wrong length or is not finite.
    pub fn update(&mut self, data: &Data, w_des: &[f64]) -> Result<()> {
        crate::kinematics::check_vec("desired base wrench", w_des, self.nb)?;
        self.wdes[..self.nb].copy_from_slice(w_des);
        self.gq.copy_from(&data.gravity);
        self.f0q.fill(0.0);
        for (ci, c) in self.contacts.iter().enumerate() {
            let j = &data.contact_jacobians[c.contact.end_effector];
            // G = Jᵀ F
            self.g[ci].gemm_tr(1.0, j, &self.gens[ci], 0.0);
            if c.adhesion != 0.0 {
                let f0 = c.normal * (-c.adhesion);
                for col in 0..self.nv {
                    self.f0q[col] += j[(0, col)] * f0.x + j[(1, col)] * f0.y + j[(2, col)] * f0.z;
                }
            }
        }
        self.nz.fill(0.0);
        for &(k, coef) in &self.terms {
            self.nz[k] += match coef {
                Coef::Const(v) => v,
                Coef::G {
                    contact,
                    q,
                    gen,
                    scale,
                } => scale * self.g[contact][(q, gen)],
                Coef::MuN { contact, k } => {
                    let c = &self.contacts[contact];
                    -c.mu.unwrap_or(0.0) * self.friction_scale * c.normal[k]
                }
            };
        }
        for (r, rhs) in self.rhs.iter().enumerate() {
            let mut v = rhs.constant;
            for &(src, k) in &rhs.terms[..rhs.len] {
                v += k * match src {
                    Src::Gq(i) => self.gq[i],
                    Src::F0q(i) => self.f0q[i],
                    Src::Wdes(i) => self.wdes[i],
                    Src::Wext(i) => self.wext[i],
                };
            }
            // Base rows (the first `nb` rows) also carry −Σ J_baseᵀ f0; torque and
            // centering equalities take theirs from their own terms.
            if r < self.nb {
                v -= self.f0q[r];
            }
            self.b[r] = v;
        }
        match &mut self.solver {
            Some(s) => s.update(&self.nz, &self.b, None)?,
            None if self.simplex.is_some() => {}
            None => self.solver = Some(self.build_solver()?),
        }
        Ok(())
    }

    /// clarabel over the program as last updated.
    fn build_solver(&self) -> Result<Solver> {
        Solver::new(
            self.b.len(),
            self.colptr.clone(),
            self.rowval.clone(),
            self.nz.clone(),
            &self.b,
            &self.q,
            &self.cones,
            &self.settings,
        )
    }

    /// Solves the program as last updated, with the program's method. The simplex does not
    /// allocate; clarabel allocates inside every solve (its timers).
    pub fn solve(&mut self) -> Status {
        if let Some(lp) = &mut self.simplex {
            self.used_simplex = true;
            self.status = lp.solve(&self.nz, &self.b, &self.q);
            if matches!(self.status, Status::Solved { .. }) {
                self.xsol.copy_from_slice(lp.x());
            }
            return self.status;
        }
        self.solve_interior_point()
    }

    fn solve_interior_point(&mut self) -> Status {
        self.used_simplex = false;
        if self.solver.is_none() {
            match self.build_solver() {
                Ok(s) => self.solver = Some(s),
                Err(_) => {
                    self.status = Status::Failed;
                    return self.status;
                }
            }
        }
        self.status = match &mut self.solver {
            Some(s) => s.solve(),
            None => Status::Failed,
        };
        if let Some(s) = &self.solver {
            if self.xsol.len() == s.x().len() {
                self.xsol.copy_from_slice(s.x());
            } else {
                self.xsol = s.x().to_vec();
            }
        }
        self.status
    }

    /// Solves; when the solver stops short of a clean answer (reduced accuracy or failure),
    /// solves again with clarabel and iterative refinement on (allocates: for checks, not for
    /// control ticks).
    pub fn solve_robust(&mut self) -> Status {
        let st = self.solve();
        if matches!(st, Status::Solved { almost: false } | Status::Infeasible)
            || (self.settings.iterative_refinement && !self.used_simplex)
        {
            return st;
        }
        self.refine_and_resolve()
    }

    /// Rebuilds the interior-point solver with iterative refinement on and solves again
    /// (whatever the program's method).
    pub fn refine_and_resolve(&mut self) -> Status {
        self.settings.iterative_refinement = true;
        if let Ok(s) = self.build_solver() {
            self.solver = Some(s);
        }
        self.solve_interior_point()
    }

    /// Iterations of the last solve: interior-point iterations, or simplex pivots.
    pub fn iterations(&self) -> u32 {
        if self.used_simplex {
            self.simplex.as_ref().map_or(0, |s| s.iterations() as u32)
        } else {
            self.solver.as_ref().map_or(0, |s| s.iterations())
        }
    }

    /// Forgets the simplex's warm basis (the next solve starts from scratch).
    pub fn reset_warm_start(&mut self) {
        if let Some(s) = &mut self.simplex {
            s.reset();
        }
    }

    /// The simplex (method [`Method::Simplex`]).
    pub fn simplex(&self) -> Option<&Simplex> {
        self.simplex.as_ref()
    }

    /// The last solve's status.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The interior-point solver, once built (after an update, or a simplex fallback).
    pub fn solver(&self) -> Option<&Solver> {
        self.solver.as_ref()
    }

    /// The last solution's objective value `qᵀx` (the program's own, e.g. J1 + W·J2).
    pub fn objective(&self) -> f64 {
        self.q.iter().zip(&self.xsol).map(|(a, b)| a * b).sum()
    }

    /// The last primal solution.
    pub fn x(&self) -> &[f64] {
        &self.xsol
    }

    /// Value of variable `name` in the last solution.
    pub fn value(&self, name: &str) -> Option<f64> {
        let i = self.var_names.iter().position(|n| n == name)?;
        self.x().get(i).copied()
    }

    /// Contact force of contact `i` (world, N) in the last solution, cone and slack parts
    /// together, adhesion offset included.
    pub fn force(&self, i: usize) -> Vec3 {
        let c = &self.contacts[i];
        let x = self.x();
        let mut f = c.normal * (-c.adhesion);
        for (gen, k) in self.y[i].clone().enumerate() {
            f += self.gens[i].fixed_view::<3, 1>(0, gen).into_owned() * x[k];
        }
        f
    }

    /// Joint torques `τ = g − Σ Jᵢᵀ fᵢ` of the last solution into `out` (one per joint
    /// coordinate), from the kinematics in `data`. Does not allocate.
    pub fn joint_torques(&self, data: &Data, out: &mut [f64]) {
        let off = self.nb;
        for (j, o) in out.iter_mut().enumerate() {
            *o = data.gravity[off + j];
        }
        for (i, c) in self.contacts.iter().enumerate() {
            let f = self.force(i);
            let jm = &data.contact_jacobians[c.contact.end_effector];
            for (j, o) in out.iter_mut().enumerate() {
                let col = off + j;
                *o -= jm[(0, col)] * f.x + jm[(1, col)] * f.y + jm[(2, col)] * f.z;
            }
        }
    }

    /// Tangential force beyond the cone (diagnosis variants), world N.
    pub(crate) fn slip(&self, i: usize) -> Vec3 {
        let c = &self.contacts[i];
        let x = self.x();
        let mut f = Vec3::zeros();
        for (gen, k) in self.y[i].clone().enumerate().skip(c.ncone()) {
            f += self.gens[i].fixed_view::<3, 1>(0, gen).into_owned() * x[k];
        }
        f
    }

    /// Shifts the cone variables of the last solution by the minimum-norm correction that
    /// zeroes the base-balance residual, moving only edge weights away from their bounds (so
    /// no cone is left): the interior-point solution balances to ~1e-8, this to ~1e-13.
    /// The correction is kept only when it is below 1e-6 (it always is after a solve).
    pub fn polish(&mut self) {
        let nb = self.nb;
        if nb == 0 || self.xsol.is_empty() {
            return;
        }
        let mut free = vec![false; self.var_names.len()];
        for (c, yr) in self.contacts.iter().zip(&self.y) {
            if !c.exact {
                for col in yr.start..yr.start + c.ncone() {
                    free[col] = self.xsol[col] > 1e-7;
                }
            }
        }
        let mut xs = self.xsol.clone();
        let column = |col: usize| {
            let mut a = [0.0; 6];
            for k in self.colptr[col]..self.colptr[col + 1] {
                if self.rowval[k] < nb {
                    a[self.rowval[k]] = self.nz[k];
                }
            }
            a
        };
        for _ in 0..2 {
            let mut r = nalgebra::Vector6::<f64>::zeros();
            for (col, xv) in xs.iter().enumerate() {
                let a = column(col);
                for row in 0..nb {
                    r[row] += a[row] * xv;
                }
            }
            for row in 0..nb {
                r[row] -= self.b[row];
            }
            let mut aat = nalgebra::Matrix6::<f64>::zeros();
            for col in (0..xs.len()).filter(|&c| free[c]) {
                let a = nalgebra::Vector6::from_column_slice(&column(col));
                aat += a * a.transpose();
            }
            for i in nb..6 {
                aat[(i, i)] = 1.0;
            }
            let Some(inv) = aat.try_inverse() else { return };
            let w = inv * r;
            for col in (0..xs.len()).filter(|&c| free[c]) {
                let a = nalgebra::Vector6::from_column_slice(&column(col));
                xs[col] -= a.dot(&w);
            }
        }
        if xs.iter().zip(&self.xsol).all(|(a, b)| (a - b).abs() < 1e-6) {
            self.xsol = xs;
        }
    }

    /// Writes the program (as last updated) in CPLEX LP format, readable by GLPK
    /// (`glpsol --lp`), HiGHS, CPLEX and Gurobi.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the program has second-order cones (exact friction
    /// cones cannot be written as an LP); I/O errors as [`Error::Io`].
    pub fn write_lp(&self, out: &mut impl std::io::Write, title: &str) -> Result<()> {
        if self.row_kinds.contains(&RowKind::Soc) {
            return Err(Error::invalid("--export-lp", "exact (second-order) friction cones cannot be written as an LP; use --cone pyramid"));
        }
        let io = |e: std::io::Error| Error::Io {
            path: "<lp export>".into(),
            source: e,
        };
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.row_names.len()];
        for col in 0..self.var_names.len() {
            for k in self.colptr[col]..self.colptr[col + 1] {
                // Round-off terms (|c| < 1e-14, from Jacobian entries that are zero in exact
                // arithmetic) are left out: simplex codes take them for real pivots.
                if self.nz[k].abs() >= 1e-14 {
                    rows[self.rowval[k]].push((col, self.nz[k]));
                }
            }
        }
        let term = |c: f64, name: &str| {
            format!(
                "{} {:.17e} {}",
                if c < 0.0 { "-" } else { "+" },
                c.abs(),
                name
            )
        };
        writeln!(out, "\\ {title}").map_err(io)?;
        writeln!(
            out,
            "\\ written by climb {}; variables: {}, rows: {}",
            env!("CARGO_PKG_VERSION"),
            self.var_names.len(),
            self.row_names.len()
        )
        .map_err(io)?;
        writeln!(out, "Minimize").map_err(io)?;
        let mut obj = String::from(" obj:");
        let mut any = false;
        for (i, c) in self.q.iter().enumerate() {
            if *c != 0.0 {
                obj.push(' ');
                obj.push_str(&term(*c, &self.var_names[i]));
                any = true;
            }
        }
        if !any {
            obj.push_str(&format!(" + 0 {}", self.var_names[0]));
        }
        writeln!(out, "{obj}").map_err(io)?;
        writeln!(out, "Subject To").map_err(io)?;
        for (r, entries) in rows.iter().enumerate() {
            let mut line = format!(" {}:", self.row_names[r]);
            if entries.is_empty() {
                line.push_str(&format!(" + 0 {}", self.var_names[0]));
            }
            for (col, v) in entries {
                line.push(' ');
                line.push_str(&term(*v, &self.var_names[*col]));
            }
            let op = if self.row_kinds[r] == RowKind::Eq {
                "="
            } else {
                "<="
            };
            line.push_str(&format!(" {op} {:.17e}", self.b[r]));
            writeln!(out, "{line}").map_err(io)?;
        }
        writeln!(out, "Bounds").map_err(io)?;
        for n in &self.var_names {
            writeln!(out, " {n} free").map_err(io)?;
        }
        writeln!(out, "End").map_err(io)?;
        Ok(())
    }
}
