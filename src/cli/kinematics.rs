//! `climb kinematics URDF [--base …] [--q …] [--dynamics …] --json` (conventions.md).

use anyhow::{bail, Result};
use clap::Args;
use serde_json::{json, Map, Value};

use super::args::{base_pose, joint_coordinates, parse_list, parse_named, RobotSource};
use climb::{Base, Data, Vec3};

/// Arguments of `climb kinematics`.
#[derive(Args, Debug)]
pub struct KinematicsArgs {
    #[command(flatten)]
    source: RobotSource,
    /// Base pose x,y,z,roll,pitch,yaw (m, rad; R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    base: Option<String>,
    /// Joint positions NAME=VALUE,… (rad or m; joints not named are at 0).
    #[arg(long, allow_hyphen_values = true, value_name = "NAME=VALUE,...")]
    q: Option<String>,
    /// Gravity acceleration gx,gy,gz (m/s²).
    #[arg(long, allow_hyphen_values = true, default_value = "0,0,-9.81")]
    gravity: String,
    /// Also output the mass matrix and the bias forces.
    #[arg(long)]
    dynamics: bool,
    /// Joint velocities NAME=VALUE,… (with --dynamics).
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "NAME=VALUE,...",
        requires = "dynamics"
    )]
    v: Option<String>,
    /// Base velocity vx,vy,vz,wx,wy,wz (world axes; 3 in-plane values also accepted for a
    /// planar base).
    #[arg(
        long = "base-velocity",
        allow_hyphen_values = true,
        requires = "dynamics"
    )]
    base_velocity: Option<String>,
    /// Print one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

fn v3(v: &Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// Runs `climb kinematics`.
pub fn run(a: KinematicsArgs) -> Result<i32> {
    let model = a.source.load()?;
    for w in &model.warnings {
        eprintln!("climb: warning: {w}");
    }
    let base = base_pose(&model, a.base.as_deref())?;
    let q = joint_coordinates(&model, "--q", a.q.as_deref())?;
    let g = parse_list("--gravity", &a.gravity, 3)?;
    let g = Vec3::new(g[0], g[1], g[2]);
    let mut data = Data::new(&model);
    climb::update_kinematics(&model, &mut data, &base, &q, &g)?;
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
    if a.dynamics {
        let mut v = vec![0.0; model.nv()];
        if let Some(s) = &a.v {
            for (name, val) in parse_named("--v", s)? {
                let i = model.coordinate_index(&name)?;
                v[off + i] = val;
            }
        }
        if let Some(s) = &a.base_velocity {
            let n = s.split(',').count();
            match (&model.base, n) {
                (Base::Fixed, _) => {
                    bail!("--base-velocity: robot '{}' has a fixed base", model.name)
                }
                (Base::Planar { .. }, 3) => {
                    let bv = parse_list("--base-velocity", s, 3)?;
                    v[..3].copy_from_slice(&bv);
                }
                (Base::Planar { normal, tangents }, _) => {
                    let bv = parse_list("--base-velocity", s, 6)?;
                    let lin = Vec3::new(bv[0], bv[1], bv[2]);
                    let ang = Vec3::new(bv[3], bv[4], bv[5]);
                    let proj = [
                        tangents[0].dot(&lin),
                        tangents[1].dot(&lin),
                        normal.dot(&ang),
                    ];
                    let back = tangents[0] * proj[0] + tangents[1] * proj[1];
                    if (lin - back).norm() > 1e-12 || (ang - normal * proj[2]).norm() > 1e-12 {
                        bail!("--base-velocity: \"{s}\" leaves the plane of the planar base");
                    }
                    v[..3].copy_from_slice(&proj);
                }
                (Base::Floating, _) => {
                    let bv = parse_list("--base-velocity", s, 6)?;
                    v[..6].copy_from_slice(&bv);
                }
            }
        }
        climb::mass_matrix(&model, &mut data);
        climb::bias_forces(&model, &mut data, &v, &g)?;
        let nv = model.nv();
        let m: Vec<Vec<f64>> = (0..nv)
            .map(|r| (0..nv).map(|c| data.mass_matrix[(r, c)]).collect())
            .collect();
        doc["coordinates"] = json!(names);
        doc["mass_matrix"] = json!(m);
        doc["bias"] = json!(data.bias.as_slice());
    }
    if a.json {
        println!("{}", serde_json::to_string(&doc)?);
        return Ok(0);
    }
    println!(
        "robot '{}': mass {:.4} kg, CoM [{:.4} {:.4} {:.4}] m",
        model.name, model.mass, data.com.x, data.com.y, data.com.z
    );
    for (id, p) in model.end_effector_ids().zip(&data.contact_positions) {
        println!(
            "  {:<16} at [{:+.4} {:+.4} {:+.4}] m",
            model.end_effector_name(id),
            p.x,
            p.y,
            p.z
        );
    }
    println!("  gravity torques (N·m or N):");
    for (c, name) in names.iter().enumerate() {
        println!("    {:<20} {:+.6}", name, data.gravity[c]);
    }
    if a.dynamics {
        println!("  (mass matrix and bias forces: use --json)");
    }
    Ok(0)
}
