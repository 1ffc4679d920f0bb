//! URDF → [`Model`]: the only user of urdf-rs. Validates the document, picks the base, walks
//! the tree from the base link (re-rooting it when the sidecar names another base link),
//! folds fixed joints into their parent body, resolves mimics and collision meshes.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::limbs::{self, Sidecar};
use super::paths::{resolve_resource, ResourcePaths};
use super::scan::{self, Scan};
use super::types::*;
use crate::error::{Error, Result, UrdfError};
use crate::math::{rot_from_rpy, skew, Iso3, Mat3, Vec3};

/// How to load a URDF.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Where `package://` URIs are looked for (default: the URDF's folder and ancestors, then
    /// `ROS_PACKAGE_PATH`).
    pub resources: ResourcePaths,
    /// Read the sidecar `NAME.yaml` next to `NAME.urdf` when it exists (default: true).
    pub auto_sidecar: bool,
    /// A sidecar given explicitly (takes precedence over the automatic one).
    pub sidecar: Option<Sidecar>,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            resources: ResourcePaths::new(Vec::new()),
            auto_sidecar: true,
            sidecar: None,
        }
    }
}

impl Model {
    /// Loads a URDF file (and its sidecar `NAME.yaml`, if present) with default options.
    ///
    /// ```
    /// let model = climb::Model::from_urdf_file("robots/lemur.urdf").unwrap();
    /// assert_eq!(model.end_effectors.len(), 4);
    /// assert!((model.mass - 7.0).abs() < 1e-9);
    /// ```
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, [`Error::Urdf`] naming the element when
    /// the URDF is malformed or invalid, [`Error::Yaml`] for a malformed sidecar.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model> {
        Self::from_urdf_file_with(path, &LoadOptions::default())
    }

    /// Loads a URDF file with explicit options.
    ///
    /// # Errors
    /// As [`Model::from_urdf_file`].
    pub fn from_urdf_file_with(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let urdf_err = |kind| Error::Urdf {
            file: path.to_path_buf(),
            line: None,
            kind,
        };
        let name = path.to_string_lossy();
        if name.ends_with(".xacro") {
            return Err(urdf_err(UrdfError::Xacro));
        }
        let text = String::from_utf8(text)
            .map_err(|e| urdf_err(UrdfError::Xml(format!("not UTF-8 text: {e}"))))?;
        let sidecar = match (&opts.sidecar, opts.auto_sidecar) {
            (Some(s), _) => Some(s.clone()),
            (None, true) => {
                let side = path.with_extension("yaml");
                if side.is_file() {
                    Some(Sidecar::from_file(&side)?)
                } else {
                    None
                }
            }
            (None, false) => None,
        };
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        build(&text, path, &dir, opts, sidecar.as_ref())
    }

    /// Loads a URDF from a string (meshes resolved relative to the current directory).
    ///
    /// # Errors
    /// As [`Model::from_urdf_file`]; the file is reported as `<string>`.
    pub fn from_urdf_str(text: &str, opts: &LoadOptions) -> Result<Model> {
        build(
            text,
            Path::new("<string>"),
            Path::new("."),
            opts,
            opts.sidecar.as_ref(),
        )
    }
}

struct Ctx<'a> {
    file: &'a Path,
    scan: Scan,
}

impl Ctx<'_> {
    fn err(&self, kind: UrdfError, line: Option<usize>) -> Error {
        Error::Urdf {
            file: self.file.to_path_buf(),
            line,
            kind,
        }
    }
    fn link_line(&self, name: &str) -> Option<usize> {
        self.scan.links.get(name).map(|i| i.line)
    }
    fn joint_line(&self, name: &str) -> Option<usize> {
        self.scan.joints.get(name).map(|i| i.line)
    }
}

fn iso_of(p: &urdf_rs::Pose) -> Iso3 {
    Iso3::from_parts(
        nalgebra::Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        rot_from_rpy(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

fn build(
    text: &str,
    file: &Path,
    dir: &Path,
    opts: &LoadOptions,
    sidecar: Option<&Sidecar>,
) -> Result<Model> {
    let scan = scan::scan(text).map_err(|(kind, line)| Error::Urdf {
        file: file.to_path_buf(),
        line,
        kind,
    })?;
    let ctx = Ctx { file, scan };
    // Duplicates, with the line of the second occurrence.
    for (order, kind) in [
        (&ctx.scan.link_order, "link"),
        (&ctx.scan.joint_order, "joint"),
    ] {
        let mut seen = HashMap::new();
        for (n, line) in order {
            if seen.insert(n.as_str(), *line).is_some() {
                return Err(ctx.err(
                    UrdfError::DuplicateName {
                        kind,
                        name: n.clone(),
                    },
                    Some(*line),
                ));
            }
        }
    }
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        let msg = e.to_string();
        ctx.err(UrdfError::Schema(msg), None)
    })?;
    if robot.links.is_empty() {
        return Err(ctx.err(UrdfError::NoLinks, None));
    }
    let mut warnings = Vec::new();

    // --- URDF topology -------------------------------------------------------------------
    let link_idx: HashMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut jparent = Vec::with_capacity(robot.joints.len());
    let mut jchild = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
        let line = ctx.joint_line(&j.name);
        let find = |role: &'static str, name: &str| {
            link_idx.get(name).copied().ok_or_else(|| {
                ctx.err(
                    UrdfError::MissingLink {
                        joint: j.name.clone(),
                        role,
                        link: name.to_string(),
                    },
                    line,
                )
            })
        };
        let p = find("parent", &j.parent.link)?;
        let c = find("child", &j.child.link)?;
        if p == c {
            return Err(ctx.err(
                UrdfError::Cycle {
                    link: j.child.link.clone(),
                },
                line,
            ));
        }
        if let Some(prev) = parent_joint[c] {
            return Err(ctx.err(
                UrdfError::SeveralParents {
                    link: j.child.link.clone(),
                    first: robot.joints[prev].name.clone(),
                    second: j.name.clone(),
                },
                line,
            ));
        }
        parent_joint[c] = Some(ji);
        child_joints[p].push(ji);
        jparent.push(p);
        jchild.push(c);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    if roots.is_empty() {
        return Err(ctx.err(
            UrdfError::Cycle {
                link: robot.links[0].name.clone(),
            },
            ctx.link_line(&robot.links[0].name),
        ));
    }
    // Every link must be reachable from the root; unreachable ones sit on a cycle (each has a
    // parent) or in another tree.
    let mut reach = vec![false; robot.links.len()];
    let mut stack = vec![roots[0]];
    while let Some(l) = stack.pop() {
        reach[l] = true;
        for &ji in &child_joints[l] {
            stack.push(jchild[ji]);
        }
    }
    if roots.len() > 1 {
        let names: Vec<&str> = roots
            .iter()
            .map(|&r| robot.links[r].name.as_str())
            .collect();
        return Err(ctx.err(
            UrdfError::SeveralRoots {
                roots: list_names(names.into_iter()),
            },
            ctx.link_line(&robot.links[roots[1]].name),
        ));
    }
    if let Some(l) = (0..robot.links.len()).find(|&l| !reach[l]) {
        return Err(ctx.err(
            UrdfError::Cycle {
                link: robot.links[l].name.clone(),
            },
            ctx.link_line(&robot.links[l].name),
        ));
    }
    let root = roots[0];

    // --- per-joint checks ---------------------------------------------------------------
    for j in &robot.joints {
        let line = ctx.joint_line(&j.name);
        use urdf_rs::JointType as T;
        if matches!(
            j.joint_type,
            T::Revolute | T::Continuous | T::Prismatic | T::Planar
        ) {
            let a = Vec3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
            if a.norm() < 1e-12 {
                return Err(ctx.err(
                    UrdfError::ZeroAxis {
                        joint: j.name.clone(),
                    },
                    line,
                ));
            }
        }
        if j.joint_type == T::Spherical {
            return Err(ctx.err(
                UrdfError::Unsupported {
                    joint: j.name.clone(),
                    why: "spherical joints are not supported (model them as three revolute joints)"
                        .into(),
                },
                line,
            ));
        }
    }

    // --- base ------------------------------------------------------------------------------
    let root_name = robot.links[root].name.as_str();
    let root_massless = !ctx
        .scan
        .links
        .get(root_name)
        .map(|i| i.has_inertial)
        .unwrap_or(false);
    let single_child = if child_joints[root].len() == 1 {
        Some(child_joints[root][0])
    } else {
        None
    };
    let world_like = root_name == "world"
        || (root_massless
            && single_child
                .map(|j| {
                    matches!(
                        robot.joints[j].joint_type,
                        urdf_rs::JointType::Floating | urdf_rs::JointType::Planar
                    )
                })
                .unwrap_or(false));
    let mut base = Base::Floating;
    let mut base_link = root;
    let mut default_base_pose = Iso3::identity();
    let mut root_joint: Option<usize> = None;
    if world_like {
        match single_child.map(|j| (j, &robot.joints[j].joint_type)) {
            Some((j, urdf_rs::JointType::Floating)) => {
                base_link = jchild[j];
                root_joint = Some(j);
            }
            Some((j, urdf_rs::JointType::Planar)) => {
                let jt = &robot.joints[j];
                let t = iso_of(&jt.origin);
                let a = Vec3::new(jt.axis.xyz[0], jt.axis.xyz[1], jt.axis.xyz[2]).normalize();
                let n = t.rotation * a;
                base = Base::Planar {
                    normal: n,
                    tangents: crate::math::tangent_basis(&n),
                };
                default_base_pose = t;
                base_link = jchild[j];
                root_joint = Some(j);
            }
            _ => {
                base = Base::Fixed;
            }
        }
    }
    // Floating and planar joints anywhere else cannot be modelled.
    for (ji, j) in robot.joints.iter().enumerate() {
        if Some(ji) != root_joint
            && matches!(
                j.joint_type,
                urdf_rs::JointType::Floating | urdf_rs::JointType::Planar
            )
        {
            return Err(ctx.err(
                UrdfError::Unsupported {
                    joint: j.name.clone(),
                    why: format!(
                        "a {:?} joint is only supported as the root joint from a massless world link",
                        j.joint_type
                    )
                    .to_lowercase(),
                },
                ctx.joint_line(&j.name),
            ));
        }
    }
    if let Some(s) = sidecar {
        if let Some(bl) = &s.base_link {
            let Some(&li) = link_idx.get(bl.as_str()) else {
                return Err(ctx.err(
                    UrdfError::BadBase {
                        link: bl.clone(),
                        why: "no such link".into(),
                    },
                    None,
                ));
            };
            if li != base_link {
                if !matches!(base, Base::Floating) || root_joint.is_some() {
                    return Err(ctx.err(
                        UrdfError::BadBase {
                            link: bl.clone(),
                            why: format!(
                                "the URDF already fixes its base ({} joint from '{}')",
                                base.kind(),
                                root_name
                            ),
                        },
                        None,
                    ));
                }
                base_link = li;
            }
        }
    }

    // --- walk the tree from the base link ---------------------------------------------------
    let mut bodies: Vec<Body> = Vec::with_capacity(robot.links.len());
    let mut joints: Vec<Joint> = Vec::new();
    let mut links: Vec<Link> = Vec::with_capacity(robot.links.len());
    let mut model_link_of: Vec<Option<LinkId>> = vec![None; robot.links.len()];
    let mut urdf_joint_of: Vec<usize> = Vec::new(); // model joint -> URDF joint
    let mut fixed_joints = Vec::new();
    bodies.push(Body {
        parent: None,
        joint: None,
        parent_from_joint: Iso3::identity(),
        mass: 0.0,
        com: Vec3::zeros(),
        inertia: Mat3::zeros(),
        link: LinkId(u32::MAX), // set when the base link is visited
        depth: 0,
    });
    // Depth-first from the base link, children in document order; a body and its joint are
    // created when the walk enters the joint's far link, so bodies and joints come in
    // depth-first preorder (Pinocchio's order).
    struct Step {
        link: usize,
        parent_body: BodyId,
        parent_x: Iso3,             // body_from_link of the link we came from
        via: Option<(usize, bool)>, // URDF joint, traversed backwards
        parent: Option<LinkId>,
    }
    let mut stack = vec![Step {
        link: base_link,
        parent_body: BodyId(0),
        parent_x: Iso3::identity(),
        via: None,
        parent: None,
    }];
    while let Some(st) = stack.pop() {
        let (b, x) = match st.via {
            None => (BodyId(0), Iso3::identity()),
            Some((ji, reversed)) => {
                let j = &robot.joints[ji];
                let t = iso_of(&j.origin);
                use urdf_rs::JointType as T;
                match j.joint_type {
                    T::Fixed => {
                        fixed_joints.push(j.name.clone());
                        let x = if reversed {
                            st.parent_x * t.inverse()
                        } else {
                            st.parent_x * t
                        };
                        (st.parent_body, x)
                    }
                    T::Revolute | T::Continuous | T::Prismatic => {
                        let a = Vec3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]).normalize();
                        let nb = BodyId(bodies.len() as u32);
                        let jid = JointId(joints.len() as u32);
                        // Backwards: parent = child · motion(−q about a) · T⁻¹, so the joint
                        // sits at the child link with axis −a and the old parent at T⁻¹.
                        let (placement, axis, x) = if reversed {
                            (st.parent_x, -a, t.inverse())
                        } else {
                            (st.parent_x * t, a, Iso3::identity())
                        };
                        let kind = match j.joint_type {
                            T::Revolute => JointKind::Revolute,
                            T::Continuous => JointKind::Continuous,
                            _ => JointKind::Prismatic,
                        };
                        let (lower, upper, velocity, effort) =
                            limits(&ctx, j, kind, &mut warnings)?;
                        joints.push(Joint {
                            name: j.name.clone(),
                            kind,
                            body: nb,
                            axis,
                            reversed,
                            coordinate: Coordinate::Independent(usize::MAX),
                            lower,
                            upper,
                            velocity,
                            effort,
                            line: ctx.joint_line(&j.name),
                        });
                        urdf_joint_of.push(ji);
                        let depth = bodies[st.parent_body.idx()].depth + 1;
                        bodies.push(Body {
                            parent: Some(st.parent_body),
                            joint: Some(jid),
                            parent_from_joint: placement,
                            mass: 0.0,
                            com: Vec3::zeros(),
                            inertia: Mat3::zeros(),
                            link: LinkId(u32::MAX),
                            depth,
                        });
                        (nb, x)
                    }
                    _ => unreachable!("floating/planar/spherical rejected above"),
                }
            }
        };
        let l = st.link;
        let lid = LinkId(links.len() as u32);
        model_link_of[l] = Some(lid);
        links.push(Link {
            name: robot.links[l].name.clone(),
            body: b,
            body_from_link: x,
            parent: st.parent,
            inertial: None,
            collisions: Vec::new(),
            line: ctx.link_line(&robot.links[l].name),
        });
        if bodies[b.idx()].link.0 == u32::MAX {
            bodies[b.idx()].link = lid;
        }
        // Incident joints: children forward, the URDF parent backward (re-rooted trees).
        let came = st.via.map(|v| v.0);
        let mut incident: Vec<(usize, bool)> = Vec::with_capacity(child_joints[l].len() + 1);
        if let Some(pj) = parent_joint[l] {
            if Some(pj) != came && Some(pj) != root_joint {
                incident.push((pj, true));
            }
        }
        incident.extend(
            child_joints[l]
                .iter()
                .filter(|&&j| Some(j) != came)
                .map(|&j| (j, false)),
        );
        for &(ji, reversed) in incident.iter().rev() {
            stack.push(Step {
                link: if reversed { jparent[ji] } else { jchild[ji] },
                parent_body: b,
                parent_x: x,
                via: Some((ji, reversed)),
                parent: Some(lid),
            });
        }
    }
    // The world link of a planar/floating root joint is not part of the model tree.
    let world_link: Option<usize> = root_joint.map(|j| jparent[j]);

    // --- inertials -----------------------------------------------------------------------
    let mut massless = Vec::new();
    for (ul, ulink) in robot.links.iter().enumerate() {
        let Some(lid) = model_link_of[ul] else {
            continue;
        };
        let info = ctx.scan.links.get(&ulink.name);
        let has = info.map(|i| i.has_inertial).unwrap_or(false);
        let line = info.map(|i| i.line);
        if !has {
            if Some(ul) != world_link && ulink.name != "world" {
                massless.push(ulink.name.clone());
            }
            continue;
        }
        let inr = &ulink.inertial;
        let m = inr.mass.value;
        if m < 0.0 {
            return Err(ctx.err(
                UrdfError::NegativeMass {
                    link: ulink.name.clone(),
                    mass: m,
                },
                line,
            ));
        }
        let i = &inr.inertia;
        let ilocal = Mat3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        check_inertia(&ctx, &ulink.name, &ilocal, line, &mut warnings)?;
        let r = rot_from_rpy(inr.origin.rpy[0], inr.origin.rpy[1], inr.origin.rpy[2]);
        let rm = r.to_rotation_matrix().into_inner();
        let inertia = rm * ilocal * rm.transpose();
        let com = Vec3::new(inr.origin.xyz[0], inr.origin.xyz[1], inr.origin.xyz[2]);
        links[lid.idx()].inertial = Some(Inertial {
            mass: m,
            com,
            inertia,
        });
    }
    if !massless.is_empty() {
        warnings.push(format!(
            "{} link(s) have no <inertial> and are taken as massless: {}",
            massless.len(),
            list_names(massless.iter().map(String::as_str))
        ));
    }
    // Fold every link's inertia into its body (parallel-axis theorem).
    let mut by_body: Vec<Vec<usize>> = vec![Vec::new(); bodies.len()];
    for (li, l) in links.iter().enumerate() {
        if l.inertial.is_some() {
            by_body[l.body.idx()].push(li);
        }
    }
    for (body, members) in bodies.iter_mut().zip(&by_body) {
        let parts = members.iter().filter_map(|&li| {
            let l = &links[li];
            l.inertial.as_ref().map(|inr| {
                let c = (l.body_from_link * nalgebra::Point3::from(inr.com)).coords;
                let r = l.body_from_link.rotation.to_rotation_matrix().into_inner();
                (inr.mass, c, r * inr.inertia * r.transpose())
            })
        });
        let (mut m, mut mc) = (0.0, Vec3::zeros());
        for (mi, c, _) in parts.clone() {
            m += mi;
            mc += c * mi;
        }
        let com = if m > 0.0 { mc / m } else { Vec3::zeros() };
        let mut inertia = Mat3::zeros();
        for (mi, c, i) in parts {
            let dx = skew(&(c - com));
            inertia += i - dx * dx * mi;
        }
        body.mass = m;
        body.com = com;
        body.inertia = inertia;
    }

    // --- collision geometry ------------------------------------------------------------------
    let mut unresolved = Vec::new();
    for (ul, ulink) in robot.links.iter().enumerate() {
        let Some(lid) = model_link_of[ul] else {
            continue;
        };
        for c in &ulink.collision {
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => Shape::Box {
                    size: Vec3::new(size[0], size[1], size[2]),
                },
                urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: *radius },
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let path = match resolve_resource(filename, dir, &opts.resources) {
                        Ok(p) => Some(p),
                        Err(_) => {
                            unresolved.push(filename.clone());
                            None
                        }
                    };
                    let s = scale
                        .map(|s| Vec3::new(s[0], s[1], s[2]))
                        .unwrap_or(Vec3::repeat(1.0));
                    Shape::Mesh {
                        uri: filename.clone(),
                        path,
                        scale: s,
                    }
                }
            };
            links[lid.idx()].collisions.push(Geometry {
                origin: iso_of(&c.origin),
                shape,
            });
        }
    }
    if !unresolved.is_empty() {
        warnings.push(format!(
            "{} collision mesh(es) not found (give --package-path): {}",
            unresolved.len(),
            list_names(unresolved.iter().map(String::as_str))
        ));
    }

    // --- mimics and coordinates ----------------------------------------------------------
    let joint_index: HashMap<String, JointId> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), JointId(i as u32)))
        .collect();
    let fixed_set: std::collections::HashSet<&str> =
        fixed_joints.iter().map(String::as_str).collect();
    let mut coordinates = Vec::new();
    for (i, j) in joints.iter_mut().enumerate() {
        if robot.joints[urdf_joint_of[i]].mimic.is_none() {
            j.coordinate = Coordinate::Independent(coordinates.len());
            coordinates.push(JointId(i as u32));
        }
    }
    for i in 0..joints.len() {
        let uj = &robot.joints[urdf_joint_of[i]];
        let Some(mimic) = &uj.mimic else { continue };
        let line = ctx.joint_line(&uj.name);
        let bad = |why| {
            ctx.err(
                UrdfError::BadMimic {
                    joint: uj.name.clone(),
                    target: mimic.joint.clone(),
                    why,
                },
                line,
            )
        };
        // Follow the chain of mimics to an independent joint.
        let (mut mult, mut off) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
        let mut target = mimic.joint.clone();
        let mut steps = 0;
        let source = loop {
            let Some(&t) = joint_index.get(&target) else {
                if fixed_set.contains(target.as_str()) {
                    return Err(bad("is fixed"));
                }
                return Err(bad("does not exist"));
            };
            let tj = &robot.joints[urdf_joint_of[t.idx()]];
            match &tj.mimic {
                None => break t,
                Some(m2) => {
                    steps += 1;
                    if steps > joints.len() {
                        return Err(bad("forms a mimic cycle"));
                    }
                    let (m2m, m2o) = (m2.multiplier.unwrap_or(1.0), m2.offset.unwrap_or(0.0));
                    off += mult * m2o;
                    mult *= m2m;
                    target = m2.joint.clone();
                }
            }
        };
        if !(mult.is_finite() && off.is_finite()) {
            return Err(bad("has a non-finite multiplier or offset"));
        }
        let index = joints[source.idx()].coordinate.index();
        joints[i].coordinate = Coordinate::Mimic {
            source,
            index,
            multiplier: mult,
            offset: off,
        };
    }

    let link_index: HashMap<String, LinkId> = links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.clone(), LinkId(i as u32)))
        .collect();
    let mass = bodies.iter().map(|b| b.mass).sum();
    let mut model = Model {
        name: robot.name.clone(),
        source: file.to_path_buf(),
        base,
        default_base_pose,
        bodies,
        joints,
        links,
        coordinates,
        end_effectors: Vec::new(),
        warnings,
        mass,
        link_index,
        joint_index,
        fixed_joints,
        allowed_collisions: Vec::new(),
    };
    if let Some(s) = sidecar {
        s.apply_limits(&mut model)?;
    }
    model.end_effectors = limbs::end_effectors(&model, sidecar)?;
    if model.end_effectors.is_empty() {
        model
            .warnings
            .push("no end effectors found (no leaf link is moved by a joint of its own)".into());
    }
    Ok(model)
}

/// In-plane directions for a plane with unit normal `n`: conventions.md's tangent basis
/// (`t1` from `e_x`, or `e_y` when `|n·e_x| > 0.9`; `t2 = n × t1`).
fn limits(
    ctx: &Ctx<'_>,
    j: &urdf_rs::Joint,
    kind: JointKind,
    warnings: &mut Vec<String>,
) -> Result<(f64, f64, f64, Option<f64>)> {
    let info = ctx.scan.joints.get(&j.name);
    let line = info.map(|i| i.line);
    let has = |a: &str| {
        info.map(|i| i.limit_attrs.iter().any(|x| x == a))
            .unwrap_or(false)
    };
    let l = &j.limit;
    let bad = |why: String| {
        ctx.err(
            UrdfError::BadLimit {
                joint: j.name.clone(),
                why,
            },
            line,
        )
    };
    let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
    if kind != JointKind::Continuous && (has("lower") || has("upper")) {
        lower = if has("lower") {
            l.lower
        } else {
            f64::NEG_INFINITY
        };
        upper = if has("upper") { l.upper } else { f64::INFINITY };
        if lower > upper {
            return Err(bad(format!(
                "lower limit {lower} is above upper limit {upper}"
            )));
        }
    } else if kind != JointKind::Continuous {
        warnings.push(format!(
            "joint '{}' has no position limits: taken as unbounded",
            j.name
        ));
    }
    let velocity = if has("velocity") {
        if l.velocity < 0.0 {
            return Err(bad(format!("negative velocity limit {}", l.velocity)));
        }
        l.velocity
    } else {
        f64::INFINITY
    };
    let effort = if has("effort") {
        if l.effort < 0.0 {
            return Err(bad(format!("negative effort limit {}", l.effort)));
        }
        if l.effort == 0.0 {
            warnings.push(format!(
                "joint '{}' has effort=\"0\": kept as zero torque authority",
                j.name
            ));
        }
        Some(l.effort)
    } else {
        warnings.push(format!(
            "joint '{}' has no effort limit: taken as unlimited",
            j.name
        ));
        None
    };
    Ok((lower, upper, velocity, effort))
}

fn check_inertia(
    ctx: &Ctx<'_>,
    link: &str,
    i: &Mat3,
    line: Option<usize>,
    warnings: &mut Vec<String>,
) -> Result<()> {
    let eig = i.symmetric_eigenvalues();
    let scale = eig.iter().fold(0.0f64, |a, &e| a.max(e.abs())).max(1e-12);
    let min = eig.min();
    if min < -1e-9 * scale {
        return Err(ctx.err(
            UrdfError::BadInertia {
                link: link.to_string(),
                why: format!(
                    "not positive semidefinite: principal moments {:.6e}, {:.6e}, {:.6e}",
                    eig[0], eig[1], eig[2]
                ),
            },
            line,
        ));
    }
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-6 * scale;
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        warnings.push(format!(
            "link '{link}': principal moments {a:.4e}, {b:.4e}, {c:.4e} violate the triangle \
             inequality (not a physical body)"
        ));
    }
    Ok(())
}
