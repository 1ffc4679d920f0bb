//! Cartesian Force Convex control (the paper's Fig. 4): a PD loop on the chassis pose gives
//! a desired chassis wrench; the force program of `climb check` (J1 + W·J2 under cones and
//! torque limits), built once for the stance and re-solved every tick, turns it into joint
//! torques. With a least normal force ([`CfcGains::least_normal_force`]) every held contact
//! is asked for it, and a tick that cannot have it solves the program without it. When the
//! desired wrench is out of reach it degrades to the nearest achievable one (a 1-norm
//! relaxation solved the same way); when even that fails it holds the last good torques.
//! Output torques are always finite and within the limits.
//!
//! Both programs are solved by the warm-started simplex of [`crate::solve::simplex`]
//! (whatever `settings.method` says), so a tick does not allocate; exact friction cones
//! (second-order, not linear) are planned on their inscribed 8-edge pyramids.

use super::{clip, Command, Controller, State, Trajectory};
use crate::contact::Contact;
use crate::data::Data;
use crate::error::Result;
use crate::holds::{ConeSpec, HoldSet};
use crate::math::Vec3;
use crate::model::{Base, Model};
use crate::solve::Status;
use crate::statics::{ConeMode, ForceProgram, Method, ProgramSettings, Variant};

/// CFC gains: the chassis PD and the centering weight.
#[derive(Clone, Debug, PartialEq)]
pub struct CfcGains {
    /// Proportional gains on `[x, y, z, roll, pitch, yaw]` error (N/m, N·m/rad).
    pub kp: [f64; 6],
    /// Derivative gains on the velocity error (N·s/m, N·m·s/rad).
    pub kd: [f64; 6],
    /// W of the force program (default 0.01).
    pub centering: f64,
    /// The controller plans with μ × this (default 0.8): the paper's margin for friction it
    /// does not know exactly. 1 plans on the believed cones themselves — and the J1 optimum
    /// sits on their edges, where any dynamic deviation slips.
    pub friction_margin: f64,
    /// The least normal force (N) the main program asks of every contact it holds (capped by
    /// the contact's normal-force limit while it is unloaded or loaded; default 0, the
    /// paper's program). The nearest-wrench fallback asks none.
    pub least_normal_force: f64,
}

impl Default for CfcGains {
    fn default() -> Self {
        CfcGains {
            kp: [2000.0, 2000.0, 2000.0, 200.0, 200.0, 200.0],
            kd: [100.0, 100.0, 100.0, 10.0, 10.0, 10.0],
            centering: 0.01,
            friction_margin: 0.8,
            least_normal_force: 0.0,
        }
    }
}

/// The program a tick's torques came from.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Solved {
    Main,
    Relaxed,
    Fallback,
}

/// The holds as CFC plans on them (friction × `friction_margin`; an exact cone on its
/// inscribed 8-edge pyramid, or with `--cone pyramid` the statics' 4-edge one) and the
/// settings of its programs (the allocation-free simplex).
pub(crate) fn planned_holds(
    holds: &HoldSet,
    friction_margin: f64,
    settings: &ProgramSettings,
) -> (HoldSet, ProgramSettings) {
    let mut planned = holds.with_friction_scaled(friction_margin);
    let exact_mode = settings.cone == ConeMode::Exact;
    for h in planned.holds_mut() {
        // A tick solves a linear program (the allocation-free simplex): an exact cone is
        // planned on its inscribed 8-edge pyramid, inside it (μ·cos(π/8) ≥ 0.92·μ in the
        // worst direction, on top of the friction margin).
        let exact = match h.cone {
            // (`--cone pyramid` makes it the statics' 4-edge pyramid instead.)
            ConeSpec::Exact => settings.cone != ConeMode::Pyramid,
            ConeSpec::Pyramid { .. } => exact_mode,
            ConeSpec::Edges(_) => false,
        };
        if exact && h.friction.is_some() {
            h.cone = ConeSpec::Pyramid { edges: 8 };
        }
    }
    let simplex = ProgramSettings {
        method: Method::Simplex,
        cone: if exact_mode {
            ConeMode::AsWritten
        } else {
            settings.cone
        },
        ..settings.clone()
    };
    (planned, simplex)
}

/// The CFC controller of one stance.
pub struct CfcController<'m> {
    model: &'m Model,
    data: Data,
    program: ForceProgram,
    /// The main program without the least normal forces, for the ticks when they cannot all
    /// be had (only with a least normal force).
    relaxed: Option<ForceProgram>,
    fallback: ForceProgram,
    trajectory: Trajectory,
    gains: CfcGains,
    gravity: Vec3,
    tmax: Vec<Option<f64>>,
    wdes: [f64; 6],
    /// Added to the desired wrench (base velocity coordinates): what the holds must give
    /// beyond the chassis's PD and gravity ([`set_feedforward`](Self::set_feedforward)).
    feedforward: [f64; 6],
    last: Vec<f64>,
    /// A translation added to the trajectory's pose ([`set_chassis_offset`](Self::set_chassis_offset)):
    /// from, to, and the times it is blended between.
    offset: Option<(Vec3, Vec3, f64, f64)>,
    /// Which program the last tick's torques came from.
    last_solved: Solved,
    /// Ticks that fell back to the nearest wrench (or to the last torques).
    pub degraded_ticks: usize,
}

impl std::fmt::Debug for CfcController<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CfcController")
            .field("gains", &self.gains)
            .finish()
    }
}

impl<'m> CfcController<'m> {
    /// Sets up the controller for `contacts` on the holds it believes in.
    ///
    /// # Errors
    /// As [`ForceProgram::new`]; [`Error::InvalidInput`](crate::Error::InvalidInput) for a
    /// least normal force that is negative or not finite.
    pub fn new(
        model: &'m Model,
        holds: &HoldSet,
        contacts: &[Contact],
        trajectory: Trajectory,
        gains: CfcGains,
        settings: &ProgramSettings,
    ) -> Result<CfcController<'m>> {
        let (planned, simplex) = planned_holds(holds, gains.friction_margin, settings);
        let variant = Variant::Torque {
            centering: gains.centering,
        };
        if !(gains.least_normal_force.is_finite() && gains.least_normal_force >= 0.0) {
            return Err(crate::Error::invalid(
                "least normal force",
                format!("{} N (it must be finite and ≥ 0)", gains.least_normal_force),
            ));
        }
        let least = gains.least_normal_force > 0.0;
        let main = ProgramSettings {
            least_normal_rows: least,
            ..simplex.clone()
        };
        let mut program = ForceProgram::new(model, &planned, contacts, variant, &main)?;
        let relaxed = if least {
            for i in 0..contacts.len() {
                program.set_least_normal_force(i, gains.least_normal_force)?;
            }
            Some(ForceProgram::new(
                model, &planned, contacts, variant, &simplex,
            )?)
        } else {
            None
        };
        let fallback =
            ForceProgram::new(model, &planned, contacts, Variant::NearestWrench, &simplex)?;
        let tmax = model.torque_limits(settings.torque_limit);
        let mut c = CfcController {
            model,
            data: Data::new(model),
            program,
            relaxed,
            fallback,
            trajectory,
            gains,
            gravity: holds.gravity,
            tmax,
            wdes: [0.0; 6],
            feedforward: [0.0; 6],
            last: vec![0.0; model.nq()],
            offset: None,
            last_solved: Solved::Main,
            degraded_ticks: 0,
        };
        c.data.set_contact_normals(
            contacts
                .iter()
                .map(|ct| (ct.end_effector, planned.get(ct.hold).normal)),
        );
        // Build both solvers now (their first update allocates).
        let q = vec![0.0; model.nq()];
        crate::kinematics::update_kinematics(
            model,
            &mut c.data,
            c.trajectory.start(),
            &q,
            &c.gravity,
        )?;
        let nb = model.base.nv();
        c.program.update(&c.data, &c.wdes[..nb])?;
        if let Some(r) = &mut c.relaxed {
            r.update(&c.data, &c.wdes[..nb])?;
        }
        c.fallback.update(&c.data, &c.wdes[..nb])?;
        Ok(c)
    }

    /// Moves the chassis's target off its trajectory by a translation (world): `from` until
    /// `t0`, `to` from `t1`, smoothstep-blended between them (at once, when `t1 ≤ t0`), its
    /// rate fed to the PD with the trajectory's. A climb's chassis adapted to the holds as its
    /// limbs found them ([`ClimbController`](super::ClimbController)). Zero offsets clear it.
    pub fn set_chassis_offset(&mut self, from: Vec3, to: Vec3, t0: f64, t1: f64) {
        self.offset = (from != Vec3::zeros() || to != Vec3::zeros()).then_some((from, to, t0, t1));
    }

    /// The contact force the last tick planned for contact `i` (world, N): the main
    /// program's, the paper's program's when the least normal forces could not be had, or
    /// the fallback's when the tick degraded.
    pub fn planned_force(&self, i: usize) -> Vec3 {
        match self.last_solved {
            Solved::Main => self.program.force(i),
            Solved::Relaxed => self.relaxed.as_ref().map_or(Vec3::zeros(), |r| r.force(i)),
            Solved::Fallback => self.fallback.force(i),
        }
    }

    /// Iterations (simplex pivots) of the last tick's main and fallback solves.
    pub fn debug_iterations(&self) -> String {
        format!(
            "main {:?} {} iterations, fallback {} iterations",
            self.program.status(),
            self.program.iterations(),
            self.fallback.iterations()
        )
    }

    /// Bounds contact `i`'s normal force by `limit` (N; `None`: its hold's own limit) from
    /// the next tick on, in the main program and the fallback: ramped to 0 over a few ticks,
    /// the other contacts take the load and the limb can lift. Needs the controller built
    /// with [`ProgramSettings::normal_limits`]. Does not allocate.
    ///
    /// # Errors
    /// As [`ForceProgram::set_normal_limit`].
    pub fn set_normal_limit(&mut self, i: usize, limit: Option<f64>) -> Result<()> {
        self.program.set_normal_limit(i, limit)?;
        if let Some(r) = &mut self.relaxed {
            r.set_normal_limit(i, limit)?;
        }
        self.fallback.set_normal_limit(i, limit)
    }

    /// The main force program (J1 + W·J2), as last solved.
    pub fn program(&self) -> &ForceProgram {
        &self.program
    }

    /// Adds `w` (base velocity coordinates, as many as the base has; the rest ignored) to
    /// every tick's desired wrench from now on: a wrench the holds must give beyond the
    /// chassis's PD, such as the reaction of a limb the controller moves on its own
    /// ([`super::StepController`]). Zero by default.
    pub fn set_feedforward(&mut self, w: &[f64]) {
        for (f, x) in self.feedforward.iter_mut().zip(w) {
            *f = if x.is_finite() { *x } else { 0.0 };
        }
    }

    /// The desired base wrench of the last tick (base coordinates).
    pub fn desired_wrench(&self) -> &[f64] {
        &self.wdes[..self.model.base.nv()]
    }
}

impl Controller for CfcController<'_> {
    fn name(&self) -> &'static str {
        "cfc"
    }

    fn step(&mut self, state: &State, cmd: &mut Command) {
        let m = self.model;
        cmd.fit(m.nq());
        if !state.is_valid(m.nq(), m.nv()) {
            // Not acted on: the last command holds.
            cmd.degraded = true;
            self.degraded_ticks += 1;
            clip(&self.last, &self.tmax, &mut cmd.tau);
            cmd.demand.copy_from_slice(&cmd.tau);
            return;
        }
        let (mut des, mut vdes) = self.trajectory.sample(state.time);
        if let Some((a, b, t0, t1)) = self.offset {
            let (s, ds) = if t1 > t0 {
                let u = ((state.time - t0) / (t1 - t0)).clamp(0.0, 1.0);
                (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / (t1 - t0))
            } else {
                (1.0, 0.0)
            };
            des.translation.vector += a + (b - a) * s;
            for k in 0..3 {
                vdes[k] += (b[k] - a[k]) * ds;
            }
        }
        cmd.desired = des;
        cmd.degraded = false;
        if crate::kinematics::update_kinematics(
            m,
            &mut self.data,
            &state.base,
            &state.q,
            &self.gravity,
        )
        .is_err()
        {
            cmd.degraded = true;
            clip(&self.last, &self.tmax, &mut cmd.tau);
            cmd.demand.copy_from_slice(&cmd.tau);
            return;
        }
        // Chassis PD → desired net wrench (force, moment about the base origin; world).
        let ep = des.translation.vector - state.base.translation.vector;
        let er = (des.rotation * state.base.rotation.inverse()).scaled_axis();
        let v = &state.v;
        let mut w6 = [0.0; 6];
        for k in 0..3 {
            let (vl, wl) = match m.base {
                Base::Floating => (v[k], v[3 + k]),
                _ => (0.0, 0.0),
            };
            w6[k] = self.gains.kp[k] * ep[k] + self.gains.kd[k] * (vdes[k] - vl);
            w6[3 + k] = self.gains.kp[3 + k] * er[k] + self.gains.kd[3 + k] * (vdes[3 + k] - wl);
        }
        self.wdes = m.base.wrench_to_rows(&w6);
        for (w, f) in self.wdes.iter_mut().zip(&self.feedforward) {
            *w += f;
        }
        if let Base::Planar { .. } = m.base {
            // Replace the floating-base damping (zero above) with the planar one, on the
            // planar velocity coordinates directly.
            self.wdes[0] -= self.gains.kd[0] * v[0];
            self.wdes[1] -= self.gains.kd[1] * v[1];
            self.wdes[2] -= self.gains.kd[5] * v[2];
        }
        let nb = m.base.nv();
        let solved = |p: &mut ForceProgram, data: &Data, w: &[f64]| {
            matches!(p.resolve(data, w), Ok(Status::Solved { .. }))
        };
        let mut ok = solved(&mut self.program, &self.data, &self.wdes[..nb]);
        self.last_solved = Solved::Main;
        if ok {
            self.program.joint_torques(&self.data, &mut cmd.demand);
        } else if let Some(r) = &mut self.relaxed {
            // The least normal forces cannot all be had: the paper's program.
            ok = solved(r, &self.data, &self.wdes[..nb]);
            if ok {
                self.last_solved = Solved::Relaxed;
                r.joint_torques(&self.data, &mut cmd.demand);
            }
        }
        if !ok {
            self.last_solved = Solved::Fallback;
            cmd.degraded = true;
            self.degraded_ticks += 1;
            let ok2 = matches!(
                self.fallback.resolve(&self.data, &self.wdes[..nb]),
                Ok(Status::Solved { .. })
            );
            if ok2 {
                self.fallback.joint_torques(&self.data, &mut cmd.demand);
            } else {
                cmd.demand.copy_from_slice(&self.last);
            }
        }
        clip(&cmd.demand, &self.tmax, &mut cmd.tau);
        self.last.copy_from_slice(&cmd.tau);
    }
}
