//! The stance check itself: kinematics of the stance, the min-max torque ratio, the main
//! program of the chosen objective (with the friction-margin bisection), an independent
//! verification of the solution, and the collision check of the configuration.

use super::diagnose::diagnose;
use super::outcome::{
    Cause, CheckReport, CheckSettings, CollisionResult, ContactResult, Diagnosis, JointResult,
    Objective, Verdict,
};
use crate::collision::{
    check_collisions, other_name, CollisionData, CollisionModel, CollisionSettings, Environment,
    Other,
};
use crate::data::Data;
use crate::error::Result;
use crate::holds::{HoldSet, StanceSpec};
use crate::math::{pose_from_iso, Vec3};
use crate::model::Model;
use crate::solve::Status;
use crate::stance::{IkSettings, Stance};
use crate::statics::{generalized_contact_force, ForceProgram, ProgramSettings, Variant};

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
    let geometry = match settings.collision {
        Some(_) => crate::collision::geometry(model, holds, &Default::default())?,
        None => None,
    };
    check_with(
        model,
        holds,
        stance,
        settings,
        geometry.as_ref().map(|(c, e)| (c, e)),
    )
}

/// The smallest achievable max torque ratio, solved tightly (1e-10, refined: it is a
/// reported figure, not a tick), then measured on the polished forces (an upper bound on the
/// optimum within the solver's tolerance, and one a person can verify). `None` when no joint
/// has a limit or no forces balance the robot.
/// The program of `variant` for the stance with the simplex, when it is a linear program
/// (`None` when it has exact cones).
fn linear_program(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    variant: Variant,
    ps: &ProgramSettings,
) -> Result<Option<ForceProgram>> {
    if !ForceProgram::is_linear(model, holds, &stance.contacts, ps)? {
        return Ok(None);
    }
    let simplex = ProgramSettings {
        method: crate::statics::Method::Simplex,
        ..ps.clone()
    };
    ForceProgram::new(model, holds, &stance.contacts, variant, &simplex).map(Some)
}

/// The program a search re-solves many times: the warm simplex when it is linear, else the
/// interior point (structure only; update before solving).
fn searched_program(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    variant: Variant,
    ps: &ProgramSettings,
) -> Result<ForceProgram> {
    match linear_program(model, holds, stance, variant, ps)? {
        Some(p) => Ok(p),
        None => ForceProgram::new(model, holds, &stance.contacts, variant, ps),
    }
}

fn min_max_ratio(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    ps: &ProgramSettings,
) -> Result<Option<f64>> {
    let variant = Variant::MinMaxTorqueRatio;
    // A linear program (pyramids, edges) is solved by the simplex: exact at any scale of the
    // robot (the interior point said "solved" at twice the ratio once the forces were 1e4
    // times the bundled robot's). Exact cones need the interior point.
    if let Some(mut p) = linear_program(model, holds, stance, variant, ps)? {
        if p.limited().is_empty() {
            return Ok(None);
        }
        if matches!(
            p.resolve(data, &[0.0; 6][..p.num_base_rows()])?,
            Status::Solved { .. }
        ) {
            return Ok(Some(achieved_ratio(model, data, &p)));
        }
    }
    let mut tight = ps.clone();
    tight.solve.tolerance = 1e-10;
    tight.solve.iterative_refinement = true;
    let mut p = ForceProgram::new(model, holds, &stance.contacts, variant, &tight)?;
    if p.limited().is_empty() {
        return Ok(None);
    }
    let mut st = p.resolve(data, &[0.0; 6][..p.num_base_rows()])?;
    if matches!(st, Status::Failed | Status::Solved { almost: true }) {
        // Tighter than the problem allows: once more at the default tolerance.
        p = ForceProgram::build(model, holds, &stance.contacts, variant, ps, data)?;
        st = p.solve_robust();
    }
    if !matches!(st, Status::Solved { .. }) {
        return Ok(None);
    }
    p.polish();
    Ok(Some(achieved_ratio(model, data, &p)))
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
    Checker::default().check(model, holds, stance, settings, collision)
}

/// What a cached program was built for: the contacts, the program settings and variant, and
/// every number of the hold set a program keeps (the external wrench; the contacted holds'
/// cones and limits, not their positions, which reach the program through the kinematics).
#[derive(Clone, Debug, PartialEq)]
struct ProgramKey {
    /// The model: its address and name (a checker may serve several models).
    model: (usize, String),
    contacts: Vec<crate::contact::Contact>,
    program: ProgramSettings,
    variant: Variant,
    wext: [f64; 6],
    holds: Vec<HoldCone>,
}

/// A hold's numbers that a program keeps: normal, μ, cone, normal-force limit, adhesion.
type HoldCone = (Vec3, Option<f64>, crate::holds::ConeSpec, Option<f64>, f64);

impl ProgramKey {
    fn new(
        model: &Model,
        holds: &HoldSet,
        stance: &Stance,
        ps: &ProgramSettings,
        variant: Variant,
    ) -> Self {
        ProgramKey {
            model: (model as *const Model as usize, model.name.clone()),
            contacts: stance.contacts.clone(),
            program: ps.clone(),
            variant,
            wext: holds.external_wrench,
            holds: stance
                .contacts
                .iter()
                .map(|c| {
                    let h = holds.get(c.hold);
                    (
                        h.normal,
                        h.friction,
                        h.cone.clone(),
                        h.max_normal_force,
                        h.max_pull_force,
                    )
                })
                .collect(),
        }
    }
}

/// A simplex program kept between checks with its warm basis.
#[derive(Debug)]
struct Cached {
    key: ProgramKey,
    program: ForceProgram,
}

/// The simplex program of `variant` for the stance from `slot`, built when the slot holds
/// none for this key.
fn cached<'c>(
    slot: &'c mut Option<Cached>,
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    variant: Variant,
    ps: &ProgramSettings,
) -> Result<&'c mut ForceProgram> {
    let key = ProgramKey::new(model, holds, stance, ps, variant);
    // Rebuilt for another key, or after a fallback to the interior point (which would
    // otherwise follow every later update of the program).
    if slot
        .as_ref()
        .is_none_or(|c| c.key != key || c.program.solver().is_some())
    {
        let program = linear_program(model, holds, stance, variant, ps)?.ok_or_else(|| {
            crate::error::Error::invalid("checker", "a cached program must be linear")
        })?;
        *slot = Some(Cached { key, program });
    }
    let p = &mut slot.as_mut().expect("just filled").program;
    p.set_torque_scale(ps.torque_scale);
    p.set_friction_scale(1.0);
    Ok(p)
}

/// A stance checker that keeps its force programs between checks: checking many stances
/// of one contact set (a sweep, a search, a support region) builds each program once and
/// re-solves it from the last optimal basis, the way a control tick does. [`check`] and
/// [`check_with`] use a fresh one; the answers are the same either way (tested).
///
/// Linear programs (pyramid and edge cones, the default) are solved by the warm simplex
/// only; exact cones by the interior point, not cached.
///
/// ```
/// use climb::{Model, HoldSet, Stance, check::{Checker, CheckSettings}};
/// let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
/// let holds = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
/// let s = Stance::from_spec(&model, &holds, holds.stance("feasible").unwrap(), &Default::default()).unwrap();
/// let mut checker = Checker::default();
/// let settings = CheckSettings { collision: None, ..Default::default() };
/// for dz in [0.0, 0.002, 0.004] {
///     let mut moved = s.clone();
///     moved.base.translation.vector.z += dz;
///     let r = checker.check(&model, &holds, &moved, &settings, None).unwrap();
///     assert!(r.min_max_torque_ratio.is_some());
/// }
/// ```
#[derive(Debug, Default)]
pub struct Checker {
    ratio: Option<Cached>,
    main: Option<Cached>,
}

impl Checker {
    /// Checks `stance` as [`check_with`] does, re-using this checker's programs when the
    /// contacts, holds' cones and settings are those of the last check.
    ///
    /// # Errors
    /// As [`check`].
    pub fn check(
        &mut self,
        model: &Model,
        holds: &HoldSet,
        stance: &Stance,
        settings: &CheckSettings,
        collision: Option<(&CollisionModel, &Environment)>,
    ) -> Result<CheckReport> {
        let data = stance.kinematics(model, holds)?;
        let variant = match settings.objective {
            Objective::MinMaxTorqueRatio => Variant::MinMaxTorqueRatio,
            Objective::Torque | Objective::Margins => Variant::Torque {
                centering: settings.centering,
            },
            Objective::MaxFrictionMargin => Variant::Torque { centering: 0.0 },
        };
        if settings.program.method != crate::statics::Method::InteriorPoint
            && ForceProgram::is_linear(model, holds, &stance.contacts, &settings.program)?
        {
            self.check_linear(model, holds, stance, settings, collision, data, variant)
        } else {
            let mut solved = solve_interior(model, holds, stance, settings, &data, variant)?;
            finish(
                model,
                holds,
                stance,
                settings,
                collision,
                data,
                &mut solved.main,
                solved.status,
                solved.ratio,
                solved.rho_star,
            )
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn check_linear(
        &mut self,
        model: &Model,
        holds: &HoldSet,
        stance: &Stance,
        settings: &CheckSettings,
        collision: Option<(&CollisionModel, &Environment)>,
        data: Data,
        variant: Variant,
    ) -> Result<CheckReport> {
        let ps = &settings.program;
        let zero = [0.0; 6];
        let nb = model.base.nv();
        let w = &zero[..nb];
        // The min-max ratio: exact at any scale of the robot by the simplex (the interior
        // point said "solved" at twice the ratio once forces were 1e4 times Lemur's).
        let ratio = {
            let p = cached(
                &mut self.ratio,
                model,
                holds,
                stance,
                Variant::MinMaxTorqueRatio,
                ps,
            )?;
            // Solved even without a limited joint: it is the main program of the min-max
            // objective (then its figure is not reported).
            let st = p.resolve(&data, w)?;
            match st {
                Status::Solved { .. } if !p.limited().is_empty() => {
                    Some(achieved_ratio(model, &data, p))
                }
                _ => None,
            }
        };
        let main: &mut ForceProgram = if variant == Variant::MinMaxTorqueRatio {
            self.ratio.as_mut().map(|c| &mut c.program).expect("built")
        } else {
            cached(&mut self.main, model, holds, stance, variant, ps)?
        };
        let status = if variant == Variant::MinMaxTorqueRatio {
            main.status()
        } else {
            // Margins first: the torque limits at 1 − s* of themselves, s* the largest
            // common margin; at 1 when that does not solve after all.
            let mut st = Status::Failed;
            if let Some(r) = ratio.filter(|r| settings.objective == Objective::Margins && *r <= 1.0)
            {
                let s = common_margin(main, &data, r)?;
                main.set_torque_scale(1.0 - s);
                main.set_friction_scale(1.0);
                st = main.resolve(&data, w)?;
            }
            if !matches!(st, Status::Solved { .. }) {
                main.set_torque_scale(1.0);
                main.set_friction_scale(1.0);
                st = main.resolve(&data, w)?;
            }
            if st == Status::Failed {
                st = main.solve_robust();
            }
            st
        };
        let (status, rho_star) = friction_search(settings, main, &data, status)?;
        finish(
            model, holds, stance, settings, collision, data, main, status, ratio, rho_star,
        )
    }
}

/// The main program of a check with exact cones, solved by the interior point.
struct Solved {
    main: ForceProgram,
    status: Status,
    ratio: Option<f64>,
    rho_star: Option<f64>,
}

fn solve_interior(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    data: &Data,
    variant: Variant,
) -> Result<Solved> {
    let base_ps = &settings.program;
    let ratio = min_max_ratio(model, holds, stance, data, base_ps)?;
    let margin_settings;
    let ps = match ratio {
        Some(r) if settings.objective == Objective::Margins && r <= 1.0 => {
            // The search by the warm simplex when the program is linear (the interior point
            // asked for), as for the ratio.
            let mut p = searched_program(model, holds, stance, variant, base_ps)?;
            let s = common_margin(&mut p, data, r)?;
            margin_settings = ProgramSettings {
                torque_scale: 1.0 - s,
                ..base_ps.clone()
            };
            &margin_settings
        }
        _ => base_ps,
    };
    let mut main = ForceProgram::build(model, holds, &stance.contacts, variant, ps, data)?;
    let mut status = main.solve_robust();
    if ps.torque_scale < 1.0 && !matches!(status, Status::Solved { .. }) {
        // The limits at the margin were too tight for the solver after all: at 1.
        main = ForceProgram::build(model, holds, &stance.contacts, variant, base_ps, data)?;
        status = main.solve_robust();
    }
    let (status, rho_star) = friction_search(settings, &mut main, data, status)?;
    Ok(Solved {
        main,
        status,
        ratio,
        rho_star,
    })
}

/// The report of a solved main program: results, verification, diagnosis, collisions.
#[allow(clippy::too_many_arguments)]
fn finish(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
    mut data: Data,
    main: &mut ForceProgram,
    status: Status,
    ratio: Option<f64>,
    rho_star: Option<f64>,
) -> Result<CheckReport> {
    let base_ps = &settings.program;
    let ps = base_ps;
    let mut report = CheckReport {
        verdict: Verdict::Infeasible,
        objective: None,
        torque_term: None,
        centering_term: None,
        min_max_torque_ratio: ratio,
        friction_margin: None,
        friction_scale_needed: None,
        adhesion_needed: None,
        contacts: Vec::new(),
        contact_positions: stance
            .contacts
            .iter()
            .map(|c| data.contact_positions[c.end_effector.idx()])
            .collect(),
        joints: Vec::new(),
        diagnosis: Vec::new(),
        equilibrium_residual: f64::NAN,
        base: pose_from_iso(&stance.base),
        iterations: main.iterations(),
        statics_feasible: false,
        collisions: Vec::new(),
        min_distance: None,
    };
    let limits = model.torque_limits(ps.torque_limit);
    joint_range_diagnosis(model, stance, &mut report);

    match status {
        Status::Solved { .. } => {
            main.polish();
            fill_results(model, holds, stance, &data, main, &limits, &mut report);
            // The min-max objective lifts the limits to s·τmax: its solution is checked against
            // those, and the stance holds only when s ≤ 1.
            let lifted = |p: &ForceProgram| match settings.objective {
                Objective::MinMaxTorqueRatio => p.objective().max(1.0),
                _ => 1.0,
            };
            let mut violation = verify(main, &report, &limits, lifted(main));
            if violation.is_some() {
                // Once more with iterative refinement before calling it a failure.
                if matches!(main.refine_and_resolve(), Status::Solved { .. }) {
                    main.polish();
                    fill_results(model, holds, stance, &data, main, &limits, &mut report);
                    violation = verify(main, &report, &limits, lifted(main));
                }
            }
            if let Some(v) = violation {
                report.verdict = Verdict::SolverFailure(format!("the solution found violates {v}"));
            } else if settings.objective == Objective::MinMaxTorqueRatio
                && main.objective() > 1.0 + 1e-7
            {
                // Forces balance within the cones, but only above the torque limits.
                report.verdict = Verdict::Infeasible;
                diagnose(model, holds, stance, &data, base_ps, true, &mut report)?;
            } else if report.diagnosis.is_empty() {
                report.verdict = Verdict::Feasible;
                let j1: f64 = report
                    .joints
                    .iter()
                    .filter_map(|j| j.limit.filter(|l| *l > 0.0).map(|l| j.torque.abs() / l))
                    .sum();
                let j2 = main.centering_term();
                report.torque_term = Some(j1);
                report.centering_term = Some(j2);
                report.objective = Some(match settings.objective {
                    Objective::Torque | Objective::Margins => j1 + settings.centering * j2,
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
            report.friction_scale_needed =
                friction_scale_needed(model, holds, stance, &data, base_ps)?;
            report.adhesion_needed = adhesion_needed(model, holds, stance, &data, base_ps)?;
            diagnose(
                model,
                holds,
                stance,
                &data,
                base_ps,
                forces_exist,
                &mut report,
            )?;
        }
        Status::Failed => {
            report.verdict = Verdict::SolverFailure(match main.solver() {
                Some(s) => format!("clarabel stopped with status {}", s.raw_status()),
                None => "the simplex reached its iteration limit or a singular basis".into(),
            });
        }
    }
    report.statics_feasible = report.verdict == Verdict::Feasible;
    if let (Some((cm, env)), Some(cs)) = (collision, &settings.collision) {
        let cd = query_stance(model, holds, stance, (cm, env), cs, &mut data)?;
        collision_results(model, env, &cd, cs.margin, &mut report);
    }
    Ok(report)
}

/// The collision query of `stance`'s configuration, its end effectors excused on their
/// holds' surfaces; `data` gets the configuration's forward kinematics.
fn query_stance(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    (cm, env): (&CollisionModel, &Environment),
    cs: &CollisionSettings,
    data: &mut Data,
) -> Result<CollisionData> {
    crate::kinematics::forward_kinematics(model, data, &stance.base, &stance.q)?;
    let mut cd = CollisionData::new(cm, env);
    query_in(model, holds, stance, (cm, env), cs, data, &mut cd)?;
    Ok(cd)
}

/// The collision query of `stance` into `cd`, its forward kinematics already in `data`, its
/// end effectors excused on their holds' surfaces.
fn query_in(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    (cm, env): (&CollisionModel, &Environment),
    cs: &CollisionSettings,
    data: &Data,
    cd: &mut CollisionData,
) -> Result<()> {
    let points = stance.contact_points(holds);
    cd.exclude_hold_surfaces(model, cm, env, &points, cs.hold_surface_tolerance);
    check_collisions(model, cm, env, data, cs, cd)
}

/// Whether `stance` collides with itself or `env`, its end effectors excused on their holds'
/// surfaces (default [`CollisionSettings`]).
///
/// # Errors
/// As [`check_collisions`].
pub fn stance_collides(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    cm: &CollisionModel,
    env: &Environment,
) -> Result<bool> {
    Ok(stance_collision(model, holds, stance, cm, env)?.is_some())
}

/// The deepest collision of `stance` as [`stance_collides`] finds them, in words (`link with
/// other, depth D m`), or `None`.
///
/// # Errors
/// As [`check_collisions`].
pub fn stance_collision(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    cm: &CollisionModel,
    env: &Environment,
) -> Result<Option<String>> {
    let mut data = Data::new(model);
    crate::kinematics::forward_kinematics(model, &mut data, &stance.base, &stance.q)?;
    let mut cd = CollisionData::new(cm, env);
    stance_collision_in(model, holds, stance, (cm, env), &data, &mut cd)
}

/// [`stance_collision`] with `stance`'s forward kinematics already in `data` and the query's
/// buffers `cd` (made for `cm` and `env`) reused: for a caller that checks many
/// configurations of one robot, as a limb's path does.
///
/// # Errors
/// As [`check_collisions`].
pub(crate) fn stance_collision_in(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    (cm, env): (&CollisionModel, &Environment),
    data: &Data,
    cd: &mut CollisionData,
) -> Result<Option<String>> {
    cd.hits_only = true;
    query_in(
        model,
        holds,
        stance,
        (cm, env),
        &CollisionSettings::default(),
        data,
        cd,
    )?;
    Ok(cd
        .hits
        .iter()
        .min_by(|a, b| a.distance.total_cmp(&b.distance))
        .map(|h| {
            format!(
                "{} with {}, {:.4} m deep",
                model.links[h.a.idx()].name,
                crate::collision::other_name(model, env, &h.b),
                -h.distance
            )
        }))
}

/// A stance of `spec`, preferring a collision-free inverse-kinematics solution: up to
/// `tries` more solutions from random starts when the first collides (else the first). When
/// it still collides, the limbs in no contact whose joints the stance does not give (and no
/// contact limb shares; passive joints hang as they are) are retracted: of 128 seeded random
/// configurations within their limits (±π at most), the collision-free one that brings their
/// end effectors nearest the base origin.
///
/// # Errors
/// As [`Stance::from_spec`] and [`check_collisions`].
pub fn collision_free_stance(
    model: &Model,
    holds: &HoldSet,
    spec: &StanceSpec,
    ik: &IkSettings,
    cm: &CollisionModel,
    env: &Environment,
    tries: usize,
) -> Result<Stance> {
    let s = Stance::from_spec_preferring(model, holds, spec, ik, tries, |s| {
        stance_collides(model, holds, s, cm, env)
    })?;
    if !stance_collides(model, holds, &s, cm, env)? {
        return Ok(s);
    }
    Ok(retract_free_limbs(model, holds, spec, &s, cm, env)?.unwrap_or(s))
}

/// The joint coordinates of `spec`'s contact limbs that are passive and not given: the
/// angles the inverse kinematics chooses for joints that must carry no torque.
pub fn free_passive_joints(model: &Model, spec: &StanceSpec) -> Vec<usize> {
    let mut out: Vec<usize> = spec
        .contacts
        .iter()
        .filter_map(|(ee, _)| model.end_effector(ee).ok())
        .flat_map(|e| model.end_effectors()[e.idx()].limb.iter())
        .map(|j| model.joints()[j.idx()].coordinate.index())
        .filter(|&i| {
            model.is_passive(i)
                && !spec
                    .joints
                    .iter()
                    .any(|(n, _)| n == model.coordinate_name(i))
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// A stance of `spec` whose passive joints are in equilibrium: when its contact limbs have
/// passive joints that the stance does not give, inverse-kinematics solutions (the first,
/// then up to `tries` from random starts) are checked with `settings` until one balances
/// (statics feasible) and, with `collision`, is collision-free; else as
/// [`collision_free_stance`] (or the first solution). Without such joints it is
/// [`collision_free_stance`].
///
/// # Errors
/// As [`Stance::from_spec`] and [`check_with`].
pub fn balanced_stance(
    model: &Model,
    holds: &HoldSet,
    spec: &StanceSpec,
    ik: &IkSettings,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
    tries: usize,
) -> Result<Stance> {
    let fallback = || match collision {
        Some((cm, env)) => collision_free_stance(model, holds, spec, ik, cm, env, tries),
        None => Stance::from_spec(model, holds, spec, ik),
    };
    if free_passive_joints(model, spec).is_empty() {
        return fallback();
    }
    let statics = CheckSettings {
        collision: None,
        ..settings.clone()
    };
    let mut found = false;
    let s = Stance::from_spec_preferring(model, holds, spec, ik, tries, |s| {
        if let Some((cm, env)) = collision {
            if stance_collides(model, holds, s, cm, env)? {
                return Ok(true);
            }
        }
        let balanced = check_with(model, holds, s, &statics, None)?.statics_feasible;
        found = balanced;
        Ok(!balanced)
    })?;
    if found {
        Ok(s)
    } else {
        fallback()
    }
}

/// [`collision_free_stance`]'s retraction of the free limbs of `s`, when one is found.
fn retract_free_limbs(
    model: &Model,
    holds: &HoldSet,
    spec: &StanceSpec,
    s: &Stance,
    cm: &CollisionModel,
    env: &Environment,
) -> Result<Option<Stance>> {
    let coord = |j: &crate::model::JointId| model.joints()[j.idx()].coordinate.index();
    let in_contact: Vec<usize> = s
        .contacts
        .iter()
        .flat_map(|c| {
            model.end_effectors()[c.end_effector.idx()]
                .limb
                .iter()
                .map(coord)
        })
        .collect();
    let given: Vec<usize> = spec
        .joints
        .iter()
        .filter_map(|(n, _)| model.coordinate_index(n).ok())
        .collect();
    let free_ees: Vec<usize> = (0..model.end_effectors().len())
        .filter(|&e| !s.contacts.iter().any(|c| c.end_effector.idx() == e))
        .collect();
    let mut free: Vec<usize> = free_ees
        .iter()
        .flat_map(|&e| model.end_effectors()[e].limb.iter().map(coord))
        .filter(|i| !in_contact.contains(i) && !given.contains(i) && !model.is_passive(*i))
        .collect();
    free.sort_unstable();
    free.dedup();
    if free.is_empty() {
        return Ok(None);
    }
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut data = Data::new(model);
    let base = s.base.translation.vector;
    let mut best: Option<(f64, Vec<f64>)> = None;
    for _ in 0..128 {
        let mut cand = s.clone();
        for &i in &free {
            let j = &model.joints()[model.coordinates()[i].idx()];
            let lo = j.lower.max(-std::f64::consts::PI);
            let hi = j.upper.min(std::f64::consts::PI);
            cand.q[i] = lo + (hi - lo) * next();
        }
        if stance_collides(model, holds, &cand, cm, env)? {
            continue;
        }
        crate::kinematics::forward_kinematics(model, &mut data, &cand.base, &cand.q)?;
        crate::kinematics::contact_positions(model, &mut data);
        let reach: f64 = free_ees
            .iter()
            .map(|&e| (data.contact_positions[e] - base).norm())
            .sum();
        if best.as_ref().is_none_or(|(r, _)| reach < *r) {
            best = Some((reach, cand.q));
        }
    }
    Ok(best.map(|(_, q)| Stance { q, ..s.clone() }))
}

/// Writes the J1 + W·J2 program of `stance` (W = the settings' centering weight) in CPLEX LP
/// format ([`ForceProgram::write_lp`]), always in its interior-point form (τ and |τ| as
/// variables) whatever the settings' solver, so scripts that read the file need not know it.
///
/// # Errors
/// As [`ForceProgram::write_lp`]; bad stance kinematics or settings as [`check`].
pub fn write_lp(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    out: &mut impl std::io::Write,
    title: &str,
) -> Result<()> {
    let data = stance.kinematics(model, holds)?;
    let ps = ProgramSettings {
        method: crate::statics::Method::InteriorPoint,
        ..settings.program.clone()
    };
    let variant = Variant::Torque {
        centering: settings.centering,
    };
    ForceProgram::build(model, holds, &stance.contacts, variant, &ps, &data)?.write_lp(out, title)
}

/// The friction search of the objectives that make one (the friction margin and the default
/// margins), on the main program once it solved: its status after, and ρ*.
fn friction_search(
    settings: &CheckSettings,
    main: &mut ForceProgram,
    data: &Data,
    status: Status,
) -> Result<(Status, Option<f64>)> {
    let wants = matches!(
        settings.objective,
        Objective::MaxFrictionMargin | Objective::Margins
    );
    if wants && matches!(status, Status::Solved { .. }) {
        let (rho, st) = friction_margin(main, data)?;
        return Ok((st, Some(rho)));
    }
    Ok((status, None))
}

/// Bisection on the friction scale: the smallest ρ whose cones μ·ρ still hold the stance,
/// then a solve a hair inside it (at the optimum itself the feasible set is a point): by the
/// simplex (a vertex, exact), or with the interior point's iterative refinement on, so the
/// reported forces are accurate.
fn friction_margin(main: &mut ForceProgram, data: &Data) -> Result<(f64, Status)> {
    let zero = [0.0; 6];
    let w = &zero[..main.num_base_rows()];
    let (mut lo, mut hi) = (0.0, 1.0);
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        main.set_friction_scale(mid);
        match main.resolve(data, w)? {
            Status::Solved { .. } => hi = mid,
            _ => lo = mid,
        }
    }
    let rho = (hi + 1e-6).min(1.0);
    main.set_friction_scale(rho);
    main.update(data, w)?;
    // A simplex vertex is exact; an interior point is refined.
    let st = if main.simplex().is_some() {
        main.solve_robust()
    } else {
        main.refine_and_resolve()
    };
    Ok((rho, st))
}

/// The largest common margin `s` in [0, 1 − r] (`r`, the smallest achievable torque ratio):
/// every torque within (1 − s)·τmax and every force inside the cone of (1 − s)·μ, by
/// bisection to 1e-4 (the holding end). 0 when even s = 0 does not solve.
fn common_margin(p: &mut ForceProgram, data: &Data, r: f64) -> Result<f64> {
    let zero = [0.0; 6];
    let nb = p.num_base_rows();
    let w = &zero[..nb];
    let mut holds_at = |s: f64| -> Result<bool> {
        p.set_torque_scale(1.0 - s);
        p.set_friction_scale(1.0 - s);
        p.update(data, w)?;
        Ok(matches!(p.solve_robust(), Status::Solved { .. }))
    };
    let (mut lo, mut hi) = (0.0f64, (1.0 - r).clamp(0.0, 1.0));
    if hi <= 1e-4 || !holds_at(1e-6)? {
        return Ok(0.0);
    }
    while hi - lo > 1e-4 {
        let mid = 0.5 * (lo + hi);
        if holds_at(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// [`CheckReport::adhesion_needed`]: the J1 program (torque and hold limits kept) with every
/// hold of the stance given `a` more pull force, bisected on a log scale between 1e-6 and
/// 1e3 times the robot's weight.
fn adhesion_needed(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    ps: &ProgramSettings,
) -> Result<Option<f64>> {
    let weight = model.mass * holds.gravity.norm();
    if weight.is_nan() || weight <= 0.0 || stance.contacts.is_empty() {
        return Ok(None);
    }
    let variant = Variant::Torque { centering: 0.0 };
    let zero = [0.0; 6];
    let mut pulled = holds.clone();
    let holds_at = |a: f64, pulled: &mut HoldSet| -> Result<bool> {
        for c in &stance.contacts {
            pulled.hold_mut(c.hold).max_pull_force = holds.get(c.hold).max_pull_force + a;
        }
        let mut p = searched_program(model, pulled, stance, variant, ps)?;
        p.update(data, &zero[..p.num_base_rows()])?;
        Ok(matches!(p.solve_robust(), Status::Solved { .. }))
    };
    let (mut lo, mut hi) = (1e-6 * weight, 1e3 * weight);
    if !holds_at(hi, &mut pulled)? {
        return Ok(None);
    }
    if holds_at(lo, &mut pulled)? {
        return Ok(Some(lo));
    }
    while hi / lo > 1.0 + 1e-4 {
        let mid = (lo * hi).sqrt();
        if holds_at(mid, &mut pulled)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

/// The smallest factor on every μ with which the J1 program (torque and hold limits kept)
/// is feasible, when one up to [`MAX_FRICTION`](crate::holds::MAX_FRICTION) exists: the
/// stance is infeasible at 1, so a log-scale bisection between 1 and the largest factor
/// brackets it to a relative 1e-4; the holding end is returned.
fn friction_scale_needed(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    ps: &ProgramSettings,
) -> Result<Option<f64>> {
    let mu_max = stance
        .contacts
        .iter()
        .filter_map(|c| holds.get(c.hold).friction)
        .fold(0.0, f64::max);
    let top = crate::holds::MAX_FRICTION / mu_max;
    if !(mu_max > 0.0 && top > 1.0) {
        return Ok(None);
    }
    let variant = Variant::Torque { centering: 0.0 };
    let mut p = searched_program(model, holds, stance, variant, ps)?;
    let zero = [0.0; 6];
    let w = &zero[..p.num_base_rows()];
    let mut holds_at = |rho: f64| -> Result<bool> {
        p.set_friction_scale(rho);
        Ok(matches!(p.resolve(data, w)?, Status::Solved { .. }))
    };
    if !holds_at(top)? {
        return Ok(None);
    }
    let (mut lo, mut hi) = (1.0f64, top);
    while hi / lo > 1.0 + 1e-4 {
        let mid = (lo * hi).sqrt();
        if holds_at(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(hi))
}

/// Position limits of the stance itself.
fn joint_range_diagnosis(model: &Model, stance: &Stance, report: &mut CheckReport) {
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
}

/// The collisions found, as diagnosis entries and results; a collision makes a feasible
/// stance infeasible.
fn collision_results(
    model: &Model,
    env: &Environment,
    cd: &CollisionData,
    margin: f64,
    report: &mut CheckReport,
) {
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
                    1e3 * margin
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

/// max_j |τ_j|/τmax_j of the program's last solution (∞ for a zero limit asked for torque).
fn achieved_ratio(model: &Model, data: &Data, p: &ForceProgram) -> f64 {
    let mut tau = vec![0.0; model.nq()];
    p.max_torque_ratio(data, &mut tau)
}

/// The per-contact and per-joint results of the program's last solution.
pub(super) fn fill_results(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    p: &ForceProgram,
    limits: &[Option<f64>],
    report: &mut CheckReport,
) {
    let off = model.joint_offset();
    let forces: Vec<Vec3> = (0..stance.contacts.len()).map(|i| p.force(i)).collect();
    // The verification's tolerance on cones (`verify`): a contact force smaller than it is
    // no load, and its friction usage 0, not the ratio of two round-offs.
    let unloaded = 1e-7 * (1.0 + forces.iter().map(|f| f.norm()).fold(0.0, f64::max));
    let mut jf = vec![0.0; model.nv()];
    generalized_contact_force(
        data,
        stance
            .contacts
            .iter()
            .zip(&forces)
            .map(|(c, f)| (c.end_effector, *f)),
        &mut jf,
    );
    let wext = model.base.wrench_to_rows(&holds.external_wrench);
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
                name: model.coordinate_name(i).to_string(),
                q: stance.q[i],
                torque: tau,
                limit,
                // A zero limit (a passive joint) has no usage ratio: its torque must be 0.
                usage: limit.filter(|l| *l > 0.0).map(|l| tau.abs() / l),
            }
        })
        .collect();
    report.contacts = stance
        .contacts
        .iter()
        .zip(forces)
        .map(|(c, f)| {
            let h = holds.get(c.hold);
            let (fnrm, ft) = h.split(&f);
            ContactResult {
                link: model.end_effector_name(c.end_effector).to_string(),
                hold: h.id.clone(),
                position: data.contact_positions[c.end_effector.idx()],
                force: f,
                normal_force: fnrm,
                tangential_force: ft.norm(),
                // A verified force is inside its cone to a tolerance: at the apex (no normal
                // force) a tangential force within that tolerance is read as on the cone.
                friction_usage: h.friction_usage_above(&f, unloaded).map(|u| {
                    if u.is_finite() {
                        u
                    } else {
                        1.0
                    }
                }),
            }
        })
        .collect();
}

/// Independent verification of a solution: balance, cones, hold and torque limits.
/// `lift` multiplies every torque limit (the min-max objective's optimum `s`,
/// when it is above 1: that program allows `|τ_j| ≤ s·τmax_j` by design).
fn verify(
    p: &ForceProgram,
    report: &CheckReport,
    limits: &[Option<f64>],
    lift: f64,
) -> Option<String> {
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
    for i in 0..p.num_contacts() {
        let c = p.cone(i);
        if c.violated(p.cone_values(i), 1e-7 * scale) {
            return Some(if c.is_exact() {
                "an exact friction cone".into()
            } else {
                "a friction cone".into()
            });
        }
    }
    for (j, l) in report.joints.iter().zip(limits) {
        if let Some(l) = l {
            if j.torque.abs() > l * lift * (1.0 + 1e-6) + 1e-7 {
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
