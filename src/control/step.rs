//! One climbing step under CFC (#14): a limb unloaded, moved to a new hold and loaded there
//! while CFC holds the chassis on the others. Phases on the step's clock: **unload** (the
//! limb's normal-force bound ramped from its load to 0), **swing** (the limb's joints led
//! along its [`LimbMove`] by a PD about the force program's own torques, the limb carrying
//! no force) until its contact point is measured on the new hold, **load** (its bound there
//! ramped from 0 to the load it had), and **hold**. The limb is on its hold when its contact
//! point is measured there, or when, near the swing's end, it stops short behind its moving
//! target (at a fifth of its speed or less, 3 mm behind a target moving at 2 mm/s or more: a
//! hold nearer than believed stops it). A limb that has not reached its hold a
//! while after the swing's end, or that sinks through where the hold should be when it is
//! pressed on it (it reached the planned point and felt nothing), has **missed** it, and the
//! chassis stays on the others. The
//! force programs of both stances are built at set-up; a tick allocates nothing.

use super::{CfcController, CfcGains, Command, Controller, State, Trajectory};
use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::model::Model;
use crate::plan::LimbMove;
use crate::statics::ProgramSettings;

/// How far behind its target a stopped contact point must be to count as stopped by a hold
/// nearer than believed (m).
pub const STOPPED_LAG: f64 = 0.003;

/// How fast the target must move for a contact point at a fifth of its speed or less to
/// count as stopped (m/s).
pub const STOPPED_SPEED: f64 = 0.002;

/// Durations of a step's phases (s) and the swing's joint gains.
#[derive(Clone, Debug, PartialEq)]
pub struct StepTiming {
    /// Unloading the limb (default 0.3 s).
    pub unload: f64,
    /// Moving it (default 1.0 s).
    pub swing: f64,
    /// Loading it on the new hold (default 0.3 s).
    pub load: f64,
    /// Bandwidth of the swing's joint PD (rad/s; default 10): each of the limb's joints
    /// follows as a second-order system of this natural frequency, its gains scaled by its
    /// own inertia `M_jj` (so that light distal joints stay stable at the controller's rate).
    pub bandwidth: f64,
    /// Its damping ratio (default 1: critical).
    pub damping: f64,
    /// How long after the swing's end the limb may take to reach its hold before it has
    /// missed it (default 0.5 s).
    pub reach: f64,
    /// How near its hold the contact point must be measured to count as on it (m; default
    /// 0.002).
    pub touch: f64,
}

impl Default for StepTiming {
    fn default() -> Self {
        StepTiming {
            unload: 0.3,
            swing: 1.0,
            load: 0.3,
            bandwidth: 10.0,
            damping: 1.0,
            reach: 0.5,
            touch: 0.002,
        }
    }
}

/// Where a step is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepPhase {
    /// The limb's load handed to the others.
    Unload,
    /// The limb moving.
    Swing,
    /// The limb taking load on its new hold.
    Load,
    /// Done: the new stance held.
    Hold,
    /// The limb did not find its new hold (it did not get there a while after the swing's
    /// end, or, pressed on it, sank through where it should be): the chassis held on the
    /// others, the limb kept at the move's end.
    Missed,
}

/// A limb's step under CFC ([`step`](Controller::step) with the step's time from `start`).
pub struct StepController<'m> {
    model: &'m Model,
    before: CfcController<'m>,
    after: CfcController<'m>,
    /// The limb's index among the contacts (the same in both stances).
    index: usize,
    /// Torque limits per joint coordinate (the motors').
    tmax: Vec<Option<f64>>,
    limb_move: LimbMove,
    /// The limb's own joint coordinates (the ones the swing drives; no other contact's limb
    /// moves them).
    joints: Vec<usize>,
    timing: StepTiming,
    start: f64,
    /// The limb's normal force when the unloading starts (N).
    load: Option<f64>,
    /// When its contact point was first measured on the new hold (step time, s).
    touched: Option<f64>,
    /// Whether it sank through where its hold should be (then it has missed it).
    missed: bool,
    /// The contact point at the last tick, and that tick's time (for its speed).
    last_point: Option<(crate::math::Vec3, f64)>,
    /// The limb's offset from the move's first sample when the swing started.
    q_from: Vec<f64>,
    /// Whether the swing has started (its offset measured).
    swinging: bool,
    /// For measuring where the limb is.
    data: crate::data::Data,
    /// Its new hold (position, normal).
    hold: (crate::math::Vec3, crate::math::Vec3),
    phase: StepPhase,
}

impl std::fmt::Debug for StepController<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepController")
            .field("phase", &self.phase)
            .finish()
    }
}

impl<'m> StepController<'m> {
    /// The step of `limb_move` from the stance on `contacts`, the chassis held on
    /// `trajectory` throughout, starting at time `start` (s). `settings` are the force
    /// programs' (their normal-force rows are added here).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the move's limb is not on its `from` hold in `contacts`,
    /// the move has fewer than two samples or samples of the wrong length, or a duration or
    /// gain is not finite and positive; as [`CfcController::new`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'m Model,
        holds: &HoldSet,
        contacts: &[Contact],
        limb_move: LimbMove,
        trajectory: Trajectory,
        gains: CfcGains,
        settings: &ProgramSettings,
        timing: StepTiming,
        start: f64,
    ) -> Result<StepController<'m>> {
        let tm = &timing;
        let values = [
            tm.unload,
            tm.swing,
            tm.load,
            tm.bandwidth,
            tm.damping,
            tm.reach,
            tm.touch,
        ];
        if !values.iter().all(|v| v.is_finite() && *v > 0.0) || !start.is_finite() {
            return Err(Error::invalid(
                "step timing",
                format!("{timing:?} from {start} s (every one must be finite and > 0)"),
            ));
        }
        let i0 = contacts
            .iter()
            .position(|c| c.end_effector == limb_move.end_effector && c.hold == limb_move.from)
            .ok_or_else(|| {
                Error::invalid(
                    "step",
                    format!(
                        "{} is not on hold '{}' in the stance",
                        model.end_effector_name(limb_move.end_effector),
                        holds.get(limb_move.from).id
                    ),
                )
            })?;
        let mut next = contacts.to_vec();
        next[i0].hold = limb_move.to;
        let ps = ProgramSettings {
            normal_limits: true,
            ..settings.clone()
        };
        let before = CfcController::new(
            model,
            holds,
            contacts,
            trajectory.clone(),
            gains.clone(),
            &ps,
        )?;
        let mut after = CfcController::new(model, holds, &next, trajectory, gains, &ps)?;
        after.set_normal_limit(i0, Some(0.0))?;
        if limb_move.q.len() < 2 || limb_move.q.iter().any(|q| q.len() != model.nq()) {
            return Err(Error::invalid(
                "step limb move",
                format!(
                    "{} samples (at least 2 of {} joint coordinates each)",
                    limb_move.q.len(),
                    model.nq()
                ),
            ));
        }
        // The limb's own joints: those no other contact's limb moves.
        let mut others = vec![false; model.nq()];
        for c in contacts
            .iter()
            .filter(|c| c.end_effector != limb_move.end_effector)
        {
            let body = model.end_effectors()[c.end_effector.idx()].body;
            for (k, on) in model.chain_coordinates(body).into_iter().enumerate() {
                others[k] |= on;
            }
        }
        let body = model.end_effectors()[limb_move.end_effector.idx()].body;
        let joints = model
            .chain_coordinates(body)
            .into_iter()
            .enumerate()
            .filter_map(|(k, on)| (on && !others[k]).then_some(k))
            .collect();
        let hold = (
            holds.get(limb_move.to).position,
            holds.get(limb_move.to).normal,
        );
        let mut data = crate::data::Data::new(model);
        data.set_contact_normals([(limb_move.end_effector, holds.get(limb_move.to).normal)]);
        Ok(StepController {
            model,
            before,
            after,
            index: i0,
            tmax: model.torque_limits(settings.torque_limit),
            limb_move,
            joints,
            timing,
            start,
            load: None,
            touched: None,
            missed: false,
            last_point: None,
            q_from: vec![0.0; model.nq()],
            swinging: false,
            data,
            hold,
            phase: StepPhase::Unload,
        })
    }

    /// Where the step is (after the last tick).
    pub fn phase(&self) -> StepPhase {
        self.phase
    }

    /// The contact point the swing leads the limb through at `t` (s from the swing's start),
    /// as [`swing_target`](Self::swing_target) the joints.
    fn swing_point(&self, t: f64) -> crate::math::Vec3 {
        let p = &self.limb_move.points;
        let u = (t / self.timing.swing).clamp(0.0, 1.0);
        let s = u * u * (3.0 - 2.0 * u) * (p.len() - 1) as f64;
        let k = (s.floor() as usize).min(p.len() - 2);
        p[k] + (p[k + 1] - p[k]) * (s - k as f64)
    }

    /// The joint coordinates the swing leads the limb through at step time `t` (s from the
    /// swing's start): the move's samples at even spacing, blended by a smoothstep in time.
    fn swing_target(&self, t: f64, out_index: usize) -> f64 {
        let q = &self.limb_move.q;
        let u = (t / self.timing.swing).clamp(0.0, 1.0);
        let s = u * u * (3.0 - 2.0 * u) * (q.len() - 1) as f64;
        let k = (s.floor() as usize).min(q.len() - 2);
        let f = s - k as f64;
        q[k][out_index] + (q[k + 1][out_index] - q[k][out_index]) * f
    }
}

impl Controller for StepController<'_> {
    fn name(&self) -> &'static str {
        "cfc-step"
    }

    fn step(&mut self, state: &State, cmd: &mut Command) {
        if !state.is_valid(self.model.nq(), self.model.nv()) {
            // CFC's own handling of a state it cannot act on (the last good torques).
            self.before.step(state, cmd);
            return;
        }
        let t = state.time - self.start;
        let tm = &self.timing;
        let swing_end = tm.unload + tm.swing;
        // From the swing on: where the limb is, and its joints' inertias.
        let measured = t >= tm.unload
            && crate::kinematics::forward_kinematics(
                self.model,
                &mut self.data,
                &state.base,
                &state.q,
            )
            .is_ok();
        if measured {
            crate::kinematics::contact_positions(self.model, &mut self.data);
            crate::dynamics::mass_matrix(self.model, &mut self.data);
            // On its new hold? (Only once the swing has brought it there, not in passing.)
            let e = self.limb_move.end_effector.idx();
            let (at, _) = self.hold;
            let p = self.data.contact_positions[e];
            // Or stopped short of it by a hold that is nearer than believed: near the swing's
            // end, hardly moving while its target moves on, and behind it.
            let ts = t - tm.unload;
            let target = self.swing_point(ts);
            let target_speed = (target - self.swing_point(ts - 0.01)).norm() / 0.01;
            let speed = match self.last_point {
                Some((p0, t0)) if state.time > t0 => (p - p0).norm() / (state.time - t0),
                _ => f64::INFINITY,
            };
            self.last_point = Some((p, state.time));
            let stopped = ts >= 0.8 * tm.swing
                && target_speed > STOPPED_SPEED
                && speed < 0.2 * target_speed
                && (target - p).norm() > STOPPED_LAG;
            if self.touched.is_none()
                && ((t >= swing_end - 0.1 * tm.swing && (p - at).norm() <= tm.touch) || stopped)
            {
                self.touched = Some(t);
            }
            // Pressed on, it sinks through where the hold should be: nothing there.
            let (_, n) = self.hold;
            if self.touched.is_some() && n.dot(&(p - at)) < -2.0 * tm.touch {
                self.missed = true;
            }
        }
        self.phase = match self.touched {
            _ if self.missed => StepPhase::Missed,
            Some(t1) if t < t1 + tm.load => StepPhase::Load,
            Some(_) => StepPhase::Hold,
            None if t < tm.unload => StepPhase::Unload,
            None if t < swing_end + tm.reach => StepPhase::Swing,
            None => StepPhase::Missed,
        };
        let i = self.index;
        match self.phase {
            StepPhase::Unload | StepPhase::Swing | StepPhase::Missed => {
                let load = match self.load {
                    Some(f) => f,
                    None => {
                        // The load it carries now, as the program plans it.
                        self.before.step(state, cmd);
                        let f = self.before.planned_force(i).norm();
                        self.load = Some(f);
                        f
                    }
                };
                let share = (1.0 - t / tm.unload).clamp(0.0, 1.0);
                // A bound set on a contact it has is never an error.
                let _ = self.before.set_normal_limit(i, Some(load * share));
                self.before.step(state, cmd);
            }
            StepPhase::Load | StepPhase::Hold => {
                let load = self.load.unwrap_or(0.0);
                let t1 = self.touched.unwrap_or(swing_end);
                let share = ((t - t1) / tm.load).clamp(0.0, 1.0);
                let limit = if self.phase == StepPhase::Hold {
                    None
                } else {
                    Some(load.max(1.0) * share)
                };
                let _ = self.after.set_normal_limit(i, limit);
                self.after.step(state, cmd);
            }
        }
        // From the swing on, the limb's joints follow the move (its end after the swing): a PD
        // about the program's torques, which carry the limb's weight and, loading, press it on
        // its hold.
        if measured && self.phase != StepPhase::Unload {
            let off = self.model.joint_offset();
            let ts = t - tm.unload;
            // The swing's first tick: how far the limb is from the move's first sample (the
            // chassis is never exactly where the plan put it), an offset that fades out over
            // the swing, so that the limb leaves its hold from where it is instead of being
            // pushed along it to where the plan thought it was.
            if !self.swinging {
                for &j in &self.joints {
                    self.q_from[j] = state.q[j] - self.limb_move.q[0][j];
                }
                self.swinging = true;
            }
            let u = (ts / tm.swing).clamp(0.0, 1.0);
            let fade = 1.0 - u * u * (3.0 - 2.0 * u);
            let (w, z) = (tm.bandwidth, tm.damping);
            for &j in &self.joints {
                let target = self.swing_target(ts, j) + self.q_from[j] * fade;
                let inertia = self.data.mass_matrix[(off + j, off + j)];
                let pd = inertia * (w * w * (target - state.q[j]) - 2.0 * z * w * state.v[off + j]);
                let tau = cmd.tau[j] + pd;
                // Within the motors' limits, as every command.
                cmd.tau[j] = match self.tmax[j] {
                    Some(l) => tau.clamp(-l, l),
                    None => tau,
                };
                cmd.demand[j] = tau;
            }
        }
    }
}
