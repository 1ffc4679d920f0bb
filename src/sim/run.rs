//! The run loop: the controller at its own rate over the faster physics step, sensor noise
//! and pushes applied, and the summary figures of a run.

use super::physics::{ContactMode, Event, Physics};
use super::scenario::Scenario;
use crate::control::{CfcController, Command, Controller, JointController, State};
use crate::error::Result;
use crate::math::Vec3;
use crate::statics::ProgramSettings;

/// Which controller to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// Cartesian Force Convex control.
    Cfc,
    /// Joint-angle control.
    Joint,
}

impl ControllerKind {
    /// `cfc` or `joint`.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::Cfc => "cfc",
            ControllerKind::Joint => "joint",
        }
    }
}

/// A slip.
#[derive(Clone, Debug, PartialEq)]
pub struct SlipRecord {
    /// Time (s).
    pub time: f64,
    /// End-effector link.
    pub link: String,
    /// Hold id.
    pub hold: String,
    /// Angle of the force from the hold normal when it left the cone (rad).
    pub angle: f64,
}

/// One controller tick of the time series.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    /// Time (s).
    pub time: f64,
    /// Chassis position (world, m).
    pub position: Vec3,
    /// Desired chassis position (world, m).
    pub desired: Vec3,
    /// Position tracking error (m).
    pub error: f64,
    /// Applied torques (after the motors' clipping).
    pub tau: Vec<f64>,
    /// Torques the controller asked for.
    pub demand: Vec<f64>,
    /// Friction usage per contact `|f_t|/(μ(f_n + a))` against the true cone (NaN when free).
    pub friction_usage: Vec<f64>,
    /// Contact modes (`stick`, `slide`, `free`).
    pub modes: Vec<&'static str>,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    /// Controller.
    pub controller: ControllerKind,
    /// Ran to the end without falling or diverging, and reached 95% of the plan.
    pub completed: bool,
    /// The robot fell (lost its holds or left the plan by more than 0.2 m).
    pub fell: bool,
    /// Simulated time (s).
    pub duration: f64,
    /// Fraction of the planned path reached.
    pub progress: f64,
    /// Largest chassis position error (m).
    pub max_tracking_error: f64,
    /// RMS chassis position error (m).
    pub rms_tracking_error: f64,
    /// max |τ applied| / τmax.
    pub peak_torque_ratio: f64,
    /// max |τ asked| / τmax (before the motors clip it).
    pub peak_demand_ratio: f64,
    /// Slips.
    pub slips: Vec<SlipRecord>,
    /// Why the run stopped early, if it did (divergence).
    pub stopped: Option<String>,
    /// Controller ticks that degraded (CFC: desired wrench out of reach).
    pub degraded_ticks: usize,
    /// Controller ticks.
    pub ticks: Vec<Tick>,
    /// Joint names (columns of `tau`).
    pub joints: Vec<String>,
    /// Contacts `(link, hold)` (columns of `friction_usage`).
    pub contacts: Vec<(String, String)>,
    /// Torque limits per joint.
    pub limits: Vec<Option<f64>>,
}

/// Small deterministic Gaussian noise (xorshift + Box–Muller).
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Runs `scenario` with `kind`; `progress` is called with the fraction done.
///
/// # Errors
/// Set-up errors (an unreachable plan for joint control). A diverging simulation is not an
/// error: it stops and says so in [`SimResult::stopped`].
pub fn simulate(
    sc: &Scenario,
    kind: ControllerKind,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult> {
    let m = &sc.model;
    let settings = ProgramSettings {
        torque_limit: sc.torque_limit,
        ..Default::default()
    };
    let tmax: Vec<Option<f64>> = m
        .coordinates
        .iter()
        .map(|j| sc.torque_limit.or(m.joints[j.idx()].effort))
        .collect();
    let mut controller: Box<dyn Controller> = match kind {
        ControllerKind::Cfc => Box::new(CfcController::new(
            m,
            &sc.holds,
            &sc.stance.contacts,
            sc.trajectory.clone(),
            sc.cfc.clone(),
            &settings,
        )?),
        ControllerKind::Joint => Box::new(JointController::new(
            m,
            &sc.holds,
            &sc.stance,
            sc.trajectory.clone(),
            sc.duration,
            sc.controller_rate,
            sc.joint.clone(),
            sc.torque_limit,
        )?),
    };
    let contacts: Vec<(usize, crate::holds::Hold, usize)> = sc
        .true_stance
        .contacts
        .iter()
        .map(|c| (c.end_effector, sc.true_holds.holds[c.hold].clone(), c.hold))
        .collect();
    let mut phys = Physics::new(
        m,
        sc.true_stance.base,
        sc.true_stance.q.clone(),
        sc.true_holds.gravity,
        contacts,
        tmax.clone(),
    )?;
    let dt = 1.0 / sc.physics_rate;
    let per_tick = (sc.physics_rate / sc.controller_rate).round().max(1.0) as usize;
    let steps = (sc.duration * sc.physics_rate).round() as usize;
    let mut cmd = Command::new(m.nq());
    let mut state = State {
        time: 0.0,
        base: phys.base,
        q: phys.q.clone(),
        v: phys.v.clone(),
    };
    let mut noise = Noise(sc.disturbances.noise_seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut res = SimResult {
        controller: kind,
        completed: false,
        fell: false,
        duration: 0.0,
        progress: 0.0,
        max_tracking_error: 0.0,
        rms_tracking_error: 0.0,
        peak_torque_ratio: 0.0,
        peak_demand_ratio: 0.0,
        slips: Vec::new(),
        stopped: None,
        degraded_ticks: 0,
        ticks: Vec::new(),
        joints: m
            .coordinates
            .iter()
            .map(|j| m.joints[j.idx()].name.clone())
            .collect(),
        contacts: sc.true_stance.contact_names(m, &sc.holds),
        limits: tmax.clone(),
    };
    let mut sq = 0.0;
    let mut nticks = 0usize;
    let mut last_slip: Vec<Option<f64>> = vec![None; res.contacts.len()];
    let (qn, bn) = sc.disturbances.sensor_noise;
    for step in 0..steps {
        if step % per_tick == 0 {
            state.time = phys.time;
            state.base = phys.base;
            for i in 0..m.nq() {
                state.q[i] = phys.q[i] + if qn > 0.0 { qn * noise.gauss() } else { 0.0 };
            }
            if bn > 0.0 {
                state.base.translation.vector +=
                    Vec3::new(noise.gauss(), noise.gauss(), noise.gauss()) * bn;
            }
            state.v.copy_from_slice(&phys.v);
            controller.step(&state, &mut cmd);
            if cmd.degraded {
                res.degraded_ticks += 1;
            }
            let err = (cmd.desired.translation.vector - phys.base.translation.vector).norm();
            res.max_tracking_error = res.max_tracking_error.max(err);
            sq += err * err;
            nticks += 1;
            for (j, l) in tmax.iter().enumerate() {
                if let Some(l) = l {
                    if *l > 0.0 {
                        res.peak_torque_ratio = res.peak_torque_ratio.max(cmd.tau[j].abs() / l);
                        res.peak_demand_ratio = res.peak_demand_ratio.max(cmd.demand[j].abs() / l);
                    }
                }
            }
            let usage: Vec<f64> = phys
                .contacts
                .iter()
                .map(|c| {
                    if c.mode == ContactMode::Free {
                        return f64::NAN;
                    }
                    let fnrm = c.force.dot(&c.hold.normal);
                    let ft = (c.force - c.hold.normal * fnrm).norm();
                    let den = c.hold.friction.unwrap_or(0.0) * (fnrm + c.hold.max_pull_force);
                    if den > 0.0 {
                        ft / den
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            res.ticks.push(Tick {
                time: phys.time,
                position: phys.base.translation.vector,
                desired: cmd.desired.translation.vector,
                error: err,
                tau: cmd.tau.clone(),
                demand: cmd.demand.clone(),
                friction_usage: usage,
                modes: phys
                    .contacts
                    .iter()
                    .map(|c| match c.mode {
                        ContactMode::Stick => "stick",
                        ContactMode::Slide { .. } => "slide",
                        ContactMode::Free => "free",
                    })
                    .collect(),
            });
            progress(step as f64 / steps as f64);
            if err > 0.2 || phys.contacts.iter().all(|c| c.mode == ContactMode::Free) {
                res.fell = true;
                break;
            }
        }
        phys.base_wrench = [0.0; 6];
        if let Some(p) = &sc.disturbances.push {
            if phys.time >= p.time && phys.time < p.time + p.duration {
                phys.base_wrench = [p.force.x, p.force.y, p.force.z, 0.0, 0.0, 0.0];
            }
        }
        match phys.step(&cmd.tau, dt) {
            Ok(events) => {
                for e in events {
                    if let Event::Slip { contact, angle } = e {
                        // One record per slip episode: re-slips of the same contact within
                        // 50 ms of its last are the same episode.
                        if last_slip[contact]
                            .map(|t| phys.time - t < 0.05)
                            .unwrap_or(false)
                        {
                            last_slip[contact] = Some(phys.time);
                            continue;
                        }
                        last_slip[contact] = Some(phys.time);
                        res.slips.push(SlipRecord {
                            time: phys.time,
                            link: res.contacts[contact].0.clone(),
                            hold: res.contacts[contact].1.clone(),
                            angle,
                        });
                    }
                }
            }
            Err(e) => {
                res.stopped = Some(e.to_string());
                break;
            }
        }
    }
    res.duration = phys.time;
    res.rms_tracking_error = if nticks > 0 {
        (sq / nticks as f64).sqrt()
    } else {
        0.0
    };
    // Progress along the planned path: arc length to the plan point nearest the final
    // chassis position, over the whole plan's arc length.
    let n = 400;
    let pts: Vec<Vec3> = (0..=n)
        .map(|k| {
            sc.trajectory
                .sample(sc.duration * k as f64 / n as f64)
                .0
                .translation
                .vector
        })
        .collect();
    let mut arc = vec![0.0; n + 1];
    for k in 1..=n {
        arc[k] = arc[k - 1] + (pts[k] - pts[k - 1]).norm();
    }
    let fin = phys.base.translation.vector;
    let (kbest, _) = pts
        .iter()
        .enumerate()
        .fold((0, f64::INFINITY), |b, (k, p)| {
            let d = (p - fin).norm();
            if d < b.1 {
                (k, d)
            } else {
                b
            }
        });
    res.progress = if arc[n] > 1e-9 {
        arc[kbest] / arc[n]
    } else {
        1.0
    };
    if res.stopped.is_some() && !res.fell {
        res.fell = phys.contacts.iter().all(|c| c.mode == ContactMode::Free);
    }
    res.completed = !res.fell && res.stopped.is_none() && res.progress >= 0.95;
    progress(1.0);
    Ok(res)
}
