//! The model's tree: a depth-first walk from the base link (children in document order,
//! re-rooting the URDF tree when the base link is not its root) that makes a body per moving
//! joint and folds fixed joints into their parent body; joint limits.

use super::topology::{BaseChoice, Topology};
use super::{iso_of, Ctx};
use crate::error::{Result, UrdfError};
use crate::math::{Iso3, Mat3, Vec3};
use crate::model::types::*;

/// Bodies, joints and links in depth-first preorder, and their URDF origins.
pub(super) struct Tree {
    pub(super) bodies: Vec<Body>,
    pub(super) joints: Vec<Joint>,
    pub(super) links: Vec<Link>,
    /// URDF link → model link (`None`: not in the tree, a world link).
    pub(super) model_link_of: Vec<Option<LinkId>>,
    /// Model joint → URDF joint.
    pub(super) urdf_joint_of: Vec<usize>,
    pub(super) fixed_joints: Vec<String>,
}

/// Walks `robot` from the base link.
pub(super) fn walk(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    topo: &Topology<'_>,
    bc: &BaseChoice,
    warnings: &mut Vec<String>,
) -> Result<Tree> {
    let (parent_joint, child_joints, jparent, jchild) = (
        &topo.parent_joint,
        &topo.child_joints,
        &topo.jparent,
        &topo.jchild,
    );
    let (base_link, root_joint) = (bc.base_link, bc.root_joint);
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
                        let (lower, upper, velocity, effort) = limits(ctx, j, kind, warnings)?;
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

    Ok(Tree {
        bodies,
        joints,
        links,
        model_link_of,
        urdf_joint_of,
        fixed_joints,
    })
}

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
        if l.effort > crate::model::MAX_TORQUE_LIMIT {
            warnings.push(format!(
                "joint '{}' has effort=\"{}\", beyond {:e}: taken as unlimited",
                j.name,
                crate::math::show(l.effort),
                crate::model::MAX_TORQUE_LIMIT
            ));
            return Ok((lower, upper, velocity, None));
        }
        if !Model::valid_torque_limit(l.effort) {
            return Err(bad(format!(
                "effort limit {} is below the smallest accepted, 1e-9 (write 0 for a joint \
                 with no actuator torque)",
                crate::math::show(l.effort)
            )));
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
