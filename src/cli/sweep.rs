//! `climb sweep URDF HOLDS --stance NAME --vary PARAM=LO:HI:N … [--samples N --seed S]
//! [--shard I/N] [--jsonl FILE] [--svg FILE]`: the stance check over a grid or random samples
//! of parameters, on every core. Exit 0 when the sweep ran (infeasible points are results),
//! 2 on bad input.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};

use super::args::RobotSource;
use super::check::{load, CheckFlags, StanceFlags};
use super::stream;
use climb::report::HeatMap;
use climb::sweep::{Axis, Param, Sampling, Sweep};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ColourArg {
    Feasible,
    Ratio,
    Margin,
}

/// Arguments of `climb sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    source: RobotSource,
    /// The hold set (YAML).
    holds: PathBuf,
    #[command(flatten)]
    stance: StanceFlags,
    #[command(flatten)]
    flags: CheckFlags,
    /// A parameter and its values: PARAM=LO:HI:N (N grid points, both ends included),
    /// PARAM=V (one value), or PARAM=LO:HI with --samples. PARAM: base.x|y|z|roll|pitch|yaw,
    /// hold.ID.x|y|z, friction (a factor on every μ), torque_limit, wrench.fx|fy|fz|tx|ty|tz,
    /// joint.NAME. Repeatable: a grid is every combination, the last one fastest.
    #[arg(
        long,
        value_name = "PARAM=LO:HI:N",
        required = true,
        allow_hyphen_values = true
    )]
    vary: Vec<String>,
    /// Random samples instead of a grid: N points uniform in the ranges.
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Seed of the random samples.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run shard I of N (0-based): a contiguous, deterministic share of the points; the
    /// shards' JSONL files, concatenated in order, are the whole sweep's.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Write one JSON line per point to FILE (`-`: stdout, the summary then goes to stderr).
    #[arg(long, value_name = "FILE")]
    jsonl: Option<PathBuf>,
    /// Print the summary as one JSON document.
    #[arg(long)]
    json: bool,
    /// Draw the first two parameters' slice as an SVG heat map to FILE.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// What the heat map colours.
    #[arg(long, value_enum, default_value = "feasible")]
    colour: ColourArg,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

/// Parses `LO:HI:N`, `LO:HI` (random samples) or `V`.
fn parse_range(flag: &str, s: &str, random: bool) -> Result<(f64, f64, usize)> {
    let parts: Vec<&str> = s.split(':').map(str::trim).collect();
    let num = |t: &str| -> Result<f64> {
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| anyhow!("{flag}: '{t}' is not a finite number (in \"{s}\")"))
    };
    match parts.as_slice() {
        [v] => {
            let v = num(v)?;
            Ok((v, v, 1))
        }
        [lo, hi] if random => Ok((num(lo)?, num(hi)?, 1)),
        [lo, hi, n] => {
            let n: usize = n
                .parse()
                .map_err(|_| anyhow!("{flag}: '{n}' is not a number of points (in \"{s}\")"))?;
            if n == 0 {
                bail!("{flag}: a range of 0 points (\"{s}\")");
            }
            Ok((num(lo)?, num(hi)?, n))
        }
        [_, _] => bail!("{flag}: \"{s}\" needs a number of points LO:HI:N (or give --samples)"),
        _ => bail!("{flag}: \"{s}\" is not LO:HI:N, LO:HI or a value"),
    }
}

/// Runs `climb sweep`.
pub fn run(a: SweepArgs) -> Result<i32> {
    let settings = a.flags.settings()?;
    if a.samples == Some(0) {
        bail!("--samples: 0 points");
    }
    let shard = a.shard.as_deref().map(stream::parse_shard).transpose()?;
    let (model, holds) = load(&a.source, &a.holds)?;
    let (mut spec, auto_base) = a.stance.spec(&holds)?;
    // The stance's joints start every point's inverse kinematics; `--q` ones are held.
    let start = std::mem::replace(&mut spec.joints, a.stance.held_joints()?);
    if auto_base {
        bail!("--base auto: a sweep needs a nominal base pose (give --base x,y,z,roll,pitch,yaw or vary base.*)");
    }
    let mut axes = Vec::new();
    for v in &a.vary {
        let (name, range) = v
            .split_once('=')
            .ok_or_else(|| anyhow!("--vary: '{v}' is not PARAM=LO:HI:N"))?;
        let flag = format!("--vary {}", name.trim());
        let param = Param::parse(&model, &holds, name.trim()).context("--vary")?;
        let (lo, hi, n) = parse_range(&flag, range, a.samples.is_some())?;
        axes.push(Axis { param, lo, hi, n });
    }
    let sweep = Sweep {
        spec,
        start,
        axes,
        sampling: match a.samples {
            Some(samples) => Sampling::Random {
                samples,
                seed: a.seed,
            },
            None => Sampling::Grid,
        },
    };
    sweep.validate(&model, &holds).context("--vary")?;
    let range = match shard {
        Some((i, n)) => sweep.shard_range(i, n)?,
        None => 0..sweep.len(),
    };
    let collision = a.flags.collision(&model, &holds, &a.source)?;
    let collision = collision.as_ref().map(|(c, e)| (c, e));

    let to_stdout = stream::to_stdout(a.jsonl.as_ref());
    let mut out = stream::JsonLines::open(a.jsonl.as_ref())?;
    let mut kept = Vec::new();
    let bar = stream::progress_bar(a.json || to_stdout, range.len(), "points");
    let progress = |n: usize| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    };
    let pool = stream::pool(a.threads)?;
    let svg = a.svg.is_some();
    let summary = pool.install(|| {
        climb::sweep::run(
            &model,
            &holds,
            &sweep,
            &settings,
            collision,
            range.clone(),
            &progress,
            |r| {
                if let Some(w) = out.as_mut() {
                    w.line(&climb::report::sweep_point_json(&model, &holds, &sweep, r))?;
                }
                if svg && kept.len() < 1_000_000 {
                    kept.push(r.clone());
                }
                Ok(())
            },
        )
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let summary = summary?;
    if let Some(w) = out.take() {
        w.finish()?;
    }
    if let Some(path) = &a.svg {
        let nominal = sweep.nominal(&model, &holds).ok();
        let colour = match a.colour {
            ColourArg::Feasible => HeatMap::Feasible,
            ColourArg::Ratio => HeatMap::Ratio,
            ColourArg::Margin => HeatMap::Margin,
        };
        let svg = climb::report::sweep_svg(&model, &holds, &sweep, &kept, nominal.as_ref(), colour);
        std::fs::write(path, svg)
            .with_context(|| format!("--svg: cannot write {}", path.display()))?;
    }
    let text = if a.json {
        let doc = climb::report::sweep_summary_json(&model, &holds, &sweep, &summary, &range);
        format!("{}\n", serde_json::to_string(&doc)?)
    } else {
        climb::report::sweep_summary_text(&model, &holds, &sweep, &summary, &range)
    };
    stream::summary(&text, to_stdout)?;
    Ok(0)
}
