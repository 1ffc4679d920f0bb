//! `climb sim SCENARIO [--controller cfc|joint] [--compare] [--csv FILE] [--svg FILE] [--json]`,
//! and Monte Carlo: `climb sim SCENARIO --trials N [--seed S] [--shard I/N] [--jsonl FILE]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

use super::stream;
use climb::sim::{simulate_named, ControllerKind, Scenario};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Which {
    Cfc,
    Joint,
}

/// Arguments of `climb sim`.
#[derive(Args, Debug)]
pub struct SimArgs {
    /// The scenario (YAML).
    scenario: PathBuf,
    /// The controller to run (default: cfc; with --trials, both).
    #[arg(long, value_enum)]
    controller: Option<Which>,
    /// Run both controllers and print the comparison.
    #[arg(long)]
    compare: bool,
    /// Write the time series (CSV) to FILE (`--compare`: FILE with the controller's name
    /// before the extension).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write plots (SVG): tracking error, torques with limits, friction usage.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Simulate S seconds instead of the scenario's `duration` (a quick look, or a longer
    /// hold after the last waypoint).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
    /// Monte Carlo: N trials, each drawing its disturbances from the scenario's `trials:`
    /// distributions, in parallel; the success rate of each controller with its 95 %
    /// interval (--svg: the histogram of tracking errors).
    #[arg(long, value_name = "N")]
    trials: Option<usize>,
    /// Seed of the trials' draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run shard I of N (0-based) of the trials: a contiguous, deterministic share.
    #[arg(long, value_name = "I/N", requires = "trials")]
    shard: Option<String>,
    /// Write one JSON line per trial to FILE (`-`: stdout, the summary then goes to stderr).
    #[arg(long, value_name = "FILE", requires = "trials")]
    jsonl: Option<PathBuf>,
    /// Worker threads for the trials (default: every core).
    #[arg(long, value_name = "N", requires = "trials")]
    threads: Option<usize>,
}

/// Runs `climb sim`.
pub fn run(a: SimArgs) -> Result<i32> {
    let mut sc = Scenario::from_file(&a.scenario)?;
    if let Some(d) = a.duration {
        sc = sc.with_duration(d).context("--duration")?;
    }
    let kinds: Vec<ControllerKind> = match a.controller {
        _ if a.compare => vec![ControllerKind::Cfc, ControllerKind::Joint],
        None if a.trials.is_some() => vec![ControllerKind::Cfc, ControllerKind::Joint],
        None | Some(Which::Cfc) => vec![ControllerKind::Cfc],
        Some(Which::Joint) => vec![ControllerKind::Joint],
    };
    if let Some(n) = a.trials {
        return trials(&a, &sc, &kinds, n);
    }
    let show = !a.json && std::io::stderr().is_terminal();
    let mut results = Vec::new();
    for k in &kinds {
        let bar = if show {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg:>6} [{bar:40}] {percent:>3}% {elapsed_precise}",
                )
                .unwrap()
                .progress_chars("=> "),
            );
            b.set_message(k.as_str());
            Some(b)
        } else {
            None
        };
        let r = simulate_named(&sc, *k, &mut |f| {
            if let Some(b) = &bar {
                b.set_position((f * 1000.0) as u64);
            }
        })?;
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        results.push(r);
    }
    if let Some(path) = &a.csv {
        for r in &results {
            let p = if results.len() > 1 {
                let stem = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_default();
                let ext = path
                    .extension()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_else(|| "csv".into());
                path.with_file_name(format!("{stem}_{}.{ext}", r.controller.as_str()))
            } else {
                path.clone()
            };
            std::fs::write(&p, climb::report::sim_csv(r))
                .with_context(|| format!("--csv: cannot write {}", p.display()))?;
        }
    }
    if let Some(path) = &a.svg {
        // A climb: the wall with each step's stance and per-step usage; else the time series.
        let svg = climb::report::climb_svg(&sc, &results)
            .unwrap_or_else(|| climb::report::sim_svg(&sc, &results));
        std::fs::write(path, svg)
            .with_context(|| format!("--svg: cannot write {}", path.display()))?;
    }
    if a.json {
        super::emit_line(&serde_json::to_string(&climb::report::sim_json(&results))?)?;
    } else {
        super::emit(&climb::report::sim_text(&sc, &results))?;
    }
    // One controller: 0 when it completed the scenario, 1 when it did not (a result).
    Ok(if results.len() == 1 && !results[0].completed {
        1
    } else {
        0
    })
}

/// `--trials N`: the Monte Carlo run.
fn trials(a: &SimArgs, sc: &Scenario, kinds: &[ControllerKind], n: usize) -> Result<i32> {
    if n == 0 {
        anyhow::bail!("--trials: 0 trials");
    }
    if a.csv.is_some() {
        anyhow::bail!("--csv: not with --trials (each trial's line is in --jsonl)");
    }
    let range = match &a.shard {
        Some(s) => {
            let (i, k) = stream::parse_shard(s)?;
            climb::sim::shard(n, i, k).context("--shard")?
        }
        None => 0..n,
    };
    let to_stdout = stream::to_stdout(a.jsonl.as_ref());
    let mut out = stream::JsonLines::open(a.jsonl.as_ref())?;
    let bar = stream::progress_bar(a.json || to_stdout, range.len(), "trials");
    let progress = |k: usize| {
        if let Some(b) = &bar {
            b.set_position(k as u64);
        }
    };
    let pool = stream::pool(a.threads)?;
    let summary = pool.install(|| {
        climb::sim::run_trials(
            sc,
            kinds,
            a.seed,
            range.clone(),
            &progress,
            |t| match &mut out {
                Some(w) => w.line(&climb::report::trial_json(t)),
                None => Ok(()),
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
        std::fs::write(path, climb::report::trials_svg(sc, &summary))
            .with_context(|| format!("--svg: cannot write {}", path.display()))?;
    }
    let text = if a.json {
        format!(
            "{}\n",
            serde_json::to_string(&climb::report::trials_summary_json(
                &summary, a.seed, &range
            ))?
        )
    } else {
        climb::report::trials_summary_text(sc, &summary, a.seed)
    };
    stream::summary(&text, to_stdout)?;
    Ok(0)
}
