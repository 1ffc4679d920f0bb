//! The dynamic simulator: contact dynamics with slip ([`Physics`], allocation-free step),
//! the run loop of any [`Controller`](crate::control::Controller) with an [`Observer`]
//! ([`simulate`], [`Simulation`]), the figures of a run ([`Recorder`], [`SimResult`]),
//! scenarios from YAML (data only: robot, holds, stance, trajectory, disturbances, gains) and
//! the named controllers built from them.

mod controllers;
mod metrics;
mod physics;
mod run;
mod scenario;
mod soft;
mod trials;

pub use controllers::{
    cfc_controller, controller, joint_controller, simulate_named, ControllerKind, Progress,
};
pub use metrics::{
    progress, LimitViolation, MissedRecord, Penetration, Recorder, SimResult, SlipDuring,
    SlipRecord, Tick, LIMIT_TOLERANCE, PENETRATION,
};
pub use physics::{ContactMode, Event, Physics, SimContact, OBSTACLE_CATCH, RETOUCH};
pub use run::{simulate, NoObserver, Observer, RunEnd, Simulation, TickView};
pub use scenario::{
    Disturbances, Push, PushDist, Scenario, TrialSpec, MAX_DURATION, MAX_RATE, MAX_STEPS,
};
pub use soft::{LinkContact, LinkContacts, STIFFNESS as SOFT_STIFFNESS};
pub use trials::{
    run_trials, shard, succeeded, wilson, ControllerStats, TrialResult, TrialSummary,
};
