//! Joint-angle control, the paper's baseline (its Fig. 3): the planned chassis path turned
//! into joint angles by inverse kinematics onto the holds the controller believes in
//! (computed at set-up, one set per tick), tracked by per-joint PD around the static torques
//! that hold the initial stance (a servo whose integrator has settled before the move
//! starts: without it the robot would drop before the loops react); the motors clip the
//! torques at their limits.

use super::{clip, Command, Controller, State, Trajectory};
use crate::error::Result;
use crate::holds::HoldSet;
use crate::model::Model;
use crate::stance::{IkSettings, Stance};

/// The joint angles that keep `stance`'s contacts on their holds along the planned
/// `trajectory`, at each of `times` (inverse kinematics warm-started from one time to the
/// next, starting from the stance's angles).
///
/// # Errors
/// The time at which a hold goes out of reach, with the error.
pub fn plan_joint_path(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    trajectory: &Trajectory,
    times: &[f64],
) -> std::result::Result<Vec<Vec<f64>>, Box<(f64, crate::error::Error)>> {
    let contacts = stance.contact_names(model, holds);
    let ik = IkSettings {
        restarts: 4,
        contact_tolerance: 1e-3,
        ..Default::default()
    };
    let mut q = stance.q.clone();
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        let (pose, _) = trajectory.sample(t);
        let s = Stance::builder(model, holds)
            .name(&stance.name)
            .base(pose)
            .contacts(contacts.iter().cloned())
            .ik(ik.clone())
            .warm_start(&q)
            .build()
            .map_err(|e| Box::new((t, e)))?;
        q = s.q;
        out.push(q.clone());
    }
    Ok(out)
}

/// Per-joint PD gains.
#[derive(Clone, Debug, PartialEq)]
pub struct JointGains {
    /// Proportional gain (N·m/rad).
    pub kp: f64,
    /// Derivative gain (N·m·s/rad).
    pub kd: f64,
    /// Friction margin of the holding torques' plan (default 0.8, as CFC's).
    pub friction_margin: f64,
}

impl Default for JointGains {
    fn default() -> Self {
        JointGains {
            kp: 60.0,
            kd: 1.5,
            friction_margin: 0.8,
        }
    }
}

/// The joint-angle controller of one stance and trajectory, or of a climb's plan.
#[derive(Debug)]
pub struct JointController {
    table: Vec<Vec<f64>>,
    rate: f64,
    gains: JointGains,
    tmax: Vec<Option<f64>>,
    off: usize,
    trajectory: Trajectory,
    /// The static torques fed forward from each tick on (the first from tick 0: those that
    /// hold the initial stance, also commanded on a state it cannot act on).
    feedforward: Vec<(usize, Vec<f64>)>,
}

/// The torques that hold `contacts` at (`base`, `q`) on `holds` with every μ times
/// `friction_margin` (the J1 program; the min-max one when that fails; zero when neither
/// solves).
fn static_torques(
    model: &Model,
    holds: &HoldSet,
    contacts: &[crate::contact::Contact],
    base: &crate::math::Iso3,
    q: &[f64],
    friction_margin: f64,
    torque_limit: Option<f64>,
) -> Result<Vec<f64>> {
    let data = Stance::at("", contacts, base, q).kinematics(model, holds)?;
    let settings = crate::statics::ProgramSettings {
        torque_limit,
        ..Default::default()
    };
    let mut hold = vec![0.0; model.nq()];
    // Planned with the same friction margin as CFC, so the forces are not on the cones' edges.
    let planned = holds.with_friction_scaled(friction_margin);
    for variant in [
        crate::statics::Variant::Torque { centering: 0.01 },
        crate::statics::Variant::MinMaxTorqueRatio,
    ] {
        let mut p = crate::statics::ForceProgram::build(
            model, &planned, contacts, variant, &settings, &data,
        )?;
        if matches!(p.solve_robust(), crate::solve::Status::Solved { .. }) {
            p.joint_torques(&data, &mut hold);
            break;
        }
    }
    Ok(hold)
}

impl JointController {
    /// Plans the joint angles of `stance` along `trajectory` for `duration` seconds at
    /// `rate` Hz (inverse kinematics warm-started tick to tick).
    ///
    /// # Errors
    /// [`crate::Error::Unreachable`] when the planned chassis path takes a hold out of reach.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &Model,
        holds: &HoldSet,
        stance: &Stance,
        trajectory: Trajectory,
        duration: f64,
        rate: f64,
        gains: JointGains,
        torque_limit: Option<f64>,
    ) -> Result<JointController> {
        let ticks = duration * rate;
        if !(ticks.is_finite() && (0.0..=1e7).contains(&ticks) && rate > 0.0) {
            return Err(crate::error::Error::invalid(
                "joint plan",
                format!("{duration} s at {rate} Hz: the plan must be finite, at most 1e7 ticks"),
            ));
        }
        let n = ticks.ceil() as usize + 2;
        let times: Vec<f64> = (0..n).map(|k| k as f64 / rate).collect();
        let table = plan_joint_path(model, holds, stance, &trajectory, &times).map_err(|b| b.1)?;
        let tmax = model.torque_limits(torque_limit);
        // The torques that hold the initial stance.
        let hold = static_torques(
            model,
            holds,
            &stance.contacts,
            &stance.base,
            &stance.q,
            gains.friction_margin,
            torque_limit,
        )?;
        Ok(JointController {
            table,
            rate,
            gains,
            tmax,
            off: model.joint_offset(),
            trajectory,
            feedforward: vec![(0, hold)],
        })
    }

    /// The joint-angle controller of a climb's `plan` (steps in `windows`, their phases'
    /// `timing`) at `rate` Hz: the joints led through each shift's samples as the chassis
    /// moves (smoothstep in time) and through each limb's path during its swing, as the plan
    /// has them; fed forward the static torques of the stance before each step from its
    /// start, of the supporting limbs from its swing, of the stance after it from the swing's
    /// end. No force control: the limb is lifted where the plan put it and set down where
    /// the plan believes its hold is.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for windows that do not match the plan or a run longer
    /// than 1e7 ticks; errors of the force programs.
    #[allow(clippy::too_many_arguments)]
    pub fn for_climb(
        model: &Model,
        holds: &HoldSet,
        plan: &crate::plan::ClimbPlan,
        windows: &[super::StepWindow],
        timing: &super::StepTiming,
        duration: f64,
        rate: f64,
        gains: JointGains,
        torque_limit: Option<f64>,
    ) -> Result<JointController> {
        let ticks = duration * rate;
        if !(ticks.is_finite() && (0.0..=1e7).contains(&ticks) && rate > 0.0)
            || windows.len() != plan.steps.len()
            || plan.steps.is_empty()
        {
            return Err(crate::error::Error::invalid(
                "joint plan",
                format!(
                    "{duration} s at {rate} Hz, {} steps and {} windows: at most 1e7 ticks, a window per step",
                    plan.steps.len(),
                    windows.len()
                ),
            ));
        }
        let smooth = |u: f64| {
            let u = u.clamp(0.0, 1.0);
            u * u * (3.0 - 2.0 * u)
        };
        let along = |rows: &[Vec<f64>], u: f64| -> Vec<f64> {
            let s = smooth(u) * (rows.len() - 1) as f64;
            let k = (s.floor() as usize).min(rows.len().saturating_sub(2));
            let f = s - k as f64;
            match rows.get(k + 1) {
                Some(next) => rows[k]
                    .iter()
                    .zip(next)
                    .map(|(a, b)| a + (b - a) * f)
                    .collect(),
                None => rows[k].clone(),
            }
        };
        let n = ticks.ceil() as usize + 2;
        let mut table = Vec::with_capacity(n);
        for i in 0..n {
            let t = i as f64 / rate;
            let k = windows
                .iter()
                .position(|w| t < w.end)
                .unwrap_or(windows.len() - 1);
            let (w, s) = (&windows[k], &plan.steps[k]);
            let shift: Vec<Vec<f64>> = s.shift.iter().map(|x| x.q.clone()).collect();
            let swing_start = w.step + timing.unload;
            table.push(if t < w.step {
                along(&shift, (t - w.shift) / (w.step - w.shift).max(1e-9))
            } else if t < swing_start {
                s.limb_move.q[0].clone()
            } else {
                along(&s.limb_move.q, (t - swing_start) / w.swing)
            });
        }
        let tmax = model.torque_limits(torque_limit);
        let fm = gains.friction_margin;
        let mut feedforward = Vec::with_capacity(3 * plan.steps.len());
        for (s, w) in plan.steps.iter().zip(windows) {
            let q = &s.limb_move.q;
            let mid = &q[q.len() / 2];
            let end = q.last().expect("moves have two samples at least");
            let tick = |t: f64| (t * rate).round() as usize;
            let shift0 = &s.shift[0];
            feedforward.push((
                tick(w.shift),
                static_torques(
                    model,
                    holds,
                    &s.contacts,
                    &shift0.base,
                    &shift0.q,
                    fm,
                    torque_limit,
                )?,
            ));
            feedforward.push((
                tick(w.step + timing.unload),
                static_torques(
                    model,
                    holds,
                    &s.supporting(),
                    &s.base,
                    mid,
                    fm,
                    torque_limit,
                )?,
            ));
            feedforward.push((
                tick(w.step + timing.unload + w.swing),
                static_torques(
                    model,
                    holds,
                    &s.contacts_after(),
                    &s.base,
                    end,
                    fm,
                    torque_limit,
                )?,
            ));
        }
        Ok(JointController {
            table,
            rate,
            gains,
            tmax,
            off: model.joint_offset(),
            trajectory: super::climb_trajectory(plan, windows),
            feedforward,
        })
    }

    /// The planned joint angles at tick `k`.
    pub fn planned(&self, k: usize) -> &[f64] {
        &self.table[k.min(self.table.len() - 1)]
    }
}

impl Controller for JointController {
    fn name(&self) -> &'static str {
        "joint"
    }

    fn step(&mut self, state: &State, cmd: &mut Command) {
        let nq = self.tmax.len();
        cmd.fit(nq);
        if !state.is_valid(nq, self.off + nq) {
            // Not acted on: the torques that hold the initial stance.
            cmd.degraded = true;
            clip(&self.feedforward[0].1, &self.tmax, &mut cmd.tau);
            cmd.demand.copy_from_slice(&cmd.tau);
            return;
        }
        let k = (state.time * self.rate).round().max(0.0) as usize;
        let (des, _) = self.trajectory.sample(state.time);
        cmd.desired = des;
        cmd.degraded = false;
        let q0 = self.planned(k);
        let q1 = self.planned(k.saturating_add(1));
        // The static torques of the segment this tick is in.
        let seg = self
            .feedforward
            .partition_point(|(start, _)| *start <= k)
            .max(1)
            - 1;
        let ff = &self.feedforward[seg].1;
        for i in 0..cmd.tau.len() {
            let qd_des = (q1[i] - q0[i]) * self.rate;
            cmd.demand[i] = ff[i]
                + self.gains.kp * (q0[i] - state.q[i])
                + self.gains.kd * (qd_des - state.v[self.off + i]);
        }
        clip(&cmd.demand, &self.tmax, &mut cmd.tau);
    }
}
