//! Climbing plans (#14): how a limb moves from one hold to another while the others hold on
//! ([`limb_move`]), and the stance-graph search that strings such moves into a climb
//! ([`plan_climb`]), its plan files ([`plan_yaml`], [`read_plan`]) and their re-check
//! ([`verify`]).

mod climb;
mod file;
mod limb;

pub(crate) use climb::search_basis;
pub use climb::{
    limb_conditioning, limb_length, plan_climb, ClimbPlan, Goal, NoPlan, PlanSettings, PlanStep,
    SearchStats, ShiftSample,
};
pub use file::{
    plan_sources, plan_yaml, read_plan, step_durations, verify, PlanFile, PlanTiming, StepCheck,
    MAX_PHASE, ON_HOLD,
};
pub use limb::{limb_move, Blocked, LimbMove, LimbMoveSettings, Phase, BREAK_AWAY};
