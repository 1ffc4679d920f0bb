//! Fuzzing that stays (#10): structure-aware mutations (`common::mutate`) of the bundled
//! robots, hold sets and scenarios, fed to the loaders, the library and the `climb` binary,
//! with a fixed seed. The invariants, on every case:
//! - no panic (in process: `catch_unwind`; the binary: exit 0, 1, 2 or 3, never 101 or a
//!   signal) and no hang (a time limit per case);
//! - a refusal is one line naming where: a URDF error has its line, a YAML error its line;
//!   the binary's exit 2 is one `climb: error: …` line;
//! - exit 0 and 1 print only finite numbers (`null` only where the README says "not
//!   applicable"), and a feasible stance's forces are inside their cones, its torques within
//!   their limits, its balance exact.
//!
//! `CLIMB_FUZZ_CASES=N` multiplies the number of cases (default 1: about half a minute in the
//! debug suite); `CLIMB_FUZZ_SEED=S` changes the seed. The README gives the longer run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use climb::check::{check, CheckSettings, Verdict};
use climb::control::{Command as Cmd, Controller, State};
use climb::sim::{cfc_controller, joint_controller, Scenario};
use climb::{update_kinematics, Data, Error, HoldSet, Model, Stance, Vec3};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

use crate::common::{mutate, repo};

fn scale() -> usize {
    std::env::var("CLIMB_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

fn rng(target: u64) -> ChaCha8Rng {
    let seed: u64 = std::env::var("CLIMB_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(1000) + target)
}

/// Runs `f` on a case, failing with the case's input saved when it panics or is slow.
fn guarded<R>(what: &str, input: &str, limit: Duration, f: impl FnOnce() -> R) -> R {
    let t = Instant::now();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    let dt = t.elapsed();
    let save = || {
        let p = std::env::temp_dir().join(format!("climb-fuzz-case-{}.txt", std::process::id()));
        std::fs::write(&p, input).ok();
        p
    };
    match r {
        Ok(v) if dt <= limit => v,
        Ok(_) => panic!(
            "{what}: took {dt:?} (limit {limit:?}); input in {}",
            save().display()
        ),
        Err(_) => panic!("{what}: panicked; input in {}", save().display()),
    }
}

/// A refusal is one line, and says where.
fn assert_located(what: &str, e: &Error, input: &str) {
    let msg = e.to_string();
    assert!(
        !msg.contains('\n'),
        "{what}: a message of several lines: {msg}\n{input}"
    );
    match e {
        Error::Urdf { line, .. } => {
            assert!(
                line.is_some(),
                "{what}: URDF error without a line: {msg}\n{input}"
            )
        }
        // A missing key has no line of its own.
        Error::Yaml {
            location, message, ..
        } => assert!(
            location.is_some() || message.contains("missing"),
            "{what}: YAML error without a line: {msg}\n{input}"
        ),
        _ => {}
    }
}

fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

#[test]
fn fuzz_urdf_loader_and_kinematics() {
    let mut rng = rng(1);
    let sources: Vec<String> = ["robots/lemur.urdf", "robots/free_flyer.urdf"]
        .iter()
        .map(|p| std::fs::read_to_string(repo(p)).unwrap())
        .chain([crate::common::gen::random_urdf(
            3,
            12,
            crate::common::gen::Root::Free,
        )])
        .collect();
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..400 * scale() {
        let src = sources.choose(&mut rng).unwrap();
        let text = mutate::urdf(&mut rng, src);
        let what = format!("URDF case {case}");
        guarded(&what, &text, Duration::from_secs(5), || {
            match Model::from_urdf_str(&text, &Default::default()) {
                Err(e) => {
                    refused += 1;
                    assert_located(&what, &e, &text);
                }
                Ok(m) => {
                    loaded += 1;
                    // The model at rest: kinematics finite or an error naming the quantity.
                    let mut d = Data::new(&m);
                    let q = vec![0.0; m.nq()];
                    let g = Vec3::new(0.0, 0.0, -9.81);
                    if update_kinematics(&m, &mut d, &m.default_base_pose, &q, &g).is_ok() {
                        if let Err(e) = d.check_finite(&m, false) {
                            assert!(!e.to_string().contains('\n'));
                        }
                    }
                    let _ = climb::collision::CollisionModel::new(&m, &Default::default());
                }
            }
        });
    }
    // The mutator reaches the model, not only the parser.
    assert!(
        loaded > 40 && refused > 40,
        "loaded {loaded}, refused {refused}"
    );
}

/// Hold-set YAML paired with the robot it is for.
fn hold_sources() -> Vec<(Model, String)> {
    let lemur = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let ff = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    let read = |p: &str| std::fs::read_to_string(repo(p)).unwrap();
    vec![
        (lemur.clone(), read("holds/lemur_wall.yaml")),
        (lemur, read("holds/flat.yaml")),
        (ff, read("holds/chimney.yaml")),
    ]
}

/// The documented limits of a feasible report, from its numbers alone.
fn assert_feasible_report_valid(what: &str, r: &climb::check::CheckReport) {
    assert!(
        r.equilibrium_residual < 1e-6,
        "{what}: residual {}",
        r.equilibrium_residual
    );
    for c in &r.contacts {
        assert!(finite(c.force.as_slice()), "{what}: force {:?}", c.force);
        if let Some(u) = c.friction_usage {
            assert!(
                u.is_finite() && u <= 1.0 + 1e-6,
                "{what}: friction usage {u}"
            );
        }
    }
    for j in &r.joints {
        assert!(j.torque.is_finite(), "{what}: torque of {}", j.name);
        if let Some(l) = j.limit {
            assert!(
                j.torque.abs() <= l * (1.0 + 1e-6) + 1e-9,
                "{what}: {} {} > {l}",
                j.name,
                j.torque
            );
        }
    }
}

#[test]
fn fuzz_hold_set_loader_and_check() {
    let mut rng = rng(2);
    let sources = hold_sources();
    let (mut checked, mut refused) = (0, 0);
    for case in 0..150 * scale() {
        let (model, text) = sources.choose(&mut rng).unwrap();
        let text = mutate::yaml(&mut rng, text);
        let what = format!("hold-set case {case}");
        guarded(&what, &text, Duration::from_secs(20), || {
            let set = match HoldSet::from_yaml(&text, Path::new("fuzz.yaml")) {
                Err(e) => {
                    refused += 1;
                    return assert_located(&what, &e, &text);
                }
                Ok(s) => s,
            };
            for spec in set.stances.clone() {
                let stance = match Stance::from_spec(model, &set, &spec, &Default::default()) {
                    Ok(s) => s,
                    Err(e) => {
                        assert_located(&what, &e, &text);
                        continue;
                    }
                };
                checked += 1;
                if let Ok(r) = check(model, &set, &stance, &CheckSettings::default()) {
                    if r.verdict == Verdict::Feasible {
                        assert_feasible_report_valid(&what, &r);
                    }
                }
            }
        });
    }
    assert!(
        checked > 25 && refused > 20,
        "checked {checked}, refused {refused}"
    );
}

/// A scenario's text with its robot and holds paths made absolute (the mutated copy lives
/// elsewhere).
fn scenario_source(name: &str) -> String {
    let p = repo(name);
    let dir = p.parent().unwrap().to_path_buf();
    std::fs::read_to_string(&p)
        .unwrap()
        .lines()
        .map(|l| match l.split_once(": ") {
            Some((k @ ("robot" | "holds"), v)) if !v.trim().is_empty() => {
                format!("{k}: {}", dir.join(v.trim()).display())
            }
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The bundled scenarios (and the corpus's disturbed one), paths made absolute.
fn scenario_sources() -> Vec<String> {
    [
        "scenarios/lemur_maneuver.yaml",
        "scenarios/free_flyer_chimney.yaml",
        "tests/corpus/scenarios_ok/lemur_disturbed.yaml",
    ]
    .iter()
    .map(|s| scenario_source(s))
    .collect()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("climb-fuzz-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fuzz_scenario_loader_and_controllers() {
    let mut rng = rng(3);
    let sources = scenario_sources();
    let dir = temp_dir("scenario");
    let file = dir.join("scenario.yaml");
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..80 * scale() {
        let src = sources.choose(&mut rng).unwrap();
        let text = mutate::yaml(&mut rng, src);
        std::fs::write(&file, &text).unwrap();
        let what = format!("scenario case {case}");
        guarded(&what, &text, Duration::from_secs(20), || {
            let sc = match Scenario::from_file(&file) {
                Err(e) => {
                    refused += 1;
                    return assert_located(&what, &e, &text);
                }
                Ok(sc) => sc,
            };
            loaded += 1;
            // A short run of each controller: finite results, never a panic.
            let Ok(sc) = sc.with_duration(0.02) else {
                return;
            };
            for kind in [
                climb::sim::ControllerKind::Cfc,
                climb::sim::ControllerKind::Joint,
            ] {
                if let Ok(r) = climb::sim::simulate_named(&sc, kind, &mut |_| {}) {
                    let nums = [
                        r.duration,
                        r.progress,
                        r.max_tracking_error,
                        r.rms_tracking_error,
                        r.peak_torque_ratio,
                        r.peak_demand_ratio,
                    ];
                    assert!(finite(&nums) || r.stopped.is_some(), "{what}: {nums:?}");
                }
            }
        });
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        loaded >= 5 && refused > 10,
        "loaded {loaded}, refused {refused}"
    );
}

#[test]
fn fuzz_library_api_with_hostile_numbers() {
    // Kinematics, dynamics and both controllers fed NaN, ±inf, huge and wrong-sized states:
    // errors or safe torques within the limits, never a panic.
    let mut rng = rng(4);
    let sc = Scenario::from_file(repo("scenarios/lemur_maneuver.yaml")).unwrap();
    let m = &sc.model;
    let hostile = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e308,
        -1e308,
        1e150,
        -0.0,
        5e-324,
    ];
    let value = |rng: &mut ChaCha8Rng, x: f64| {
        if rng.random_bool(0.2) {
            *hostile.choose(rng).unwrap()
        } else {
            x
        }
    };
    let mut cfc = cfc_controller(&sc).unwrap();
    let mut joint = joint_controller(&sc).unwrap();
    let limits = m.torque_limits(sc.torque_limit);
    let g = Vec3::new(0.0, 0.0, -9.81);
    for case in 0..300 * scale() {
        let n_q = if rng.random_bool(0.05) {
            m.nq() + 1
        } else {
            m.nq()
        };
        let n_v = if rng.random_bool(0.05) {
            m.nv().saturating_sub(1)
        } else {
            m.nv()
        };
        let q: Vec<f64> = (0..n_q)
            .map(|i| value(&mut rng, sc.stance.q.get(i).copied().unwrap_or(0.0)))
            .collect();
        let v: Vec<f64> = (0..n_v).map(|_| value(&mut rng, 0.0)).collect();
        let mut base = sc.stance.base;
        base.translation.vector.x = value(&mut rng, base.translation.vector.x);
        let state = State {
            time: value(&mut rng, 0.5),
            base,
            q: q.clone(),
            v: v.clone(),
            forces: Vec::new(),
        };
        let what = format!("library case {case}");
        guarded(&what, &format!("{state:?}"), Duration::from_secs(5), || {
            let mut d = Data::new(m);
            if update_kinematics(m, &mut d, &base, &q, &g).is_ok() {
                let _ = d.check_finite(m, false);
                climb::mass_matrix(m, &mut d);
                let _ = climb::bias_forces(m, &mut d, &v, &g);
            }
            for c in [&mut cfc as &mut dyn Controller, &mut joint] {
                let mut cmd = Cmd::new(if rng.random_bool(0.05) { 1 } else { m.nq() });
                c.step(&state, &mut cmd);
                assert_eq!(cmd.tau.len(), m.nq(), "{what}");
                for (t, l) in cmd.tau.iter().zip(&limits) {
                    assert!(t.is_finite(), "{what}: {} torque {t}", c.name());
                    if let Some(l) = l {
                        assert!(
                            t.abs() <= *l + 1e-12,
                            "{what}: {} torque {t} > {l}",
                            c.name()
                        );
                    }
                }
                if !state.is_valid(m.nq(), m.nv()) {
                    assert!(
                        cmd.degraded,
                        "{what}: {} acted on an invalid state",
                        c.name()
                    );
                }
            }
        });
    }
}

/// What the `climb` binary did with one command line.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    took: Duration,
}

fn run_climb(args: &[String], limit: Duration) -> Run {
    let t = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_climb"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Drain the pipes on threads so that a large output cannot block the child.
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let to = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let te = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let code = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st.code();
        }
        if t.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            break Some(-1);
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Run {
        code,
        stdout: to.join().unwrap(),
        stderr: te.join().unwrap(),
        took: t.elapsed(),
    }
}

/// JSON paths whose value is `null` (`a.b[].c`).
fn nulls(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(path.to_string()),
        Value::Array(a) => a.iter().for_each(|x| nulls(x, &format!("{path}[]"), out)),
        Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| nulls(x, &format!("{path}.{k}"), out)),
        _ => {}
    }
}

/// The `null`s the README documents as "not applicable", per verb.
fn null_allowed(verb: &str, path: &str) -> bool {
    let last = path.rsplit('.').next().unwrap_or("");
    let parent = path.rsplit_once('.').map_or("", |x| x.0);
    match verb {
        "check" => {
            matches!(
                last,
                "objective"
                    | "torque_term"
                    | "centering_term"
                    | "friction_margin"
                    | "min_max_torque_ratio"
                    | "friction_usage"
                    | "min_distance"
                    | "equilibrium_residual"
                    | "solver_message"
                    | "needed_mu"
                    | "mu"
                    | "friction_scale_needed"
                    | "adhesion_needed"
                    | "center_of_pressure"
                    | "force"
                    | "normal_force"
                    | "tangential_force"
            ) || parent.ends_with("torque_usage")
                || parent.ends_with("torque_limits")
        }
        // Unbounded joint limits.
        "robot" => matches!(last, "lower" | "upper" | "velocity" | "effort"),
        "collide" => matches!(last, "min_distance" | "closest" | "stance"),
        // (A run that did not diverge, a climb that did not stop, a limb not yet measured, a
        // slip in a run that is not a climb.)
        "sim" => {
            last == "stopped"
                || last == "missed"
                || (last == "distance" && parent.ends_with("missed"))
                || (last == "during" && parent.ends_with("slips[]"))
        }
        _ => false,
    }
}

/// Checks one run of the binary against the invariants; `feasible_json` is the document
/// of a `check --json` that said feasible.
fn assert_run_ok(what: &str, verb: &str, json: bool, r: &Run) {
    let code = r.code.unwrap_or(-9);
    assert!(
        matches!(code, 0..=3),
        "{what}: exit {code} (signal, panic or timeout after {:?}); stderr: {}",
        r.took,
        r.stderr
    );
    if code == 2 {
        let lines: Vec<&str> = r.stderr.lines().collect();
        assert!(
            lines.len() == 1 && lines[0].starts_with("climb: error: ") && lines[0].len() > 20,
            "{what}: exit 2 must say one line: {:?}",
            r.stderr
        );
    }
    if code > 1 {
        return;
    }
    if !json {
        // (The sim's first line echoes the scenario's description, the user's own text.)
        for line in r.stdout.lines().filter(|l| !l.starts_with("scenario ")) {
            for bad in ["NaN", "inf "] {
                assert!(
                    !line.contains(bad),
                    "{what}: '{bad}' in the output:\n{}",
                    r.stdout
                );
            }
        }
        return;
    }
    let doc: Value = serde_json::from_str(r.stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "{what}: stdout is not one JSON document ({e}): {}",
            r.stdout
        )
    });
    let mut found = Vec::new();
    nulls(&doc, "", &mut found);
    for p in &found {
        assert!(null_allowed(verb, p), "{what}: null at {p}: {}", r.stdout);
    }
    if verb == "check" && doc["feasible"] == Value::Bool(true) {
        for c in doc["contacts"].as_array().unwrap() {
            if let Some(u) = c["friction_usage"].as_f64() {
                assert!(u <= 1.0 + 1e-6, "{what}: friction usage {u}");
            }
        }
        for (j, u) in doc["torque_usage"].as_object().unwrap() {
            if let Some(u) = u.as_f64() {
                assert!(u <= 1.0 + 1e-6, "{what}: torque usage of {j} {u}");
            }
        }
        let res = doc["equilibrium_residual"].as_f64().unwrap();
        assert!(res < 1e-6, "{what}: residual {res}");
    }
}

#[test]
fn fuzz_the_binary_end_to_end() {
    // Mutated files and mutated command lines through every verb of the release contract.
    let mut rng = rng(5);
    let dir = temp_dir("cli");
    let s = |p: &Path| p.display().to_string();
    let urdfs = [
        (repo("robots/lemur.urdf"), "fl_elbow"),
        (repo("robots/free_flyer.urdf"), "l_shoulder"),
    ];
    let lemur_holds = [repo("holds/lemur_wall.yaml"), repo("holds/flat.yaml")];
    let stances = ["feasible", "overloaded", "three_limbs", "wall", "stand"];
    let scenarios = scenario_sources();
    for case in 0..120 * scale() {
        let what = format!("binary case {case}");
        // Inputs: the bundled file or a mutation of it.
        let (urdf, joint) = urdfs.choose(&mut rng).unwrap().clone();
        let urdf = if rng.random_bool(0.3) {
            let p = dir.join(format!("r{case}.urdf"));
            let t = std::fs::read_to_string(&urdf).unwrap();
            std::fs::write(&p, mutate::urdf(&mut rng, &t)).unwrap();
            p
        } else {
            urdf
        };
        let holds = lemur_holds.choose(&mut rng).unwrap().clone();
        let holds = if rng.random_bool(0.4) {
            let p = dir.join(format!("h{case}.yaml"));
            let t = std::fs::read_to_string(&holds).unwrap();
            std::fs::write(&p, mutate::yaml(&mut rng, &t)).unwrap();
            p
        } else {
            holds
        };
        let json = rng.random_bool(0.7);
        let verb = *[
            "robot",
            "kinematics",
            "check",
            "check",
            "check",
            "collide",
            "sim",
        ]
        .choose(&mut rng)
        .unwrap();
        let mut args: Vec<String> = match verb {
            "robot" => vec!["robot".into(), s(&urdf)],
            "kinematics" => {
                let mut a = vec![
                    "kinematics".into(),
                    s(&urdf),
                    "--q".into(),
                    format!("{joint}=0.3"),
                ];
                if rng.random_bool(0.5) {
                    a.extend(["--dynamics".into(), "--base".into(), "0,0,0.1,0,0,0".into()]);
                }
                a
            }
            "check" => {
                let mut a = vec![
                    "check".into(),
                    repo("robots/lemur.urdf").display().to_string(),
                    s(&holds),
                    "--stance".into(),
                    stances.choose(&mut rng).unwrap().to_string(),
                ];
                let extra: &[&[&str]] = &[
                    &[],
                    &["--objective", "min_max_torque_ratio"],
                    &["--objective", "max_friction_margin"],
                    &["--solver", "simplex"],
                    &["--cone", "exact"],
                    &["--torque-limit", "2"],
                    &["--centering", "0.1"],
                ];
                a.extend(
                    extra
                        .choose(&mut rng)
                        .unwrap()
                        .iter()
                        .map(|x| x.to_string()),
                );
                a
            }
            "collide" => vec!["collide".into(), s(&urdf), "--holds".into(), s(&holds)],
            _ => {
                let p = dir.join(format!("s{case}.yaml"));
                let t = scenarios.choose(&mut rng).unwrap();
                let t = if rng.random_bool(0.5) {
                    mutate::yaml(&mut rng, t)
                } else {
                    t.clone()
                };
                std::fs::write(&p, t).unwrap();
                let c = *["cfc", "joint"].choose(&mut rng).unwrap();
                vec![
                    "sim".into(),
                    s(&p),
                    "--controller".into(),
                    c.into(),
                    "--duration".into(),
                    "0.02".into(),
                ]
            }
        };
        if json {
            args.push("--json".into());
        }
        if rng.random_bool(0.3) {
            args = mutate::args(&mut rng, &args);
        }
        let r = run_climb(&args, Duration::from_secs(60));
        let json = args.iter().any(|a| a == "--json");
        assert_run_ok(&format!("{what}: climb {}", args.join(" ")), verb, json, &r);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn fuzz_library_check_with_hostile_holds_settings_and_stances() {
    // The check through the library, with what the YAML loader would refuse written straight
    // into the structures (a hold's μ, normal, position, limits; the settings; the stance):
    // an error or a verdict, never a panic, and a feasible verdict only with valid numbers.
    use climb::check::Objective;
    use climb::statics::{ConeMode, Method};
    let mut rng = rng(6);
    let model = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let wall = HoldSet::from_file(repo("holds/lemur_wall.yaml")).unwrap();
    let hostile = [
        f64::NAN,
        f64::INFINITY,
        -1.0,
        0.0,
        1e308,
        1e-300,
        -0.0,
        5e-324,
    ];
    let pick = |rng: &mut ChaCha8Rng, x: f64| {
        if rng.random_bool(0.3) {
            *hostile.choose(rng).unwrap()
        } else {
            x
        }
    };
    for case in 0..40 * scale() {
        let mut set = if rng.random_bool(0.2) {
            wall.with_friction_scaled(pick(&mut rng, 1.0))
        } else {
            wall.clone()
        };
        for h in set.holds_mut() {
            if rng.random_bool(0.15) {
                h.friction = h.friction.map(|m| pick(&mut rng, m));
                h.normal.x = pick(&mut rng, h.normal.x);
                h.position.z = pick(&mut rng, h.position.z);
                h.max_normal_force = Some(pick(&mut rng, 100.0)).filter(|_| rng.random_bool(0.5));
                h.max_pull_force = pick(&mut rng, 0.0);
            }
        }
        let mut cs = CheckSettings {
            centering: pick(&mut rng, 0.0),
            ..Default::default()
        };
        cs.program.torque_limit = Some(pick(&mut rng, 3.0)).filter(|_| rng.random_bool(0.3));
        cs.objective = *[
            Objective::Torque,
            Objective::MinMaxTorqueRatio,
            Objective::MaxFrictionMargin,
        ]
        .choose(&mut rng)
        .unwrap();
        cs.program.method = *[Method::InteriorPoint, Method::Simplex]
            .choose(&mut rng)
            .unwrap();
        if rng.random_bool(0.2) {
            cs.program.cone = ConeMode::Exact;
        }
        let what = format!("library check case {case}");
        guarded(
            &what,
            &format!("{set:?}\n{cs:?}"),
            Duration::from_secs(20),
            || {
                let name = *["feasible", "overloaded", "three_limbs"]
                    .choose(&mut rng)
                    .unwrap();
                let Ok(spec) = set.stance(name).cloned() else {
                    return;
                };
                let mut stance = match Stance::from_spec(&model, &set, &spec, &Default::default()) {
                    Ok(s) => s,
                    Err(e) => return assert_located(&what, &e, ""),
                };
                if rng.random_bool(0.1) {
                    stance.q[0] = pick(&mut rng, stance.q[0]);
                }
                match check(&model, &set, &stance, &cs) {
                    Err(e) => assert_located(&what, &e, ""),
                    Ok(r) if r.verdict == Verdict::Feasible => {
                        assert_feasible_report_valid(&what, &r)
                    }
                    Ok(_) => {}
                }
            },
        );
    }
}

#[test]
fn fuzz_sidecar_loader() {
    // A sidecar (base link, end effectors with offsets and a surface, torque limits, passive
    // joints, allowed collisions), mutated, read with Lemur: loads, or one located line.
    let mut rng = rng(7);
    let urdf = std::fs::read_to_string(repo("robots/lemur.urdf")).unwrap();
    let sources = [
        "base_link: chassis\nend_effectors:\n  - link: fl_finger\n    offset: [0, 0, -0.01]\n  - link: fr_finger\n  - {link: rl_finger, offset: [0.0, 0.0, 0.0]}\n  - link: rr_finger\ntorque_limits: {fl_shoulder: 3.0, fl_elbow: 2.5}\nallowed_collisions:\n  - [fl_hand, fl_finger]\n",
        "end_effectors:\n  - link: fl_finger\n  - link: rr_finger\n    surface: [[0.01, 0.01, 0], [-0.01, 0.01, 0], [-0.01, -0.01, 0]]\npassive: [fr_wrist]\n",
    ];
    let (mut loaded, mut refused) = (0, 0);
    for case in 0..120 * scale() {
        let text = mutate::yaml(&mut rng, sources[case % 2]);
        let what = format!("sidecar case {case}");
        guarded(&what, &text, Duration::from_secs(5), || {
            let side = match climb::model::Sidecar::from_yaml(&text, Path::new("side.yaml")) {
                Ok(s) => s,
                Err(e) => {
                    refused += 1;
                    return assert_located(&what, &e, &text);
                }
            };
            let opts = climb::LoadOptions {
                sidecar: Some(side),
                ..Default::default()
            };
            match Model::from_urdf_str(&urdf, &opts) {
                Ok(_) => loaded += 1,
                Err(e) => {
                    refused += 1;
                    assert_located(&what, &e, &text);
                }
            }
        });
    }
    assert!(
        loaded > 10 && refused > 10,
        "loaded {loaded}, refused {refused}"
    );
}
