//! Inertials: each link's `<inertial>` checked (mass ≥ 0, a positive semidefinite,
//! physical inertia) and folded into its body (parallel-axis theorem).

use super::tree::Tree;
use super::Ctx;
use crate::error::{Result, UrdfError};
use crate::math::{rot_from_rpy, skew, Mat3, Vec3};
use crate::model::types::{list_names, Inertial};

/// The inertials of `robot` into the links and bodies of `tree`; `world_link` (a planar or
/// floating root joint's world) is not warned about when massless.
pub(super) fn inertials(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    tree: &mut Tree,
    world_link: Option<usize>,
    warnings: &mut Vec<String>,
) -> Result<()> {
    let Tree {
        bodies,
        links,
        model_link_of,
        ..
    } = tree;
    let mut massless = Vec::new();
    // A principal moment below zero by less than 1e-6 kg·m² per kilogram of robot is
    // rounding in an exported URDF (TIAGo's 1 µg antenna links write -3.5e-8): clamped to
    // zero with a warning, as Pinocchio (which checks nothing) would load it. More is broken.
    let robot_mass: f64 = robot
        .links
        .iter()
        .enumerate()
        .filter(|(ul, _)| model_link_of[*ul].is_some())
        .map(|(_, l)| l.inertial.mass.value.max(0.0))
        .sum();
    let negligible = 1e-6 * robot_mass;
    for (ul, ulink) in robot.links.iter().enumerate() {
        let Some(lid) = model_link_of[ul] else {
            continue;
        };
        let info = ctx.scan.links.get(&ulink.name);
        let has = info.map(|i| i.has_inertial).unwrap_or(false);
        let line = info.map(|i| i.line);
        if !has {
            if Some(ul) != world_link && ulink.name != "world" {
                massless.push(ulink.name.clone());
            }
            continue;
        }
        let inr = &ulink.inertial;
        let m = inr.mass.value;
        if m < 0.0 {
            return Err(ctx.err(
                UrdfError::NegativeMass {
                    link: ulink.name.clone(),
                    mass: m,
                },
                line,
            ));
        }
        let i = &inr.inertia;
        let ilocal = Mat3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let ilocal = check_inertia(ctx, &ulink.name, &ilocal, line, negligible, warnings)?;
        let r = rot_from_rpy(inr.origin.rpy[0], inr.origin.rpy[1], inr.origin.rpy[2]);
        let rm = r.to_rotation_matrix().into_inner();
        let inertia = rm * ilocal * rm.transpose();
        let com = Vec3::new(inr.origin.xyz[0], inr.origin.xyz[1], inr.origin.xyz[2]);
        links[lid.idx()].inertial = Some(Inertial {
            mass: m,
            com,
            inertia,
        });
    }
    if !massless.is_empty() {
        warnings.push(format!(
            "{} link(s) have no <inertial> and are taken as massless: {}",
            massless.len(),
            list_names(massless.iter().map(String::as_str))
        ));
    }
    // Fold every link's inertia into its body (parallel-axis theorem).
    let mut by_body: Vec<Vec<usize>> = vec![Vec::new(); bodies.len()];
    for (li, l) in links.iter().enumerate() {
        if l.inertial.is_some() {
            by_body[l.body.idx()].push(li);
        }
    }
    for (body, members) in bodies.iter_mut().zip(&by_body) {
        let parts = members.iter().filter_map(|&li| {
            let l = &links[li];
            l.inertial.as_ref().map(|inr| {
                let c = (l.body_from_link * nalgebra::Point3::from(inr.com)).coords;
                let r = l.body_from_link.rotation.to_rotation_matrix().into_inner();
                (inr.mass, c, r * inr.inertia * r.transpose())
            })
        });
        let (mut m, mut mc) = (0.0, Vec3::zeros());
        for (mi, c, _) in parts.clone() {
            m += mi;
            mc += c * mi;
        }
        let com = if m > 0.0 { mc / m } else { Vec3::zeros() };
        let mut inertia = Mat3::zeros();
        for (mi, c, i) in parts {
            let dx = skew(&(c - com));
            inertia += i - dx * dx * mi;
        }
        body.mass = m;
        body.com = com;
        body.inertia = inertia;
    }

    Ok(())
}

/// The inertia tensor of a link, checked: positive semidefinite to a tolerance (then
/// clamped onto the semidefinite cone, warned), the triangle inequality (warned).
fn check_inertia(
    ctx: &Ctx<'_>,
    link: &str,
    i: &Mat3,
    line: Option<usize>,
    negligible: f64,
    warnings: &mut Vec<String>,
) -> Result<Mat3> {
    let eig = i.symmetric_eigenvalues();
    let scale = eig.iter().fold(0.0f64, |a, &e| a.max(e.abs())).max(1e-12);
    // Relative to the largest moment, with a floor far below any physical body (1e-15 kg·m²,
    // a 1 g part 1 mm across has 1e-10): rounding in exported URDFs (iCub writes moments of
    // ±1.4e-20) is not a negative moment.
    let rounding = (1e-9 * scale).max(1e-15);
    let mut i = *i;
    if eig.min() < -rounding && eig.min() >= -negligible {
        let e = i.symmetric_eigen();
        let clamped = e.eigenvalues.map(|v| v.max(0.0));
        i = e.eigenvectors * Mat3::from_diagonal(&clamped) * e.eigenvectors.transpose();
        warnings.push(format!(
            "link '{link}': inertia has a negative principal moment {:.3e} kg·m², negligible \
             for this robot (below 1e-6 kg·m² per kg): clamped to 0",
            eig.min()
        ));
    } else if eig.min() < -rounding {
        return Err(ctx.err(
            UrdfError::BadInertia {
                link: link.to_string(),
                why: format!(
                    "not positive semidefinite: principal moments {:.6e}, {:.6e}, {:.6e}",
                    eig[0], eig[1], eig[2]
                ),
            },
            line,
        ));
    }
    let eig = i.symmetric_eigenvalues();
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-6 * scale;
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        warnings.push(format!(
            "link '{link}': principal moments {a:.4e}, {b:.4e}, {c:.4e} violate the triangle \
             inequality (not a physical body)"
        ));
    }
    Ok(i)
}
