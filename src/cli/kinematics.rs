//! `climb kinematics URDF [--base …] [--q …] [--dynamics …] --json` (conventions.md).

use anyhow::{bail, Result};
use clap::Args;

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

/// Runs `climb kinematics`.
pub fn run(a: KinematicsArgs) -> Result<i32> {
    let model = a.source.load()?;
    for w in &model.warnings {
        super::warn(w);
    }
    let base = base_pose(&model, a.base.as_deref())?;
    let q = joint_coordinates(&model, "--q", a.q.as_deref())?;
    let g = parse_list("--gravity", &a.gravity, 3)?;
    let g = Vec3::new(g[0], g[1], g[2]);
    let mut data = Data::new(&model);
    climb::update_kinematics(&model, &mut data, &base, &q, &g)?;
    let off = model.joint_offset();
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
                (Base::Planar { .. }, _) => {
                    let bv = parse_list("--base-velocity", s, 6)?;
                    let lin = Vec3::new(bv[0], bv[1], bv[2]);
                    let ang = Vec3::new(bv[3], bv[4], bv[5]);
                    let Some(c) = model.base.twist_to_coordinates(&lin, &ang) else {
                        bail!("--base-velocity: \"{s}\" leaves the plane of the planar base");
                    };
                    v[..3].copy_from_slice(&c[..3]);
                }
                (Base::Floating, _) => {
                    let bv = parse_list("--base-velocity", s, 6)?;
                    v[..6].copy_from_slice(&bv);
                }
            }
        }
        climb::mass_matrix(&model, &mut data);
        climb::bias_forces(&model, &mut data, &v, &g)?;
    }
    data.check_finite(&model, a.dynamics)?;
    if a.json {
        let doc = climb::report::kinematics_json(&model, &data, a.dynamics);
        super::emit_line(&serde_json::to_string(&doc)?)?;
    } else {
        super::emit(&climb::report::kinematics_text(&model, &data, a.dynamics))?;
    }
    Ok(0)
}
