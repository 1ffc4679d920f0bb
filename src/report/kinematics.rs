//! The reports of `climb kinematics`: contact positions and Jacobians, CoM, gravity torques
//! and, with the dynamics, the mass matrix and bias forces (the JSON contract of
//! conventions.md, and a short text).

use serde_json::{json, Map, Value};

use super::json::v3;
use crate::data::Data;
use crate::model::Model;

/// The JSON document of `climb kinematics --json` from the kinematics in `data`
/// ([`update_kinematics`](crate::update_kinematics)); with `dynamics`, also the mass matrix
/// and the bias forces `data` holds ([`mass_matrix`](crate::mass_matrix),
/// [`bias_forces`](crate::bias_forces)).
pub fn kinematics_json(model: &Model, data: &Data, dynamics: bool) -> Value {
    let off = model.joint_offset();
    let nbase = model.base.nv();
    let names: Vec<String> = model.coordinate_names();
    let mut ees = Vec::new();
    for (i, id) in model.end_effector_ids().enumerate() {
        let jm = &data.contact_jacobians[i];
        let mut jac = Map::new();
        for (c, name) in names.iter().enumerate().skip(off) {
            jac.insert(name.clone(), json!([jm[(0, c)], jm[(1, c)], jm[(2, c)]]));
        }
        let base_jac: Vec<Vec<f64>> = (0..3)
            .map(|r| (0..nbase).map(|c| jm[(r, c)]).collect())
            .collect();
        ees.push(json!({
            "link": model.end_effector_name(id),
            "position": v3(&data.contact_positions[i]),
            "jacobian": jac,
            "base_jacobian": base_jac,
        }));
    }
    let mut gj = Map::new();
    for (c, name) in names.iter().enumerate().skip(off) {
        gj.insert(name.clone(), json!(data.gravity[c]));
    }
    let gb: Vec<f64> = (0..nbase).map(|c| data.gravity[c]).collect();
    let mut doc = json!({
        "robot": model.name,
        "base_type": model.base.kind(),
        "mass": model.mass,
        "com": v3(&data.com),
        "end_effectors": ees,
        "gravity": {"joints": gj, "base": gb},
    });
    if dynamics {
        let nv = model.nv();
        let m: Vec<Vec<f64>> = (0..nv)
            .map(|r| (0..nv).map(|c| data.mass_matrix[(r, c)]).collect())
            .collect();
        doc["coordinates"] = json!(names);
        doc["mass_matrix"] = json!(m);
        doc["bias"] = json!(data.bias.as_slice());
    }
    doc
}

/// The text of `climb kinematics`: mass, CoM, contact points and gravity torques.
pub fn kinematics_text(model: &Model, data: &Data, dynamics: bool) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot '{}': mass {:.4} kg, CoM [{:.4} {:.4} {:.4}] m",
        model.name, model.mass, data.com.x, data.com.y, data.com.z
    );
    for (id, p) in model.end_effector_ids().zip(&data.contact_positions) {
        let _ = writeln!(
            s,
            "  {:<16} at [{:+.4} {:+.4} {:+.4}] m",
            model.end_effector_name(id),
            p.x,
            p.y,
            p.z
        );
    }
    let _ = writeln!(s, "  gravity torques (N·m or N):");
    for (c, name) in model.coordinate_names().iter().enumerate() {
        let _ = writeln!(s, "    {:<20} {:+.6}", name, data.gravity[c]);
    }
    if dynamics {
        let _ = writeln!(s, "  (mass matrix and bias forces: use --json)");
    }
    s
}
