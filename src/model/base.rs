//! How the robot's base moves — floating, planar or fixed — and the one home of the maps
//! between base coordinates and the world: wrenches to base rows and back, twists to
//! coordinates, the base columns of a point Jacobian, a contact's tangent directions.

use crate::math::Vec3;

/// How the base (root link) moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Base {
    /// 6-DoF floating base: velocity coordinates `[v; ω]`, the base-origin velocity and the
    /// angular velocity, both in world axes.
    Floating,
    /// Planar base: translation in the plane ⊥ `normal` and rotation about it; velocity
    /// coordinates `[v·t1, v·t2, ω·n]` (world axes).
    Planar {
        /// Unit plane normal in world axes (the URDF planar joint's axis).
        normal: Vec3,
        /// In-plane unit directions of the two translational coordinates.
        tangents: [Vec3; 2],
    },
    /// Bolted to the world (the URDF root link is `world`, fixed to the robot).
    Fixed,
}

impl Base {
    /// Number of base velocity coordinates (6, 3 or 0).
    pub fn nv(&self) -> usize {
        match self {
            Base::Floating => 6,
            Base::Planar { .. } => 3,
            Base::Fixed => 0,
        }
    }
    /// `floating`, `planar` or `fixed`.
    pub fn kind(&self) -> &'static str {
        match self {
            Base::Floating => "floating",
            Base::Planar { .. } => "planar",
            Base::Fixed => "fixed",
        }
    }
    /// Base coordinates of a world wrench `w = [F; M]` (N, N·m about the base origin, world
    /// axes): all six for a floating base, `[F·t1, F·t2, M·n]` for a planar one (the rest
    /// zero), zeros for a fixed base. The base rows of the balance `Σ J_baseᵀ f = g_base − w`.
    #[inline]
    pub fn wrench_to_rows(&self, w: &[f64; 6]) -> [f64; 6] {
        let f = Vec3::new(w[0], w[1], w[2]);
        let m = Vec3::new(w[3], w[4], w[5]);
        match self {
            Base::Floating => *w,
            Base::Planar { normal, tangents } => [
                tangents[0].dot(&f),
                tangents[1].dot(&f),
                normal.dot(&m),
                0.0,
                0.0,
                0.0,
            ],
            Base::Fixed => [0.0; 6],
        }
    }
    /// The world force and moment (N, N·m about the base origin) of base-coordinate rows `r`
    /// (length [`nv`](Self::nv)): the inverse of [`wrench_to_rows`](Self::wrench_to_rows) on
    /// the wrenches a base can carry.
    #[inline]
    pub fn rows_to_wrench(&self, r: &[f64]) -> (Vec3, Vec3) {
        match self {
            Base::Floating => (Vec3::new(r[0], r[1], r[2]), Vec3::new(r[3], r[4], r[5])),
            Base::Planar { normal, tangents } => {
                (tangents[0] * r[0] + tangents[1] * r[1], normal * r[2])
            }
            Base::Fixed => (Vec3::zeros(), Vec3::zeros()),
        }
    }
    /// Base velocity coordinates (conventions.md) of a world twist (`lin`: base-origin
    /// velocity, `ang`: angular velocity; world axes), the first [`nv`](Self::nv) entries
    /// used; `None` when the base cannot move so (a twist that leaves a planar base's plane,
    /// any motion of a fixed base; 1e-12 tolerance).
    pub fn twist_to_coordinates(&self, lin: &Vec3, ang: &Vec3) -> Option<[f64; 6]> {
        let r = self.wrench_to_rows(&[lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]);
        let (l, a) = self.rows_to_wrench(&r[..self.nv()]);
        ((lin - l).norm() <= 1e-12 && (ang - a).norm() <= 1e-12).then_some(r)
    }
    /// The base part of a point Jacobian: column `k < nv` is the world velocity of a point at
    /// offset `r` (world) from the base origin and the angular velocity, for a unit velocity
    /// of base coordinate `k`. Floating: `e_k` then `e_k × r` with `ω = e_k`; planar: `t1`,
    /// `t2`, then `n × r` with `ω = n`. Entries from `nv` on are zero.
    #[inline]
    pub fn jacobian_columns(&self, r: &Vec3) -> [(Vec3, Vec3); 6] {
        let z = Vec3::zeros();
        let mut c = [(z, z); 6];
        match self {
            Base::Floating => {
                for k in 0..3 {
                    let e = Vec3::ith(k, 1.0);
                    c[k] = (e, z);
                    c[3 + k] = (e.cross(r), e);
                }
            }
            Base::Planar { normal, tangents } => {
                c[0] = (tangents[0], z);
                c[1] = (tangents[1], z);
                c[2] = (normal.cross(r), *normal);
            }
            Base::Fixed => {}
        }
        c
    }
    /// The tangent directions of a contact with unit normal `n` (world): conventions.md's
    /// tangent basis, or for a planar base the one in-plane direction `normalise(n_plane × n)`
    /// and zero (a planar robot's contact forces stay in its plane).
    pub fn contact_tangents(&self, n: &Vec3) -> [Vec3; 2] {
        match self {
            Base::Planar { normal, .. } => [normal.cross(n).normalize(), Vec3::zeros()],
            _ => crate::math::tangent_basis(n),
        }
    }
    /// The plane normal of a planar base (world), `None` for the others.
    pub fn plane_normal(&self) -> Option<Vec3> {
        match self {
            Base::Planar { normal, .. } => Some(*normal),
            _ => None,
        }
    }
    /// Names of the base velocity coordinates (conventions.md).
    pub fn coordinate_names(&self) -> &'static [&'static str] {
        match self {
            Base::Floating => &[
                "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
            ],
            Base::Planar { normal, .. } if normal.z.abs() > 1.0 - 1e-12 => {
                &["base_vx", "base_vy", "base_wz"]
            }
            Base::Planar { .. } => &["base_v1", "base_v2", "base_wn"],
            Base::Fixed => &[],
        }
    }
}
