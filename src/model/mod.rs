//! The immutable robot [`Model`], built once from a URDF (and its optional sidecar YAML).
//!
//! Submodules: `types` (the model's plain data), `base` (floating / planar / fixed: the one
//! home of base-coordinate maps), `urdf` (URDF → Model: reading with located errors,
//! validation), `detect` (the automatic end-effector rule and its explanation), `contact` (where an
//! end effector touches: a point, or its collision geometry's support point), `limbs`
//! (end effectors and limbs from that rule or the sidecar), `paths` (`package://`
//! resolution).

mod base;
mod contact;
mod detect;
mod limbs;
mod paths;
mod types;
mod urdf;

pub use base::Base;
pub use contact::{support_point, ContactGeometry, SupportKind, SupportShape};
pub use detect::{
    explain_end_effectors, LeafChoice, CONTACT_WORDS, FINGER_WORDS, MOUNT_WORDS, SENSOR_WORDS,
};
pub use limbs::Sidecar;
pub use paths::{resolve_resource, ResourcePaths};
pub(crate) use types::list_names;
pub use types::{
    Body, BodyId, Coordinate, CoordinateTree, EndEffector, EndEffectorId, Geometry, Inertial,
    Joint, JointId, JointKind, Link, LinkId, Model, Shape, SurfacePoint, MAX_ROOT,
    MAX_TORQUE_LIMIT, MIN_TORQUE_LIMIT,
};

pub use crate::math::tangent_basis;
pub use urdf::LoadOptions;
