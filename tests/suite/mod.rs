//! Test modules, one concept each.

mod allocation;
mod check;
mod cli;
mod climb_plan;
mod collision;
mod contact_geometry;
mod corpus;
mod dynamics;
mod example_robot_data;
mod fuzz;
mod kinematics;
mod passive;
mod plan;
mod region;
mod robots;
mod sim;
mod simplex;
mod surface;
mod sweep;
mod trials;
