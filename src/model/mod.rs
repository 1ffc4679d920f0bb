//! The immutable robot [`Model`], built once from a URDF (and its optional sidecar YAML).
//!
//! Submodules: `types` (the model's plain data), `base` (floating / planar / fixed: the one
//! home of base-coordinate maps), `urdf` (URDF → Model: reading with located errors,
//! validation), `limbs` (end-effector and limb
//! detection, the sidecar), `paths` (`package://` resolution).

mod base;
mod limbs;
mod paths;
mod types;
mod urdf;

pub use base::Base;
pub use limbs::{explain_end_effectors, LeafChoice, Sidecar};
pub use paths::{resolve_resource, ResourcePaths};
pub(crate) use types::list_names;
pub use types::{
    Body, BodyId, Coordinate, EndEffector, EndEffectorId, Geometry, Inertial, Joint, JointId,
    JointKind, Link, LinkId, Model, Shape, MAX_TORQUE_LIMIT, MIN_TORQUE_LIMIT,
};

pub use crate::math::tangent_basis;
pub use urdf::LoadOptions;
