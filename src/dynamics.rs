//! Joint-space dynamics for the simulator: the mass matrix by the composite-rigid-body
//! algorithm (CRBA) and generalized forces by recursive Newton–Euler (RNEA), both in world
//! spatial coordinates (see [`crate::math`]), so that `M·v̇ + h = Sᵀτ + Σ Jᵢᵀfᵢ` in the
//! velocity coordinates of conventions.md; and the factor `M = LᵀDL` along the tree of the
//! coordinates (Featherstone's branch-induced sparsity) with its solves, which the physics
//! step's contact solve is built on. Written by hand: no maintained Rust crate does
//! floating-base rigid-body dynamics from a URDF tree without allocating.

use nalgebra::Point3;

use crate::data::Data;
use crate::error::Result;
use crate::math::check_vec;
use crate::math::{Force, Inertia, Motion, Vec3};
use crate::model::{Base, Model, MAX_ROOT};

/// The base's motion subspace: column `k` is the world spatial twist of base coordinate `k`
/// (only the first `model.base.nv()` entries are meaningful).
fn base_subspace(model: &Model, p: &Vec3) -> [Motion; 6] {
    let cols = model.base.jacobian_columns(&-p);
    let mut s = [Motion::ZERO; 6];
    for (col, &(lin, ang)) in s.iter_mut().zip(&cols).take(model.base.nv()) {
        *col = Motion { ang, lin };
    }
    s
}

/// World spatial inertia of every body into `data.body_inertia`. Requires forward kinematics.
pub fn body_inertias(model: &Model, data: &mut Data) {
    for (b, body) in model.bodies.iter().enumerate() {
        let w = &data.world_from_body[b];
        let c = (w * Point3::from(body.com)).coords;
        let r = w.rotation.to_rotation_matrix().into_inner();
        data.body_inertia[b] =
            Inertia::from_com(body.mass, &c, &(r * body.inertia * r.transpose()));
    }
}

/// The joint-space mass matrix (nv × nv, symmetric positive definite for a floating base
/// with positive mass) into `data.mass_matrix`, by CRBA. Requires
/// [`forward_kinematics`](crate::forward_kinematics).
pub fn mass_matrix(model: &Model, data: &mut Data) {
    body_inertias(model, data);
    let nb = model.bodies.len();
    for b in 0..nb {
        data.composite[b] = data.body_inertia[b];
    }
    for b in (1..nb).rev() {
        let p = model.bodies[b].parent.map(|p| p.idx()).unwrap_or(0);
        let c = data.composite[b];
        data.composite[p].add(&c);
    }
    let n = model.nv();
    let m = data.mass_matrix.as_mut_slice();
    m.fill(0.0);
    let nbase = model.base.nv();
    let p = data.world_from_base.translation.vector;
    let t = &data.joints;
    for ji in 0..t.body.len() {
        let f = data.composite[t.body[ji]].apply(&data.joint_motion[ji]);
        let (ci, mi) = (t.column[ji], t.multiplier[ji]);
        // Ancestor-or-self joints.
        for &(jk, ck, mk) in t.chain(ji) {
            let val = mi * mk * data.joint_motion[jk].dot(&f);
            if jk == ji {
                m[ci * n + ci] += val;
            } else {
                m[ck * n + ci] += val;
                m[ci * n + ck] += val;
            }
        }
        let rows = base_rows(&model.base, &p, &f);
        for (r, x) in rows.iter().enumerate().take(nbase) {
            let val = mi * x;
            m[ci * n + r] += val;
            m[r * n + ci] += val;
        }
    }
    let s0 = base_subspace(model, &p);
    for i in 0..nbase {
        let rows = base_rows(&model.base, &p, &data.composite[0].apply(&s0[i]));
        m[i * n..i * n + nbase].copy_from_slice(&rows[..nbase]);
    }
}

/// `Sᵀ·f` for the base's motion subspace `S` at base origin `p` (world; the columns of
/// [`base_subspace`]): the force and the moment about `p` for a floating base, their in-plane
/// and normal parts for a planar one (entries from `base.nv()` on are zero).
#[inline]
fn base_rows(base: &Base, p: &Vec3, f: &Force) -> [f64; 6] {
    match base {
        Base::Floating => {
            let t = f.ang - p.cross(&f.lin);
            [f.lin.x, f.lin.y, f.lin.z, t.x, t.y, t.z]
        }
        Base::Planar { normal, tangents } => [
            tangents[0].dot(&f.lin),
            tangents[1].dot(&f.lin),
            normal.dot(&(f.ang - p.cross(&f.lin))),
            0.0,
            0.0,
            0.0,
        ],
        Base::Fixed => [0.0; 6],
    }
}

/// The block of `data.mass_matrix` on joint coordinates `joints` (in their order, column by
/// column) into `out[..joints.len()²]`: a limb's joint-space inertia with everything else held.
/// Does not allocate.
pub(crate) fn joint_block(model: &Model, data: &Data, joints: &[usize], out: &mut [f64]) {
    let k = joints.len();
    let off = model.joint_offset();
    for (c, &jc) in joints.iter().enumerate() {
        for (r, &jr) in joints.iter().enumerate() {
            out[c * k + r] = data.mass_matrix[(off + jr, off + jc)];
        }
    }
}

/// The base's generalized force (its first `nb` velocity coordinates, into `out[..nb]`; the
/// rest of `out` untouched) that holds the base still while extra torques `tau` (indexed by
/// joint coordinate, read at `joints`) accelerate the joints `joints` from rest, every other
/// coordinate held too: `M_bj·M_jj⁻¹·tau_j`, from `data.mass_matrix`
/// ([`mass_matrix`] must be current). It is the wrench a climbing robot's holds must give for
/// a limb it moves on its own, beyond gravity: [`crate::control::StepController`] feeds it to
/// its force program. `work` needs `joints.len()² + joints.len()` entries. Returns false (and
/// leaves `out` alone) when the joints' block does not factor or `work` is short. Does not
/// allocate.
pub fn held_reaction(
    model: &Model,
    data: &Data,
    joints: &[usize],
    tau: &[f64],
    work: &mut [f64],
    out: &mut [f64],
) -> bool {
    let k = joints.len();
    let off = model.joint_offset();
    let nb = model.base.nv().min(out.len());
    if work.len() < k * k + k
        || joints
            .iter()
            .any(|&j| j >= tau.len() || off + j >= model.nv())
    {
        return false;
    }
    let m = &data.mass_matrix;
    let (block, x) = work.split_at_mut(k * k);
    joint_block(model, data, joints, block);
    for (c, &jc) in joints.iter().enumerate() {
        x[c] = tau[jc];
    }
    if !crate::math::cholesky_solve_in_place(block, k, &mut x[..k]) {
        return false;
    }
    for (b, o) in out.iter_mut().enumerate().take(nb) {
        *o = joints
            .iter()
            .zip(x.iter())
            .map(|(&jc, a)| m[(b, off + jc)] * a)
            .sum();
    }
    true
}

/// Recursive Newton–Euler: the generalized forces `τ = M(q)·a + h(q, v)` (length nv) for
/// velocity `v` and acceleration `a` (both length nv, conventions.md coordinates) under the
/// gravity acceleration `g_acc`, into `data.tau`. Requires
/// [`forward_kinematics`](crate::forward_kinematics).
///
/// # Errors
/// [`crate::Error::InvalidInput`] when `v` or `a` has the wrong length or a non-finite entry.
pub fn rnea(model: &Model, data: &mut Data, v: &[f64], a: &[f64], g_acc: &Vec3) -> Result<()> {
    let nv = model.nv();
    check_vec("velocity v", v, nv)?;
    check_vec("acceleration a", a, nv)?;
    body_inertias(model, data);
    rnea_passes(model, data, v, a, g_acc);
    Ok(())
}

/// The two passes of [`rnea`] on checked inputs, with `data.body_inertia` already current.
fn rnea_passes(model: &Model, data: &mut Data, v: &[f64], a: &[f64], g_acc: &Vec3) {
    let nbase = model.base.nv();
    let p = data.world_from_base.translation.vector;
    let s0 = base_subspace(model, &p);
    // Base twist and spatial acceleration (world origin), gravity as a fictitious upward
    // acceleration of the base.
    let mut v0 = Motion::ZERO;
    let mut a0 = Motion::ZERO;
    for k in 0..nbase {
        v0 = v0.add_scaled(&s0[k], v[k]);
        a0 = a0.add_scaled(&s0[k], a[k]);
    }
    // d/dt of the base subspace columns: the point p moves with the base-origin velocity.
    if nbase > 0 {
        let vp = v0.lin + v0.ang.cross(&p); // base-origin velocity (world)
        a0.lin += vp.cross(&v0.ang);
    }
    a0.lin -= g_acc;
    data.velocity[0] = v0;
    data.acceleration[0] = a0;
    let t = &data.joints;
    for ji in 0..t.body.len() {
        let (b, parent) = (t.body[ji], t.parent[ji]);
        let (c, mu) = (t.column[ji], t.multiplier[ji]);
        let s = data.joint_motion[ji];
        let vb = data.velocity[parent].add_scaled(&s, mu * v[c]);
        let sq = Motion {
            ang: s.ang * (mu * v[c]),
            lin: s.lin * (mu * v[c]),
        };
        let ab = data.acceleration[parent]
            .add_scaled(&s, mu * a[c])
            .add_scaled(&vb.cross_motion(&sq), 1.0);
        data.velocity[b] = vb;
        data.acceleration[b] = ab;
    }
    for b in 0..model.bodies.len() {
        let i = &data.body_inertia[b];
        let vb = data.velocity[b];
        let mut f = i.apply(&data.acceleration[b]);
        f += vb.cross_force(&i.apply(&vb));
        data.force[b] = f;
    }
    data.tau.as_mut_slice().fill(0.0);
    let t = &data.joints;
    for ji in (0..t.body.len()).rev() {
        let (b, parent) = (t.body[ji], t.parent[ji]);
        let f = data.force[b];
        data.tau[t.column[ji]] += t.multiplier[ji] * data.joint_motion[ji].dot(&f);
        data.force[parent] += f;
    }
    // Bodies without a joint other than the base do not exist (body i > 0 has a joint), so
    // force[0] now holds the whole tree's wrench.
    let f0 = base_rows(&model.base, &p, &data.force[0]);
    data.tau.as_mut_slice()[..nbase].copy_from_slice(&f0[..nbase]);
}

/// Bias forces `h(q, v)` (Coriolis, centrifugal and gravity; length nv) into `data.bias`:
/// RNEA with zero acceleration. Requires [`forward_kinematics`](crate::forward_kinematics).
///
/// # Errors
/// As [`rnea`].
pub fn bias_forces(model: &Model, data: &mut Data, v: &[f64], g_acc: &Vec3) -> Result<()> {
    let nv = model.nv();
    check_vec("velocity v", v, nv)?;
    // Zero acceleration without allocating: reuse `bias` as the zero vector.
    let mut zero = std::mem::take(&mut data.bias);
    zero.as_mut_slice().fill(0.0);
    let r = rnea(model, data, v, zero.as_slice(), g_acc);
    zero.copy_from(&data.tau);
    data.bias = zero;
    r
}

/// Kinetic energy `½ Σ (m|v_c|² + ωᵀI_cω)` of the bodies for velocity `v` (J), computed
/// body by body (independent of the mass matrix; used to check it). Requires
/// [`forward_kinematics`](crate::forward_kinematics).
///
/// # Errors
/// As [`rnea`].
pub fn kinetic_energy(model: &Model, data: &mut Data, v: &[f64]) -> Result<f64> {
    let nv = model.nv();
    check_vec("velocity v", v, nv)?;
    let zeros = std::mem::take(&mut data.bias);
    let mut zero = zeros;
    zero.as_mut_slice().fill(0.0);
    let r = rnea(model, data, v, zero.as_slice(), &Vec3::zeros());
    data.bias = zero;
    r?;
    let mut e = 0.0;
    for b in 0..model.bodies.len() {
        let i = &data.body_inertia[b];
        let vb = data.velocity[b];
        e += 0.5 * vb.dot(&i.apply(&vb));
    }
    Ok(e)
}

/// The velocity-product acceleration `J̇·v` of every end effector's contact point (world,
/// m/s²) into `out`: the point's acceleration when `v̇ = 0` and gravity is off, the points
/// being those of the last contact kinematics (`data.contact_points`). Requires
/// [`forward_kinematics`](crate::forward_kinematics). Does not allocate.
///
/// # Errors
/// As [`rnea`]; [`crate::Error::InvalidInput`] when `out` is shorter than the end effectors.
pub fn contact_bias_accelerations(
    model: &Model,
    data: &mut Data,
    v: &[f64],
    out: &mut [Vec3],
) -> Result<()> {
    if out.len() < model.end_effectors.len() {
        return Err(crate::Error::invalid(
            "contact_bias_accelerations out",
            "too short",
        ));
    }
    let mut zero = std::mem::take(&mut data.bias);
    zero.as_mut_slice().fill(0.0);
    let r = rnea(model, data, v, zero.as_slice(), &Vec3::zeros());
    data.bias = zero;
    r?;
    point_accelerations(model, data, &Vec3::zeros(), out);
    Ok(())
}

/// `J̇·v` of every end effector's contact point into `out` from the body velocities and
/// accelerations of an RNEA pass at zero joint acceleration under gravity `g_acc` (which
/// shifts every body's spatial acceleration by `−g_acc`, added back here).
fn point_accelerations(model: &Model, data: &Data, g_acc: &Vec3, out: &mut [Vec3]) {
    for (i, e) in model.end_effectors.iter().enumerate() {
        let b = e.body.idx();
        let p = (data.world_from_body[b] * Point3::from(data.contact_points[i])).coords;
        let vb = data.velocity[b];
        let ab = data.acceleration[b];
        let vp = vb.lin + vb.ang.cross(&p);
        out[i] = ab.lin + ab.ang.cross(&p) + vb.ang.cross(&vp) + g_acc;
    }
}

/// What a physics step needs of the dynamics at one state, in one pass over the tree each:
/// the mass matrix ([`mass_matrix`]), the bias forces `h(q, v)` under `g_acc` into
/// `data.bias` ([`bias_forces`]) and the contact points' `J̇·v` into `out`
/// ([`contact_bias_accelerations`]), sharing the body inertias and one RNEA (the
/// velocity-product accelerations are those under gravity shifted by `g_acc`). Requires
/// [`forward_kinematics`](crate::forward_kinematics) and the contact kinematics. Does not
/// allocate.
///
/// # Errors
/// As [`contact_bias_accelerations`].
pub fn step_dynamics(
    model: &Model,
    data: &mut Data,
    v: &[f64],
    g_acc: &Vec3,
    out: &mut [Vec3],
) -> Result<()> {
    check_vec("velocity v", v, model.nv())?;
    if out.len() < model.end_effectors.len() {
        return Err(crate::Error::invalid("step_dynamics out", "too short"));
    }
    mass_matrix(model, data);
    let mut zero = std::mem::take(&mut data.bias);
    zero.as_mut_slice().fill(0.0);
    rnea_passes(model, data, v, zero.as_slice(), g_acc);
    zero.copy_from(&data.tau);
    data.bias = zero;
    point_accelerations(model, data, g_acc, out);
    Ok(())
}

/// Factors the mass matrix of the last [`mass_matrix`] as `M = Lᵀ·D·L` into
/// `data.mass_factor` and `data.mass_pivots`, along the coordinate tree `data.mass_tree`
/// (Featherstone's LTDL, *Rigid Body Dynamics Algorithms* Table 6.3): the work and the factor
/// follow the tree's branches, with no fill-in, O(n·d²) for depth d instead of the dense
/// O(n³); each row is stored along its chain, so that the update of an ancestor's row is one
/// contiguous run. `false` (the factor then unusable) when a pivot is not positive, not
/// finite or below 1e-13 of its diagonal entry: `M` singular or too ill-conditioned to trust
/// (a massless link), when a caller must fall back to a method that does not need `M⁻¹`.
/// Does not allocate.
pub fn mass_matrix_factor(model: &Model, data: &mut Data) -> bool {
    let n = model.nv();
    let m = data.mass_matrix.as_slice();
    let tree = &data.mass_tree;
    let l = &mut data.mass_factor;
    let d = &mut data.mass_pivots;
    match tree.layout() {
        Some((start, chain)) => factor_along(m, n, tree.root(), &Flat { start, chain }, l, d),
        None => factor_along(m, n, tree.root(), tree, l, d),
    }
}

/// Where each row of the factor is stored and which coordinates its entries are: the tree's
/// [`CoordinateTree::range`] and [`CoordinateTree::ancestors`], or the same read off its
/// stored layout without a lookup each ([`Flat`]).
///
/// [`CoordinateTree::range`]: crate::model::CoordinateTree::range
/// [`CoordinateTree::ancestors`]: crate::model::CoordinateTree::ancestors
trait Rows {
    fn range(&self, i: usize) -> std::ops::Range<usize>;
    fn ancestors(&self, i: usize) -> &[usize];
}

impl Rows for crate::model::CoordinateTree {
    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        crate::model::CoordinateTree::range(self, i)
    }
    #[inline]
    fn ancestors(&self, i: usize) -> &[usize] {
        crate::model::CoordinateTree::ancestors(self, i)
    }
}

/// A stored tree layout ([`CoordinateTree::layout`](crate::model::CoordinateTree::layout)).
struct Flat<'a> {
    start: &'a [usize],
    chain: &'a [usize],
}

impl Rows for Flat<'_> {
    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i]..self.start[i + 1]
    }
    #[inline]
    fn ancestors(&self, i: usize) -> &[usize] {
        &self.chain[self.start[i]..self.start[i + 1]]
    }
}

/// Whether a pivot `dk` of the factor can be trusted against its diagonal entry `mkk`.
#[inline]
fn pivot_ok(dk: f64, mkk: f64) -> bool {
    dk.is_finite() && dk > 0.0 && dk > 1e-13 * mkk.abs()
}

/// [`mass_matrix_factor`]'s elimination, rows as `rows` has them, with a root block of `r`
/// coordinates (an ancestor of every other: the last `r` of each later row's chain) updated
/// in its lower triangle (it is symmetric) in a fixed-size array and factored last.
fn factor_along(
    m: &[f64],
    n: usize,
    r: usize,
    rows: &impl Rows,
    l: &mut [f64],
    d: &mut [f64],
) -> bool {
    // M is symmetric and column-major: its column i is row i.
    for i in 0..n {
        let mi = &m[i * n..(i + 1) * n];
        d[i] = mi[i];
        for (x, &j) in l[rows.range(i)].iter_mut().zip(rows.ancestors(i)) {
            *x = mi[j];
        }
    }
    let mut s = [[0.0f64; MAX_ROOT]; MAX_ROOT];
    for (a, row) in s.iter_mut().enumerate().take(r) {
        row[..=a].copy_from_slice(&m[a * n..a * n + a + 1]);
    }
    for k in (r..n).rev() {
        let dk = d[k];
        if !pivot_ok(dk, m[k * n + k]) {
            return false;
        }
        let inv = 1.0 / dk;
        let rk = rows.range(k);
        let ck = rows.ancestors(k);
        // Below the root block, its r ancestors there are the last of k's chain.
        let depth = ck.len() - r;
        // Rows of ancestors lie before row k in the flat list.
        let (lo, hi) = l.split_at_mut(rk.start);
        let lk = &mut hi[..rk.len()];
        for t in 0..depth {
            let i = ck[t];
            let lki = lk[t];
            let a = lki * inv;
            d[i] -= a * lki;
            // The ancestors of i are the rest of k's chain.
            for (x, y) in lo[rows.range(i)].iter_mut().zip(&lk[t + 1..]) {
                *x -= a * y;
            }
            lk[t] = a;
        }
        let mut u = [0.0f64; MAX_ROOT];
        for (x, &i) in lk[depth..].iter_mut().zip(&ck[depth..]) {
            u[i] = *x;
            *x *= inv;
        }
        for (a, row) in s.iter_mut().enumerate().take(r) {
            let ua = u[a] * inv;
            for (x, ub) in row[..=a].iter_mut().zip(&u) {
                *x -= ua * ub;
            }
        }
    }
    // The root block, dense: coordinate k's ancestors are k − 1, …, 0.
    for k in (0..r).rev() {
        let dk = s[k][k];
        if !pivot_ok(dk, m[k * n + k]) {
            return false;
        }
        d[k] = dk;
        let inv = 1.0 / dk;
        let sk = s[k];
        for i in (0..k).rev() {
            let a = sk[i] * inv;
            for (x, y) in s[i][..=i].iter_mut().zip(&sk) {
                *x -= a * y;
            }
        }
        for (x, &i) in l[rows.range(k)].iter_mut().zip(rows.ancestors(k)) {
            *x = sk[i] * inv;
        }
    }
    true
}

/// `x ← L⁻ᵀ·x` with the factor of the last successful [`mass_matrix_factor`] (the first
/// half of [`mass_matrix_solve`]): for a row `j` of a Jacobian, `(j·L⁻¹)ᵀ`, so that
/// `J·M⁻¹·Kᵀ = (J·L⁻¹)·D⁻¹·(K·L⁻¹)ᵀ`. With `support` (ascending, closed under the tree's
/// ancestors, holding every nonzero of `x`: the base and a body's chain, for a point
/// Jacobian on that body) only those entries are read and written, and the result is
/// zero elsewhere (Featherstone: `J·L⁻¹` is as sparse as `J`). `x` may hold numbers or, for
/// three right-hand sides at once (the rows of a point Jacobian), [`Vec3`]s. Does not
/// allocate.
pub fn mass_matrix_solve_lt<T>(model: &Model, data: &Data, x: &mut [T], support: Option<&[usize]>)
where
    T: Copy + std::ops::SubAssign + std::ops::Mul<f64, Output = T>,
{
    let tree = &data.mass_tree;
    let one = |i: usize, x: &mut [T]| {
        let xi = x[i];
        for (&j, &lij) in tree
            .ancestors(i)
            .iter()
            .zip(&data.mass_factor[tree.range(i)])
        {
            x[j] -= xi * lij;
        }
    };
    match support {
        Some(s) => s.iter().rev().for_each(|&i| one(i, x)),
        None => (0..model.nv()).rev().for_each(|i| one(i, x)),
    }
}

/// `x ← L⁻¹·x` with the factor of the last successful [`mass_matrix_factor`] (the second
/// half of [`mass_matrix_solve`]: `M⁻¹·Jᵀ·f = L⁻¹·D⁻¹·(J·L⁻¹)ᵀ·f`). Does not allocate.
pub fn mass_matrix_solve_l(model: &Model, data: &Data, x: &mut [f64]) {
    let tree = &data.mass_tree;
    for i in 0..model.nv() {
        let mut s = x[i];
        for (&j, &lij) in tree
            .ancestors(i)
            .iter()
            .zip(&data.mass_factor[tree.range(i)])
        {
            s -= lij * x[j];
        }
        x[i] = s;
    }
}

/// Solves `M·x = b` in place (`x` holds `b`, length nv) with the factor of the last
/// successful [`mass_matrix_factor`]: `x = L⁻¹·D⁻¹·L⁻ᵀ·b`, along the tree. Does not
/// allocate.
pub fn mass_matrix_solve(model: &Model, data: &Data, x: &mut [f64]) {
    mass_matrix_solve_lt(model, data, x, None);
    for (xi, d) in x.iter_mut().zip(&data.mass_pivots) {
        *xi /= d;
    }
    mass_matrix_solve_l(model, data, x);
}
