//! The model's plain data: bodies, links, joints, base, end effectors, in flat topologically
//! ordered vectors indexed by typed ids (`BodyId`, `JointId`, `LinkId`, `EndEffectorId`;
//! Pinocchio's layout, without its C++); torque limits. The base is in `base.rs`.

use std::collections::HashMap;
use std::path::PathBuf;

use super::base::Base;
use crate::error::{Error, Result};
use crate::math::{Iso3, Mat3, Vec3};

/// Index of a moving body in [`Model::bodies`]; body 0 is the base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(pub u32);
/// Index of a 1-DoF joint (independent or mimic) in [`Model::joints`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub u32);
/// Index of a URDF link in [`Model::links`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub u32);

/// The smallest positive torque limit accepted (N·m or N); see
/// [`Model::valid_torque_limit`].
pub const MIN_TORQUE_LIMIT: f64 = 1e-9;
/// The largest torque limit accepted (N·m or N): beyond it a limit is no limit, and the
/// force program's numbers would span more than floating point can hold apart (a URDF
/// `effort` above it is taken as unlimited, with a warning).
pub const MAX_TORQUE_LIMIT: f64 = 1e12;

/// Index of an end effector in [`Model::end_effectors`] (a contact point of a limb).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EndEffectorId(pub u32);

impl EndEffectorId {
    /// As a `usize` index.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}
impl BodyId {
    /// As a `usize` index.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}
impl JointId {
    /// As a `usize` index.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}
impl LinkId {
    /// As a `usize` index.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

/// Kind of a 1-DoF joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis with position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// URDF's name for it.
    pub fn as_str(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
    /// Whether the joint rotates.
    pub fn rotates(self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// Where a joint's position comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coordinate {
    /// Its own coordinate: index into the joint-coordinate vector `q` (0-based, without base).
    Independent(usize),
    /// `q = multiplier·q_source + offset`; it adds no coordinate and its torque folds into the
    /// source's.
    Mimic {
        /// The joint it follows (always independent).
        source: JointId,
        /// Index of the source's coordinate.
        index: usize,
        /// Multiplier.
        multiplier: f64,
        /// Offset (rad or m).
        offset: f64,
    },
}

impl Coordinate {
    /// The coordinate index this joint's motion is driven by.
    #[inline]
    pub fn index(&self) -> usize {
        match *self {
            Coordinate::Independent(i) => i,
            Coordinate::Mimic { index, .. } => index,
        }
    }
    /// `∂q_joint/∂q_index` (1 for an independent joint).
    #[inline]
    pub fn multiplier(&self) -> f64 {
        match *self {
            Coordinate::Independent(_) => 1.0,
            Coordinate::Mimic { multiplier, .. } => multiplier,
        }
    }
}

/// A 1-DoF URDF joint (revolute, continuous or prismatic), possibly a mimic.
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Kind.
    pub kind: JointKind,
    /// The body this joint moves (its child side in the model's tree).
    pub body: BodyId,
    /// Unit axis in the joint (= body) frame. Negated when the joint is traversed from child
    /// to parent (a re-rooted tree) so that `q` keeps its URDF meaning.
    pub axis: Vec3,
    /// Whether the model's tree runs this joint from URDF child to URDF parent.
    pub reversed: bool,
    /// Independent or mimic.
    pub coordinate: Coordinate,
    /// Lower position limit (rad or m), `-∞` when none.
    pub lower: f64,
    /// Upper position limit (rad or m), `+∞` when none.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s), `+∞` when none.
    pub velocity: f64,
    /// Effort limit (N·m or N); `None` = unlimited. Sidecar overrides are applied.
    pub effort: Option<f64>,
    /// 1-based line of the joint in the URDF, where known.
    pub line: Option<usize>,
}

/// A moving rigid body: a joint frame and every link fixed to it.
#[derive(Clone, Debug)]
pub struct Body {
    /// Parent body (`None` for the base, body 0).
    pub parent: Option<BodyId>,
    /// The joint that moves this body relative to its parent (`None` for the base).
    pub joint: Option<JointId>,
    /// `parent_body_from_joint` at zero joint position (the joint's placement, m).
    pub parent_from_joint: Iso3,
    /// Mass of every link folded into the body (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, body axes (kg·m²).
    pub inertia: Mat3,
    /// The first link of the body: the joint's child side (the base link for body 0).
    pub link: LinkId,
    /// Depth in the tree (base = 0).
    pub depth: u32,
}

/// A URDF `<inertial>`: mass, centre of mass in the link frame, inertia about the centre of
/// mass in link axes (the URDF `rpy` already applied: `I_link = R·I·Rᵀ`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vec3,
    /// Inertia about the CoM, link axes (kg·m²).
    pub inertia: Mat3,
}

/// A primitive or mesh shape of a link's `<collision>` element.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Box with full side lengths (m).
    Box {
        /// Side lengths x, y, z.
        size: Vec3,
    },
    /// Cylinder along the element's z axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Capsule along the element's z axis (`length` between the cap centres).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A mesh file.
    Mesh {
        /// The URI as written in the URDF.
        uri: String,
        /// The resolved file, when it was found.
        path: Option<PathBuf>,
        /// Scale per axis.
        scale: Vec3,
    },
}

/// A `<collision>` element: shape and its pose in the link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    /// `link_from_geometry`.
    pub origin: Iso3,
    /// The shape.
    pub shape: Shape,
    /// 1-based line of its `<collision>` element in the URDF, where known.
    pub line: Option<usize>,
}

/// A URDF link: a frame fixed to one body.
#[derive(Clone, Debug)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// The body it is fixed to.
    pub body: BodyId,
    /// `body_from_link`.
    pub body_from_link: Iso3,
    /// The link above it in the model's tree (`None` for the base link).
    pub parent: Option<LinkId>,
    /// Its `<inertial>`, if it had one.
    pub inertial: Option<Inertial>,
    /// Its `<collision>` elements.
    pub collisions: Vec<Geometry>,
    /// 1-based line in the URDF, where known.
    pub line: Option<usize>,
}

/// An end effector: a contact point and the limb of joints that moves it.
#[derive(Clone, Debug)]
pub struct EndEffector {
    /// The end-effector link.
    pub link: LinkId,
    /// The body the link is fixed to.
    pub body: BodyId,
    /// The fixed contact point in the link frame (m; the link origin unless the sidecar says;
    /// see `contact`).
    pub offset: Vec3,
    /// The contact point in the body frame (m).
    pub body_point: Vec3,
    /// The joints on the path from the base to the link (base side first), mimics included.
    pub limb: Vec<JointId>,
    /// Where the contact point comes from: with
    /// [`ContactGeometry::Support`](crate::model::ContactGeometry::Support) it is the support
    /// point of the link's collision shapes toward the hold, and `body_point` (the link
    /// origin) is used only while no hold normal is known.
    pub contact: super::contact::ContactGeometry,
    /// For a point of a surface contact (a polygon of the sidecar): its place in the
    /// polygon, whose points are consecutive end effectors of the same link.
    pub surface: Option<SurfacePoint>,
}

/// A point of a surface contact: the `index`-th of the `count` corners of a polygon, the
/// first of which is end effector `first`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SurfacePoint {
    /// The polygon's first end effector.
    pub first: EndEffectorId,
    /// This corner's index.
    pub index: usize,
    /// The number of corners.
    pub count: usize,
}

/// The robot: immutable after loading. Every algorithm reads it and writes a
/// [`Data`](crate::Data).
#[derive(Clone, Debug)]
pub struct Model {
    /// URDF robot name.
    pub name: String,
    /// The file it came from (`<string>` for in-memory URDF).
    pub source: PathBuf,
    /// How the base moves.
    pub base: Base,
    /// `world_from_base` when no base pose is given (identity, or the planar/fixed root
    /// joint's origin).
    pub default_base_pose: Iso3,
    /// Bodies in topological order (`parent < child`); body 0 is the base.
    pub(crate) bodies: Vec<Body>,
    /// 1-DoF joints in topological order; joint `i` moves `bodies[joints[i].body]`.
    pub(crate) joints: Vec<Joint>,
    /// Every URDF link.
    pub(crate) links: Vec<Link>,
    /// Independent joints, by coordinate index.
    pub(crate) coordinates: Vec<JointId>,
    /// End effectors, detected or from the sidecar.
    pub(crate) end_effectors: Vec<EndEffector>,
    /// Non-fatal findings while loading (missing inertials, missing effort limits, …).
    pub warnings: Vec<String>,
    /// Total mass (kg).
    pub mass: f64,
    pub(crate) link_index: HashMap<String, LinkId>,
    pub(crate) joint_index: HashMap<String, JointId>,
    /// Names of fixed URDF joints (addressable, but without a coordinate).
    pub fixed_joints: Vec<String>,
    /// Link pairs the sidecar allows to touch.
    pub allowed_collisions: Vec<(String, String)>,
    /// The coordinate tree of the mass matrix ([`coordinate_tree`](Self::coordinate_tree)),
    /// worked out when first asked for (a [`Data`](crate::Data) is made): loading a model
    /// stays linear in its size.
    pub(crate) coordinate_tree: std::sync::OnceLock<CoordinateTree>,
}

const NONE: usize = usize::MAX;

/// The tree of a model's velocity coordinates along which its mass matrix is sparse
/// ([`Model::coordinate_tree`]): each coordinate's ancestors, nearest first.
#[derive(Clone, Debug, PartialEq)]
pub struct CoordinateTree {
    n: usize,
    root: usize,
    layout: TreeLayout,
}

/// The longest root chain [`CoordinateTree::root`] reports (a floating base's coordinates).
pub const MAX_ROOT: usize = 6;

#[derive(Clone, Debug, PartialEq)]
enum TreeLayout {
    /// Every chain, one after the other (`start[i]..start[i + 1]` is coordinate i's).
    Tree {
        start: Vec<usize>,
        chain: Vec<usize>,
    },
    /// Every coordinate below all the earlier ones: `n − 1, …, 0`, of which coordinate i's
    /// chain is the last i entries.
    Dense { descending: Vec<usize> },
}

impl CoordinateTree {
    /// The tree of `parents` of `n` coordinates (each parent smaller than its child), or the
    /// dense chain.
    fn new(n: usize, parents: Option<Vec<usize>>) -> CoordinateTree {
        let dense = CoordinateTree {
            n,
            root: n.min(MAX_ROOT),
            layout: TreeLayout::Dense {
                descending: (0..n).rev().collect(),
            },
        };
        let Some(parents) = parents else {
            return dense;
        };
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        let mut chain = Vec::new();
        for &p in &parents {
            let mut k = p;
            while k != NONE {
                chain.push(k);
                k = parents[k];
            }
            start.push(chain.len());
        }
        if chain.len() == n * n.saturating_sub(1) / 2 {
            // One chain: the dense layout, without storing it.
            return dense;
        }
        // The root chain: coordinates 0, 1, … each the parent of the next and an ancestor
        // of every later coordinate (a floating base's six).
        let mut root = 0;
        while root < n.min(MAX_ROOT)
            && (root == 0 || parents[root] == root - 1)
            && (root + 1..n).all(|k| chain[start[k]..start[k + 1]].contains(&root))
        {
            root += 1;
        }
        CoordinateTree {
            n,
            root,
            layout: TreeLayout::Tree { start, chain },
        }
    }

    /// How many coordinates `0..r` (at most six) form a chain at the tree's root that is an
    /// ancestor of every other coordinate: a floating base's six, a planar base's three (the
    /// mass matrix's dense block, which [`crate::dynamics::mass_matrix_factor`] updates as one).
    #[inline]
    pub fn root(&self) -> usize {
        self.root
    }

    /// The ancestors of coordinate `i`, nearest first (all smaller than `i`): the only `j < i`
    /// with `M[i][j]` possibly nonzero.
    #[inline]
    pub fn ancestors(&self, i: usize) -> &[usize] {
        match &self.layout {
            TreeLayout::Tree { start, chain } => &chain[start[i]..start[i + 1]],
            TreeLayout::Dense { descending } => &descending[self.n - i..],
        }
    }
    /// Where coordinate `i`'s ancestors sit in the tree's flat list of all chains (whose
    /// length is [`entries`](Self::entries)): the layout of a factor stored along the tree.
    #[inline]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        match &self.layout {
            TreeLayout::Tree { start, .. } => start[i]..start[i + 1],
            TreeLayout::Dense { .. } => i * i.saturating_sub(1) / 2..i * (i + 1) / 2,
        }
    }
    /// The tree's flat layout, when it is stored (not [`is_dense`](Self::is_dense)): `start`
    /// (length n + 1) and `chain`, coordinate i's ancestors being `chain[start[i]..start[i + 1]]`
    /// (its [`range`](Self::range)): for kernels that walk every row without a lookup each.
    #[inline]
    pub fn layout(&self) -> Option<(&[usize], &[usize])> {
        match &self.layout {
            TreeLayout::Tree { start, chain } => Some((start, chain)),
            TreeLayout::Dense { .. } => None,
        }
    }
    /// The total length of the chains: the number of entries of `L` below the diagonal.
    pub fn entries(&self) -> usize {
        match &self.layout {
            TreeLayout::Tree { chain, .. } => chain.len(),
            TreeLayout::Dense { .. } => self.n * self.n.saturating_sub(1) / 2,
        }
    }
    /// Whether `M` is taken as dense (no coordinate tree found, or the tree is one chain).
    pub fn is_dense(&self) -> bool {
        matches!(self.layout, TreeLayout::Dense { .. })
    }
    /// The number of coordinates.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Whether there are none (a fixed base without joints).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}

impl Model {
    /// Which joint coordinates move the body `b` (those of the joints from the base to it,
    /// a mimic joint's source included): the columns of a point Jacobian on `b` that can be
    /// nonzero, besides the base's.
    pub fn chain_coordinates(&self, b: BodyId) -> Vec<bool> {
        let mut on = vec![false; self.nq()];
        let mut body = b;
        while let Some(ji) = self.bodies[body.idx()].joint {
            on[self.joints[ji.idx()].coordinate.index()] = true;
            match self.bodies[body.idx()].parent {
                Some(p) => body = p,
                None => break,
            }
        }
        on
    }

    /// The tree of the velocity coordinates that the mass matrix's sparsity follows
    /// (Featherstone's λ, *Rigid Body Dynamics Algorithms* §6.5): the parent of coordinate
    /// `i` is the largest `j < i` such that `M[i][j]` can be nonzero. The base coordinates
    /// form a chain; a joint's coordinate hangs below the coordinate of the joint above its
    /// body (the base's last at the top). That is the tree when every pair of coordinates
    /// `M` couples (a joint and one on its path to the base) lies on one chain of it: always
    /// without mimic joints when parents come before children, and checked pair by pair with
    /// them (a mimic joint driving two branches couples them). Otherwise the chain
    /// `i − 1, i − 2, …`: dense, and still exact. Worked out on the first call, in time linear
    /// in the model (plus the pairs of a model with mimic joints).
    pub fn coordinate_tree(&self) -> &CoordinateTree {
        self.coordinate_tree
            .get_or_init(|| CoordinateTree::new(self.nv(), self.coordinate_parents()))
    }

    /// The parents of [`coordinate_tree`](Self::coordinate_tree), or `None` for the dense
    /// chain.
    fn coordinate_parents(&self) -> Option<Vec<usize>> {
        let nv = self.nv();
        let off = self.joint_offset();
        let coordinate = |j: JointId| off + self.joints[j.idx()].coordinate.index();
        let mut parents = vec![NONE; nv];
        for (i, p) in parents.iter_mut().enumerate().take(off).skip(1) {
            *p = i - 1;
        }
        let top = off.checked_sub(1).unwrap_or(NONE);
        let above = |j: &Joint| match self.bodies[j.body.idx()].parent {
            Some(p) => self.bodies[p.idx()].joint.map_or(top, coordinate),
            None => top,
        };
        for j in &self.joints {
            if let Coordinate::Independent(i) = j.coordinate {
                let p = above(j);
                if p != NONE && p >= off + i {
                    return None;
                }
                parents[off + i] = p;
            }
        }
        if self
            .joints
            .iter()
            .any(|j| matches!(j.coordinate, Coordinate::Mimic { .. }))
        {
            // Every joint against every joint on its path, within a budget of chain steps.
            let mut budget: usize = 50_000_000;
            for (ji, j) in self.joints.iter().enumerate() {
                let a = coordinate(JointId(ji as u32));
                let mut body = self.bodies[j.body.idx()].parent;
                while let Some(b) = body {
                    let Some(jb) = self.bodies[b.idx()].joint else {
                        break;
                    };
                    let c = coordinate(jb);
                    let (hi, lo) = (a.max(c), a.min(c));
                    let mut k = hi;
                    while k != NONE && k > lo {
                        k = parents[k];
                        budget = budget.checked_sub(1)?;
                    }
                    if k != lo {
                        return None;
                    }
                    body = self.bodies[b.idx()].parent;
                }
            }
        }
        Some(parents)
    }

    /// Number of joint coordinates (independent 1-DoF joints; the length of `q`).
    #[inline]
    pub fn nq(&self) -> usize {
        self.coordinates.len()
    }
    /// Number of velocity coordinates: base (6, 3 or 0) plus joint coordinates.
    #[inline]
    pub fn nv(&self) -> usize {
        self.base.nv() + self.coordinates.len()
    }
    /// Moving bodies in depth-first order (`parents[i] < i`); body 0 is the base.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }
    /// 1-DoF joints (independent and mimic), one per moving body, in body order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// URDF links in tree order (`LinkId(i)` is `links()[i]`).
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// The collision geometry of `link`, to edit (it is not part of the kinematic tree: a
    /// study may swap primitives for meshes, say, before building a collision model).
    pub fn collisions_mut(&mut self, link: LinkId) -> &mut Vec<Geometry> {
        &mut self.links[link.idx()].collisions
    }
    /// The independent joints, by coordinate index.
    pub fn coordinates(&self) -> &[JointId] {
        &self.coordinates
    }
    /// End effectors (`EndEffectorId(i)` is `end_effectors()[i]`).
    pub fn end_effectors(&self) -> &[EndEffector] {
        &self.end_effectors
    }
    /// Index of the first joint coordinate in a velocity vector (`= base.nv()`).
    #[inline]
    pub fn joint_offset(&self) -> usize {
        self.base.nv()
    }
    /// The link named `name`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when there is no such link.
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownName {
                kind: "link",
                name: name.to_string(),
                known: list_names(self.links.iter().map(|l| l.name.as_str())),
            })
    }
    /// The 1-DoF joint named `name` (independent or mimic).
    ///
    /// # Errors
    /// [`Error::UnknownName`] when there is no such movable joint.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joint_index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownName {
                kind: if self.fixed_joints.iter().any(|f| f == name) {
                    "movable joint (it is fixed)"
                } else {
                    "joint"
                },
                name: name.to_string(),
                known: list_names(self.joints.iter().map(|j| j.name.as_str())),
            })
    }
    /// The joint-coordinate index of the independent joint `name`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when there is no such joint; [`Error::InvalidInput`] for a mimic.
    pub fn coordinate_index(&self, name: &str) -> Result<usize> {
        let j = &self.joints[self.joint_id(name)?.idx()];
        match j.coordinate {
            Coordinate::Independent(i) => Ok(i),
            Coordinate::Mimic { source, .. } => Err(Error::invalid(
                format!("joint '{name}'"),
                format!(
                    "it mimics '{}' and has no coordinate of its own",
                    self.joints[source.idx()].name
                ),
            )),
        }
    }
    /// Every end effector of link `name`: one for a point contact, each corner of a surface
    /// contact (consecutive ids).
    ///
    /// # Errors
    /// [`Error::UnknownName`] listing the end effectors.
    pub fn end_effector_points(&self, name: &str) -> Result<Vec<EndEffectorId>> {
        let first = self.end_effector(name)?;
        let n = self.end_effectors[first.idx()]
            .surface
            .map_or(1, |s| s.count);
        Ok((first.0..first.0 + n as u32).map(EndEffectorId).collect())
    }
    /// The end effector whose link is named `name` (a surface contact's first corner).
    ///
    /// # Errors
    /// [`Error::UnknownName`] when the link is not an end effector.
    pub fn end_effector(&self, name: &str) -> Result<EndEffectorId> {
        self.end_effectors
            .iter()
            .position(|e| self.links[e.link.idx()].name == name)
            .map(|i| EndEffectorId(i as u32))
            .ok_or_else(|| Error::UnknownName {
                kind: "end effector",
                name: name.to_string(),
                known: list_names(
                    self.end_effectors
                        .iter()
                        .map(|e| self.links[e.link.idx()].name.as_str()),
                ),
            })
    }
    /// Whether `limit` is a torque limit climb accepts: 0 (a joint with no actuator torque)
    /// or between [`MIN_TORQUE_LIMIT`] and [`MAX_TORQUE_LIMIT`]. Smaller positive limits are refused where
    /// they enter (URDF, sidecar, scenario, `--torque-limit`): the usage ratio |τ|/τmax of a
    /// 1e-300 N·m limit overflows, and no actuator is that weak.
    pub fn valid_torque_limit(limit: f64) -> bool {
        limit == 0.0 || (MIN_TORQUE_LIMIT..=MAX_TORQUE_LIMIT).contains(&limit)
    }
    /// The torque limit of joint coordinate `i` (N·m or N; `None`: unlimited): `override_limit`
    /// when given (one limit for every joint), else the joint's effort limit (URDF or sidecar).
    pub fn torque_limit(&self, i: usize, override_limit: Option<f64>) -> Option<f64> {
        let own = self.joints[self.coordinates[i].idx()].effort;
        if own == Some(0.0) {
            // A passive joint has no motor to override.
            return own;
        }
        override_limit.or(own)
    }
    /// [`torque_limit`](Self::torque_limit) of every joint coordinate (length nq).
    pub fn torque_limits(&self, override_limit: Option<f64>) -> Vec<Option<f64>> {
        (0..self.nq())
            .map(|i| self.torque_limit(i, override_limit))
            .collect()
    }
    /// Whether joint coordinate `i` is passive: no motor (a zero torque limit, URDF
    /// `effort="0"` or the sidecar's `passive:` list); its torque must be 0.
    pub fn is_passive(&self, i: usize) -> bool {
        self.joints[self.coordinates[i].idx()].effort == Some(0.0)
    }
    /// Joint coordinate `i`'s position limits `(lower, upper)` (infinite: none), each
    /// `margin` inside (rad or m; 0: the URDF's), unless its range is narrower than twice
    /// the margin (then the URDF's).
    pub fn coordinate_limits(&self, i: usize, margin: f64) -> (f64, f64) {
        let j = &self.joints[self.coordinates[i].idx()];
        if margin > 0.0 && j.upper - j.lower > 2.0 * margin {
            (j.lower + margin, j.upper - margin)
        } else {
            (j.lower, j.upper)
        }
    }
    /// Name of joint coordinate `i`'s joint.
    pub fn coordinate_name(&self, i: usize) -> &str {
        &self.joints[self.coordinates[i].idx()].name
    }
    /// Name of end effector `i`'s link.
    pub fn end_effector_name(&self, i: EndEffectorId) -> &str {
        &self.links[self.end_effectors[i.idx()].link.idx()].name
    }
    /// How far end effector `e`'s contact point can be from the base origin at most (m): its
    /// limb's joint offsets and its contact point's, summed.
    pub fn limb_reach(&self, e: EndEffectorId) -> f64 {
        let ee = &self.end_effectors[e.idx()];
        ee.limb
            .iter()
            .map(|j| {
                self.bodies[self.joints[j.idx()].body.idx()]
                    .parent_from_joint
                    .translation
                    .vector
                    .norm()
            })
            .sum::<f64>()
            + ee.body_point.norm()
    }
    /// The offset of end effector `e`'s first limb joint from its parent body (m; 0 for a
    /// limb without joints).
    pub fn limb_root_offset(&self, e: EndEffectorId) -> f64 {
        self.end_effectors[e.idx()].limb.first().map_or(0.0, |j| {
            self.bodies[self.joints[j.idx()].body.idx()]
                .parent_from_joint
                .translation
                .vector
                .norm()
        })
    }
    /// The ids of every end effector, in order.
    pub fn end_effector_ids(&self) -> impl ExactSizeIterator<Item = EndEffectorId> {
        (0..self.end_effectors.len() as u32).map(EndEffectorId)
    }
    /// Names of the velocity coordinates, in order (base ones, then joint names).
    pub fn coordinate_names(&self) -> Vec<String> {
        self.base
            .coordinate_names()
            .iter()
            .map(|s| s.to_string())
            .chain(
                self.coordinates
                    .iter()
                    .map(|j| self.joints[j.idx()].name.clone()),
            )
            .collect()
    }
    /// Builds a joint-coordinate vector from `(name, value)` pairs; unnamed joints are 0.
    ///
    /// # Errors
    /// Unknown or mimic joint names, non-finite values, a name given twice.
    pub fn q_from_named<'a>(
        &self,
        pairs: impl IntoIterator<Item = (&'a str, f64)>,
    ) -> Result<Vec<f64>> {
        let mut q = vec![0.0; self.nq()];
        let mut seen = vec![false; self.nq()];
        for (name, v) in pairs {
            let i = self.coordinate_index(name)?;
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("value of joint '{name}'"),
                    v.to_string(),
                ));
            }
            if seen[i] {
                return Err(Error::invalid(format!("joint '{name}'"), "given twice"));
            }
            seen[i] = true;
            q[i] = v;
        }
        Ok(q)
    }
}

/// Up to 12 names, comma separated (for error messages).
pub(crate) fn list_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<&str> = names.collect();
    let mut s = v.iter().take(12).copied().collect::<Vec<_>>().join(", ");
    if v.len() > 12 {
        s.push_str(&format!(", … ({} in all)", v.len()));
    }
    s
}
