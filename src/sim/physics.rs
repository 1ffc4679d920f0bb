//! Rigid-body dynamics of a floating- or planar-base robot held by its holds: contacts are
//! bilateral constraints (Baumgarte-stabilised) while their force stays inside the hold's
//! TRUE friction cone (the exact circular cone, with the true μ); a force that leaves it is a
//! slip — the contact then slides (normal constraint plus Coulomb friction against the
//! sliding direction) until it sticks again; a contact that would have to pull harder than
//! its adhesion lets go. Motor torques are clipped at the limits. Semi-implicit Euler on a
//! fixed step; deterministic.
//!
//! Written by hand: contact-switching dynamics on climb's own model and base coordinates;
//! physics engines (rapier) would need the model rebuilt in their own representation.

use nalgebra::{DMatrix, DVector, Translation3, Unit, UnitQuaternion};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::Hold;
use crate::math::{Iso3, Vec3};
use crate::model::{Base, Model};

/// How a contact currently holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactMode {
    /// Stuck at its anchor (3 constraint rows; 2 in a plane).
    Stick,
    /// Sliding along `direction` (unit, tangential): normal constraint, kinetic friction.
    Slide {
        /// Sliding direction (world).
        direction: Vec3,
    },
    /// Let go.
    Free,
}

/// One contact of the simulation.
#[derive(Clone, Debug)]
pub struct SimContact {
    /// End effector index.
    pub end_effector: usize,
    /// The hold as it really is (position, normal, μ).
    pub hold: Hold,
    /// Hold index (for reports).
    pub hold_index: usize,
    /// Where the contact point is held (world).
    pub anchor: Vec3,
    /// Mode.
    pub mode: ContactMode,
    /// Force of the hold on the robot at the last step (world, N).
    pub force: Vec3,
}

/// An event of a step.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// Contact `i` slipped: its force left the cone at this angle from the normal (rad).
    Slip {
        /// Contact index.
        contact: usize,
        /// Angle of the force from the hold normal (rad).
        angle: f64,
    },
    /// Contact `i` let go (it would have had to pull).
    Release {
        /// Contact index.
        contact: usize,
    },
}

/// The physical world of one robot.
pub struct Physics {
    /// The robot.
    pub model: Model,
    data: Data,
    /// `world_from_base`.
    pub base: Iso3,
    /// Joint coordinates.
    pub q: Vec<f64>,
    /// Velocity coordinates.
    pub v: Vec<f64>,
    /// Time (s).
    pub time: f64,
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// External wrench on the base (world, about its origin), e.g. a push (N, N·m).
    pub base_wrench: [f64; 6],
    /// Contacts.
    pub contacts: Vec<SimContact>,
    /// Torque limits per joint coordinate.
    pub tmax: Vec<Option<f64>>,
    /// Baumgarte stiffness (1/s²) and damping (1/s) of the contact constraints.
    pub stabilisation: (f64, f64),
    dj: Vec<Vec3>,
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics").field("time", &self.time).finish()
    }
}

impl Physics {
    /// A world with the robot at `base`, `q`, at rest, held at its contacts' current points.
    pub fn new(
        model: &Model,
        base: Iso3,
        q: Vec<f64>,
        gravity: Vec3,
        contacts: Vec<(usize, Hold, usize)>,
        tmax: Vec<Option<f64>>,
    ) -> Result<Physics> {
        let mut data = Data::new(model);
        crate::kinematics::forward_kinematics(model, &mut data, &base, &q)?;
        crate::kinematics::contact_positions(model, &mut data);
        let contacts = contacts
            .into_iter()
            .map(|(e, hold, hi)| SimContact {
                end_effector: e,
                anchor: data.contact_positions[e],
                hold,
                hold_index: hi,
                mode: ContactMode::Stick,
                force: Vec3::zeros(),
            })
            .collect();
        let ne = model.end_effectors.len();
        Ok(Physics {
            model: model.clone(),
            data,
            base,
            q,
            v: vec![0.0; model.nv()],
            time: 0.0,
            gravity,
            base_wrench: [0.0; 6],
            contacts,
            tmax,
            stabilisation: (
                (2.0 * std::f64::consts::PI * 30.0f64).powi(2),
                2.0 * 2.0 * std::f64::consts::PI * 30.0,
            ),
            dj: vec![Vec3::zeros(); ne],
        })
    }

    /// Constraint rows of contact `c`: directions (world) with the force direction each row's
    /// multiplier acts along.
    fn rows(&self, c: &SimContact) -> Vec<(Vec3, Vec3)> {
        let n = c.hold.normal;
        let t = crate::model::tangent_basis(&n);
        let planar = match &self.model.base {
            Base::Planar { normal, .. } => Some(*normal),
            _ => None,
        };
        match c.mode {
            ContactMode::Free => vec![],
            ContactMode::Stick => match planar {
                Some(pn) => {
                    let tt = pn.cross(&n).normalize();
                    vec![(n, n), (tt, tt)]
                }
                None => vec![(n, n), (t[0], t[0]), (t[1], t[1])],
            },
            ContactMode::Slide { direction } => {
                let mu = c.hold.friction.unwrap_or(0.0);
                vec![(n, n - direction * mu)]
            }
        }
    }

    /// Advances by `dt` with joint torques `tau` (clipped at the limits here: the motors).
    /// Returns the events of the step.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the state diverges (non-finite or runaway velocity).
    pub fn step(&mut self, tau: &[f64], dt: f64) -> Result<Vec<Event>> {
        let m = &self.model;
        let nv = m.nv();
        let off = m.joint_offset();
        let mut events = Vec::new();
        crate::kinematics::forward_kinematics(m, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::contact_jacobians(m, &mut self.data);
        crate::dynamics::mass_matrix(m, &mut self.data);
        crate::dynamics::contact_bias_accelerations(m, &mut self.data, &self.v, &mut self.dj)?;
        crate::dynamics::bias_forces(m, &mut self.data, &self.v, &self.gravity)?;
        let mut rhs0 = DVector::zeros(nv);
        for i in 0..nv {
            rhs0[i] = -self.data.bias[i];
        }
        for (j, t) in tau.iter().enumerate() {
            let t = match self.tmax[j] {
                Some(l) => t.clamp(-l, l),
                None => *t,
            };
            rhs0[off + j] += if t.is_finite() { t } else { 0.0 };
        }
        // External base wrench.
        let w = m.base.wrench_to_rows(&self.base_wrench);
        for k in 0..m.base.nv() {
            rhs0[k] += w[k];
        }
        let v = DVector::from_column_slice(&self.v);
        let (kp, kd) = self.stabilisation;
        let mut vdot = DVector::zeros(nv);
        for _pass in 0..4 {
            let rows: Vec<(usize, Vec3, Vec3)> = self
                .contacts
                .iter()
                .enumerate()
                .flat_map(|(i, c)| self.rows(c).into_iter().map(move |(r, d)| (i, r, d)))
                .collect();
            let nr = rows.len();
            let mut kkt = DMatrix::zeros(nv + nr, nv + nr);
            kkt.view_mut((0, 0), (nv, nv))
                .copy_from(&self.data.mass_matrix);
            let mut b = DVector::zeros(nv + nr);
            b.rows_mut(0, nv).copy_from(&rhs0);
            for (k, (ci, r, d)) in rows.iter().enumerate() {
                let c = &self.contacts[*ci];
                let j = &self.data.contact_jacobians[c.end_effector];
                let p = self.data.contact_positions[c.end_effector];
                let pd = j * &v;
                let pdv = Vec3::new(pd[0], pd[1], pd[2]);
                for col in 0..nv {
                    let jr = r.x * j[(0, col)] + r.y * j[(1, col)] + r.z * j[(2, col)];
                    let jd = d.x * j[(0, col)] + d.y * j[(1, col)] + d.z * j[(2, col)];
                    kkt[(nv + k, col)] = jr;
                    kkt[(col, nv + k)] = -jd;
                }
                let e = r.dot(&(p - c.anchor));
                b[nv + k] = -r.dot(&self.dj[c.end_effector]) - kp * e - kd * r.dot(&pdv);
            }
            let Some(sol) = kkt.lu().solve(&b) else {
                return Err(Error::invalid(
                    "simulation",
                    format!("singular contact dynamics at t = {:.4} s", self.time),
                ));
            };
            vdot = sol.rows(0, nv).into_owned();
            // Contact forces and mode changes.
            let mut changed = false;
            let mut force = vec![Vec3::zeros(); self.contacts.len()];
            for (k, (ci, _, d)) in rows.iter().enumerate() {
                force[*ci] += d * sol[nv + k];
            }
            for (i, c) in self.contacts.iter_mut().enumerate() {
                c.force = force[i];
                let n = c.hold.normal;
                let fnrm = force[i].dot(&n);
                let ft = force[i] - n * fnrm;
                let mu = c.hold.friction.unwrap_or(0.0);
                let a = c.hold.max_pull_force;
                match c.mode {
                    ContactMode::Stick => {
                        if fnrm < -a - 1e-9 {
                            c.mode = ContactMode::Free;
                            events.push(Event::Release { contact: i });
                            changed = true;
                        } else if ft.norm() > mu * (fnrm + a) + 1e-9 {
                            let angle = ft.norm().atan2(fnrm);
                            c.mode = ContactMode::Slide {
                                direction: -ft.normalize(),
                            };
                            events.push(Event::Slip { contact: i, angle });
                            changed = true;
                        }
                    }
                    ContactMode::Slide { .. } => {
                        if fnrm < -a - 1e-9 {
                            c.mode = ContactMode::Free;
                            events.push(Event::Release { contact: i });
                            changed = true;
                        }
                    }
                    ContactMode::Free => {}
                }
            }
            if !changed {
                break;
            }
        }
        // Integrate (semi-implicit Euler).
        for i in 0..nv {
            self.v[i] += vdot[i] * dt;
        }
        let (lin, ang) = match &m.base {
            Base::Floating => (
                Vec3::new(self.v[0], self.v[1], self.v[2]),
                Vec3::new(self.v[3], self.v[4], self.v[5]),
            ),
            Base::Planar { normal, tangents } => (
                tangents[0] * self.v[0] + tangents[1] * self.v[1],
                normal * self.v[2],
            ),
            Base::Fixed => (Vec3::zeros(), Vec3::zeros()),
        };
        self.base.translation = Translation3::from(self.base.translation.vector + lin * dt);
        if ang.norm() > 0.0 {
            self.base.rotation =
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(ang), ang.norm() * dt)
                    * self.base.rotation;
        }
        for j in 0..m.nq() {
            self.q[j] += self.v[off + j] * dt;
        }
        self.time += dt;
        // Sliding contacts stick again once their tangential velocity has died out.
        crate::kinematics::forward_kinematics(m, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::contact_jacobians(m, &mut self.data);
        let v = DVector::from_column_slice(&self.v);
        for c in &mut self.contacts {
            if let ContactMode::Slide { direction } = c.mode {
                let pd = &self.data.contact_jacobians[c.end_effector] * &v;
                let pdv = Vec3::new(pd[0], pd[1], pd[2]);
                let vt = pdv - c.hold.normal * pdv.dot(&c.hold.normal);
                if vt.dot(&direction) <= 1e-4 {
                    c.mode = ContactMode::Stick;
                    c.anchor = self.data.contact_positions[c.end_effector];
                }
            }
        }
        if self.v.iter().any(|x| !x.is_finite() || x.abs() > 1e3)
            || self.q.iter().any(|x| !x.is_finite())
        {
            return Err(Error::invalid(
                "simulation",
                format!(
                    "diverged at t = {:.4} s (non-finite or runaway velocity)",
                    self.time
                ),
            ));
        }
        Ok(events)
    }

    /// Total mechanical energy (kinetic + gravitational potential) (J).
    ///
    /// # Errors
    /// As [`crate::forward_kinematics`].
    pub fn energy(&mut self) -> Result<f64> {
        crate::kinematics::forward_kinematics(&self.model, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::center_of_mass(&self.model, &mut self.data);
        let t = crate::dynamics::kinetic_energy(&self.model, &mut self.data, &self.v)?;
        Ok(t - self.model.mass * self.gravity.dot(&self.data.com))
    }

    /// Contact point of contact `i` (world) at the current state.
    pub fn contact_point(&mut self, i: usize) -> Vec3 {
        let _ =
            crate::kinematics::forward_kinematics(&self.model, &mut self.data, &self.base, &self.q);
        crate::kinematics::contact_positions(&self.model, &mut self.data);
        self.data.contact_positions[self.contacts[i].end_effector]
    }
}
