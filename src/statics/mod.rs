//! The force program of Cartesian Force Convex control (the paper's eqs. 1–4 and objective
//! J1 + W·J2), generalised to 3D floating, planar and fixed bases.
//!
//! Variables: per contact the weights `λ ≥ 0` of its friction-cone edges (or, for an exact
//! cone, the force itself), then auxiliaries of the chosen variant. Joint torques
//! `τ = g − Σ Jᵢᵀ fᵢ` are affine in the contact variables: the J1 program keeps them as
//! variables by default (faster with clarabel, see [`ProgramSettings::explicit_torques`]);
//! the other variants eliminate them.
//!
//! Rows: base balance `Σ J_base,iᵀ fᵢ = g_base + w_des − w_ext` (6, 3 or 0 equalities);
//! `λ ≥ 0`; hold normal-force limits; per torque-limited joint the epigraph of `|τ_j|` and its
//! bound; exact cones as second-order cones. For the simplex ([`Method::Simplex`]) the J1
//! program writes `τ_j = τ⁺ − τ⁻` with `0 ≤ τ± ≤ τmax` and J2's `|λ − λ̄|` alike, so that
//! every inequality is a bound and the basis is as small as the equality rows.
//!
//! Objective J1 = Σ_j |τ_j|/τmax_j; J2 (the paper's cone centering) = Σ_i Σ_j |λ_ij − λ̄_i|,
//! the distance of every edge weight from its contact's mean (for the paper's 2-edge cones
//! this is exactly its `|f_i2 − f_i1|`; equal weights put the force on the cone axis); for an
//! exact cone J2 adds `‖f_t‖/μ`. The structure is fixed per stance; [`ForceProgram::update`]
//! only refreshes numbers, so a control tick is arithmetic over fixed buffers.
//!
//! Files, one job each: `cones` (friction cones of the holds), `builder` (variables, rows,
//! the one sparse layout both solvers read, typed handles), `variants` (what each variant
//! adds), `program` (the program, its settings, the per-tick update), `backend` (solver
//! dispatch, robust re-solve, polish), `lp_export` (CPLEX LP), `torques` (`τ = g − Σ Jᵀ f`).

mod backend;
mod builder;
mod cones;
mod lp_export;
mod program;
mod torques;
mod variants;

pub use builder::{VarId, VarRange};
pub use cones::{ConeMode, ContactCone};
pub use program::{torque_usage, ForceProgram, Method, ProgramSettings};
pub use torques::{add_jacobian_transpose, generalized_contact_force, joint_torques};
pub use variants::{Handles, Variant};

/// The normal-force limit of a contact whose hold has none, in a program that gives every
/// contact a limit row ([`ProgramSettings::normal_limits`]): 1e9 N, beyond any robot.
pub const NO_NORMAL_LIMIT: f64 = 1e9;
