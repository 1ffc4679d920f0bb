//! `check`: can this robot hold this stance? Builds the force program of the stance, solves
//! it, verifies the solution independently (balance, cones, limits), computes the
//! min-max torque ratio, and when the stance is infeasible says why, from elastic
//! relaxations: which joint needs how much torque over its limit, which hold needs how much
//! more friction, or that no forces balance the chassis at all.

use crate::collision::{
    check_collisions, other_name, CollisionData, CollisionSettings, Environment, Other,
};
use crate::data::Data;
use crate::error::Result;
use crate::holds::HoldSet;
use crate::math::{pose_from_iso, Vec3};
use crate::model::CollisionModel;
use crate::model::Model;
use crate::solve::Status;
use crate::stance::Stance;
use crate::statics::{ForceProgram, ProgramSettings, Variant};

/// What the stance check optimises among the force distributions that hold the stance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Objective {
    /// The paper's J1 + W·J2: weighted 1-norm of torques plus W × cone centering.
    #[default]
    Torque,
    /// The smallest achievable max_j |τ_j|/τmax_j (limits lifted; ≤ 1 when they can be met).
    MinMaxTorqueRatio,
    /// The largest friction margin: the smallest max friction usage under every limit.
    MaxFrictionMargin,
}

impl Objective {
    /// The name used by the CLI and the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Torque => "torque",
            Objective::MinMaxTorqueRatio => "min_max_torque_ratio",
            Objective::MaxFrictionMargin => "max_friction_margin",
        }
    }
}

/// Settings of a stance check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckSettings {
    /// The objective (default: torque, J1 + W·J2).
    pub objective: Objective,
    /// W, the weight of the centering term J2 (per newton; default: 0, J1 alone).
    pub centering: f64,
    /// Cones, torque limit override, solver settings.
    pub program: ProgramSettings,
    /// Collision checking of the stance (default: on, margin 0); `None` skips it.
    pub collision: Option<CollisionSettings>,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            objective: Objective::Torque,
            centering: 0.0,
            program: ProgramSettings::default(),
            collision: Some(CollisionSettings::default()),
        }
    }
}

/// One collision of a stance.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionResult {
    /// Robot link.
    pub a: String,
    /// Other link or obstacle.
    pub b: String,
    /// Penetration depth (m; negative: closer than the margin but apart).
    pub depth: f64,
    /// `self` or `environment`.
    pub kind: &'static str,
}

/// The verdict.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Forces inside every cone and torques inside every limit balance the robot.
    Feasible,
    /// No such forces exist (see the diagnosis).
    Infeasible,
    /// The solver failed numerically: the answer is unknown.
    SolverFailure(String),
}

/// Why a stance is infeasible, in terms a person can act on.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// A joint needs more torque than its limit, in the best redistribution.
    TorqueLimit {
        /// Joint.
        joint: String,
        /// Torque it needs (N·m or N, magnitude).
        needed: f64,
        /// Its limit.
        limit: f64,
    },
    /// A hold would need to bear more normal force than its limit.
    HoldOverload {
        /// Hold.
        hold: String,
        /// Normal force needed (N).
        needed: f64,
        /// Its limit (N).
        limit: f64,
    },
    /// A hold needs more friction than it has.
    Friction {
        /// Hold.
        hold: String,
        /// End effector on it.
        link: String,
        /// Friction coefficient the force needs (`None` for explicit cones).
        needed_mu: Option<f64>,
        /// The hold's μ.
        mu: Option<f64>,
        /// Tangential force beyond the cone (N).
        missing: f64,
    },
    /// No contact forces balance the chassis, even with unlimited friction.
    NoBalance {
        /// Force that would be missing (N, world).
        force: Vec3,
        /// Moment about the base origin that would be missing (N·m, world).
        moment: Vec3,
        /// Whole-body centre of mass (m, world).
        com: Vec3,
    },
    /// A link collides with another link or an obstacle.
    Collision {
        /// Robot link.
        a: String,
        /// Other link or obstacle.
        b: String,
        /// Penetration depth (m).
        depth: f64,
    },
    /// A joint of the stance is outside its position limits.
    JointRange {
        /// Joint.
        joint: String,
        /// Its position.
        q: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}

/// One diagnosis entry: the cause and a sentence about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// The cause, with its numbers.
    pub cause: Cause,
    /// What to tell a person.
    pub message: String,
}

/// One contact of the result.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactResult {
    /// End-effector link.
    pub link: String,
    /// Hold id.
    pub hold: String,
    /// Contact point (world, m).
    pub position: Vec3,
    /// Force of the hold on the robot (world, N).
    pub force: Vec3,
    /// Normal component (N, positive pushing).
    pub normal_force: f64,
    /// Tangential magnitude (N).
    pub tangential_force: f64,
    /// `|f_t| / (μ·(f_n + adhesion))`: 0 on the cone axis, 1 on the true (circular) cone.
    pub friction_usage: Option<f64>,
}

/// One joint coordinate of the result.
#[derive(Clone, Debug, PartialEq)]
pub struct JointResult {
    /// Joint name.
    pub name: String,
    /// Position (rad or m).
    pub q: f64,
    /// Actuator torque (N·m or N).
    pub torque: f64,
    /// Limit (N·m or N), if any.
    pub limit: Option<f64>,
    /// `|τ|/τmax`.
    pub usage: Option<f64>,
}

/// The result of a stance check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// The verdict.
    pub verdict: Verdict,
    /// The objective's value at the solution (`None` unless feasible).
    pub objective: Option<f64>,
    /// J1 = Σ |τ_j|/τmax_j at the solution.
    pub torque_term: Option<f64>,
    /// J2 at the solution (cone centering).
    pub centering_term: Option<f64>,
    /// The smallest achievable max |τ_j|/τmax_j with limits lifted (`None` when no
    /// force balances the robot or no joint has a limit).
    pub min_max_torque_ratio: Option<f64>,
    /// `1 −` the largest friction usage (feasible stances).
    pub friction_margin: Option<f64>,
    /// Per contact.
    pub contacts: Vec<ContactResult>,
    /// Per joint coordinate.
    pub joints: Vec<JointResult>,
    /// Why, when infeasible.
    pub diagnosis: Vec<Diagnosis>,
    /// Largest base-balance residual of the reported forces (N or N·m).
    pub equilibrium_residual: f64,
    /// Base pose `[x, y, z, roll, pitch, yaw]`.
    pub base: [f64; 6],
    /// Interior-point iterations of the main solve.
    pub iterations: u32,
    /// Whether forces and torques alone can hold the stance (collisions aside).
    pub statics_feasible: bool,
    /// Collisions of the stance's configuration (empty when collision-free or unchecked).
    pub collisions: Vec<CollisionResult>,
    /// Smallest signed distance over the checked pairs (m), when collisions were checked.
    pub min_distance: Option<f64>,
}

impl CheckReport {
    /// Whether the stance can be held.
    pub fn feasible(&self) -> bool {
        self.verdict == Verdict::Feasible
    }
}

/// Checks whether `model` can hold `stance` on `holds`.
///
/// ```
/// use climb::{Model, HoldSet, Stance, check::{check, CheckSettings}};
/// let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
/// let holds = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
/// let s = Stance::from_spec(&model, &holds, holds.stance("feasible").unwrap(), &Default::default()).unwrap();
/// let report = check(&model, &holds, &s, &CheckSettings::default()).unwrap();
/// assert!(report.feasible());
/// assert!(report.min_max_torque_ratio.unwrap() < 1.0);
/// ```
///
/// # Errors
/// Only bad input (a hold out of a planar robot's plane, invalid settings); an infeasible
/// stance is `Ok` with [`Verdict::Infeasible`].
pub fn check(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
) -> Result<CheckReport> {
    match &settings.collision {
        Some(_) if model.links.iter().any(|l| !l.collisions.is_empty()) => {
            let cm = CollisionModel::new(model, &Default::default())?;
            let env = Environment::from_holds(holds)?;
            check_with(model, holds, stance, settings, Some((&cm, &env)))
        }
        _ => check_with(model, holds, stance, settings, None),
    }
}

/// [`check`] with a collision model and environment built by the caller (built once for
/// many checks), or `None` to skip collisions.
///
/// # Errors
/// As [`check`].
pub fn check_with(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<CheckReport> {
    let mut data = Data::new(model);
    crate::kinematics::update_kinematics(
        model,
        &mut data,
        &stance.base,
        &stance.q,
        &holds.gravity,
    )?;
    let nb = model.base.nv();
    let zero = vec![0.0; nb];
    let ps = &settings.program;

    // The min-max torque ratio, always reported.
    // Solved tightly (1e-10, refined): it is a reported figure, not a tick.
    let mut ratio_ps = ps.clone();
    ratio_ps.solve.tolerance = 1e-10;
    ratio_ps.solve.iterative_refinement = true;
    let mut ratio_prog = ForceProgram::new(
        model,
        holds,
        &stance.contacts,
        Variant::MinMaxTorqueRatio,
        &ratio_ps,
    )?;
    let ratio = if ratio_prog.limited.is_empty() {
        None
    } else {
        ratio_prog.update(&data, &zero)?;
        let mut st = ratio_prog.solve();
        if matches!(st, Status::Failed | Status::Solved { almost: true }) {
            // Tighter than the problem allows: once more at the default tolerance.
            ratio_prog = ForceProgram::new(
                model,
                holds,
                &stance.contacts,
                Variant::MinMaxTorqueRatio,
                ps,
            )?;
            ratio_prog.update(&data, &zero)?;
            st = ratio_prog.solve_robust();
        }
        match st {
            Status::Solved { .. } => {
                // Report the ratio the (polished) forces achieve: an upper bound on the optimum
                // within the solver's tolerance, and one a person can verify.
                ratio_prog.polish();
                let forces: Vec<Vec3> = (0..stance.contacts.len())
                    .map(|i| ratio_prog.force(i))
                    .collect();
                Some(achieved_ratio(
                    model,
                    &data,
                    stance,
                    &forces,
                    &ratio_prog.limited,
                ))
            }
            _ => None,
        }
    };

    let mut main = match settings.objective {
        Objective::MinMaxTorqueRatio => ForceProgram::new(
            model,
            holds,
            &stance.contacts,
            Variant::MinMaxTorqueRatio,
            ps,
        )?,
        Objective::Torque => ForceProgram::new(
            model,
            holds,
            &stance.contacts,
            Variant::Torque {
                centering: settings.centering,
            },
            ps,
        )?,
        Objective::MaxFrictionMargin => ForceProgram::new(
            model,
            holds,
            &stance.contacts,
            Variant::Torque { centering: 0.0 },
            ps,
        )?,
    };
    main.update(&data, &zero)?;
    let mut status = main.solve_robust();
    let mut rho_star = None;
    if settings.objective == Objective::MaxFrictionMargin && matches!(status, Status::Solved { .. })
    {
        // Bisection on the friction scale: the smallest ρ whose cones μ·ρ still hold the stance.
        let (mut lo, mut hi) = (0.0, 1.0);
        while hi - lo > 1e-7 {
            let mid = 0.5 * (lo + hi);
            main.set_friction_scale(mid);
            main.update(&data, &zero)?;
            match main.solve() {
                Status::Solved { .. } => hi = mid,
                _ => lo = mid,
            }
        }
        // At the optimum itself the feasible set is a point; solve a hair inside it, with
        // iterative refinement, so the reported forces are accurate.
        let rho = (hi + 1e-6).min(1.0);
        main.set_friction_scale(rho);
        main.update(&data, &zero)?;
        status = main.refine_and_resolve();
        rho_star = Some(rho);
    }
    let iterations = main.iterations();

    let mut report = CheckReport {
        verdict: Verdict::Infeasible,
        objective: None,
        torque_term: None,
        centering_term: None,
        min_max_torque_ratio: ratio,
        friction_margin: None,
        contacts: Vec::new(),
        joints: Vec::new(),
        diagnosis: Vec::new(),
        equilibrium_residual: f64::NAN,
        base: pose_from_iso(&stance.base),
        iterations,
        statics_feasible: false,
        collisions: Vec::new(),
        min_distance: None,
    };
    let limits: Vec<Option<f64>> = (0..model.nq())
        .map(|i| main.limited.iter().find(|(j, _)| *j == i).map(|(_, t)| *t))
        .collect();

    // Position limits of the stance itself.
    for (i, jid) in model.coordinates.iter().enumerate() {
        let j = &model.joints[jid.idx()];
        let q = stance.q[i];
        if q < j.lower - 1e-9 || q > j.upper + 1e-9 {
            report.diagnosis.push(Diagnosis {
                message: format!(
                    "joint '{}' is at {q:.4}, outside its limits [{:.4}, {:.4}]",
                    j.name, j.lower, j.upper
                ),
                cause: Cause::JointRange {
                    joint: j.name.clone(),
                    q,
                    lower: j.lower,
                    upper: j.upper,
                },
            });
        }
    }

    match status {
        Status::Solved { .. } => {
            main.polish();
            let forces: Vec<Vec3> = (0..stance.contacts.len()).map(|i| main.force(i)).collect();
            fill_results(model, holds, stance, &data, &forces, &limits, &mut report);
            let mut violation = verify(&main, &report, &limits);
            if violation.is_some() {
                // Once more with iterative refinement before calling it a failure.
                if matches!(main.refine_and_resolve(), Status::Solved { .. }) {
                    main.polish();
                    let forces: Vec<Vec3> =
                        (0..stance.contacts.len()).map(|i| main.force(i)).collect();
                    fill_results(model, holds, stance, &data, &forces, &limits, &mut report);
                    violation = verify(&main, &report, &limits);
                }
            }
            if let Some(v) = violation {
                report.verdict = Verdict::SolverFailure(format!("the solution found violates {v}"));
            } else if report.diagnosis.is_empty() {
                report.verdict = Verdict::Feasible;
                let j1: f64 = report
                    .joints
                    .iter()
                    .filter_map(|j| j.limit.filter(|l| *l > 0.0).map(|l| j.torque.abs() / l))
                    .sum();
                let j2 = centering_term(&main);
                report.torque_term = Some(j1);
                report.centering_term = Some(j2);
                report.objective = Some(match settings.objective {
                    Objective::Torque => j1 + settings.centering * j2,
                    Objective::MinMaxTorqueRatio => main.objective(),
                    Objective::MaxFrictionMargin => rho_star.unwrap_or(f64::NAN),
                });
                let worst = report
                    .contacts
                    .iter()
                    .filter_map(|c| c.friction_usage)
                    .fold(0.0, f64::max);
                report.friction_margin = Some(1.0 - worst);
            } else {
                report.verdict = Verdict::Infeasible;
            }
        }
        Status::Infeasible => {
            report.verdict = Verdict::Infeasible;
            // Forces that balance within the cones exist iff the ratio program is feasible
            // (with no torque limit at all it is the main program itself).
            let forces_exist = ratio.is_some();
            diagnose(model, holds, stance, &data, ps, forces_exist, &mut report)?;
        }
        Status::Failed => {
            let raw = main.solver().map(|s| s.raw_status()).unwrap_or_default();
            report.verdict = Verdict::SolverFailure(format!("clarabel stopped with status {raw}"));
        }
    }
    report.statics_feasible = report.verdict == Verdict::Feasible;
    if let (Some((cm, env)), Some(cs)) = (collision, &settings.collision) {
        crate::kinematics::forward_kinematics(model, &mut data, &stance.base, &stance.q)?;
        let mut cd = CollisionData::new(cm, env);
        cd.exclude_hold_surfaces(model, cm, holds, env, stance, cs.hold_surface_tolerance);
        check_collisions(model, cm, env, &data, cs, &mut cd)?;
        report.min_distance = cd.min_distance.is_finite().then_some(cd.min_distance);
        for h in &cd.hits {
            let a = model.links[h.a.idx()].name.clone();
            let b = other_name(model, env, &h.b).to_string();
            let kind = if matches!(h.b, Other::Link(_)) {
                "self"
            } else {
                "environment"
            };
            report.diagnosis.push(Diagnosis {
                message: if h.distance < 0.0 && kind == "self" {
                    format!(
                        "links '{a}' and '{b}' interpenetrate by {:.1} mm",
                        -1e3 * h.distance
                    )
                } else if h.distance < 0.0 {
                    format!("link '{a}' penetrates '{b}' by {:.1} mm", -1e3 * h.distance)
                } else {
                    format!(
                        "link '{a}' is {:.1} mm from '{b}', inside the {:.1} mm safety margin",
                        1e3 * h.distance,
                        1e3 * cs.margin
                    )
                },
                cause: Cause::Collision {
                    a: a.clone(),
                    b: b.clone(),
                    depth: -h.distance,
                },
            });
            report.collisions.push(CollisionResult {
                a,
                b,
                depth: -h.distance,
                kind,
            });
        }
        if !report.collisions.is_empty() && report.verdict == Verdict::Feasible {
            report.verdict = Verdict::Infeasible;
        }
    }
    Ok(report)
}

/// max_j |τ_j|/τmax_j of the given contact forces.
fn achieved_ratio(
    model: &Model,
    data: &Data,
    stance: &Stance,
    forces: &[Vec3],
    limited: &[(usize, f64)],
) -> f64 {
    let off = model.joint_offset();
    let mut worst: f64 = 0.0;
    for &(j, tmax) in limited {
        let col = off + j;
        let mut tau = data.gravity[col];
        for (c, f) in stance.contacts.iter().zip(forces) {
            let jm = &data.contact_jacobians[c.end_effector];
            tau -= jm[(0, col)] * f.x + jm[(1, col)] * f.y + jm[(2, col)] * f.z;
        }
        let r = if tmax > 0.0 {
            tau.abs() / tmax
        } else if tau.abs() < 1e-9 {
            0.0
        } else {
            f64::INFINITY
        };
        worst = worst.max(r);
    }
    worst
}

/// J2 at the solution: Σ_i Σ_j |λ_ij − λ̄_i| (polyhedral) + ‖f_t‖/μ (exact).
fn centering_term(p: &ForceProgram) -> f64 {
    let x = p.x();
    let mut j2 = 0.0;
    for (c, yr) in p.contacts.iter().zip(&p.y) {
        if c.exact {
            let f = Vec3::new(x[yr.start], x[yr.start + 1], x[yr.start + 2]);
            let ft = f - c.normal * f.dot(&c.normal);
            j2 += ft.norm() / c.mu.unwrap_or(1.0);
        } else {
            let k = c.ncone();
            let mean: f64 = x[yr.start..yr.start + k].iter().sum::<f64>() / k as f64;
            j2 += x[yr.start..yr.start + k]
                .iter()
                .map(|v| (v - mean).abs())
                .sum::<f64>();
        }
    }
    j2
}

fn fill_results(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    forces: &[Vec3],
    limits: &[Option<f64>],
    report: &mut CheckReport,
) {
    let off = model.joint_offset();
    let nv = model.nv();
    // Generalized contact force Σ Jᵢᵀ fᵢ.
    let mut jf = vec![0.0; nv];
    for (c, f) in stance.contacts.iter().zip(forces) {
        let j = &data.contact_jacobians[c.end_effector];
        for (col, v) in jf.iter_mut().enumerate() {
            *v += j[(0, col)] * f.x + j[(1, col)] * f.y + j[(2, col)] * f.z;
        }
    }
    let wext = crate::statics::base_wrench(model, &holds.external_wrench);
    let mut resid: f64 = 0.0;
    for r in 0..model.base.nv() {
        resid = resid.max((jf[r] - data.gravity[r] + wext[r]).abs());
    }
    report.equilibrium_residual = resid;
    report.joints = (0..model.nq())
        .map(|i| {
            let tau = data.gravity[off + i] - jf[off + i];
            let limit = limits[i];
            JointResult {
                name: model.joints[model.coordinates[i].idx()].name.clone(),
                q: stance.q[i],
                torque: tau,
                limit,
                usage: limit.map(|l| {
                    if l > 0.0 {
                        tau.abs() / l
                    } else if tau == 0.0 {
                        0.0
                    } else {
                        f64::INFINITY
                    }
                }),
            }
        })
        .collect();
    report.contacts = stance
        .contacts
        .iter()
        .zip(forces)
        .map(|(c, f)| {
            let h = &holds.holds[c.hold];
            let fnrm = f.dot(&h.normal);
            let ft = (f - h.normal * fnrm).norm();
            let usage = h.friction.map(|mu| {
                let den = mu * (fnrm + h.max_pull_force);
                if den > 0.0 {
                    ft / den
                } else if ft < 1e-12 {
                    0.0
                } else {
                    f64::INFINITY
                }
            });
            ContactResult {
                link: model.end_effector_name(c.end_effector).to_string(),
                hold: h.id.clone(),
                position: data.contact_positions[c.end_effector],
                force: *f,
                normal_force: fnrm,
                tangential_force: ft,
                friction_usage: usage,
            }
        })
        .collect();
}

/// Independent verification of a solution: balance, cones, hold and torque limits.
fn verify(p: &ForceProgram, report: &CheckReport, limits: &[Option<f64>]) -> Option<String> {
    let scale = 1.0
        + report
            .contacts
            .iter()
            .map(|c| c.force.norm())
            .fold(0.0, f64::max);
    if report.equilibrium_residual > 1e-7 * scale {
        return Some(format!(
            "the base balance by {:.3e}",
            report.equilibrium_residual
        ));
    }
    let x = p.x();
    for (c, yr) in p.contacts.iter().zip(&p.y) {
        if c.exact {
            let f = Vec3::new(x[yr.start], x[yr.start + 1], x[yr.start + 2]);
            let fnrm = f.dot(&c.normal);
            let ft = (f - c.normal * fnrm).norm();
            if ft > c.mu.unwrap_or(0.0) * fnrm + 1e-7 * scale {
                return Some("an exact friction cone".into());
            }
        } else if x[yr.start..yr.start + c.ncone()]
            .iter()
            .any(|v| *v < -1e-7 * scale)
        {
            return Some("a friction cone".into());
        }
    }
    for (j, l) in report.joints.iter().zip(limits) {
        if let Some(l) = l {
            if j.torque.abs() > l * (1.0 + 1e-6) + 1e-7 {
                return Some(format!(
                    "the torque limit of '{}' ({} > {l})",
                    j.name,
                    j.torque.abs()
                ));
            }
        }
    }
    None
}

fn diagnose(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    ps: &ProgramSettings,
    forces_exist: bool,
    report: &mut CheckReport,
) -> Result<()> {
    let zero = vec![0.0; model.base.nv()];
    let name_of = |i: usize| model.joints[model.coordinates[i].idx()].name.clone();
    if forces_exist {
        // Torque (and hold-force) limits block: the elastic relaxation says by how much.
        // Sparse excess (L1) among the distributions that need no more than the min-max
        // ratio anywhere, so the per-joint needs agree with the ratio reported.
        let cap = report
            .min_max_torque_ratio
            .map(|r| r * (1.0 + 1e-7) + 1e-9)
            .unwrap_or(f64::INFINITY);
        let mut p = ForceProgram::new(
            model,
            holds,
            &stance.contacts,
            Variant::TorqueElastic { cap },
            ps,
        )?;
        p.update(data, &zero)?;
        if matches!(p.solve_robust(), Status::Solved { .. }) {
            for &(j, limit) in &p.limited.clone() {
                let excess = p.value(&format!("excess_{}", name_of(j))).unwrap_or(0.0);
                if excess > 1e-6 * limit.max(1.0) {
                    let needed = limit + excess;
                    report.diagnosis.push(Diagnosis {
                        message: format!(
                            "joint '{}' needs {needed:.3} N·m, {excess:.3} N·m ({:.0}%) over its {limit} N·m limit",
                            name_of(j),
                            100.0 * excess / limit.max(1e-12)
                        ),
                        cause: Cause::TorqueLimit {
                            joint: name_of(j),
                            needed,
                            limit,
                        },
                    });
                }
            }
            for (i, c) in stance.contacts.iter().enumerate() {
                let h = &holds.holds[c.hold];
                let link = model.end_effector_name(c.end_effector);
                if let (Some(limit), Some(over)) =
                    (h.max_normal_force, p.value(&format!("overload_{link}")))
                {
                    if over > 1e-6 * limit {
                        let _ = i;
                        report.diagnosis.push(Diagnosis {
                            message: format!("hold '{}' would have to bear {:.2} N normal force, {over:.2} N over its {limit} N limit", h.id, limit + over),
                            cause: Cause::HoldOverload {
                                hold: h.id.clone(),
                                needed: limit + over,
                                limit,
                            },
                        });
                    }
                }
            }
            if let Some(r) = report.min_max_torque_ratio {
                if r > 1.0 {
                    report.diagnosis.push(Diagnosis {
                        message: format!("the best redistribution of contact forces still needs {:.0}% of the torque limits (min max |τ|/τmax = {r:.4})", 100.0 * r),
                        cause: Cause::TorqueLimit {
                            joint: String::new(),
                            needed: r,
                            limit: 1.0,
                        },
                    });
                }
            }
            return Ok(());
        }
    }
    // Friction blocks: allow tangential force beyond the cones at a cost.
    let mut p = ForceProgram::new(model, holds, &stance.contacts, Variant::FrictionElastic, ps)?;
    p.update(data, &zero)?;
    if matches!(p.solve_robust(), Status::Solved { .. }) {
        for (i, c) in stance.contacts.iter().enumerate() {
            let h = &holds.holds[c.hold];
            let slip = p.slip(i).norm();
            if slip > 1e-6 {
                let f = p.force(i);
                let fnrm = f.dot(&h.normal);
                let ft = (f - h.normal * fnrm).norm();
                let needed = if fnrm + h.max_pull_force > 1e-9 {
                    Some(ft / (fnrm + h.max_pull_force))
                } else {
                    None
                };
                let link = model.end_effector_name(c.end_effector).to_string();
                let msg = match (needed, h.friction) {
                    (Some(n), Some(mu)) => format!(
                        "hold '{}' ({link}) would need friction μ ≥ {n:.3} (it has {mu}): {slip:.2} N of tangential force beyond its cone",
                        h.id
                    ),
                    _ => format!("hold '{}' ({link}) would need {slip:.2} N of tangential force beyond its cone", h.id),
                };
                report.diagnosis.push(Diagnosis {
                    message: msg,
                    cause: Cause::Friction {
                        hold: h.id.clone(),
                        link,
                        needed_mu: needed,
                        mu: h.friction,
                        missing: slip,
                    },
                });
            }
        }
        if !report.diagnosis.is_empty() {
            return Ok(());
        }
    }
    // Nothing balances the chassis, whatever the friction.
    let mut p = ForceProgram::new(model, holds, &stance.contacts, Variant::WrenchElastic, ps)?;
    p.update(data, &zero)?;
    if matches!(p.solve_robust(), Status::Solved { .. }) {
        let nb = model.base.nv();
        let e: Vec<f64> = (0..nb)
            .map(|r| {
                p.value(&format!("wrench_pos_{r}")).unwrap_or(0.0)
                    - p.value(&format!("wrench_neg_{r}")).unwrap_or(0.0)
            })
            .collect();
        let (force, moment) = match &model.base {
            crate::model::Base::Floating => {
                (Vec3::new(e[0], e[1], e[2]), Vec3::new(e[3], e[4], e[5]))
            }
            crate::model::Base::Planar { normal, tangents } => {
                (tangents[0] * e[0] + tangents[1] * e[1], normal * e[2])
            }
            crate::model::Base::Fixed => (Vec3::zeros(), Vec3::zeros()),
        };
        let com = data.com;
        report.diagnosis.push(Diagnosis {
            message: format!(
                "no contact forces on these holds balance the chassis, even with unlimited friction: {:.2} N of force and {:.2} N·m of moment are missing; the centre of mass [{:.3}, {:.3}, {:.3}] is outside the support region of the holds",
                force.norm(),
                moment.norm(),
                com.x,
                com.y,
                com.z
            ),
            cause: Cause::NoBalance { force, moment, com },
        });
    } else {
        report.verdict = Verdict::SolverFailure("the diagnosis program failed".into());
    }
    Ok(())
}
