//! The reports of `climb check`: the JSON document of conventions.md (extended) and the
//! human text.

use serde_json::{json, Map, Value};

use super::json::{num, v3};
use crate::check::{Cause, CheckReport, CheckSettings, Verdict};
use crate::holds::HoldSet;
use crate::model::Model;
use crate::stance::Stance;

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
    // The stance's joint angles always (an infeasible stance's IK solution is what its
    // user needs to see); torques only where forces were found.
    for (i, q) in stance.q.iter().enumerate() {
        joints.insert(model.coordinate_name(i).to_string(), json!(q));
    }
    for j in &r.joints {
        torques.insert(j.name.clone(), num(j.torque));
        usage.insert(j.name.clone(), j.usage.map(num).unwrap_or(Value::Null));
        limits.insert(j.name.clone(), j.limit.map(num).unwrap_or(Value::Null));
    }
    let contacts: Vec<Value> = if r.contacts.is_empty() {
        // No forces: each contact where the stance puts it, forces not applicable.
        stance
            .contacts
            .iter()
            .zip(&r.contact_positions)
            .map(|(c, p)| {
                json!({
                    "link": model.end_effector_name(c.end_effector),
                    "hold": holds.get(c.hold).id,
                    "force": Value::Null,
                    "friction_usage": Value::Null,
                    "normal_force": Value::Null,
                    "tangential_force": Value::Null,
                    "position": v3(p),
                })
            })
            .collect()
    } else {
        // A surface contact is one entry: its resultant, moment and centre of pressure, and
        // each corner's force under `points`.
        let surfaces = r.surfaces(model, stance);
        let mut out = Vec::new();
        let mut i = 0;
        while i < r.contacts.len() {
            if let Some(sf) = surfaces.iter().find(|sf| sf.corners.start == i) {
                let n = holds.get(stance.contacts[i].hold).normal;
                let tangential = (sf.force - n * n.dot(&sf.force)).norm();
                out.push(json!({
                    "link": sf.link,
                    "hold": sf.hold,
                    "force": v3(&sf.force),
                    "friction_usage": sf.friction_usage.map(num).unwrap_or(Value::Null),
                    "normal_force": num(sf.normal_force),
                    "tangential_force": num(tangential),
                    "position": v3(&sf.centroid),
                    "moment": v3(&sf.moment),
                    "center_of_pressure": sf.center_of_pressure.as_ref().map(v3).unwrap_or(Value::Null),
                    "points": r.contacts[sf.corners.clone()].iter().map(|c| json!({
                        "position": v3(&c.position),
                        "force": v3(&c.force),
                        "normal_force": c.normal_force,
                        "friction_usage": c.friction_usage.map(num).unwrap_or(Value::Null),
                    })).collect::<Vec<_>>(),
                }));
                i = sf.corners.end;
                continue;
            }
            let c = &r.contacts[i];
            out.push(json!({
                "link": c.link,
                "hold": c.hold,
                "force": v3(&c.force),
                "friction_usage": c.friction_usage.map(num).unwrap_or(Value::Null),
                "normal_force": c.normal_force,
                "tangential_force": c.tangential_force,
                "position": v3(&c.position),
            }));
            i += 1;
        }
        out
    };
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
        "friction_scale_needed": r.friction_scale_needed.map(num).unwrap_or(Value::Null),
        "adhesion_needed": r.adhesion_needed.map(num).unwrap_or(Value::Null),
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
    if let Some(k) = r.friction_scale_needed {
        let _ = writeln!(
            s,
            "  friction needed: every μ × {k:.4} would hold it (torque and hold limits kept)"
        );
    }
    if let Some(a) = r.adhesion_needed {
        let _ = writeln!(
            s,
            "  pull needed: every hold pulling up to {} N more would hold it (torque and hold \
             limits kept)",
            crate::math::show(a)
        );
    }
    if !r.contacts.is_empty() {
        let _ = writeln!(
            s,
            "  contacts                          force (N)                    normal   usage"
        );
        let surfaces = r.surfaces(model, stance);
        let usage = |u: Option<f64>| {
            u.map(|u| format!("{:.0}%", 100.0 * u))
                .unwrap_or_else(|| "-".into())
        };
        let mut i = 0;
        while i < r.contacts.len() {
            if let Some(sf) = surfaces.iter().find(|sf| sf.corners.start == i) {
                let _ = writeln!(
                    s,
                    "    {:<14} on {:<12} [{:+9.3} {:+9.3} {:+9.3}] {:8.3}   {}   (surface, {} corners)",
                    sf.link,
                    sf.hold,
                    sf.force.x,
                    sf.force.y,
                    sf.force.z,
                    sf.normal_force,
                    usage(sf.friction_usage),
                    sf.corners.len()
                );
                let cop = sf
                    .center_of_pressure
                    .map_or("none (unloaded)".to_string(), |p| {
                        format!("[{:+.4} {:+.4} {:+.4}]", p.x, p.y, p.z)
                    });
                let _ = writeln!(
                    s,
                    "      centre of pressure {cop}   moment about the centroid [{:+.3} {:+.3} {:+.3}] N·m",
                    sf.moment.x, sf.moment.y, sf.moment.z
                );
                i = sf.corners.end;
                continue;
            }
            let c = &r.contacts[i];
            let _ = writeln!(
                s,
                "    {:<14} on {:<12} [{:+9.3} {:+9.3} {:+9.3}] {:8.3}   {}",
                c.link,
                c.hold,
                c.force.x,
                c.force.y,
                c.force.z,
                c.normal_force,
                usage(c.friction_usage)
            );
            i += 1;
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
