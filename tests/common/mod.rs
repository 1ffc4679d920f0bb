//! Shared test helpers: random URDF trees, finite-difference moves along velocity
//! coordinates, and a per-thread counting allocator.

#![allow(dead_code)]

pub mod alloc;
pub mod gen;
pub mod mutate;

use climb::model::Base;
use climb::{Iso3, Model, Vec3};
use nalgebra::{Translation3, Unit, UnitQuaternion};

/// The configuration reached by moving `h` along velocity coordinate `k` from `(base, q)`:
/// base coordinates translate the base origin or rotate the base about its origin (world
/// axes), joint coordinates add to `q`.
pub fn step(model: &Model, base: &Iso3, q: &[f64], k: usize, h: f64) -> (Iso3, Vec<f64>) {
    let mut q2 = q.to_vec();
    let mut b = *base;
    let nb = model.base.nv();
    if k >= nb {
        q2[k - nb] += h;
        return (b, q2);
    }
    let (lin, ang): (Vec3, Vec3) = match &model.base {
        Base::Floating => {
            if k < 3 {
                (Vec3::ith(k, h), Vec3::zeros())
            } else {
                (Vec3::zeros(), Vec3::ith(k - 3, h))
            }
        }
        Base::Planar { normal, tangents } => match k {
            0 => (tangents[0] * h, Vec3::zeros()),
            1 => (tangents[1] * h, Vec3::zeros()),
            _ => (Vec3::zeros(), normal * h),
        },
        Base::Fixed => unreachable!(),
    };
    b.translation = Translation3::from(b.translation.vector + lin);
    if ang.norm() > 0.0 {
        let r = UnitQuaternion::from_axis_angle(&Unit::new_normalize(ang), ang.norm());
        b.rotation = r * b.rotation;
    }
    (b, q2)
}

/// A random base pose and joint vector within the joints' limits.
pub fn random_config(model: &Model, rng: &mut impl rand::Rng) -> (Iso3, Vec<f64>) {
    let base = match model.base {
        Base::Fixed => model.default_base_pose,
        Base::Planar { .. } => {
            // Stay in the plane: move along the tangents, rotate about the normal.
            let mut b = model.default_base_pose;
            for k in 0..3 {
                let (nb, _) = step(model, &b, &[], k, rng.random_range(-1.0..1.0));
                b = nb;
            }
            b
        }
        Base::Floating => climb::iso_from_pose(&[
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        ]),
    };
    let q = model
        .coordinates()
        .iter()
        .map(|j| {
            let j = &model.joints()[j.idx()];
            let lo = if j.lower.is_finite() { j.lower } else { -3.0 };
            let hi = if j.upper.is_finite() { j.upper } else { 3.0 };
            if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        })
        .collect();
    (base, q)
}

/// Path of a file in the repository.
pub fn repo(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Runs the `climb` binary the tests built, from the repository root.
pub fn climb(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_climb"))
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap()
}

/// Lemur on its wall stance; the wall's holds with `holds` (YAML list entries) added first
/// and `obstacles` (environment entries) last.
pub fn lemur_wall_with(
    holds: &str,
    obstacles: &str,
) -> (climb::Model, climb::HoldSet, climb::Stance) {
    let m = climb::Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let path = repo("holds/lemur_wall.yaml");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "holds:\n",
        &format!("holds:\n{holds}"),
        1,
    ) + obstacles;
    let h = climb::HoldSet::from_yaml(&text, &path).unwrap();
    let s = climb::Stance::from_spec(&m, &h, h.stance("feasible").unwrap(), &Default::default())
        .unwrap();
    (m, h, s)
}

/// Two more ledges like Lemur's rr_ledge (for [`lemur_wall_with`]): `rr_near` 5 cm up and
/// along, `rr_side` 4 cm along.
pub const NEAR_LEDGES: &str = "  - id: rr_near\n    position: [0.0, -0.34, 0.22]\n    normal: [0.8, 0.0, 0.6]\n    friction: 0.9\n  - id: rr_side\n    position: [0.0, -0.26, 0.19]\n    normal: [0.8, 0.0, 0.6]\n    friction: 0.9\n";
