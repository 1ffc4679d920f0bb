//! The reports of `climb plan`: JSON and text of a climb's plan, or of why none was found.

use serde_json::{json, Value};

use super::json::{num, v3};
use crate::contact::Contact;
use crate::holds::HoldSet;
use crate::math::{pose_from_iso, Iso3};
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
/// "limb_moves", "margins", "seconds"}}`.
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
        "plan to {}: {} steps, the chassis {:+.3} m up\n  searched: {} nodes expanded, {} candidate steps, {} stance checks, {} limb moves, {:.2} s\n",
        plan.goal.describe(model, holds),
        plan.steps.len(),
        height_gain(holds, plan),
        st.nodes_expanded,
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
        "no plan to {goal}: {}\n  furthest: {} steps, chassis at [{:+.3}, {:+.3}, {:+.3}], {:.3} m from the goal, on {}\n  searched: {} nodes expanded, {} candidate steps, {} stance checks, {} limb moves, {:.2} s\n  blocked there:\n",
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
