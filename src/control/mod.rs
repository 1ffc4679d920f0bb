//! Controllers of a climbing robot: Cartesian Force Convex control (the paper's CFC) and the
//! joint-angle baseline. A controller is set up once and then stepped at its rate with
//! `step(&mut self, &State, &mut Command)`: no allocation, no I/O, no panic, bounded time.

mod adapt;
mod cfc;
mod climb;
mod joint;
mod step;
mod trajectory;

pub use adapt::{
    Adaptation, ADAPT_ABOVE, ADAPT_EVALUATIONS, ADAPT_REACH, ADAPT_STEP, ADAPT_STEP_MIN,
    ADAPT_TARGET,
};
pub use cfc::{CfcController, CfcGains};
pub use climb::{
    climb_slack, climb_trajectory, schedule, Activity, ClimbController, ClimbPhase, MissedHold,
    StepWindow, HANG, SETTLE, STEP_SLACK,
};
pub use joint::{plan_joint_path, JointController, JointGains};
pub use step::{
    StepController, StepPhase, StepTiming, BREAK_DISTANCE, BREAK_FORCE, BREAK_LOAD, BREAK_TIME,
    BREAK_USAGE, DESCENT_DWELL, DESCENT_SLOWDOWN, PRESS_FORCE, RETRIES, RETRY_OFFSET, RETRY_SPEED,
    SEARCH_RAMP, STOPPED_LAG, STOPPED_SPEED, TOUCH_FORCE,
};
pub use trajectory::Trajectory;

use crate::math::Iso3;

/// What a controller measures at a tick.
#[derive(Clone, Debug)]
pub struct State {
    /// Time (s).
    pub time: f64,
    /// `world_from_base`.
    pub base: Iso3,
    /// Joint coordinates (rad or m).
    pub q: Vec<f64>,
    /// Velocity coordinates (conventions.md: base then joints).
    pub v: Vec<f64>,
    /// The sensed contact force on each end effector (world, N: what the holds push on the
    /// robot with), one per end effector in the model's order, or empty when the robot senses
    /// none. Only a climb's steps read it (their touch-down); the simulator fills it.
    pub forces: Vec<crate::math::Vec3>,
}

impl State {
    /// Whether the state is one a controller of a robot with `nq` joint and `nv` velocity
    /// coordinates can act on: the right sizes, every number finite.
    pub fn is_valid(&self, nq: usize, nv: usize) -> bool {
        let base = self.base.translation.vector.iter().all(|x| x.is_finite())
            && self.base.rotation.coords.iter().all(|x| x.is_finite());
        self.q.len() == nq
            && self.v.len() == nv
            && self.time.is_finite()
            && base
            && self.q.iter().chain(&self.v).all(|x| x.is_finite())
            && self.forces.iter().all(|f| f.iter().all(|x| x.is_finite()))
    }
}

/// What a controller commands.
#[derive(Clone, Debug)]
pub struct Command {
    /// Joint torques, within the limits (N·m or N, one per joint coordinate).
    pub tau: Vec<f64>,
    /// The torques the controller asked for before clipping to the limits.
    pub demand: Vec<f64>,
    /// The desired chassis pose at this tick.
    pub desired: Iso3,
    /// Whether the controller degraded (desired wrench out of reach, solver trouble).
    pub degraded: bool,
    /// Where on its own schedule the controller is, when that is not the clock (s): a climb
    /// that waited for a late step runs behind it. `None`: on the clock.
    pub schedule: Option<f64>,
    /// A climb's step whose chassis pose the controller adapted at this tick to the holds as
    /// its limbs found them ([`ClimbController`]), if one was.
    pub adapted: Option<Adaptation>,
    /// The step a climb stopped at this tick, its limb not on its new hold
    /// ([`ClimbController`]), if it did.
    pub missed: Option<MissedHold>,
    /// What a climb is doing at this tick: its step, the step's limb and phase
    /// ([`ClimbController`]; `None` for other controllers).
    pub activity: Option<Activity>,
}

impl Command {
    /// A zero command for `nq` joints.
    pub fn new(nq: usize) -> Command {
        Command {
            tau: vec![0.0; nq],
            demand: vec![0.0; nq],
            desired: Iso3::identity(),
            degraded: false,
            schedule: None,
            adapted: None,
            missed: None,
            activity: None,
        }
    }
}

impl Command {
    /// Makes the command's vectors `nq` long (allocates only when they were not).
    pub(crate) fn fit(&mut self, nq: usize) {
        self.tau.resize(nq, 0.0);
        self.demand.resize(nq, 0.0);
    }
}

/// A controller: stepped at its own rate by the simulator (or a robot).
///
/// A state that is not [valid](State::is_valid) (NaN from a failed sensor, the wrong size) is
/// never acted on: the controller commands safe torques (CFC: the last command it gave; joint
/// control: the torques that hold the initial stance), within the limits, and sets
/// `degraded`. Neither panics, whatever the state or command sizes.
pub trait Controller {
    /// Computes the command for `state` (no allocation after set-up).
    fn step(&mut self, state: &State, cmd: &mut Command);
    /// Short name (`cfc`, `joint`).
    fn name(&self) -> &'static str;
    /// Whether it has nothing more to do (a climb done, or stopped and held to its
    /// schedule's end): a simulation ends there. By default never.
    fn finished(&self) -> bool {
        false
    }
}

/// Clips `demand` into `tau` with the limits `tmax` (`None`: unlimited); NaN becomes 0.
pub(crate) fn clip(demand: &[f64], tmax: &[Option<f64>], tau: &mut [f64]) {
    for i in 0..tau.len().min(demand.len()).min(tmax.len()) {
        let d = if demand[i].is_finite() {
            demand[i]
        } else {
            0.0
        };
        tau[i] = match tmax[i] {
            Some(l) => d.clamp(-l, l),
            None => d,
        };
    }
}
