//! Forward kinematics, contact points and their Jacobians, centre of mass, generalized
//! gravity: free functions over `(&Model, &mut Data, …)` that never allocate.
//!
//! Velocity coordinates follow conventions.md: base `[v; ω]` (base-origin velocity and
//! angular velocity, world axes; 3 in-plane ones for a planar base; none for a fixed base),
//! then one coordinate per independent joint. A mimic joint's column is added, times its
//! multiplier, to its source's column.

use nalgebra::{DMatrix, Point3, Translation3, Unit, UnitQuaternion};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::check_vec;
use crate::math::{Iso3, Motion, Vec3};
use crate::model::{Coordinate, JointKind, LinkId, Model};

/// Forward kinematics: places every body for base pose `world_from_base` and joint
/// coordinates `q` (length [`Model::nq`], rad or m). Fills `world_from_body`,
/// `joint_position`, `joint_axis`, `joint_motion`.
///
/// ```
/// use climb::{Model, Data, forward_kinematics};
/// let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
/// let mut data = Data::new(&model);
/// let q = vec![0.0; model.nq()];
/// forward_kinematics(&model, &mut data, &model.default_base_pose, &q).unwrap();
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] when `q` has the wrong length or a non-finite entry, or the base
/// pose is not finite.
pub fn forward_kinematics(
    model: &Model,
    data: &mut Data,
    world_from_base: &Iso3,
    q: &[f64],
) -> Result<()> {
    check_vec("joint coordinates q", q, model.nq())?;
    let t = world_from_base.translation.vector;
    let r = world_from_base.rotation.coords;
    if !(t.iter().all(|x| x.is_finite()) && r.iter().all(|x| x.is_finite())) {
        return Err(Error::invalid("base pose", "not finite"));
    }
    data.world_from_base = *world_from_base;
    data.world_from_body[0] = *world_from_base;
    for ji in 0..model.joints.len() {
        let qj = joint_value(model, ji, q);
        place_joint(model, data, ji, qj);
    }
    data.kinematics_current = true;
    Ok(())
}

/// Joint `ji`'s position from the coordinates `q` (a mimic joint's from its source).
#[inline]
fn joint_value(model: &Model, ji: usize, q: &[f64]) -> f64 {
    match model.joints[ji].coordinate {
        Coordinate::Independent(i) => q[i],
        Coordinate::Mimic {
            index,
            multiplier,
            offset,
            ..
        } => multiplier * q[index] + offset,
    }
}

/// Joint `ji` at position `qj`: its body's pose, axis and motion from its parent's pose.
#[inline]
fn place_joint(model: &Model, data: &mut Data, ji: usize, qj: f64) {
    let j = &model.joints[ji];
    data.joint_position[ji] = qj;
    let b = j.body.idx();
    let body = &model.bodies[b];
    let parent = body.parent.map(|p| p.idx()).unwrap_or(0);
    let motion = match j.kind {
        JointKind::Prismatic => {
            Iso3::from_parts(Translation3::from(j.axis * qj), UnitQuaternion::identity())
        }
        _ => Iso3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Unit::new_unchecked(j.axis), qj),
        ),
    };
    let w = data.world_from_body[parent] * body.parent_from_joint * motion;
    data.world_from_body[b] = w;
    let z = w.rotation * j.axis;
    data.joint_axis[ji] = z;
    let o = w.translation.vector;
    data.joint_motion[ji] = if j.kind.rotates() {
        Motion {
            ang: z,
            lin: o.cross(&z),
        }
    } else {
        Motion {
            ang: Vec3::zeros(),
            lin: z,
        }
    };
}

/// [`forward_kinematics`] for a `data` whose last forward kinematics was at nearly the same
/// configuration, as in an inverse kinematics that moves some limbs: only the bodies below a
/// joint whose position changed (or all, when the base pose did or `data` has none) are
/// placed again. The same numbers as [`forward_kinematics`], bit for bit: an unchanged body's
/// inputs are those it was placed from. Does not allocate.
///
/// # Errors
/// As [`forward_kinematics`].
pub(crate) fn forward_kinematics_changed(
    model: &Model,
    data: &mut Data,
    world_from_base: &Iso3,
    q: &[f64],
) -> Result<()> {
    if !data.kinematics_current || data.world_from_base != *world_from_base {
        return forward_kinematics(model, data, world_from_base, q);
    }
    check_vec("joint coordinates q", q, model.nq())?;
    // (The base pose is the last call's, which was checked.)
    let mut moved = std::mem::take(&mut data.moved_bodies);
    moved[0] = false;
    for ji in 0..model.joints.len() {
        let qj = joint_value(model, ji, q);
        let j = &model.joints[ji];
        let b = j.body.idx();
        let parent = model.bodies[b].parent.map(|p| p.idx()).unwrap_or(0);
        moved[b] = moved[parent] || qj.to_bits() != data.joint_position[ji].to_bits();
        if moved[b] {
            place_joint(model, data, ji, qj);
        }
    }
    data.moved_bodies = moved;
    Ok(())
}

/// `world_from_link` after [`forward_kinematics`].
#[inline]
pub fn world_from_link(model: &Model, data: &Data, link: LinkId) -> Iso3 {
    let l = &model.links[link.idx()];
    data.world_from_body[l.body.idx()] * l.body_from_link
}

/// Fills `out` (3 × nv) with the Jacobian of the world point `p` fixed to body `body`:
/// `ṗ = out·v`. Requires [`forward_kinematics`].
///
/// # Panics
/// If `out` is not 3 × nv (a programming error, not an input error).
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    body: crate::model::BodyId,
    p: &Vec3,
    out: &mut DMatrix<f64>,
) {
    assert_eq!(
        out.shape(),
        (3, model.nv()),
        "point_jacobian: out must be 3 × nv"
    );
    out.as_mut_slice().fill(0.0);
    let o_base = data.world_from_base.translation.vector;
    let r = p - o_base;
    let cols = model.base.jacobian_columns(&r);
    for (k, (lin, _)) in cols.iter().enumerate().take(model.base.nv()) {
        out.fixed_view_mut::<3, 1>(0, k).copy_from(lin);
    }
    let off = model.joint_offset();
    let mut b = body;
    while let Some(ji) = model.bodies[b.idx()].joint {
        let j = &model.joints[ji.idx()];
        let z = data.joint_axis[ji.idx()];
        let col = if j.kind.rotates() {
            let o = data.world_from_body[b.idx()].translation.vector;
            z.cross(&(p - o))
        } else {
            z
        };
        let c = off + j.coordinate.index();
        let m = j.coordinate.multiplier();
        for k in 0..3 {
            out[(k, c)] += m * col[k];
        }
        b = model.bodies[b.idx()]
            .parent
            .expect("non-base bodies have parents");
    }
}

/// Fills `out` (6 × nv) with the frame Jacobian of `link`: rows 0–2 the world velocity of
/// the link origin, rows 3–5 its angular velocity (world axes; Pinocchio's
/// `LOCAL_WORLD_ALIGNED`). Requires [`forward_kinematics`].
///
/// # Panics
/// If `out` is not 6 × nv.
pub fn frame_jacobian(model: &Model, data: &Data, link: LinkId, out: &mut DMatrix<f64>) {
    assert_eq!(
        out.shape(),
        (6, model.nv()),
        "frame_jacobian: out must be 6 × nv"
    );
    out.as_mut_slice().fill(0.0);
    let l = &model.links[link.idx()];
    let p = world_from_link(model, data, link).translation.vector;
    let o_base = data.world_from_base.translation.vector;
    let r = p - o_base;
    let cols = model.base.jacobian_columns(&r);
    for (k, (lin, ang)) in cols.iter().enumerate().take(model.base.nv()) {
        out.fixed_view_mut::<3, 1>(0, k).copy_from(lin);
        out.fixed_view_mut::<3, 1>(3, k).copy_from(ang);
    }
    let off = model.joint_offset();
    let mut b = l.body;
    while let Some(ji) = model.bodies[b.idx()].joint {
        let j = &model.joints[ji.idx()];
        let z = data.joint_axis[ji.idx()];
        let c = off + j.coordinate.index();
        let m = j.coordinate.multiplier();
        let (lin, ang) = if j.kind.rotates() {
            let o = data.world_from_body[b.idx()].translation.vector;
            (z.cross(&(p - o)), z)
        } else {
            (z, Vec3::zeros())
        };
        for k in 0..3 {
            out[(k, c)] += m * lin[k];
            out[(3 + k, c)] += m * ang[k];
        }
        b = model.bodies[b.idx()]
            .parent
            .expect("non-base bodies have parents");
    }
}

/// World positions of every end effector's contact point into `data.contact_positions`
/// (and body-frame ones into `data.contact_points`): the fixed point, or, for an end effector
/// with collision geometry on a hold of known normal ([`Data::set_contact_normals`]), the
/// support point of its shapes toward the hold. Requires [`forward_kinematics`].
pub fn contact_positions(model: &Model, data: &mut Data) {
    for i in 0..model.end_effectors.len() {
        contact_position(model, data, i);
    }
}

/// End effector `i`'s contact point and position ([`contact_positions`] for one).
#[inline]
fn contact_position(model: &Model, data: &mut Data, i: usize) {
    let e = &model.end_effectors[i];
    let world_from_body = &data.world_from_body[e.body.idx()];
    let point = match (&e.contact, data.contact_normals[i]) {
        (crate::model::ContactGeometry::Support(shapes), Some(n)) => {
            let inward = world_from_body.rotation.inverse_transform_vector(&(-n));
            crate::model::support_point(shapes, &inward)
        }
        _ => e.body_point,
    };
    data.contact_points[i] = point;
    data.contact_positions[i] = (world_from_body * Point3::from(point)).coords;
}

/// Contact positions and their 3 × nv Jacobians into `data.contact_positions` and
/// `data.contact_jacobians`. Requires [`forward_kinematics`].
pub fn contact_jacobians(model: &Model, data: &mut Data) {
    contact_positions(model, data);
    jacobians_of(model, data, 0..model.end_effectors.len());
}

/// [`contact_jacobians`] for the end effectors `which` only (indices into
/// `model.end_effectors()`; the others' positions and Jacobians are left as they were): for
/// an inverse kinematics that moves some limbs and reads only theirs. Requires
/// [`forward_kinematics`]. Does not allocate.
pub fn contact_jacobians_of(model: &Model, data: &mut Data, which: &[usize]) {
    for &i in which {
        contact_position(model, data, i);
    }
    jacobians_of(model, data, which.iter().copied());
}

/// The Jacobians of the end effectors `which`, at their contact positions.
fn jacobians_of(model: &Model, data: &mut Data, which: impl Iterator<Item = usize>) {
    // Take the buffers out for the borrow checker; an empty Vec does not allocate.
    let mut jacobians = std::mem::take(&mut data.contact_jacobians);
    for i in which {
        let body = model.end_effectors[i].body;
        point_jacobian(
            model,
            data,
            body,
            &data.contact_positions[i],
            &mut jacobians[i],
        );
    }
    data.contact_jacobians = jacobians;
}

/// Whole-body centre of mass into `data.com`, with each body's subtree mass and first
/// moment (`data.subtree_mass`, `data.subtree_moment`). Requires [`forward_kinematics`].
pub fn center_of_mass(model: &Model, data: &mut Data) {
    for (b, body) in model.bodies.iter().enumerate() {
        let c = data.world_from_body[b] * Point3::from(body.com);
        data.subtree_mass[b] = body.mass;
        data.subtree_moment[b] = c.coords * body.mass;
    }
    for b in (1..model.bodies.len()).rev() {
        let p = model.bodies[b].parent.map(|p| p.idx()).unwrap_or(0);
        data.subtree_mass[p] += data.subtree_mass[b];
        let m = data.subtree_moment[b];
        data.subtree_moment[p] += m;
    }
    let m = data.subtree_mass[0];
    data.com = if m > 0.0 {
        data.subtree_moment[0] / m
    } else {
        data.world_from_base.translation.vector
    };
}

/// Jacobian of the whole-body centre of mass into `data.com_jacobian` (3 × nv).
/// Requires [`center_of_mass`].
pub fn com_jacobian(model: &Model, data: &mut Data) {
    let total = data.subtree_mass[0];
    let jc = &mut data.com_jacobian;
    jc.as_mut_slice().fill(0.0);
    if total <= 0.0 {
        return;
    }
    let r = data.com - data.world_from_base.translation.vector;
    let cols = model.base.jacobian_columns(&r);
    for (k, (lin, _)) in cols.iter().enumerate().take(model.base.nv()) {
        jc.fixed_view_mut::<3, 1>(0, k).copy_from(lin);
    }
    let off = model.joint_offset();
    for (ji, j) in model.joints.iter().enumerate() {
        let b = j.body.idx();
        let z = data.joint_axis[ji];
        let ms = data.subtree_mass[b];
        let col = if j.kind.rotates() {
            let o = data.world_from_body[b].translation.vector;
            z.cross(&(data.subtree_moment[b] - o * ms)) / total
        } else {
            z * (ms / total)
        };
        let c = off + j.coordinate.index();
        let m = j.coordinate.multiplier();
        for k in 0..3 {
            jc[(k, c)] += m * col[k];
        }
    }
}

/// Generalized gravity `g = ∂V/∂q` (length nv) into `data.gravity` for the gravity
/// acceleration `g_acc` (m/s², world; usually `[0, 0, -9.81]`). Base rows: the force then
/// the moment about the base origin that hold the robot up (`+m·9.81` upward at rest).
/// Requires [`center_of_mass`].
pub fn gravity(model: &Model, data: &mut Data, g_acc: &Vec3) {
    let total = data.subtree_mass[0];
    let f = -g_acc * total;
    let r = data.com - data.world_from_base.translation.vector;
    let moment = r.cross(&f);
    data.gravity.as_mut_slice().fill(0.0);
    let rows = model
        .base
        .wrench_to_rows(&[f.x, f.y, f.z, moment.x, moment.y, moment.z]);
    let nb = model.base.nv();
    data.gravity.as_mut_slice()[..nb].copy_from_slice(&rows[..nb]);
    let off = model.joint_offset();
    for (ji, j) in model.joints.iter().enumerate() {
        let b = j.body.idx();
        let z = data.joint_axis[ji];
        let ms = data.subtree_mass[b];
        let val = if j.kind.rotates() {
            let o = data.world_from_body[b].translation.vector;
            -z.cross(&(data.subtree_moment[b] - o * ms)).dot(g_acc)
        } else {
            -ms * z.dot(g_acc)
        };
        data.gravity[off + j.coordinate.index()] += j.coordinate.multiplier() * val;
    }
}

/// Everything a statics query needs, in one call: forward kinematics, contact points and
/// Jacobians, centre of mass and generalized gravity.
///
/// ```
/// use climb::{Model, Data, update_kinematics, Vec3};
/// let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
/// let mut data = Data::new(&model);
/// let q = vec![0.0; model.nq()];
/// update_kinematics(&model, &mut data, &model.default_base_pose, &q, &Vec3::new(0.0, 0.0, -9.81)).unwrap();
/// assert!((data.gravity[2] - 7.0 * 9.81).abs() < 1e-9);
/// ```
///
/// # Errors
/// As [`forward_kinematics`].
pub fn update_kinematics(
    model: &Model,
    data: &mut Data,
    world_from_base: &Iso3,
    q: &[f64],
    g_acc: &Vec3,
) -> Result<()> {
    forward_kinematics(model, data, world_from_base, q)?;
    contact_jacobians(model, data);
    center_of_mass(model, data);
    gravity(model, data, g_acc);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pose, axis and motion of `a` and `b`, bit for bit.
    fn same(a: &Data, b: &Data) -> bool {
        a.world_from_body == b.world_from_body
            && a.joint_axis == b.joint_axis
            && a.joint_motion == b.joint_motion
            && a.joint_position == b.joint_position
    }

    #[test]
    fn placing_only_what_moved_gives_the_full_forward_kinematics_bit_for_bit() {
        // Lemur's four limbs, and a chain with a mimic joint whose source is above it.
        let mimic = r#"<robot name="m">
            <link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
              <origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
              <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
            <joint name="j2" type="revolute"><parent link="b"/><child link="c"/>
              <origin xyz="0.2 0 0" rpy="0 0 0.4"/><axis xyz="1 0 0"/>
              <mimic joint="j1" multiplier="-0.5" offset="0.1"/>
              <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
          </robot>"#;
        let models = [
            Model::from_urdf_file("robots/lemur.urdf").unwrap(),
            Model::from_urdf_str(mimic, &Default::default()).unwrap(),
        ];
        for model in &models {
            let (mut full, mut changed) = (Data::new(model), Data::new(model));
            let mut base = crate::math::iso_from_pose(&[0.07, 0.0, 0.5, 1.5, 0.1, 1.5]);
            let mut q = vec![0.2; model.nq()];
            for k in 0..40 {
                // One coordinate moved, then (every fifth time) the base, then nothing.
                let i = k % model.nq();
                q[i] += 0.05 * ((k as f64) * 1.7).sin();
                if k % 5 == 4 {
                    base.translation.vector.x += 0.01;
                }
                forward_kinematics(model, &mut full, &base, &q).unwrap();
                forward_kinematics_changed(model, &mut changed, &base, &q).unwrap();
                assert!(same(&full, &changed), "sample {k}");
                forward_kinematics_changed(model, &mut changed, &base, &q).unwrap();
                assert!(same(&full, &changed), "sample {k}, again");
            }
            // A bad configuration is refused as by the full kinematics.
            let long = vec![0.0; model.nq() + 1];
            assert!(forward_kinematics_changed(model, &mut changed, &base, &long).is_err());
            let mut nan = q.clone();
            nan[0] = f64::NAN;
            assert!(forward_kinematics_changed(model, &mut changed, &base, &nan).is_err());
        }
    }
}
