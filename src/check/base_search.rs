//! `--base auto`: a base pose for a stance from its holds alone. Candidates come from the
//! rigid fit (Kabsch) of the end effectors' positions at the stance's joint angles (a joint
//! not given at 0, or at its limit nearest 0) to their holds, turned about the holds' mean
//! normal by quarter turns, flipped, and set back from the holds along that normal by up to
//! the longest limb's length; the best is refined by Nelder–Mead over the six pose
//! coordinates. Each candidate is scored by a
//! full check: feasible and collision-free by its largest usage (torque or friction; lower is
//! better: the largest common margin), then colliding, then infeasible by its min-max torque
//! ratio, then held by no forces by the pull each hold would need, then out of reach by the
//! residual.

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion};

use super::outcome::{CheckReport, CheckSettings, Verdict};
use super::run::Checker;
use crate::collision::{CollisionModel, Environment};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::{HoldSet, StanceSpec};
use crate::math::{Iso3, Vec3};
use crate::model::{Base, Model};
use crate::stance::{IkSettings, Stance};

/// What [`find_base`] found.
#[derive(Clone, Debug)]
pub struct FoundBase {
    /// The stance at the best base pose.
    pub stance: Stance,
    /// Its check.
    pub report: CheckReport,
    /// Its score (see the module doc; below 1: feasible and collision-free, and then
    /// `1 − score` is its common margin).
    pub score: f64,
    /// Candidates checked.
    pub evaluations: usize,
}

/// Quarter turns about the mean normal, times two flips, times this many set-backs.
const STANDOFFS: usize = 8;
/// Nelder–Mead evaluations after the grid.
const REFINE: usize = 160;

/// Searches a base pose for the contacts and joints of `spec` (its own base is ignored).
///
/// # Errors
/// [`Error::InvalidInput`] for a robot whose base is not floating, a stance without
/// contacts; errors of the stance other than an unreachable hold, and of the check.
pub fn find_base(
    model: &Model,
    holds: &HoldSet,
    spec: &StanceSpec,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<FoundBase> {
    if !matches!(model.base, Base::Floating) {
        return Err(Error::invalid(
            "--base auto",
            format!(
                "robot '{}' has a {} base: only a floating base's pose is searched (give \
                 --base)",
                model.name,
                model.base.kind()
            ),
        ));
    }
    if spec.contacts.is_empty() {
        return Err(Error::invalid(
            "--base auto",
            format!(
                "stance '{}' has no contacts to place the base by",
                spec.name
            ),
        ));
    }
    // The stance's names, checked once (an unreachable hold is no error here).
    let probe = StanceSpec {
        base: Some(Iso3::identity()),
        ..spec.clone()
    };
    let ik = IkSettings {
        restarts: 4,
        ..IkSettings::default()
    };
    let zero = match Stance::from_spec(model, holds, &probe, &ik) {
        Ok(s) => s.q,
        Err(Error::Unreachable { .. }) => {
            let mut q = model.q_from_named(spec.joints.iter().map(|(n, v)| (n.as_str(), *v)))?;
            q.truncate(model.nq());
            // A joint not given at 0, or at the limit nearest 0 when 0 is outside its limits
            // (a knee that cannot straighten: the limb's reach at 0 is none it has).
            for (i, v) in q.iter_mut().enumerate() {
                let named = spec
                    .joints
                    .iter()
                    .any(|(n, _)| model.coordinate_name(i) == n);
                let (lo, hi) = model.coordinate_limits(i, 0.0);
                if !named && lo <= hi {
                    *v = v.clamp(lo, hi);
                }
            }
            q
        }
        Err(e) => return Err(e),
    };
    let mut contacts = Vec::new();
    for (ee, h) in &spec.contacts {
        contacts.push((model.end_effector(ee)?, holds.get(holds.hold(h)?)));
    }
    // End-effector positions in the base frame at the stance's angles.
    let mut data = Data::new(model);
    crate::kinematics::forward_kinematics(model, &mut data, &Iso3::identity(), &zero)?;
    crate::kinematics::contact_positions(model, &mut data);
    let e: Vec<Vec3> = contacts
        .iter()
        .map(|(id, _)| data.contact_positions[id.idx()])
        .collect();
    let p: Vec<Vec3> = contacts.iter().map(|(_, h)| h.position).collect();
    let nbar = {
        let s: Vec3 = contacts.iter().map(|(_, h)| h.normal).sum();
        if s.norm() > 1e-9 {
            s.normalize()
        } else {
            let g = -holds.gravity;
            if g.norm() > 0.0 {
                g.normalize()
            } else {
                Vec3::z()
            }
        }
    };
    let r0 = fit_rotation(&e, &p, &nbar);
    let reach = model
        .end_effector_ids()
        .map(|e| model.limb_reach(e))
        .fold(0.0, f64::max)
        .max(1e-3);
    let ebar: Vec3 = e.iter().sum::<Vec3>() / e.len() as f64;
    let pbar: Vec3 = p.iter().sum::<Vec3>() / p.len() as f64;

    let mut evaluations = 0usize;
    let mut best: Option<(f64, Iso3)> = None;
    // One checker for every candidate: their contacts are the same, so its programs are
    // built once and re-solved warm.
    let mut checker = Checker::default();
    let mut score_of = |pose: &Iso3, evaluations: &mut usize| -> Result<f64> {
        *evaluations += 1;
        score(
            &mut checker,
            model,
            holds,
            spec,
            pose,
            &ik,
            settings,
            collision,
        )
        .map(|(s, _)| s)
    };
    let flip = Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI);
    for flipped in [false, true] {
        for k in 0..4 {
            let turn = Rotation3::from_axis_angle(
                &Unit::new_normalize(nbar),
                k as f64 * std::f64::consts::FRAC_PI_2,
            );
            let r = if flipped { turn * r0 * flip } else { turn * r0 };
            for i in 0..STANDOFFS {
                let h = reach * i as f64 / STANDOFFS as f64;
                let t = pbar - r * ebar + nbar * h;
                let pose = Iso3::from_parts(t.into(), UnitQuaternion::from_rotation_matrix(&r));
                let s = score_of(&pose, &mut evaluations)?;
                if best.as_ref().is_none_or(|(b, _)| s < *b) {
                    best = Some((s, pose));
                }
            }
        }
    }
    let (_, start) = best.expect("the grid has candidates");
    // Nelder–Mead over (translation, rotation vector) about the best candidate.
    let pose_of = |x: &[f64; 6]| {
        let t = start.translation.vector + Vec3::new(x[0], x[1], x[2]);
        let r = UnitQuaternion::from_scaled_axis(Vec3::new(x[3], x[4], x[5])) * start.rotation;
        Iso3::from_parts(t.into(), r)
    };
    let step = [0.1 * reach, 0.1 * reach, 0.1 * reach, 0.2, 0.2, 0.2];
    let mut simplex: Vec<([f64; 6], f64)> = Vec::with_capacity(7);
    for i in 0..7 {
        let mut x = [0.0; 6];
        if i > 0 {
            x[i - 1] = step[i - 1];
        }
        let f = score_of(&pose_of(&x), &mut evaluations)?;
        simplex.push((x, f));
    }
    for _ in 0..REFINE {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[6].1 - simplex[0].1 < 1e-7 {
            break;
        }
        let mut c = [0.0; 6];
        for (x, _) in &simplex[..6] {
            for k in 0..6 {
                c[k] += x[k] / 6.0;
            }
        }
        let along = |a: f64| {
            let mut x = [0.0; 6];
            for k in 0..6 {
                x[k] = c[k] + a * (simplex[6].0[k] - c[k]);
            }
            x
        };
        let xr = along(-1.0);
        let fr = score_of(&pose_of(&xr), &mut evaluations)?;
        if fr < simplex[0].1 {
            let xe = along(-2.0);
            let fe = score_of(&pose_of(&xe), &mut evaluations)?;
            simplex[6] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[5].1 {
            simplex[6] = (xr, fr);
        } else {
            let xc = along(0.5);
            let fc = score_of(&pose_of(&xc), &mut evaluations)?;
            if fc < simplex[6].1 {
                simplex[6] = (xc, fc);
            } else {
                let x0 = simplex[0].0;
                for (x, f) in simplex.iter_mut().skip(1) {
                    for k in 0..6 {
                        x[k] = x0[k] + 0.5 * (x[k] - x0[k]);
                    }
                    *f = score_of(&pose_of(x), &mut evaluations)?;
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    let pose = pose_of(&simplex[0].0);
    let (s, found) = score(
        &mut Checker::default(),
        model,
        holds,
        spec,
        &pose,
        &ik,
        settings,
        collision,
    )?;
    let found = match found {
        Some(f) => f,
        None => {
            // Nothing reached every hold: the stance at the best pose says how far.
            let spec = StanceSpec {
                base: Some(pose),
                ..spec.clone()
            };
            return Stance::from_spec(model, holds, &spec, &IkSettings::default()).and_then(|_| {
                Err(Error::invalid(
                    "--base auto",
                    "no base pose reaches every hold".to_string(),
                ))
            });
        }
    };
    Ok(FoundBase {
        stance: found.0,
        report: found.1,
        score: s,
        evaluations,
    })
}

/// The rotation that best maps the points `e` (base frame) onto `p` (world): Kabsch with
/// three or more points that span a plane; else the one turning the base's z axis onto `n`.
fn fit_rotation(e: &[Vec3], p: &[Vec3], n: &Vec3) -> Rotation3<f64> {
    let z_to_n = || {
        Rotation3::rotation_between(&Vec3::z(), n)
            .unwrap_or_else(|| Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI))
    };
    if e.len() < 3 {
        return z_to_n();
    }
    let eb: Vec3 = e.iter().sum::<Vec3>() / e.len() as f64;
    let pb: Vec3 = p.iter().sum::<Vec3>() / p.len() as f64;
    let mut h = Matrix3::zeros();
    for (a, b) in e.iter().zip(p) {
        h += (a - eb) * (b - pb).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return z_to_n();
    };
    if svd.singular_values[1] < 1e-9 * svd.singular_values[0].max(1e-12) {
        return z_to_n();
    }
    let v = vt.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, d)) * u.transpose();
    Rotation3::from_matrix_unchecked(r)
}

/// The score of `spec` at `base` (see the module doc) and, when every hold is reached, the
/// stance and its check.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn score(
    checker: &mut Checker,
    model: &Model,
    holds: &HoldSet,
    spec: &StanceSpec,
    base: &Iso3,
    ik: &IkSettings,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<(f64, Option<(Stance, CheckReport)>)> {
    let spec = StanceSpec {
        base: Some(*base),
        ..spec.clone()
    };
    let stance = match collision {
        Some((cm, env)) => super::run::collision_free_stance(model, holds, &spec, ik, cm, env, 2),
        None => Stance::from_spec(model, holds, &spec, ik),
    };
    let stance = match stance {
        Ok(s) => s,
        Err(Error::Unreachable { distance, .. }) => return Ok((1e3 + distance, None)),
        Err(e) => return Err(e),
    };
    let report = match checker.check(model, holds, &stance, settings, collision) {
        Ok(r) => r,
        // A pose whose numbers the check refuses (out of bounds) is merely a bad candidate.
        Err(Error::InvalidInput { .. }) => return Ok((1e4, None)),
        Err(e) => return Err(e),
    };
    let s = match (&report.verdict, report.collisions.is_empty()) {
        (Verdict::Feasible, true) => {
            let (t, f) = report.largest_usages();
            t.max(f).min(1.0)
        }
        _ if report.statics_feasible => {
            2.0 + report
                .collisions
                .iter()
                .map(|c| c.depth.max(0.0))
                .sum::<f64>()
        }
        _ => match report.min_max_torque_ratio {
            Some(r) => 3.0 + r.min(100.0),
            // No forces hold it: graded by the pull every hold would need, in the robot's
            // weights, so that the search has a direction toward where friction holds it.
            None => {
                let weight = (model.mass * holds.gravity.norm()).max(1e-9);
                103.0
                    + report
                        .adhesion_needed
                        .map_or(10.0, |a| (a / weight).min(10.0))
            }
        },
    };
    Ok((s, Some((stance, report))))
}
