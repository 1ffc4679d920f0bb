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

/// The joint-angle controller of one stance and trajectory.
#[derive(Debug)]
pub struct JointController {
    table: Vec<Vec<f64>>,
    rate: f64,
    gains: JointGains,
    tmax: Vec<Option<f64>>,
    off: usize,
    trajectory: Trajectory,
    hold: Vec<f64>,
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
        // The torques that hold the initial stance (J1 program; min-max if that fails).
        let data = stance.kinematics(model, holds)?;
        let settings = crate::statics::ProgramSettings {
            torque_limit,
            ..Default::default()
        };
        let mut hold = vec![0.0; model.nq()];
        // Planned with the same friction margin as CFC, so the initial forces are not on the
        // cones' edges.
        let planned = holds.with_friction_scaled(gains.friction_margin);
        for variant in [
            crate::statics::Variant::Torque { centering: 0.01 },
            crate::statics::Variant::MinMaxTorqueRatio,
        ] {
            let mut p = crate::statics::ForceProgram::build(
                model,
                &planned,
                &stance.contacts,
                variant,
                &settings,
                &data,
            )?;
            if matches!(p.solve_robust(), crate::solve::Status::Solved { .. }) {
                p.joint_torques(&data, &mut hold);
                break;
            }
        }
        Ok(JointController {
            table,
            rate,
            gains,
            tmax,
            off: model.joint_offset(),
            trajectory,
            hold,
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
        let nq = self.hold.len();
        cmd.fit(nq);
        if !state.is_valid(nq, self.off + nq) {
            // Not acted on: the torques that hold the initial stance.
            cmd.degraded = true;
            clip(&self.hold, &self.tmax, &mut cmd.tau);
            cmd.demand.copy_from_slice(&cmd.tau);
            return;
        }
        let k = (state.time * self.rate).round().max(0.0) as usize;
        let (des, _) = self.trajectory.sample(state.time);
        cmd.desired = des;
        cmd.degraded = false;
        let q0 = self.planned(k);
        let q1 = self.planned(k.saturating_add(1));
        for i in 0..cmd.tau.len() {
            let qd_des = (q1[i] - q0[i]) * self.rate;
            cmd.demand[i] = self.hold[i]
                + self.gains.kp * (q0[i] - state.q[i])
                + self.gains.kd * (qd_des - state.v[self.off + i]);
        }
        clip(&cmd.demand, &self.tmax, &mut cmd.tau);
    }
}
