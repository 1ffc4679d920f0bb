//! [`ForceProgram`]: the force program of one stance, its settings, and the per-tick
//! refresh of its numbers from the kinematics. Its structure (variables, rows, sparsity) is
//! fixed at construction by [`variants`](super::variants); [`ForceProgram::update`] only
//! rewrites numbers, so a control tick is arithmetic over fixed buffers.

use nalgebra::{DMatrix, DVector};

use super::builder::{Coef, Layout, Src};
use super::cones::{ConeMode, ContactCone};
use super::variants::{self, Form, Handles, Variant};
use crate::contact::Contact;
use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::math::{check_vec, Vec3};
use crate::model::Model;
use crate::solve::simplex::{Simplex, SimplexSettings};
use crate::solve::{SolveSettings, Solver, Status};

/// Which solver a force program uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// The simplex for a linear program (every cone a pyramid or given edges), the interior
    /// point when it has an exact cone (default).
    #[default]
    Auto,
    /// clarabel's interior-point method: any program, exact cones included; on a non-unique
    /// optimum it returns the centre of the optimal face.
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
    /// The solver (default: [`Method::Auto`], the simplex for linear programs).
    pub method: Method,
    /// The J1 program's torque limits ([`Variant::Torque`]) times this factor, in (0, 1]
    /// (default 1; the margin-first check searches it, see
    /// [`ForceProgram::set_torque_scale`]).
    pub torque_scale: f64,
    /// Give every contact a normal-force limit row, not only those whose hold has a
    /// `max_normal_force`, so that [`ForceProgram::set_normal_limit`] can bound any contact
    /// per solve (a controller unloading a limb before it lifts it; default: false).
    pub normal_limits: bool,
    /// Give every contact a least-normal-force row `f_n ≥ least` (its full friction cone
    /// kept), so that [`ForceProgram::set_least_normal_force`] can ask a contact to stay
    /// loaded (a controller that must not leave a held contact at zero force; default:
    /// false).
    pub least_normal_rows: bool,
}

impl Default for ProgramSettings {
    fn default() -> Self {
        ProgramSettings {
            cone: ConeMode::AsWritten,
            torque_limit: None,
            explicit_torques: true,
            solve: SolveSettings::default(),
            method: Method::Auto,
            torque_scale: 1.0,
            normal_limits: false,
            least_normal_rows: false,
        }
    }
}

impl ProgramSettings {
    /// Checks the values.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for invalid solver settings or a negative or non-finite torque
    /// limit.
    pub fn validate(&self) -> Result<()> {
        self.solve.validate()?;
        self.validate_torque_limit()
    }

    fn validate_torque_limit(&self) -> Result<()> {
        if !(self.torque_scale > 0.0 && self.torque_scale <= 1.0) {
            return Err(Error::invalid(
                "torque scale",
                format!("{} (it must be in (0, 1])", self.torque_scale),
            ));
        }
        if let Some(t) = self.torque_limit {
            if !Model::valid_torque_limit(t) {
                return Err(Error::invalid(
                    "torque limit",
                    format!("{t} (give 0, or a limit from 1e-9 to 1e12)"),
                ));
            }
        }
        Ok(())
    }
}

/// The force program of one stance: structure fixed at construction, numbers refreshed by
/// [`ForceProgram::update`], solved by clarabel or the simplex ([`Method`]).
#[derive(Debug)]
pub struct ForceProgram {
    pub(super) variant: Variant,
    pub(super) contacts: Vec<ContactCone>,
    /// Torque-limited coordinates and their limits `(joint coordinate index, τmax)`.
    pub(super) limited: Vec<(usize, f64)>,
    pub(super) handles: Handles,
    pub(super) nb: usize,
    pub(super) layout: Layout,
    /// Current numbers of `A` (one per nonzero of the layout) and `b`.
    pub(super) nz: Vec<f64>,
    pub(super) b: Vec<f64>,
    /// Per contact: the generator matrix `F` (3 × generators); the program's entries
    /// `G = Jᵀ F` are formed entry by entry at each update (only those of its pattern).
    pub(super) gens: Vec<DMatrix<f64>>,
    gq: DVector<f64>,
    f0q: DVector<f64>,
    wdes: [f64; 6],
    wext: [f64; 6],
    pub(super) friction_scale: f64,
    pub(super) torque_scale: f64,
    /// Per contact, the normal-force limit of its row (if it has one).
    normal_limit: Vec<f64>,
    /// Per contact, the least normal force asked of it (N; 0 unless set).
    least_normal: Vec<f64>,
    pub(super) settings: SolveSettings,
    pub(super) solver: Option<Solver>,
    pub(super) simplex: Option<Simplex>,
    pub(super) used_simplex: bool,
    pub(super) status: Status,
    pub(super) xsol: Vec<f64>,
}

impl ForceProgram {
    /// Builds the program of `contacts` on `holds` for `model` (structure only; call
    /// [`update`](Self::update) before solving).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a hold normal out of a planar robot's plane, a negative or
    /// non-finite torque limit or centering weight, exact cones with the simplex.
    pub fn new(
        model: &Model,
        holds: &HoldSet,
        contacts: &[Contact],
        variant: Variant,
        settings: &ProgramSettings,
    ) -> Result<ForceProgram> {
        settings.solve.validate()?;
        variant.validate()?;
        settings.validate_torque_limit()?;
        let cones = contacts
            .iter()
            .map(|c| {
                ContactCone::new(
                    model,
                    holds.get(c.hold),
                    *c,
                    settings.cone,
                    variant.has_slip(),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        let use_simplex = match settings.method {
            Method::Simplex => true,
            Method::Auto => !cones.iter().any(|c| c.is_exact()),
            Method::InteriorPoint => false,
        };
        let limited: Vec<(usize, f64)> = (0..model.nq())
            .filter_map(|i| model.torque_limit(i, settings.torque_limit).map(|t| (i, t)))
            .collect();
        let form = Form {
            simplex: use_simplex,
            explicit: settings.explicit_torques && !use_simplex,
            normal_limits: settings.normal_limits,
            least_normal: settings.least_normal_rows,
        };
        let (builder, handles) = variants::build(model, &cones, &limited, variant, form);
        let layout = builder.finish();
        let simplex = if use_simplex {
            if layout.nsoc > 0 {
                return Err(Error::invalid(
                    "solver",
                    "the simplex solves linear programs only: exact (second-order) friction cones need the interior-point method",
                ));
            }
            Some(Simplex::new(
                layout.row_names.len(),
                layout.neq,
                &layout.colptr,
                &layout.rowval,
                &layout.constant_entries(),
                SimplexSettings::default(),
            ))
        } else {
            None
        };
        let nv = model.nv();
        let gens = cones.iter().map(|c| DMatrix::zeros(3, c.ngen())).collect();
        let normal_limit = cones
            .iter()
            .map(|c| c.max_normal.unwrap_or(super::NO_NORMAL_LIMIT))
            .collect();
        let mut p = ForceProgram {
            variant,
            contacts: cones,
            limited,
            handles,
            nb: model.base.nv(),
            nz: vec![0.0; layout.rowval.len()],
            b: vec![0.0; layout.row_names.len()],
            xsol: vec![0.0; layout.var_names.len()],
            layout,
            gens,
            gq: DVector::zeros(nv),
            f0q: DVector::zeros(nv),
            wdes: [0.0; 6],
            wext: model.base.wrench_to_rows(&holds.external_wrench),
            friction_scale: 1.0,
            torque_scale: settings.torque_scale,
            least_normal: vec![0.0; contacts.len()],
            normal_limit,
            settings: settings.solve.clone(),
            solver: None,
            simplex,
            used_simplex: false,
            status: Status::Failed,
        };
        p.fill_generators();
        Ok(p)
    }

    /// [`new`](Self::new), then [`update`](Self::update) from the kinematics in `data` with
    /// no desired wrench: the program of a stance, ready to solve.
    ///
    /// # Errors
    /// As [`new`](Self::new) and [`update`](Self::update).
    pub fn build(
        model: &Model,
        holds: &HoldSet,
        contacts: &[Contact],
        variant: Variant,
        settings: &ProgramSettings,
        data: &Data,
    ) -> Result<ForceProgram> {
        let mut p = ForceProgram::new(model, holds, contacts, variant, settings)?;
        p.update(data, &[0.0; 6][..p.nb])?;
        Ok(p)
    }

    /// Whether the program of these contacts is a linear program (no exact cone: the
    /// simplex can solve it).
    ///
    /// # Errors
    /// As [`ForceProgram::new`] for the holds.
    pub fn is_linear(
        model: &Model,
        holds: &HoldSet,
        contacts: &[Contact],
        settings: &ProgramSettings,
    ) -> Result<bool> {
        for c in contacts {
            let cone = ContactCone::new(model, holds.get(c.hold), *c, settings.cone, false)?;
            if cone.is_exact() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// [`update`](Self::update), then [`solve`](Self::solve): one control tick's program.
    /// Allocation-free with the simplex.
    ///
    /// # Errors
    /// As [`update`](Self::update).
    pub fn resolve(&mut self, data: &Data, w_des: &[f64]) -> Result<Status> {
        self.update(data, w_des)?;
        Ok(self.solve())
    }

    /// Number of base rows of the balance (6, 3 or 0): the length of a desired wrench.
    pub fn num_base_rows(&self) -> usize {
        self.nb
    }
    /// The variant.
    pub fn variant(&self) -> Variant {
        self.variant
    }
    /// Handles to the program's variables.
    pub fn handles(&self) -> &Handles {
        &self.handles
    }
    /// The cone of contact `i` (in the order given to [`new`](Self::new)).
    pub fn cone(&self, i: usize) -> &ContactCone {
        &self.contacts[i]
    }
    /// Number of contacts.
    pub fn num_contacts(&self) -> usize {
        self.contacts.len()
    }
    /// Torque-limited joint coordinates and their limits `(coordinate index, τmax)`.
    pub fn limited(&self) -> &[(usize, f64)] {
        &self.limited
    }
    /// Number of variables.
    pub fn num_variables(&self) -> usize {
        self.layout.var_names.len()
    }
    /// Number of rows (equalities, inequalities, cone rows).
    pub fn num_rows(&self) -> usize {
        self.layout.row_names.len()
    }
    /// The name of variable `v` (as in the LP export).
    pub fn variable_name(&self, v: usize) -> &str {
        &self.layout.var_names[v]
    }

    /// Scales the torque limits of the J1 program ([`Variant::Torque`]: `|τ_j| ≤ k·τmax_j`)
    /// by `k` in (0, 1] from the next update on (the margin search; 1 by default). Other
    /// variants ignore it.
    pub fn set_torque_scale(&mut self, k: f64) {
        self.torque_scale = k;
    }

    /// Sets the cost of variable `v` (the direction a support region is probed in:
    /// [`Variant::ComShift`]); the simplex takes it at its next solve, warm from the last
    /// basis.
    pub fn set_cost(&mut self, v: super::VarId, cost: f64) {
        self.layout.cost[v.0] = cost;
        // The interior point takes its costs at set-up: rebuilt at its next solve.
        self.solver = None;
    }

    /// Scales every friction coefficient by `rho` (> 0) from the next update on (used by the
    /// friction-margin search; 1 by default).
    pub fn set_friction_scale(&mut self, rho: f64) {
        self.friction_scale = rho;
        self.fill_generators();
    }

    fn fill_generators(&mut self) {
        for (c, f) in self.contacts.iter().zip(self.gens.iter_mut()) {
            c.fill_generators(self.friction_scale, f);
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
        check_vec("desired base wrench", w_des, self.nb)?;
        self.wdes[..self.nb].copy_from_slice(w_des);
        self.gq.copy_from(&data.gravity);
        self.f0q.fill(0.0);
        for c in &self.contacts {
            let j = &data.contact_jacobians[c.contact.end_effector.idx()];
            if c.adhesion != 0.0 {
                let f0 = c.normal * (-c.adhesion);
                super::torques::add_jacobian_transpose(j, &f0, 1.0, 0, self.f0q.as_mut_slice());
            }
        }
        self.nz.fill(0.0);
        for &(k, coef) in &self.layout.terms {
            self.nz[k] += match coef {
                Coef::Const(v) => v,
                Coef::G {
                    contact,
                    q,
                    gen,
                    scale,
                } => {
                    // G[q, gen] = J[:, q] · F[:, gen] (both column-major, 3 rows).
                    let ee = self.contacts[contact].contact.end_effector.idx();
                    let j = &data.contact_jacobians[ee].as_slice()[3 * q..3 * q + 3];
                    let f = &self.gens[contact].as_slice()[3 * gen..3 * gen + 3];
                    scale * (j[0] * f[0] + j[1] * f[1] + j[2] * f[2])
                }
                Coef::MuN { contact, k } => {
                    let c = &self.contacts[contact];
                    -c.mu.unwrap_or(0.0) * self.friction_scale * c.normal[k]
                }
            };
        }
        self.fill_rhs();
        match &mut self.solver {
            Some(s) => s.update(&self.nz, &self.b, None)?,
            None if self.simplex.is_some() => {}
            None => self.solver = Some(self.build_solver()?),
        }
        Ok(())
    }

    /// Bounds contact `i`'s normal force by `limit` (N, ≥ 0; `None`: its hold's own
    /// `max_normal_force`, or none) from the next solve on, as the desired wrench changes:
    /// the right-hand sides are refreshed, the matrix is not (the simplex re-solves warm).
    /// Ramped to 0, the other contacts take the load: a limb unloaded before it lifts.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a contact index out of range, a negative or non-finite
    /// limit, or a program without a limit row for the contact (build it with
    /// [`ProgramSettings::normal_limits`]).
    pub fn set_normal_limit(&mut self, i: usize, limit: Option<f64>) -> Result<()> {
        let Some(c) = self.contacts.get(i) else {
            return Err(Error::invalid(
                "normal-force limit contact",
                format!("{i} of {} contacts", self.contacts.len()),
            ));
        };
        if !self.has_source(|src| matches!(src, Src::NormalLimit(k) if k == i)) {
            return Err(Error::invalid(
                "normal-force limit",
                format!("contact {i} has no limit row (build the program with normal_limits)"),
            ));
        }
        let v = match limit {
            Some(v) if v.is_finite() && v >= 0.0 => v.min(super::NO_NORMAL_LIMIT),
            Some(v) => {
                return Err(Error::invalid(
                    "normal-force limit",
                    format!("{v} (it must be finite and ≥ 0)"),
                ))
            }
            None => c.max_normal.unwrap_or(super::NO_NORMAL_LIMIT),
        };
        self.normal_limit[i] = v;
        self.refresh_rhs()
    }

    /// Asks at least `least` (N, ≥ 0; 0: nothing) of contact `i`'s normal force from the next
    /// solve on, capped by its normal-force limit (so that a contact being unloaded is asked
    /// less as its limit ramps down), its friction cone unchanged: a contact that is meant to
    /// hold is not left unloaded by the optimum (a foot at zero force loses its hold to any
    /// disturbance). Only right-hand sides change: the simplex re-solves warm. Does not
    /// allocate.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a contact index out of range, a negative or non-finite
    /// force, or a program without the rows (build it with
    /// [`ProgramSettings::least_normal_rows`]).
    pub fn set_least_normal_force(&mut self, i: usize, least: f64) -> Result<()> {
        if i >= self.contacts.len() {
            return Err(Error::invalid(
                "least normal force contact",
                format!("{i} of {} contacts", self.contacts.len()),
            ));
        }
        if !(least.is_finite() && least >= 0.0) {
            return Err(Error::invalid(
                "least normal force",
                format!("{least} N (it must be finite and ≥ 0)"),
            ));
        }
        if !self.has_source(|src| matches!(src, Src::LeastNormal(k) if k == i)) {
            return Err(Error::invalid(
                "least normal force",
                format!(
                    "contact {i} has no least-force row (build the program with least_normal_rows)"
                ),
            ));
        }
        self.least_normal[i] = least;
        self.refresh_rhs()
    }

    /// Whether some row's right-hand side takes a number from a source `is` accepts (the
    /// rows a per-solve change needs).
    fn has_source(&self, is: impl Fn(Src) -> bool) -> bool {
        self.layout
            .rhs
            .iter()
            .any(|r| r.terms[..r.len].iter().any(|&(src, _)| is(src)))
    }

    /// The right-hand sides refilled from their sources and handed to the interior-point
    /// solver, if there is one (the simplex reads them at its next solve).
    fn refresh_rhs(&mut self) -> Result<()> {
        self.fill_rhs();
        if let Some(s) = &mut self.solver {
            s.update(&self.nz, &self.b, None)?;
        }
        Ok(())
    }

    /// The least normal force asked of contact `i` now (N): the one set, capped by its
    /// normal-force limit.
    pub fn least_normal_force(&self, i: usize) -> f64 {
        self.least_normal[i].min(self.normal_limit[i])
    }

    /// Changes only the desired base wrench (the kinematics of the last
    /// [`update`](Self::update) kept): the right-hand sides are refreshed, the matrix is
    /// not, so the simplex's next solve starts from its last factorisation, as an LP solver
    /// re-solves after a change of bounds. Does not allocate.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `w_des` has the wrong length or is not finite.
    pub fn set_desired_wrench(&mut self, w_des: &[f64]) -> Result<()> {
        check_vec("desired base wrench", w_des, self.nb)?;
        self.wdes[..self.nb].copy_from_slice(w_des);
        self.refresh_rhs()
    }

    /// `b` from the sources of every right-hand side.
    fn fill_rhs(&mut self) {
        for (r, rhs) in self.layout.rhs.iter().enumerate() {
            let mut v = rhs.constant;
            for &(src, k) in &rhs.terms[..rhs.len] {
                v += k * match src {
                    Src::Gq(i) => self.gq[i],
                    Src::F0q(i) => self.f0q[i],
                    Src::Wdes(i) => self.wdes[i],
                    Src::Wext(i) => self.wext[i],
                    Src::TorqueScale => self.torque_scale,
                    Src::NormalLimit(c) => self.normal_limit[c],
                    Src::LeastNormal(c) => self.least_normal_force(c),
                };
            }
            // Base rows (the first `nb` rows) also carry −Σ J_baseᵀ f0; torque and
            // centering equalities take theirs from their own terms.
            if r < self.nb {
                v -= self.f0q[r];
            }
            self.b[r] = v;
        }
    }

    /// The last solution's objective value `qᵀx` (the program's own, e.g. J1 + W·J2).
    pub fn objective(&self) -> f64 {
        self.layout
            .cost
            .iter()
            .zip(&self.xsol)
            .map(|(a, b)| a * b)
            .sum()
    }

    /// The last primal solution.
    pub fn x(&self) -> &[f64] {
        &self.xsol
    }

    /// Value of variable `v` in the last solution.
    pub fn value_of(&self, v: super::VarId) -> f64 {
        self.xsol[v.0]
    }

    /// Value of variable `name` (as in the LP export) in the last solution. Readers inside
    /// the library use [`handles`](Self::handles) instead.
    pub fn value(&self, name: &str) -> Option<f64> {
        let i = self.layout.var_names.iter().position(|n| n == name)?;
        self.x().get(i).copied()
    }

    /// The cone variables of contact `i` in the last solution (edge weights, or the force of
    /// an exact cone).
    pub fn cone_values(&self, i: usize) -> &[f64] {
        self.handles.cone[i].values(&self.xsol)
    }

    /// Contact force of contact `i` (world, N) in the last solution, cone and slack parts
    /// together, adhesion offset included.
    #[inline]
    pub fn force(&self, i: usize) -> Vec3 {
        let c = &self.contacts[i];
        c.normal * (-c.adhesion) + self.generated(i, 0)
    }

    /// `Σ F[:, gen] y_gen` over the generators of contact `i` from `first` on.
    #[inline]
    fn generated(&self, i: usize, first: usize) -> Vec3 {
        let h = &self.handles;
        let mut f = Vec3::zeros();
        for (gen, k) in (h.cone[i].start..h.slip[i].end).enumerate().skip(first) {
            f += self.gens[i].fixed_view::<3, 1>(0, gen).into_owned() * self.xsol[k];
        }
        f
    }

    /// Tangential force beyond the cone (friction and wrench diagnoses), world N.
    pub fn slip(&self, i: usize) -> Vec3 {
        self.generated(i, self.contacts[i].ncone())
    }

    /// Joint torques `τ = g − Σ Jᵢᵀ fᵢ` of the last solution into `out` (one per joint
    /// coordinate), from the kinematics in `data`. Does not allocate.
    pub fn joint_torques(&self, data: &Data, out: &mut [f64]) {
        super::torques::joint_torques(
            data,
            self.nb,
            self.contacts
                .iter()
                .enumerate()
                .map(|(i, c)| (c.contact.end_effector, self.force(i))),
            out,
        );
    }

    /// `max_j |τ_j|/τmax_j` over the torque-limited coordinates of the last solution
    /// ([`torque_usage`] each), its joint torques written into `tau` (one per joint
    /// coordinate): the min-max ratio's measure. Does not allocate.
    pub fn max_torque_ratio(&self, data: &Data, tau: &mut [f64]) -> f64 {
        self.joint_torques(data, tau);
        self.limited()
            .iter()
            .map(|&(j, tmax)| torque_usage(tau[j], tmax))
            .fold(0.0, f64::max)
    }

    /// J2 at the last solution: `Σ_i Σ_j |λ_ij − λ̄_i|` (polyhedral cones) plus `‖f_t‖/μ`
    /// (exact cones).
    pub fn centering_term(&self) -> f64 {
        // A fold from +0 (an empty f64 sum is −0 and would print as such).
        (0..self.contacts.len())
            .map(|i| self.contacts[i].centering(self.cone_values(i)))
            .fold(0.0, |a, b| a + b)
    }
}

/// `|τ|/τmax`, 0 for no torque on a zero limit and ∞ for some: the min-max ratio's measure,
/// which forgives a zero-limit joint round-off torque (< 1e-9) as its program does.
pub fn torque_usage(tau: f64, tmax: f64) -> f64 {
    if tmax > 0.0 {
        tau.abs() / tmax
    } else if tau.abs() < 1e-9 {
        0.0
    } else {
        f64::INFINITY
    }
}
