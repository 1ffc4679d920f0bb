//! The environment of a hold set as collision shapes: its obstacles (half-spaces, boxes,
//! spheres, mesh hulls), posed in world, built once from the hold set's `environment:`
//! description.

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::SharedShape;

use super::model::{mesh_hull, to_pose};
use crate::error::Result;
use crate::holds::{EnvShape, HoldSet};
use crate::math::{iso_from_pose, rot_from_rpy, Iso3};

/// How near parallel (the cosine of the angle between their normals) a hold and an obstacle
/// are the same surface: an end effector on the hold does not meet the obstacle there, and a
/// hold less parallel than this is in a corner with it.
pub const CORNER_PARALLEL: f64 = 0.95;

/// An obstacle, posed in world.
#[derive(Clone)]
pub struct Obstacle {
    /// Name from the hold set.
    pub name: String,
    /// `world_from_shape`.
    pub pose: Pose,
    /// The shape.
    pub shape: SharedShape,
    /// Friction coefficient of its surface (from the hold set, μ ≥ 0).
    pub friction: f64,
    pub(crate) aabb: Aabb,
    /// A half-space's outward normal (world).
    plane: Option<crate::math::Vec3>,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .finish()
    }
}

/// The environment of a hold set: its obstacles.
#[derive(Clone, Debug, Default)]
pub struct Environment {
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
}

impl Environment {
    /// The direction away from the obstacle nearest to `p` (world, unit): from its surface's
    /// closest point to `p`, or out of it when `p` is inside. `None` without obstacles (or
    /// on a surface, where no direction is defined).
    pub fn away_from_nearest(&self, p: &crate::math::Vec3) -> Option<crate::math::Vec3> {
        let pt = Vector::new(p.x, p.y, p.z);
        let (proj, _) = self
            .obstacles
            .iter()
            .map(|o| {
                let proj = o.shape.project_point(&o.pose, pt, false);
                (proj, (proj.point - pt).length())
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        let d = crate::math::Vec3::new(p.x - proj.point.x, p.y - proj.point.y, p.z - proj.point.z);
        let d = if proj.is_inside { -d } else { d };
        d.try_normalize(1e-12)
    }

    /// Whether `p` is inside an obstacle by more than `margin` (m): a point a limb cannot
    /// reach, a hold that cannot be there.
    pub fn inside(&self, p: &crate::math::Vec3, margin: f64) -> bool {
        self.penetration(p).is_some_and(|(_, depth)| depth > margin)
    }

    /// The obstacle `p` is deepest inside (its index) and how deep (m: the distance to its
    /// surface), or `None` when `p` is inside none.
    pub fn penetration(&self, p: &crate::math::Vec3) -> Option<(usize, f64)> {
        self.signed(p)
            .filter(|(_, d, _)| *d < 0.0)
            .map(|(i, d, _)| (i, -d))
    }

    /// The obstacle surface `p` is deepest inside, or else nearest to: its index, the signed
    /// distance of `p` from it (m; negative inside), the surface's closest point and its unit
    /// normal there, out of the obstacle (on the surface itself, within 1e-9 m, a half-space's
    /// own normal, or the gradient of the signed distance by central differences). `None` without obstacles, or where no
    /// normal is defined. No allocation.
    pub fn surface(
        &self,
        p: &crate::math::Vec3,
    ) -> Option<(usize, f64, crate::math::Vec3, crate::math::Vec3)> {
        let (i, d, s) = self.signed(p)?;
        let o = &self.obstacles[i];
        let n = if d.abs() > 1e-9 {
            (p - s) / d
        } else if let Some(n) = o.plane {
            n
        } else {
            let h = 1e-6;
            let mut g = crate::math::Vec3::zeros();
            for k in 0..3 {
                let mut e = crate::math::Vec3::zeros();
                e[k] = h;
                g[k] = signed_distance(o, &(p + e)) - signed_distance(o, &(p - e));
            }
            g.try_normalize(1e-12)?
        };
        n.iter().all(|x| x.is_finite()).then_some((i, d, s, n))
    }

    /// The obstacle of the least signed distance from `p`, that distance, and the surface's
    /// closest point.
    fn signed(&self, p: &crate::math::Vec3) -> Option<(usize, f64, crate::math::Vec3)> {
        let pt = Vector::new(p.x, p.y, p.z);
        self.obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| {
                let proj = o.shape.project_point(&o.pose, pt, false);
                let d = (proj.point - pt).length();
                let s = crate::math::Vec3::new(proj.point.x, proj.point.y, proj.point.z);
                (i, if proj.is_inside { -d } else { d }, s)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The obstacles of `holds` (`environment:` section).
    ///
    /// # Errors
    /// [`Error::Io`](crate::Error::Io) or [`Error::InvalidInput`](crate::Error::InvalidInput)
    /// for a mesh that cannot be read or is degenerate.
    pub fn from_holds(holds: &HoldSet) -> Result<Environment> {
        let mut obstacles = Vec::new();
        for e in &holds.environment {
            let (pose, shape) = match &e.shape {
                EnvShape::HalfSpace { point, normal } => (
                    to_pose(&Iso3::translation(point.x, point.y, point.z)),
                    SharedShape::halfspace(Vector::new(normal.x, normal.y, normal.z)),
                ),
                EnvShape::Box { center, size, rpy } => (
                    to_pose(&Iso3::from_parts(
                        nalgebra::Translation3::from(*center),
                        rot_from_rpy(rpy[0], rpy[1], rpy[2]),
                    )),
                    SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                ),
                EnvShape::Sphere { center, radius } => (
                    to_pose(&Iso3::translation(center.x, center.y, center.z)),
                    SharedShape::ball(*radius),
                ),
                EnvShape::Mesh { file, scale, pose } => {
                    let (s, _) = mesh_hull(&format!("environment '{}'", e.name), file, scale)?;
                    (to_pose(&iso_from_pose(pose)), s)
                }
            };
            let aabb = shape.compute_aabb(&pose);
            let plane = match &e.shape {
                EnvShape::HalfSpace { normal, .. } => Some(normal.normalize()),
                _ => None,
            };
            obstacles.push(Obstacle {
                name: e.name.clone(),
                pose,
                shape,
                friction: e.friction,
                plane,
                aabb,
            });
        }
        Ok(Environment { obstacles })
    }
}

/// The signed distance of `p` from obstacle `o`'s surface (m; negative inside).
fn signed_distance(o: &Obstacle, p: &crate::math::Vec3) -> f64 {
    let pt = Vector::new(p.x, p.y, p.z);
    let proj = o.shape.project_point(&o.pose, pt, false);
    let d = (proj.point - pt).length();
    if proj.is_inside {
        -d
    } else {
        d
    }
}
