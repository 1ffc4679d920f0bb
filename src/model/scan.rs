//! A streaming pre-pass over the URDF's XML (quick-xml), before urdf-rs sees it.
//!
//! urdf-rs fills defaults silently (a missing `<inertial>` becomes mass 0, a missing `effort`
//! becomes 0, an unparsable number inside `xyz` is dropped) and its DOM parser recurses, so a
//! hostile file could exhaust the stack. This pass, written by hand because no crate checks
//! URDF semantics, rejects what urdf-rs would accept wrongly and records what it cannot tell
//! us: line numbers, which links carry an `<inertial>`, which limit attributes were written.
//! It never allocates per byte and has no recursion, so it cannot hang or overflow.

use std::collections::HashMap;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::UrdfError;

/// Deepest element nesting accepted (real URDFs nest about 5 deep).
pub(crate) const MAX_DEPTH: usize = 64;

/// What the pre-pass learned about one `<link>` or `<joint>`.
#[derive(Default, Debug, Clone)]
pub(crate) struct ElementInfo {
    /// 1-based line.
    pub line: usize,
    /// `<link>`: it has an `<inertial>`.
    pub has_inertial: bool,
    /// `<link>`: its `<inertial>` has a `<mass>`.
    pub has_mass: bool,
    /// `<joint>`: it has a `<limit>`.
    pub has_limit: bool,
    /// `<joint>`: attributes written on `<limit>`.
    pub limit_attrs: Vec<String>,
}

/// Result of the pre-pass.
#[derive(Default, Debug)]
pub(crate) struct Scan {
    pub links: HashMap<String, ElementInfo>,
    pub joints: HashMap<String, ElementInfo>,
    /// Names in document order (for duplicate detection with lines).
    pub link_order: Vec<(String, usize)>,
    pub joint_order: Vec<(String, usize)>,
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

/// Runs the pre-pass. Errors carry the line of the offending element.
pub(crate) fn scan(text: &str) -> Result<Scan, ScanError> {
    let lines = LineIndex::new(text);
    let mut reader = Reader::from_str(text);
    let mut out = Scan::default();
    let mut stack: Vec<Vec<u8>> = Vec::new();
    // (kind, name) of the enclosing <link> or <joint>.
    let mut owner: Option<(bool, String)> = None;
    let mut saw_robot = false;
    loop {
        let start = reader.buffer_position() as usize;
        let ev = reader.read_event();
        // Point at the '<' of the event, skipping whitespace before it.
        let at = text[start.min(text.len())..]
            .find('<')
            .map(|i| start + i)
            .unwrap_or(start);
        let line = lines.line(at);
        match ev {
            Err(e) => {
                let pos = lines.line(reader.error_position() as usize);
                return Err((UrdfError::Xml(e.to_string()), Some(pos)));
            }
            Ok(Event::Eof) => {
                if let Some(open) = stack.last() {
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
                let d = String::from_utf8_lossy(d.as_ref()).to_string();
                if d.contains("ENTITY") {
                    return Err((
                        UrdfError::Xml("entity declarations are not allowed in URDF".into()),
                        Some(line),
                    ));
                }
            }
            Ok(Event::Start(e)) => {
                element(&e, &stack, &mut owner, &mut out, line, &mut saw_robot)?;
                stack.push(e.local_name().as_ref().to_vec());
                if stack.len() > MAX_DEPTH {
                    return Err((UrdfError::TooDeep(MAX_DEPTH), Some(line)));
                }
            }
            Ok(Event::Empty(e)) => {
                element(&e, &stack, &mut owner, &mut out, line, &mut saw_robot)?;
                if stack.len() == 1 && matches!(e.local_name().as_ref(), b"link" | b"joint") {
                    owner = None;
                }
            }
            Ok(Event::End(_)) => {
                stack.pop();
                if stack.len() == 1 {
                    owner = None;
                }
            }
            Ok(_) => {}
        }
    }
    if !saw_robot {
        return Err((UrdfError::Xml("no <robot> root element".into()), None));
    }
    Ok(out)
}

fn element(
    e: &BytesStart<'_>,
    stack: &[Vec<u8>],
    owner: &mut Option<(bool, String)>,
    out: &mut Scan,
    line: usize,
    saw_robot: &mut bool,
) -> Result<(), ScanError> {
    let raw_name = e.name();
    let full = raw_name.as_ref();
    if full.starts_with(b"xacro:") {
        return Err((UrdfError::Xacro, Some(line)));
    }
    let name = e.local_name();
    let name = name.as_ref();
    let mut name_attr: Option<String> = None;
    for a in e.attributes() {
        let a = a.map_err(|err| (UrdfError::Xml(err.to_string()), Some(line)))?;
        let key = a.key.as_ref();
        let value = a
            .unescape_value()
            .map_err(|err| (UrdfError::Xml(err.to_string()), Some(line)))?;
        if value.contains("${") || value.contains("$(") {
            return Err((UrdfError::Xacro, Some(line)));
        }
        if key == b"name" {
            name_attr = Some(value.to_string());
        }
        if let Some(n) = expected_count(name, key) {
            let toks: Vec<&str> = value.split_whitespace().collect();
            let ok = toks.len() == n
                && toks
                    .iter()
                    .all(|t| t.parse::<f64>().map(|x| x.is_finite()).unwrap_or(false));
            if !ok {
                let owner_s = match owner {
                    Some((true, n)) => format!("link '{n}' "),
                    Some((false, n)) => format!("joint '{n}' "),
                    None => String::new(),
                };
                return Err((
                    UrdfError::NonFinite {
                        element: format!("{owner_s}<{}>", String::from_utf8_lossy(name)),
                        attribute: String::from_utf8_lossy(key).to_string(),
                        value: value.to_string(),
                    },
                    Some(line),
                ));
            }
        }
        if name == b"limit" && stack.len() == 2 {
            if let Some((false, jn)) = owner {
                if let Some(info) = out.joints.get_mut(jn.as_str()) {
                    info.limit_attrs
                        .push(String::from_utf8_lossy(key).to_string());
                }
            }
        }
    }
    match (stack.len(), name) {
        (0, b"robot") => *saw_robot = true,
        (0, other) => {
            return Err((
                UrdfError::Xml(format!(
                    "root element is <{}>, not <robot>",
                    String::from_utf8_lossy(other)
                )),
                Some(line),
            ))
        }
        (1, b"link") | (1, b"joint") => {
            let is_link = name == b"link";
            let n = name_attr.clone().unwrap_or_default();
            let info = ElementInfo {
                line,
                ..Default::default()
            };
            if is_link {
                out.link_order.push((n.clone(), line));
                out.links.entry(n.clone()).or_insert(info);
            } else {
                out.joint_order.push((n.clone(), line));
                out.joints.entry(n.clone()).or_insert(info);
            }
            *owner = Some((is_link, n));
        }
        (2, b"inertial") => {
            if let Some((true, ln)) = owner {
                if let Some(i) = out.links.get_mut(ln.as_str()) {
                    i.has_inertial = true;
                }
            }
        }
        (3, b"mass") if stack.get(1).map(|s| s.as_slice()) == Some(b"inertial") => {
            if let Some((true, ln)) = owner {
                if let Some(i) = out.links.get_mut(ln.as_str()) {
                    i.has_mass = true;
                }
            }
        }
        (2, b"limit") => {
            if let Some((false, jn)) = owner {
                if let Some(i) = out.joints.get_mut(jn.as_str()) {
                    i.has_limit = true;
                }
            }
        }
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_garbage_inside_a_vector() {
        let s = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed">
            <origin xyz="1 abc 2 3"/><parent link="a"/><child link="b"/></joint>
            <link name="b"/></robot>"#;
        let (e, line) = scan(s).unwrap_err();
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
        let sc = scan(s).unwrap();
        assert!(sc.links["a"].has_inertial);
        assert!(!sc.links["b"].has_inertial);
        assert_eq!(sc.links["b"].line, 3);
        assert_eq!(
            sc.joints["j"].limit_attrs,
            vec!["velocity", "lower", "upper"]
        );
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
        assert!(matches!(scan(&s).unwrap_err().0, UrdfError::TooDeep(_)));
    }
}
