//! The URDF's own tree, checked (every joint's links exist, one parent each, one root, no
//! cycle, supported joint types), and the choice of the model's base: floating, planar or
//! fixed, at which link.

use std::collections::HashMap;

use super::{iso_of, Ctx};
use crate::error::{Result, UrdfError};
use crate::math::{Iso3, Vec3};
use crate::model::limbs::Sidecar;
use crate::model::types::list_names;
use crate::model::Base;

/// The URDF's tree by index: each link's parent joint and child joints, each joint's links.
pub(super) struct Topology<'r> {
    pub(super) link_idx: HashMap<&'r str, usize>,
    pub(super) parent_joint: Vec<Option<usize>>,
    pub(super) child_joints: Vec<Vec<usize>>,
    pub(super) jparent: Vec<usize>,
    pub(super) jchild: Vec<usize>,
    /// The root link.
    pub(super) root: usize,
}

/// Where the model's tree starts and how it moves.
pub(super) struct BaseChoice {
    pub(super) base: Base,
    /// The URDF link of body 0.
    pub(super) base_link: usize,
    pub(super) default_base_pose: Iso3,
    /// The floating or planar joint from a world link, when there is one.
    pub(super) root_joint: Option<usize>,
}

/// The checked tree of `robot`.
pub(super) fn topology<'r>(ctx: &Ctx<'_>, robot: &'r urdf_rs::Robot) -> Result<Topology<'r>> {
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

    Ok(Topology {
        link_idx,
        parent_joint,
        child_joints,
        jparent,
        jchild,
        root,
    })
}

/// Nonzero axes on the moving joints; no spherical joints.
pub(super) fn check_joints(ctx: &Ctx<'_>, robot: &urdf_rs::Robot) -> Result<()> {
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

    Ok(())
}

/// The base: a root `world` link (or a massless root with one floating or planar joint) fixes
/// or constrains it; otherwise it floats at the root link, or at the sidecar's base link.
pub(super) fn choose_base(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    topo: &Topology<'_>,
    sidecar: Option<&Sidecar>,
) -> Result<BaseChoice> {
    let (root, child_joints, jchild, link_idx) =
        (topo.root, &topo.child_joints, &topo.jchild, &topo.link_idx);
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
            // The sidecar's error, at its line (the URDF is not what is wrong).
            let Some(&li) = link_idx.get(bl.as_str()) else {
                return Err(s.error(
                    "base_link",
                    bl,
                    format!("'{bl}' is no link of the URDF {}", ctx.file.display()),
                ));
            };
            if li != base_link {
                if !matches!(base, Base::Floating) || root_joint.is_some() {
                    return Err(s.error(
                        "base_link",
                        bl,
                        format!(
                            "'{bl}': the URDF already fixes its base ({} joint from '{}')",
                            base.kind(),
                            root_name
                        ),
                    ));
                }
                base_link = li;
            }
        }
    }

    Ok(BaseChoice {
        base,
        base_link,
        default_base_pose,
        root_joint,
    })
}
