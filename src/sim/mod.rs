//! The dynamic simulator: scenarios from YAML, contact dynamics with slip, and the run loop
//! that steps a controller at its own rate over a faster physics step.

mod physics;
mod run;
mod scenario;

pub use physics::{ContactMode, Event, Physics, SimContact};
pub use run::{simulate, ControllerKind, SimResult, SlipRecord, Tick};
pub use scenario::{Disturbances, Push, Scenario};
