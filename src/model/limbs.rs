//! End effectors and limbs, from the automatic rule or the robot sidecar YAML
//! (`robots/NAME.yaml` next to `NAME.urdf`) that overrides them.
//!
//! The automatic rule lives in `detect`; the limb of an end effector is the joints on the
//! path from the base to its link.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::contact::ContactGeometry;
use super::types::*;
use crate::error::{Error, Result};
use crate::math::Vec3;

/// The robot sidecar: overrides of what the URDF does not say.
///
/// ```yaml
/// base_link: chassis            # re-root a floating-base robot at another link
/// end_effectors:                # replaces automatic detection
///   - link: fl_finger
///     offset: [0, 0, -0.01]     # contact point in the link frame (default: origin)
/// torque_limits: {fl_shoulder: 3.0}
/// passive: [fl_wrist]           # no motor (as effort="0")
/// allowed_collisions: [[fl_hand, fl_upper]]
/// ```
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// The base link (floating-base robots only).
    #[serde(default)]
    pub base_link: Option<String>,
    /// End effectors, replacing the automatic ones.
    #[serde(default)]
    pub end_effectors: Option<Vec<SidecarEndEffector>>,
    /// Torque (or force) limits per joint, overriding URDF `effort`.
    #[serde(default, deserialize_with = "crate::files::unique_keys")]
    pub torque_limits: BTreeMap<String, f64>,
    /// Link pairs allowed to touch (never reported as self-collisions), like an SRDF's
    /// disabled collisions.
    #[serde(default)]
    pub allowed_collisions: Vec<[String; 2]>,
    /// Passive joints (no motor: passive wrists, gimbals, compliant feet), as URDF
    /// `effort="0"` says: their torque is 0 in every check and every control tick.
    #[serde(default)]
    pub passive: Vec<String>,
    /// The file it was read from (not a YAML field).
    #[serde(skip)]
    pub file: PathBuf,
    /// The text it was read from, to locate the names its errors are about (not a YAML
    /// field; empty for a sidecar built in code).
    #[serde(skip)]
    pub text: String,
    /// Whether `end_effectors` came from the command line ([`Sidecar::with_end_effectors`]),
    /// not from the file (not a YAML field).
    #[serde(skip)]
    pub end_effectors_given: bool,
}

/// One end effector of the sidecar.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SidecarEndEffector {
    /// The link.
    pub link: String,
    /// Contact point in the link frame (m); without it, the support point of the link's
    /// collision geometry toward the hold (the link origin when it has none).
    #[serde(default)]
    pub offset: Option<[f64; 3]>,
    /// A surface contact instead: the corners of a flat convex polygon in the link frame (m;
    /// a foot's sole, a gripper's pad), each with its own friction cone on the hold; or
    /// `auto`, the face of the link's collision box or mesh that faces away from the limb.
    #[serde(default)]
    pub surface: Option<SurfaceSpec>,
}

/// A sidecar surface: corners, or a word (`auto`).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum SurfaceSpec {
    /// Corners in the link frame (m), in order.
    Corners(Vec<[f64; 3]>),
    /// `auto`.
    Word(String),
}

impl Sidecar {
    /// Reads a sidecar file.
    ///
    /// # Errors
    /// [`Error::Io`], or [`Error::Yaml`] with line and column.
    pub fn from_file(path: &Path) -> Result<Sidecar> {
        let text = crate::files::read_text(path, crate::files::MAX_YAML_BYTES, "sidecar")?;
        Self::from_yaml(&text, path)
    }

    /// Parses a sidecar; `file` names it in errors.
    ///
    /// # Errors
    /// [`Error::Yaml`] with line and column.
    pub fn from_yaml(text: &str, file: &Path) -> Result<Sidecar> {
        let mut s: Sidecar = crate::files::parse_yaml(text, file)?;
        s.file = file.to_path_buf();
        s.text = text.to_string();
        for (j, v) in &s.torque_limits {
            if !Model::valid_torque_limit(*v) {
                return Err(Error::Yaml {
                    file: file.to_path_buf(),
                    location: text
                        .lines()
                        .position(|l| l.contains(&format!("{j}:")))
                        .map(|i| (i + 1, 1)),
                    message: format!(
                        "torque_limits.{j}: {v} (give 0, or a limit from 1e-9 to 1e12)"
                    ),
                });
            }
        }
        Ok(s)
    }

    /// An error about `name` under the sidecar's `key`: located at the first line where the
    /// name is written, else at the key's line; a sidecar built in code (no file) gives an
    /// [`Error::InvalidInput`] naming the key.
    pub(crate) fn error(&self, key: &str, name: &str, message: String) -> Error {
        if self.file.as_os_str().is_empty() {
            return Error::invalid(key, message);
        }
        let line_with = |needle: &str| self.text.lines().position(|l| l.contains(needle));
        let section = key.split(['[', '.']).next().unwrap_or(key);
        let location = line_with(name)
            .or_else(|| line_with(&format!("{section}:")))
            .map(|i| (i + 1, 1));
        Error::Yaml {
            file: self.file.clone(),
            location,
            message: format!("{key}: {message}"),
        }
    }

    /// Only end effectors, as `--end-effectors LINK,…` gives them (no file).
    pub fn with_end_effectors(mut self, links: &[String]) -> Sidecar {
        self.end_effectors = Some(
            links
                .iter()
                .map(|l| SidecarEndEffector {
                    link: l.clone(),
                    offset: None,
                    surface: None,
                })
                .collect(),
        );
        self.end_effectors_given = true;
        self
    }

    pub(crate) fn apply_limits(&self, model: &mut Model) -> Result<()> {
        for [a, b] in &self.allowed_collisions {
            for l in [a, b] {
                model
                    .link_id(l)
                    .map_err(|e| self.error("allowed_collisions", l, e.to_string()))?;
            }
            model.allowed_collisions.push((a.clone(), b.clone()));
        }
        for (name, v) in &self.torque_limits {
            let id = model
                .joint_id(name)
                .map_err(|e| self.error("torque_limits", name, e.to_string()))?;
            model.joints[id.idx()].effort = Some(*v);
        }
        for (i, name) in self.passive.iter().enumerate() {
            let key = format!("passive[{i}]");
            let id = model
                .joint_id(name)
                .map_err(|e| self.error(&key, name, e.to_string()))?;
            if self.passive[..i].contains(name) {
                return Err(self.error(&key, name, format!("joint '{name}' is given twice")));
            }
            if let Some(v) = self.torque_limits.get(name) {
                return Err(self.error(
                    &key,
                    name,
                    format!("joint '{name}' is passive but torque_limits gives it {v}"),
                ));
            }
            model.joints[id.idx()].effort = Some(0.0);
        }
        Ok(())
    }
}

/// The joints on the path from the base to `body`, base side first.
pub(crate) fn path_joints(model: &Model, body: BodyId) -> Vec<JointId> {
    let mut out = Vec::new();
    let mut b = Some(body);
    while let Some(bb) = b {
        let body = &model.bodies[bb.idx()];
        if let Some(j) = body.joint {
            out.push(j);
        }
        b = body.parent;
    }
    out.reverse();
    out
}

fn make(
    model: &Model,
    link: LinkId,
    offset: Option<Vec3>,
    warnings: &mut Vec<String>,
) -> EndEffector {
    let l = &model.links[link.idx()];
    let contact = match offset {
        Some(_) => ContactGeometry::Offset,
        None => {
            super::contact::from_collisions(&l.name, &l.collisions, &l.body_from_link, warnings)
        }
    };
    let offset = offset.unwrap_or_else(Vec3::zeros);
    let body_point = (l.body_from_link * nalgebra::Point3::from(offset)).coords;
    EndEffector {
        link,
        body: l.body,
        offset,
        body_point,
        limb: path_joints(model, l.body),
        contact,
        surface: None,
    }
}

/// Checks a surface polygon: at least 3 finite corners, none repeated, spanning a plane, all
/// on it (within 1e-6 of its size), convex; its corners in order.
fn check_surface(points: &[[f64; 3]]) -> std::result::Result<(), String> {
    if points.len() < 3 {
        return Err(format!(
            "surface has {} corner(s): a polygon needs at least 3",
            points.len()
        ));
    }
    if points.len() > 64 {
        return Err(format!("surface has {} corners: at most 64", points.len()));
    }
    let p: Vec<Vec3> = points.iter().map(|c| Vec3::from(*c)).collect();
    if let Some(c) = points.iter().find(|c| {
        c.iter()
            .any(|v| !(v.is_finite() && v.abs() <= crate::math::MAX_LENGTH))
    }) {
        return Err(format!(
            "surface corner {c:?} is not finite or beyond {:e} m",
            crate::math::MAX_LENGTH
        ));
    }
    let size = p
        .iter()
        .flat_map(|a| p.iter().map(move |b| (a - b).norm()))
        .fold(0.0, f64::max);
    let centroid: Vec3 = p.iter().sum::<Vec3>() / p.len() as f64;
    let mut normal = Vec3::zeros();
    for i in 0..p.len() {
        normal += (p[i] - centroid).cross(&(p[(i + 1) % p.len()] - centroid));
    }
    if size == 0.0 || normal.norm() <= 1e-9 * size * size {
        return Err(format!(
            "surface {points:?} is degenerate: its corners are repeated, on one line, or cross over"
        ));
    }
    let n = normal.normalize();
    for c in &p {
        let off = (c - centroid).dot(&n);
        if off.abs() > 1e-6 * size.max(1e-3) {
            return Err(format!(
                "surface corner {:?} is {:.3e} m off the polygon's plane: a surface is flat",
                [c.x, c.y, c.z],
                off.abs()
            ));
        }
    }
    for i in 0..p.len() {
        let (a, b, c) = (p[i], p[(i + 1) % p.len()], p[(i + 2) % p.len()]);
        if (b - a).norm() <= 1e-9 * size {
            return Err(format!("surface corner {:?} is repeated", points[i]));
        }
        if (b - a).cross(&(c - b)).dot(&n) < -1e-12 * size * size {
            return Err(format!(
                "surface {points:?} is not convex (or not in order) at corner {:?}",
                points[(i + 1) % p.len()]
            ));
        }
    }
    Ok(())
}

pub(crate) fn end_effectors(
    model: &Model,
    sidecar: Option<&Sidecar>,
    warnings: &mut Vec<String>,
) -> Result<Vec<EndEffector>> {
    let (Some(side), Some(list)) = (sidecar, sidecar.and_then(|s| s.end_effectors.as_ref())) else {
        return Ok(super::detect::detect(model)
            .into_iter()
            .map(|l| make(model, l, None, warnings))
            .collect());
    };
    // A sidecar's errors name its file and line; a list given on the command line has none.
    let bad = |i: usize, name: &str, why: String| {
        let key = format!("end_effectors[{i}]");
        if side.end_effectors_given {
            Error::invalid(key, why)
        } else {
            side.error(&key, name, why)
        }
    };
    let mut out: Vec<EndEffector> = Vec::new();
    for (i, e) in list.iter().enumerate() {
        let link = model
            .link_id(&e.link)
            .map_err(|err| bad(i, &e.link, err.to_string()))?;
        if let Some(off) = e.offset {
            if off.iter().any(|v| !v.is_finite()) {
                return Err(bad(i, &e.link, format!("offset {off:?} is not finite")));
            }
        }
        let ee = make(model, link, e.offset.map(Vec3::from), warnings);
        // An end effector ends a limb: a link welded to the base is none.
        if ee.limb.is_empty() {
            return Err(bad(
                i,
                &e.link,
                format!(
                    "link '{}' is fixed to the base (no joint moves it): not the end of a limb",
                    e.link
                ),
            ));
        }
        if out.iter().any(|o| o.link == link) {
            return Err(bad(i, &e.link, format!("link '{}' is given twice", e.link)));
        }
        let Some(spec) = &e.surface else {
            out.push(ee);
            continue;
        };
        let l = &model.links[link.idx()];
        let corners = match spec {
            SurfaceSpec::Corners(c) => c.clone(),
            SurfaceSpec::Word(w) if w == "auto" => {
                super::contact::auto_surface(&l.name, &l.collisions, &l.body_from_link)
                    .map_err(|why| bad(i, &e.link, why))?
            }
            SurfaceSpec::Word(w) => {
                return Err(bad(
                    i,
                    &e.link,
                    format!("surface: '{w}': give corners [[x, y, z], …] or auto"),
                ))
            }
        };
        let corners = &corners;
        if e.offset.is_some() {
            return Err(bad(
                i,
                &e.link,
                "give an offset (a point contact) or a surface, not both".into(),
            ));
        }
        check_surface(corners).map_err(|why| bad(i, &e.link, why))?;
        // One end effector per corner, consecutive, each a fixed point of the link.
        let first = EndEffectorId(out.len() as u32);
        for (index, c) in corners.iter().enumerate() {
            let mut corner = make(model, link, Some(Vec3::from(*c)), warnings);
            corner.surface = Some(SurfacePoint {
                first,
                index,
                count: corners.len(),
            });
            out.push(corner);
        }
    }
    Ok(out)
}
