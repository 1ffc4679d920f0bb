//! `climb plan URDF HOLDS --stance NAME | --contacts … --goal GOAL [--json]`: a climb's
//! plan over the stance graph (`climb::plan::plan_climb`). Exit 0 with a plan, 1 when none
//! was found (the furthest node and what blocked it), 2 bad input. `--out FILE` writes the
//! plan file (`climb::plan::plan_yaml`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use super::args::RobotSource;
use super::check::{load, CheckFlags, StanceFlags};
use climb::plan::{Goal, PlanSettings};

/// Arguments of `climb plan`.
#[derive(Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    source: RobotSource,
    /// The hold set (YAML).
    holds: PathBuf,
    #[command(flatten)]
    stance: StanceFlags,
    #[command(flatten)]
    flags: CheckFlags,
    /// What to reach: height=H (the chassis, m along −gravity), height=H@LINK (that end
    /// effector's hold), holds=HOLD,LINK:HOLD,… or stance=NAME.
    #[arg(long, value_name = "GOAL")]
    goal: String,
    /// A valid stance's min-max torque ratio is at most 1 − this.
    #[arg(
        long,
        default_value_t = 0.2,
        value_name = "M",
        allow_hyphen_values = true
    )]
    torque_margin: f64,
    /// Every friction coefficient times this in the planner's force programs (CFC's friction
    /// margin).
    #[arg(
        long,
        default_value_t = 0.8,
        value_name = "S",
        allow_hyphen_values = true
    )]
    friction_scale: f64,
    /// How far (m) every stance's centre of mass stays inside its friction-only support
    /// region (friction scaled), before, during and after each step (0: not checked).
    #[arg(
        long,
        default_value_t = 0.01,
        value_name = "M",
        allow_hyphen_values = true
    )]
    support_margin: f64,
    /// How far every contact limb stays from a kinematic singularity: the smallest singular
    /// value of its contact Jacobian over its own joints, over the limb's length, at least
    /// this in every stance and shift sample (0: not checked; e.g. 0.1 keeps limbs off full
    /// stretch).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "M",
        allow_hyphen_values = true
    )]
    singularity_margin: f64,
    /// When the search with the chassis in the start's plane finds no plan, a second one
    /// places a step's chassis up to this far (m) off that plane where no position in it
    /// holds the step with margin (each step tries the plane first, and each limb keeps its
    /// place across the wall too, and along it relative to the chassis or to the holds'
    /// centroid; 0: no second search, the chassis keeps its distance from the wall).
    #[arg(
        long,
        default_value_t = 0.05,
        value_name = "M",
        allow_hyphen_values = true
    )]
    off_plane: f64,
    /// Lift-off and approach distance (m).
    #[arg(
        long,
        default_value_t = 0.02,
        value_name = "M",
        allow_hyphen_values = true
    )]
    lift: f64,
    /// How much of each approach comes straight down the new hold's normal (m; at most the
    /// lift): a hold up to this much higher than believed is still met from above.
    #[arg(
        long,
        default_value_t = 0.015,
        value_name = "M",
        allow_hyphen_values = true
    )]
    descent: f64,
    /// How far inside its position limits every joint of the plan stays (rad or m): room for
    /// the tracking errors and displaced holds of a simulator or robot that enforces them.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "M",
        allow_hyphen_values = true
    )]
    limit_margin: f64,
    /// Candidate steps tried per node (those toward the goal, the shortest moves first);
    /// doubled for a new search when one tries every step from the nodes it reached without
    /// a plan.
    #[arg(long, default_value_t = 4, value_name = "N")]
    branching: usize,
    /// Weight of the A* heuristic (1: plain A*, the fewest steps; larger: greedier, fewer
    /// nodes expanded).
    #[arg(
        long,
        default_value_t = 8.0,
        value_name = "W",
        allow_hyphen_values = true
    )]
    weight: f64,
    /// Nodes expanded at most.
    #[arg(long, default_value_t = 500, value_name = "N")]
    max_nodes: usize,
    /// Seconds of search at most.
    #[arg(
        long,
        default_value_t = 180.0,
        value_name = "S",
        allow_hyphen_values = true
    )]
    max_time: f64,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
    /// Write the plan file (YAML) that `climb sim` runs and `climb check --plan` re-verifies.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Draw the plan (SVG): the wall with every hold, each step's stance and limb path, and
    /// per step its worst torque ratio and least support margin (written only with a plan).
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// `target` as a path relative to the folder `dir` (both made absolute first); `target`
/// made absolute when they share no root.
fn relative(target: &Path, dir: &Path) -> Result<String> {
    let t = std::fs::canonicalize(target)
        .with_context(|| format!("cannot resolve {}", target.display()))?;
    let d =
        std::fs::canonicalize(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    let (tc, dc): (Vec<_>, Vec<_>) = (t.components().collect(), d.components().collect());
    let common = tc.iter().zip(&dc).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return Ok(t.display().to_string());
    }
    let mut out = PathBuf::new();
    for _ in common..dc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    Ok(out.display().to_string())
}

/// Runs `climb plan`.
pub fn run(a: PlanArgs) -> Result<i32> {
    let check = a.flags.settings()?;
    let (model, holds) = load(&a.source, &a.holds)?;
    let (spec, auto_base) = a.stance.spec(&holds)?;
    let collision = a.flags.collision(&model, &holds, &a.source)?;
    let geometry = collision.as_ref().map(|(c, e)| (c, e));
    let start = match geometry {
        // The start's base searched from its holds as `climb check --base auto` does.
        _ if auto_base => super::auto_base(&model, &holds, &spec, &check, geometry, a.json)?,
        Some((cm, env)) => climb::check::collision_free_stance(
            &model,
            &holds,
            &spec,
            &Default::default(),
            cm,
            env,
            16,
        )?,
        None => climb::Stance::from_spec(&model, &holds, &spec, &Default::default())?,
    };
    let goal = Goal::parse(&model, &holds, &a.goal)?;
    let settings = PlanSettings {
        program: check.program.clone(),
        torque_margin: a.torque_margin,
        friction_scale: a.friction_scale,
        support_margin: a.support_margin,
        singularity_margin: a.singularity_margin,
        off_plane: a.off_plane,
        limb_move: climb::plan::LimbMoveSettings {
            lift: a.lift,
            descent: a.descent,
            limit_margin: a.limit_margin,
            ..Default::default()
        },
        branching: a.branching,
        weight: a.weight,
        max_nodes: a.max_nodes,
        max_time: a.max_time,
        ..Default::default()
    };
    let r = climb::plan::plan_climb(&model, &holds, &start, &goal, &settings, geometry)?;
    let described = goal.describe(&model, &holds);
    match r {
        Ok(plan) => {
            if let Some(out) = &a.out {
                let dir = match out.parent() {
                    Some(p) if !p.as_os_str().is_empty() => p,
                    _ => Path::new("."),
                };
                let text = climb::plan::plan_yaml(
                    &model,
                    &holds,
                    &plan,
                    &relative(&a.source.urdf, dir)?,
                    &relative(&a.holds, dir)?,
                    check.program.torque_limit,
                    &Default::default(),
                )?;
                std::fs::write(out, text)
                    .with_context(|| format!("--out: cannot write {}", out.display()))?;
            }
            if let Some(svg) = &a.svg {
                std::fs::write(svg, climb::report::plan_svg(&model, &holds, &plan))
                    .with_context(|| format!("--svg: cannot write {}", svg.display()))?;
            }
            if a.json {
                let doc = climb::report::plan_json(&model, &holds, &plan);
                super::emit_line(&serde_json::to_string(&doc)?)?;
            } else {
                super::emit(&climb::report::plan_text(&model, &holds, &plan))?;
            }
            Ok(0)
        }
        Err(none) => {
            if a.json {
                let doc = climb::report::no_plan_json(&model, &holds, &described, &none);
                super::emit_line(&serde_json::to_string(&doc)?)?;
            } else {
                super::emit(&climb::report::no_plan_text(
                    &model, &holds, &described, &none,
                ))?;
            }
            Ok(1)
        }
    }
}
