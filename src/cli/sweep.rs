//! `climb sweep URDF HOLDS --stance NAME --vary PARAM=LO:HI:N … [--samples N --seed S]
//! [--shard I/N] [--jsonl FILE] [--svg FILE]`: the stance check over a grid or random samples
//! of parameters, on every core. Exit 0 when the sweep ran (infeasible points are results),
//! 2 on bad input.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Args, ValueEnum};

use super::args::RobotSource;
use super::check::{load, CheckFlags, StanceFlags};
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

/// Parses `I/N`.
fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| anyhow!("--shard: '{s}' is not I/N"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| anyhow!("--shard: '{i}' is not a shard index (in '{s}')"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| anyhow!("--shard: '{n}' is not a shard count (in '{s}')"))?;
    if n == 0 || i >= n {
        bail!("--shard: {i}/{n} is out of range (give I/N with 0 ≤ I < N)");
    }
    Ok((i, n))
}

/// Runs `climb sweep`.
pub fn run(a: SweepArgs) -> Result<i32> {
    let settings = a.flags.settings()?;
    if a.samples == Some(0) {
        bail!("--samples: 0 points");
    }
    if a.threads == Some(0) {
        bail!("--threads: 0 threads");
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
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

    let to_stdout = a.jsonl.as_deref() == Some(std::path::Path::new("-"));
    let mut out: Option<Box<dyn Write + Send>> = match &a.jsonl {
        None => None,
        Some(_) if to_stdout => Some(Box::new(std::io::BufWriter::new(std::io::stdout()))),
        Some(p) => Some(Box::new(std::io::BufWriter::new(
            std::fs::File::create(p)
                .with_context(|| format!("--jsonl: cannot write {}", p.display()))?,
        ))),
    };
    let mut pipe_closed = false;
    let mut kept = Vec::new();
    use std::io::IsTerminal;
    let bar = (!a.json && !to_stdout && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(range.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} points, {per_sec}, {eta} left",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let progress = |n: usize| {
        if let Some(b) = &bar {
            b.set_position(n as u64);
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0))
        .build()
        .map_err(|e| anyhow!("cannot start the worker threads: {e}"))?;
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
                if let Some(w) = out.as_mut().filter(|_| !pipe_closed) {
                    let line = climb::report::sweep_point_json(&model, &holds, &sweep, r);
                    match writeln!(w, "{line}") {
                        Ok(()) => {}
                        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => pipe_closed = true,
                        Err(e) => {
                            return Err(climb::Error::InvalidInput {
                                what: "--jsonl".into(),
                                value: format!("cannot write: {e}"),
                            })
                        }
                    }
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
    if let Some(mut w) = out.take() {
        match w.flush() {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                bail!("--jsonl: cannot write: {e}")
            }
            _ => {}
        }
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
    if a.json {
        let doc = climb::report::sweep_summary_json(&model, &holds, &sweep, &summary, &range);
        if to_stdout {
            eprintln!("{doc}");
        } else {
            super::emit_line(&serde_json::to_string(&doc)?)?;
        }
    } else {
        let text = climb::report::sweep_summary_text(&model, &holds, &sweep, &summary, &range);
        if to_stdout {
            eprint!("{text}");
        } else {
            super::emit(&text)?;
        }
    }
    Ok(0)
}
