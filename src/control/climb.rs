//! A whole climb under CFC (#14): a plan's steps in turn, each a chassis shift on every limb
//! (CFC on the step's contacts, the chassis led along the planned shift) and then the step
//! itself ([`StepController`]: unload, swing, touch-down, load). Every controller is built at
//! set-up; a tick picks the one whose window it is in and allocates nothing. A step that is
//! still feeling for its hold when its window ends (its retries, [`super::step::RETRIES`])
//! holds the climb back: the next window starts when it has loaded its hold and settled, and
//! the rest of the climb runs that much behind its schedule (at most [`climb_slack`]). A step
//! that has missed its hold stops the climb there: its controller keeps the chassis on the
//! other limbs from then on, where it was (the clock it is handed stops, so the chassis is
//! not led on along the rest of the climb).
//!
//! At each shift's start, every limb on its hold, the step's chassis pose is **adapted to the
//! holds as the limbs found them** ([`super::adapt`]): where the plan's pose needs more than
//! [`ADAPT_ABOVE`](super::ADAPT_ABOVE) of the torque limits on the measured contact points,
//! the shift goes to a nearby pose where the step's stances hold, the step is held there and
//! its swing ends on its hold from there; the next shift starts from it. After the last step
//! the chassis goes back toward the plan's pose as far as the last stance holds
//! ([`RETURN`]). [`without_adaptation`](ClimbController::without_adaptation) keeps the plan's
//! poses.

use super::{
    Adaptation, CfcController, CfcGains, Command, Controller, State, StepController, StepPhase,
    StepTiming, Trajectory,
};
use crate::error::Result;
use crate::holds::HoldSet;
use crate::model::Model;
use crate::plan::ClimbPlan;
use crate::statics::ProgramSettings;

/// When a step of a climb happens (s from the climb's start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepWindow {
    /// The chassis shift starts.
    pub shift: f64,
    /// The step starts (the shift is done): its limb is unloaded from here.
    pub step: f64,
    /// The swing's duration (s).
    pub swing: f64,
    /// The step's window ends: its limb is on its new hold and loaded, or it missed.
    pub end: f64,
}

/// Settling time after a step's loading, before the next shift (s).
pub const SETTLE: f64 = 0.2;

/// How long the chassis takes back to the plan's pose after a climb's last step, when that
/// step's chassis was adapted to the holds as found and its stance holds there (s).
pub const RETURN: f64 = 0.5;

/// How far a climb may run behind its schedule, per step (s): the time its steps' retries
/// may take beyond their windows, on average ([`climb_slack`]). (All four retries of a step
/// on the bundled wall take about 30 s.)
pub const STEP_SLACK: f64 = 10.0;

/// How far a climb of `steps` steps may run behind its schedule (s): [`STEP_SLACK`] a step,
/// however its steps share it. A climb's simulation lasts its schedule, [`HANG`] and this
/// much more at most, and ends when the climb is done.
pub fn climb_slack(steps: usize) -> f64 {
    STEP_SLACK * steps as f64
}

/// How long a climb's simulation goes on after its last step's window (s): the robot
/// hanging on its last stance.
pub const HANG: f64 = 1.0;

/// The windows of a climb's steps, one after the other from 0, with the `(shift, swing)`
/// durations of each and the step phases' `timing` (its `swing` replaced by the step's): a
/// step takes unload + [`BREAK_TIME`](super::step::BREAK_TIME) + swing + reach + load +
/// [`SETTLE`].
pub fn schedule(durations: &[(f64, f64)], timing: &StepTiming) -> Vec<StepWindow> {
    let mut t = 0.0;
    durations
        .iter()
        .map(|&(shift, swing)| {
            let start = t;
            let step = start + shift;
            let end = step
                + timing.unload
                + super::step::BREAK_TIME
                + swing
                + timing.reach
                + timing.load
                + SETTLE;
            t = end;
            StepWindow {
                shift: start,
                step,
                swing,
                end,
            }
        })
        .collect()
}

/// The chassis path of a climb: still during each step, smoothstep-blended along each
/// shift (offsets from the start's pose; the plan keeps the chassis's orientation).
pub fn climb_trajectory(plan: &ClimbPlan, windows: &[StepWindow]) -> Trajectory {
    let start = plan.start.base;
    let offset = |b: &crate::math::Iso3| {
        let d = b.translation.vector - start.translation.vector;
        [d.x, d.y, d.z, 0.0, 0.0, 0.0]
    };
    let mut points = vec![(0.0, [0.0; 6])];
    let mut last = start;
    for (s, w) in plan.steps.iter().zip(windows) {
        points.push((w.shift, offset(&last)));
        points.push((w.step, offset(&s.base)));
        last = s.base;
    }
    // Times strictly increasing (a shift of zero length still has its window).
    points.dedup_by(|b, a| (b.0 - a.0).abs() < 1e-12);
    Trajectory::Waypoints { start, points }
}

/// What a climb is doing at a tick ([`Command::activity`](super::Command::activity)): which
/// step, its limb, and where in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Activity {
    /// The step (0-based).
    pub step: usize,
    /// Its limb (the one that moves).
    pub end_effector: crate::model::EndEffectorId,
    /// Where the step is.
    pub phase: ClimbPhase,
}

/// Where a climb's step is: the chassis shifting before it, or one of the step's own phases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClimbPhase {
    /// The chassis moving to the step's pose on the stance before it.
    Shift,
    /// The step itself.
    Step(StepPhase),
}

impl ClimbPhase {
    /// Its name in the JSON of `climb sim`: `shift`, `unload`, `swing`, `load`, `hold`,
    /// `missed`.
    pub fn name(&self) -> &'static str {
        match self {
            ClimbPhase::Shift => "shift",
            ClimbPhase::Step(StepPhase::Unload) => "unload",
            ClimbPhase::Step(StepPhase::Swing) => "swing",
            ClimbPhase::Step(StepPhase::Load) => "load",
            ClimbPhase::Step(StepPhase::Hold) => "hold",
            ClimbPhase::Step(StepPhase::Missed) => "missed",
        }
    }
}

/// Where a climb stopped: the step whose limb did not get onto its new hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissedHold {
    /// The step (0-based).
    pub step: usize,
    /// Its limb.
    pub end_effector: crate::model::EndEffectorId,
    /// The hold the limb did not get onto.
    pub hold: crate::holds::HoldId,
    /// Whether the step gave the hold up (nothing felt where it was believed, by its search
    /// and retries, or a touch it sank through), rather than still under way (unloading, or
    /// feeling for it) when the climb's slack ran out.
    pub given_up: bool,
    /// How far the limb's contact point was from where the hold is believed (m; `None`
    /// when it had not left its old hold).
    pub distance: Option<f64>,
}

/// A climb's controller (see the module doc).
pub struct ClimbController<'m> {
    shifts: Vec<CfcController<'m>>,
    steps: Vec<StepController<'m>>,
    windows: Vec<StepWindow>,
    /// The step whose window it is, and how far the climb runs behind its schedule (s): the
    /// controllers are handed the schedule's clock, the time less this.
    current: usize,
    behind: f64,
    /// The schedule's clock at the last tick (s), and the state handed on with it.
    clock: f64,
    handed: State,
    /// The step the climb stopped at (its hold missed), once it has, and when.
    stopped: Option<usize>,
    stopped_at: f64,
    /// The state handed to the stopped step: time held at the stop, so that the chassis is
    /// held where it was instead of led on along the rest of the climb.
    frozen: Option<State>,
    /// The chassis adapted to the holds as found ([`super::adapt`]; `None`: the plan's
    /// poses), the next step to adapt, and each step's offset from the plan's pose.
    adapter: Option<super::adapt::Adapter<'m>>,
    adapt_next: usize,
    offsets: Vec<crate::math::Vec3>,
    /// When the last step's chassis, adapted, is back at the plan's pose (or the time it was
    /// found not to hold there), once decided.
    returned: Option<f64>,
}

impl std::fmt::Debug for ClimbController<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClimbController")
            .field("steps", &self.steps.len())
            .field("stopped", &self.stopped)
            .finish()
    }
}

impl<'m> ClimbController<'m> {
    /// The controller of `plan` on `holds` (those it believes in), its steps in `windows`
    /// ([`schedule`]), CFC's `gains` and programs' `settings`, the steps' `timing`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] for a plan without steps or windows that do not match
    /// it; as [`CfcController::new`] and [`StepController::new`].
    pub fn new(
        model: &'m Model,
        holds: &HoldSet,
        plan: &ClimbPlan,
        windows: &[StepWindow],
        gains: CfcGains,
        settings: &ProgramSettings,
        timing: &StepTiming,
    ) -> Result<ClimbController<'m>> {
        if plan.steps.is_empty() || windows.len() != plan.steps.len() {
            return Err(crate::Error::invalid(
                "climb",
                format!(
                    "{} steps and {} windows (at least one step, a window each)",
                    plan.steps.len(),
                    windows.len()
                ),
            ));
        }
        let trajectory = climb_trajectory(plan, windows);
        let adapter =
            super::adapt::Adapter::new(model, holds, plan, gains.friction_margin, settings)?;
        // The holds' surroundings, for the steps' retries (none into a wall).
        let env = crate::collision::Environment::from_holds(holds).ok();
        let mut shifts = Vec::with_capacity(plan.steps.len());
        let mut steps = Vec::with_capacity(plan.steps.len());
        for (s, w) in plan.steps.iter().zip(windows) {
            shifts.push(CfcController::new(
                model,
                holds,
                &s.contacts,
                trajectory.clone(),
                gains.clone(),
                settings,
            )?);
            // The chassis is still through a step: held at the step's pose, whenever the
            // step's limb gets to its hold.
            let still = Trajectory::Waypoints {
                start: s.base,
                points: vec![(0.0, [0.0; 6])],
            };
            steps.push(
                StepController::new(
                    model,
                    holds,
                    &s.contacts,
                    s.limb_move.clone(),
                    still,
                    gains.clone(),
                    settings,
                    StepTiming {
                        swing: w.swing,
                        ..*timing
                    },
                    w.step,
                )
                .map(|s| match &env {
                    Some(env) => s.with_environment(env),
                    None => s,
                })?,
            );
        }
        Ok(ClimbController {
            shifts,
            steps,
            windows: windows.to_vec(),
            current: 0,
            behind: 0.0,
            clock: 0.0,
            handed: State {
                time: 0.0,
                base: plan.start.base,
                q: plan.start.q.clone(),
                v: vec![0.0; model.nv()],
                forces: vec![crate::math::Vec3::zeros(); model.end_effectors().len()],
            },
            stopped: None,
            stopped_at: 0.0,
            adapter: Some(adapter),
            adapt_next: 0,
            offsets: vec![crate::math::Vec3::zeros(); plan.steps.len()],
            returned: None,
            frozen: Some(State {
                time: 0.0,
                base: plan.start.base,
                q: plan.start.q.clone(),
                v: vec![0.0; model.nv()],
                forces: vec![crate::math::Vec3::zeros(); model.end_effectors().len()],
            }),
        })
    }

    /// The climb on the plan's chassis poses, not adapted to the holds as found.
    pub fn without_adaptation(mut self) -> Self {
        self.adapter = None;
        self
    }

    /// The step the climb stopped at because its limb missed its hold, if it did.
    pub fn stopped(&self) -> Option<usize> {
        self.stopped
    }

    /// How far the climb runs behind its schedule (s): the time its steps' retries took
    /// beyond their windows.
    pub fn behind(&self) -> f64 {
        self.behind
    }

    /// Where step `k` is (after the last tick).
    pub fn step_phase(&self, k: usize) -> Option<StepPhase> {
        self.steps.get(k).map(|s| s.phase())
    }
}

impl Controller for ClimbController<'_> {
    fn name(&self) -> &'static str {
        "cfc"
    }

    fn step(&mut self, state: &State, cmd: &mut Command) {
        cmd.adapted = None;
        cmd.missed = None;
        self.tick(state, cmd);
        cmd.schedule = Some(self.clock);
        // (The step the tick ran: the one the climb stopped at, or the current one, in its
        // shift before its window's step time.)
        let k = self.stopped.unwrap_or(self.current);
        cmd.activity = self.steps.get(k).map(|s| Activity {
            step: k,
            end_effector: s.limb_move().end_effector,
            phase: if self.stopped.is_none() && self.clock < self.windows[k].step {
                ClimbPhase::Shift
            } else {
                ClimbPhase::Step(s.phase())
            },
        });
    }

    fn finished(&self) -> bool {
        // The last step loaded and settled, [`HANG`] past the schedule's end; or the climb
        // stopped and held still to then.
        let Some(last) = self.windows.last() else {
            return true;
        };
        let t = self.clock;
        let k = self.windows.len() - 1;
        t >= last.end + HANG
            && (self.stopped.is_some()
                || (self.current == k
                    && self.steps[k].loaded_at().is_some_and(|l| t >= l + SETTLE)
                    && self.returned.is_none_or(|r| t >= r)))
    }
}

impl ClimbController<'_> {
    /// One tick on the schedule's clock (see [`Controller::step`]).
    fn tick(&mut self, state: &State, cmd: &mut Command) {
        self.clock = state.time - self.behind;
        if let Some(k) = self.stopped {
            match self.frozen.as_mut() {
                Some(f) if f.q.len() == state.q.len() && f.v.len() == state.v.len() => {
                    f.time = self.stopped_at;
                    f.base = state.base;
                    f.q.copy_from_slice(&state.q);
                    f.v.copy_from_slice(&state.v);
                    // (Within its capacity, one per end effector: no allocation.)
                    f.forces.clear();
                    f.forces.extend_from_slice(&state.forces);
                    self.steps[k].step(f, cmd);
                }
                _ => self.steps[k].step(state, cmd),
            }
            return;
        }
        // The schedule's clock; past a window's end, the next one starts once its step has
        // loaded its hold and settled (on time, at the end; late, as soon as it has, the rest
        // of the climb that much behind).
        let mut t = self.clock;
        while self.current + 1 < self.windows.len() && t >= self.windows[self.current].end {
            let k = self.current;
            let step = &self.steps[k];
            match step.phase() {
                StepPhase::Hold if step.loaded_at().is_some_and(|l| t >= l + SETTLE) => {
                    self.behind += t - self.windows[k].end;
                    t = self.windows[k].end;
                    self.current += 1;
                }
                StepPhase::Hold | StepPhase::Load => break,
                StepPhase::Swing
                    if t < self.windows[k].end + climb_slack(self.windows.len()) - self.behind =>
                {
                    break
                }
                phase => {
                    // Missed (or out of time): the climb stops here.
                    self.stopped = Some(k);
                    self.stopped_at = t;
                    self.clock = t;
                    let step = &self.steps[k];
                    cmd.missed = Some(MissedHold {
                        step: k,
                        end_effector: step.limb_move().end_effector,
                        hold: step.limb_move().to,
                        given_up: phase == StepPhase::Missed,
                        distance: step.distance_from_hold(),
                    });
                    self.steps[k].step(handed(&mut self.handed, state, t), cmd);
                    return;
                }
            }
        }
        self.clock = t;
        let k = self.current;
        if self.adapt_next == k {
            self.adapt_next = k + 1;
            cmd.adapted = self.adapt(k, state);
        }
        if k + 1 == self.windows.len()
            && self.returned.is_none()
            && self.offsets[k] != crate::math::Vec3::zeros()
            && self.steps[k].loaded_at().is_some_and(|l| t >= l + SETTLE)
        {
            // The last step adapted and loaded: back toward the plan's pose, as far as its
            // stance holds on the holds as found.
            let offset = self.offsets[k];
            let to = match self.adapter.as_mut() {
                Some(a) => a.way_back(k, &state.base, &state.q, offset),
                None => offset,
            };
            self.returned = Some(t);
            if to != offset {
                self.steps[k].return_to_plan(to, t, t + RETURN);
                self.returned = Some(t + RETURN);
            }
        }
        let at = handed(&mut self.handed, state, t);
        if t < self.windows[k].step {
            self.shifts[k].step(at, cmd);
        } else {
            self.steps[k].step(at, cmd);
        }
    }
}

impl ClimbController<'_> {
    /// Step `k`'s chassis adapted to the holds as its limbs found them, at its shift's start
    /// (see [`super::adapt`]): the shift led from the last step's offset to this one's, the
    /// step held there; the adaptation, if the pose moved. Does not allocate.
    fn adapt(&mut self, k: usize, state: &State) -> Option<Adaptation> {
        let adapter = self.adapter.as_mut()?;
        let from = if k > 0 {
            self.offsets[k - 1]
        } else {
            crate::math::Vec3::zeros()
        };
        let adapted = adapter.adapt(k, &state.base, &state.q).map(|(a, q_end)| {
            self.steps[k].set_chassis_offset(a.offset, q_end);
            a
        });
        let to = adapted.map_or(crate::math::Vec3::zeros(), |a| a.offset);
        self.offsets[k] = to;
        let w = self.windows[k];
        self.shifts[k].set_chassis_offset(from, to, w.shift, w.step);
        adapted
    }
}

/// `state` at the schedule's clock `t`, copied into `scratch` (no allocation once its
/// buffers have the state's sizes).
fn handed<'a>(scratch: &'a mut State, state: &State, t: f64) -> &'a State {
    scratch.time = t;
    scratch.base = state.base;
    scratch.q.clear();
    scratch.q.extend_from_slice(&state.q);
    scratch.v.clear();
    scratch.v.extend_from_slice(&state.v);
    scratch.forces.clear();
    scratch.forces.extend_from_slice(&state.forces);
    scratch
}
