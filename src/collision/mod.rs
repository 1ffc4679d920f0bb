//! Collision at one boundary with parry3d (Pinocchio's split): the robot's collision
//! [`model`](CollisionModel) (shapes per link, the pair filter) built once, the
//! [`Environment`] of a hold set (obstacles), and the [`queries`](check_collisions) over a
//! configuration's kinematics. Only this folder uses parry; poses cross from nalgebra at
//! [`to_pose`].

mod environment;
mod model;
mod query;

pub use environment::{Environment, Obstacle};
pub use model::{to_pose, CollisionModel, CollisionOptions, LinkShape, PairReason};
pub use query::{check_collisions, other_name, CollisionData, CollisionSettings, Hit, Other};
