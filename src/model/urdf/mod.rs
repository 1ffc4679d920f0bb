//! URDF → [`Model`]: the only user of urdf-rs (its types; `read` is the reader, with located
//! errors). Validates the document, picks the base, walks
//! the tree from the base link (re-rooting it when the sidecar names another base link),
//! folds fixed joints into their parent body, resolves mimics and collision meshes. One file
//! per phase: `topology` (the URDF's tree, checked; the base), `tree` (the model's bodies,
//! joints and links; limits), `inertia`, `geometry` (collision shapes), `coordinates`
//! (independent joints and mimics).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::limbs::{self, Sidecar};
use super::paths::ResourcePaths;
use super::types::*;
use crate::error::{Error, Result, UrdfError};
use crate::math::{rot_from_rpy, Iso3};

mod coordinates;
mod geometry;
mod inertia;
mod read;
mod topology;
mod tree;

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
    /// assert_eq!(model.end_effectors().len(), 4);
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
        let text = crate::files::read_bounded(path, crate::files::MAX_URDF_BYTES, "URDF")?;
        let urdf_err = |kind| Error::Urdf {
            file: path.to_path_buf(),
            line: None,
            kind,
        };
        let name = path.to_string_lossy();
        if name.ends_with(".xacro") {
            return Err(urdf_err(UrdfError::Xacro));
        }
        let text = String::from_utf8(text).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let line = 1 + e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
            Error::Urdf {
                file: path.to_path_buf(),
                line: Some(line),
                kind: UrdfError::Xml(format!("not UTF-8 text: {}", e.utf8_error())),
            }
        })?;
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

pub(super) struct Ctx<'a> {
    file: &'a Path,
    scan: read::Scan,
}

impl Ctx<'_> {
    pub(super) fn err(&self, kind: UrdfError, line: Option<usize>) -> Error {
        Error::Urdf {
            file: self.file.to_path_buf(),
            line,
            kind,
        }
    }
    pub(super) fn link_line(&self, name: &str) -> Option<usize> {
        self.scan.links.get(name).map(|i| i.line)
    }
    pub(super) fn joint_line(&self, name: &str) -> Option<usize> {
        self.scan.joints.get(name).map(|i| i.line)
    }
}

pub(super) fn iso_of(p: &urdf_rs::Pose) -> Iso3 {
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
    let (robot, scan) = read::read(text).map_err(|(kind, line)| Error::Urdf {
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
    if robot.links.is_empty() {
        return Err(ctx.err(UrdfError::NoLinks, Some(ctx.scan.robot_line)));
    }
    let mut warnings = Vec::new();

    let topo = topology::topology(&ctx, &robot)?;
    topology::check_joints(&ctx, &robot)?;
    let bc = topology::choose_base(&ctx, &robot, &topo, sidecar)?;
    let mut tree = tree::walk(&ctx, &robot, &topo, &bc, &mut warnings)?;
    // The world link of a planar/floating root joint is not part of the model tree.
    let world_link: Option<usize> = bc.root_joint.map(|j| topo.jparent[j]);
    inertia::inertials(&ctx, &robot, &mut tree, world_link, &mut warnings)?;
    geometry::collision_geometry(&ctx, &robot, &mut tree, dir, opts, &mut warnings);
    let (coordinates, joint_index) = coordinates::coordinates(&ctx, &robot, &mut tree)?;
    let tree::Tree {
        bodies,
        joints,
        links,
        fixed_joints,
        ..
    } = tree;
    let topology::BaseChoice {
        base,
        default_base_pose,
        ..
    } = bc;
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
        coordinate_tree: std::sync::OnceLock::new(),
    };
    if let Some(s) = sidecar {
        s.apply_limits(&mut model)?;
    }
    let mut warnings = Vec::new();
    model.end_effectors = limbs::end_effectors(&model, sidecar, &mut warnings)?;
    model.warnings.extend(warnings);
    if model.end_effectors.is_empty() {
        model
            .warnings
            .push("no end effectors found (no leaf link is moved by a joint of its own)".into());
    }
    Ok(model)
}
