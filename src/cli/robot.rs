//! `climb robot URDF [--json]`: what ROS's check_urdf prints, but about limbs.

use anyhow::Result;
use clap::Args;
use serde_json::{json, Value};

use super::args::RobotSource;
use climb::model::{Coordinate, JointKind};
use climb::Model;

/// Arguments of `climb robot`.
#[derive(Args, Debug)]
pub struct RobotArgs {
    #[command(flatten)]
    source: RobotSource,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

fn finite(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn joint_json(model: &Model, j: &climb::model::Joint) -> Value {
    let mut o = json!({
        "name": j.name,
        "type": j.kind.as_str(),
        "axis": [j.axis.x, j.axis.y, j.axis.z],
        "lower": finite(j.lower),
        "upper": finite(j.upper),
        "velocity": finite(j.velocity),
        "effort": j.effort,
    });
    if let Coordinate::Mimic {
        source,
        multiplier,
        offset,
        ..
    } = j.coordinate
    {
        o["mimic"] = json!({"joint": model.joints[source.idx()].name, "multiplier": multiplier, "offset": offset});
    }
    if j.reversed {
        o["reversed"] = json!(true);
    }
    o
}

/// Runs `climb robot`.
pub fn run(a: RobotArgs) -> Result<i32> {
    let model = a.source.load()?;
    for w in &model.warnings {
        eprintln!("climb: warning: {w}");
    }
    let base_link = &model.links[0].name;
    if a.json {
        let ees: Vec<Value> = model
            .end_effectors
            .iter()
            .map(|e| {
                json!({
                    "link": model.links[e.link.idx()].name,
                    "offset": [e.offset.x, e.offset.y, e.offset.z],
                    "limb": e.limb.iter().map(|j| model.joints[j.idx()].name.clone()).collect::<Vec<_>>(),
                })
            })
            .collect();
        let doc = json!({
            "name": model.name,
            "file": model.source.display().to_string(),
            "base": {"type": model.base.kind(), "link": base_link, "coordinates": model.base.coordinate_names()},
            "mass": model.mass,
            "links": model.links.len(),
            "nq": model.nq(),
            "nv": model.nv(),
            "joints": model.joints.iter().map(|j| joint_json(&model, j)).collect::<Vec<_>>(),
            "fixed_joints": model.fixed_joints,
            "end_effectors": ees,
            "warnings": model.warnings,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(0);
    }
    println!("robot '{}' ({})", model.name, model.source.display());
    println!(
        "  base: {} at link '{}' ({} velocity coordinates)",
        model.base.kind(),
        base_link,
        model.base.nv()
    );
    println!(
        "  mass: {:.4} kg   links: {}   joint coordinates: {}   fixed joints: {}",
        model.mass,
        model.links.len(),
        model.nq(),
        model.fixed_joints.len()
    );
    println!("  limbs: {}", model.end_effectors.len());
    let mut in_limb = vec![false; model.joints.len()];
    for e in &model.end_effectors {
        let l = &model.links[e.link.idx()];
        let off = if e.offset.norm() > 0.0 {
            format!(" + offset [{} {} {}]", e.offset.x, e.offset.y, e.offset.z)
        } else {
            String::new()
        };
        println!(
            "    end effector '{}' (contact at the link origin{off})",
            l.name
        );
        for j in &e.limb {
            in_limb[j.idx()] = true;
            println!("      {}", describe(&model, &model.joints[j.idx()]));
        }
    }
    let others: Vec<&climb::model::Joint> = model
        .joints
        .iter()
        .enumerate()
        .filter(|(i, _)| !in_limb[*i])
        .map(|(_, j)| j)
        .collect();
    if !others.is_empty() {
        println!("  joints in no limb: {}", others.len());
        for j in others {
            println!("      {}", describe(&model, j));
        }
    }
    Ok(0)
}

fn describe(model: &Model, j: &climb::model::Joint) -> String {
    let unit = if j.kind == JointKind::Prismatic {
        ("m", "N")
    } else {
        ("rad", "N·m")
    };
    let range = if j.lower.is_finite() || j.upper.is_finite() {
        format!("[{:.3}, {:.3}] {}", j.lower, j.upper, unit.0)
    } else {
        "unbounded".to_string()
    };
    let effort = match j.effort {
        Some(e) => format!("effort {e} {}", unit.1),
        None => "effort unlimited".into(),
    };
    let mimic = match j.coordinate {
        Coordinate::Mimic {
            source,
            multiplier,
            offset,
            ..
        } => format!(
            "  mimics '{}' (×{multiplier} + {offset})",
            model.joints[source.idx()].name
        ),
        _ => String::new(),
    };
    format!(
        "{:<20} {:<10} axis [{:.3} {:.3} {:.3}]  {range}  {effort}{mimic}",
        j.name,
        j.kind.as_str(),
        j.axis.x,
        j.axis.y,
        j.axis.z
    )
}
