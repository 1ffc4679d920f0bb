//! The reports of `climb plan`: JSON, text and the picture of a climb's plan, or of why none
//! was found.

use serde_json::{json, Value};

use super::json::{num, v3};
use super::wall::{escape, WallView};
use crate::contact::Contact;
use crate::holds::HoldSet;
use crate::math::{pose_from_iso, Iso3, Vec3};
use crate::model::Model;
use crate::plan::{ClimbPlan, NoPlan, SearchStats};
use crate::stance::Stance;

fn pose(p: &Iso3) -> Value {
    Value::Array(pose_from_iso(p).iter().map(|v| num(*v)).collect())
}

fn qs(q: &[f64]) -> Value {
    Value::Array(q.iter().map(|v| num(*v)).collect())
}

fn contacts(model: &Model, holds: &HoldSet, c: &[Contact]) -> Value {
    let mut m = serde_json::Map::new();
    for c in c {
        m.insert(
            model.end_effector_name(c.end_effector).to_string(),
            Value::String(holds.get(c.hold).id.clone()),
        );
    }
    Value::Object(m)
}

fn stance(model: &Model, holds: &HoldSet, s: &Stance) -> Value {
    json!({
        "base": pose(&s.base),
        "q": qs(&s.q),
        "contacts": contacts(model, holds, &s.contacts),
    })
}

fn stats(s: &SearchStats) -> Value {
    json!({
        "nodes_expanded": s.nodes_expanded,
        "candidates": s.candidates,
        "checks": s.checks,
        "limb_moves": s.limb_moves,
        "margins": s.margins,
        "passes": s.passes,
        "off_plane": s.off_plane,
        "seconds": num(s.seconds),
    })
}

/// The JSON document of `climb plan --json` for a plan found: `{"found": true, "goal",
/// "joints" (the coordinates' names, the order of every `q`), "start": STANCE, "steps":
/// [{"limb", "from", "to", "contacts" (before the step), "base" ([x,y,z,r,p,y] during it),
/// "shift": [{"base", "q"}, …], "limb_path": {"points": [[x,y,z], …], "q": [[…], …],
/// "length"}, "ratios": {"before", "during", "after"}, "margins": {"before", "during",
/// "after"} (m, the support margins; null when not checked)}], "height_gain" (m, the
/// chassis, along −gravity), "stats": {"nodes_expanded", "candidates", "checks",
/// "limb_moves", "margins", "passes", "off_plane" (a second search placed the chassis off
/// the start's plane), "seconds"}}`.
pub fn plan_json(model: &Model, holds: &HoldSet, plan: &ClimbPlan) -> Value {
    let steps: Vec<Value> = plan
        .steps
        .iter()
        .map(|s| {
            let mv = &s.limb_move;
            json!({
                "limb": model.end_effector_name(mv.end_effector),
                "from": holds.get(mv.from).id,
                "to": holds.get(mv.to).id,
                "contacts": contacts(model, holds, &s.contacts),
                "base": pose(&s.base),
                "shift": s.shift.iter().map(|x| json!({"base": pose(&x.base), "q": qs(&x.q)})).collect::<Vec<_>>(),
                "limb_path": {
                    "points": mv.points.iter().map(v3).collect::<Vec<_>>(),
                    "q": mv.q.iter().map(|q| qs(q)).collect::<Vec<_>>(),
                    "length": num(mv.length),
                },
                "ratios": {"before": num(s.ratios[0]), "during": num(s.ratios[1]), "after": num(s.ratios[2])},
                "margins": s.margins.map(|m| json!({"before": num(m[0]), "during": num(m[1]), "after": num(m[2])})),
            })
        })
        .collect();
    json!({
        "found": true,
        "goal": plan.goal.describe(model, holds),
        "joints": (0..model.nq()).map(|i| model.coordinate_name(i)).collect::<Vec<_>>(),
        "start": stance(model, holds, &plan.start),
        "steps": steps,
        "height_gain": num(height_gain(holds, plan)),
        "stats": stats(&plan.stats),
    })
}

/// The chassis's rise over the plan (m, along −gravity; world z without gravity).
pub fn height_gain(holds: &HoldSet, plan: &ClimbPlan) -> f64 {
    let up = if holds.gravity.norm() > 0.0 {
        -holds.gravity.normalize()
    } else {
        crate::math::Vec3::z()
    };
    let end = plan.steps.last().map_or(plan.start.base, |s| s.base);
    up.dot(&(end.translation.vector - plan.start.base.translation.vector))
}

/// The JSON document of `climb plan --json` when no plan was found: `{"found": false,
/// "goal", "stopped", "furthest": STANCE with "steps", "remaining" (m), "blocked": [line, …],
/// "stats"}`.
pub fn no_plan_json(model: &Model, holds: &HoldSet, goal: &str, n: &NoPlan) -> Value {
    let mut furthest = stance(model, holds, &n.furthest);
    furthest["steps"] = json!(n.furthest_steps);
    json!({
        "found": false,
        "goal": goal,
        "stopped": n.stopped,
        "furthest": furthest,
        "remaining": num(n.remaining),
        "blocked": n.blocked,
        "stats": stats(&n.stats),
    })
}

/// The text of `climb plan`.
pub fn plan_text(model: &Model, holds: &HoldSet, plan: &ClimbPlan) -> String {
    let st = &plan.stats;
    let mut out = format!(
        "plan to {}: {} steps, the chassis {:+.3} m up\n  searched: {} nodes expanded in {} pass(es), {} candidate steps, {} stance checks, {} limb moves, {:.2} s\n",
        plan.goal.describe(model, holds),
        plan.steps.len(),
        height_gain(holds, plan),
        st.nodes_expanded,
        st.passes,
        st.candidates,
        st.checks,
        st.limb_moves,
        st.seconds
    );
    let margins = plan.steps.iter().any(|s| s.margins.is_some());
    out.push_str("  step  limb          from -> to               chassis [x, y, z]          shift (m)  path (m)  ratio before/during/after");
    out.push_str(if margins {
        "  margin mm before/during/after\n"
    } else {
        "\n"
    });
    for (k, s) in plan.steps.iter().enumerate() {
        let mv = &s.limb_move;
        let t = s.base.translation.vector;
        let shift = s
            .shift
            .windows(2)
            .map(|w| (w[1].base.translation.vector - w[0].base.translation.vector).norm())
            .sum::<f64>();
        out.push_str(&format!(
            "  {:>4}  {:<12}  {:<10} -> {:<10}  [{:+.3}, {:+.3}, {:+.3}]  {:>9.3}  {:>8.3}  {:.3} / {:.3} / {:.3}",
            k + 1,
            model.end_effector_name(mv.end_effector),
            holds.get(mv.from).id,
            holds.get(mv.to).id,
            t.x,
            t.y,
            t.z,
            shift,
            mv.length,
            s.ratios[0],
            s.ratios[1],
            s.ratios[2]
        ));
        match s.margins {
            Some(m) => out.push_str(&format!(
                "    {:>5.1} / {:>5.1} / {:>5.1}\n",
                1e3 * m[0],
                1e3 * m[1],
                1e3 * m[2]
            )),
            None => out.push('\n'),
        }
    }
    out
}

/// The text of `climb plan` when no plan was found.
pub fn no_plan_text(model: &Model, holds: &HoldSet, goal: &str, n: &NoPlan) -> String {
    let st = &n.stats;
    let t = n.furthest.base.translation.vector;
    let mut out = format!(
        "no plan to {goal}: {}\n  furthest: {} steps, chassis at [{:+.3}, {:+.3}, {:+.3}], {:.3} m from the goal, on {}\n  searched: {} nodes expanded in {} pass(es), {} candidate steps, {} stance checks, {} limb moves, {:.2} s\n  blocked there:\n",
        n.stopped,
        n.furthest_steps,
        t.x,
        t.y,
        t.z,
        n.remaining,
        n.furthest
            .contacts
            .iter()
            .map(|c| format!("{}={}", model.end_effector_name(c.end_effector), holds.get(c.hold).id))
            .collect::<Vec<_>>()
            .join(", "),
        st.nodes_expanded,
        st.passes,
        st.candidates,
        st.checks,
        st.limb_moves,
        st.seconds
    );
    for b in &n.blocked {
        out.push_str(&format!("    - {b}\n"));
    }
    out
}

/// The picture of a plan (`climb plan --svg`): the wall seen from the robot's side (the
/// plane of the start's holds, gravity down) with every hold, the chassis's path through the
/// shifts, each step's stance after it and its limb's path; beside it, per step, bars of its
/// worst min-max torque ratio (before, during or after it) and of its least support margin
/// (hover titles give each figure).
pub fn plan_svg(model: &Model, holds: &HoldSet, plan: &ClimbPlan) -> String {
    use std::fmt::Write;
    let view = WallView::new(holds, plan, 420.0);
    let (w, h) = (view.w, view.h);
    let n = plan.steps.len().max(1);
    let bar_w = 560.0;
    let mut s = String::new();
    let _ = writeln!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"11\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>", w + bar_w + 20.0, h.max(300.0) + 30.0);
    let _ = writeln!(s, "<text x=\"10\" y=\"16\" font-size=\"13\">plan to {}: {} steps, the chassis {:+.3} m up — the wall seen from the robot</text>", escape(&plan.goal.describe(model, holds)), plan.steps.len(), height_gain(holds, plan));
    view.holds_and_stances(&mut s, model, holds, plan);
    // The chassis through every shift, and each limb's path (its contact point).
    let chassis: Vec<Vec3> = std::iter::once(plan.start.base.translation.vector)
        .chain(
            plan.steps
                .iter()
                .flat_map(|st| st.shift.iter().map(|x| x.base.translation.vector)),
        )
        .collect();
    let _ = writeln!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"1.2\"><title>the chassis</title></polyline>", view.polyline(&chassis));
    for (k, st) in plan.steps.iter().enumerate() {
        let mv = &st.limb_move;
        let _ = writeln!(s, "<polyline points=\"{}\" fill=\"none\" stroke=\"#ff7f0e\" stroke-opacity=\"0.8\" stroke-width=\"0.8\"><title>step {}: {} from {} to {}, {:.3} m</title></polyline>", view.polyline(&mv.points), k + 1, escape(model.end_effector_name(mv.end_effector)), escape(&holds.get(mv.from).id), escape(&holds.get(mv.to).id), mv.length);
    }
    let _ = writeln!(s, "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#1f77b4\">chassis and stances</text><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#ff7f0e\">limb paths</text>", view.pad, h - 22.0, view.pad, h - 8.0);
    // Per step: the worst torque ratio and the least support margin.
    let ox = w + 20.0;
    let hh = 88.0;
    let bw = (bar_w - 60.0) / n as f64;
    let least: Vec<Option<f64>> = plan
        .steps
        .iter()
        .map(|st| {
            st.margins
                .map(|m| m.iter().copied().fold(f64::INFINITY, f64::min))
        })
        .collect();
    let top_margin = least
        .iter()
        .flatten()
        .copied()
        .fold(0.0, f64::max)
        .max(1e-3);
    for (row, label) in [
        (
            0,
            "per step: worst min-max torque ratio (before, during, after), 0 to 1".to_string(),
        ),
        (
            1,
            format!(
                "per step: least support margin, 0 to {:.0} mm",
                1e3 * top_margin
            ),
        ),
    ] {
        let top = 50.0 + row as f64 * (hh + 40.0);
        let _ = writeln!(s, "<text x=\"{ox}\" y=\"{:.1}\">{label}</text>", top - 6.0);
        for (k, st) in plan.steps.iter().enumerate() {
            let (v, title) = if row == 0 {
                let r = st.ratios.iter().copied().fold(0.0, f64::max);
                (
                    r.clamp(0.0, 1.0),
                    format!(
                        "step {}: ratios {:.3} / {:.3} / {:.3}",
                        k + 1,
                        st.ratios[0],
                        st.ratios[1],
                        st.ratios[2]
                    ),
                )
            } else {
                match (least[k], st.margins) {
                    (Some(m), Some(ms)) => (
                        (m / top_margin).clamp(0.0, 1.0),
                        format!(
                            "step {}: margins {:.1} / {:.1} / {:.1} mm",
                            k + 1,
                            1e3 * ms[0],
                            1e3 * ms[1],
                            1e3 * ms[2]
                        ),
                    ),
                    _ => (0.0, format!("step {}: margins not checked", k + 1)),
                }
            };
            let color = if row == 0 { "#d62728" } else { "#2ca02c" };
            let x = ox + 40.0 + k as f64 * bw;
            let _ = writeln!(s, "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{color}\"><title>{title}</title></rect>", top + hh * (1.0 - v), (bw * 0.8).max(0.5), hh * v);
        }
        let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#000\" stroke-width=\"0.5\"/>", ox + 40.0, top + hh, ox + bar_w - 20.0, top + hh);
    }
    s.push_str("</svg>\n");
    s
}
