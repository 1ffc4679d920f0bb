//! `climb robot URDF [--explain] [--json]`: what ROS's check_urdf prints, but about limbs.

use anyhow::Result;
use clap::Args;

use super::args::RobotSource;

/// Arguments of `climb robot`.
#[derive(Args, Debug)]
pub struct RobotArgs {
    #[command(flatten)]
    source: RobotSource,
    /// Say, for every leaf link, why the automatic rule makes it an end effector or not.
    #[arg(long)]
    explain: bool,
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
    let leaves = a
        .explain
        .then(|| climb::model::explain_end_effectors(&model));
    if a.json {
        let mut doc = climb::report::robot_json(&model);
        if let Some(l) = &leaves {
            doc["leaves"] = climb::report::leaves_json(&model, l);
        }
        super::emit_line(&serde_json::to_string_pretty(&doc)?)?;
    } else {
        let mut text = climb::report::robot_text(&model);
        if let Some(l) = &leaves {
            text.push_str(&climb::report::leaves_text(&model, l));
        }
        super::emit(&text)?;
    }
    Ok(0)
}
