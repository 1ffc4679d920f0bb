//! `climb sim SCENARIO [--controller cfc|joint] [--compare] [--csv FILE] [--svg FILE] [--json]`.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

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
    /// The controller to run.
    #[arg(long, value_enum, default_value = "cfc")]
    controller: Which,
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
}

/// Runs `climb sim`.
pub fn run(a: SimArgs) -> Result<i32> {
    let mut sc = Scenario::from_file(&a.scenario)?;
    if let Some(d) = a.duration {
        sc = sc.with_duration(d).context("--duration")?;
    }
    let kinds: Vec<ControllerKind> = if a.compare {
        vec![ControllerKind::Cfc, ControllerKind::Joint]
    } else {
        vec![match a.controller {
            Which::Cfc => ControllerKind::Cfc,
            Which::Joint => ControllerKind::Joint,
        }]
    };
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
        std::fs::write(path, climb::report::sim_svg(&sc, &results))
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
