//! The library's error type. Every variant names what was wrong (file, element, value) so a
//! user can fix the input without reading code; the CLI adds nothing but the exit code.

use std::path::PathBuf;

/// Result alias used across climb.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong while loading a robot or evaluating it on user input.
///
/// An infeasible stance is not an error (it is a result); these are bad inputs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A URDF file is malformed or describes an invalid robot.
    #[error("{}{}: {kind}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Urdf {
        /// The URDF file (`<string>` when parsed from memory).
        file: PathBuf,
        /// 1-based line of the offending element, where known.
        line: Option<usize>,
        /// What is wrong.
        kind: UrdfError,
    },
    /// A YAML file (robot sidecar, hold set, scenario) is malformed.
    #[error("{}{}: {message}", file.display(), location.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
    Yaml {
        /// The file.
        file: PathBuf,
        /// 1-based line and column, where known.
        location: Option<(usize, usize)>,
        /// What is wrong, naming the field.
        message: String,
    },
    /// A name given by the user does not exist in the model.
    #[error("unknown {kind} '{name}'{}", if known.is_empty() { String::new() } else { format!(" (known: {known})") })]
    UnknownName {
        /// `joint`, `link`, `end effector`, `hold`, …
        kind: &'static str,
        /// The name given.
        name: String,
        /// Some valid names, comma separated (may be empty).
        known: String,
    },
    /// An end effector cannot reach its hold within the joint limits.
    #[error("stance '{stance}': end effector '{end_effector}' cannot reach hold '{hold}': {distance:.4} m short (best inverse-kinematics solution within the joint limits)")]
    Unreachable {
        /// The stance.
        stance: String,
        /// The end-effector link.
        end_effector: String,
        /// The hold.
        hold: String,
        /// Distance left between contact point and hold (m).
        distance: f64,
    },
    /// A numeric input is malformed, non-finite or of the wrong size.
    #[error("invalid {what}: {value}")]
    InvalidInput {
        /// Which input (e.g. `--q`, `base pose`, `q vector length`).
        what: String,
        /// The offending value and what was expected.
        value: String,
    },
}

/// What is wrong with a URDF; the element is named in each variant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The XML itself is malformed (unclosed tag, bad attribute, …).
    #[error("malformed XML: {0}")]
    Xml(String),
    /// The file is xacro, not URDF.
    #[error(
        "this is a xacro file, not URDF: expand it first (`xacro robot.urdf.xacro > robot.urdf`)"
    )]
    Xacro,
    /// The document breaks URDF's rules: a required element or attribute is missing, one
    /// allowed once is repeated, or a value is not one URDF defines. The text names the
    /// element (`link 'b' <collision> <geometry>`); the error's line is where it is.
    #[error("invalid URDF: {0}")]
    Schema(String),
    /// The document has no `<link>`.
    #[error("the robot has no links")]
    NoLinks,
    /// Two elements of the same kind share a name.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// `link` or `joint`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint '{joint}': {role} link '{link}' does not exist")]
    MissingLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("link '{link}' is the child of several joints ('{first}' and '{second}')")]
    SeveralParents {
        /// The link.
        link: String,
        /// One joint.
        first: String,
        /// Another joint.
        second: String,
    },
    /// The joints form a cycle.
    #[error("the joints form a cycle through link '{link}'")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// The links form several disconnected trees.
    #[error("several root links: {roots} (a URDF is one tree)")]
    SeveralRoots {
        /// The roots, comma separated.
        roots: String,
    },
    /// A number is NaN, infinite or not a number.
    #[error("{element}: attribute '{attribute}' = \"{value}\" is not a finite number list")]
    NonFinite {
        /// The element, e.g. `joint 'fl_elbow' <origin>`.
        element: String,
        /// The attribute.
        attribute: String,
        /// The raw text.
        value: String,
    },
    /// A joint axis is zero.
    #[error("joint '{joint}': axis is zero")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A link has a negative mass.
    #[error("link '{link}': negative mass {mass}")]
    NegativeMass {
        /// The link.
        link: String,
        /// The mass (kg).
        mass: f64,
    },
    /// An inertia tensor is not positive semidefinite (or violates the triangle inequality).
    #[error("link '{link}': inertia tensor is not physical ({why})")]
    BadInertia {
        /// The link.
        link: String,
        /// The failed test, with its numbers.
        why: String,
    },
    /// A mimic joint names a joint that does not exist or has no coordinate.
    #[error("joint '{joint}': mimics '{target}', which {why}")]
    BadMimic {
        /// The mimic joint.
        joint: String,
        /// The joint it mimics.
        target: String,
        /// `does not exist`, `is fixed`, `forms a mimic cycle`.
        why: &'static str,
    },
    /// A joint type climb cannot model where it stands.
    #[error("joint '{joint}': {why}")]
    Unsupported {
        /// The joint.
        joint: String,
        /// Why.
        why: String,
    },
    /// A joint limit is inconsistent.
    #[error("joint '{joint}': {why}")]
    BadLimit {
        /// The joint.
        joint: String,
        /// What is wrong, with the numbers.
        why: String,
    },
    /// A collision shape cannot be built (a zero or negative size, a missing, flat or
    /// unreadable mesh, a bad scale); the text names the link and the value.
    #[error("{0}")]
    Shape(String),
    /// The XML nests deeper than any URDF does (a hostile file).
    #[error("XML nested deeper than {0} elements")]
    TooDeep(usize),
    /// The sidecar or caller names a base link that does not exist or cannot be a base.
    #[error("base link '{link}': {why}")]
    BadBase {
        /// The requested base link.
        link: String,
        /// Why it cannot be used.
        why: String,
    },
}

/// `text` on one line: control characters (a newline inside a quoted name or value of a
/// hostile file) written as escapes (`\n`), so that every message stays one line.
pub fn one_line(text: &str) -> String {
    if !text.chars().any(char::is_control) {
        return text.to_string();
    }
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

impl Error {
    pub(crate) fn invalid(what: impl Into<String>, value: impl Into<String>) -> Error {
        Error::InvalidInput {
            what: what.into(),
            value: value.into(),
        }
    }
}
