//! Collision at one boundary with parry3d (Pinocchio's split): the robot's collision
//! [`model`](CollisionModel) (shapes per link, the pair filter) built once, the
//! [`Environment`] of a hold set (obstacles), and the [`queries`](check_collisions) over a
//! configuration's kinematics. Only this folder uses parry; poses cross from nalgebra at
//! [`to_pose`].

mod environment;
mod model;
mod query;

pub use environment::{Environment, Obstacle, CORNER_PARALLEL};
pub use model::{to_pose, CollisionModel, CollisionOptions, LinkShape, PairReason};
pub use query::{check_collisions, other_name, CollisionData, CollisionSettings, Hit, Other};

/// The collision model of `model` and the environment of `holds`, built once for the checks
/// of a session, or `None` when the robot has no collision shapes.
///
/// # Errors
/// As [`CollisionModel::new`] and [`Environment::from_holds`].
pub fn geometry(
    model: &crate::model::Model,
    holds: &crate::holds::HoldSet,
    opts: &CollisionOptions,
) -> crate::error::Result<Option<(CollisionModel, Environment)>> {
    if model.links().iter().all(|l| l.collisions.is_empty()) {
        return Ok(None);
    }
    Ok(Some((
        CollisionModel::new(model, opts)?,
        Environment::from_holds(holds)?,
    )))
}
