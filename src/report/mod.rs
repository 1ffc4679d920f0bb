//! Every human and JSON report and picture, one module per verb: a library result in, the
//! documented JSON (conventions.md) or text out. The CLI only parses flags, calls the library
//! and prints what these return.

mod check;
mod collide;
mod json;
mod kinematics;
mod plan;
mod region;
mod robot;
mod sim;
mod stance_svg;
mod sweep;
mod trials;
mod wall;

pub use check::{check_json, check_text};
pub use collide::{collide_json, collide_text, CollideQuery};
pub use kinematics::{kinematics_json, kinematics_text};
pub use plan::{height_gain, no_plan_json, no_plan_text, plan_json, plan_svg, plan_text};
pub use region::{region_json_doc, region_svg, region_text};
pub use robot::{leaves_json, leaves_text, robot_json, robot_text};
pub use sim::{climb_svg, sim_csv, sim_json, sim_svg, sim_text};
pub use stance_svg::stance_svg;
pub use sweep::{sweep_point_json, sweep_summary_json, sweep_summary_text, sweep_svg, HeatMap};
pub use trials::{trial_json, trials_summary_json, trials_summary_text, trials_svg};
