//! The SVG picture of a stance (front and side views), opened in a browser.

use crate::check::{Cause, CheckReport, Verdict};
use crate::holds::HoldSet;
use crate::math::Vec3;
use crate::model::Model;
use crate::stance::Stance;

/// Colour of a usage ratio: green (0) through yellow to red (1), purple above the limit.
pub(super) fn usage_colour(u: Option<f64>) -> String {
    match u {
        None => "#888888".into(),
        Some(u) if u > 1.0 + 1e-9 => "#8e24aa".into(),
        Some(u) => {
            let u = u.clamp(0.0, 1.0);
            let (r, g) = if u < 0.5 {
                (510.0 * u, 200.0)
            } else {
                (255.0, 200.0 * (2.0 - 2.0 * u))
            };
            format!("#{:02x}{:02x}30", r as u8, g as u8)
        }
    }
}

/// An SVG picture of a stance: the robot (links as segments coloured by the torque usage
/// of the joint that moves them), the holds with their friction-cone edges, the contact
/// forces as arrows; a front view (looking at the holds' mean normal, gravity down) and a
/// side view. Open it in a browser.
pub fn stance_svg(model: &Model, holds: &HoldSet, stance: &Stance, report: &CheckReport) -> String {
    use std::fmt::Write;
    let mut data = crate::data::Data::new(model);
    data.set_contact_normals(
        stance
            .contacts
            .iter()
            .map(|c| (c.end_effector, holds.get(c.hold).normal)),
    );
    if let Err(e) = crate::kinematics::forward_kinematics(model, &mut data, &stance.base, &stance.q)
    {
        return format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"40\"><text x=\"10\" y=\"25\">stance '{}' cannot be drawn: {}</text></svg>\n",
            stance.name,
            e.to_string().replace('&', "&amp;").replace('<', "&lt;")
        );
    }
    let pts: Vec<Vec3> = model
        .links
        .iter()
        .enumerate()
        .map(|(i, _)| {
            crate::kinematics::world_from_link(model, &data, crate::model::LinkId(i as u32))
                .translation
                .vector
        })
        .collect();
    // Torque usage of the joint that moves each body.
    // (infeasible stances: the diagnosis's needs, over the limit)
    let usage_of_body = |b: usize| -> Option<f64> {
        let j = model.bodies[b].joint?;
        let c = model.joints[j.idx()].coordinate.index();
        if let Some(r) = report.joints.get(c) {
            return r.usage;
        }
        let name = &model.joints[model.coordinates[c].idx()].name;
        report.diagnosis.iter().find_map(|d| match &d.cause {
            Cause::TorqueLimit {
                joint,
                needed,
                limit,
            } if joint == name => Some(needed / limit),
            _ => None,
        })
    };
    // Front view: looking down the base's z axis (a climber's chassis faces its wall; on
    // the ground this is the top view, for a planar robot the plane), gravity up the page.
    let n = stance.base.rotation * Vec3::z();
    let g = if holds.gravity.norm() > 1e-9 {
        -holds.gravity.normalize()
    } else {
        Vec3::z()
    };
    let mut up = g - n * g.dot(&n);
    if up.norm() < 1e-6 {
        up = stance.base.rotation * Vec3::x();
    }
    let up = up.normalize();
    let d_front = -n;
    let right = d_front.cross(&up).normalize();
    let planar = model.base.plane_normal();
    let all_views = [("front", right, up), ("side", -n, up)];
    // A planar robot has one meaningful view: its plane.
    let views = if planar.is_some() {
        &all_views[..1]
    } else {
        &all_views[..]
    };
    let fmax = report
        .contacts
        .iter()
        .map(|c| c.force.norm())
        .fold(0.0, f64::max);
    let span = {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in pts
            .iter()
            .chain(stance.contacts.iter().map(|c| &holds.get(c.hold).position))
        {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        (hi - lo).amax().max(0.1)
    };
    let arrow = 0.35 * span / fmax.max(1e-9);
    let cone_len = 0.15 * span;
    let (w, h, pad) = (520.0, 520.0, 40.0);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">",
        2.0 * w,
        h + 70.0
    );
    let verdict = match &report.verdict {
        Verdict::Feasible => "feasible",
        Verdict::Infeasible => "INFEASIBLE",
        Verdict::SolverFailure(_) => "solver failure",
    };
    let _ = writeln!(
        svg,
        "<rect width=\"100%\" height=\"100%\" fill=\"white\"/><text x=\"10\" y=\"20\" font-size=\"15\">{} on {} — stance '{}': {verdict}{}</text>",
        model.name,
        holds.file.display(),
        stance.name,
        report.min_max_torque_ratio.map(|r| format!(", min max torque ratio {r:.3}")).unwrap_or_default()
    );
    for (vi, (title, u, v)) in views.iter().enumerate() {
        let ox = vi as f64 * w;
        // Bounding box in this view.
        let mut all: Vec<(f64, f64)> = pts.iter().map(|p| (p.dot(u), p.dot(v))).collect();
        for (i, c) in stance.contacts.iter().enumerate() {
            let hp = holds.get(c.hold).position;
            all.push((hp.dot(u), hp.dot(v)));
            let tip = hp + holds.get(c.hold).normal * cone_len;
            all.push((tip.dot(u), tip.dot(v)));
            if let Some(r) = report.contacts.get(i) {
                let tip = r.position + r.force * arrow;
                all.push((tip.dot(u), tip.dot(v)));
            }
        }
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (x, y) in &all {
            x0 = x0.min(*x);
            x1 = x1.max(*x);
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        let scale =
            ((w - 2.0 * pad) / (x1 - x0).max(1e-6)).min((h - 2.0 * pad) / (y1 - y0).max(1e-6));
        let cx = 0.5 * (x0 + x1);
        let cy = 0.5 * (y0 + y1);
        let map = |p: &Vec3| -> (f64, f64) {
            (
                ox + w / 2.0 + (p.dot(u) - cx) * scale,
                40.0 + h / 2.0 - (p.dot(v) - cy) * scale,
            )
        };
        let _ = writeln!(svg, "<g><rect x=\"{}\" y=\"30\" width=\"{}\" height=\"{h}\" fill=\"none\" stroke=\"#ddd\"/><text x=\"{}\" y=\"48\">{title} view</text>", ox + 5.0, w - 10.0, ox + 12.0);
        // Holds and cones.
        for (i, c) in stance.contacts.iter().enumerate() {
            let hold = holds.get(c.hold);
            let (hx, hy) = map(&hold.position);
            if let Some(mu) = hold.friction {
                let t = model.base.contact_tangents(&hold.normal);
                let k_edges = if planar.is_some() { 2 } else { 8 };
                for k in 0..k_edges {
                    let th = std::f64::consts::TAU * k as f64 / k_edges as f64;
                    let e = (hold.normal + (t[0] * th.cos() + t[1] * th.sin()) * mu).normalize()
                        * cone_len;
                    let (ex, ey) = map(&(hold.position + e));
                    let _ = writeln!(svg, "<line x1=\"{hx:.1}\" y1=\"{hy:.1}\" x2=\"{ex:.1}\" y2=\"{ey:.1}\" stroke=\"#90caf9\" stroke-width=\"1\"/>");
                }
            }
            let _ = writeln!(svg, "<circle cx=\"{hx:.1}\" cy=\"{hy:.1}\" r=\"5\" fill=\"#1565c0\"><title>hold {} (μ {})</title></circle><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#1565c0\">{}</text>", hold.id, hold.friction.map(|m| m.to_string()).unwrap_or("-".into()), hx + 7.0, hy + 14.0, hold.id);
            // Force arrow.
            let Some(r) = report.contacts.get(i) else {
                continue;
            };
            let (ax, ay) = map(&r.position);
            let (bx, by) = map(&(r.position + r.force * arrow));
            let _ = writeln!(svg, "<line x1=\"{ax:.1}\" y1=\"{ay:.1}\" x2=\"{bx:.1}\" y2=\"{by:.1}\" stroke=\"#d32f2f\" stroke-width=\"2.5\" marker-end=\"url(#head)\"><title>{}: [{:.2}, {:.2}, {:.2}] N</title></line>", r.link, r.force.x, r.force.y, r.force.z);
        }
        // Links.
        for (i, l) in model.links.iter().enumerate() {
            let Some(p) = l.parent else { continue };
            let (ax, ay) = map(&pts[p.idx()]);
            let (bx, by) = map(&pts[i]);
            let col = usage_colour(usage_of_body(l.body.idx()));
            let _ = writeln!(svg, "<line x1=\"{ax:.1}\" y1=\"{ay:.1}\" x2=\"{bx:.1}\" y2=\"{by:.1}\" stroke=\"{col}\" stroke-width=\"4\" stroke-linecap=\"round\"><title>{}</title></line>", l.name);
        }
        let (bx, by) = map(&stance.base.translation.vector);
        let _ = writeln!(svg, "<circle cx=\"{bx:.1}\" cy=\"{by:.1}\" r=\"4\" fill=\"black\"><title>base</title></circle></g>");
    }
    let _ = writeln!(svg, "<defs><marker id=\"head\" markerWidth=\"8\" markerHeight=\"8\" refX=\"6\" refY=\"3\" orient=\"auto\"><path d=\"M0,0 L6,3 L0,6 z\" fill=\"#d32f2f\"/></marker></defs>");
    // Legend.
    let ly = h + 50.0;
    let _ = write!(svg, "<text x=\"10\" y=\"{ly}\">torque usage:</text>");
    for (k, u) in [0.0, 0.25, 0.5, 0.75, 1.0].iter().enumerate() {
        let x = 110.0 + k as f64 * 60.0;
        let _ = write!(svg, "<rect x=\"{x}\" y=\"{}\" width=\"50\" height=\"12\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{:.0}%</text>", ly - 10.0, usage_colour(Some(*u)), x + 10.0, ly + 16.0, u * 100.0);
    }
    let _ = writeln!(svg, "<rect x=\"410\" y=\"{}\" width=\"50\" height=\"12\" fill=\"#8e24aa\"/><text x=\"412\" y=\"{}\">over</text><text x=\"490\" y=\"{ly}\">red arrows: contact forces (hold on robot); blue: friction cones</text>", ly - 10.0, ly + 16.0);
    svg.push_str("</svg>\n");
    svg
}
