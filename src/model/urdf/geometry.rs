//! Collision geometry as the URDF gives it: shapes per link, mesh URIs resolved (a missing
//! mesh is a warning here; the collision model says what it needs).

use std::path::Path;

use super::iso_of;
use super::tree::Tree;
use super::LoadOptions;
use crate::math::Vec3;
use crate::model::paths::resolve_resource;
use crate::model::types::{list_names, Geometry, Shape};

/// The `<collision>` elements of `robot` into the links of `tree`; meshes resolved from `dir`.
pub(super) fn collision_geometry(
    ctx: &super::Ctx<'_>,
    robot: &urdf_rs::Robot,
    tree: &mut Tree,
    dir: &Path,
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) {
    let Tree {
        links,
        model_link_of,
        ..
    } = tree;
    let mut unresolved = Vec::new();
    for (ul, ulink) in robot.links.iter().enumerate() {
        let Some(lid) = model_link_of[ul] else {
            continue;
        };
        let lines = ctx.scan.collision_lines.get(&ulink.name);
        for (ci, c) in ulink.collision.iter().enumerate() {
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
                line: lines.and_then(|l| l.get(ci)).copied(),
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
}
