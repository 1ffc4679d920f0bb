//! `climb collide URDF [--base …] [--q …] [--holds HOLDS [--stance NAME]] [--margin M] --json`:
//! the collision query of one configuration. Exit 0 collision-free, 1 in collision.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::args::{base_pose, joint_coordinates, parse_named, parse_pose, RobotSource};
use climb::collision::{check_collisions, CollisionData, CollisionSettings, Environment};
use climb::collision::{CollisionModel, CollisionOptions};
use climb::model::ResourcePaths;
use climb::stance::IkSettings;
use climb::{Data, HoldSet, Stance};

/// Arguments of `climb collide`.
#[derive(Args, Debug)]
pub struct CollideArgs {
    #[command(flatten)]
    source: RobotSource,
    /// Base pose x,y,z,roll,pitch,yaw.
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    base: Option<String>,
    /// Joint positions NAME=VALUE,… (others at 0, or from --stance).
    #[arg(long, allow_hyphen_values = true, value_name = "NAME=VALUE,...")]
    q: Option<String>,
    /// A hold set whose `environment:` obstacles are checked too.
    #[arg(long, value_name = "HOLDS")]
    holds: Option<PathBuf>,
    /// A stance of the hold set (its base and joints; its end effectors may touch their
    /// holds' surfaces).
    #[arg(long, requires = "holds")]
    stance: Option<String>,
    /// Safety margin (m): closer than this counts as a collision (negative: a penetration
    /// up to |M| is allowed).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    margin: f64,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Runs `climb collide`.
pub fn run(a: CollideArgs) -> Result<i32> {
    let model = a.source.load()?;
    for w in &model.warnings {
        super::warn(w);
    }
    let cm = CollisionModel::new(
        &model,
        &CollisionOptions {
            resources: ResourcePaths::new(a.source.package_path.clone()),
            allowed: Vec::new(),
        },
    )?;
    let holds = match &a.holds {
        Some(p) => Some(HoldSet::from_file(p)?),
        None => None,
    };
    let env = match &holds {
        Some(h) => Environment::from_holds(h)?,
        None => Environment::default(),
    };
    let settings = CollisionSettings {
        margin: a.margin,
        ..Default::default()
    };
    settings.validate().context("--margin")?;
    let mut cd = CollisionData::new(&cm, &env);
    let (base, q, stance) = match (&a.stance, &holds) {
        (Some(name), Some(h)) => {
            let mut spec = h.stance(name)?.clone();
            if let Some(b) = &a.base {
                spec.base = Some(parse_pose("--base", b)?);
            }
            if let Some(qs) = &a.q {
                for (n, v) in parse_named("--q", qs)? {
                    spec.joints.retain(|(m, _)| *m != n);
                    spec.joints.push((n, v));
                }
            }
            let s = Stance::from_spec(&model, h, &spec, &IkSettings::default())?;
            cd.exclude_hold_surfaces(
                &model,
                &cm,
                &env,
                &s.contact_points(h),
                settings.hold_surface_tolerance,
            );
            (s.base, s.q.clone(), Some(s))
        }
        (Some(_), None) => bail!("--stance needs --holds"),
        _ => (
            base_pose(&model, a.base.as_deref())?,
            joint_coordinates(&model, "--q", a.q.as_deref())?,
            None,
        ),
    };
    let mut data = Data::new(&model);
    climb::forward_kinematics(&model, &mut data, &base, &q)?;
    check_collisions(&model, &cm, &env, &data, &settings, &mut cd)?;
    let query = climb::report::CollideQuery {
        model: &model,
        collision_model: &cm,
        environment: &env,
        result: &cd,
        margin: a.margin,
        stance: stance.as_ref(),
    };
    if a.json {
        super::emit_line(&serde_json::to_string(&climb::report::collide_json(
            &query,
        ))?)?;
    } else {
        super::emit(&climb::report::collide_text(&query))?;
    }
    Ok(if cd.hits.is_empty() { 0 } else { 1 })
}
