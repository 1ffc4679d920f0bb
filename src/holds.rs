//! Hold sets from YAML: holds with their friction cones and limits, gravity, an external
//! wrench on the base, named stances, and (for collision) the environment.
//!
//! Schema (conventions.md, extended):
//! ```yaml
//! gravity: [0, 0, -9.81]            # optional
//! cone_edges: 4                     # optional: k of the default pyramid for every hold
//! external_wrench: [0, -19.6, 0, 0, 0, 0]   # optional: force and moment about the base
//!                                   # origin (world axes) applied to the base, e.g. a weight
//! holds:
//!   - id: h1
//!     position: [0.30, 0.10, 0.0]
//!     normal: [0, 0, 1]             # unit, from the hold into free space
//!     friction: 0.6                 # μ > 0
//!     cone_edges: 8                 # optional: k for this hold
//!     cone: exact                   # optional: `pyramid` (default), `exact`, or edge vectors
//!     max_normal_force: 150         # optional (N): the hold breaks above it
//!     max_pull_force: 5             # optional (N): adhesion, the cone's apex moves to −5·n
//! stances:
//!   - name: start
//!     base: [0, 0, 0.12, 0, 0, 0]
//!     contacts: {fl_finger: h1}
//!     joints: {fl_shoulder: 0.1}    # optional; missing limb joints are found by IK
//! environment:                      # obstacles for collision checks
//!   - name: wall
//!     half_space: {point: [0, 0, 0], normal: [1, 0, 0]}   # solid behind the plane
//!   - name: block
//!     box: {center: [0.2, 0, 0.1], size: [0.1, 0.1, 0.2], rpy: [0, 0, 0]}
//!   - name: boulder
//!     sphere: {center: [0, 1, 0], radius: 0.3}
//!   - name: rock
//!     mesh: {file: rock.stl, scale: [1, 1, 1], pose: [0, 0, 0, 0, 0, 0]}
//! ```

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::math::Vec3;

/// Index of a hold in [`HoldSet::holds`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct HoldId(pub u32);

impl HoldId {
    /// As a `usize` index.
    #[inline]
    pub fn idx(self) -> usize {
        self.0 as usize
    }
}

/// How a hold's friction cone is represented.
#[derive(Clone, Debug, PartialEq)]
pub enum ConeSpec {
    /// The inscribed k-edge pyramid `n + μ(cos θ_j t1 + sin θ_j t2)`, `θ_j = 2πj/k`.
    Pyramid {
        /// Number of edges (≥ 3).
        edges: usize,
    },
    /// The exact circular cone `‖f_t‖ ≤ μ·f_n` (second-order cone).
    Exact,
    /// An explicit polyhedral cone: nonnegative combinations of these edge vectors.
    Edges(Vec<Vec3>),
}

/// One hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Hold {
    /// Identifier used by stances.
    pub id: String,
    /// Contact point in world (m).
    pub position: Vec3,
    /// Unit normal, from the hold into free space (the direction the hold pushes).
    pub normal: Vec3,
    /// Coulomb friction coefficient μ (`None` only with explicit edges).
    pub friction: Option<f64>,
    /// Cone representation.
    pub cone: ConeSpec,
    /// Largest normal force the hold bears (N), if limited.
    pub max_normal_force: Option<f64>,
    /// Adhesion: largest pull-out force (N); the cone's apex is at `−max_pull_force·n`.
    pub max_pull_force: f64,
    /// 1-based line of the hold in its file, where known.
    pub line: Option<usize>,
}

impl Hold {
    /// The normal and tangential parts of a force `f` on the robot at this hold (world, N):
    /// `(f·n, f − (f·n)n)`.
    pub fn split(&self, f: &Vec3) -> (f64, Vec3) {
        let fnrm = f.dot(&self.normal);
        (fnrm, f - self.normal * fnrm)
    }
    /// The friction coefficient a force `f` needs here, `‖f_t‖ / (f_n + adhesion)`; `None`
    /// when the (adhesion-shifted) normal force is not positive.
    pub fn needed_friction(&self, f: &Vec3) -> Option<f64> {
        let (fnrm, ft) = self.split(f);
        let den = fnrm + self.max_pull_force;
        (den > 1e-9).then(|| ft.norm() / den)
    }
    /// Friction usage of a force `f` at this hold, `‖f_t‖ / (μ·(f_n + adhesion))`: 0 on the
    /// cone axis, 1 on the circular cone, above 1 outside it (∞ with no normal force but some
    /// tangential force); `None` for a hold without μ.
    pub fn friction_usage(&self, f: &Vec3) -> Option<f64> {
        let (fnrm, ft) = self.split(f);
        let ft = ft.norm();
        self.friction.map(|mu| {
            let den = mu * (fnrm + self.max_pull_force);
            if den > 0.0 {
                ft / den
            } else if ft < 1e-12 {
                0.0
            } else {
                f64::INFINITY
            }
        })
    }
}

/// A stance as written in a hold set: contacts, base pose and some joints.
#[derive(Clone, Debug, PartialEq)]
pub struct StanceSpec {
    /// Name.
    pub name: String,
    /// Base pose `[x, y, z, roll, pitch, yaw]`, if given.
    pub base: Option<[f64; 6]>,
    /// End-effector link → hold id.
    pub contacts: Vec<(String, String)>,
    /// Given joint angles (others: IK for contact limbs, 0 for the rest).
    pub joints: Vec<(String, f64)>,
}

/// A hold set: holds, gravity, external base wrench, named stances, environment.
#[derive(Clone, Debug)]
pub struct HoldSet {
    /// The file it came from.
    pub file: PathBuf,
    /// Gravity acceleration (m/s², world).
    pub gravity: Vec3,
    /// External wrench on the base `[fx, fy, fz, mx, my, mz]` (N, N·m about the base origin,
    /// world axes).
    pub external_wrench: [f64; 6],
    /// Holds, in file order.
    pub holds: Vec<Hold>,
    /// Named stances.
    pub stances: Vec<StanceSpec>,
    /// Obstacles for collision queries (the `environment:` section).
    pub environment: Vec<EnvItem>,
    /// Non-fatal findings (normalised normals, …).
    pub warnings: Vec<String>,
    index: HashMap<String, usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    #[serde(default)]
    gravity: Option<[f64; 3]>,
    #[serde(default)]
    cone_edges: Option<usize>,
    #[serde(default)]
    external_wrench: Option<[f64; 6]>,
    #[serde(default)]
    holds: Vec<RawHold>,
    #[serde(default)]
    stances: Vec<RawStance>,
    #[serde(default)]
    environment: Vec<RawEnv>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnv {
    name: String,
    #[serde(default)]
    half_space: Option<RawHalfSpace>,
    #[serde(default, rename = "box")]
    cuboid: Option<RawBox>,
    #[serde(default)]
    sphere: Option<RawSphere>,
    #[serde(default)]
    mesh: Option<RawMesh>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHalfSpace {
    point: [f64; 3],
    normal: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBox {
    center: [f64; 3],
    size: [f64; 3],
    #[serde(default)]
    rpy: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    center: [f64; 3],
    radius: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    file: String,
    #[serde(default)]
    scale: Option<[f64; 3]>,
    #[serde(default)]
    pose: Option<[f64; 6]>,
}

/// An obstacle of the environment.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvItem {
    /// Name (reported in collisions).
    pub name: String,
    /// Its shape.
    pub shape: EnvShape,
}

/// Shape of an obstacle (world frame).
#[derive(Clone, Debug, PartialEq)]
pub enum EnvShape {
    /// Solid on the side opposite to `normal` of the plane through `point` (a wall, the
    /// ground).
    HalfSpace {
        /// A point of the plane (m).
        point: Vec3,
        /// Unit normal into free space.
        normal: Vec3,
    },
    /// A box.
    Box {
        /// Centre (m).
        center: Vec3,
        /// Full side lengths (m).
        size: Vec3,
        /// Orientation `[roll, pitch, yaw]` (rad).
        rpy: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Centre (m).
        center: Vec3,
        /// Radius (m).
        radius: f64,
    },
    /// A mesh file (its convex hull), relative paths from the hold set's folder.
    Mesh {
        /// The file.
        file: PathBuf,
        /// Scale per axis.
        scale: Vec3,
        /// Pose `[x, y, z, roll, pitch, yaw]`.
        pose: [f64; 6],
    },
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawCone {
    Kind(String),
    Edges(Vec<[f64; 3]>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHold {
    id: String,
    position: [f64; 3],
    normal: [f64; 3],
    #[serde(default)]
    friction: Option<f64>,
    #[serde(default)]
    cone_edges: Option<usize>,
    #[serde(default)]
    cone: Option<RawCone>,
    #[serde(default)]
    max_normal_force: Option<f64>,
    #[serde(default)]
    max_pull_force: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStance {
    name: String,
    #[serde(default)]
    base: Option<[f64; 6]>,
    contacts: BTreeMap<String, String>,
    #[serde(default)]
    joints: BTreeMap<String, f64>,
}

/// 1-based line of the first line containing `needle`.
fn find_line(text: &str, needle: &str) -> Option<usize> {
    find_line_after(text, needle, 0)
}

/// 1-based line of the first line after line `after` (1-based; 0 = from the top) that
/// contains `needle` as a YAML value (the needle followed by the end of the line, a space
/// or a comment).
fn find_line_after(text: &str, needle: &str, after: usize) -> Option<usize> {
    text.lines().enumerate().skip(after).find_map(|(i, l)| {
        let at = l.find(needle)?;
        let rest = l[at + needle.len()..].trim_start();
        (rest.is_empty() || rest.starts_with('#')).then_some(i + 1)
    })
}

impl HoldSet {
    /// A copy with every friction coefficient multiplied by `factor` (a controller's
    /// friction margin, a scenario's friction scale).
    pub fn with_friction_scaled(&self, factor: f64) -> HoldSet {
        let mut h = self.clone();
        for hold in &mut h.holds {
            hold.friction = hold.friction.map(|m| m * factor);
        }
        h
    }

    /// Reads a hold set file.
    ///
    /// ```
    /// let set = climb::HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    /// assert!(set.hold("fl_jug").is_ok());
    /// ```
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::Yaml`] naming the file, line, column and field for malformed
    /// YAML, duplicate ids, zero or non-finite normals, μ ≤ 0 or NaN, bad cones or limits.
    pub fn from_file(path: impl AsRef<Path>) -> Result<HoldSet> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_yaml(&text, path)
    }

    /// Parses a hold set; `file` names it in errors.
    ///
    /// # Errors
    /// As [`HoldSet::from_file`].
    pub fn from_yaml(text: &str, file: &Path) -> Result<HoldSet> {
        let raw: RawSet = serde_yaml::from_str(text).map_err(|e| Error::Yaml {
            file: file.to_path_buf(),
            location: e.location().map(|l| (l.line(), l.column())),
            message: e.to_string(),
        })?;
        let err = |line: Option<usize>, message: String| Error::Yaml {
            file: file.to_path_buf(),
            location: line.map(|l| (l, 1)),
            message,
        };
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let gravity = raw.gravity.unwrap_or([0.0, 0.0, -9.81]);
        if !finite(&gravity) {
            return Err(err(
                find_line(text, "gravity"),
                format!("gravity: {gravity:?} is not finite"),
            ));
        }
        let external_wrench = raw.external_wrench.unwrap_or([0.0; 6]);
        if !finite(&external_wrench) {
            return Err(err(
                find_line(text, "external_wrench"),
                format!("external_wrench: {external_wrench:?} is not finite"),
            ));
        }
        let default_k = raw.cone_edges.unwrap_or(4);
        let mut warnings = Vec::new();
        let mut holds = Vec::new();
        let mut index = HashMap::new();
        let mut cursor = 0;
        for (i, h) in raw.holds.into_iter().enumerate() {
            let line = find_line_after(text, &format!("id: {}", h.id), cursor);
            cursor = line.unwrap_or(cursor);
            let at = |field: &str| format!("holds[{i}] (id '{}').{field}", h.id);
            if index.insert(h.id.clone(), i).is_some() {
                return Err(err(
                    line,
                    format!("{}: duplicate hold id '{}'", at("id"), h.id),
                ));
            }
            if !finite(&h.position) {
                return Err(err(
                    line,
                    format!("{}: {:?} is not finite", at("position"), h.position),
                ));
            }
            let n = Vec3::from(h.normal);
            let len = n.norm();
            if !len.is_finite() || len < 1e-9 {
                return Err(err(
                    line,
                    format!("{}: {:?} is zero or not finite", at("normal"), h.normal),
                ));
            }
            if (len - 1.0).abs() > 1e-6 {
                warnings.push(format!(
                    "{}: {:?} has length {len:.6}; normalised",
                    at("normal"),
                    h.normal
                ));
            }
            let normal = n / len;
            if let Some(mu) = h.friction {
                if !(mu.is_finite() && mu > 0.0) {
                    return Err(err(
                        line,
                        format!("{}: μ = {mu} must be a finite number > 0", at("friction")),
                    ));
                }
            }
            let k = h.cone_edges.unwrap_or(default_k);
            let cone = match h.cone {
                None => ConeSpec::Pyramid { edges: k },
                Some(RawCone::Kind(s)) if s == "pyramid" => ConeSpec::Pyramid { edges: k },
                Some(RawCone::Kind(s)) if s == "exact" => ConeSpec::Exact,
                Some(RawCone::Kind(s)) => {
                    return Err(err(
                        line,
                        format!(
                            "{}: '{s}' is not `pyramid`, `exact` or a list of edge vectors",
                            at("cone")
                        ),
                    ))
                }
                Some(RawCone::Edges(e)) => {
                    if e.is_empty() {
                        return Err(err(line, format!("{}: no edge vectors", at("cone"))));
                    }
                    let mut edges = Vec::new();
                    for (j, v) in e.iter().enumerate() {
                        let v = Vec3::from(*v);
                        if !finite(v.as_slice()) || v.norm() < 1e-12 {
                            return Err(err(
                                line,
                                format!("{}[{j}]: {v:?} is zero or not finite", at("cone")),
                            ));
                        }
                        if v.dot(&normal) <= 0.0 {
                            return Err(err(
                                line,
                                format!("{}[{j}]: edge [{}, {}, {}] does not point into free space (edge·normal ≤ 0)", at("cone"), v.x, v.y, v.z),
                            ));
                        }
                        edges.push(v);
                    }
                    ConeSpec::Edges(edges)
                }
            };
            if let ConeSpec::Pyramid { edges } = cone {
                if !(3..=64).contains(&edges) {
                    return Err(err(
                        line,
                        format!("{}: {edges} edges (use 3 to 64)", at("cone_edges")),
                    ));
                }
            }
            if !matches!(cone, ConeSpec::Edges(_)) && h.friction.is_none() {
                return Err(err(
                    line,
                    format!(
                        "{}: missing (μ, or give `cone` as edge vectors)",
                        at("friction")
                    ),
                ));
            }
            if let Some(f) = h.max_normal_force {
                if !(f.is_finite() && f > 0.0) {
                    return Err(err(
                        line,
                        format!(
                            "{}: {f} must be a finite number > 0",
                            at("max_normal_force")
                        ),
                    ));
                }
            }
            let pull = h.max_pull_force.unwrap_or(0.0);
            if !(pull.is_finite() && pull >= 0.0) {
                return Err(err(
                    line,
                    format!(
                        "{}: {pull} must be a finite number ≥ 0",
                        at("max_pull_force")
                    ),
                ));
            }
            holds.push(Hold {
                id: h.id,
                position: Vec3::from(h.position),
                normal,
                friction: h.friction,
                cone,
                max_normal_force: h.max_normal_force,
                max_pull_force: pull,
                line,
            });
        }
        let mut stances = Vec::new();
        let mut cursor = 0;
        for (i, s) in raw.stances.into_iter().enumerate() {
            let line = find_line_after(text, &format!("name: {}", s.name), cursor);
            cursor = line.unwrap_or(cursor);
            if stances.iter().any(|x: &StanceSpec| x.name == s.name) {
                return Err(err(
                    line,
                    format!("stances[{i}].name: duplicate stance '{}'", s.name),
                ));
            }
            if let Some(b) = &s.base {
                if !finite(b) {
                    return Err(err(
                        line,
                        format!("stances[{i}] ('{}').base: {b:?} is not finite", s.name),
                    ));
                }
            }
            for (j, v) in &s.joints {
                if !v.is_finite() {
                    return Err(err(
                        line,
                        format!("stances[{i}] ('{}').joints.{j}: {v} is not finite", s.name),
                    ));
                }
            }
            for (ee, h) in &s.contacts {
                if !index.contains_key(h) {
                    return Err(err(
                        line,
                        format!(
                            "stances[{i}] ('{}').contacts.{ee}: unknown hold '{h}'",
                            s.name
                        ),
                    ));
                }
            }
            stances.push(StanceSpec {
                name: s.name,
                base: s.base,
                contacts: s.contacts.into_iter().collect(),
                joints: s.joints.into_iter().collect(),
            });
        }
        let mut environment = Vec::new();
        let mut cursor = 0;
        for (i, e) in raw.environment.into_iter().enumerate() {
            let line = find_line_after(text, &format!("name: {}", e.name), cursor);
            cursor = line.unwrap_or(cursor);
            let at = |f: &str| format!("environment[{i}] ('{}').{f}", e.name);
            let given = [
                e.half_space.is_some(),
                e.cuboid.is_some(),
                e.sphere.is_some(),
                e.mesh.is_some(),
            ]
            .iter()
            .filter(|x| **x)
            .count();
            if given != 1 {
                return Err(err(
                    line,
                    format!(
                        "{}: give exactly one of half_space, box, sphere, mesh",
                        at("shape")
                    ),
                ));
            }
            let shape = if let Some(h) = e.half_space {
                let n = Vec3::from(h.normal);
                if !finite(&h.point) || !n.norm().is_finite() || n.norm() < 1e-9 {
                    return Err(err(
                        line,
                        format!(
                            "{}: point {:?} normal {:?} (finite, nonzero normal)",
                            at("half_space"),
                            h.point,
                            h.normal
                        ),
                    ));
                }
                EnvShape::HalfSpace {
                    point: Vec3::from(h.point),
                    normal: n.normalize(),
                }
            } else if let Some(b) = e.cuboid {
                let rpy = b.rpy.unwrap_or([0.0; 3]);
                if !finite(&b.center)
                    || !finite(&rpy)
                    || b.size.iter().any(|v| !(v.is_finite() && *v > 0.0))
                {
                    return Err(err(
                        line,
                        format!(
                            "{}: center {:?} size {:?} rpy {rpy:?} (sizes > 0)",
                            at("box"),
                            b.center,
                            b.size
                        ),
                    ));
                }
                EnvShape::Box {
                    center: Vec3::from(b.center),
                    size: Vec3::from(b.size),
                    rpy,
                }
            } else if let Some(sp) = e.sphere {
                if !(finite(&sp.center) && sp.radius.is_finite() && sp.radius > 0.0) {
                    return Err(err(
                        line,
                        format!(
                            "{}: center {:?} radius {} (radius > 0)",
                            at("sphere"),
                            sp.center,
                            sp.radius
                        ),
                    ));
                }
                EnvShape::Sphere {
                    center: Vec3::from(sp.center),
                    radius: sp.radius,
                }
            } else {
                let m = e.mesh.expect("one shape given");
                let scale = m.scale.unwrap_or([1.0; 3]);
                let pose = m.pose.unwrap_or([0.0; 6]);
                if !finite(&scale) || scale.contains(&0.0) || !finite(&pose) {
                    return Err(err(
                        line,
                        format!("{}: scale {scale:?} pose {pose:?}", at("mesh")),
                    ));
                }
                let dir = file.parent().unwrap_or(Path::new("."));
                EnvShape::Mesh {
                    file: dir.join(&m.file),
                    scale: Vec3::from(scale),
                    pose,
                }
            };
            if environment.iter().any(|x: &EnvItem| x.name == e.name) {
                return Err(err(
                    line,
                    format!("{}: duplicate environment name '{}'", at("name"), e.name),
                ));
            }
            environment.push(EnvItem {
                name: e.name,
                shape,
            });
        }
        Ok(HoldSet {
            file: file.to_path_buf(),
            gravity: Vec3::from(gravity),
            external_wrench,
            holds,
            stances,
            environment,
            warnings,
            index,
        })
    }

    /// The index of hold `id`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when there is no such hold.
    pub fn hold(&self, id: &str) -> Result<HoldId> {
        self.index
            .get(id)
            .map(|&i| HoldId(i as u32))
            .ok_or_else(|| Error::UnknownName {
                kind: "hold",
                name: id.to_string(),
                known: crate::model::list_names(self.holds.iter().map(|h| h.id.as_str())),
            })
    }

    /// The hold `id`.
    pub fn get(&self, id: HoldId) -> &Hold {
        &self.holds[id.idx()]
    }

    /// The stance named `name`.
    ///
    /// # Errors
    /// [`Error::UnknownName`] when there is no such stance.
    pub fn stance(&self, name: &str) -> Result<&StanceSpec> {
        self.stances
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| Error::UnknownName {
                kind: "stance",
                name: name.to_string(),
                known: crate::model::list_names(self.stances.iter().map(|s| s.name.as_str())),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<HoldSet> {
        HoldSet::from_yaml(s, Path::new("t.yaml"))
    }

    #[test]
    fn bad_holds_are_named_with_their_line() {
        let e = parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 0]\n    friction: 0.5\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.yaml:2:1") && e.contains("normal"), "{e}");
        let e = parse(
            "holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 1]\n    friction: -1\n",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("friction") && e.contains("-1"), "{e}");
        let e = parse("holds:\n  - id: a\n    position: [0, 0]\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.yaml:3:"), "{e}");
    }

    #[test]
    fn scaled_normal_is_normalised_with_a_warning() {
        let s = parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 2]\n    friction: 0.5\n").unwrap();
        assert_eq!(s.holds[0].normal, Vec3::z());
        assert_eq!(s.warnings.len(), 1);
    }
}
