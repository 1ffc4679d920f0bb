//! The automatic limb rule over the whole example-robot-data collection (issue 11): the end
//! effectors of every robot against `tests/fixtures/example-robot-data.yaml`, lists written
//! from the robots' documentation. `scripts/test` (the README's test command) fetches the
//! collection's URDFs first; without them this test says so and checks nothing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use climb::Model;
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    version: String,
    robots: BTreeMap<String, Expected>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Expected {
    Limbs(Vec<Vec<String>>),
    Refused { refused: String },
}

fn urdfs(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            urdfs(&p, out);
        } else if p.extension().is_some_and(|x| x == "urdf") {
            out.push(p);
        }
    }
}

#[test]
fn every_example_robot_data_robot_gets_the_limbs_a_roboticist_names() {
    let fixture: Fixture =
        serde_yaml::from_str(include_str!("../fixtures/example-robot-data.yaml")).unwrap();
    let root = std::env::var_os("CLIMB_EXAMPLE_ROBOT_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("target/example-robot-data")
                .join(&fixture.version)
        });
    if !root.join("robots").is_dir() {
        eprintln!(
            "example-robot-data not found in {}: run scripts/fetch-example-robot-data (the \
             README's test command, scripts/test, does)",
            root.display()
        );
        return;
    }
    let mut files = Vec::new();
    urdfs(&root.join("robots"), &mut files);
    files.sort();
    let mut failures = Vec::new();
    let mut seen = 0;
    let mut limbs_checked = 0;
    for file in &files {
        let key = file
            .strip_prefix(root.join("robots"))
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let Some(expected) = fixture.robots.get(&key) else {
            failures.push(format!("{key}: not in the fixture"));
            continue;
        };
        seen += 1;
        let loaded = Model::from_urdf_file(file);
        match (expected, loaded) {
            (Expected::Refused { refused }, Err(e)) => {
                if !e.to_string().contains(refused.as_str()) {
                    failures.push(format!("{key}: refused with '{e}', expected '{refused}'"));
                }
            }
            (Expected::Refused { .. }, Ok(_)) => {
                failures.push(format!("{key}: loaded, expected to be refused"))
            }
            (Expected::Limbs(_), Err(e)) => failures.push(format!("{key}: {e}")),
            (Expected::Limbs(limbs), Ok(model)) => {
                let got: Vec<&str> = model
                    .end_effectors()
                    .iter()
                    .map(|e| model.links()[e.link.idx()].name.as_str())
                    .collect();
                let matched = |g: &str| limbs.iter().filter(|l| l.iter().any(|x| x == g)).count();
                let ok = got.len() == limbs.len()
                    && got.iter().all(|g| matched(g) == 1)
                    && limbs
                        .iter()
                        .all(|l| got.iter().filter(|g| l.iter().any(|x| x == *g)).count() == 1);
                if ok {
                    limbs_checked += limbs.len();
                } else {
                    failures.push(format!("{key}: end effectors {got:?}, expected {limbs:?}"));
                }
            }
        }
    }
    for key in fixture.robots.keys() {
        if !files.iter().any(|f| f.ends_with(key)) {
            failures.push(format!("{key}: in the fixture, not in the collection"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The whole collection was checked: 69 URDFs, 3 refused, 165 limbs.
    assert_eq!((files.len(), seen), (69, 69));
    assert_eq!(limbs_checked, 165);
}
