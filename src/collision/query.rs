//! Self- and environment-collision queries over a [`Model`], its [`CollisionModel`] and a
//! [`Data`] after forward kinematics: a broad phase on axis-aligned boxes, then parry's
//! exact tests. Results give the pair, the signed distance (negative: penetration) and the
//! witness points; the smallest distance over all checked pairs is exact (pairs whose boxes
//! are farther apart than the best distance so far cannot beat it and are skipped).

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Vector};

use super::environment::Environment;
use super::model::{to_pose, CollisionModel};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::model::{LinkId, Model};

/// Collision-query settings.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionSettings {
    /// Safety margin (m): pairs closer than this count as colliding (default: 0, only
    /// penetration counts; negative: a penetration up to |margin| is allowed, as a soft foot
    /// or a compliant pad presses in).
    pub margin: f64,
    /// A contact's end effector may touch the environment within this distance of its hold
    /// (m; default: 0.01): the hold's own surface.
    pub hold_surface_tolerance: f64,
}

impl CollisionSettings {
    /// Checks the values.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a margin beyond ±1e6 m or a tolerance that is negative
    /// or beyond 1e6 m (or either not finite).
    pub fn validate(&self) -> Result<()> {
        let max = crate::math::MAX_LENGTH;
        if !(-max..=max).contains(&self.margin) {
            return Err(Error::invalid(
                "collision margin",
                format!(
                    "{} m (it must be finite, within ±1e6 m)",
                    crate::math::show(self.margin)
                ),
            ));
        }
        let t = self.hold_surface_tolerance;
        if !(0.0..=max).contains(&t) {
            return Err(Error::invalid(
                "hold surface tolerance",
                format!("{t} m (it must be non-negative and at most 1e6 m)"),
            ));
        }
        Ok(())
    }
}

impl Default for CollisionSettings {
    fn default() -> Self {
        CollisionSettings {
            margin: 0.0,
            hold_surface_tolerance: 0.01,
        }
    }
}

/// What a link collides with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Other {
    /// Another link of the robot.
    Link(LinkId),
    /// An obstacle (index into [`Environment::obstacles`]).
    Obstacle(usize),
}

/// One colliding (or closest) pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The robot link.
    pub a: LinkId,
    /// The other link or obstacle.
    pub b: Other,
    /// Signed distance (m): negative is penetration (`depth = −distance`).
    pub distance: f64,
    /// Witness point on `a` (world, m).
    pub point_a: Vec3,
    /// Witness point on `b` (world, m).
    pub point_b: Vec3,
}

/// Buffers and results of a collision query, allocated once per (model, environment).
#[derive(Clone, Debug)]
pub struct CollisionData {
    poses: Vec<Pose>,
    aabbs: Vec<Aabb>,
    /// The pairs by their boxes' gap (its bits: gaps are ≥ 0, so they order as the
    /// numbers), nearest first once made a heap.
    order: Vec<std::cmp::Reverse<(u64, u32)>>,
    /// Pairs in collision (distance below the margin), deepest first.
    pub hits: Vec<Hit>,
    /// Smallest signed distance over every checked pair (m; `+∞` when nothing is checked).
    pub min_distance: f64,
    /// The pair at `min_distance`.
    pub closest: Option<Hit>,
    /// Exact (narrow-phase) tests made by the last query.
    pub exact_tests: usize,
    /// Pairs considered by the last query.
    pub pairs_checked: usize,
    /// `(link, obstacle)` pairs excluded (end effectors on their holds' surfaces).
    pub excluded: Vec<(LinkId, usize)>,
    /// Look only for the pairs closer than the margin (default false): a query that needs
    /// no more than whether anything collides (a planner's) skips the exact tests of pairs
    /// beyond it, and `min_distance` and `closest` then cover only the pairs whose boxes
    /// overlap or come within the margin (`+∞` and `None` when none do).
    pub hits_only: bool,
}

impl CollisionData {
    /// Buffers for `cm` against `env`.
    pub fn new(cm: &CollisionModel, env: &Environment) -> CollisionData {
        let n = cm.pairs.len() + cm.shapes.len() * env.obstacles.len();
        CollisionData {
            poses: vec![Pose::IDENTITY; cm.shapes.len()],
            aabbs: vec![Aabb::new_invalid(); cm.shapes.len()],
            order: Vec::with_capacity(n),
            hits: Vec::with_capacity(n),
            min_distance: f64::INFINITY,
            closest: None,
            exact_tests: 0,
            pairs_checked: 0,
            excluded: Vec::new(),
            hits_only: false,
        }
    }

    /// Excludes each contact's end-effector link from the obstacles whose surface is within
    /// `tol` of the end effector's collision shapes around its hold (the hold's own surface,
    /// which the end effector touches by design: a finger tip on a ledge, a wheel in a
    /// notch). `contacts` lists `(end effector, hold position in world)`.
    pub fn exclude_hold_surfaces(
        &mut self,
        model: &Model,
        cm: &CollisionModel,
        env: &Environment,
        contacts: &[(crate::model::EndEffectorId, Vec3)],
        tol: f64,
    ) {
        self.excluded.clear();
        for &(ee, p) in contacts {
            let ee = &model.end_effectors[ee.idx()];
            // How far the end effector's shapes reach from its contact point.
            let reach = cm
                .shapes
                .iter()
                .filter(|s| s.link == ee.link)
                .map(|s| {
                    let aabb = s.shape.compute_local_aabb();
                    let centre = s.body_from_shape * nalgebra::Point3::new(0.0, 0.0, 0.0);
                    (centre.coords - ee.body_point).norm() + 0.5 * (aabb.maxs - aabb.mins).length()
                })
                .fold(0.0, f64::max);
            for (oi, o) in env.obstacles.iter().enumerate() {
                let d = o
                    .shape
                    .distance_to_point(&o.pose, Vector::new(p.x, p.y, p.z), false);
                if d <= tol + reach {
                    self.excluded.push((ee.link, oi));
                }
            }
        }
    }
}

fn gap(a: &Aabb, b: &Aabb) -> f64 {
    let d = (a.mins - b.maxs).max(b.mins - a.maxs).max(Vector::ZERO);
    d.length()
}

/// `shape`'s box at `pose`: a cylinder's in closed form (along world axis `i`, `|a_i|·h +
/// r·√(1 − a_i²)` about its centre, `a` its axis; parry takes six support points, a tenth of
/// a climb's planning), any other shape's by parry.
fn aabb_of(shape: &parry3d_f64::shape::SharedShape, pose: &Pose) -> Aabb {
    let Some(c) = shape.as_cylinder() else {
        return shape.compute_aabb(pose);
    };
    let a = pose.rotation * Vector::Y;
    let e = |ai: f64| ai.abs() * c.half_height + c.radius * (1.0 - ai * ai).max(0.0).sqrt();
    let half = Vector::new(e(a.x), e(a.y), e(a.z));
    Aabb::new(pose.translation - half, pose.translation + half)
}

fn v3(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// Checks the configuration in `data` (after forward kinematics) for self-collision and
/// collision with `env`; results in `out`.
///
/// # Errors
/// [`Error::InvalidInput`] when parry does not support a shape pair (it supports every
/// shape climb makes) or the settings are invalid ([`CollisionSettings::validate`]).
pub fn check_collisions(
    model: &Model,
    cm: &CollisionModel,
    env: &Environment,
    data: &Data,
    settings: &CollisionSettings,
    out: &mut CollisionData,
) -> Result<()> {
    if data.world_from_body.len() != model.bodies.len() {
        return Err(Error::invalid(
            "kinematics data",
            format!(
                "made for a model of {} bodies, not this one of {}",
                data.world_from_body.len(),
                model.bodies.len()
            ),
        ));
    }
    settings.validate()?;
    for (i, s) in cm.shapes.iter().enumerate() {
        let w = data.world_from_body[s.body.idx()] * s.body_from_shape;
        // Beyond 10 × MAX_LENGTH the collision library's arithmetic is not to be trusted.
        let far = 10.0 * crate::math::MAX_LENGTH;
        if !(w.translation.vector.iter().all(|x| x.abs() <= far)
            && w.rotation.coords.iter().all(|x| x.is_finite()))
        {
            return Err(Error::invalid(
                "configuration",
                format!(
                    "link '{}' is at [{:e}, {:e}, {:e}] m: not finite, or farther than {far:e} m from the origin (no collision query there)",
                    model.links[s.link.idx()].name,
                    w.translation.vector.x,
                    w.translation.vector.y,
                    w.translation.vector.z
                ),
            ));
        }
        let p = to_pose(&w);
        out.aabbs[i] = aabb_of(&s.shape, &p);
        out.poses[i] = p;
    }
    out.order.clear();
    out.hits.clear();
    out.exact_tests = 0;
    let np = cm.pairs.len();
    // A query for hits only never tests a pair whose boxes are apart by more than the margin
    // (the loop below stops at the first): such pairs are counted, not queued.
    let margin = settings.margin;
    let skipped = |g: f64| out.hits_only && g > 0.0 && g > margin;
    let mut apart = 0;
    for (k, &(i, j)) in cm.pairs.iter().enumerate() {
        let g = gap(&out.aabbs[i], &out.aabbs[j]);
        if skipped(g) {
            apart += 1;
            continue;
        }
        out.order.push(std::cmp::Reverse((g.to_bits(), k as u32)));
    }
    // (And an obstacle apart from the box of all the robot's boxes by more than the margin is
    // apart from each: the gap only shrinks as a box grows.)
    let all = out.aabbs.iter().copied().reduce(|a, b| a.merged(&b));
    for (oi, o) in env.obstacles.iter().enumerate() {
        if all.is_some_and(|all| skipped(gap(&all, &o.aabb))) {
            apart += if out.excluded.is_empty() {
                cm.shapes.len()
            } else {
                cm.shapes
                    .iter()
                    .filter(|s| !out.excluded.contains(&(s.link, oi)))
                    .count()
            };
            continue;
        }
        for (si, s) in cm.shapes.iter().enumerate() {
            if out.excluded.contains(&(s.link, oi)) {
                continue;
            }
            let g = gap(&out.aabbs[si], &o.aabb);
            if skipped(g) {
                apart += 1;
                continue;
            }
            out.order.push(std::cmp::Reverse((
                g.to_bits(),
                (np + oi * cm.shapes.len() + si) as u32,
            )));
        }
    }
    out.pairs_checked = out.order.len() + apart;
    // Nearest boxes first, taken off a heap (built in linear time, in the same buffer) only
    // up to the first pair that cannot be nearer than the best: sorting every pair was a
    // sixth of a climb's planning.
    let mut heap = std::collections::BinaryHeap::from(std::mem::take(&mut out.order));
    let mut best = f64::INFINITY;
    let mut closest = None;
    while let Some(std::cmp::Reverse((bits, k))) = heap.pop() {
        let g = f64::from_bits(bits);
        // The AABB gap bounds the distance from below only when the boxes are apart (g > 0):
        // overlapping boxes (g = 0) can hide any penetration, which a negative margin must
        // still see.
        if g > 0.0 && g > margin && (out.hits_only || g > best) {
            break;
        }
        let k = k as usize;
        // Obstacles go first: parry 0.31's contact(shape, half-space) has the half-space's
        // side flipped (contact(half-space, shape) is right; see tests/suite/collision.rs).
        let (pa, sa, pb, sb, a, b, swapped) = if k < np {
            let (i, j) = cm.pairs[k];
            (
                &out.poses[i],
                &cm.shapes[i].shape,
                &out.poses[j],
                &cm.shapes[j].shape,
                cm.shapes[i].link,
                Other::Link(cm.shapes[j].link),
                false,
            )
        } else {
            let oi = (k - np) / cm.shapes.len();
            let si = (k - np) % cm.shapes.len();
            let o = &env.obstacles[oi];
            (
                &o.pose,
                &o.shape,
                &out.poses[si],
                &cm.shapes[si].shape,
                cm.shapes[si].link,
                Other::Obstacle(oi),
                true,
            )
        };
        out.exact_tests += 1;
        // Witnesses within reach of the best distance so far (or the margin).
        let reach = best.min(1e3).max(margin).max(g) + 1e-9;
        let Ok(c) = parry3d_f64::query::contact(pa, &**sa, pb, &**sb, reach) else {
            out.order = heap.into_vec();
            return Err(Error::invalid("collision query", "unsupported shape pair"));
        };
        let Some(mut c) = c else { continue };
        if c.dist.abs() < 1e-9 {
            // parry's EPA gives up (returns 0) on some deep, face-aligned overlaps of convex
            // hulls: confirm with an intersection test and measure the depth again a hair
            // away from the degenerate alignment.
            let hit = parry3d_f64::query::intersection_test(pa, &**sa, pb, &**sb)
                .map(|i| i.intersecting)
                .unwrap_or(false);
            if hit {
                let tilt = Pose::from_rotation(parry3d_f64::math::Rot3::from_scaled_axis(
                    Vector::new(1e-6, 2e-6, 3e-6),
                ));
                let pb2 = *pb * tilt;
                if let Ok(Some(c2)) = parry3d_f64::query::contact(pa, &**sa, &pb2, &**sb, reach) {
                    if c2.dist < c.dist {
                        c = c2;
                    }
                }
                c.dist = c.dist.min(-1e-9);
            }
        }
        let (wa, wb) = if swapped {
            (c.point2, c.point1)
        } else {
            (c.point1, c.point2)
        };
        let hit = Hit {
            a,
            b,
            distance: c.dist,
            point_a: v3(wa),
            point_b: v3(wb),
        };
        if c.dist < best {
            best = c.dist;
            closest = Some(hit);
        }
        if c.dist < margin {
            out.hits.push(hit);
        }
    }
    out.order = heap.into_vec();
    out.hits
        .sort_unstable_by(|x, y| x.distance.total_cmp(&y.distance));
    // One entry per link pair (the deepest), however many shapes each link has.
    let mut k = 0;
    while k < out.hits.len() {
        let (a, b) = (out.hits[k].a, out.hits[k].b);
        if out.hits[..k].iter().any(|h| h.a == a && h.b == b) {
            out.hits.remove(k);
        } else {
            k += 1;
        }
    }
    out.min_distance = best;
    out.closest = closest;
    Ok(())
}

/// The name of what a link hit.
pub fn other_name<'a>(model: &'a Model, env: &'a Environment, o: &Other) -> &'a str {
    match o {
        Other::Link(l) => &model.links[l.idx()].name,
        Other::Obstacle(i) => &env.obstacles[*i].name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::math::Rot3;
    use parry3d_f64::shape::SharedShape;

    #[test]
    fn a_cylinders_box_in_closed_form_is_parrys() {
        let c = SharedShape::cylinder(0.07, 0.02);
        for k in 0..50 {
            let t = k as f64;
            let axis = Vector::new((1.3 * t).sin(), (0.7 * t).cos(), 0.3 + (2.1 * t).sin());
            let pose = Pose::from_parts(
                Vector::new(0.1 * t, -0.2, 0.05 * t),
                Rot3::from_scaled_axis(axis.normalize() * (0.37 * t)),
            );
            let (got, want) = (aabb_of(&c, &pose), c.compute_aabb(&pose));
            let err = (got.mins - want.mins)
                .abs()
                .max((got.maxs - want.maxs).abs());
            assert!(err.max_element() < 1e-12, "{k}: {got:?} against {want:?}");
        }
        // Other shapes are parry's own.
        let b = SharedShape::cuboid(0.1, 0.2, 0.3);
        let pose = Pose::from_parts(
            Vector::new(1.0, 2.0, 3.0),
            Rot3::from_scaled_axis(Vector::X),
        );
        assert_eq!(aabb_of(&b, &pose), b.compute_aabb(&pose));
    }
}
