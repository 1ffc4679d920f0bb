//! `climb region URDF HOLDS --stance NAME | --contacts … [--json] [--svg FILE]`: the
//! torque-limited and friction-only support regions of a stance. Exit 0 when the stance's
//! centre of mass is inside its torque-limited region, 1 when outside or the region is
//! empty, 2 bad input, 3 solver failure.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::args::RobotSource;
use super::check::{load, CheckFlags, StanceFlags};
use climb::region::{RegionSettings, RegionStatus};

/// Arguments of `climb region`.
#[derive(Args, Debug)]
pub struct RegionArgs {
    #[command(flatten)]
    source: RobotSource,
    /// The hold set (YAML).
    holds: PathBuf,
    #[command(flatten)]
    stance: StanceFlags,
    #[command(flatten)]
    flags: CheckFlags,
    /// Stop when the outer polygon's area exceeds the inner one's by less than this fraction.
    #[arg(
        long,
        default_value_t = 1e-3,
        value_name = "T",
        allow_hyphen_values = true
    )]
    tolerance: f64,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
    /// Draw both regions over the stance (seen against gravity) as SVG to FILE.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// Runs `climb region`.
pub fn run(a: RegionArgs) -> Result<i32> {
    let settings = a.flags.settings()?;
    let rs = RegionSettings {
        tolerance: a.tolerance,
        ..Default::default()
    };
    let (model, holds) = load(&a.source, &a.holds)?;
    let (spec, auto_base) = a.stance.spec(&holds)?;
    if auto_base {
        bail!("--base auto: give the stance's base pose (climb check --base auto finds one)");
    }
    let collision = a.flags.collision(&model, &holds, &a.source)?;
    let stance = climb::check::balanced_stance(
        &model,
        &holds,
        &spec,
        &Default::default(),
        &settings,
        collision.as_ref().map(|(c, e)| (c, e)),
        16,
    )?;
    let r = climb::region::support_regions(&model, &holds, &stance, &settings, &rs)
        .context("climb region")?;
    if let Some(path) = &a.svg {
        std::fs::write(path, climb::report::region_svg(&model, &holds, &stance, &r))
            .with_context(|| format!("--svg: cannot write {}", path.display()))?;
    }
    if a.json {
        let doc = climb::report::region_json_doc(&model, &holds, &stance, &r);
        super::emit_line(&serde_json::to_string(&doc)?)?;
    } else {
        super::emit(&climb::report::region_text(&model, &stance, &r))?;
    }
    let t = &r.torque_limited;
    Ok(match t.status {
        RegionStatus::SolverFailure => 3,
        RegionStatus::Found if t.margin >= 0.0 => 0,
        _ => 1,
    })
}
