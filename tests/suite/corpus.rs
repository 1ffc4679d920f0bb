//! Broken and hostile URDFs: each gives its typed error naming the file and element, never a
//! panic, a hang or a silently wrong model; plus a mutation sweep over the bundled robots.

use climb::{Error, Model, UrdfError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::repo;

fn load(name: &str) -> Error {
    let path = repo(&format!("tests/corpus/urdf/{name}.urdf"));
    match Model::from_urdf_file(&path) {
        Ok(m) => panic!(
            "{name}: loaded a model ({} links) from a broken URDF",
            m.links().len()
        ),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&format!("{name}.urdf")),
                "{name}: message does not name the file: {msg}"
            );
            e
        }
    }
}

fn kind(name: &str) -> (UrdfError, Option<usize>) {
    match load(name) {
        Error::Urdf { kind, line, .. } => (kind, line),
        other => panic!("{name}: expected a URDF error, got {other:?}"),
    }
}

#[test]
fn each_broken_urdf_gives_its_typed_error() {
    use UrdfError as U;
    type Case = (&'static str, fn(&U) -> bool);
    let cases: &[Case] = &[
        (
            "missing_parent",
            |e| matches!(e, U::MissingLink { role: "parent", link, .. } if link == "nope"),
        ),
        (
            "missing_child",
            |e| matches!(e, U::MissingLink { role: "child", link, .. } if link == "nope"),
        ),
        (
            "cycle",
            |e| matches!(e, U::SeveralParents { link, .. } if link == "b"),
        ),
        ("cycle_detached", |e| matches!(e, U::Cycle { .. })),
        (
            "self_loop",
            |e| matches!(e, U::Cycle { link } if link == "a"),
        ),
        (
            "several_roots",
            |e| matches!(e, U::SeveralRoots { roots } if roots.contains('c')),
        ),
        (
            "several_parents",
            |e| matches!(e, U::SeveralParents { link, .. } if link == "c"),
        ),
        (
            "duplicate_link",
            |e| matches!(e, U::DuplicateName { kind: "link", name } if name == "a"),
        ),
        (
            "duplicate_joint",
            |e| matches!(e, U::DuplicateName { kind: "joint", name } if name == "j"),
        ),
        (
            "nan_origin",
            |e| matches!(e, U::NonFinite { attribute, element, .. } if attribute == "xyz" && element.contains("joint 'j'")),
        ),
        (
            "inf_mass",
            |e| matches!(e, U::NonFinite { attribute, element, .. } if attribute == "value" && element.contains("link 'a'")),
        ),
        (
            "garbage_in_vector",
            |e| matches!(e, U::NonFinite { value, .. } if value.contains("abc")),
        ),
        (
            "short_vector",
            |e| matches!(e, U::NonFinite { value, .. } if value == "0 1"),
        ),
        (
            "zero_axis",
            |e| matches!(e, U::ZeroAxis { joint } if joint == "j"),
        ),
        (
            "negative_mass",
            |e| matches!(e, U::NegativeMass { link, mass } if link == "a" && *mass == -1.0),
        ),
        (
            "inertia_not_psd",
            |e| matches!(e, U::BadInertia { link, .. } if link == "a"),
        ),
        (
            "inertia_indefinite_offdiag",
            |e| matches!(e, U::BadInertia { link, .. } if link == "a"),
        ),
        (
            "mimic_missing",
            |e| matches!(e, U::BadMimic { target, why: "does not exist", .. } if target == "ghost"),
        ),
        (
            "mimic_fixed",
            |e| matches!(e, U::BadMimic { target, why: "is fixed", .. } if target == "f"),
        ),
        ("mimic_cycle", |e| {
            matches!(
                e,
                U::BadMimic {
                    why: "forms a mimic cycle",
                    ..
                }
            )
        }),
        ("xacro", |e| matches!(e, U::Xacro)),
        ("xacro_substitution", |e| matches!(e, U::Xacro)),
        ("truncated", |e| matches!(e, U::Xml(_))),
        ("not_xml", |e| matches!(e, U::Xml(_))),
        ("empty", |e| matches!(e, U::Xml(_))),
        ("binary", |e| matches!(e, U::Xml(_))),
        (
            "wrong_root",
            |e| matches!(e, U::Xml(m) if m.contains("sdf")),
        ),
        ("no_links", |e| matches!(e, U::NoLinks)),
        ("deep_nesting", |e| matches!(e, U::TooDeep(_))),
        (
            "entity_bomb",
            |e| matches!(e, U::Xml(m) if m.contains("entity")),
        ),
        (
            "spherical",
            |e| matches!(e, U::Unsupported { joint, .. } if joint == "j"),
        ),
        (
            "floating_in_middle",
            |e| matches!(e, U::Unsupported { joint, .. } if joint == "j2"),
        ),
        (
            "lower_above_upper",
            |e| matches!(e, U::BadLimit { joint, .. } if joint == "j"),
        ),
        (
            "negative_effort",
            |e| matches!(e, U::BadLimit { joint, .. } if joint == "j"),
        ),
        (
            "missing_joint_type",
            |e| matches!(e, U::Schema(m) if m == "joint 'j': missing attribute 'type'"),
        ),
        (
            "unknown_joint_type",
            |e| matches!(e, U::Schema(m) if m.starts_with("joint 'j': type \"hinge\" is not")),
        ),
        (
            "joint_without_parent",
            |e| matches!(e, U::Schema(m) if m.starts_with("joint 'j': missing <parent")),
        ),
        (
            "box_without_size",
            |e| matches!(e, U::Schema(m) if m == "link 'b' <collision> <geometry> <box>: missing attribute 'size'"),
        ),
        (
            "duplicate_geometry",
            |e| matches!(e, U::Schema(m) if m.starts_with("link 'b' <collision>: a second <geometry> (the first is on line 6)")),
        ),
        (
            "geometry_without_shape",
            |e| matches!(e, U::Schema(m) if m.starts_with("link 'b' <collision> <geometry>: no shape")),
        ),
        (
            "limit_without_velocity",
            |e| matches!(e, U::Schema(m) if m.starts_with("joint 'j' <limit>: missing attribute 'velocity'")),
        ),
        (
            "inertial_without_inertia",
            |e| matches!(e, U::Schema(m) if m.starts_with("link 'b' <inertial>: missing <inertia>")),
        ),
    ];
    let files = std::fs::read_dir(repo("tests/corpus/urdf"))
        .unwrap()
        .count();
    assert_eq!(
        files,
        cases.len(),
        "every corpus file has a case and vice versa"
    );
    for (name, ok) in cases {
        let (k, _) = kind(name);
        assert!(ok(&k), "{name}: unexpected error {k:?} ({k})");
    }
}

#[test]
fn errors_carry_the_line_of_the_element() {
    assert_eq!(kind("zero_axis").1, Some(5));
    assert_eq!(kind("duplicate_link").1, Some(4));
    assert_eq!(kind("missing_parent").1, Some(5));
    // Regression (#10): what urdf-rs used to refuse without a line now has one.
    for (name, line) in [
        ("missing_joint_type", 5),
        ("unknown_joint_type", 5),
        ("joint_without_parent", 5),
        ("box_without_size", 5),
        ("duplicate_geometry", 7),
        ("geometry_without_shape", 5),
        ("limit_without_velocity", 6),
        ("inertial_without_inertia", 4),
    ] {
        assert_eq!(kind(name).1, Some(line), "{name}");
    }
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let e = Model::from_urdf_file("robots/no_such_robot.urdf").unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    assert!(e.to_string().contains("no_such_robot.urdf"));
}

#[test]
fn mutated_robots_never_panic() {
    // Truncations, byte flips and deleted spans of the bundled URDFs: every one loads or
    // fails with an error; none panics.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for robot in ["robots/lemur.urdf", "robots/free_flyer.urdf"] {
        let text = std::fs::read(repo(robot)).unwrap();
        for i in 0..150 {
            let mut t = text.clone();
            match i % 3 {
                0 => t.truncate(rng.random_range(0..t.len())),
                1 => {
                    for _ in 0..4 {
                        let k = rng.random_range(0..t.len());
                        t[k] = b"<>\"/= 0-9.eaz"[rng.random_range(0..13)];
                    }
                }
                _ => {
                    let a = rng.random_range(0..t.len());
                    let b = (a + rng.random_range(1..200)).min(t.len());
                    t.drain(a..b);
                }
            }
            let s = String::from_utf8_lossy(&t).to_string();
            let r = std::panic::catch_unwind(|| {
                Model::from_urdf_str(&s, &Default::default()).map(|m| m.nv())
            });
            assert!(r.is_ok(), "{robot} mutation {i} panicked");
        }
    }
}

#[test]
fn ten_thousand_links_load() {
    // A 10,000-link chain (with branches) loads; the time is measured by `cargo bench`.
    let text = crate::common::gen::random_urdf(5, 10_000, crate::common::gen::Root::Free);
    let m = Model::from_urdf_str(&text, &Default::default()).unwrap();
    assert_eq!(m.links().len(), 10_000);
}
