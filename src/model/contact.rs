//! Where an end effector touches a hold: a fixed point (the link origin, or the sidecar's
//! offset), or the support point of the link's collision geometry toward the hold — the
//! point of its shapes deepest along the hold's inward normal `−n`. A spherical foot touches
//! at its centre − r·n, a box or a mesh hull at its extreme corner (the centre of the extreme
//! face or edge when several corners tie), a cylinder or capsule on its rim or cap. The
//! kinematics recompute it from the body's orientation whenever the contact's hold normal is
//! known ([`Data::set_contact_normals`](crate::Data::set_contact_normals)), so it is right for
//! every stance and every control or simulation tick.
//!
//! Written here rather than taken from parry (which has support maps) because the
//! kinematics, below collision in the layering, need it allocation-free on the contact path.

use std::path::Path;

use super::types::{Geometry, Shape};
use crate::math::{Iso3, Vec3};

/// One collision shape of an end effector, in its body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportShape {
    /// `body_from_shape`.
    pub pose: Iso3,
    /// The shape.
    pub kind: SupportKind,
}

/// A convex shape by its support map.
#[derive(Clone, Debug, PartialEq)]
pub enum SupportKind {
    /// A sphere of this radius (m) about the shape origin.
    Sphere(f64),
    /// A box of these half extents (m).
    Box(Vec3),
    /// A cylinder along z: radius and half length (m).
    Cylinder(f64, f64),
    /// A capsule along z: radius and half length between the cap centres (m).
    Capsule(f64, f64),
    /// The convex hull of these points (m, shape frame: a mesh's vertices, scaled).
    Hull(Vec<Vec3>),
}

/// Where an end effector's contact point comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactGeometry {
    /// The link origin: the link has no collision geometry.
    Origin,
    /// The sidecar's offset.
    Offset,
    /// The support point of the link's collision shapes toward the hold.
    Support(Vec<SupportShape>),
}

/// Coordinates this close to the largest count as ties (m): the support point is their mean.
const TIE: f64 = 1e-9;

impl SupportKind {
    /// The support point toward unit direction `d` (shape frame), and its height `d·p`.
    fn support(&self, d: &Vec3) -> Vec3 {
        let sign = |x: f64, h: f64| {
            if x > TIE {
                h
            } else if x < -TIE {
                -h
            } else {
                0.0
            }
        };
        match self {
            SupportKind::Sphere(r) => d * *r,
            SupportKind::Box(h) => Vec3::new(sign(d.x, h.x), sign(d.y, h.y), sign(d.z, h.z)),
            SupportKind::Cylinder(r, h) => {
                let radial = Vec3::new(d.x, d.y, 0.0);
                let n = radial.norm();
                let rim = if n > TIE {
                    radial * (*r / n)
                } else {
                    Vec3::zeros()
                };
                rim + Vec3::new(0.0, 0.0, sign(d.z, *h))
            }
            SupportKind::Capsule(r, h) => d * *r + Vec3::new(0.0, 0.0, sign(d.z, *h)),
            SupportKind::Hull(points) => {
                let top = points.iter().map(|p| p.dot(d)).fold(f64::MIN, f64::max);
                let (sum, n) = points
                    .iter()
                    .filter(|p| p.dot(d) >= top - TIE)
                    .fold((Vec3::zeros(), 0usize), |(s, n), p| (s + p, n + 1));
                sum / n.max(1) as f64
            }
        }
    }
}

/// The support point of `shapes` (body frame) toward unit direction `d` (body frame): of the
/// shapes' own support points the deepest along `d` (their mean where several tie).
/// Allocation-free.
pub fn support_point(shapes: &[SupportShape], d: &Vec3) -> Vec3 {
    let mut best = f64::MIN;
    let mut sum = Vec3::zeros();
    let mut n = 0usize;
    for s in shapes {
        let local = s.pose.rotation.inverse_transform_vector(d);
        let p = s.pose * nalgebra::Point3::from(s.kind.support(&local));
        let h = p.coords.dot(d);
        if h > best + TIE {
            best = h;
            sum = p.coords;
            n = 1;
        } else if h >= best - TIE {
            sum += p.coords;
            n += 1;
        }
    }
    if n == 0 {
        Vec3::zeros()
    } else {
        sum / n as f64
    }
}

/// The contact geometry of a link from its `<collision>` elements (`body_from_link` places
/// them on the body): [`ContactGeometry::Origin`] without any; a mesh is read for its
/// vertices, and one that cannot be read leaves the link origin with a warning.
pub(crate) fn from_collisions(
    link: &str,
    collisions: &[Geometry],
    body_from_link: &Iso3,
    warnings: &mut Vec<String>,
) -> ContactGeometry {
    let mut shapes = Vec::new();
    for g in collisions {
        let kind = match &g.shape {
            Shape::Sphere { radius } => SupportKind::Sphere(*radius),
            Shape::Box { size } => SupportKind::Box(size * 0.5),
            Shape::Cylinder { radius, length } => SupportKind::Cylinder(*radius, 0.5 * length),
            Shape::Capsule { radius, length } => SupportKind::Capsule(*radius, 0.5 * length),
            Shape::Mesh { uri, path, scale } => {
                match path
                    .as_deref()
                    .ok_or_else(|| "not found (give --package-path)".to_string())
                    .and_then(|p: &Path| {
                        crate::files::mesh_points(link, p, scale).map_err(|e| e.to_string())
                    }) {
                    Ok(mut points) => {
                        // Shared corners are written once per triangle: keep each once.
                        points.sort_by(|a, b| {
                            a.x.total_cmp(&b.x)
                                .then(a.y.total_cmp(&b.y))
                                .then(a.z.total_cmp(&b.z))
                        });
                        points.dedup();
                        SupportKind::Hull(points)
                    }
                    Err(why) => {
                        warnings.push(format!(
                            "end effector '{link}': collision mesh {uri} {why}: its contact is \
                             the link origin"
                        ));
                        return ContactGeometry::Origin;
                    }
                }
            }
        };
        shapes.push(SupportShape {
            pose: body_from_link * g.origin,
            kind,
        });
    }
    if shapes.is_empty() {
        ContactGeometry::Origin
    } else {
        ContactGeometry::Support(shapes)
    }
}

/// The polygon of `surface: auto` (link frame): the face of the link's collision box or mesh
/// hull that faces away from the limb — along the direction from the end effector's joint
/// (its body's origin) to the shape's centre, the link's −z when they coincide. Of several
/// such shapes, the one reaching farthest that way. A box gives its face's four corners; a
/// hull the outline of its vertices within 1 mm of its extreme plane, projected onto that
/// plane (at most 32 corners, evenly taken). Spheres, cylinders and capsules have no face.
pub(crate) fn auto_surface(
    link: &str,
    collisions: &[Geometry],
    body_from_link: &Iso3,
) -> std::result::Result<Vec<[f64; 3]>, String> {
    let joint = body_from_link.inverse_transform_point(&nalgebra::Point3::origin());
    let mut best: Option<(f64, Vec<Vec3>)> = None;
    for g in collisions {
        let centre = g.origin.translation.vector;
        let mut d = centre - joint.coords;
        d = if d.norm() > 1e-9 {
            d.normalize()
        } else {
            -Vec3::z()
        };
        let local = g.origin.rotation.inverse_transform_vector(&d);
        let face: Vec<Vec3> = match &g.shape {
            Shape::Box { size } => {
                let h = size * 0.5;
                let k = local.iamax();
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let s = local[k].signum();
                [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
                    .iter()
                    .map(|(a, b)| {
                        let mut c = Vec3::zeros();
                        c[k] = s * h[k];
                        c[i] = a * h[i];
                        c[j] = b * h[j];
                        c
                    })
                    .collect()
            }
            Shape::Mesh {
                path: Some(p),
                scale,
                ..
            } => {
                let pts = crate::files::mesh_points(link, p, scale).map_err(|e| e.to_string())?;
                hull_face(&pts, &local)?
            }
            _ => continue,
        };
        let face: Vec<Vec3> = face
            .iter()
            .map(|c| (g.origin * nalgebra::Point3::from(*c)).coords)
            .collect();
        let reach = face
            .iter()
            .map(|c| (c - joint.coords).dot(&d))
            .fold(f64::MIN, f64::max);
        if best.as_ref().is_none_or(|(r, _)| reach > *r) {
            best = Some((reach, face));
        }
    }
    best.map(|(_, f)| f.iter().map(|c| [c.x, c.y, c.z]).collect())
        .ok_or_else(|| {
            format!(
                "surface: auto needs a collision box or mesh (found) on link '{link}': give the \
                 corners"
            )
        })
}

/// The outline of `points`' face toward unit `d` (within 1 mm of the extreme plane),
/// projected onto that plane, in order.
fn hull_face(points: &[Vec3], d: &Vec3) -> std::result::Result<Vec<Vec3>, String> {
    let top = points.iter().map(|p| p.dot(d)).fold(f64::MIN, f64::max);
    let u = crate::math::tangent_basis(d)[0];
    let v = d.cross(&u);
    let mut flat: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.dot(d) >= top - 1e-3)
        .map(|p| (p.dot(&u), p.dot(&v)))
        .collect();
    flat.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    flat.dedup();
    // Andrew's monotone chain.
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(flat.iter())
        } else {
            Box::new(flat.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-15
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    if hull.len() < 3 {
        return Err("its mesh has no face toward the hold (fewer than 3 outline points)".into());
    }
    let step = hull.len().div_ceil(32);
    Ok(hull
        .iter()
        .step_by(step)
        .map(|&(a, b)| u * a + v * b + d * top)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, z: f64, kind: SupportKind) -> SupportShape {
        SupportShape {
            pose: Iso3::translation(x, y, z),
            kind,
        }
    }

    #[test]
    fn support_points_of_the_primitives() {
        let down = -Vec3::z();
        let s = [at(0.0, 0.0, 0.01, SupportKind::Sphere(0.01))];
        assert!((support_point(&s, &down) - Vec3::zeros()).norm() < 1e-15);
        let tilted = Vec3::new(1.0, 0.0, -1.0).normalize();
        let p = support_point(&s, &tilted);
        assert!((p - (Vec3::new(0.0, 0.0, 0.01) + tilted * 0.01)).norm() < 1e-15);
        // A box flat on the ground: the centre of its bottom face; tilted: a corner edge.
        let b = [at(
            0.0,
            0.0,
            0.0,
            SupportKind::Box(Vec3::new(0.1, 0.05, 0.02)),
        )];
        assert_eq!(support_point(&b, &down), Vec3::new(0.0, 0.0, -0.02));
        let p = support_point(&b, &Vec3::new(0.1, 0.0, -1.0).normalize());
        assert_eq!(p, Vec3::new(0.1, 0.0, -0.02));
        // A cylinder (wheel) on its rim; a capsule on its cap.
        let c = [at(0.0, 0.0, 0.0, SupportKind::Cylinder(0.03, 0.01))];
        assert!((support_point(&c, &Vec3::x()) - Vec3::new(0.03, 0.0, 0.0)).norm() < 1e-15);
        let k = [at(0.0, 0.0, 0.0, SupportKind::Capsule(0.02, 0.1))];
        assert!((support_point(&k, &down) - Vec3::new(0.0, 0.0, -0.12)).norm() < 1e-15);
        // A hull's bottom face: the mean of its four corners.
        let cube: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                )
            })
            .collect();
        let h = [at(0.0, 0.0, 0.5, SupportKind::Hull(cube))];
        assert_eq!(support_point(&h, &down), Vec3::new(0.0, 0.0, -0.5));
        // Of two shapes, the deeper one.
        let two = [
            s[0].clone(),
            at(0.0, 0.0, 0.045, SupportKind::Cylinder(0.006, 0.035)),
        ];
        assert!((support_point(&two, &down) - Vec3::zeros()).norm() < 1e-15);
    }
}
