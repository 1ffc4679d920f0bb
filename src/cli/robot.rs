//! `climb robot URDF [--json]`: what ROS's check_urdf prints, but about limbs.

use anyhow::Result;
use clap::Args;

use super::args::RobotSource;

/// Arguments of `climb robot`.
#[derive(Args, Debug)]
pub struct RobotArgs {
    #[command(flatten)]
    source: RobotSource,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `climb robot`.
pub fn run(a: RobotArgs) -> Result<i32> {
    let model = a.source.load()?;
    for w in &model.warnings {
        super::warn(w);
    }
    if a.json {
        super::emit_line(&serde_json::to_string_pretty(&climb::report::robot_json(
            &model,
        ))?)?;
    } else {
        super::emit(&climb::report::robot_text(&model))?;
    }
    Ok(0)
}
