//! The reports of `climb region`: JSON, text and the SVG of both regions over the stance
//! seen against gravity.

use serde_json::{json, Value};

use super::json::{num, v3};
use crate::holds::HoldSet;
use crate::model::Model;
use crate::region::{Region, RegionStatus, Regions};
use crate::stance::Stance;

fn status(s: RegionStatus) -> &'static str {
    match s {
        RegionStatus::Found => "found",
        RegionStatus::Empty => "empty",
        RegionStatus::SolverFailure => "solver_failure",
    }
}

fn region_json(rs: &Regions, r: &Region) -> Value {
    let pts = |v: &[[f64; 2]]| {
        v.iter()
            .map(|p| json!([num(p[0]), num(p[1])]))
            .collect::<Vec<_>>()
    };
    json!({
        "status": status(r.status),
        "vertices": pts(&r.vertices),
        "vertices_world": r.vertices.iter().map(|p| v3(&rs.world(*p))).collect::<Vec<_>>(),
        "outer": pts(&r.outer),
        "area": num(r.area),
        "outer_area": num(r.outer_area),
        "margin": if r.status == RegionStatus::Found { num(r.margin) } else { Value::Null },
        "bounded": r.bounded,
        "lps": r.lps,
    })
}

/// The JSON document of `climb region --json`: `{"origin": [x,y,z], "axes": [[..],[..]],
/// "torque_limited": REGION, "friction_only": REGION, "robot", "holds", "stance"}`, REGION
/// `{"status": "found"|"empty"|"solver_failure", "vertices": [[a,b],...] (plane
/// coordinates, m, counter-clockwise against gravity), "vertices_world", "outer", "area",
/// "outer_area", "margin" (m; positive: the stance's CoM inside; null unless found),
/// "bounded", "lps"}`.
pub fn region_json_doc(model: &Model, holds: &HoldSet, stance: &Stance, r: &Regions) -> Value {
    json!({
        "robot": model.name,
        "holds": holds.file.display().to_string(),
        "stance": stance.name,
        "origin": v3(&r.origin),
        "axes": [v3(&r.axes[0]), v3(&r.axes[1])],
        "torque_limited": region_json(r, &r.torque_limited),
        "friction_only": region_json(r, &r.friction_only),
    })
}

/// The human report.
pub fn region_text(model: &Model, stance: &Stance, r: &Regions) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "support regions of stance '{}' of {} (centre of mass at [{:.4}, {:.4}, {:.4}], plane normal to gravity)",
        stance.name, model.name, r.origin.x, r.origin.y, r.origin.z
    );
    for (name, g) in [
        ("torque-limited", &r.torque_limited),
        ("friction-only", &r.friction_only),
    ] {
        match g.status {
            RegionStatus::Found => {
                let _ = writeln!(
                    t,
                    "  {name}: {} vertices, area {:.5} m² (outer bound {:.5}), CoM {} by {:.1} mm{}; {} LPs",
                    g.vertices.len(),
                    g.area,
                    g.outer_area,
                    if g.margin >= 0.0 { "inside" } else { "outside" },
                    1e3 * g.margin.abs(),
                    if g.bounded { "" } else { " (cut at the shift bound: unbounded)" },
                    g.lps
                );
            }
            RegionStatus::Empty => {
                let _ = writeln!(t, "  {name}: empty (no centre-of-mass position holds)");
            }
            RegionStatus::SolverFailure => {
                let _ = writeln!(t, "  {name}: the solver failed (unknown)");
            }
        }
    }
    t
}

/// Both regions (torque-limited filled, friction-only outlined) in the plane normal to
/// gravity, over the stance: its holds, contact points, limbs (base to contacts) and centre
/// of mass.
pub fn region_svg(model: &Model, holds: &HoldSet, stance: &Stance, r: &Regions) -> String {
    use std::fmt::Write;
    let plane = |p: &crate::math::Vec3| {
        let d = p - r.origin;
        [d.dot(&r.axes[0]), d.dot(&r.axes[1])]
    };
    let contacts: Vec<[f64; 2]> = match stance.kinematics(model, holds) {
        Ok(data) => stance
            .contacts
            .iter()
            .map(|c| plane(&data.contact_positions[c.end_effector.idx()]))
            .collect(),
        Err(_) => Vec::new(),
    };
    let base = plane(&stance.base.translation.vector);
    let mut pts: Vec<[f64; 2]> = contacts.clone();
    pts.push(base);
    pts.push([0.0, 0.0]);
    for g in [&r.torque_limited, &r.friction_only] {
        pts.extend(g.vertices.iter().copied());
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3) * 1.15;
    let c = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let (w, pad) = (560.0, 40.0);
    let s = (w - 2.0 * pad) / span;
    let sx = |p: [f64; 2]| (w / 2.0 + (p[0] - c[0]) * s, w / 2.0 - (p[1] - c[1]) * s);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n",
        w + 50.0
    );
    let poly = |v: &[[f64; 2]]| {
        v.iter()
            .map(|p| {
                let (x, y) = sx(*p);
                format!("{x:.2},{y:.2}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    if r.friction_only.status == RegionStatus::Found {
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"#bbdefb\" fill-opacity=\"0.5\" stroke=\"#1e88e5\" stroke-width=\"1.5\" stroke-dasharray=\"5,3\"><title>friction-only region: {:.5} m²</title></polygon>",
            poly(&r.friction_only.vertices),
            r.friction_only.area
        );
    }
    if r.torque_limited.status == RegionStatus::Found {
        let _ = writeln!(
            svg,
            "<polygon points=\"{}\" fill=\"#a5d6a7\" fill-opacity=\"0.7\" stroke=\"#2e7d32\" stroke-width=\"2\"><title>torque-limited region: {:.5} m²</title></polygon>",
            poly(&r.torque_limited.vertices),
            r.torque_limited.area
        );
    }
    let (bx, by) = sx(base);
    for (k, p) in contacts.iter().enumerate() {
        let (x, y) = sx(*p);
        let name = model.end_effector_name(stance.contacts[k].end_effector);
        let _ = writeln!(
            svg,
            "<line x1=\"{bx:.2}\" y1=\"{by:.2}\" x2=\"{x:.2}\" y2=\"{y:.2}\" stroke=\"#424242\" stroke-width=\"1.5\"/><circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"5\" fill=\"#1565c0\"><title>{name} on {}</title></circle>",
            holds.get(stance.contacts[k].hold).id
        );
    }
    let (ox, oy) = sx([0.0, 0.0]);
    let _ = writeln!(
        svg,
        "<circle cx=\"{ox:.2}\" cy=\"{oy:.2}\" r=\"6\" fill=\"#d32f2f\"><title>centre of mass: margin {:.1} mm</title></circle>",
        1e3 * r.torque_limited.margin
    );
    let _ = writeln!(
        svg,
        "<text x=\"{pad}\" y=\"20\">support regions of '{}' ({}), seen against gravity; 10 cm = {:.0} px</text>",
        stance.name,
        model.name,
        0.1 * s
    );
    let _ = writeln!(
        svg,
        "<text x=\"{pad}\" y=\"{}\">green: torque-limited ({:.4} m²); blue dashed: friction only ({:.4} m²); red: centre of mass; blue dots: contacts</text>",
        w + 30.0,
        r.torque_limited.area,
        r.friction_only.area
    );
    svg + "</svg>\n"
}
