//! A [`Stance`]: which end effector is on which hold, the base pose and every joint angle,
//! with the angles a stance leaves out found by inverse kinematics (damped least squares,
//! within joint limits, restarted from seeded random guesses when it stalls).

use nalgebra::{DMatrix, DVector};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::{HoldSet, StanceSpec};
use crate::math::{Iso3, Vec3};
use crate::model::Model;

pub use crate::contact::Contact;

/// A complete stance: contacts, base pose, joint coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct Stance {
    /// Name (`--contacts` stances are named `cli`).
    pub name: String,
    /// `world_from_base`.
    pub base: Iso3,
    /// Joint coordinates (length [`Model::nq`]).
    pub q: Vec<f64>,
    /// Contacts.
    pub contacts: Vec<Contact>,
    /// Distance of each contact point from its hold at `q` (m).
    pub residuals: Vec<f64>,
    /// Coordinates that inverse kinematics chose.
    pub solved: Vec<usize>,
}

/// Inverse-kinematics settings.
#[derive(Clone, Debug, PartialEq)]
pub struct IkSettings {
    /// A contact point this close to its hold is on it (m; default: 1e-4).
    pub contact_tolerance: f64,
    /// Damping λ of the least-squares step (m; default: 1e-3).
    pub damping: f64,
    /// Iterations per attempt (default: 200).
    pub max_iterations: usize,
    /// Attempts from random starting angles after the first (default: 24).
    pub restarts: usize,
    /// Seed of the restarts (default: 1).
    pub seed: u64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            contact_tolerance: 1e-4,
            damping: 1e-3,
            max_iterations: 200,
            restarts: 24,
            seed: 1,
        }
    }
}

/// Small deterministic generator for restarts (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Stance {
    /// The contacts as `(end-effector link, hold id)` names.
    pub fn contact_names(&self, model: &Model, holds: &HoldSet) -> Vec<(String, String)> {
        self.contacts
            .iter()
            .map(|c| {
                (
                    model.end_effector_name(c.end_effector).to_string(),
                    holds.holds[c.hold.idx()].id.clone(),
                )
            })
            .collect()
    }

    /// `(end effector, hold position in world)` of each contact.
    pub fn contact_points(&self, holds: &HoldSet) -> Vec<(crate::model::EndEffectorId, Vec3)> {
        self.contacts
            .iter()
            .map(|c| (c.end_effector, holds.holds[c.hold.idx()].position))
            .collect()
    }

    /// Resolves a named stance of a hold set.
    ///
    /// ```
    /// let model = climb::Model::from_urdf_file("robots/lemur.urdf").unwrap();
    /// let holds = climb::HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    /// let spec = holds.stance("feasible").unwrap();
    /// let stance = climb::Stance::from_spec(&model, &holds, spec, &Default::default()).unwrap();
    /// assert!(stance.residuals.iter().all(|r| *r < 1e-6));
    /// ```
    ///
    /// # Errors
    /// Unknown end effectors, joints or holds; an end effector given twice; a hold out of
    /// reach ([`Error::Unreachable`], with the residual distance).
    pub fn from_spec(
        model: &Model,
        holds: &HoldSet,
        spec: &StanceSpec,
        ik: &IkSettings,
    ) -> Result<Stance> {
        Self::build(model, holds, spec, ik, false)
    }

    /// As [`Stance::from_spec`], preferring a solution that `reject` does not reject (for
    /// example a collision-free one: [`crate::check::collision_free_stance`]): when the first
    /// inverse-kinematics solution is rejected, up to `tries` more are sought from random
    /// starting angles and the first accepted one is kept (else the first).
    ///
    /// # Errors
    /// As [`Stance::from_spec`], and the errors of `reject`.
    pub fn from_spec_preferring(
        model: &Model,
        holds: &HoldSet,
        spec: &StanceSpec,
        ik: &IkSettings,
        tries: usize,
        mut reject: impl FnMut(&Stance) -> Result<bool>,
    ) -> Result<Stance> {
        let first = Self::from_spec(model, holds, spec, ik)?;
        if first.solved.is_empty() || !reject(&first)? {
            return Ok(first);
        }
        for t in 0..tries {
            let alt = IkSettings {
                seed: ik.seed.wrapping_add(1 + t as u64),
                ..ik.clone()
            };
            // Start from a random configuration rather than the given one.
            if let Ok(s) = Self::build(model, holds, spec, &alt, true) {
                if !reject(&s)? {
                    return Ok(s);
                }
            }
        }
        Ok(first)
    }

    fn build(
        model: &Model,
        holds: &HoldSet,
        spec: &StanceSpec,
        ik: &IkSettings,
        random_start: bool,
    ) -> Result<Stance> {
        let base = match &spec.base {
            Some(b) => {
                if matches!(model.base, crate::model::Base::Fixed) {
                    return Err(Error::invalid(
                        format!("stance '{}' base", spec.name),
                        format!("robot '{}' has a fixed base", model.name),
                    ));
                }
                crate::math::iso_from_pose(b)
            }
            None => model.default_base_pose,
        };
        let contacts: Vec<(&str, &str)> = spec
            .contacts
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        let joints: Vec<(&str, f64)> = spec.joints.iter().map(|(a, b)| (a.as_str(), *b)).collect();
        Self::new_full(
            model,
            holds,
            &spec.name,
            base,
            &contacts,
            &joints,
            ik,
            random_start,
            None,
        )
    }

    /// Re-solves the contact limbs' joints for a new base pose, starting from `q_guess`
    /// (every joint not on a contact limb keeps its value): the warm-started inverse
    /// kinematics of a planned chassis path.
    ///
    /// # Errors
    /// As [`Stance::from_spec`].
    pub fn resolve_from(
        model: &Model,
        holds: &HoldSet,
        name: &str,
        base: Iso3,
        contacts: &[(&str, &str)],
        q_guess: &[f64],
        ik: &IkSettings,
    ) -> Result<Stance> {
        // Give every joint off the contact limbs; the limbs start from the guess.
        let mut on_limb = vec![false; model.nq()];
        for (ee, _) in contacts {
            let e = model.end_effector(ee)?;
            for j in &model.end_effectors[e.idx()].limb {
                on_limb[model.joints[j.idx()].coordinate.index()] = true;
            }
        }
        let names: Vec<(String, f64)> = (0..model.nq())
            .filter(|&i| !on_limb[i])
            .map(|i| {
                (
                    model.joints[model.coordinates[i].idx()].name.clone(),
                    q_guess[i],
                )
            })
            .collect();
        let given: Vec<(&str, f64)> = names.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        Self::new_full(
            model,
            holds,
            name,
            base,
            contacts,
            &given,
            ik,
            false,
            Some(q_guess),
        )
    }

    /// Builds a stance from contacts `(end-effector link, hold id)`, a base pose and given
    /// joints; the contact limbs' other joints are solved by inverse kinematics, every other
    /// joint is 0.
    ///
    /// # Errors
    /// As [`Stance::from_spec`].
    pub fn new(
        model: &Model,
        holds: &HoldSet,
        name: &str,
        base: Iso3,
        contacts: &[(&str, &str)],
        joints: &[(&str, f64)],
        ik: &IkSettings,
    ) -> Result<Stance> {
        Self::new_full(model, holds, name, base, contacts, joints, ik, false, None)
    }

    #[allow(clippy::too_many_arguments)]
    fn new_full(
        model: &Model,
        holds: &HoldSet,
        name: &str,
        base: Iso3,
        contacts: &[(&str, &str)],
        joints: &[(&str, f64)],
        ik: &IkSettings,
        random_start: bool,
        q_guess: Option<&[f64]>,
    ) -> Result<Stance> {
        let mut cs = Vec::new();
        for (ee, h) in contacts {
            let e = model.end_effector(ee)?;
            let hold = holds.hold(h)?;
            if cs.iter().any(|c: &Contact| c.end_effector == e) {
                return Err(Error::invalid(
                    format!("stance '{name}'"),
                    format!("end effector '{ee}' is given twice"),
                ));
            }
            cs.push(Contact {
                end_effector: e,
                hold,
            });
        }
        let mut q = model.q_from_named(joints.iter().copied())?;
        if let Some(g) = q_guess {
            // Free joints start from the guess; given ones are overwritten below anyway.
            for (i, v) in g.iter().enumerate().take(q.len()) {
                q[i] = *v;
            }
            for (j, v) in joints {
                q[model.coordinate_index(j)?] = *v;
            }
        }
        let mut given = vec![false; model.nq()];
        for (j, _) in joints {
            given[model.coordinate_index(j)?] = true;
        }
        // Free coordinates of each contact limb.
        let free: Vec<Vec<usize>> = cs
            .iter()
            .map(|c| {
                let mut v: Vec<usize> = model.end_effectors[c.end_effector.idx()]
                    .limb
                    .iter()
                    .map(|j| model.joints[j.idx()].coordinate.index())
                    .filter(|&i| !given[i])
                    .collect();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        // Group contacts that share free coordinates (a torso joint, say): solved together.
        let mut group: Vec<usize> = (0..cs.len()).collect();
        for a in 0..cs.len() {
            for b in a + 1..cs.len() {
                if free[a].iter().any(|i| free[b].contains(i)) {
                    let (ga, gb) = (group[a], group[b]);
                    for g in group.iter_mut() {
                        if *g == gb {
                            *g = ga;
                        }
                    }
                }
            }
        }
        let mut data = Data::new(model);
        let mut solved = Vec::new();
        let mut gids: Vec<usize> = group.clone();
        gids.sort_unstable();
        gids.dedup();
        for g in gids {
            let members: Vec<usize> = (0..cs.len()).filter(|&i| group[i] == g).collect();
            let mut coords: Vec<usize> = members
                .iter()
                .flat_map(|&i| free[i].iter().copied())
                .collect();
            coords.sort_unstable();
            coords.dedup();
            if coords.is_empty() {
                continue;
            }
            solve_group(
                model,
                holds,
                &cs,
                &members,
                &coords,
                &base,
                &mut q,
                &mut data,
                ik,
                random_start,
            )?;
            solved.extend(coords);
        }
        // Residuals at the final configuration.
        crate::kinematics::forward_kinematics(model, &mut data, &base, &q)?;
        crate::kinematics::contact_positions(model, &mut data);
        let residuals: Vec<f64> = cs
            .iter()
            .map(|c| {
                (data.contact_positions[c.end_effector.idx()] - holds.holds[c.hold.idx()].position)
                    .norm()
            })
            .collect();
        for (c, r) in cs.iter().zip(&residuals) {
            if *r > ik.contact_tolerance {
                return Err(Error::Unreachable {
                    end_effector: model.end_effector_name(c.end_effector).to_string(),
                    hold: holds.holds[c.hold.idx()].id.clone(),
                    distance: *r,
                    stance: name.to_string(),
                });
            }
        }
        solved.sort_unstable();
        Ok(Stance {
            name: name.to_string(),
            base,
            q,
            contacts: cs,
            residuals,
            solved,
        })
    }
}

/// Damped least squares on the free coordinates `coords` of the contacts `members`.
#[allow(clippy::too_many_arguments)]
fn solve_group(
    model: &Model,
    holds: &HoldSet,
    cs: &[Contact],
    members: &[usize],
    coords: &[usize],
    base: &Iso3,
    q: &mut [f64],
    data: &mut Data,
    ik: &IkSettings,
    random_start: bool,
) -> Result<()> {
    let off = model.joint_offset();
    let limits: Vec<(f64, f64)> = coords
        .iter()
        .map(|&i| {
            let j = &model.joints[model.coordinates[i].idx()];
            (j.lower, j.upper)
        })
        .collect();
    let start: Vec<f64> = coords.iter().map(|&i| q[i]).collect();
    let mut rng = Rng(ik.seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut best: Option<(f64, Vec<f64>)> = None;
    let m = 3 * members.len();
    let mut jac = DMatrix::zeros(m, coords.len());
    let mut err = DVector::zeros(m);
    for attempt in 0..=ik.restarts {
        for (k, &i) in coords.iter().enumerate() {
            q[i] = if attempt == 0 && !random_start {
                start[k].clamp(limits[k].0, limits[k].1)
            } else {
                let (lo, hi) = (
                    limits[k].0.max(-std::f64::consts::PI),
                    limits[k].1.min(std::f64::consts::PI),
                );
                lo + (hi - lo) * rng.next()
            };
        }
        let mut lambda = ik.damping;
        let mut e_norm = f64::INFINITY;
        for _ in 0..ik.max_iterations {
            crate::kinematics::forward_kinematics(model, data, base, q)?;
            crate::kinematics::contact_jacobians(model, data);
            for (r, &ci) in members.iter().enumerate() {
                let c = cs[ci];
                let d: Vec3 = holds.holds[c.hold.idx()].position
                    - data.contact_positions[c.end_effector.idx()];
                for k in 0..3 {
                    err[3 * r + k] = d[k];
                    for (col, &i) in coords.iter().enumerate() {
                        jac[(3 * r + k, col)] =
                            data.contact_jacobians[c.end_effector.idx()][(k, off + i)];
                    }
                }
            }
            let n = err.norm();
            if n < 1e-12 {
                break;
            }
            if n > e_norm {
                lambda *= 4.0; // the last step overshot: damp harder next time
            } else {
                lambda = (lambda * 0.5).max(1e-9);
            }
            e_norm = n;
            // Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e, limited to 0.3 rad per step.
            let jjt = &jac * jac.transpose() + DMatrix::identity(m, m) * (lambda * lambda);
            let Some(ch) = jjt.cholesky() else { break };
            let mut dq = jac.transpose() * ch.solve(&err);
            let step = dq.amax();
            if step > 0.3 {
                dq *= 0.3 / step;
            }
            for (k, &i) in coords.iter().enumerate() {
                q[i] = (q[i] + dq[k]).clamp(limits[k].0, limits[k].1);
            }
        }
        crate::kinematics::forward_kinematics(model, data, base, q)?;
        crate::kinematics::contact_positions(model, data);
        let worst = members
            .iter()
            .map(|&ci| {
                (data.contact_positions[cs[ci].end_effector.idx()]
                    - holds.holds[cs[ci].hold.idx()].position)
                    .norm()
            })
            .fold(0.0, f64::max);
        if best.as_ref().map(|(b, _)| worst < *b).unwrap_or(true) {
            best = Some((worst, coords.iter().map(|&i| q[i]).collect()));
        }
        if worst < 1e-10 {
            break;
        }
    }
    if let Some((_, v)) = best {
        for (k, &i) in coords.iter().enumerate() {
            q[i] = v[k];
        }
    }
    Ok(())
}
