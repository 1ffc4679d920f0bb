//! The statics of a stance: `τ = g − Σ Jᵢᵀ fᵢ`, the joint torques that hold contact forces
//! `fᵢ` against gravity, and the generalized contact force `Σ Jᵢᵀ fᵢ` it is made of. The one
//! home of the formula: the force program, the check, the controllers and the simulator all
//! call these.

use nalgebra::DMatrix;

use crate::data::Data;
use crate::math::Vec3;
use crate::model::EndEffectorId;

/// `out[i] += k · (Jᵀ f)[first + i]` for a 3 × nv point Jacobian `j` and a world force `f`
/// (no allocation): the whole generalized force with `first = 0` and `out` of length nv, the
/// joint part with `first` the joint offset.
#[inline]
pub fn add_jacobian_transpose(j: &DMatrix<f64>, f: &Vec3, k: f64, first: usize, out: &mut [f64]) {
    for (i, o) in out.iter_mut().enumerate() {
        let col = first + i;
        *o += k * (j[(0, col)] * f.x + j[(1, col)] * f.y + j[(2, col)] * f.z);
    }
}

/// The generalized contact force `Σ Jᵢᵀ fᵢ` (length nv) into `out`, for `(end effector,
/// world force)` pairs, from the contact Jacobians in `data`. No allocation.
pub fn generalized_contact_force(
    data: &Data,
    forces: impl IntoIterator<Item = (EndEffectorId, Vec3)>,
    out: &mut [f64],
) {
    out.fill(0.0);
    for (ee, f) in forces {
        add_jacobian_transpose(&data.contact_jacobians[ee.idx()], &f, 1.0, 0, out);
    }
}

/// Joint torques `τ = g − Σ Jᵢᵀ fᵢ` (one per joint coordinate, N·m or N) into `out`, for
/// `(end effector, world force)` pairs, from the generalized gravity and contact Jacobians in
/// `data`; `offset` is the model's [`joint_offset`](crate::Model::joint_offset). No
/// allocation.
pub fn joint_torques(
    data: &Data,
    offset: usize,
    forces: impl IntoIterator<Item = (EndEffectorId, Vec3)>,
    out: &mut [f64],
) {
    for (j, o) in out.iter_mut().enumerate() {
        *o = data.gravity[offset + j];
    }
    for (ee, f) in forces {
        add_jacobian_transpose(&data.contact_jacobians[ee.idx()], &f, -1.0, offset, out);
    }
}
