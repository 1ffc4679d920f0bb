//! Coordinates: one per independent joint, in tree order; mimic joints follow their chain to
//! an independent source (multiplier and offset composed; cycles and fixed or missing
//! targets refused).

use std::collections::HashMap;

use super::tree::Tree;
use super::Ctx;
use crate::error::{Result, UrdfError};
use crate::model::types::{Coordinate, JointId};

/// The joint coordinates of `tree` and the joint name index.
pub(super) fn coordinates(
    ctx: &Ctx<'_>,
    robot: &urdf_rs::Robot,
    tree: &mut Tree,
) -> Result<(Vec<JointId>, HashMap<String, JointId>)> {
    let Tree {
        joints,
        urdf_joint_of,
        fixed_joints,
        ..
    } = tree;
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

    Ok((coordinates, joint_index))
}
