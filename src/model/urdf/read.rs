//! The URDF reader: XML text → [`urdf_rs::Robot`] plus what the model builder needs to know
//! that the robot description cannot hold (each element's line, which links carry an
//! `<inertial>`, which `<limit>` attributes were written).
//!
//! Written by hand over quick-xml's streaming reader because urdf-rs's own reader (serde over
//! a DOM) cannot say where a document is wrong: its errors carry no line and no link or joint
//! name ("missing field `size`", "Expected token …"), it fills defaults silently, and it
//! recurses, so a hostile file could exhaust the stack. This reader keeps urdf-rs's types and
//! the URDF specification's rules (as ROS's urdfdom applies them), and every refusal names
//! the line and the element (`link 'a' <collision> <geometry>`). It allocates per element, not
//! per byte, has no recursion, and refuses nesting deeper than [`MAX_DEPTH`].
//!
//! Rules, where the specification leaves a choice: an element that may appear once (`<origin>`,
//! `<inertial>`, `<geometry>`, `<parent>`, `<limit>`, …) appearing twice is refused rather than
//! one copy being picked; every number must be finite; elements URDF does not define
//! (`<gazebo>`, `<transmission>`, …) and text are ignored; `<visual>` and `<material>` are
//! checked for numbers but not kept (nothing in climb draws them).

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{one_line, UrdfError};

/// Deepest element nesting accepted (real URDFs nest about 5 deep).
pub(crate) const MAX_DEPTH: usize = 64;

/// What the reader learned about one `<link>` or `<joint>`.
#[derive(Default, Debug, Clone)]
pub(crate) struct ElementInfo {
    /// 1-based line.
    pub line: usize,
    /// `<link>`: it has an `<inertial>`.
    pub has_inertial: bool,
    /// `<joint>`: attributes written on `<limit>`.
    pub limit_attrs: Vec<String>,
}

/// What the reader learned beyond the robot description.
#[derive(Default, Debug)]
pub(crate) struct Scan {
    pub links: HashMap<String, ElementInfo>,
    pub joints: HashMap<String, ElementInfo>,
    /// Names in document order (for duplicate detection with lines).
    pub link_order: Vec<(String, usize)>,
    pub joint_order: Vec<(String, usize)>,
    /// The line of `<robot>`.
    pub robot_line: usize,
    /// Per link name, the lines of its `<collision>` elements, in order.
    pub collision_lines: HashMap<String, Vec<usize>>,
}

/// How many numbers an attribute must hold, for the elements URDF defines.
fn expected_count(element: &[u8], attr: &[u8]) -> Option<usize> {
    Some(match (element, attr) {
        (b"origin", b"xyz" | b"rpy") => 3,
        (b"axis", b"xyz") => 3,
        (b"box", b"size") => 3,
        (b"mesh", b"scale") => 3,
        (b"color", b"rgba") => 4,
        (b"mass", b"value") => 1,
        (b"inertia", b"ixx" | b"ixy" | b"ixz" | b"iyy" | b"iyz" | b"izz") => 1,
        (b"limit", b"lower" | b"upper" | b"effort" | b"velocity") => 1,
        (b"cylinder" | b"capsule", b"radius" | b"length") => 1,
        (b"sphere", b"radius") => 1,
        (b"mimic", b"multiplier" | b"offset") => 1,
        (b"dynamics", b"damping" | b"friction") => 1,
        (b"calibration", b"rising" | b"falling") => 1,
        (
            b"safety_controller",
            b"soft_lower_limit" | b"soft_upper_limit" | b"k_position" | b"k_velocity",
        ) => 1,
        _ => return None,
    })
}

struct LineIndex {
    newlines: Vec<usize>,
}
impl LineIndex {
    fn new(s: &str) -> Self {
        LineIndex {
            newlines: s
                .bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        }
    }
    fn line(&self, offset: usize) -> usize {
        self.newlines.partition_point(|&n| n < offset) + 1
    }
}

/// An error with its line.
pub(crate) type ScanError = (UrdfError, Option<usize>);

/// One element's attributes, checked (finite numbers of the right count, no xacro).
struct Attrs {
    list: Vec<(Vec<u8>, String)>,
}

impl Attrs {
    fn get(&self, key: &str) -> Option<&str> {
        self.list
            .iter()
            .find(|(k, _)| k == key.as_bytes())
            .map(|(_, v)| v.as_str())
    }
    /// The numbers of an attribute `expected_count` already checked.
    fn numbers<const N: usize>(&self, key: &str) -> Option<[f64; N]> {
        let v = self.get(key)?;
        let mut out = [0.0; N];
        for (o, t) in out.iter_mut().zip(v.split_whitespace()) {
            *o = t.parse().unwrap_or(0.0);
        }
        Some(out)
    }
    fn number(&self, key: &str) -> Option<f64> {
        self.numbers::<1>(key).map(|[x]| x)
    }
}

/// The elements whose children the reader interprets; everything else is `Other`.
enum Frame {
    Robot,
    Link(Box<urdf_rs::Link>),
    Inertial(Box<InertialB>),
    Collision(Box<CollisionB>),
    /// A `<visual>` (its line; whether it has a `<geometry>`): checked, not kept.
    Visual(usize, bool),
    /// A `<geometry>` (its line) and its shape, once read.
    Geometry(usize, Option<urdf_rs::Geometry>),
    Joint(Box<JointB>),
    Other,
}

/// What a frame is, without its contents.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Robot,
    Link,
    Inertial,
    Collision,
    Visual,
    Geometry,
    Joint,
    Other,
}

impl Kind {
    fn of(f: &Frame) -> Kind {
        match f {
            Frame::Robot => Kind::Robot,
            Frame::Link(_) => Kind::Link,
            Frame::Inertial(_) => Kind::Inertial,
            Frame::Collision(_) => Kind::Collision,
            Frame::Visual(..) => Kind::Visual,
            Frame::Geometry(..) => Kind::Geometry,
            Frame::Joint(_) => Kind::Joint,
            Frame::Other => Kind::Other,
        }
    }
}

/// The children URDF allows once in a parent (the shapes of a geometry count as one).
fn once(parent: Kind, child: &[u8]) -> Option<&'static str> {
    const JOINT: [&str; 9] = [
        "origin",
        "parent",
        "child",
        "axis",
        "limit",
        "calibration",
        "dynamics",
        "mimic",
        "safety_controller",
    ];
    let pick = |list: &[&'static str]| list.iter().copied().find(|n| n.as_bytes() == child);
    match parent {
        Kind::Link => pick(&["inertial"]),
        Kind::Inertial => pick(&["origin", "mass", "inertia"]),
        Kind::Collision => pick(&["origin", "geometry"]),
        Kind::Visual => pick(&["origin", "geometry", "material"]),
        Kind::Geometry => matches!(
            child,
            b"box" | b"cylinder" | b"capsule" | b"sphere" | b"mesh"
        )
        .then_some("shape"),
        Kind::Joint => pick(&JOINT),
        Kind::Robot | Kind::Other => None,
    }
}

struct InertialB {
    line: usize,
    origin: Option<urdf_rs::Pose>,
    mass: Option<f64>,
    inertia: Option<urdf_rs::Inertia>,
}

struct CollisionB {
    line: usize,
    name: Option<String>,
    origin: Option<urdf_rs::Pose>,
    geometry: Option<urdf_rs::Geometry>,
}

struct JointB {
    joint: urdf_rs::Joint,
    line: usize,
}

/// An open element.
struct Open {
    /// Its local name.
    name: Vec<u8>,
    frame: Frame,
    /// The once-only children read so far, with their lines.
    once: Vec<(&'static str, usize)>,
}

struct Reading {
    lines: LineIndex,
    scan: Scan,
    links: Vec<urdf_rs::Link>,
    joints: Vec<urdf_rs::Joint>,
    name: String,
    saw_robot: bool,
    stack: Vec<Open>,
}

fn schema(msg: String, line: usize) -> ScanError {
    (UrdfError::Schema(msg), Some(line))
}

fn twice(what: &str, inside: &str, first: usize, line: usize) -> ScanError {
    schema(
        format!("{inside}: a second <{what}> (the first is on line {first}); URDF allows one"),
        line,
    )
}

/// Reads a URDF document. Errors carry the line of the offending element.
pub(crate) fn read(text: &str) -> Result<(urdf_rs::Robot, Scan), ScanError> {
    let mut r = Reading {
        lines: LineIndex::new(text),
        scan: Scan::default(),
        links: Vec::new(),
        joints: Vec::new(),
        name: String::new(),
        saw_robot: false,
        stack: Vec::new(),
    };
    let mut reader = Reader::from_str(text);
    loop {
        let start = reader.buffer_position() as usize;
        let ev = reader.read_event();
        // Point at the '<' of the event, skipping whitespace before it.
        let at = text
            .get(start.min(text.len())..)
            .and_then(|s| s.find('<'))
            .map(|i| start + i)
            .unwrap_or(start);
        let line = r.lines.line(at);
        match ev {
            Err(e) => {
                let pos = r.lines.line(reader.error_position() as usize);
                return Err((UrdfError::Xml(one_line(&e.to_string())), Some(pos)));
            }
            Ok(Event::Eof) => {
                if let Some(Open { name: open, .. }) = r.stack.last() {
                    return Err((
                        UrdfError::Xml(format!(
                            "unexpected end of file: <{}> is not closed",
                            String::from_utf8_lossy(open)
                        )),
                        Some(line),
                    ));
                }
                break;
            }
            Ok(Event::DocType(d)) => {
                if String::from_utf8_lossy(d.as_ref()).contains("ENTITY") {
                    return Err((
                        UrdfError::Xml("entity declarations are not allowed in URDF".into()),
                        Some(line),
                    ));
                }
            }
            Ok(Event::Start(e)) => {
                r.open(&e, line)?;
                if r.stack.len() > MAX_DEPTH {
                    return Err((UrdfError::TooDeep(MAX_DEPTH), Some(line)));
                }
            }
            Ok(Event::Empty(e)) => {
                r.open(&e, line)?;
                r.close()?;
            }
            Ok(Event::End(_)) => r.close()?,
            Ok(_) => {}
        }
    }
    if !r.saw_robot {
        let last = r.lines.line(text.len());
        return Err((
            UrdfError::Xml("the document ends without a <robot> element".into()),
            Some(last),
        ));
    }
    let robot = urdf_rs::Robot {
        name: r.name,
        version: None,
        links: r.links,
        joints: r.joints,
        materials: Vec::new(),
    };
    Ok((robot, r.scan))
}

impl Reading {
    /// `link 'a' <collision> <geometry>`: the enclosing link or joint and the path below it.
    fn label(&self, element: &[u8]) -> String {
        let mut s = String::new();
        for (i, o) in self.stack.iter().enumerate() {
            let name = &o.name;
            match &o.frame {
                Frame::Robot if i == 0 => continue,
                Frame::Link(l) => s.push_str(&format!("link '{}'", l.name)),
                Frame::Joint(j) => s.push_str(&format!("joint '{}'", j.joint.name)),
                _ => s.push_str(&format!(" <{}>", String::from_utf8_lossy(name))),
            }
        }
        if !element.is_empty() {
            if !s.is_empty() {
                s.push(' ');
            }
            s.push_str(&format!("<{}>", String::from_utf8_lossy(element)));
        }
        s.trim_start().to_string()
    }

    fn attrs(&self, e: &BytesStart<'_>, name: &[u8], line: usize) -> Result<Attrs, ScanError> {
        let mut list = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|err| (UrdfError::Xml(one_line(&err.to_string())), Some(line)))?;
            let key = a.key.as_ref();
            let value = a
                .unescape_value()
                .map_err(|err| (UrdfError::Xml(one_line(&err.to_string())), Some(line)))?;
            // XML's attribute-value normalization: a tab or line break in a value is a space.
            let value = if value.contains(['\n', '\r', '\t']) {
                std::borrow::Cow::Owned(value.replace(['\n', '\r', '\t'], " "))
            } else {
                value
            };
            if value.contains("${") || value.contains("$(") {
                return Err((UrdfError::Xacro, Some(line)));
            }
            if let Some(n) = expected_count(name, key) {
                let toks = value.split_whitespace();
                let ok = toks.clone().count() == n
                    && toks
                        .into_iter()
                        .all(|t| t.parse::<f64>().map(|x| x.is_finite()).unwrap_or(false));
                if !ok {
                    return Err((
                        UrdfError::NonFinite {
                            element: self.label(name),
                            attribute: String::from_utf8_lossy(key).to_string(),
                            value: value.to_string(),
                        },
                        Some(line),
                    ));
                }
            }
            list.push((key.to_vec(), value.into_owned()));
        }
        Ok(Attrs { list })
    }

    fn required<'a>(
        &self,
        attrs: &'a Attrs,
        name: &[u8],
        key: &str,
        line: usize,
    ) -> Result<&'a str, ScanError> {
        attrs.get(key).ok_or_else(|| {
            schema(
                format!("{}: missing attribute '{key}'", self.label(name)),
                line,
            )
        })
    }

    fn pose(attrs: &Attrs) -> urdf_rs::Pose {
        urdf_rs::Pose {
            xyz: urdf_rs::Vec3(attrs.numbers("xyz").unwrap_or_default()),
            rpy: urdf_rs::Vec3(attrs.numbers("rpy").unwrap_or_default()),
        }
    }

    /// A start (or empty) element: checks it and pushes its frame.
    fn open(&mut self, e: &BytesStart<'_>, line: usize) -> Result<(), ScanError> {
        if e.name().as_ref().starts_with(b"xacro:") {
            return Err((UrdfError::Xacro, Some(line)));
        }
        let local = e.local_name();
        let name = local.as_ref();
        let attrs = self.attrs(e, name, line)?;
        let frame = self.interpret(name, &attrs, line)?;
        self.stack.push(Open {
            name: name.to_vec(),
            frame,
            once: Vec::new(),
        });
        Ok(())
    }

    fn interpret(&mut self, name: &[u8], a: &Attrs, line: usize) -> Result<Frame, ScanError> {
        let depth = self.stack.len();
        let Some(open) = self.stack.last_mut() else {
            return self.root(name, a, line);
        };
        let parent = Kind::of(&open.frame);
        // Children URDF allows once per parent; a second one is refused, not picked over.
        if let Some(what) = once(parent, name) {
            if let Some(&(_, first)) = open.once.iter().find(|(w, _)| *w == what) {
                let lab = self.label(b"");
                return Err(if what == "shape" {
                    schema(
                        format!(
                            "{lab}: a second shape <{}> (the first is on line {first}); a \
                             geometry has one shape",
                            String::from_utf8_lossy(name)
                        ),
                        line,
                    )
                } else {
                    twice(what, &lab, first, line)
                });
            }
            open.once.push((what, line));
        }
        Ok(match (parent, name) {
            (Kind::Robot, b"link") if depth == 1 => self.link(a, line)?,
            (Kind::Robot, b"joint") if depth == 1 => self.joint(a, line)?,
            (Kind::Link, b"inertial") => Frame::Inertial(Box::new(InertialB {
                line,
                origin: None,
                mass: None,
                inertia: None,
            })),
            (Kind::Link, b"collision") => Frame::Collision(Box::new(CollisionB {
                line,
                name: a.get("name").map(str::to_string),
                origin: None,
                geometry: None,
            })),
            (Kind::Link, b"visual") => Frame::Visual(line, false),
            (Kind::Inertial, b"origin") => {
                if let Some(Frame::Inertial(b)) = self.top() {
                    b.origin = Some(Self::pose(a));
                }
                Frame::Other
            }
            (Kind::Inertial, b"mass") => {
                let v = self.need(a, name, "value", line)?;
                if let Some(Frame::Inertial(b)) = self.top() {
                    b.mass = Some(v);
                }
                Frame::Other
            }
            (Kind::Inertial, b"inertia") => {
                let mut v = [0.0; 6];
                for (x, k) in v.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
                    *x = self.need(a, name, k, line)?;
                }
                let [ixx, ixy, ixz, iyy, iyz, izz] = v;
                if let Some(Frame::Inertial(b)) = self.top() {
                    b.inertia = Some(urdf_rs::Inertia {
                        ixx,
                        ixy,
                        ixz,
                        iyy,
                        iyz,
                        izz,
                    });
                }
                Frame::Other
            }
            (Kind::Collision, b"origin") => {
                if let Some(Frame::Collision(b)) = self.top() {
                    b.origin = Some(Self::pose(a));
                }
                Frame::Other
            }
            (Kind::Collision | Kind::Visual, b"geometry") => {
                if let Some(Frame::Visual(_, has)) = self.top() {
                    *has = true;
                }
                Frame::Geometry(line, None)
            }
            (Kind::Geometry, b"box" | b"cylinder" | b"capsule" | b"sphere" | b"mesh") => {
                let g = self.shape(name, a, line)?;
                if let Some(Frame::Geometry(_, shape)) = self.top() {
                    *shape = Some(g);
                }
                Frame::Other
            }
            (Kind::Joint, _) => {
                self.joint_leaf(name, a, line)?;
                Frame::Other
            }
            _ => Frame::Other,
        })
    }

    fn top(&mut self) -> Option<&mut Frame> {
        self.stack.last_mut().map(|o| &mut o.frame)
    }

    /// A number attribute the element must have.
    fn need(&self, a: &Attrs, name: &[u8], key: &str, line: usize) -> Result<f64, ScanError> {
        self.required(a, name, key, line)?;
        Ok(a.number(key).unwrap_or(0.0))
    }

    /// The root element.
    fn root(&mut self, name: &[u8], a: &Attrs, line: usize) -> Result<Frame, ScanError> {
        if name != b"robot" {
            return Err((
                UrdfError::Xml(format!(
                    "root element is <{}>, not <robot>",
                    String::from_utf8_lossy(name)
                )),
                Some(line),
            ));
        }
        if self.saw_robot {
            return Err((
                UrdfError::Xml("a second <robot> element; a URDF describes one robot".into()),
                Some(line),
            ));
        }
        self.saw_robot = true;
        self.scan.robot_line = line;
        self.name = a.get("name").unwrap_or_default().to_string();
        Ok(Frame::Robot)
    }

    fn link(&mut self, a: &Attrs, line: usize) -> Result<Frame, ScanError> {
        let n = self.required(a, b"link", "name", line)?.to_string();
        self.scan.link_order.push((n.clone(), line));
        self.scan.links.entry(n.clone()).or_insert(ElementInfo {
            line,
            ..Default::default()
        });
        Ok(Frame::Link(Box::new(urdf_rs::Link {
            name: n,
            inertial: Default::default(),
            visual: Vec::new(),
            collision: Vec::new(),
        })))
    }

    fn joint(&mut self, a: &Attrs, line: usize) -> Result<Frame, ScanError> {
        let n = self.required(a, b"joint", "name", line)?.to_string();
        self.scan.joint_order.push((n.clone(), line));
        self.scan.joints.entry(n.clone()).or_insert(ElementInfo {
            line,
            ..Default::default()
        });
        let Some(ty) = a.get("type") else {
            return Err(schema(
                format!("joint '{n}': missing attribute 'type'"),
                line,
            ));
        };
        use urdf_rs::JointType as T;
        let joint_type = match ty.trim() {
            "revolute" => T::Revolute,
            "continuous" => T::Continuous,
            "prismatic" => T::Prismatic,
            "fixed" => T::Fixed,
            "floating" => T::Floating,
            "planar" => T::Planar,
            "spherical" => T::Spherical,
            other => {
                return Err(schema(
                    format!(
                        "joint '{n}': type \"{other}\" is not a URDF joint type (revolute, \
                         continuous, prismatic, fixed, floating or planar)"
                    ),
                    line,
                ))
            }
        };
        Ok(Frame::Joint(Box::new(JointB {
            joint: urdf_rs::Joint {
                name: n,
                joint_type,
                origin: Default::default(),
                parent: Default::default(),
                child: Default::default(),
                axis: Default::default(),
                limit: Default::default(),
                calibration: None,
                dynamics: None,
                mimic: None,
                safety_controller: None,
            },
            line,
        })))
    }

    fn shape(&self, name: &[u8], a: &Attrs, line: usize) -> Result<urdf_rs::Geometry, ScanError> {
        let need = |k: &str| self.need(a, name, k, line);
        Ok(match name {
            b"box" => {
                self.required(a, name, "size", line)?;
                urdf_rs::Geometry::Box {
                    size: urdf_rs::Vec3(a.numbers("size").unwrap_or_default()),
                }
            }
            b"cylinder" => urdf_rs::Geometry::Cylinder {
                radius: need("radius")?,
                length: need("length")?,
            },
            b"capsule" => urdf_rs::Geometry::Capsule {
                radius: need("radius")?,
                length: need("length")?,
            },
            b"sphere" => urdf_rs::Geometry::Sphere {
                radius: need("radius")?,
            },
            _ => urdf_rs::Geometry::Mesh {
                filename: self.required(a, name, "filename", line)?.to_string(),
                scale: a.numbers("scale").map(urdf_rs::Vec3),
            },
        })
    }

    /// A child of `<joint>`: `<parent>`, `<limit>`, `<mimic>`, …
    fn joint_leaf(&mut self, name: &[u8], a: &Attrs, line: usize) -> Result<(), ScanError> {
        let link = |s: &Self| -> Result<String, ScanError> {
            let v = s.required(a, name, "link", line)?;
            if v.trim().is_empty() {
                return Err(schema(
                    format!("{}: attribute 'link' is empty", s.label(name)),
                    line,
                ));
            }
            Ok(v.to_string())
        };
        let (parent, child, mimic, k_velocity) = match name {
            b"parent" => (Some(link(self)?), None, None, None),
            b"child" => (None, Some(link(self)?), None, None),
            b"mimic" => {
                let joint = self.required(a, name, "joint", line)?.to_string();
                (None, None, Some(joint), None)
            }
            b"safety_controller" => (
                None,
                None,
                None,
                Some(self.need(a, name, "k_velocity", line)?),
            ),
            b"limit" => {
                if a.get("velocity").is_none() {
                    return Err(schema(
                        format!(
                            "{}: missing attribute 'velocity' (URDF requires it: the joint's \
                             speed limit, rad/s or m/s)",
                            self.label(name)
                        ),
                        line,
                    ));
                }
                (None, None, None, None)
            }
            _ => (None, None, None, None),
        };
        let Some(Open {
            frame: Frame::Joint(b),
            ..
        }) = self.stack.last_mut()
        else {
            return Ok(());
        };
        let j = &mut b.joint;
        match name {
            b"origin" => j.origin = Self::pose(a),
            b"parent" => j.parent.link = parent.unwrap_or_default(),
            b"child" => j.child.link = child.unwrap_or_default(),
            b"axis" => {
                if let Some(xyz) = a.numbers("xyz") {
                    j.axis.xyz = urdf_rs::Vec3(xyz);
                }
            }
            b"limit" => {
                j.limit = urdf_rs::JointLimit {
                    lower: a.number("lower").unwrap_or(0.0),
                    upper: a.number("upper").unwrap_or(0.0),
                    effort: a.number("effort").unwrap_or(0.0),
                    velocity: a.number("velocity").unwrap_or(0.0),
                    ..Default::default()
                };
                // The first joint of that name owns the record (a duplicate is refused later).
                if let Some(info) = self.scan.joints.get_mut(&j.name) {
                    if info.line == b.line {
                        info.limit_attrs = a
                            .list
                            .iter()
                            .map(|(k, _)| String::from_utf8_lossy(k).to_string())
                            .collect();
                    }
                }
            }
            b"calibration" => {
                j.calibration = Some(urdf_rs::Calibration {
                    rising: a.number("rising"),
                    falling: a.number("falling"),
                })
            }
            b"dynamics" => {
                j.dynamics = Some(urdf_rs::Dynamics {
                    damping: a.number("damping").unwrap_or(0.0),
                    friction: a.number("friction").unwrap_or(0.0),
                })
            }
            b"mimic" => {
                j.mimic = Some(urdf_rs::Mimic {
                    joint: mimic.unwrap_or_default(),
                    multiplier: a.number("multiplier"),
                    offset: a.number("offset"),
                })
            }
            b"safety_controller" => {
                j.safety_controller = Some(urdf_rs::SafetyController {
                    soft_lower_limit: a.number("soft_lower_limit").unwrap_or(0.0),
                    soft_upper_limit: a.number("soft_upper_limit").unwrap_or(0.0),
                    k_position: a.number("k_position").unwrap_or(0.0),
                    k_velocity: k_velocity.unwrap_or(0.0),
                })
            }
            _ => {}
        }
        Ok(())
    }

    /// An end tag (or the end of an empty element): completes the frame into its parent.
    fn close(&mut self) -> Result<(), ScanError> {
        let Some(Open { name, frame, once }) = self.stack.pop() else {
            return Ok(());
        };
        let lab = || {
            let mut l = self.label(b"");
            if !matches!(frame, Frame::Link(_) | Frame::Joint(_)) {
                if !l.is_empty() {
                    l.push(' ');
                }
                l.push_str(&format!("<{}>", String::from_utf8_lossy(&name)));
            }
            l
        };
        match &frame {
            Frame::Joint(b) => {
                for what in ["parent", "child"] {
                    if !once.iter().any(|(w, _)| *w == what) {
                        return Err(schema(
                            format!(
                                "joint '{}': missing <{what} link=\"…\"/> (URDF requires it)",
                                b.joint.name
                            ),
                            b.line,
                        ));
                    }
                }
            }
            Frame::Inertial(b) => {
                for (have, what) in [(b.mass.is_some(), "mass"), (b.inertia.is_some(), "inertia")] {
                    if !have {
                        return Err(schema(
                            format!("{}: missing <{what}> (URDF requires it)", lab()),
                            b.line,
                        ));
                    }
                }
            }
            Frame::Collision(b) if b.geometry.is_none() => {
                return Err(schema(
                    format!("{}: missing <geometry> (URDF requires it)", lab()),
                    b.line,
                ));
            }
            Frame::Visual(line, false) => {
                return Err(schema(
                    format!("{}: missing <geometry> (URDF requires it)", lab()),
                    *line,
                ));
            }
            Frame::Geometry(line, None) => {
                return Err(schema(
                    format!(
                        "{}: no shape (write one of <box>, <cylinder>, <sphere>, <capsule> or \
                         <mesh>)",
                        lab()
                    ),
                    *line,
                ));
            }
            _ => {}
        }
        let depth = self.stack.len();
        let parent = self.stack.last_mut().map(|o| &mut o.frame);
        match (frame, parent) {
            (Frame::Link(l), _) if depth == 1 => self.links.push(*l),
            (Frame::Joint(b), _) if depth == 1 => self.joints.push(b.joint),
            (Frame::Inertial(b), Some(Frame::Link(l))) => {
                l.inertial = urdf_rs::Inertial {
                    origin: b.origin.unwrap_or_default(),
                    mass: urdf_rs::Mass {
                        value: b.mass.unwrap_or(0.0),
                    },
                    inertia: b.inertia.unwrap_or_default(),
                };
                if let Some(info) = self.scan.links.get_mut(&l.name) {
                    info.has_inertial = true;
                }
            }
            (Frame::Collision(b), Some(Frame::Link(l))) => {
                if let Some(geometry) = b.geometry {
                    let first = self.scan.links.get(&l.name).map(|i| i.line);
                    if first == self.scan.link_order.last().map(|(_, line)| *line) {
                        self.scan
                            .collision_lines
                            .entry(l.name.clone())
                            .or_default()
                            .push(b.line);
                    }
                    l.collision.push(urdf_rs::Collision {
                        name: b.name,
                        origin: b.origin.unwrap_or_default(),
                        geometry,
                    });
                }
            }
            (Frame::Geometry(_, Some(g)), Some(Frame::Collision(c))) => c.geometry = Some(g),
            _ => {}
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: &str) -> (String, Option<usize>) {
        let (e, line) = read(s).unwrap_err();
        (e.to_string(), line)
    }

    #[test]
    fn rejects_garbage_inside_a_vector() {
        let s = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed">
            <origin xyz="1 abc 2 3"/><parent link="a"/><child link="b"/></joint>
            <link name="b"/></robot>"#;
        let (e, line) = read(s).unwrap_err();
        assert!(matches!(e, UrdfError::NonFinite { .. }), "{e:?}");
        assert_eq!(line, Some(2));
    }

    #[test]
    fn records_inertials_and_limit_attributes() {
        let s = r#"<robot name="r">
<link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
<link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit velocity="1" lower="0" upper="1"/></joint>
</robot>"#;
        let (robot, sc) = read(s).unwrap();
        assert!(sc.links["a"].has_inertial);
        assert!(!sc.links["b"].has_inertial);
        assert_eq!(sc.links["b"].line, 3);
        assert_eq!(
            sc.joints["j"].limit_attrs,
            vec!["velocity", "lower", "upper"]
        );
        assert_eq!(robot.links.len(), 2);
        assert_eq!(robot.joints[0].parent.link, "a");
        assert_eq!(robot.joints[0].limit.upper, 1.0);
        assert_eq!(robot.links[0].inertial.inertia.iyy, 1.0);
    }

    #[test]
    fn rejects_deep_nesting() {
        let mut s = String::from("<robot name=\"r\">");
        for _ in 0..100 {
            s.push_str("<a>");
        }
        for _ in 0..100 {
            s.push_str("</a>");
        }
        s.push_str("</robot>");
        assert!(matches!(read(&s).unwrap_err().0, UrdfError::TooDeep(_)));
    }

    #[test]
    fn schema_errors_name_the_element_and_line() {
        let head = "<robot name=\"r\">\n<link name=\"a\">\n";
        let cases = [
            (
                "<collision><geometry><box/></geometry></collision></link></robot>",
                "link 'a' <collision> <geometry> <box>: missing attribute 'size'",
                3,
            ),
            (
                "<collision><geometry/></collision></link></robot>",
                "link 'a' <collision> <geometry>: no shape",
                3,
            ),
            (
                "<collision>\n<geometry><sphere radius=\"1\"/></geometry>\n<geometry><sphere radius=\"1\"/></geometry></collision></link></robot>",
                "link 'a' <collision>: a second <geometry> (the first is on line 4)",
                5,
            ),
            (
                "<collision><geometry><sphere radius=\"1\"/>\n<box size=\"1 1 1\"/></geometry></collision></link></robot>",
                "a second shape <box> (the first is on line 3)",
                4,
            ),
            (
                "<inertial><mass value=\"1\"/></inertial></link></robot>",
                "link 'a' <inertial>: missing <inertia>",
                3,
            ),
            (
                "</link>\n<joint name=\"j\" type=\"hinge\"/></robot>",
                "joint 'j': type \"hinge\" is not a URDF joint type",
                4,
            ),
            (
                "</link>\n<joint name=\"j\" type=\"fixed\"><child link=\"a\"/></joint></robot>",
                "joint 'j': missing <parent link=",
                4,
            ),
            (
                "</link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"a\"/>\n<limit effort=\"1\"/></joint></robot>",
                "joint 'j' <limit>: missing attribute 'velocity'",
                5,
            ),
            (
                "</link>\n<link/></robot>",
                "<link>: missing attribute 'name'",
                4,
            ),
        ];
        for (tail, want, line) in cases {
            let (msg, l) = err(&format!("{head}{tail}"));
            assert!(msg.contains(want), "{tail}: got {msg}");
            assert_eq!(l, Some(line), "{tail}: {msg}");
        }
    }

    #[test]
    fn ignores_what_urdf_does_not_define() {
        let s = r#"<robot name="r"><gazebo><anything/></gazebo>
<link name="a">text<visual><geometry><mesh filename="x.stl"/></geometry><material name="m"/></visual></link>
<transmission name="t"><joint name="nope"/></transmission></robot>"#;
        let (robot, sc) = read(s).unwrap();
        assert_eq!(robot.links.len(), 1);
        assert!(robot.joints.is_empty() && sc.joints.is_empty());
    }
}
