//! Human and JSON reports of a stance check (the JSON contract of conventions.md), and the
//! SVG picture of a stance.

use serde_json::{json, Map, Value};

use crate::check::{Cause, CheckReport, CheckSettings, Verdict};
use crate::holds::HoldSet;
use crate::math::Vec3;
use crate::model::Model;
use crate::stance::Stance;

fn v3(v: &Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// The JSON document of `climb check --json` (conventions.md, extended).
pub fn check_json(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    r: &CheckReport,
) -> Value {
    let mut joints = Map::new();
    let mut torques = Map::new();
    let mut usage = Map::new();
    let mut limits = Map::new();
    for j in &r.joints {
        joints.insert(j.name.clone(), json!(j.q));
        torques.insert(j.name.clone(), num(j.torque));
        usage.insert(j.name.clone(), j.usage.map(num).unwrap_or(Value::Null));
        limits.insert(j.name.clone(), j.limit.map(num).unwrap_or(Value::Null));
    }
    let contacts: Vec<Value> = r
        .contacts
        .iter()
        .map(|c| {
            json!({
                "link": c.link,
                "hold": c.hold,
                "force": v3(&c.force),
                "friction_usage": c.friction_usage.map(num).unwrap_or(Value::Null),
                "normal_force": c.normal_force,
                "tangential_force": c.tangential_force,
                "position": v3(&c.position),
            })
        })
        .collect();
    let diagnosis: Vec<Value> = r.diagnosis.iter().map(diagnosis_json).collect();
    let (feasible, status) = match &r.verdict {
        Verdict::Feasible => (json!(true), json!("feasible")),
        Verdict::Infeasible => (json!(false), json!("infeasible")),
        // `feasible` is a bool in the contract: a failure is not feasible, and `status` and exit
        // code 3 say the answer is unknown.
        Verdict::SolverFailure(_) => (json!(false), json!("solver_failure")),
    };
    let mut doc = json!({
        "feasible": feasible,
        "objective": r.objective.map(num).unwrap_or(Value::Null),
        "min_max_torque_ratio": r.min_max_torque_ratio.map(num).unwrap_or(Value::Null),
        "joints": joints,
        "torques": torques,
        "contacts": contacts,
        "collisions": r.collisions.iter().map(|c| json!({"a": c.a, "b": c.b, "depth": c.depth, "kind": c.kind})).collect::<Vec<_>>(),
        "diagnosis": diagnosis,
        "status": status,
        "robot": model.name,
        "holds": holds.file.display().to_string(),
        "stance": stance.name,
        "base": r.base,
        "objective_kind": settings.objective.as_str(),
        "centering": settings.centering,
        "torque_term": r.torque_term.map(num).unwrap_or(Value::Null),
        "centering_term": r.centering_term.map(num).unwrap_or(Value::Null),
        "friction_margin": r.friction_margin.map(num).unwrap_or(Value::Null),
        "torque_usage": usage,
        "torque_limits": limits,
        "equilibrium_residual": num(r.equilibrium_residual),
        "statics_feasible": r.statics_feasible,
        "min_distance": r.min_distance.map(num).unwrap_or(Value::Null),
        "gravity": v3(&holds.gravity),
    });
    if let Verdict::SolverFailure(m) = &r.verdict {
        doc["solver_message"] = json!(m);
    }
    doc
}

fn diagnosis_json(d: &crate::check::Diagnosis) -> Value {
    let mut v = match &d.cause {
        Cause::TorqueRatio { needed } => {
            json!({"kind": "torque_ratio", "needed": needed, "limit": 1.0})
        }
        Cause::TorqueLimit {
            joint,
            needed,
            limit,
        } => {
            json!({"kind": "torque_limit", "joint": joint, "needed": needed, "limit": limit, "excess": needed - limit})
        }
        Cause::HoldOverload {
            hold,
            needed,
            limit,
        } => {
            json!({"kind": "hold_overload", "hold": hold, "needed": needed, "limit": limit})
        }
        Cause::Friction {
            hold,
            link,
            needed_mu,
            mu,
            missing,
        } => {
            json!({"kind": "friction", "hold": hold, "link": link, "needed_mu": needed_mu, "mu": mu, "missing_tangential_force": missing})
        }
        Cause::NoBalance { force, moment, com } => {
            json!({"kind": "no_balance", "missing_force": v3(force), "missing_moment": v3(moment), "com": v3(com)})
        }
        Cause::Collision { a, b, depth } => {
            json!({"kind": "collision", "a": a, "b": b, "depth": depth})
        }
        Cause::JointRange {
            joint,
            q,
            lower,
            upper,
        } => {
            json!({"kind": "joint_range", "joint": joint, "q": q, "lower": lower, "upper": upper})
        }
    };
    v["message"] = json!(d.message);
    v
}

/// The human report of `climb check`.
pub fn check_text(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    r: &CheckReport,
) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let verdict = match &r.verdict {
        Verdict::Feasible => "FEASIBLE".to_string(),
        Verdict::Infeasible => "INFEASIBLE".to_string(),
        Verdict::SolverFailure(m) => format!("UNKNOWN (solver failure: {m})"),
    };
    let _ = writeln!(
        s,
        "stance '{}' of {} for robot '{}': {verdict}",
        stance.name,
        holds.file.display(),
        model.name
    );
    let b = r.base;
    let _ = writeln!(
        s,
        "  base [{:.4}, {:.4}, {:.4}, {:.4}, {:.4}, {:.4}]",
        b[0], b[1], b[2], b[3], b[4], b[5]
    );
    if let Some(o) = r.objective {
        let _ = writeln!(
            s,
            "  objective ({}): {o:.6}   (J1 = {:.6}, J2 = {:.6}, W = {})",
            settings.objective.as_str(),
            r.torque_term.unwrap_or(f64::NAN),
            r.centering_term.unwrap_or(f64::NAN),
            settings.centering
        );
    }
    match r.min_max_torque_ratio {
        Some(x) => {
            let _ = writeln!(
                s,
                "  min max torque ratio: {x:.4}{}",
                if x <= 1.0 {
                    " (limits can be met)"
                } else {
                    " (limits cannot be met)"
                }
            );
        }
        None => {
            let _ = writeln!(
                s,
                "  min max torque ratio: none (no balancing forces, or no torque limits)"
            );
        }
    }
    if let Some(m) = r.friction_margin {
        let _ = writeln!(s, "  friction margin: {m:.4} (1 − largest friction usage)");
    }
    if !r.contacts.is_empty() {
        let _ = writeln!(
            s,
            "  contacts                          force (N)                    normal   usage"
        );
        for c in &r.contacts {
            let _ = writeln!(
                s,
                "    {:<14} on {:<12} [{:+9.3} {:+9.3} {:+9.3}] {:8.3}   {}",
                c.link,
                c.hold,
                c.force.x,
                c.force.y,
                c.force.z,
                c.normal_force,
                c.friction_usage
                    .map(|u| format!("{:.0}%", 100.0 * u))
                    .unwrap_or_else(|| "-".into())
            );
        }
        let _ = writeln!(
            s,
            "  joints                 q           τ          limit    usage"
        );
        for j in &r.joints {
            let _ = writeln!(
                s,
                "    {:<18} {:+9.4} {:+10.4}   {:>8}   {}",
                j.name,
                j.q,
                j.torque,
                j.limit
                    .map(|l| format!("{l}"))
                    .unwrap_or_else(|| "none".into()),
                j.usage
                    .map(|u| format!("{:.0}%", 100.0 * u))
                    .unwrap_or_else(|| "-".into())
            );
        }
    }
    if !r.diagnosis.is_empty() {
        let _ = writeln!(s, "  why:");
        for d in &r.diagnosis {
            let _ = writeln!(s, "    - {}", d.message);
        }
    }
    s
}

/// Colour of a usage ratio: green (0) through yellow to red (1), purple above the limit.
fn usage_colour(u: Option<f64>) -> String {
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
    let _ = crate::kinematics::forward_kinematics(model, &mut data, &stance.base, &stance.q);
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
    let planar = match &model.base {
        crate::model::Base::Planar { normal, .. } => Some(*normal),
        _ => None,
    };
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
        for p in pts.iter().chain(
            stance
                .contacts
                .iter()
                .map(|c| &holds.holds[c.hold.idx()].position),
        ) {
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
            let hp = holds.holds[c.hold.idx()].position;
            all.push((hp.dot(u), hp.dot(v)));
            let tip = hp + holds.holds[c.hold.idx()].normal * cone_len;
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
            let hold = &holds.holds[c.hold.idx()];
            let (hx, hy) = map(&hold.position);
            if let Some(mu) = hold.friction {
                let t = match planar {
                    Some(pn) => [pn.cross(&hold.normal), Vec3::zeros()],
                    None => crate::model::tangent_basis(&hold.normal),
                };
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

/// The time series of a simulation as CSV: time, chassis and desired position, error,
/// applied and asked torque per joint, friction usage and mode per contact.
pub fn sim_csv(r: &crate::sim::SimResult) -> String {
    use std::fmt::Write;
    let mut s = String::from("time,x,y,z,x_des,y_des,z_des,error");
    for j in &r.joints {
        let _ = write!(s, ",tau_{j},demand_{j}");
    }
    for (l, h) in &r.contacts {
        let _ = write!(s, ",usage_{l}@{h},mode_{l}@{h}");
    }
    s.push('\n');
    for t in &r.ticks {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{}",
            t.time,
            t.position.x,
            t.position.y,
            t.position.z,
            t.desired.x,
            t.desired.y,
            t.desired.z,
            t.error
        );
        for (a, d) in t.tau.iter().zip(&t.demand) {
            let _ = write!(s, ",{a},{d}");
        }
        for (u, m) in t.friction_usage.iter().zip(&t.modes) {
            let _ = write!(s, ",{u},{m}");
        }
        s.push('\n');
    }
    s
}

/// SVG plots of simulations, one column per controller: chassis tracking error, joint
/// torques (asked, dashed, and applied) with the limits, friction usage per contact with the
/// slip line at 1 — the paper's Figs. 8 and 10.
pub fn sim_svg(sc: &crate::sim::Scenario, results: &[crate::sim::SimResult]) -> String {
    use std::fmt::Write;
    let (w, h, pad) = (520.0, 200.0, 45.0);
    let cols = results.len().max(1) as f64;
    let mut s = String::new();
    let _ = writeln!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"11\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>", cols * w, 3.0 * h + 40.0);
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"18\" font-size=\"14\">{}</text>",
        sc.description
    );
    let palette = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf", "#393b79", "#637939",
    ];
    for (ci, r) in results.iter().enumerate() {
        let ox = ci as f64 * w;
        let t1 = r.ticks.last().map(|t| t.time).unwrap_or(1.0).max(1e-6);
        // (title, series, dashed, y range, reference lines)
        type Panel<'a> = (&'a str, Vec<Vec<(f64, f64)>>, Vec<bool>, f64, f64, Vec<f64>);
        let panels: [Panel; 3] = {
            let err: Vec<(f64, f64)> = r.ticks.iter().map(|t| (t.time, 1e3 * t.error)).collect();
            let emax = err.iter().map(|p| p.1).fold(1.0, f64::max);
            let mut tq = Vec::new();
            let mut dashed = Vec::new();
            for j in 0..r.joints.len() {
                tq.push(r.ticks.iter().map(|t| (t.time, t.tau[j])).collect());
                dashed.push(false);
                tq.push(r.ticks.iter().map(|t| (t.time, t.demand[j])).collect());
                dashed.push(true);
            }
            let lim = r.limits.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
            let tmax = r
                .ticks
                .iter()
                .flat_map(|t| t.demand.iter().chain(&t.tau))
                .fold(lim, |a, b| a.max(b.abs()))
                .max(1e-6);
            let us: Vec<Vec<(f64, f64)>> = (0..r.contacts.len())
                .map(|c| {
                    r.ticks
                        .iter()
                        .filter(|t| t.friction_usage[c].is_finite())
                        .map(|t| (t.time, t.friction_usage[c]))
                        .collect()
                })
                .collect();
            let umax = us
                .iter()
                .flatten()
                .map(|p| p.1)
                .fold(1.2, f64::max)
                .min(3.0);
            [
                (
                    "chassis tracking error (mm)",
                    vec![err],
                    vec![false],
                    0.0,
                    emax,
                    vec![],
                ),
                (
                    "joint torques (N·m): applied, asked (dashed), limits",
                    tq,
                    dashed,
                    -tmax,
                    tmax,
                    if lim > 0.0 { vec![lim, -lim] } else { vec![] },
                ),
                (
                    "friction usage |f_t|/(μ f_n); slip above 1",
                    us.clone(),
                    vec![false; us.len()],
                    0.0,
                    umax,
                    vec![1.0],
                ),
            ]
        };
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"34\" font-size=\"13\">{} — {}{}</text>",
            ox + pad,
            r.controller.as_str(),
            if r.completed {
                "completed"
            } else if r.fell {
                "FELL"
            } else {
                "did not complete"
            },
            if r.slips.is_empty() {
                String::new()
            } else {
                format!(", {} slips", r.slips.len())
            }
        );
        for (pi, (title, series, dashed, y0, y1, refs)) in panels.iter().enumerate() {
            let top = 40.0 + pi as f64 * h;
            let (px0, px1, py0, py1) = (ox + pad, ox + w - 10.0, top + 20.0, top + h - 25.0);
            let mx = |t: f64| px0 + (px1 - px0) * t / t1;
            let my = |v: f64| py1 - (py1 - py0) * (v - y0) / (y1 - y0).max(1e-12);
            let _ = writeln!(s, "<rect x=\"{px0}\" y=\"{py0}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#bbb\"/><text x=\"{px0}\" y=\"{}\">{title}</text>", px1 - px0, py1 - py0, top + 14.0);
            let _ = writeln!(s, "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.2}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.2}</text><text x=\"{px1}\" y=\"{}\" text-anchor=\"end\">{t1:.1} s</text>", px0 - 3.0, py0 + 8.0, y1, px0 - 3.0, py1, y0, py1 + 14.0);
            for rv in refs {
                let _ = writeln!(s, "<line x1=\"{px0}\" x2=\"{px1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#d00\" stroke-dasharray=\"4 3\"/>", my(*rv), my(*rv));
            }
            for (k, ser) in series.iter().enumerate() {
                if ser.is_empty() {
                    continue;
                }
                let col = palette[(if series.len() == r.joints.len() * 2 {
                    k / 2
                } else {
                    k
                }) % palette.len()];
                let mut d = String::new();
                for (i, (t, v)) in ser.iter().enumerate() {
                    let _ = write!(
                        d,
                        "{}{:.1},{:.1} ",
                        if i == 0 { "M" } else { "L" },
                        mx(*t),
                        my(v.clamp(*y0, *y1))
                    );
                }
                let dash = if dashed[k] {
                    " stroke-dasharray=\"3 2\" opacity=\"0.6\""
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    "<path d=\"{d}\" fill=\"none\" stroke=\"{col}\" stroke-width=\"1.2\"{dash}/>"
                );
            }
        }
        for sl in &r.slips {
            let x = ox + pad + (w - 10.0 - pad) * sl.time / t1;
            let _ = writeln!(s, "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{}\" y2=\"{}\" stroke=\"#d00\" opacity=\"0.3\"><title>slip {} on {} at {:.3} s</title></line>", 40.0 + 2.0 * h + 20.0, 40.0 + 3.0 * h - 25.0, sl.link, sl.hold, sl.time);
        }
    }
    s.push_str("</svg>\n");
    s
}
