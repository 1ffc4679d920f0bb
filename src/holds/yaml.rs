//! The YAML side of hold sets: the raw schema (serde, unknown fields refused), then each
//! hold, stance and obstacle checked and converted with errors that name the file, line and
//! key path.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

use serde::Deserialize;

use super::{ConeSpec, EnvItem, EnvShape, Hold, HoldSet, StanceSpec, DEFAULT_OBSTACLE_FRICTION};
use crate::error::{Error, Result};
use crate::files::{key_patterns, values_after};
use crate::math::Vec3;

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
    #[serde(default)]
    friction: Option<f64>,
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
    base: Option<Vec<f64>>,
    #[serde(deserialize_with = "crate::files::unique_keys")]
    contacts: BTreeMap<String, String>,
    #[serde(default, deserialize_with = "crate::files::unique_keys")]
    joints: BTreeMap<String, f64>,
}

/// 1-based line of the first line containing `needle`.
fn find_line(text: &str, needle: &str) -> Option<usize> {
    text.lines().position(|l| l.contains(needle)).map(|i| i + 1)
}

/// The lines on which `key: value` is written, by value (quotes stripped), in file order:
/// one pass over the text, so that locating every hold, stance and obstacle stays linear in
/// the file's length.
fn key_lines(text: &str, key: &str) -> HashMap<String, Vec<usize>> {
    let mut map: HashMap<String, Vec<usize>> = HashMap::new();
    let pats = key_patterns(key);
    for (i, l) in text.lines().enumerate() {
        if !l.contains(key) {
            continue;
        }
        for (_, value) in values_after(l, &pats) {
            let lines = map.entry(value).or_default();
            if lines.last() != Some(&(i + 1)) {
                lines.push(i + 1);
            }
        }
    }
    map
}

/// Locates the entries of one section (`holds:`, `stances:`, `environment:`) in file order:
/// each entry at the first line after the previous entry's on which its key (`id`, `name`)
/// has its value; where that cannot be found (a value written in a way the locator does not
/// read), at the section's own line.
struct Locator<'a> {
    lines: &'a HashMap<String, Vec<usize>>,
    cursor: usize,
    section: Option<usize>,
}

impl<'a> Locator<'a> {
    fn new(text: &str, section: &str, lines: &'a HashMap<String, Vec<usize>>) -> Self {
        let pats = key_patterns(section);
        let section = text
            .lines()
            .position(|l| l.contains(section) && !values_after(l, &pats).is_empty())
            .map(|i| i + 1);
        Locator {
            lines,
            cursor: 0,
            section,
        }
    }
    /// The line of the next entry, whose key has `value`.
    fn next(&mut self, value: &str) -> Option<usize> {
        let own = self
            .lines
            .get(value)
            .and_then(|v| v.get(v.partition_point(|&l| l <= self.cursor)).copied());
        self.cursor = own.unwrap_or(self.cursor);
        own.or(self.section)
    }
}

/// An error of `file` at `line`.
fn yaml_error(file: &Path, line: Option<usize>, message: String) -> Error {
    Error::Yaml {
        file: file.to_path_buf(),
        location: line.map(|l| (l, 1)),
        message,
    }
}

/// When the cone spanned by `edges` (each with edge·normal > 0) does not contain `normal`:
/// the widest angular gap between the edges seen along the normal (more than π). The edges are
/// projected onto the plane `normal·x = 1`; the normal is inside their cone exactly when the
/// origin is inside the projections' convex hull, that is when no gap exceeds π.
fn normal_outside(edges: &[Vec3], normal: &Vec3) -> Option<f64> {
    let [t1, t2] = crate::math::tangent_basis(normal);
    let mut angles = Vec::with_capacity(edges.len());
    for e in edges {
        let n = e.dot(normal);
        let (x, y) = (e.dot(&t1) / n, e.dot(&t2) / n);
        if x.hypot(y) < 1e-12 {
            return None; // An edge along the normal.
        }
        angles.push(y.atan2(x));
    }
    angles.sort_by(f64::total_cmp);
    let wrap = angles.first()? + std::f64::consts::TAU - angles.last()?;
    let gap = angles.windows(2).map(|w| w[1] - w[0]).fold(wrap, f64::max);
    (gap > std::f64::consts::PI + 1e-9).then_some(gap)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Finite and within [`MAX_LENGTH`](crate::math::MAX_LENGTH) of zero (sizes and positions of
/// obstacles).
fn bounded(v: &[f64]) -> bool {
    v.iter().all(|x| x.abs() <= crate::math::MAX_LENGTH)
}

/// Parses and checks a hold set; `file` names it in errors.
pub(super) fn parse(text: &str, file: &Path) -> Result<HoldSet> {
    let raw: RawSet = crate::files::parse_yaml(text, file)?;
    let err = |line: Option<usize>, message: String| yaml_error(file, line, message);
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
    let (ids, names) = (key_lines(text, "id"), key_lines(text, "name"));
    let mut warnings = Vec::new();
    let mut holds = Vec::new();
    let mut index = HashMap::new();
    let mut locate = Locator::new(text, "holds", &ids);
    for (i, h) in raw.holds.into_iter().enumerate() {
        let line = locate.next(&h.id);
        let id = h.id.clone();
        let at = |field: &str| format!("holds[{i}] (id '{id}').{field}");
        if index.insert(h.id.clone(), i).is_some() {
            return Err(err(
                line,
                format!("{}: duplicate hold id '{}'", at("id"), h.id),
            ));
        }
        holds.push(hold(file, &at, line, h, default_k, &mut warnings)?);
    }
    let mut stances = Vec::new();
    let mut stance_names = HashSet::new();
    let mut locate = Locator::new(text, "stances", &names);
    for (i, s) in raw.stances.into_iter().enumerate() {
        let line = locate.next(&s.name);
        if !stance_names.insert(s.name.clone()) {
            return Err(err(
                line,
                format!("stances[{i}].name: duplicate stance '{}'", s.name),
            ));
        }
        stances.push(stance(file, i, line, s, &index)?);
    }
    let mut environment = Vec::new();
    let mut env_names = HashSet::new();
    let mut locate = Locator::new(text, "environment", &names);
    for (i, e) in raw.environment.into_iter().enumerate() {
        let line = locate.next(&e.name);
        let at = |f: &str| format!("environment[{i}] ('{}').{f}", e.name);
        let shape = obstacle(file, &at, line, &e)?;
        if !env_names.insert(e.name.clone()) {
            return Err(err(
                line,
                format!("{}: duplicate environment name '{}'", at("name"), e.name),
            ));
        }
        let friction = match e.friction {
            None => DEFAULT_OBSTACLE_FRICTION,
            Some(mu) if (0.0..=super::MAX_FRICTION).contains(&mu) => mu,
            Some(mu) => {
                return Err(err(
                    line,
                    format!("{}: μ = {mu}: from 0 to 1e4", at("friction")),
                ))
            }
        };
        environment.push(EnvItem {
            name: e.name,
            shape,
            friction,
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

/// One hold, checked: finite position, nonzero normal (normalised with a warning), μ > 0,
/// a valid cone, positive limits. `at` names a field of it.
fn hold(
    file: &Path,
    at: &dyn Fn(&str) -> String,
    line: Option<usize>,
    h: RawHold,
    default_k: usize,
    warnings: &mut Vec<String>,
) -> Result<Hold> {
    let err = |line: Option<usize>, message: String| yaml_error(file, line, message);
    if !bounded(&h.position) {
        return Err(err(
            line,
            format!(
                "{}: {:?} is not finite or is farther than 1e6 m out",
                at("position"),
                h.position
            ),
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
        // Below 1e-6 a cone is a line: usage ratios overflow and no surface is that slick.
        if !(super::MIN_FRICTION..=super::MAX_FRICTION).contains(&mu) {
            return Err(err(
                line,
                format!(
                    "{}: μ = {} must be a finite number > 0 (from 1e-6 to 1e4)",
                    at("friction"),
                    crate::math::show(mu)
                ),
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
                if let Some(mu) = h.friction {
                    // An edge outside the hold's own friction cone contradicts its μ: the
                    // check would accept forces the μ forbids (and report usage above 1).
                    let vn = v.dot(&normal);
                    let vt = (v - normal * vn).norm();
                    if vt > mu * vn * (1.0 + 1e-9) + 1e-12 {
                        return Err(err(
                            line,
                            format!(
                                "{}[{j}]: edge [{}, {}, {}] is {:.1}° from the normal, outside the hold's own friction cone (μ = {mu}: {:.1}°); give the edges without `friction`, or a μ that contains them",
                                at("cone"),
                                v.x,
                                v.y,
                                v.z,
                                vt.atan2(vn).to_degrees(),
                                mu.atan().to_degrees()
                            ),
                        ));
                    }
                }
                edges.push(v);
            }
            if let Some(gap) = normal_outside(&edges, &normal) {
                return Err(err(
                    line,
                    format!(
                        "{}: the edges do not surround the normal (they leave a {:.1}° gap \
                         around it, more than 180°), so the cone they span excludes a push \
                         along the normal; add an edge on the open side or correct the normal",
                        at("cone"),
                        gap.to_degrees()
                    ),
                ));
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
        if !(1e-9..=super::MAX_HOLD_FORCE).contains(&f) {
            return Err(err(
                line,
                format!(
                    "{}: {} must be a finite number > 0 (from 1e-9 to 1e12 N; leave it out for no limit)",
                    at("max_normal_force"),
                    crate::math::show(f)
                ),
            ));
        }
    }
    let pull = h.max_pull_force.unwrap_or(0.0);
    if !(0.0..=super::MAX_HOLD_FORCE).contains(&pull) {
        return Err(err(
            line,
            format!(
                "{}: {} must be a finite number ≥ 0 (at most 1e12 N)",
                at("max_pull_force"),
                crate::math::show(pull)
            ),
        ));
    }
    Ok(Hold {
        id: h.id,
        position: Vec3::from(h.position),
        normal,
        friction: h.friction,
        cone,
        max_normal_force: h.max_normal_force,
        max_pull_force: pull,
        line,
    })
}

/// One stance, checked: finite base and joints, known holds.
fn stance(
    file: &Path,
    i: usize,
    line: Option<usize>,
    s: RawStance,
    index: &HashMap<String, usize>,
) -> Result<StanceSpec> {
    let err = |line: Option<usize>, message: String| yaml_error(file, line, message);
    let base = match &s.base {
        Some(b) => Some(
            crate::math::iso_from_numbers("base", b)
                .map_err(|e| err(line, format!("stances[{i}] ('{}').{e}", s.name)))?,
        ),
        None => None,
    };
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
    Ok(StanceSpec {
        name: s.name,
        base,
        contacts: s.contacts.into_iter().collect(),
        joints: s.joints.into_iter().collect(),
    })
}

/// The shape of one obstacle: exactly one of half_space, box, sphere, mesh, with finite,
/// positive sizes; mesh paths relative to the hold set's folder.
fn obstacle(
    file: &Path,
    at: &dyn Fn(&str) -> String,
    line: Option<usize>,
    e: &RawEnv,
) -> Result<EnvShape> {
    let err = |line: Option<usize>, message: String| yaml_error(file, line, message);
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
    let shape = if let Some(h) = &e.half_space {
        let n = Vec3::from(h.normal);
        if !bounded(&h.point) || !n.norm().is_finite() || n.norm() < 1e-9 {
            return Err(err(
                line,
                format!(
                    "{}: point {:?} normal {:?} (finite, nonzero normal, point within 1e6 m)",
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
    } else if let Some(b) = &e.cuboid {
        let rpy = b.rpy.unwrap_or([0.0; 3]);
        if !bounded(&b.center)
            || !finite(&rpy)
            || !bounded(&b.size)
            || b.size.iter().any(|v| *v <= 0.0)
        {
            return Err(err(
                line,
                format!(
                    "{}: center {:?} size {:?} rpy {rpy:?} (finite; sizes > 0; at most 1e6 m)",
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
    } else if let Some(sp) = &e.sphere {
        if !(bounded(&sp.center) && bounded(&[sp.radius]) && sp.radius > 0.0) {
            return Err(err(
                line,
                format!(
                    "{}: center {:?} radius {} (finite; radius > 0; at most 1e6 m)",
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
        let m = e.mesh.as_ref().expect("one shape given");
        let scale = m.scale.unwrap_or([1.0; 3]);
        let pose = m.pose.unwrap_or([0.0; 6]);
        if !bounded(&scale) || scale.contains(&0.0) || !bounded(&pose) {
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
    Ok(shape)
}
