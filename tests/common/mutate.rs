//! A structure-aware mutator for climb's inputs: it edits real files (the bundled URDFs, hold
//! sets and scenarios) the way a hostile or careless user would, so that most cases get past
//! the parser and reach the model, the force program and the simulator. Deterministic for a
//! seed.
//!
//! URDF: a number (or one component of a vector) becomes NaN, ±inf, ±1e308, −0, a denormal, a
//! negative, garbage or a wrong count; an attribute is dropped; an element (a line) is
//! duplicated, dropped or moved; a joint type is swapped; a link reference is pointed at
//! another link; names collide; the text is truncated or has bytes flipped.
//! YAML: numbers as above plus YAML's own (`.nan`, `.inf`, `0x1`, `~`, a string, a list);
//! lines dropped, duplicated, swapped or re-indented; list items duplicated; values moved
//! between keys; truncation and byte flips. Arguments: values replaced by hostile ones, flags
//! dropped, repeated or made up.

use rand::seq::IndexedRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Numbers a hostile file writes, in URDF's plain text.
const XML_NUMBERS: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e400",
    "-0",
    "0",
    "4.9e-324",
    "-1",
    "-1e3",
    "1e20",
    "1e-20",
    "",
    "abc",
    "1 2",
    "0x10",
    "+1",
    "1e",
    "3.14159265358979323846264338327950",
];

/// Numbers (and not-numbers) a hostile YAML file writes.
const YAML_NUMBERS: &[&str] = &[
    ".nan",
    ".inf",
    "-.inf",
    "1e308",
    "-1e308",
    "1e400",
    "-0",
    "0",
    "4.9e-324",
    "-1",
    "-1e3",
    "1e20",
    "1e-20",
    "0x1",
    "0o7",
    "~",
    "null",
    "\"1\"",
    "[]",
    "{}",
    "[1, 2]",
    "abc",
    "true",
    "99999999999999999999999",
    "1_000",
    "",
];

const JOINT_TYPES: &[&str] = &[
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "hinge",
    "",
];

/// Values for command-line flags.
pub const ARG_VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "-0",
    "0",
    "-1",
    "",
    "abc",
    "1,2",
    "1,2,3,4,5,6,7",
    "x=1",
    "=1",
    "fl_elbow=nan",
    "fl_elbow=1e308",
    "nope=1",
    "a,b,c",
    ",,,",
    "0,0,0,0,0,0",
    "1e308,0,0,0,0,0",
    "0,0,0,nan,0,0",
];

/// The byte spans of the numbers in `text`: maximal runs of number characters that start
/// with a digit (or a sign or point before one) and are not part of a word.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = (b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+' | b'.')
                && b.get(i + 1).is_some_and(|c| c.is_ascii_digit())))
            && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'));
        if starts {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_digit() || matches!(b[j], b'.' | b'e' | b'E')) {
                j += 1;
                if matches!(b[j - 1], b'e' | b'E') && j < b.len() && matches!(b[j], b'-' | b'+') {
                    j += 1;
                }
            }
            if j >= b.len() || !(b[j].is_ascii_alphabetic() || b[j] == b'_') {
                out.push((i, j));
            }
            i = j;
        } else if b[i].is_ascii_alphanumeric() || b[i] == b'_' {
            // A word (`fl_link2`, `v1.0`): no number inside it.
            while i < b.len() && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'_' | b'.')) {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    out
}

fn replace_span(text: &str, (a, b): (usize, usize), with: &str) -> String {
    format!("{}{with}{}", &text[..a], &text[b..])
}

/// Attribute spans `key="value"` (value span) of an XML text, with the key.
fn attribute_spans(text: &str) -> Vec<(String, usize, usize, usize)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find("=\"") {
        let eq = from + at;
        let vstart = eq + 2;
        let Some(len) = text[vstart..].find('"') else {
            break;
        };
        let kstart = text[..eq]
            .rfind(|c: char| c.is_whitespace())
            .map_or(0, |k| k + 1);
        out.push((text[kstart..eq].to_string(), kstart, vstart, vstart + len));
        from = vstart + len + 1;
    }
    out
}

/// Values of `name="…"` attributes in a URDF (link names, joint names).
fn names(text: &str) -> Vec<String> {
    attribute_spans(text)
        .into_iter()
        .filter(|(k, ..)| k == "name" || k == "link")
        .map(|(_, _, a, b)| text[a..b].to_string())
        .collect()
}

fn lines_op(rng: &mut ChaCha8Rng, text: &str) -> String {
    let mut lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return text.to_string();
    }
    let i = rng.random_range(0..lines.len());
    match rng.random_range(0..3) {
        0 => {
            lines.remove(i);
        }
        1 => lines.insert(i, lines[i]),
        _ => {
            let j = rng.random_range(0..lines.len());
            lines.swap(i, j);
        }
    }
    let mut s = lines.join("\n");
    s.push('\n');
    s
}

fn bytes_op(rng: &mut ChaCha8Rng, text: &str, alphabet: &[u8]) -> String {
    let mut b = text.as_bytes().to_vec();
    if b.is_empty() {
        return text.to_string();
    }
    if rng.random_bool(0.5) {
        b.truncate(rng.random_range(0..b.len()));
    } else {
        for _ in 0..rng.random_range(1..5) {
            let k = rng.random_range(0..b.len());
            b[k] = *alphabet.choose(rng).unwrap();
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// One to three structure-aware edits of a URDF text.
pub fn urdf(rng: &mut ChaCha8Rng, text: &str) -> String {
    let mut s = text.to_string();
    for _ in 0..rng.random_range(1..=3) {
        s = match rng.random_range(0..10) {
            0..=2 => {
                let spans = number_spans(&s);
                match spans.choose(rng) {
                    Some(&sp) => replace_span(&s, sp, XML_NUMBERS.choose(rng).unwrap()),
                    None => s,
                }
            }
            3 => {
                // Drop an attribute.
                let attrs = attribute_spans(&s);
                match attrs.choose(rng) {
                    Some((_, k, _, e)) => format!("{}{}", &s[..*k], &s[e + 1..]),
                    None => s,
                }
            }
            4 => {
                // Swap a joint type.
                let attrs = attribute_spans(&s);
                let types: Vec<_> = attrs.iter().filter(|(k, ..)| k == "type").collect();
                match types.choose(rng) {
                    Some((_, _, a, b)) => {
                        replace_span(&s, (*a, *b), JOINT_TYPES.choose(rng).unwrap())
                    }
                    None => s,
                }
            }
            5 => {
                // Point a name or link reference at another name.
                let attrs = attribute_spans(&s);
                let refs: Vec<_> = attrs
                    .iter()
                    .filter(|(k, ..)| k == "link" || k == "name" || k == "joint")
                    .collect();
                let pool = names(&s);
                match (refs.choose(rng), pool.choose(rng)) {
                    (Some((_, _, a, b)), Some(n)) => replace_span(&s, (*a, *b), n),
                    _ => s,
                }
            }
            6 | 7 => lines_op(rng, &s),
            _ => bytes_op(rng, &s, b"<>\"/= 0123456789.-eaz\n&;!?"),
        };
    }
    s
}

/// One to three structure-aware edits of a YAML text.
pub fn yaml(rng: &mut ChaCha8Rng, text: &str) -> String {
    let mut s = text.to_string();
    for _ in 0..rng.random_range(1..=3) {
        s = match rng.random_range(0..10) {
            0..=3 => {
                let spans = number_spans(&s);
                match spans.choose(rng) {
                    Some(&sp) => replace_span(&s, sp, YAML_NUMBERS.choose(rng).unwrap()),
                    None => s,
                }
            }
            4 | 5 => lines_op(rng, &s),
            6 => {
                // Re-indent a line.
                let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
                if !lines.is_empty() {
                    let i = rng.random_range(0..lines.len());
                    if rng.random_bool(0.5) {
                        lines[i] = format!("  {}", lines[i]);
                    } else {
                        lines[i] = lines[i].trim_start().to_string();
                    }
                }
                lines.join("\n") + "\n"
            }
            7 => {
                // Move a value from one key to another.
                let vals: Vec<(usize, usize)> = s
                    .match_indices(": ")
                    .map(|(i, _)| {
                        let a = i + 2;
                        let e = s[a..].find('\n').map_or(s.len(), |k| a + k);
                        (a, e)
                    })
                    .collect();
                match (vals.choose(rng), vals.choose(rng)) {
                    (Some(&(a, b)), Some(&(c, d))) => {
                        let v = s[c..d].to_string();
                        replace_span(&s, (a, b), &v)
                    }
                    _ => s,
                }
            }
            _ => bytes_op(rng, &s, b"-:[]{},#'\" 0123456789.\n&*!|>%@`"),
        };
    }
    s
}

/// One or two edits of a command line (`args[0]` is the verb and is kept).
pub fn args(rng: &mut ChaCha8Rng, args: &[String]) -> Vec<String> {
    let mut a = args.to_vec();
    for _ in 0..rng.random_range(1..=2) {
        if a.len() < 2 {
            break;
        }
        let i = rng.random_range(1..a.len());
        match rng.random_range(0..6) {
            0..=2 => a[i] = ARG_VALUES.choose(rng).unwrap().to_string(),
            3 => {
                a.remove(i);
            }
            4 => {
                let v = a[i].clone();
                a.insert(i, v);
            }
            _ => a.insert(
                i,
                [
                    "--bogus",
                    "--",
                    "-",
                    "--json",
                    "--q",
                    "--base",
                    "--torque-limit",
                ]
                .choose(rng)
                .unwrap()
                .to_string(),
            ),
        }
    }
    a
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_numbers_not_words() {
        let s = r#"<origin xyz="0.1 -2 3e-4" rpy="0 0 .5"/> fl_link2 v1.0"#;
        let found: Vec<&str> = super::number_spans(s)
            .into_iter()
            .map(|(a, b)| &s[a..b])
            .collect();
        assert_eq!(found, vec!["0.1", "-2", "3e-4", "0", "0", ".5"]);
    }
}
