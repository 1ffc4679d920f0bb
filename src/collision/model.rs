//! Collision shapes per link, built once from the URDF's `<collision>` elements as parry
//! shapes, and the filter of link pairs worth checking (an SRDF's disabled pairs, found
//! automatically). This folder is the only user of parry; poses cross
//! from nalgebra to parry's glam types at [`to_pose`].
//!
//! Shapes: box, sphere, cylinder (URDF's axis is z, parry's is y: rotated here), capsule,
//! and meshes (STL, OBJ, COLLADA through mesh-loader, with `scale`) made into convex hulls at
//! load (a hollow triangle mesh reports no penetration). Degenerate shapes are errors naming
//! the link; nothing degenerate reaches parry.

use std::collections::HashMap;
use std::path::PathBuf;

use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::shape::SharedShape;

use crate::error::{Error, Result};
use crate::math::{Iso3, Vec3};
use crate::model::{resolve_resource, BodyId, LinkId, Model, ResourcePaths, Shape};

/// nalgebra pose → parry pose.
#[inline]
pub fn to_pose(t: &Iso3) -> Pose {
    let q = t.rotation.coords; // (i, j, k, w)
    Pose::from_parts(
        Vector::new(t.translation.x, t.translation.y, t.translation.z),
        Rot3::from_xyzw(q[0], q[1], q[2], q[3]),
    )
}

/// One collision shape of a link.
#[derive(Clone)]
pub struct LinkShape {
    /// The link.
    pub link: LinkId,
    /// The body it moves with.
    pub body: BodyId,
    /// `body_from_shape` (parry's shape frame, cylinder axis already turned).
    pub body_from_shape: Iso3,
    /// The parry shape.
    pub shape: SharedShape,
    /// What it is, for [`description`](Self::description).
    source: ShapeSource,
}

/// What a shape was made from (formatted only when a report asks).
#[derive(Clone, Debug)]
enum ShapeSource {
    Box(Vec3),
    Sphere(f64),
    Cylinder(f64, f64),
    Capsule(f64, f64),
    Mesh(PathBuf, usize),
}

impl LinkShape {
    /// What it is (`box 0.2×0.04×0.03`, `mesh meshes/a.stl (hull of 120 points)`).
    pub fn description(&self) -> String {
        match &self.source {
            ShapeSource::Box(size) => format!("box {}×{}×{}", size.x, size.y, size.z),
            ShapeSource::Sphere(r) => format!("sphere r {r}"),
            ShapeSource::Cylinder(r, h) => format!("cylinder r {r} l {h}"),
            ShapeSource::Capsule(r, h) => format!("capsule r {r} l {h}"),
            ShapeSource::Mesh(file, n) => format!("mesh {} (hull of {n} points)", file.display()),
        }
    }
}

impl LinkShape {
    /// The shape as probe spheres `(centre, radius)` in its body's frame, for soft contacts
    /// against the obstacles (`sim::LinkContacts`): a sphere itself; a capsule as spheres along its
    /// segment, at most a radius apart; a box's corners and face centres, a cylinder's two
    /// rims (8 points each) and cap centres, a mesh hull's vertices (radius 0). Against a
    /// half-space the deepest point of every one of these shapes is among its probes.
    pub fn probes(&self) -> Vec<(Vec3, f64)> {
        let local: Vec<(Vec3, f64)> = match &self.source {
            ShapeSource::Sphere(r) => vec![(Vec3::zeros(), *r)],
            ShapeSource::Capsule(r, h) => {
                let n = ((h / r).ceil() as usize).clamp(1, 64);
                (0..=n)
                    .map(|k| (Vec3::new(0.0, 0.0, h * (k as f64 / n as f64 - 0.5)), *r))
                    .collect()
            }
            ShapeSource::Box(size) => {
                let e = size * 0.5;
                let mut v: Vec<(Vec3, f64)> = (0..8)
                    .map(|k| {
                        let s = |b: usize| if k & b != 0 { 1.0 } else { -1.0 };
                        (Vec3::new(s(1) * e.x, s(2) * e.y, s(4) * e.z), 0.0)
                    })
                    .collect();
                for a in 0..3 {
                    for sign in [-1.0, 1.0] {
                        let mut c = Vec3::zeros();
                        c[a] = sign * e[a];
                        v.push((c, 0.0));
                    }
                }
                v
            }
            ShapeSource::Cylinder(r, h) => {
                // (Parry's axis, y, in the shape's frame.)
                let mut v = Vec::new();
                for y in [-0.5 * h, 0.5 * h] {
                    v.push((Vec3::new(0.0, y, 0.0), 0.0));
                    for k in 0..8 {
                        let a = std::f64::consts::FRAC_PI_4 * k as f64;
                        v.push((Vec3::new(r * a.cos(), y, r * a.sin()), 0.0));
                    }
                }
                v
            }
            ShapeSource::Mesh(..) => self
                .shape
                .as_convex_polyhedron()
                .map(|c| {
                    c.points()
                        .iter()
                        .map(|p| (Vec3::new(p.x, p.y, p.z), 0.0))
                        .collect()
                })
                .unwrap_or_default(),
        };
        local
            .into_iter()
            .map(|(c, r)| (self.body_from_shape * nalgebra::Point3::from(c), r))
            .map(|(c, r)| (c.coords, r))
            .collect()
    }
}

impl std::fmt::Debug for LinkShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinkShape")
            .field("link", &self.link)
            .field("description", &self.description())
            .finish()
    }
}

/// Why a link pair is not checked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PairReason {
    /// Both links are fixed to the same body.
    SameBody,
    /// The links are parent and child across a joint.
    Adjacent,
    /// They touch in the URDF's zero configuration, by design.
    TouchAtZero,
    /// The sidecar allows them to touch.
    Allowed,
}

impl PairReason {
    /// Short name (SRDF's: `Adjacent`, `Default`, `User`).
    pub fn as_str(&self) -> &'static str {
        match self {
            PairReason::SameBody => "same_body",
            PairReason::Adjacent => "adjacent",
            PairReason::TouchAtZero => "touch_at_zero",
            PairReason::Allowed => "allowed",
        }
    }
}

/// The collision model of a robot: shapes and the shape pairs to check.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    /// Every collision shape.
    pub shapes: Vec<LinkShape>,
    /// Shape pairs checked for self-collision (`a < b`).
    pub pairs: Vec<(usize, usize)>,
    /// Link pairs not checked, with why (same-body pairs are not listed).
    pub disabled: Vec<(LinkId, LinkId, PairReason)>,
}

/// Settings of the collision model.
#[derive(Clone, Debug, Default)]
pub struct CollisionOptions {
    /// Where to find meshes.
    pub resources: ResourcePaths,
    /// Link pairs allowed to touch (from the sidecar or the caller).
    pub allowed: Vec<(String, String)>,
}

fn positive(link: &str, what: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 && v <= crate::math::MAX_LENGTH {
        Ok(v)
    } else {
        Err(Error::invalid(
            format!("link '{link}' collision {what}"),
            format!(
                "{v} (must be a number > 0 and at most {:e} m)",
                crate::math::MAX_LENGTH
            ),
        ))
    }
}

/// Convex hull of a mesh file (all its meshes), scaled.
pub(crate) fn mesh_hull(
    link: &str,
    path: &std::path::Path,
    scale: &Vec3,
) -> Result<(SharedShape, usize)> {
    let pts: Vec<Vector> = crate::files::mesh_points(link, path, scale)?
        .iter()
        .map(|p| Vector::new(p.x, p.y, p.z))
        .collect();
    let bad =
        |why: String| Error::invalid(format!("{link} collision mesh {}", path.display()), why);
    let n = pts.len();
    let hull = std::panic::catch_unwind(|| SharedShape::convex_hull(&pts))
        .ok()
        .flatten();
    hull.map(|h| (h, n))
        .ok_or_else(|| bad("has no convex hull (degenerate points)".into()))
}

impl CollisionModel {
    /// Builds the collision shapes of `model` and the pairs to check.
    ///
    /// ```
    /// let model = climb::Model::from_urdf_file("robots/lemur.urdf").unwrap();
    /// let cm = climb::collision::CollisionModel::new(&model, &Default::default()).unwrap();
    /// assert_eq!(cm.shapes.len(), 21);
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the link for a degenerate shape (zero or negative size,
    /// an empty or flat mesh); [`Error::Io`] for a mesh that cannot be read; a missing mesh
    /// names the URI and every path tried; unknown links in `allowed`.
    pub fn new(model: &Model, opts: &CollisionOptions) -> Result<CollisionModel> {
        // Errors name the URDF as well as the link.
        let shapes = link_shapes(model, opts).map_err(|e| match e {
            Error::InvalidInput { what, value } => Error::InvalidInput {
                what: format!("URDF {} {what}", model.source.display()),
                value,
            },
            other => other,
        })?;
        // Link-pair filter.
        let mut allowed = vec![];
        for (a, b) in model.allowed_collisions.iter().chain(&opts.allowed) {
            allowed.push((model.link_id(a)?, model.link_id(b)?));
        }
        let adjacent = |a: LinkId, b: LinkId| {
            let (ba, bb) = (model.links[a.idx()].body, model.links[b.idx()].body);
            model.bodies[ba.idx()].parent == Some(bb) || model.bodies[bb.idx()].parent == Some(ba)
        };
        let mut reason = Reasons::default();
        let key = |a: LinkId, b: LinkId| if a.0 < b.0 { (a.0, b.0) } else { (b.0, a.0) };
        for (a, b) in allowed {
            reason.insert(key(a, b), PairReason::Allowed);
        }
        let with_shapes: Vec<LinkId> = {
            let mut v: Vec<LinkId> = shapes.iter().map(|s| s.link).collect();
            v.dedup();
            v
        };
        for (i, &a) in with_shapes.iter().enumerate() {
            for &b in &with_shapes[i + 1..] {
                let k = key(a, b);
                if model.links[a.idx()].body == model.links[b.idx()].body {
                    reason.insert(k, PairReason::SameBody);
                } else if adjacent(a, b) {
                    reason.insert(k, PairReason::Adjacent);
                }
            }
        }
        // Pairs that touch at the zero configuration, by design.
        let mut cm = CollisionModel {
            shapes,
            pairs: Vec::new(),
            disabled: Vec::new(),
        };
        // A link's shapes are contiguous: decide per link pair, then take its shape pairs.
        let runs: Vec<(LinkId, usize, usize)> = {
            let mut v: Vec<(LinkId, usize, usize)> = Vec::new();
            for (i, sh) in cm.shapes.iter().enumerate() {
                match v.last_mut() {
                    Some(r) if r.0 == sh.link => r.2 = i + 1,
                    _ => v.push((sh.link, i, i + 1)),
                }
            }
            v
        };
        let candidate = |cm: &CollisionModel, reason: &Reasons| {
            let mut pairs = Vec::new();
            let mut later = Vec::new();
            for (k, &(a, sa, ea)) in runs.iter().enumerate() {
                later.clear();
                later.extend(runs[k + 1..].iter().filter(|&&(b, sb, _)| {
                    cm.shapes[sa].body != cm.shapes[sb].body && !reason.contains(key(a, b))
                }));
                // (i, j) in lexicographic order, as shape pairs are listed.
                for i in sa..ea {
                    for &(_, sb, eb) in &later {
                        pairs.extend((sb..eb).map(|j| (i, j)));
                    }
                }
            }
            pairs
        };
        cm.pairs = candidate(&cm, &reason);
        let mut data = crate::data::Data::new(model);
        let q0 = vec![0.0; model.nq()];
        crate::kinematics::forward_kinematics(model, &mut data, &Iso3::identity(), &q0)?;
        // Bounding boxes first: only the pairs whose boxes meet get the exact test.
        let placed: Vec<_> = cm
            .shapes
            .iter()
            .map(|sh| {
                let pose = to_pose(&(data.world_from_body[sh.body.idx()] * sh.body_from_shape));
                let aabb = sh.shape.compute_aabb(&pose);
                (pose, aabb)
            })
            .collect();
        for &(i, j) in &cm.pairs {
            let (si, sj) = (&cm.shapes[i], &cm.shapes[j]);
            let ((pi, ai), (pj, aj)) = (&placed[i], &placed[j]);
            if !parry3d_f64::bounding_volume::BoundingVolume::intersects(ai, aj) {
                continue;
            }
            if let Ok(Some(c)) = parry3d_f64::query::contact(pi, &*si.shape, pj, &*sj.shape, 0.0) {
                if c.dist <= 0.0 {
                    reason.insert(key(si.link, sj.link), PairReason::TouchAtZero);
                }
            }
        }
        cm.pairs = candidate(&cm, &reason);
        // Already in link order.
        cm.disabled = reason
            .0
            .into_iter()
            .filter(|(_, r)| *r != PairReason::SameBody)
            .map(|((a, b), r)| (LinkId(a), LinkId(b), r))
            .collect();
        Ok(cm)
    }
}

/// The link pairs not checked and why, by `(lower id, higher id)`, sorted: a few, looked up
/// for every pair of shapes (a binary search beats hashing the pair).
#[derive(Default)]
struct Reasons(Vec<((u32, u32), PairReason)>);

impl Reasons {
    fn contains(&self, k: (u32, u32)) -> bool {
        self.0.binary_search_by_key(&k, |e| e.0).is_ok()
    }
    /// The first reason given for a pair stands.
    fn insert(&mut self, k: (u32, u32), r: PairReason) {
        if let Err(i) = self.0.binary_search_by_key(&k, |e| e.0) {
            self.0.insert(i, (k, r));
        }
    }
}

/// The parry shape of every `<collision>` element of every link (meshes made convex hulls,
/// each file and scale read once; cylinders turned from parry's y axis to URDF's z).
fn link_shapes(model: &Model, opts: &CollisionOptions) -> Result<Vec<LinkShape>> {
    let urdf_dir = model
        .source
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."));
    let mut cache: HashMap<(PathBuf, [u64; 3]), (SharedShape, usize)> = HashMap::new();
    let mut shapes = Vec::new();
    for (li, l) in model.links.iter().enumerate() {
        for g in &l.collisions {
            let body_from_geom = l.body_from_link * g.origin;
            // Errors of this shape name the URDF's line of its <collision>.
            let at_line = |e: Error| match (e, g.line) {
                (Error::InvalidInput { what, value }, Some(line)) => Error::Urdf {
                    file: model.source.clone(),
                    line: Some(line),
                    kind: crate::error::UrdfError::Shape(format!("{what}: {value}")),
                },
                (e, _) => e,
            };
            let (shape, turn, source) =
                shape_of(l, g, opts, &urdf_dir, &mut cache).map_err(at_line)?;
            let body_from_shape = if turn {
                // parry's cylinder axis is y; URDF's is z: Rx(π/2) maps y onto z.
                body_from_geom * Iso3::rotation(Vec3::x() * std::f64::consts::FRAC_PI_2)
            } else {
                body_from_geom
            };
            shapes.push(LinkShape {
                link: LinkId(li as u32),
                body: l.body,
                body_from_shape,
                shape,
                source,
            });
        }
    }
    Ok(shapes)
}

/// The parry shape of one `<collision>` element: (shape, turned from parry's y axis to z,
/// what it was made from).
fn shape_of(
    l: &crate::model::Link,
    g: &crate::model::Geometry,
    opts: &CollisionOptions,
    urdf_dir: &std::path::Path,
    cache: &mut HashMap<(PathBuf, [u64; 3]), (SharedShape, usize)>,
) -> Result<(SharedShape, bool, ShapeSource)> {
    Ok(match &g.shape {
        Shape::Box { size } => {
            for k in 0..3 {
                positive(&l.name, "box size", size[k])?;
            }
            (
                SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                false,
                ShapeSource::Box(*size),
            )
        }
        Shape::Sphere { radius } => (
            SharedShape::ball(positive(&l.name, "sphere radius", *radius)?),
            false,
            ShapeSource::Sphere(*radius),
        ),
        Shape::Cylinder { radius, length } => {
            let r = positive(&l.name, "cylinder radius", *radius)?;
            let h = positive(&l.name, "cylinder length", *length)?;
            (
                SharedShape::cylinder(h / 2.0, r),
                true,
                ShapeSource::Cylinder(r, h),
            )
        }
        Shape::Capsule { radius, length } => {
            let r = positive(&l.name, "capsule radius", *radius)?;
            let h = positive(&l.name, "capsule length", *length)?;
            (
                SharedShape::capsule_z(h / 2.0, r),
                false,
                ShapeSource::Capsule(r, h),
            )
        }
        Shape::Mesh { uri, path, scale } => {
            for k in 0..3 {
                if !(scale[k].is_finite()
                    && scale[k] != 0.0
                    && scale[k].abs() <= crate::math::MAX_LENGTH)
                {
                    return Err(Error::invalid(
                        format!("link '{}' mesh {uri} scale", l.name),
                        format!(
                            "[{}, {}, {}]: every factor must be finite and nonzero (and at most {:e})",
                            scale.x, scale.y, scale.z, crate::math::MAX_LENGTH
                        ),
                    ));
                }
            }
            let file = match path {
                Some(p) => p.clone(),
                None => {
                    let tried = resolve_resource(uri, urdf_dir, &opts.resources)
                        .err()
                        .unwrap_or_default();
                    let what = format!("link '{}' collision mesh '{uri}'", l.name);
                    // A path that exists but is a directory or a device (`/dev/null`)
                    // is not "not found".
                    if let Some(p) = tried.iter().find(|p| p.exists()) {
                        return Err(Error::invalid(
                            what,
                            format!(
                                "{} is not a regular file (a directory or a device)",
                                p.display()
                            ),
                        ));
                    }
                    return Err(Error::invalid(
                        what,
                        format!(
                            "not found (tried {}; give --package-path DIR)",
                            tried
                                .iter()
                                .map(|p| p.display().to_string())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                }
            };
            let key = (
                file.clone(),
                [scale.x.to_bits(), scale.y.to_bits(), scale.z.to_bits()],
            );
            let (s, n) = match cache.get(&key) {
                Some(v) => v.clone(),
                None => {
                    let v = mesh_hull(&format!("link '{}'", l.name), &file, scale)?;
                    cache.insert(key, v.clone());
                    v
                }
            };
            (s, false, ShapeSource::Mesh(file, n))
        }
    })
}
