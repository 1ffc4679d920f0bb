//! The reports of `climb collide`: the collisions of one configuration, the closest pair,
//! the pairs not checked and why (JSON and text).

use serde_json::{json, Value};

use super::json::num;

use crate::collision::{other_name, CollisionData, CollisionModel, Environment, Other, PairReason};
use crate::model::Model;
use crate::stance::Stance;

/// One collision query's result with what it was asked about.
#[derive(Clone, Copy, Debug)]
pub struct CollideQuery<'a> {
    /// The robot.
    pub model: &'a Model,
    /// Its collision model.
    pub collision_model: &'a CollisionModel,
    /// The obstacles.
    pub environment: &'a Environment,
    /// The query's result.
    pub result: &'a CollisionData,
    /// The safety margin it used (m).
    pub margin: f64,
    /// The stance checked, when one was named.
    pub stance: Option<&'a Stance>,
}

/// The JSON document of `climb collide --json`.
pub fn collide_json(q: &CollideQuery<'_>) -> Value {
    let (model, cm, env, cd) = (q.model, q.collision_model, q.environment, q.result);
    let name = |o: &Other| other_name(model, env, o).to_string();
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
    let min = num(cd.min_distance);
    let closest = cd.closest.map(
        |h| json!({"a": model.links[h.a.idx()].name, "b": name(&h.b), "distance": h.distance}),
    );
    json!({
            "collisions": hits,
            "min_distance": min,
            "closest": closest,
            "margin": q.margin,
            "shapes": cm.shapes.len(),
            "pairs_checked": cd.pairs_checked,
            "exact_tests": cd.exact_tests,
            "disabled_pairs": disabled,
            "excluded": cd.excluded.iter().map(|(l, o)| json!({"a": model.links[l.idx()].name, "b": env.obstacles[*o].name, "reason": "hold_surface"})).collect::<Vec<_>>(),
            "stance": q.stance.map(|s| s.name.clone()),
    })
}

/// The text of `climb collide`.
pub fn collide_text(q: &CollideQuery<'_>) -> String {
    use std::fmt::Write;
    let (model, cm, env, cd) = (q.model, q.collision_model, q.environment, q.result);
    let name = |o: &Other| other_name(model, env, o).to_string();
    let mut s = String::new();
    let _ = writeln!(s,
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
        let _ = writeln!(s, "  collision-free (margin {} m)", q.margin);
    } else {
        let _ = writeln!(s, "  IN COLLISION:");
        for h in &cd.hits {
            let _ = writeln!(
                s,
                "    {:<18} × {:<18} depth {:.4} m",
                model.links[h.a.idx()].name,
                name(&h.b),
                -h.distance
            );
        }
    }
    if let Some(h) = &cd.closest {
        let _ = writeln!(
            s,
            "  closest pair: {} × {} at {:.4} m",
            model.links[h.a.idx()].name,
            name(&h.b),
            h.distance
        );
    }
    let touching: Vec<_> = cm
        .disabled
        .iter()
        .filter(|d| d.2 == PairReason::TouchAtZero)
        .collect();
    let _ = writeln!(s, "  pairs not checked: {} adjacent, {} touching at the zero configuration, {} allowed by the sidecar",
        cm.disabled.iter().filter(|d| d.2 == PairReason::Adjacent).count(),
        touching.len(),
        cm.disabled.iter().filter(|d| d.2 == PairReason::Allowed).count());
    if !touching.is_empty() {
        let _ = writeln!(s, "  touching at the zero configuration (disabled, as an SRDF would; to keep them disabled explicitly, add to the sidecar):");
        let _ = writeln!(s, "    allowed_collisions:");
        for (x, y, _) in touching {
            let _ = writeln!(
                s,
                "      - [{}, {}]",
                model.links[x.idx()].name,
                model.links[y.idx()].name
            );
        }
    }
    s
}
