//! `climb check URDF HOLDS --stance NAME | --contacts LINK=HOLD,… [...]`: can the robot hold
//! the stance? Exit 0 feasible, 1 infeasible, 2 bad input, 3 solver failure.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};

use super::args::{parse_named, parse_pose, RobotSource};
use climb::check::{check_with, CheckSettings, Objective, Verdict};
use climb::collision::{CollisionModel, CollisionOptions};
use climb::collision::{CollisionSettings, Environment};
use climb::holds::StanceSpec;
use climb::model::ResourcePaths;
use climb::stance::IkSettings;
use climb::statics::{ConeMode, Method};
use climb::HoldSet;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum ConeArg {
    Pyramid,
    Exact,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum SolverArg {
    /// The warm simplex for pyramid and edge cones, the interior point for exact cones.
    Auto,
    /// clarabel's interior-point method (any program; the centre of a non-unique optimum).
    InteriorPoint,
    /// climb's warm-started simplex (pyramid cones only; a vertex of the optimum), as the
    /// controller solves it.
    Simplex,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
#[value(rename_all = "snake_case")]
enum ObjectiveArg {
    Margins,
    Torque,
    MinMaxTorqueRatio,
    MaxFrictionMargin,
}

/// The stance flags shared by `check`, `sweep` and `region`.
#[derive(Args, Debug)]
pub struct StanceFlags {
    /// A named stance of the hold set.
    #[arg(long, conflicts_with = "contacts")]
    stance: Option<String>,
    /// Contacts LINK=HOLD,… (end-effector link on hold id).
    #[arg(long, value_name = "LINK=HOLD,...")]
    contacts: Option<String>,
    /// Base pose x,y,z,roll,pitch,yaw or x,y,z,qx,qy,qz,qw (overrides the stance's), or
    /// `auto`: searched from the holds (the best margin within reach, collision-free).
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    base: Option<String>,
    /// Joint positions NAME=VALUE,… (override or add to the stance's; the rest of the contact
    /// limbs are solved by inverse kinematics).
    #[arg(long, allow_hyphen_values = true, value_name = "NAME=VALUE,...")]
    q: Option<String>,
}

impl StanceFlags {
    /// The stance spec of the flags, and whether `--base auto` was given.
    pub fn spec(&self, holds: &HoldSet) -> Result<(StanceSpec, bool)> {
        let mut spec = match (&self.stance, &self.contacts) {
            (Some(n), _) => holds.stance(n)?.clone(),
            (None, Some(c)) => {
                let mut contacts = Vec::new();
                for item in c.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let (l, h) = item
                        .split_once('=')
                        .with_context(|| format!("--contacts: '{item}' is not LINK=HOLD"))?;
                    contacts.push((l.trim().to_string(), h.trim().to_string()));
                }
                StanceSpec {
                    name: "cli".into(),
                    base: None,
                    contacts,
                    joints: Vec::new(),
                }
            }
            (None, None) => bail!("give --stance NAME or --contacts LINK=HOLD,..."),
        };
        let auto_base = self.base.as_deref().map(str::trim) == Some("auto");
        if let (Some(b), false) = (&self.base, auto_base) {
            spec.base = Some(parse_pose("--base", b)?);
        }
        if let Some(q) = &self.q {
            for (n, v) in parse_named("--q", q)? {
                spec.joints.retain(|(m, _)| *m != n);
                spec.joints.push((n, v));
            }
        }
        Ok((spec, auto_base))
    }

    /// The joints given by `--q` (a sweep holds these; the stance's own are its start).
    pub fn held_joints(&self) -> Result<Vec<(String, f64)>> {
        match &self.q {
            Some(q) => parse_named("--q", q),
            None => Ok(Vec::new()),
        }
    }
}

/// The check flags shared by `check` and `sweep`.
#[derive(Args, Debug)]
pub struct CheckFlags {
    /// Torque limit for every joint (N·m), overriding URDF effort and sidecar.
    #[arg(long = "torque-limit", value_name = "V", allow_hyphen_values = true)]
    torque_limit: Option<f64>,
    /// Weight W of the friction-cone centering term J2 (0: J1 alone).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "W",
        allow_hyphen_values = true
    )]
    centering: f64,
    /// Friction cones: the holds' pyramids (default as written) or exact circular cones.
    #[arg(long, value_enum)]
    cone: Option<ConeArg>,
    /// The solver of the force programs (auto: the warm simplex for pyramid and edge cones,
    /// the interior point for exact cones).
    #[arg(long, value_enum, default_value = "auto")]
    solver: SolverArg,
    /// What to optimise among the force distributions that hold the stance (margins: the
    /// smallest max torque ratio, then the largest friction margin, then J1; torque: the
    /// paper's J1 + W·J2 alone).
    #[arg(long, value_enum, default_value = "margins")]
    objective: ObjectiveArg,
    /// Skip the collision check of the stance.
    #[arg(long)]
    no_collision: bool,
    /// Collision safety margin (m): closer than this counts as a collision (negative: a
    /// penetration up to |M| is allowed).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    margin: f64,
}

impl CheckFlags {
    /// The check settings of the flags, their numbers checked and named by flag.
    pub fn settings(&self) -> Result<CheckSettings> {
        climb::statics::Variant::Torque {
            centering: self.centering,
        }
        .validate()
        .context("--centering")?;
        let limit = climb::statics::ProgramSettings {
            torque_limit: self.torque_limit,
            ..Default::default()
        };
        limit.validate().context("--torque-limit")?;
        let margin = CollisionSettings {
            margin: self.margin,
            ..Default::default()
        };
        margin.validate().context("--margin")?;
        let mut settings = CheckSettings {
            objective: match self.objective {
                ObjectiveArg::Margins => Objective::Margins,
                ObjectiveArg::Torque => Objective::Torque,
                ObjectiveArg::MinMaxTorqueRatio => Objective::MinMaxTorqueRatio,
                ObjectiveArg::MaxFrictionMargin => Objective::MaxFrictionMargin,
            },
            centering: self.centering,
            ..Default::default()
        };
        settings.program.torque_limit = self.torque_limit;
        settings.program.cone = match self.cone {
            None => ConeMode::AsWritten,
            Some(ConeArg::Pyramid) => ConeMode::Pyramid,
            Some(ConeArg::Exact) => ConeMode::Exact,
        };
        settings.program.method = match self.solver {
            SolverArg::Auto => Method::Auto,
            SolverArg::InteriorPoint => Method::InteriorPoint,
            SolverArg::Simplex => Method::Simplex,
        };
        settings.collision = (!self.no_collision).then(|| CollisionSettings {
            margin: self.margin,
            ..Default::default()
        });
        Ok(settings)
    }

    /// The collision model and environment, built once (`None` with `--no-collision` or a
    /// robot without collision shapes).
    pub fn collision(
        &self,
        model: &climb::Model,
        holds: &HoldSet,
        source: &RobotSource,
    ) -> Result<Option<(CollisionModel, Environment)>> {
        if self.no_collision {
            return Ok(None);
        }
        let opts = CollisionOptions {
            resources: ResourcePaths::new(source.package_path.clone()),
            allowed: Vec::new(),
        };
        climb::collision::geometry(model, holds, &opts)
            .context("collision check of the stance (skip it with --no-collision)")
    }
}

/// Arguments of `climb check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    source: RobotSource,
    /// The hold set (YAML).
    holds: PathBuf,
    #[command(flatten)]
    stance: StanceFlags,
    #[command(flatten)]
    flags: CheckFlags,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
    /// Write the force program (J1 + W·J2) in CPLEX LP format to FILE (for GLPK, HiGHS).
    #[arg(long = "export-lp", value_name = "FILE")]
    export_lp: Option<PathBuf>,
    /// Draw the stance (front and side views) as SVG to FILE.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Re-check every step of the plan file PLAN (made by `climb plan --out`) instead of a
    /// stance: exit 0 when every step holds, 1 when one does not.
    #[arg(long, value_name = "PLAN", conflicts_with_all = ["export_lp", "svg"])]
    plan: Option<PathBuf>,
}

/// `climb check … --plan PLAN`: every step re-checked (`climb::plan::verify`).
fn run_plan(a: &CheckArgs, plan: &std::path::Path) -> Result<i32> {
    let settings = a.flags.settings()?;
    let (model, holds) = load(&a.source, &a.holds)?;
    let pf = climb::plan::read_plan(plan, &model, &holds)?;
    let collision = a.flags.collision(&model, &holds, &a.source)?;
    let checks = climb::plan::verify(
        &model,
        &holds,
        &pf.plan,
        &settings,
        collision.as_ref().map(|(c, e)| (c, e)),
    )?;
    let ok = checks.iter().all(|c| c.holds());
    let ratio = |r: &climb::check::CheckReport| r.min_max_torque_ratio.unwrap_or(f64::INFINITY);
    if a.json {
        let num = |v: f64| {
            if v.is_finite() {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        let steps: Vec<serde_json::Value> = pf
            .plan
            .steps
            .iter()
            .zip(&checks)
            .map(|(s, c)| {
                serde_json::json!({
                    "limb": model.end_effector_name(s.limb_move.end_effector),
                    "from": holds.get(s.limb_move.from).id,
                    "to": holds.get(s.limb_move.to).id,
                    "holds": c.holds(),
                    "before": {"feasible": c.before.feasible(), "min_max_torque_ratio": num(ratio(&c.before)), "collisions": c.before.collisions.len()},
                    "during": {"min_max_torque_ratio": num(c.during.0), "sample": c.during.1},
                    "after": {"feasible": c.after.feasible(), "min_max_torque_ratio": num(ratio(&c.after)), "collisions": c.after.collisions.len()},
                })
            })
            .collect();
        let doc =
            serde_json::json!({"plan": plan.display().to_string(), "holds": ok, "steps": steps});
        super::emit_line(&serde_json::to_string(&doc)?)?;
    } else {
        let mut out = format!(
            "plan {} ({} steps) on {}: {}\n  step  limb          from -> to            before         during (worst sample)   after\n",
            plan.display(),
            checks.len(),
            a.holds.display(),
            if ok { "EVERY STEP HOLDS" } else { "A STEP DOES NOT HOLD" }
        );
        for (k, (s, c)) in pf.plan.steps.iter().zip(&checks).enumerate() {
            let show = |r: &climb::check::CheckReport| {
                format!(
                    "{} {:.3}{}",
                    if r.feasible() { "ok" } else { "NO" },
                    ratio(r),
                    if r.collisions.is_empty() {
                        ""
                    } else {
                        " collides"
                    }
                )
            };
            out.push_str(&format!(
                "  {:>4}  {:<12}  {:<8} -> {:<8}  {:<13}  {:.3} (sample {:>3})     {}{}\n",
                k + 1,
                model.end_effector_name(s.limb_move.end_effector),
                holds.get(s.limb_move.from).id,
                holds.get(s.limb_move.to).id,
                show(&c.before),
                c.during.0,
                c.during.1,
                show(&c.after),
                if c.holds() { "" } else { "   <- does not hold" }
            ));
        }
        super::emit(&out)?;
    }
    Ok(if ok { 0 } else { 1 })
}

/// Loads the robot and hold set, saying their warnings.
pub fn load(source: &RobotSource, holds: &std::path::Path) -> Result<(climb::Model, HoldSet)> {
    let model = source.load()?;
    for w in &model.warnings {
        super::warn(w);
    }
    let set = HoldSet::from_file(holds)?;
    for w in &set.warnings {
        super::warn(&format!("{}: {w}", holds.display()));
    }
    Ok((model, set))
}

/// Runs `climb check`.
pub fn run(a: CheckArgs) -> Result<i32> {
    if let Some(plan) = &a.plan {
        return run_plan(&a, plan);
    }
    // The numbers of the flags, checked by the library and named here by their flags.
    let settings = a.flags.settings()?;
    let (model, holds) = load(&a.source, &a.holds)?;
    let (spec, auto_base) = a.stance.spec(&holds)?;
    // Collision model and environment, built once: the inverse kinematics prefers
    // collision-free solutions and the check reports what still collides.
    let collision = a.flags.collision(&model, &holds, &a.source)?;
    let stance = match &collision {
        _ if auto_base => super::auto_base(
            &model,
            &holds,
            &spec,
            &settings,
            collision.as_ref().map(|(c, e)| (c, e)),
            a.json,
        )?,
        _ => climb::check::balanced_stance(
            &model,
            &holds,
            &spec,
            &IkSettings::default(),
            &settings,
            collision.as_ref().map(|(c, e)| (c, e)),
            16,
        )?,
    };
    let report = check_with(
        &model,
        &holds,
        &stance,
        &settings,
        collision.as_ref().map(|(c, e)| (c, e)),
    )?;
    if let Some(path) = &a.export_lp {
        let mut buf = Vec::new();
        climb::check::write_lp(
            &model,
            &holds,
            &stance,
            &settings,
            &mut buf,
            &format!(
                "climb force program (J1 + W*J2, W = {}) of stance '{}' of {} for robot '{}'",
                settings.centering,
                stance.name,
                a.holds.display(),
                model.name
            ),
        )
        .context("--export-lp")?;
        std::fs::write(path, buf)
            .with_context(|| format!("--export-lp: cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.svg {
        let svg = climb::report::stance_svg(&model, &holds, &stance, &report);
        std::fs::write(path, svg)
            .with_context(|| format!("--svg: cannot write {}", path.display()))?;
    }
    if a.json {
        let doc = climb::report::check_json(&model, &holds, &stance, &settings, &report);
        super::emit_line(&serde_json::to_string(&doc)?)?;
    } else {
        super::emit(&climb::report::check_text(
            &model, &holds, &stance, &settings, &report,
        ))?;
    }
    Ok(match report.verdict {
        Verdict::Feasible => 0,
        Verdict::Infeasible => 1,
        Verdict::SolverFailure(_) => 3,
    })
}
