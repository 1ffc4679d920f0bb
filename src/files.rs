//! Reading input files with a size limit (a URDF, sidecar, hold set or scenario larger than
//! its limit, or an endless device such as `/dev/zero`, is refused after at most the limit
//! plus one byte has been read, never read whole), and parsing YAML with bounded nesting and
//! errors that say where and what.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest URDF read (bytes): 64 MiB.
pub const MAX_URDF_BYTES: u64 = 64 << 20;
/// The largest collision mesh read (bytes): 256 MiB.
pub const MAX_MESH_BYTES: u64 = 256 << 20;
/// The largest sidecar, hold set or scenario read (bytes): 16 MiB.
pub const MAX_YAML_BYTES: u64 = 16 << 20;

/// The deepest nesting a YAML input may have (flow brackets, or block indentation in
/// columns): far beyond any hold set or scenario, and refused in one linear pass before the
/// parser (whose time grows with the depth) sees it.
pub const MAX_YAML_DEPTH: usize = 256;

/// Refuses YAML `text` nested deeper than [`MAX_YAML_DEPTH`] (flow `{[` brackets outside
/// quotes, or a line indented more than 4 × that many columns).
///
/// # Errors
/// [`Error::Yaml`] naming the file and the line where the limit is passed.
pub fn check_yaml_depth(text: &str, file: &Path) -> Result<()> {
    let err = |line: usize, what: &str| Error::Yaml {
        file: file.to_path_buf(),
        location: Some((line, 1)),
        message: format!("{what} nested deeper than the maximum of {MAX_YAML_DEPTH} levels"),
    };
    let mut depth = 0usize;
    let mut quote: Option<char>;
    // Quoted scalars do not run on past their line in these files (a stray quote in a plain
    // scalar must not hide the rest of the file from the check).
    for (i, l) in text.lines().enumerate() {
        quote = None;
        let indent = l.len() - l.trim_start_matches(' ').len();
        if indent > 4 * MAX_YAML_DEPTH {
            return Err(err(i + 1, "block mappings or sequences"));
        }
        for c in l.chars() {
            match (quote, c) {
                (None, '"' | '\'') => quote = Some(c),
                (Some(q), c) if c == q => quote = None,
                (None, '#') => break,
                (None, '{' | '[') => {
                    depth += 1;
                    if depth > MAX_YAML_DEPTH {
                        return Err(err(i + 1, "flow mappings or sequences"));
                    }
                }
                (None, '}' | ']') => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

/// Parses YAML `text` (from `file`, named in errors) into `T`, after [`check_yaml_depth`]:
/// the one place a YAML document is parsed, so that every YAML error reads the same way.
///
/// YAML's hexadecimal and octal integers (`0x1`, `0o7`) are integers to the parser, and a
/// real-valued field refuses them ("invalid type: integer `1`, expected f64") although it
/// takes `1`: the message says so and gives the decimal to write instead.
///
/// # Errors
/// [`Error::Yaml`] with the line, column and key path of what is wrong.
pub fn parse_yaml<T: serde::de::DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    check_yaml_depth(text, file)?;
    serde_yaml::from_str(text).map_err(|e| {
        let mut location = e.location().map(|l| (l.line(), l.column()));
        let mut message = crate::error::one_line(&e.to_string());
        // The location is the error's own (FILE:LINE:COL): not said again at the end.
        if let Some(at) = message.rfind(" at line ") {
            if message[at..].contains(" column ") {
                message.truncate(at);
            }
        }
        if location.is_none() && message.contains("more than one document") {
            // Where the second document starts: a `---` after some content, or where the
            // parser of the second document stops.
            location = text
                .lines()
                .enumerate()
                .skip_while(|(_, l)| {
                    l.trim().is_empty() || l.starts_with('#') || l.starts_with("---")
                })
                .find(|(_, l)| l.starts_with("---") || l.starts_with("..."))
                .map(|(i, _)| (i + 1, 1))
                .or_else(|| {
                    use serde::Deserialize;
                    let second = serde_yaml::Deserializer::from_str(text).nth(1)?;
                    let e = serde_yaml::Value::deserialize(second).err()?;
                    e.location().map(|l| (l.line(), l.column()))
                });
            message = "the text goes on past the end of its YAML document (a `---`, or text \
                       the document cannot hold, here); a file holds one document"
                .into();
        }
        if let (Some(at), Some((line, col))) = (message.find("invalid type: integer `"), location) {
            if message.contains("expected f64") {
                let raw: String = text
                    .lines()
                    .nth(line.saturating_sub(1))
                    .and_then(|l| l.get(col.saturating_sub(1)..))
                    .unwrap_or("")
                    .chars()
                    .take_while(|c| !matches!(c, ',' | ']' | '}' | ' ' | '#'))
                    .collect();
                let value = message[at + "invalid type: integer `".len()..]
                    .split('`')
                    .next()
                    .unwrap_or("");
                message = format!(
                    "{}`{raw}` is an integer in hexadecimal or octal; write real numbers in \
                     decimal (`{value}`)",
                    &message[..at]
                );
            }
        }
        Error::Yaml {
            file: file.to_path_buf(),
            location,
            message,
        }
    })
}

/// Deserializes a YAML map into a `BTreeMap`, refusing a key written twice (serde's maps
/// keep the last one silently): `#[serde(deserialize_with = "crate::files::unique_keys")]`.
///
/// # Errors
/// `duplicate key `K``, located by the parser.
pub fn unique_keys<'de, D, V>(d: D) -> std::result::Result<BTreeMap<String, V>, D::Error>
where
    D: serde::Deserializer<'de>,
    V: serde::Deserialize<'de>,
{
    struct Unique<V>(std::marker::PhantomData<V>);
    impl<'de, V: serde::Deserialize<'de>> serde::de::Visitor<'de> for Unique<V> {
        type Value = BTreeMap<String, V>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a map")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> std::result::Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((k, v)) = map.next_entry::<String, V>()? {
                if out.contains_key(&k) {
                    return Err(serde::de::Error::custom(format!(
                        "duplicate key `{k}` (each may be given once)"
                    )));
                }
                out.insert(k, v);
            }
            Ok(out)
        }
    }
    d.deserialize_map(Unique(std::marker::PhantomData))
}

/// The values written after `key:` on line `l` (the key plain or quoted, `'key':`, in block
/// or flow style), with their byte offsets; quotes and a leading tag (`!!str`) stripped.
pub(crate) fn key_values(l: &str, key: &str) -> Vec<(usize, String)> {
    values_after(l, &key_patterns(key))
}

/// `key:`, `'key':`, `"key":`.
pub(crate) fn key_patterns(key: &str) -> [String; 3] {
    [
        format!("{key}:"),
        format!("'{key}':"),
        format!("\"{key}\":"),
    ]
}

pub(crate) fn values_after(l: &str, pats: &[String; 3]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for pat in pats {
        let mut from = 0;
        while let Some(at) = l[from..].find(pat.as_str()) {
            let start = from + at;
            from = start + pat.len();
            // A key of its own, not the end of a longer one (`grid:`).
            let before = l[..start].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let rest = &l[from..];
            let end = rest.find([',', '}', '#']).unwrap_or(rest.len());
            let mut v = rest[..end].trim();
            if v.starts_with('!') {
                v = v.split_once(' ').map_or("", |(_, r)| r.trim());
            }
            let v = v.trim_matches(|c| c == '"' || c == '\'');
            out.push((start, v.to_string()));
        }
    }
    out
}

/// The bytes of `path`, at most `limit` of them; `what` names the file's role in errors.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened or read; [`Error::InvalidInput`] when it is
/// larger than `limit`.
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(Error::invalid(
            format!("{what} {}", path.display()),
            format!(
                "is larger than the maximum of {} MiB (not read further)",
                limit >> 20
            ),
        ));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
///
/// # Errors
/// As [`read_bounded`]; [`Error::InvalidInput`] for text that is not UTF-8.
pub fn read_text(path: &Path, limit: u64, what: &str) -> Result<String> {
    String::from_utf8(read_bounded(path, limit, what)?).map_err(|e| {
        Error::invalid(
            format!("{what} {}", path.display()),
            format!("is not UTF-8 text ({e})"),
        )
    })
}

/// The vertices of a mesh file (all its meshes; STL, OBJ, DAE), scaled, checked to make a
/// solid: finite, within [`MAX_LENGTH`](crate::math::MAX_LENGTH), at least four, not flat.
/// Read with [`MAX_MESH_BYTES`] (as are the files it refers to, an OBJ's materials). `link`
/// names the link in errors.
///
/// # Errors
/// [`Error::Io`] when it cannot be read or parsed; [`Error::InvalidInput`] for no solid.
pub(crate) fn mesh_points(
    link: &str,
    path: &Path,
    scale: &crate::math::Vec3,
) -> Result<Vec<crate::math::Vec3>> {
    use crate::math::Vec3;
    let io = |e: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let is_stl = path
        .extension()
        .map(|e| e.eq_ignore_ascii_case("stl"))
        .unwrap_or(false);
    let mut bytes = read_bounded(path, MAX_MESH_BYTES, "mesh")?;
    let bounded = |p: &Path| {
        read_bounded(p, MAX_MESH_BYTES, "mesh").map_err(|e| std::io::Error::other(e.to_string()))
    };
    let scene = if is_stl {
        // A binary STL whose 80-byte header starts with "solid" (common in CAD exports, e.g.
        // example-robot-data's solo_foot.stl) is taken for ASCII by mesh-loader: recognise it
        // by its size (84 + 50 bytes per triangle) and blank the header's first word.
        if bytes.len() >= 84 && bytes.starts_with(b"solid") {
            let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
            if bytes.len() == 84 + 50 * n {
                bytes[..5].copy_from_slice(b"     ");
            }
        }
        mesh_loader::Loader::default()
            .load_stl_from_slice(&bytes, path)
            .map_err(io)?
    } else {
        mesh_loader::Loader::default()
            .load_from_slice_with_reader(&bytes, path, bounded)
            .map_err(io)?
    };
    let pts: Vec<Vec3> = scene
        .meshes
        .iter()
        .flat_map(|m| m.vertices.iter())
        .map(|v| {
            Vec3::new(
                v[0] as f64 * scale.x,
                v[1] as f64 * scale.y,
                v[2] as f64 * scale.z,
            )
        })
        .collect();
    let bad =
        |why: String| Error::invalid(format!("{link} collision mesh {}", path.display()), why);
    let max = crate::math::MAX_LENGTH;
    if pts
        .iter()
        .any(|p| p.iter().any(|v| !v.is_finite()) || p.amax() > max)
    {
        return Err(bad(format!(
            "has vertices that are not finite or (scaled) farther than {max:e} m out"
        )));
    }
    if pts.len() < 4 {
        return Err(bad(format!(
            "has {} vertices: no solid to make a hull of",
            pts.len()
        )));
    }
    // All points (nearly) coplanar or collinear is no solid.
    let lo = pts
        .iter()
        .fold(Vec3::repeat(f64::INFINITY), |a, p| a.inf(p));
    let hi = pts
        .iter()
        .fold(Vec3::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
    let ext = hi - lo;
    if ext.min() <= 1e-9 * ext.max().max(1e-12) {
        return Err(bad(format!(
            "is flat (extent {:.3e} × {:.3e} × {:.3e} m): no solid",
            ext.x, ext.y, ext.z
        )));
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regression_deep_yaml_is_refused_before_parsing() {
        // A 50,000-deep YAML map took 36 s in the parser before it was refused.
        let f = Path::new("deep.yaml");
        let flow = format!("holds: {}1{}\n", "{a: ".repeat(300), "}".repeat(300));
        let e = check_yaml_depth(&flow, f).unwrap_err().to_string();
        assert!(
            e.starts_with("deep.yaml:1:1") && e.contains("256 levels"),
            "{e}"
        );
        let block: String = (0..1100)
            .map(|i| format!("{}a:\n", " ".repeat(i)))
            .collect();
        let e = check_yaml_depth(&block, f).unwrap_err().to_string();
        assert!(
            e.starts_with("deep.yaml:1026:1") && e.contains("block"),
            "{e}"
        );
        // Brackets in quotes and comments do not count; ordinary files pass.
        let ok = format!(
            "a: \"{}\" # {}\nb: [1, 2, {{c: 3}}]\n",
            "[".repeat(400),
            "{".repeat(400)
        );
        assert!(check_yaml_depth(&ok, f).is_ok());
        for file in [
            "holds/lemur_wall.yaml",
            "scenarios/lemur_maneuver.yaml",
            "robots/lemur.yaml",
        ] {
            if let Ok(text) = std::fs::read_to_string(file) {
                assert!(check_yaml_depth(&text, Path::new(file)).is_ok(), "{file}");
            }
        }
    }
}
