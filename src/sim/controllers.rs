//! The named controllers of a scenario: CFC and the joint-angle baseline, built from the
//! scenario's data (believed holds, stance, trajectory, gains, torque limit) as `climb sim`
//! runs them.

use super::metrics::SimResult;
use super::run::{simulate, Observer, TickView};
use super::scenario::Scenario;
use crate::control::{CfcController, Controller, JointController};
use crate::error::Result;
use crate::statics::ProgramSettings;

/// Which named controller to run.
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

/// The scenario's CFC controller, planning on the holds it believes in.
///
/// # Errors
/// As [`CfcController::new`].
pub fn cfc_controller(sc: &Scenario) -> Result<CfcController<'_>> {
    let settings = ProgramSettings {
        torque_limit: sc.torque_limit,
        ..Default::default()
    };
    CfcController::new(
        &sc.model,
        &sc.holds,
        &sc.stance.contacts,
        sc.trajectory.clone(),
        sc.cfc.clone(),
        &settings,
    )
}

/// The scenario's joint-angle controller (its plan solved at set-up).
///
/// # Errors
/// As [`JointController::new`] (a planned chassis path that takes a hold out of reach).
pub fn joint_controller(sc: &Scenario) -> Result<JointController> {
    JointController::new(
        &sc.model,
        &sc.holds,
        &sc.stance,
        sc.trajectory.clone(),
        sc.duration,
        sc.controller_rate,
        sc.joint.clone(),
        sc.torque_limit,
    )
}

/// The named controller `kind` of `sc`: for a climb, CFC's [`ClimbController`](crate::control::ClimbController)
/// or the joint-angle controller of its plan ([`JointController::for_climb`]).
///
/// # Errors
/// As [`cfc_controller`] and [`joint_controller`].
pub fn controller(sc: &Scenario, kind: ControllerKind) -> Result<Box<dyn Controller + '_>> {
    if let Some(climb) = &sc.climb {
        let settings = ProgramSettings {
            torque_limit: sc.torque_limit,
            ..Default::default()
        };
        return Ok(match kind {
            ControllerKind::Cfc => {
                let c = crate::control::ClimbController::new(
                    &sc.model,
                    &sc.holds,
                    &climb.plan,
                    &climb.windows,
                    sc.cfc.clone(),
                    &settings,
                    &climb.timing,
                )?;
                Box::new(if climb.adapt_chassis {
                    c
                } else {
                    c.without_adaptation()
                })
            }
            ControllerKind::Joint => Box::new(JointController::for_climb(
                &sc.model,
                &sc.holds,
                &climb.plan,
                &climb.windows,
                &climb.timing,
                sc.duration,
                sc.controller_rate,
                sc.joint.clone(),
                sc.torque_limit,
            )?),
        });
    }
    Ok(match kind {
        ControllerKind::Cfc => Box::new(cfc_controller(sc)?),
        ControllerKind::Joint => Box::new(joint_controller(sc)?),
    })
}

/// An observer that reports the fraction done to a closure (a progress bar).
pub struct Progress<F: FnMut(f64)>(pub F);

impl<F: FnMut(f64)> Observer for Progress<F> {
    fn tick(&mut self, t: &TickView<'_, '_>) {
        (self.0)(t.fraction);
    }
}

/// Runs `sc` with its named controller `kind`; `progress` is called with the fraction done
/// at every tick and with 1 at the end.
///
/// # Errors
/// Set-up errors (an unreachable plan for joint control).
pub fn simulate_named(
    sc: &Scenario,
    kind: ControllerKind,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult> {
    let mut c = controller(sc, kind)?;
    let r = simulate(sc, c.as_mut(), &mut Progress(&mut *progress))?;
    progress(1.0);
    Ok(r)
}
