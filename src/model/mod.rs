//! The immutable robot [`Model`], built once from a URDF (and its optional sidecar YAML).
//!
//! Submodules: `types` (the model's plain data), `urdf` (URDF → Model, validation), `scan`
//! (a streaming pre-pass over the XML that urdf-rs cannot do), `limbs` (end-effector and limb
//! detection, the sidecar), `paths` (`package://` resolution).

mod geometry;
mod limbs;
mod paths;
mod scan;
mod types;
mod urdf;

pub(crate) use geometry::mesh_hull;
pub use geometry::{to_pose, CollisionModel, CollisionOptions, LinkShape, PairReason};
pub use limbs::Sidecar;
pub use paths::{resolve_resource, ResourcePaths};
pub(crate) use types::list_names;
pub use types::{
    Base, Body, BodyId, Coordinate, EndEffector, Geometry, Inertial, Joint, JointId, JointKind,
    Link, LinkId, Model, Shape,
};
pub(crate) use urdf::plane_tangents;

/// The tangent basis of conventions.md for a unit normal `n`: `t1 = normalise(a − (a·n)n)` with
/// `a = e_x` (`e_y` when `|n·e_x| > 0.9`), `t2 = n × t1`.
pub fn tangent_basis(n: &crate::math::Vec3) -> [crate::math::Vec3; 2] {
    plane_tangents(n)
}
pub use urdf::LoadOptions;
