//! Climbing plans (#14): how a limb moves from one hold to another while the others hold on
//! ([`limb_move`]). The stance-graph search that strings such moves into a climb builds on it.

mod limb;

pub use limb::{limb_move, Blocked, LimbMove, LimbMoveSettings, Phase};
