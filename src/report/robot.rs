//! The reports of `climb robot`: what ROS's check_urdf prints, but about limbs (JSON and
//! text).

use serde_json::{json, Value};

use super::json::num;
use crate::model::{ContactGeometry, Coordinate, Joint, JointKind, Model, SupportKind};

fn joint_json(model: &Model, j: &Joint) -> Value {
    let mut o = json!({
        "name": j.name,
        "type": j.kind.as_str(),
        "axis": [j.axis.x, j.axis.y, j.axis.z],
        "lower": num(j.lower),
        "upper": num(j.upper),
        "velocity": num(j.velocity),
        "effort": j.effort,
        "passive": j.effort == Some(0.0),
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

/// `"origin"`, `"offset"` or `"geometry"`: where an end effector's contact point comes from.
fn contact_kind(c: &ContactGeometry) -> &'static str {
    match c {
        ContactGeometry::Origin => "origin",
        ContactGeometry::Offset => "offset",
        ContactGeometry::Support(_) => "geometry",
    }
}

/// The shapes whose support point is the contact, in words (`sphere r 0.01`, …).
fn contact_shapes(c: &ContactGeometry) -> Vec<String> {
    let ContactGeometry::Support(shapes) = c else {
        return Vec::new();
    };
    shapes
        .iter()
        .map(|s| match &s.kind {
            SupportKind::Sphere(r) => format!("sphere r {r}"),
            SupportKind::Box(h) => format!("box {} × {} × {}", 2.0 * h.x, 2.0 * h.y, 2.0 * h.z),
            SupportKind::Cylinder(r, h) => format!("cylinder r {r} length {}", 2.0 * h),
            SupportKind::Capsule(r, h) => format!("capsule r {r} length {}", 2.0 * h),
            SupportKind::Hull(p) => format!("mesh hull of {} points", p.len()),
        })
        .collect()
}

/// The JSON document of `climb robot --json`.
pub fn robot_json(model: &Model) -> Value {
    let ees: Vec<Value> = model
        .end_effectors
        .iter()
        .filter(|e| e.surface.is_none_or(|s| s.index == 0))
        .map(|e| {
            if let Some(sp) = e.surface {
                let corners: Vec<Value> = model.end_effectors
                    [sp.first.idx()..sp.first.idx() + sp.count]
                    .iter()
                    .map(|c| json!([c.offset.x, c.offset.y, c.offset.z]))
                    .collect();
                return json!({
                    "link": model.links[e.link.idx()].name,
                    "offset": [0.0, 0.0, 0.0],
                    "limb": e.limb.iter().map(|j| model.joints[j.idx()].name.clone()).collect::<Vec<_>>(),
                    "contact": "surface",
                    "contact_shapes": [],
                    "surface": corners,
                });
            }
            json!({
                "link": model.links[e.link.idx()].name,
                "offset": [e.offset.x, e.offset.y, e.offset.z],
                "limb": e.limb.iter().map(|j| model.joints[j.idx()].name.clone()).collect::<Vec<_>>(),
                "contact": contact_kind(&e.contact),
                "contact_shapes": contact_shapes(&e.contact),
            })
        })
        .collect();
    json!({
        "name": model.name,
        "file": model.source.display().to_string(),
        "base": {"type": model.base.kind(), "link": model.links[0].name, "coordinates": model.base.coordinate_names()},
        "mass": model.mass,
        "links": model.links.len(),
        "nq": model.nq(),
        "nv": model.nv(),
        "joints": model.joints.iter().map(|j| joint_json(model, j)).collect::<Vec<_>>(),
        "fixed_joints": model.fixed_joints,
        "end_effectors": ees,
        "warnings": model.warnings,
    })
}

/// The text of `climb robot`: base, mass, each limb with its joints, joints in no limb.
pub fn robot_text(model: &Model) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "robot '{}' ({})", model.name, model.source.display());
    let _ = writeln!(
        s,
        "  base: {} at link '{}' ({} velocity coordinates)",
        model.base.kind(),
        model.links[0].name,
        model.base.nv()
    );
    let _ = writeln!(
        s,
        "  mass: {:.4} kg   links: {}   joint coordinates: {}   fixed joints: {}",
        model.mass,
        model.links.len(),
        model.nq(),
        model.fixed_joints.len()
    );
    let _ = writeln!(
        s,
        "  limbs: {}",
        model
            .end_effectors
            .iter()
            .filter(|e| e.surface.is_none_or(|p| p.index == 0))
            .count()
    );
    let mut in_limb = vec![false; model.joints.len()];
    for e in &model.end_effectors {
        if e.surface.is_some_and(|s| s.index > 0) {
            continue;
        }
        let l = &model.links[e.link.idx()];
        let contact = match &e.contact {
            _ if e.surface.is_some() => {
                let sp = e.surface.expect("checked");
                let corners: Vec<String> = model.end_effectors
                    [sp.first.idx()..sp.first.idx() + sp.count]
                    .iter()
                    .map(|c| format!("[{} {} {}]", c.offset.x, c.offset.y, c.offset.z))
                    .collect();
                format!(
                    "surface contact: a cone at each of {} corners {}",
                    sp.count,
                    corners.join(" ")
                )
            }
            ContactGeometry::Origin => "contact at the link origin: no collision geometry".into(),
            ContactGeometry::Offset => format!(
                "contact at the sidecar's point [{} {} {}] of the link",
                e.offset.x, e.offset.y, e.offset.z
            ),
            ContactGeometry::Support(_) => format!(
                "contact where its collision geometry meets the hold: {}",
                contact_shapes(&e.contact).join(", ")
            ),
        };
        let _ = writeln!(s, "    end effector '{}' ({contact})", l.name);
        for j in &e.limb {
            in_limb[j.idx()] = true;
            let _ = writeln!(s, "      {}", describe(model, &model.joints[j.idx()]));
        }
    }
    let others: Vec<&Joint> = model
        .joints
        .iter()
        .enumerate()
        .filter(|(i, _)| !in_limb[*i])
        .map(|(_, j)| j)
        .collect();
    if !others.is_empty() {
        let _ = writeln!(s, "  joints in no limb: {}", others.len());
        for j in others {
            let _ = writeln!(s, "      {}", describe(model, j));
        }
    }
    s
}

fn describe(model: &Model, j: &Joint) -> String {
    let unit = if j.kind == JointKind::Prismatic {
        ("m", "N")
    } else {
        ("rad", "N·m")
    };
    let end = |v: f64| {
        if v.is_finite() {
            format!("{v:.3}")
        } else {
            "unbounded".to_string()
        }
    };
    let range = if j.lower.is_finite() || j.upper.is_finite() {
        format!("[{}, {}] {}", end(j.lower), end(j.upper), unit.0)
    } else {
        "unbounded".to_string()
    };
    let effort = match j.effort {
        Some(0.0) => "passive (no motor)".into(),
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

/// The automatic end-effector rule leaf by leaf (`climb robot --explain --json`'s `leaves`):
/// `[{"link", "chosen", "why"}]`.
pub fn leaves_json(model: &Model, leaves: &[crate::model::LeafChoice]) -> Value {
    Value::Array(
        leaves
            .iter()
            .map(|l| {
                json!({
                    "link": model.links()[l.link.idx()].name,
                    "chosen": l.chosen,
                    "why": l.why,
                })
            })
            .collect(),
    )
}

/// The same as text, saying first whether the end effectors in use are the rule's.
pub fn leaves_text(model: &Model, leaves: &[crate::model::LeafChoice]) -> String {
    use std::fmt::Write;
    let chosen: Vec<_> = leaves.iter().filter(|l| l.chosen).map(|l| l.link).collect();
    let in_use: Vec<_> = model.end_effectors().iter().map(|e| e.link).collect();
    let mut s = String::from("  automatic end-effector rule, leaf by leaf");
    if chosen != in_use {
        s.push_str(" (not in use: the sidecar or --end-effectors chose)");
    }
    s.push_str(":\n");
    for l in leaves {
        let _ = writeln!(
            s,
            "    {} '{}': {}",
            if l.chosen { "yes" } else { "no " },
            model.links()[l.link.idx()].name,
            l.why
        );
    }
    s
}
