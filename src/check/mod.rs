//! `check`: can this robot hold this stance? Builds the force program of the stance, solves
//! it, verifies the solution independently (balance, cones, limits), computes the
//! min-max torque ratio, and when the stance is infeasible says why, from elastic
//! relaxations: which joint needs how much torque over its limit, which hold needs how much
//! more friction, or that no forces balance the chassis at all.
//!
//! Files: `outcome` (settings, verdict, results, causes), `run` (the check), `diagnose` (why
//! an infeasible stance fails), `base_search` (`--base auto`: a base pose from the holds).

mod base_search;
mod diagnose;
mod outcome;
mod run;

pub use base_search::{find_base, FoundBase};
pub use outcome::{
    Cause, CheckReport, CheckSettings, CollisionResult, ContactResult, Diagnosis, JointResult,
    Objective, SurfaceResult, Verdict,
};
pub(crate) use run::stance_collision_in;
pub use run::{
    balanced_stance, check, check_with, collision_free_stance, free_passive_joints,
    stance_collides, stance_collision, write_lp, Checker,
};
