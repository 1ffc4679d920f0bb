//! Test modules, one concept each.

mod allocation;
mod cli;
mod corpus;
mod dynamics;
mod kinematics;
mod robots;
