//! Climbing plans (#14): how a limb moves from one hold to another while the others hold on
//! ([`limb_move`]), and the stance-graph search that strings such moves into a climb
//! ([`plan_climb`]).

mod climb;
mod limb;

pub use climb::{
    limb_length, plan_climb, ClimbPlan, Goal, NoPlan, PlanSettings, PlanStep, SearchStats,
    ShiftSample,
};
pub use limb::{limb_move, Blocked, LimbMove, LimbMoveSettings, Phase};
