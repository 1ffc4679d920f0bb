//! `climb collide URDF [--base …] [--q …] [--holds HOLDS [--stance NAME]] [--margin M] --json`:
//! the collision query of one configuration. Exit 0 collision-free, 1 in collision.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use serde_json::{json, Value};

use super::args::{base_pose, joint_coordinates, parse_list, parse_named, RobotSource};
use climb::collision::{
    check_collisions, other_name, CollisionData, CollisionSettings, Environment, Other,
};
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
    /// Safety margin (m): closer than this counts as a collision.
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
        eprintln!("climb: warning: {w}");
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
    let mut cd = CollisionData::new(&cm, &env);
    let (base, q, stance) = match (&a.stance, &holds) {
        (Some(name), Some(h)) => {
            let mut spec = h.stance(name)?.clone();
            if let Some(b) = &a.base {
                let v = parse_list("--base", b, 6)?;
                spec.base = Some([v[0], v[1], v[2], v[3], v[4], v[5]]);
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
    let name = |o: &Other| other_name(&model, &env, o).to_string();
    let hits: Vec<Value> = cd
        .hits
        .iter()
        .map(|h| {
            json!({
                "a": model.links[h.a.idx()].name,
                "b": name(&h.b),
                "depth": -h.distance,
                "distance": h.distance,
                "kind": if matches!(h.b, Other::Link(_)) { "self" } else { "environment" },
                "point_a": [h.point_a.x, h.point_a.y, h.point_a.z],
                "point_b": [h.point_b.x, h.point_b.y, h.point_b.z],
            })
        })
        .collect();
    let disabled: Vec<Value> = cm
        .disabled
        .iter()
        .map(|(x, y, r)| json!({"a": model.links[x.idx()].name, "b": model.links[y.idx()].name, "reason": r.as_str()}))
        .collect();
    let min = if cd.min_distance.is_finite() {
        json!(cd.min_distance)
    } else {
        Value::Null
    };
    let closest = cd.closest.map(
        |h| json!({"a": model.links[h.a.idx()].name, "b": name(&h.b), "distance": h.distance}),
    );
    let code = if cd.hits.is_empty() { 0 } else { 1 };
    if a.json {
        let doc = json!({
            "collisions": hits,
            "min_distance": min,
            "closest": closest,
            "margin": a.margin,
            "shapes": cm.shapes.len(),
            "pairs_checked": cd.pairs_checked,
            "exact_tests": cd.exact_tests,
            "disabled_pairs": disabled,
            "excluded": cd.excluded.iter().map(|(l, o)| json!({"a": model.links[l.idx()].name, "b": env.obstacles[*o].name, "reason": "hold_surface"})).collect::<Vec<_>>(),
            "stance": stance.as_ref().map(|s| s.name.clone()),
        });
        println!("{}", serde_json::to_string(&doc)?);
        return Ok(code);
    }
    println!(
        "robot '{}': {} collision shapes on {} links, {} pairs checked ({} exact tests), {} obstacles",
        model.name,
        cm.shapes.len(),
        {
            let mut l: Vec<_> = cm.shapes.iter().map(|s| s.link).collect();
            l.dedup();
            l.len()
        },
        cd.pairs_checked,
        cd.exact_tests,
        env.obstacles.len()
    );
    if cd.hits.is_empty() {
        println!("  collision-free (margin {} m)", a.margin);
    } else {
        println!("  IN COLLISION:");
        for h in &cd.hits {
            println!(
                "    {:<18} × {:<18} depth {:.4} m",
                model.links[h.a.idx()].name,
                name(&h.b),
                -h.distance
            );
        }
    }
    if let Some(h) = &cd.closest {
        println!(
            "  closest pair: {} × {} at {:.4} m",
            model.links[h.a.idx()].name,
            name(&h.b),
            h.distance
        );
    }
    let touching: Vec<_> = cm
        .disabled
        .iter()
        .filter(|d| d.2 == climb::collision::PairReason::TouchAtZero)
        .collect();
    println!("  pairs not checked: {} adjacent, {} touching at the zero configuration, {} allowed by the sidecar",
        cm.disabled.iter().filter(|d| d.2 == climb::collision::PairReason::Adjacent).count(),
        touching.len(),
        cm.disabled.iter().filter(|d| d.2 == climb::collision::PairReason::Allowed).count());
    if !touching.is_empty() {
        println!("  touching at the zero configuration (disabled, as an SRDF would; to keep them disabled explicitly, add to the sidecar):");
        println!("    allowed_collisions:");
        for (x, y, _) in touching {
            println!(
                "      - [{}, {}]",
                model.links[x.idx()].name,
                model.links[y.idx()].name
            );
        }
    }
    Ok(code)
}
