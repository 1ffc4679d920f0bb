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
    /// How far inside its position limits every solved joint stays (rad or m; default 0: on
    /// them allowed; a joint whose range is narrower than twice this keeps its range).
    pub limit_margin: f64,
}

impl Default for IkSettings {
    fn default() -> Self {
        IkSettings {
            contact_tolerance: 1e-4,
            damping: 1e-3,
            max_iterations: 200,
            restarts: 24,
            seed: 1,
            limit_margin: 0.0,
        }
    }
}

/// Builds a [`Stance`]: contacts, base pose, given joints, inverse-kinematics settings, and
/// optionally a warm start (every other joint solved by inverse kinematics). Made by
/// [`Stance::builder`].
#[derive(Clone, Debug)]
pub struct StanceBuilder<'a> {
    model: &'a Model,
    holds: &'a HoldSet,
    name: String,
    base: Option<Iso3>,
    contacts: Vec<(String, String)>,
    joints: Vec<(String, f64)>,
    ik: IkSettings,
    warm: Option<Vec<f64>>,
    random_start: bool,
}

impl<'a> StanceBuilder<'a> {
    /// The stance's name (default `stance`).
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }
    /// `world_from_base` (default: the model's default base pose).
    pub fn base(mut self, base: Iso3) -> Self {
        self.base = Some(base);
        self
    }
    /// End effector (link name) `ee` on hold `hold` (id).
    pub fn contact(mut self, ee: impl Into<String>, hold: impl Into<String>) -> Self {
        self.contacts.push((ee.into(), hold.into()));
        self
    }
    /// Several contacts `(end-effector link, hold id)`.
    pub fn contacts(mut self, c: impl IntoIterator<Item = (String, String)>) -> Self {
        self.contacts.extend(c);
        self
    }
    /// Joint `name` at `value` (rad or m), kept out of inverse kinematics.
    pub fn joint(mut self, name: impl Into<String>, value: f64) -> Self {
        self.joints.push((name.into(), value));
        self
    }
    /// Several given joints `(name, value)`.
    pub fn joints(mut self, j: impl IntoIterator<Item = (String, f64)>) -> Self {
        self.joints.extend(j);
        self
    }
    /// Inverse-kinematics settings (default: [`IkSettings::default`]).
    pub fn ik(mut self, ik: IkSettings) -> Self {
        self.ik = ik;
        self
    }
    /// Warm start: the contact limbs start from `q` (length nq) and every joint off them
    /// keeps its value in `q` (unless given): the inverse kinematics of a planned chassis
    /// path, tick to tick.
    pub fn warm_start(mut self, q: &[f64]) -> Self {
        self.warm = Some(q.to_vec());
        self
    }

    /// Solves the contact limbs' free joints and returns the stance.
    ///
    /// # Errors
    /// As [`Stance::from_spec`]; a warm start of the wrong length as
    /// [`Error::InvalidInput`].
    pub fn build(&self) -> Result<Stance> {
        let model = self.model;
        let mut joints: Vec<(&str, f64)> =
            self.joints.iter().map(|(a, v)| (a.as_str(), *v)).collect();
        let off_limb: Vec<(String, f64)>;
        if let Some(q) = &self.warm {
            crate::math::check_vec("warm-start joint coordinates", q, model.nq())?;
            // Every joint off the contact limbs keeps the guess; the limbs start from it.
            let mut on_limb = vec![false; model.nq()];
            for (ee, _) in &self.contacts {
                let e = model.end_effector(ee)?;
                for j in &model.end_effectors[e.idx()].limb {
                    on_limb[model.joints[j.idx()].coordinate.index()] = true;
                }
            }
            off_limb = (0..model.nq())
                .filter(|&i| {
                    !on_limb[i]
                        && !self
                            .joints
                            .iter()
                            .any(|(n, _)| n == model.coordinate_name(i))
                })
                .map(|i| (model.coordinate_name(i).to_string(), q[i]))
                .collect();
            joints.extend(off_limb.iter().map(|(n, v)| (n.as_str(), *v)));
        }
        Stance::new_full(self, &joints)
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
    /// The stance of `contacts` at `base` with joint coordinates `q`, as given (nothing solved:
    /// no residuals, no coordinate chosen by inverse kinematics).
    pub fn at(name: impl Into<String>, contacts: &[Contact], base: &Iso3, q: &[f64]) -> Stance {
        Stance {
            name: name.into(),
            base: *base,
            q: q.to_vec(),
            contacts: contacts.to_vec(),
            residuals: Vec::new(),
            solved: Vec::new(),
        }
    }

    /// The contacts as `(end-effector link, hold id)` names.
    pub fn contact_names(&self, model: &Model, holds: &HoldSet) -> Vec<(String, String)> {
        self.contacts
            .iter()
            .map(|c| {
                (
                    model.end_effector_name(c.end_effector).to_string(),
                    holds.get(c.hold).id.clone(),
                )
            })
            .collect()
    }

    /// The kinematics of this stance under `holds`' gravity, in a new [`Data`]: forward
    /// kinematics, contact points and Jacobians, centre of mass, generalized gravity
    /// ([`update_kinematics`](crate::update_kinematics)); what the force program reads.
    ///
    /// # Errors
    /// As [`update_kinematics`](crate::update_kinematics), and as [`Data::check_finite`]
    /// when finite but huge inputs overflow.
    pub fn kinematics(&self, model: &Model, holds: &HoldSet) -> Result<Data> {
        let mut data = Data::new(model);
        data.set_contact_normals(
            self.contacts
                .iter()
                .map(|c| (c.end_effector, holds.get(c.hold).normal)),
        );
        crate::kinematics::update_kinematics(
            model,
            &mut data,
            &self.base,
            &self.q,
            &holds.gravity,
        )?;
        data.check_finite(model, false)?;
        Ok(data)
    }

    /// `(end effector, hold position in world)` of each contact.
    pub fn contact_points(&self, holds: &HoldSet) -> Vec<(crate::model::EndEffectorId, Vec3)> {
        self.contacts
            .iter()
            .map(|c| (c.end_effector, holds.get(c.hold).position))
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
                *b
            }
            None => model.default_base_pose,
        };
        let mut b = Stance::builder(model, holds)
            .name(&spec.name)
            .base(base)
            .contacts(spec.contacts.iter().cloned())
            .joints(spec.joints.iter().cloned())
            .ik(ik.clone());
        b.random_start = random_start;
        b.build()
    }

    /// Builds a stance from contacts `(end-effector link, hold id)`, a base pose and given
    /// joints (the builder's shorthand); the contact limbs' other joints are solved by
    /// inverse kinematics, every other joint is 0.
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
        Stance::builder(model, holds)
            .name(name)
            .base(base)
            .contacts(contacts.iter().map(|(a, b)| (a.to_string(), b.to_string())))
            .joints(joints.iter().map(|(a, v)| (a.to_string(), *v)))
            .ik(ik.clone())
            .build()
    }

    /// A [`StanceBuilder`] for `model` on `holds`.
    ///
    /// ```
    /// use climb::{HoldSet, Model, Stance};
    /// let model = Model::from_urdf_file("robots/lemur.urdf")?;
    /// let holds = HoldSet::from_file("holds/lemur_wall.yaml")?;
    /// let spec = holds.stance("feasible")?;
    /// let s = Stance::builder(&model, &holds)
    ///     .name("mine")
    ///     .base(spec.base.unwrap())
    ///     .contacts(spec.contacts.iter().cloned())
    ///     .joints(spec.joints.iter().cloned())
    ///     .build()?;
    /// assert_eq!(s.contacts.len(), spec.contacts.len());
    /// assert!(s.residuals.iter().all(|r| *r < 1e-4));
    /// # Ok::<(), climb::Error>(())
    /// ```
    pub fn builder<'a>(model: &'a Model, holds: &'a HoldSet) -> StanceBuilder<'a> {
        StanceBuilder {
            model,
            holds,
            name: "stance".into(),
            base: None,
            contacts: Vec::new(),
            joints: Vec::new(),
            ik: IkSettings::default(),
            warm: None,
            random_start: false,
        }
    }

    fn new_full(b: &StanceBuilder<'_>, joints: &[(&str, f64)]) -> Result<Stance> {
        let (model, holds, ik) = (b.model, b.holds, &b.ik);
        let (name, random_start, q_guess) = (b.name.as_str(), b.random_start, b.warm.as_deref());
        let base = b.base.unwrap_or(model.default_base_pose);
        let contacts: Vec<(&str, &str)> = b
            .contacts
            .iter()
            .map(|(a, h)| (a.as_str(), h.as_str()))
            .collect();
        let mut cs = Vec::new();
        for (ee, h) in &contacts {
            // A surface contact is one contact per corner, all on the hold.
            let points = model.end_effector_points(ee)?;
            let hold = holds.hold(h)?;
            if cs.iter().any(|c: &Contact| c.end_effector == points[0]) {
                return Err(Error::invalid(
                    format!("stance '{name}'"),
                    format!("end effector '{ee}' is given twice"),
                ));
            }
            for e in points {
                cs.push(Contact {
                    end_effector: e,
                    hold,
                });
            }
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
        data.set_contact_normals(
            cs.iter()
                .map(|c| (c.end_effector, holds.get(c.hold).normal)),
        );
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
        // Passive joints of the limbs in no contact hang where gravity leaves them.
        let in_contact: Vec<usize> = cs
            .iter()
            .flat_map(|c| model.end_effectors[c.end_effector.idx()].limb.iter())
            .map(|j| model.joints[j.idx()].coordinate.index())
            .collect();
        let hanging: Vec<usize> = (0..model.nq())
            .filter(|&i| !given[i] && !in_contact.contains(&i) && model.is_passive(i))
            .collect();
        settle(model, &holds.gravity, &base, &mut q, &hanging, &mut data)?;
        // Residuals at the final configuration.
        crate::kinematics::forward_kinematics(model, &mut data, &base, &q)?;
        crate::kinematics::contact_positions(model, &mut data);
        let residuals: Vec<f64> = cs
            .iter()
            .map(|c| contact_residual(model, holds, c, &data))
            .collect();
        for (c, r) in cs.iter().zip(&residuals) {
            if *r > ik.contact_tolerance {
                return Err(Error::Unreachable {
                    end_effector: model.end_effector_name(c.end_effector).to_string(),
                    hold: holds.get(c.hold).id.clone(),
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

/// The passive coordinates `coords` (of limbs in no contact) at their stable equilibrium
/// under `gravity`: each at the least potential energy over its range (within ±π), found on
/// a 72-point grid and refined by golden section to 1e-9 rad, the coordinates in turn, three
/// rounds (a chain of passive joints settles together).
fn settle(
    model: &Model,
    gravity: &Vec3,
    base: &Iso3,
    q: &mut [f64],
    coords: &[usize],
    data: &mut Data,
) -> Result<()> {
    if coords.is_empty() || gravity.norm() == 0.0 {
        return Ok(());
    }
    let energy = |q: &[f64], data: &mut Data| -> Result<f64> {
        crate::kinematics::forward_kinematics(model, data, base, q)?;
        crate::kinematics::center_of_mass(model, data);
        Ok(-data.subtree_mass[0] * gravity.dot(&data.com))
    };
    for _ in 0..3 {
        for &i in coords {
            let j = &model.joints[model.coordinates[i].idx()];
            let lo = j.lower.max(-std::f64::consts::PI);
            let hi = j.upper.min(std::f64::consts::PI);
            if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            const N: usize = 72;
            let at = |k: usize| lo + (hi - lo) * k as f64 / N as f64;
            let mut best = (f64::INFINITY, 0usize);
            for k in 0..=N {
                q[i] = at(k);
                let e = energy(q, data)?;
                if e < best.0 {
                    best = (e, k);
                }
            }
            // Golden section on the grid cell around the best point.
            let (mut a, mut b) = (at(best.1.saturating_sub(1)), at((best.1 + 1).min(N)));
            let r = (5f64.sqrt() - 1.0) / 2.0;
            while b - a > 1e-9 {
                let (c, d) = (b - r * (b - a), a + r * (b - a));
                q[i] = c;
                let ec = energy(q, data)?;
                q[i] = d;
                let ed = energy(q, data)?;
                if ec < ed {
                    b = d;
                } else {
                    a = c;
                }
            }
            q[i] = 0.5 * (a + b);
            // Then the root of its gravity torque by the secant method, so that the force
            // program sees it balanced to round-off (a passive joint allows no torque at all).
            let torque = |q: &[f64], data: &mut Data| -> Result<f64> {
                crate::kinematics::forward_kinematics(model, data, base, q)?;
                crate::kinematics::center_of_mass(model, data);
                crate::kinematics::gravity(model, data, gravity);
                Ok(data.gravity[model.joint_offset() + i])
            };
            let (mut x0, mut x1) = (q[i] - 1e-6, q[i]);
            q[i] = x0;
            let mut f0 = torque(q, data)?;
            q[i] = x1;
            let mut f1 = torque(q, data)?;
            for _ in 0..20 {
                if f1 == 0.0 || f1 == f0 {
                    break;
                }
                let x2 = (x1 - f1 * (x1 - x0) / (f1 - f0)).clamp(a - 1e-6, b + 1e-6);
                (x0, f0) = (x1, f1);
                x1 = x2;
                q[i] = x1;
                f1 = torque(q, data)?;
                if (x1 - x0).abs() < 1e-15 {
                    break;
                }
            }
            if f1.abs() > f0.abs() {
                q[i] = x0;
            }
        }
    }
    Ok(())
}

/// The inverse kinematics' rows of a contact: 3 for a point (it is on its hold), 4 for a
/// surface's first corner (the centroid on the hold, the corner on its plane), 1 for another
/// corner (on the plane).
fn ik_rows(model: &Model, c: &Contact) -> usize {
    match model.end_effectors[c.end_effector.idx()].surface {
        None => 3,
        Some(s) if s.index == 0 => 4,
        Some(_) => 1,
    }
}

/// How far a contact is from its hold (m): a point's distance; for a surface's corner,
/// √(|centroid − hold|² + (its height over the hold's plane)²). Requires the contact
/// positions of `data`.
fn contact_residual(model: &Model, holds: &HoldSet, c: &Contact, data: &Data) -> f64 {
    let hold = holds.get(c.hold);
    let e = c.end_effector.idx();
    let p = data.contact_positions[e];
    match model.end_effectors[e].surface {
        None => (p - hold.position).norm(),
        Some(s) => {
            let ids = s.first.idx()..s.first.idx() + s.count;
            let centroid: Vec3 =
                ids.map(|i| data.contact_positions[i]).sum::<Vec3>() / s.count as f64;
            let height = hold.normal.dot(&(p - hold.position));
            ((centroid - hold.position).norm_squared() + height * height).sqrt()
        }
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
        .map(|&i| model.coordinate_limits(i, ik.limit_margin))
        .collect();
    let start: Vec<f64> = coords.iter().map(|&i| q[i]).collect();
    let mut rng = Rng(ik.seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut best: Option<(f64, Vec<f64>)> = None;
    let m: usize = members.iter().map(|&ci| ik_rows(model, &cs[ci])).sum();
    let mut jac: DMatrix<f64> = DMatrix::zeros(m, coords.len());
    let mut err: DVector<f64> = DVector::zeros(m);
    // The end effectors whose Jacobians the rows read: each member's, or its surface's
    // corners.
    let mut moved: Vec<usize> = Vec::new();
    for &ci in members {
        let e = cs[ci].end_effector.idx();
        match model.end_effectors[e].surface {
            Some(s) => moved.extend(s.first.idx()..s.first.idx() + s.count),
            None => moved.push(e),
        }
    }
    moved.sort_unstable();
    moved.dedup();
    // The step's buffers, reused by every iteration (the same operations as the expressions
    // they replace: `Jᵀ`, `J·Jᵀ + λ²I`, its factor, the solution, `Δq`).
    let mut jt: DMatrix<f64> = DMatrix::zeros(coords.len(), m);
    let mut jjt: DMatrix<f64> = DMatrix::zeros(m, m);
    let mut x: DVector<f64> = DVector::zeros(m);
    let mut dq: DVector<f64> = DVector::zeros(coords.len());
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
            // (Only the limbs it moves are placed again.)
            crate::kinematics::forward_kinematics_changed(model, data, base, q)?;
            crate::kinematics::contact_jacobians_of(model, data, &moved);
            let mut r = 0;
            for &ci in members {
                let c = cs[ci];
                let hold = holds.get(c.hold);
                let e = c.end_effector.idx();
                let corner = model.end_effectors[e].surface;
                // A point, or a surface's centroid (its first corner's rows): on the hold.
                if corner.is_none_or(|s| s.index == 0) {
                    let ids = corner.map_or(e..e + 1, |s| s.first.idx()..s.first.idx() + s.count);
                    let w = 1.0 / ids.len() as f64;
                    let mut at = Vec3::zeros();
                    for i in ids.clone() {
                        at += data.contact_positions[i] * w;
                    }
                    let d = hold.position - at;
                    for k in 0..3 {
                        err[r + k] = d[k];
                        for (col, &i) in coords.iter().enumerate() {
                            jac[(r + k, col)] = ids
                                .clone()
                                .map(|p| data.contact_jacobians[p][(k, off + i)] * w)
                                .sum();
                        }
                    }
                    r += 3;
                }
                // Each corner of a surface: on the hold's plane (the surface lies flat).
                if corner.is_some() {
                    let n = hold.normal;
                    err[r] = -n.dot(&(data.contact_positions[e] - hold.position));
                    for (col, &i) in coords.iter().enumerate() {
                        jac[(r, col)] = (0..3)
                            .map(|k| n[k] * data.contact_jacobians[e][(k, off + i)])
                            .sum();
                    }
                    r += 1;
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
            jac.transpose_to(&mut jt);
            if jjt.nrows() != m {
                jjt = DMatrix::zeros(m, m);
            }
            jac.mul_to(&jt, &mut jjt);
            let l2 = lambda * lambda;
            for c in 0..m {
                for r in 0..m {
                    jjt[(r, c)] += (if r == c { 1.0 } else { 0.0 }) * l2;
                }
            }
            // (A factor that fails takes the buffer with it; the next attempt makes another.)
            let Some(ch) =
                nalgebra::Cholesky::new(std::mem::replace(&mut jjt, DMatrix::zeros(0, 0)))
            else {
                break;
            };
            x.copy_from(&err);
            ch.solve_mut(&mut x);
            jt.mul_to(&x, &mut dq);
            jjt = ch.unpack_dirty();
            let step = dq.amax();
            if step > 0.3 {
                dq *= 0.3 / step;
            }
            for (k, &i) in coords.iter().enumerate() {
                q[i] = (q[i] + dq[k]).clamp(limits[k].0, limits[k].1);
            }
        }
        crate::kinematics::forward_kinematics_changed(model, data, base, q)?;
        crate::kinematics::contact_positions(model, data);
        let worst = members
            .iter()
            .map(|&ci| contact_residual(model, holds, &cs[ci], data))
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
