//! Small `f64` geometry and numerics shared by every module: aliases over nalgebra, URDF's
//! roll–pitch–yaw convention, the world-frame spatial algebra the dynamics uses,
//! conventions.md's tangent basis, the input checks of vectors (length, finiteness), and an
//! allocation-free in-place LU solve.
//!
//! Spatial vectors here are Plücker coordinates **about the world origin, in world axes**
//! (Featherstone's notation, angular part first). Working in one frame makes composite
//! inertias plain sums and keeps the floating-base coordinates of conventions.md (base-origin
//! velocity and angular velocity, both in world axes) a fixed linear map. The handful of
//! operations needed is written out here rather than pulled from a crate: nalgebra has no
//! spatial algebra, and the available spatial crates allocate or use other conventions.

use nalgebra as na;

use crate::error::{Error, Result};

/// The largest length (m) a geometric input may have (a collision shape's size, an
/// obstacle's size or position): 1000 km, far beyond any robot or wall, and small enough that
/// the collision library's arithmetic (parry) stays finite.
pub const MAX_LENGTH: f64 = 1e6;

/// `v` as a message shows it: as written for everyday magnitudes, in exponent form when
/// very large or small (`1e308`, not 309 digits).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// 3-vector in metres, newtons, … (the frame is said where it is used).
pub type Vec3 = na::Vector3<f64>;
/// 3 × 3 matrix (rotations, inertia tensors).
pub type Mat3 = na::Matrix3<f64>;
/// Rigid transform (rotation + translation); `a_from_b` maps coordinates in frame b to frame a.
pub type Iso3 = na::Isometry3<f64>;
/// Unit quaternion rotation.
pub type Rot3 = na::UnitQuaternion<f64>;

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Rotation `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (URDF's `rpy`).
#[inline]
pub fn rot_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rot3 {
    Rot3::from_euler_angles(roll, pitch, yaw)
}

/// Roll, pitch, yaw of a rotation, inverse of [`rot_from_rpy`] (pitch in `[-π/2, π/2]`).
#[inline]
pub fn rpy_from_rot(r: &Rot3) -> [f64; 3] {
    let (roll, pitch, yaw) = r.euler_angles();
    [roll, pitch, yaw]
}

/// A pose `[x, y, z, roll, pitch, yaw]` (conventions.md) as a transform `world_from_frame`.
#[inline]
pub fn iso_from_pose(p: &[f64; 6]) -> Iso3 {
    Iso3::from_parts(
        na::Translation3::new(p[0], p[1], p[2]),
        rot_from_rpy(p[3], p[4], p[5]),
    )
}

/// A pose from 6 numbers `[x, y, z, roll, pitch, yaw]` or 7 `[x, y, z, qx, qy, qz, qw]`
/// (position and unit quaternion, scalar last as in ROS and Pinocchio's XYZQUAT; normalised),
/// the form that has no singularity (a head-up pose on a wall is pitch −π/2 in rpy).
///
/// # Errors
/// [`Error::InvalidInput`] naming `what` for another count, a non-finite number or a zero
/// quaternion.
pub fn iso_from_numbers(what: &str, v: &[f64]) -> Result<Iso3> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Error::invalid(what, format!("{v:?} is not finite")));
    }
    match v.len() {
        6 => Ok(iso_from_pose(&[v[0], v[1], v[2], v[3], v[4], v[5]])),
        7 => {
            let q = na::Quaternion::new(v[6], v[3], v[4], v[5]);
            if q.norm() < 1e-9 {
                return Err(Error::invalid(
                    what,
                    format!("{v:?}: the quaternion is zero"),
                ));
            }
            Ok(Iso3::from_parts(
                na::Translation3::new(v[0], v[1], v[2]),
                na::UnitQuaternion::from_quaternion(q),
            ))
        }
        n => Err(Error::invalid(
            what,
            format!(
                "{n} numbers: give [x, y, z, roll, pitch, yaw] (6) or [x, y, z, qx, qy, qz, qw] (7)"
            ),
        )),
    }
}

/// The pose `[x, y, z, roll, pitch, yaw]` of a transform.
#[inline]
pub fn pose_from_iso(t: &Iso3) -> [f64; 6] {
    let [r, p, y] = rpy_from_rot(&t.rotation);
    [t.translation.x, t.translation.y, t.translation.z, r, p, y]
}

/// A spatial motion vector (twist or spatial acceleration) about the world origin, world
/// axes: `ang` = angular velocity (rad/s), `lin` = velocity of the body point that currently
/// coincides with the world origin (m/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part.
    pub ang: Vec3,
    /// Linear part (at the world origin).
    pub lin: Vec3,
}

/// A spatial force (wrench) about the world origin, world axes: `ang` = moment about the
/// world origin (N·m), `lin` = force (N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the world origin.
    pub ang: Vec3,
    /// Force.
    pub lin: Vec3,
}

impl Motion {
    /// The zero motion.
    pub const ZERO: Motion = Motion {
        ang: Vec3::new(0.0, 0.0, 0.0),
        lin: Vec3::new(0.0, 0.0, 0.0),
    };
    /// `self × m` (spatial motion cross product).
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }
    /// `self ×* f` (spatial force cross product).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }
    /// The pairing `mᵀ f` (power).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }
    /// `self + k·m`.
    #[inline]
    pub fn add_scaled(&self, m: &Motion, k: f64) -> Motion {
        Motion {
            ang: self.ang + m.ang * k,
            lin: self.lin + m.lin * k,
        }
    }
}

impl Force {
    /// The zero force.
    pub const ZERO: Force = Force {
        ang: Vec3::new(0.0, 0.0, 0.0),
        lin: Vec3::new(0.0, 0.0, 0.0),
    };
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

/// A rigid-body spatial inertia about the world origin, world axes: mass `m` (kg), first
/// moment `h = m·c` (kg·m, c = centre of mass) and rotational inertia `i_o` about the world
/// origin (kg·m²). Composite inertias are sums of these.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Mass.
    pub m: f64,
    /// First moment of mass `m·c`.
    pub h: Vec3,
    /// Rotational inertia about the world origin.
    pub i_o: Mat3,
}

impl Inertia {
    /// The zero inertia.
    pub fn zero() -> Inertia {
        Inertia {
            m: 0.0,
            h: Vec3::zeros(),
            i_o: Mat3::zeros(),
        }
    }
    /// From mass, centre of mass and inertia about the centre of mass (all world axes).
    #[inline]
    pub fn from_com(m: f64, c: &Vec3, i_c: &Mat3) -> Inertia {
        let cx = skew(c);
        Inertia {
            m,
            h: c * m,
            i_o: i_c - cx * cx * m,
        }
    }
    /// `I·v` (momentum of motion v).
    #[inline]
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            ang: self.i_o * v.ang + self.h.cross(&v.lin),
            lin: v.lin * self.m - self.h.cross(&v.ang),
        }
    }
    /// `self += o`.
    #[inline]
    pub fn add(&mut self, o: &Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

/// The tangent basis of conventions.md for a unit normal `n`: `t1 = normalise(a − (a·n)n)` with
/// `a = e_x` (`e_y` when `|n·e_x| > 0.9`), `t2 = n × t1`.
pub fn tangent_basis(n: &Vec3) -> [Vec3; 2] {
    let a = if n.x.abs() > 0.9 {
        Vec3::y()
    } else {
        Vec3::x()
    };
    let t1 = (a - n * a.dot(n)).normalize();
    [t1, n.cross(&t1)]
}

#[inline]
fn check_finite(what: &str, v: &[f64]) -> Result<()> {
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::invalid(what, format!("element {i} is {x}")));
    }
    Ok(())
}

/// Checks that `v` has length `n` and is finite.
#[inline]
pub(crate) fn check_vec(what: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::invalid(
            what,
            format!("length {} where the model needs {n}", v.len()),
        ));
    }
    check_finite(what, v)
}

/// Solves `A x = b` in place by LU with partial pivoting (the same elimination, in the same
/// order, as nalgebra's `LU`): `a` is `n × n` column-major and is overwritten by its factors,
/// `b` by `x`; `swaps` is scratch (capacity `n` keeps it allocation-free). `false` when `A`
/// is singular. Written here because nalgebra's decompositions of dynamic matrices allocate
/// their permutation and copy their input, and the physics step must not allocate.
pub fn lu_solve_in_place(
    a: &mut [f64],
    n: usize,
    b: &mut [f64],
    swaps: &mut Vec<(usize, usize)>,
) -> bool {
    swaps.clear();
    let (a, b) = (&mut a[..n * n], &mut b[..n]);
    for i in 0..n {
        // First row of largest magnitude in column i, from the diagonal down.
        let col = &a[i * n..(i + 1) * n];
        let mut piv = i;
        let mut best = col[i].abs();
        for (r, v) in col.iter().enumerate().skip(i + 1) {
            if v.abs() > best {
                best = v.abs();
                piv = r;
            }
        }
        let diag = col[piv];
        if diag == 0.0 {
            continue;
        }
        if piv != i {
            swaps.push((i, piv));
            for c in a.chunks_exact_mut(n) {
                c.swap(i, piv);
            }
        }
        let inv = 1.0 / diag;
        let (left, right) = a.split_at_mut((i + 1) * n);
        let l = &mut left[i * n + i + 1..];
        for x in l.iter_mut() {
            *x *= inv;
        }
        let l = &*l;
        for col in right.chunks_exact_mut(n) {
            let p = col[i];
            for (x, li) in col[i + 1..].iter_mut().zip(l) {
                *x += -p * li;
            }
        }
    }
    for &(i, j) in swaps.iter() {
        b.swap(i, j);
    }
    // L y = b (unit diagonal), then U x = y.
    for (i, col) in a.chunks_exact(n).enumerate() {
        let (head, tail) = b.split_at_mut(i + 1);
        let coeff = head[i];
        for (x, li) in tail.iter_mut().zip(&col[i + 1..]) {
            *x += -coeff * li;
        }
    }
    for (i, col) in a.chunks_exact(n).enumerate().rev() {
        let d = col[i];
        if d == 0.0 {
            return false;
        }
        let coeff = b[i] / d;
        b[i] = coeff;
        for (x, ui) in b[..i].iter_mut().zip(&col[..i]) {
            *x += -coeff * ui;
        }
    }
    true
}

/// Solves `A x = b` in place for a symmetric positive definite `A` by `A = L·D·Lᵀ` (the
/// square-root-free Cholesky): `a` is `n × n` column-major, of which the lower triangle is
/// read and overwritten by `L` (unit diagonal) with `D` on the diagonal; `b` becomes `x`.
/// `false` (and `a`, `b` spoilt) when a pivot is not positive and finite or falls below
/// 1e-12 of its diagonal entry: `A` is not (numerically) positive definite, and the caller
/// should take an LU of a fresh copy. Half the work of [`lu_solve_in_place`];
/// allocation-free.
pub fn cholesky_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    let (a, b) = (&mut a[..n * n], &mut b[..n]);
    for j in 0..n {
        let (left, right) = a.split_at_mut(j * n);
        let col = &mut right[..n];
        let diag = col[j];
        // col[j..] -= Σ_k L[j][k]·d_k·L[j..][k].
        for k in 0..j {
            let ck = &left[k * n..(k + 1) * n];
            let f = ck[j] * ck[k];
            for (x, l) in col[j..].iter_mut().zip(&ck[j..]) {
                *x -= f * l;
            }
        }
        let d = col[j];
        if !(d.is_finite() && d > 1e-12 * diag.abs()) {
            return false;
        }
        let inv = 1.0 / d;
        for x in &mut col[j + 1..] {
            *x *= inv;
        }
    }
    // L y = b, D z = y, Lᵀ x = z.
    for j in 0..n {
        let col = &a[j * n..(j + 1) * n];
        let y = b[j];
        for (x, l) in b[j + 1..].iter_mut().zip(&col[j + 1..]) {
            *x -= y * l;
        }
    }
    for j in (0..n).rev() {
        let col = &a[j * n..(j + 1) * n];
        let mut s = b[j] / col[j];
        for (x, l) in b[j + 1..].iter().zip(&col[j + 1..]) {
            s -= x * l;
        }
        b[j] = s;
    }
    true
}

/// Solves `G·x = r` in place for a symmetric positive definite `G` of `k × k` blocks of
/// 3 × 3 (`k = r.len()`), block `(i, j)` for `i ≥ j` at `g[i·k + j]` (the lower triangle; the
/// rest is not read), by a block Cholesky `G = L·Lᵀ`: `g` is overwritten by `L`'s blocks,
/// with the inverse of each diagonal block in its place, and `r` by `x`. `false` when a
/// pivot is not positive, not finite or below 1e-12 of its diagonal entry (the test of
/// [`cholesky_solve_in_place`]): `G` singular or too ill-conditioned to trust. Fixed-size
/// blocks: the contact system of a 3-D contact per block, the physics step's hot loop. Does
/// not allocate.
pub fn block_cholesky_solve(g: &mut [Mat3], r: &mut [Vec3]) -> bool {
    let k = r.len();
    let g = &mut g[..k * k];
    for j in 0..k {
        let mut d = g[j * k + j];
        let diag = [d[(0, 0)], d[(1, 1)], d[(2, 2)]];
        for t in 0..j {
            let l = g[j * k + t];
            d -= l * l.transpose();
        }
        let Some(inv) = cholesky3_inverse(&d, &diag) else {
            return false;
        };
        g[j * k + j] = inv;
        for i in j + 1..k {
            let mut a = g[i * k + j];
            for t in 0..j {
                a -= g[i * k + t] * g[j * k + t].transpose();
            }
            g[i * k + j] = a * inv.transpose();
        }
    }
    for j in 0..k {
        let mut y = r[j];
        for t in 0..j {
            y -= g[j * k + t] * r[t];
        }
        r[j] = g[j * k + j] * y;
    }
    for j in (0..k).rev() {
        let mut x = r[j];
        for i in j + 1..k {
            x -= g[i * k + j].transpose() * r[i];
        }
        r[j] = g[j * k + j].transpose() * x;
    }
    true
}

/// `L⁻¹` for the Cholesky factor `L` (lower) of a 3 × 3 `a = L·Lᵀ`, `None` when a pivot
/// `Lᵢᵢ²` is not above `1e-12·diag[i]` (or not finite).
#[inline]
fn cholesky3_inverse(a: &Mat3, diag: &[f64; 3]) -> Option<Mat3> {
    let ok = |p: f64, d: f64| p.is_finite() && p > 1e-12 * d.abs();
    let p0 = a[(0, 0)];
    if !ok(p0, diag[0]) {
        return None;
    }
    let l00 = p0.sqrt();
    let (l10, l20) = (a[(1, 0)] / l00, a[(2, 0)] / l00);
    let p1 = a[(1, 1)] - l10 * l10;
    if !ok(p1, diag[1]) {
        return None;
    }
    let l11 = p1.sqrt();
    let l21 = (a[(2, 1)] - l20 * l10) / l11;
    let p2 = a[(2, 2)] - l20 * l20 - l21 * l21;
    if !ok(p2, diag[2]) {
        return None;
    }
    let l22 = p2.sqrt();
    // The inverse of a lower triangle, lower.
    let (i00, i11, i22) = (1.0 / l00, 1.0 / l11, 1.0 / l22);
    let i10 = -l10 * i00 * i11;
    let i21 = -l21 * i11 * i22;
    let i20 = -(l20 * i00 + l21 * i10) * i22;
    Some(Mat3::new(i00, 0.0, 0.0, i10, i11, 0.0, i20, i21, i22))
}

/// A uniform number in [0, 1) from the counters `(seed, i, k)`: SplitMix64's finaliser over
/// a mix of the three. Counter-based, so draw `k` of item `i` is the same whoever computes
/// it, in any order (sweep points and Monte Carlo trials split across threads, shards and
/// machines).
pub fn counter_uniform(seed: u64, i: u64, k: u64) -> f64 {
    let mut z = seed
        .wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(k.wrapping_mul(0xD1B5_4A32_D192_ED03))
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// The length of the polyline through `points` (m; 0 for fewer than two).
pub fn path_length(points: &[Vec3]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The largest `|a_i − b_i|` (the ∞-norm of the difference; 0 for empty slices): how far a
/// configuration moves from another in its fastest coordinate.
pub fn max_abs_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rpy_is_rz_ry_rx() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let expect = na::Rotation3::from_axis_angle(&Vec3::z_axis(), y)
            * na::Rotation3::from_axis_angle(&Vec3::y_axis(), p)
            * na::Rotation3::from_axis_angle(&Vec3::x_axis(), r);
        let got = rot_from_rpy(r, p, y).to_rotation_matrix();
        assert_relative_eq!(got.matrix(), expect.matrix(), epsilon = 1e-14);
        let back = rpy_from_rot(&rot_from_rpy(r, p, y));
        assert_relative_eq!(back[0], r, epsilon = 1e-12);
        assert_relative_eq!(back[1], p, epsilon = 1e-12);
        assert_relative_eq!(back[2], y, epsilon = 1e-12);
    }

    #[test]
    fn inertia_apply_matches_point_mass_momentum() {
        // A point mass m at c moving with twist (ω, v_O): linear momentum m·(v_O + ω × c),
        // angular momentum about O: c × p.
        let m = 2.5;
        let c = Vec3::new(0.3, -0.2, 1.1);
        let v = Motion {
            ang: Vec3::new(0.4, 0.1, -0.3),
            lin: Vec3::new(-1.0, 0.5, 0.2),
        };
        let f = Inertia::from_com(m, &c, &Mat3::zeros()).apply(&v);
        let p = (v.lin + v.ang.cross(&c)) * m;
        assert_relative_eq!(f.lin, p, epsilon = 1e-12);
        assert_relative_eq!(f.ang, c.cross(&p), epsilon = 1e-12);
    }

    #[test]
    fn lu_solve_matches_nalgebra_and_detects_singular() {
        let n = 5;
        let m = na::DMatrix::<f64>::from_fn(n, n, |r, c| {
            ((r * 7 + c * 3) % 11) as f64 - 5.0 + if r == c { 0.5 } else { 0.0 }
        });
        let b = na::DVector::<f64>::from_fn(n, |r, _| r as f64 - 2.0);
        let expect = m.clone().lu().solve(&b).unwrap();
        let mut a: Vec<f64> = m.as_slice().to_vec();
        let mut x: Vec<f64> = b.as_slice().to_vec();
        let mut swaps = Vec::with_capacity(n);
        assert!(lu_solve_in_place(&mut a, n, &mut x, &mut swaps));
        for i in 0..n {
            // The same elimination in the same order: equal to the last bit.
            assert_eq!(x[i], expect[i], "component {i}");
        }
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut x = vec![1.0, 1.0];
        assert!(!lu_solve_in_place(&mut a, 2, &mut x, &mut swaps));
    }
}
