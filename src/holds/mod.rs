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
//!     friction: 0.5                 # optional: μ ≥ 0 of its surface in the simulator
//!   - name: block
//!     box: {center: [0.2, 0, 0.1], size: [0.1, 0.1, 0.2], rpy: [0, 0, 0]}
//!   - name: boulder
//!     sphere: {center: [0, 1, 0], radius: 0.3}
//!   - name: rock
//!     mesh: {file: rock.stl, scale: [1, 1, 1], pose: [0, 0, 0, 0, 0, 0]}
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::math::Vec3;

mod yaml;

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

/// The smallest friction coefficient a hold may have: below it a cone is a line (usage
/// ratios overflow; no surface is that slick).
pub const MIN_FRICTION: f64 = 1e-6;
/// The largest friction coefficient a hold may have: a cone within 0.006° of a half-space
/// (give `cone:` edges for a hold that only pushes).
pub const MAX_FRICTION: f64 = 1e4;
/// The largest hold force limit (N), normal or adhesion: beyond it a limit is no limit.
pub const MAX_HOLD_FORCE: f64 = 1e12;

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
    /// Checks the numbers the force program relies on, by the rules the hold-set loader
    /// applies to a file (for holds built or edited in code): a finite position within
    /// [`MAX_LENGTH`](crate::math::MAX_LENGTH), a unit normal, μ finite and at least 1e-6, a
    /// normal-force limit finite and at least 1e-9 N, a finite non-negative adhesion, finite
    /// edges pointing out of the surface.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the hold and the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, why: String| {
            Err(Error::invalid(format!("hold '{}' {what}", self.id), why))
        };
        let p = &self.position;
        if !p.iter().all(|x| x.abs() <= crate::math::MAX_LENGTH) {
            return bad("position", format!("{p:?}: finite and within 1e6 m"));
        }
        let n = &self.normal;
        if !(n.iter().all(|x| x.is_finite()) && (n.norm() - 1.0).abs() < 1e-6) {
            return bad("normal", format!("{n:?}: a finite unit vector"));
        }
        if let Some(mu) = self.friction {
            if !(MIN_FRICTION..=MAX_FRICTION).contains(&mu) {
                return bad("friction", format!("μ = {mu}: from 1e-6 to 1e4"));
            }
        }
        if let Some(f) = self.max_normal_force {
            if !(1e-9..=MAX_HOLD_FORCE).contains(&f) {
                return bad("max_normal_force", format!("{f}: from 1e-9 to 1e12 N"));
            }
        }
        let pull = self.max_pull_force;
        if !(0.0..=MAX_HOLD_FORCE).contains(&pull) {
            return bad("max_pull_force", format!("{pull}: from 0 to 1e12 N"));
        }
        match &self.cone {
            ConeSpec::Edges(edges) => {
                for e in edges {
                    if !(e.iter().all(|x| x.is_finite()) && e.dot(n) > 0.0) {
                        return bad(
                            "cone",
                            format!("edge {e:?}: finite, pointing out of the surface"),
                        );
                    }
                }
            }
            _ if self.friction.is_none() => {
                return bad("friction", "missing (μ, or a cone of edges)".into())
            }
            _ => {}
        }
        Ok(())
    }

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
    /// tangential force, more than 1e-6 N; 0 with less: an unloaded contact); `None` for a
    /// hold without μ.
    pub fn friction_usage(&self, f: &Vec3) -> Option<f64> {
        self.friction_usage_above(f, 0.0)
    }
    /// [`friction_usage`](Self::friction_usage), also 0 for a whole force of at most
    /// `unloaded` N (a tolerance the caller knows, such as a solution's verification).
    pub fn friction_usage_above(&self, f: &Vec3, unloaded: f64) -> Option<f64> {
        let (fnrm, ft) = self.split(f);
        let ft = ft.norm();
        self.friction.map(|mu| {
            let den = mu * (fnrm + self.max_pull_force);
            // Less than a micronewton of tangential force is no load (solver round-off).
            if ft <= 1e-6 || f.norm() <= unloaded {
                0.0
            } else if den > 0.0 {
                ft / den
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
    /// Base pose (`world_from_base`), if given (in the file as `[x, y, z, roll, pitch, yaw]`
    /// or `[x, y, z, qx, qy, qz, qw]`).
    pub base: Option<crate::math::Iso3>,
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
    /// Holds, in file order (private: the name index follows them; read with
    /// [`holds`](Self::holds) and [`get`](Self::get), edit with [`hold_mut`](Self::hold_mut)).
    holds: Vec<Hold>,
    /// Named stances.
    pub stances: Vec<StanceSpec>,
    /// Obstacles for collision queries (the `environment:` section).
    pub environment: Vec<EnvItem>,
    /// Non-fatal findings (normalised normals, …).
    pub warnings: Vec<String>,
    index: HashMap<String, usize>,
}

/// An obstacle of the environment.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvItem {
    /// Name (reported in collisions).
    pub name: String,
    /// Its shape.
    pub shape: EnvShape,
    /// Coulomb friction coefficient of its surface (μ ≥ 0; default
    /// [`DEFAULT_OBSTACLE_FRICTION`]): what the simulator's end effectors slide on when they
    /// meet it.
    pub friction: f64,
}

/// The friction coefficient of an obstacle whose `friction:` is not given (a painted wall, a
/// plywood board: between wood on wood and rubber on rock).
pub const DEFAULT_OBSTACLE_FRICTION: f64 = 0.5;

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
        let text = crate::files::read_text(path, crate::files::MAX_YAML_BYTES, "hold set")?;
        Self::from_yaml(&text, path)
    }

    /// Parses a hold set; `file` names it in errors.
    ///
    /// # Errors
    /// As [`HoldSet::from_file`].
    pub fn from_yaml(text: &str, file: &Path) -> Result<HoldSet> {
        yaml::parse(text, file)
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

    /// Every hold, in file order (index `i` is `HoldId(i)`).
    pub fn holds(&self) -> &[Hold] {
        &self.holds
    }

    /// The hold `id`, to edit its geometry, friction or limits (a sweep, a disturbance).
    /// Its `id` is the key of the name index: keep it.
    pub fn hold_mut(&mut self, id: HoldId) -> &mut Hold {
        &mut self.holds[id.idx()]
    }

    /// Every hold, to edit (as [`hold_mut`](Self::hold_mut): keep the ids).
    pub fn holds_mut(&mut self) -> impl Iterator<Item = &mut Hold> {
        self.holds.iter_mut()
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
    fn regression_an_edge_outside_the_holds_own_friction_cone_is_refused() {
        // μ = 0.9 allows 42°; an edge 69° off the normal was accepted and the stance reported
        // feasible at 295 % friction usage.
        let e = parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 1]\n    friction: 0.9\n    cone: [[2.6, 0, 1], [-0.5, 0, 1]]\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("t.yaml:2:1")
                && e.contains("cone[0]")
                && e.contains("69.0°")
                && e.contains("42.0°"),
            "{e}"
        );
        // Edges inside it, or edges with no μ at all, are accepted.
        assert!(parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 1]\n    friction: 0.9\n    cone: [[0.5, 0, 1], [-0.5, 0, 1]]\n").is_ok());
        assert!(parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 1]\n    cone: [[2.6, 0, 1], [-0.5, 0, 1]]\n").is_ok());
    }

    #[test]
    fn holds_stances_and_obstacles_are_located_in_flow_style_and_quoted_too() {
        let text = "holds:\n  - {id: \"a\", position: [0, 0, 0], normal: [0, 0, 1], friction: 0.5}\n  - {id: 'b', position: [1, 0, 0], normal: [0, 0, 1], friction: 0.5}\n  - id: c\n    position: [2, 0, 0]\n    normal: [0, 0, 1]\n    friction: 0.5\n";
        let s = parse(text).unwrap();
        let lines: Vec<Option<usize>> = s.holds.iter().map(|h| h.line).collect();
        assert_eq!(lines, [Some(2), Some(3), Some(4)]);
    }

    #[test]
    fn scaled_normal_is_normalised_with_a_warning() {
        let s = parse("holds:\n  - id: a\n    position: [0, 0, 0]\n    normal: [0, 0, 2]\n    friction: 0.5\n").unwrap();
        assert_eq!(s.holds[0].normal, Vec3::z());
        assert_eq!(s.warnings.len(), 1);
    }
}
