//! # climb
//!
//! Multi-limb climbing robots from any URDF: the robot's limbs, contact points, Jacobians
//! and gravity torques computed automatically ([`Model`], [`Data`] and free functions over
//! them, Pinocchio style); hold sets and stances ([`holds`], [`stance`]); the force program
//! of Cartesian Force Convex control ([`statics`], solved by clarabel or climb's own
//! warm-started simplex in [`solve`]) and the stance check built on it ([`check`]);
//! collision queries ([`collision`]); the CFC and joint-angle controllers ([`control`]) and a
//! contact-dynamics simulator ([`sim`]); reports and pictures ([`report`]).
//!
//! Conventions (frames, units, signs, base coordinates) are those of the README's
//! "Conventions" section; every quantity's frame and unit is stated where it is defined.
//!
//! ```
//! use climb::{Model, Data, update_kinematics, Vec3};
//! let model = Model::from_urdf_file("robots/lemur.urdf")?;
//! let mut data = Data::new(&model);
//! let q = vec![0.0; model.nq()];
//! update_kinematics(&model, &mut data, &model.default_base_pose, &q, &Vec3::new(0.0, 0.0, -9.81))?;
//! println!("{} end effectors, gravity torques {:?}", model.end_effectors.len(), data.gravity);
//! # Ok::<(), climb::Error>(())
//! ```

#![warn(missing_docs)]
// Index loops read closer to the maths in numerical code.
#![allow(clippy::needless_range_loop)]

pub mod check;
pub mod collision;
pub mod contact;
pub mod control;
pub mod data;
pub mod dynamics;
pub mod error;
pub mod holds;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod report;
pub mod sim;
pub mod solve;
pub mod stance;
pub mod statics;

pub use data::Data;
pub use dynamics::{bias_forces, contact_bias_accelerations, kinetic_energy, mass_matrix, rnea};
pub use error::{Error, Result, UrdfError};
pub use holds::HoldSet;
pub use kinematics::{
    center_of_mass, com_jacobian, contact_jacobians, contact_positions, forward_kinematics,
    frame_jacobian, gravity, point_jacobian, update_kinematics, world_from_link,
};
pub use math::{iso_from_pose, pose_from_iso, Iso3, Vec3};
pub use model::{Base, LoadOptions, Model};
pub use stance::Stance;

/// The README's Rust examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
