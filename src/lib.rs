//! # climb
//!
//! Multi-limb climbing robots from any URDF: the robot's limbs, contact points, Jacobians
//! and gravity torques computed automatically ([`Model`], [`Data`] and free functions over
//! them, Pinocchio style); hold sets and stances ([`holds`], [`stance`]); the force program
//! of Cartesian Force Convex control ([`statics`], solved by clarabel or climb's own
//! warm-started simplex in [`solve`]) and the stance check built on it ([`check`]);
//! collision queries ([`collision`]); the CFC and joint-angle controllers ([`control`]) and a
//! contact-dynamics simulator that runs any controller, with Monte Carlo trials ([`sim`]);
//! many stances at once: parallel sweeps of the check ([`sweep`]) and support regions
//! ([`region`]); reports and pictures ([`report`]).
//!
//! Conventions (frames, units, signs, base coordinates) are those of the README's
//! "Conventions" section; every quantity's frame and unit is stated where it is defined.
//!
//! ## A session, through the [`prelude`]
//!
//! A robot and a hold set are loaded once; a stance puts end effectors on holds (inverse
//! kinematics finds the joints a stance leaves out); `check` says whether the robot can hold
//! it, with forces, torques, margins and, when it cannot, why.
//!
//! ```
//! use climb::prelude::*;
//! let model = Model::from_urdf_file("robots/lemur.urdf")?;
//! let holds = HoldSet::from_file("holds/lemur_wall.yaml")?;
//! let stance = Stance::from_spec(&model, &holds, holds.stance("feasible")?, &IkSettings::default())?;
//! let report = check(&model, &holds, &stance, &CheckSettings::default())?;
//! assert_eq!(report.verdict, Verdict::Feasible);
//! for c in &report.contacts {
//!     println!("{} on {}: {:.2} N, friction usage {:.2}", c.link, c.hold, c.force.norm(), c.friction_usage.unwrap());
//! }
//!
//! // The force program itself: kinematics once, the program built for the stance's
//! // contacts, then re-solved per tick with a desired chassis wrench (allocation-free with
//! // the simplex).
//! let mut data = Data::new(&model);
//! update_kinematics(&model, &mut data, &stance.base, &stance.q, &holds.gravity)?;
//! let settings = ProgramSettings { method: Method::Simplex, ..Default::default() };
//! let variant = Variant::Torque { centering: 0.01 };
//! let mut program = ForceProgram::build(&model, &holds, &stance.contacts, variant, &settings, &data)?;
//! let status = program.resolve(&data, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0])?; // 1 N more lift
//! assert!(matches!(status, Status::Solved { .. }));
//! let mut tau = vec![0.0; model.nq()];
//! program.joint_torques(&data, &mut tau); // τ = g − Σ Jᵀ f
//!
//! // Any controller runs in the simulator: here the paper's CFC, built from a scenario.
//! let scenario = Scenario::from_file("scenarios/free_flyer_chimney.yaml")?;
//! let mut cfc = climb::sim::cfc_controller(&scenario)?;
//! let run = simulate(&scenario, &mut cfc, &mut climb::sim::NoObserver)?;
//! assert!(run.completed && run.slips.is_empty());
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
pub mod files;
pub mod holds;
pub mod kinematics;
pub mod math;
pub mod model;
pub mod plan;
pub mod region;
pub mod report;
pub mod sim;
pub mod solve;
pub mod stance;
pub mod statics;
pub mod sweep;

/// The types and functions of a normal session: `use climb::prelude::*;`.
pub mod prelude {
    pub use crate::check::{
        check, check_with, Cause, CheckReport, CheckSettings, Checker, Diagnosis, Objective,
        Verdict,
    };
    pub use crate::contact::Contact;
    pub use crate::control::{
        CfcController, CfcGains, Command, Controller, JointController, JointGains, State,
        Trajectory,
    };
    pub use crate::data::Data;
    pub use crate::error::{Error, Result};
    pub use crate::holds::{Hold, HoldId, HoldSet};
    pub use crate::kinematics::update_kinematics;
    pub use crate::math::{iso_from_pose, pose_from_iso, Iso3, Vec3};
    pub use crate::model::{Base, EndEffectorId, Model};
    pub use crate::sim::{simulate, Observer, Scenario, SimResult};
    pub use crate::solve::Status;
    pub use crate::stance::{IkSettings, Stance, StanceBuilder};
    pub use crate::statics::{ConeMode, ForceProgram, Method, ProgramSettings, Variant};
}

pub use data::Data;
pub use dynamics::{
    bias_forces, contact_bias_accelerations, held_reaction, kinetic_energy, mass_matrix, rnea,
};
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
