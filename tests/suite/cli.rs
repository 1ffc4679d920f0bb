//! The `climb` binary: exit codes, JSON contracts of conventions.md, one clear message on
//! stderr for bad input.

use std::process::{Command, Output};

use approx::assert_relative_eq;
use serde_json::Value;

use crate::common::{climb, repo};

fn json_of(o: &Output) -> Value {
    assert_eq!(
        o.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON document")
}

fn error_of(args: &[&str]) -> String {
    let o = climb(args);
    assert_eq!(o.status.code(), Some(2), "{args:?} should exit 2");
    assert!(o.stdout.is_empty(), "nothing on stdout for an error");
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(e.trim().lines().count(), 1, "one message: {e}");
    e
}

/// `climb check robots/lemur.urdf holds/lemur_wall.yaml --stance feasible` and `extra`.
fn wall_feasible<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec![
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "feasible",
    ];
    a.extend_from_slice(extra);
    a
}

#[test]
fn robot_json_lists_limbs() {
    let v = json_of(&climb(&["robot", "robots/lemur.urdf", "--json"]));
    assert_eq!(v["base"]["type"], "floating");
    assert_eq!(v["base"]["link"], "chassis");
    assert_relative_eq!(v["mass"].as_f64().unwrap(), 7.0, epsilon = 1e-12);
    let ees = v["end_effectors"].as_array().unwrap();
    assert_eq!(ees.len(), 4);
    assert_eq!(ees[0]["link"], "fl_finger");
    assert_eq!(ees[0]["limb"][1], "fl_elbow");
    let j = &v["joints"][0];
    assert_eq!(j["type"], "revolute");
    assert_eq!(j["effort"], 3.0);
    let human = climb(&["robot", "robots/free_flyer.urdf"]);
    assert_eq!(human.status.code(), Some(0));
    let s = String::from_utf8_lossy(&human.stdout);
    assert!(
        s.contains("planar") && s.contains("left_wheel") && s.contains("right_elbow"),
        "{s}"
    );
}

#[test]
fn kinematics_json_follows_the_contract_and_matches_the_library() {
    let o = climb(&[
        "kinematics",
        "robots/lemur.urdf",
        "--base",
        "-0.1,0.2,0.3,0.1,-0.2,0.3",
        "--q",
        "fl_shoulder=0.3,fl_elbow=-0.4,rr_wrist=0.25",
        "--json",
    ]);
    let v = json_of(&o);
    let model = climb::Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut data = climb::Data::new(&model);
    let q = model
        .q_from_named([("fl_shoulder", 0.3), ("fl_elbow", -0.4), ("rr_wrist", 0.25)])
        .unwrap();
    let base = climb::iso_from_pose(&[-0.1, 0.2, 0.3, 0.1, -0.2, 0.3]);
    climb::update_kinematics(
        &model,
        &mut data,
        &base,
        &q,
        &climb::Vec3::new(0.0, 0.0, -9.81),
    )
    .unwrap();
    assert_relative_eq!(v["mass"].as_f64().unwrap(), 7.0, epsilon = 1e-12);
    for k in 0..3 {
        assert_eq!(v["com"][k].as_f64().unwrap(), data.com[k]);
    }
    let ee = &v["end_effectors"][0];
    assert_eq!(ee["link"], "fl_finger");
    for k in 0..3 {
        assert_eq!(
            ee["position"][k].as_f64().unwrap(),
            data.contact_positions[0][k]
        );
    }
    let col = model.joint_offset() + model.coordinate_index("fl_elbow").unwrap();
    for k in 0..3 {
        assert_eq!(
            ee["jacobian"]["fl_elbow"][k].as_f64().unwrap(),
            data.contact_jacobians[0][(k, col)]
        );
    }
    assert_eq!(
        ee["jacobian"].as_object().unwrap().len(),
        12,
        "one column per joint coordinate"
    );
    let g = v["gravity"]["joints"]["fl_shoulder"].as_f64().unwrap();
    let gc = model.joint_offset() + model.coordinate_index("fl_shoulder").unwrap();
    assert_eq!(g, data.gravity[gc]);
    assert!(v.get("mass_matrix").is_none());
}

#[test]
fn kinematics_dynamics_adds_coordinates_mass_matrix_and_bias() {
    let v = json_of(&climb(&[
        "kinematics",
        "robots/free_flyer.urdf",
        "--dynamics",
        "--v",
        "left_elbow=0.5",
        "--base-velocity",
        "0.1,-0.2,0.3",
        "--gravity",
        "0,-1.635,0",
        "--json",
    ]));
    let names: Vec<&str> = v["coordinates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "base_vx",
            "base_vy",
            "base_wz",
            "left_shoulder",
            "left_elbow",
            "right_shoulder",
            "right_elbow"
        ]
    );
    let m = v["mass_matrix"].as_array().unwrap();
    assert_eq!(m.len(), 7);
    assert_relative_eq!(m[0][0].as_f64().unwrap(), 12.0, epsilon = 1e-12);
    assert_eq!(v["bias"].as_array().unwrap().len(), 7);
    // The in-plane weight: bias base_vy = m·1.635 plus the centripetal terms.
    assert!(v["bias"][1].as_f64().unwrap().is_finite());
}

#[test]
fn bad_input_exits_2_with_one_message_naming_it() {
    let e = error_of(&[
        "kinematics",
        "robots/lemur.urdf",
        "--q",
        "fl_nope=0.1",
        "--json",
    ]);
    assert!(e.contains("fl_nope") && e.contains("joint"), "{e}");
    let e = error_of(&[
        "kinematics",
        "robots/lemur.urdf",
        "--q",
        "fl_elbow=abc",
        "--json",
    ]);
    assert!(e.contains("fl_elbow") && e.contains("abc"), "{e}");
    let e = error_of(&["kinematics", "robots/lemur.urdf", "--q", "fl_elbow=NaN"]);
    assert!(e.contains("NaN"), "{e}");
    let e = error_of(&["kinematics", "robots/lemur.urdf", "--base", "0,0,0"]);
    assert!(e.contains("--base") && e.contains('6'), "{e}");
    let e = error_of(&[
        "kinematics",
        "robots/lemur.urdf",
        "--q",
        "fl_finger_joint=0.1",
    ]);
    assert!(e.contains("fixed"), "{e}");
    let e = error_of(&["robot", "tests/corpus/urdf/zero_axis.urdf"]);
    assert!(e.contains("zero_axis.urdf:5") && e.contains("'j'"), "{e}");
    let e = error_of(&["robot", "tests/corpus/urdf/xacro.urdf", "--json"]);
    assert!(e.contains("xacro"), "{e}");
    let e = error_of(&["robot", "no/such.urdf"]);
    assert!(e.contains("no/such.urdf"), "{e}");
    let o = climb(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn check_exit_codes_and_json_contract() {
    let o = climb(&wall_feasible(&["--json", "--objective", "torque"]));
    let v = json_of(&o);
    assert_eq!(v["feasible"], true);
    for key in [
        "objective",
        "min_max_torque_ratio",
        "joints",
        "torques",
        "contacts",
        "collisions",
        "diagnosis",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_relative_eq!(v["objective"].as_f64().unwrap(), 4.7673, epsilon = 1e-4);
    let c = &v["contacts"][0];
    assert_eq!(c["link"], "fl_finger");
    assert_eq!(c["hold"], "fl_jug");
    assert_eq!(c["force"].as_array().unwrap().len(), 3);
    assert!(c["friction_usage"].as_f64().unwrap() <= 1.0 + 1e-9);
    assert_eq!(v["joints"].as_object().unwrap().len(), 12);
    assert!(v["torques"]["fl_elbow"].as_f64().unwrap().abs() <= 3.0 + 1e-7);

    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "overloaded",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "infeasible is exit 1");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["feasible"], false);
    assert!(v["objective"].is_null());
    let d = v["diagnosis"].as_array().unwrap();
    assert!(d
        .iter()
        .any(|x| x["kind"] == "torque_limit" && x["message"].as_str().unwrap().contains("N·m")));

    // --torque-limit lifts the overloaded stance.
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "overloaded",
        "--torque-limit",
        "6",
        "--json",
    ]);
    assert_eq!(json_of(&o)["feasible"], true);

    // Human report names the verdict and the reason.
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "three_limbs",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("INFEASIBLE") && s.contains("rl_elbow"), "{s}");
}

#[test]
fn check_with_contacts_solves_the_joints_and_exports_the_lp_and_svg() {
    let dir = std::env::temp_dir().join(format!("climb-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let lp = dir.join("wall.lp");
    let svg = dir.join("wall.svg");
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--contacts",
        "fl_finger=fl_jug,rl_finger=rl_jug,fr_finger=fr_ledge,rr_finger=rr_ledge",
        "--base",
        "0.07,0,0.5,1.5707963268,0,1.5707963268",
        "--centering",
        "0.01",
        "--export-lp",
        lp.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["stance"], "cli");
    let text = std::fs::read_to_string(&lp).unwrap();
    assert!(
        text.contains("Minimize")
            && text.contains("Subject To")
            && text.contains("balance_base_vz")
            && text.trim_end().ends_with("End")
    );
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(
        pic.starts_with("<svg") && pic.contains("fl_jug") && pic.trim_end().ends_with("</svg>")
    );
    std::fs::remove_dir_all(&dir).ok();
    // Exact cones cannot be exported as an LP.
    let e = error_of(&wall_feasible(&[
        "--cone",
        "exact",
        "--export-lp",
        "/tmp/x.lp",
    ]));
    assert!(e.contains("--export-lp"), "{e}");
}

#[test]
fn check_bad_input_exits_2_naming_it() {
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "nope",
    ]);
    assert!(e.contains("stance 'nope'") && e.contains("feasible"), "{e}");
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--contacts",
        "fl_upper=fl_jug",
    ]);
    assert!(e.contains("end effector 'fl_upper'"), "{e}");
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--contacts",
        "fl_finger=nowhere",
    ]);
    assert!(e.contains("hold 'nowhere'"), "{e}");
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        "tests/corpus/holds/zero_normal.yaml",
        "--contacts",
        "fl_finger=a",
    ]);
    assert!(e.contains("zero_normal.yaml:2"), "{e}");
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--contacts",
        "fl_finger=fl_jug",
        "--base",
        "3,0,0.5,0,0,0",
    ]);
    assert!(
        e.contains("cannot reach") && e.contains("fl_jug") && e.contains(" m short"),
        "{e}"
    );
    let e = error_of(&wall_feasible(&["--centering", "-1"]));
    assert!(e.contains("centering"), "{e}");
    let e = error_of(&["check", "robots/lemur.urdf", "holds/lemur_wall.yaml"]);
    assert!(e.contains("--stance"), "{e}");
    let e = error_of(&wall_feasible(&["--solver", "simplex", "--cone", "exact"]));
    assert!(e.contains("simplex") && e.contains("exact"), "{e}");
}

#[test]
fn check_solvers_agree() {
    let args = |solver| {
        vec![
            "check",
            "robots/lemur.urdf",
            "holds/lemur_wall.yaml",
            "--stance",
            "feasible",
            "--json",
            "--objective",
            "torque",
            "--solver",
            solver,
        ]
    };
    let ipm = json_of(&climb(&args("interior-point")));
    let lp = json_of(&climb(&args("simplex")));
    assert_eq!(lp["feasible"], true);
    let (a, b) = (
        ipm["objective"].as_f64().unwrap(),
        lp["objective"].as_f64().unwrap(),
    );
    assert!((a - 4.7673).abs() < 1e-4 && (a - b).abs() < 1e-7, "{a} {b}");
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "overloaded",
        "--solver",
        "simplex",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stdout).contains("rl_shoulder' needs 5.011 N·m"));
}

#[test]
fn collide_json_contract_and_exit_codes() {
    let o = climb(&[
        "collide",
        "robots/lemur.urdf",
        "--holds",
        "holds/lemur_wall.yaml",
        "--stance",
        "feasible",
        "--json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["collisions"].as_array().unwrap().len(), 0);
    assert!(v["min_distance"].as_f64().unwrap() > 0.0);
    assert!(v["disabled_pairs"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["reason"] == "adjacent"));
    let o = climb(&[
        "collide",
        "robots/lemur.urdf",
        "--q",
        "fl_shoulder=1.2,fl_elbow=2.2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "in collision is exit 1");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["collisions"][0];
    assert_eq!(c["a"], "chassis");
    assert!(c["b"].as_str().unwrap().starts_with("fl_"));
    assert!(c["depth"].as_f64().unwrap() > 0.0);
    assert!(v["min_distance"].as_f64().unwrap() < 0.0);
    let o = climb(&[
        "collide",
        "tests/corpus/meshes/mesh_bot/urdf/mesh_bot_missing.urdf",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    let last = e.trim().lines().last().unwrap();
    assert!(
        last.starts_with("climb: error:") && last.contains("nope.stl") && last.contains("tried"),
        "{e}"
    );
}

#[test]
fn sim_json_contract_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("climb-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let svg = dir.join("run.svg");
    let o = climb(&[
        "sim",
        "scenarios/free_flyer_chimney.yaml",
        "--controller",
        "cfc",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    let v = json_of(&o);
    for key in [
        "controller",
        "completed",
        "fell",
        "duration",
        "progress",
        "max_tracking_error",
        "rms_tracking_error",
        "peak_torque_ratio",
        "peak_demand_ratio",
        "slips",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["controller"], "cfc");
    assert_eq!(v["completed"], true);
    assert_relative_eq!(v["duration"].as_f64().unwrap(), 8.0, epsilon = 1e-6);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("time,x,y,z,x_des") && text.lines().count() > 900,
        "{} lines",
        text.lines().count()
    );
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.contains("friction usage"));
    let o = climb(&[
        "sim",
        "scenarios/free_flyer_chimney.yaml",
        "--compare",
        "--json",
    ]);
    let v = json_of(&o);
    assert_eq!(v["cfc"]["slips"].as_array().unwrap().len(), 0);
    assert!(!v["joint"]["slips"].as_array().unwrap().is_empty());
    let e = error_of(&["sim", "tests/corpus/scenarios/out_of_reach.yaml", "--json"]);
    assert!(e.contains("reachable workspace"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_numbers_name_their_flag_and_the_quantity() {
    for (flag, value, quantity) in [
        ("--centering", "-1", "centering weight"),
        ("--torque-limit", "NaN", "torque limit"),
        ("--margin", "-2e6", "collision margin"),
    ] {
        let e = error_of(&wall_feasible(&[flag, value]));
        assert!(
            e.contains(flag) && e.contains(quantity) && e.contains(value),
            "{e}"
        );
    }
    let e = error_of(&["collide", "robots/lemur.urdf", "--margin", "inf"]);
    assert!(
        e.contains("--margin") && e.contains("collision margin"),
        "{e}"
    );
}

/// Runs `climb args` with its stdout a pipe whose reading end is closed at once.
fn with_closed_stdout(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_climb"))
        .args(args)
        .current_dir(repo(""))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn regression_a_closed_pipe_ends_quietly_with_the_commands_status() {
    // `climb robot robots/lemur.urdf | true` used to panic (exit 101, "failed printing to
    // stdout: Broken pipe"); every verb writes through one function now.
    let wall = ["robots/lemur.urdf", "holds/lemur_wall.yaml"];
    for (args, code) in [
        (vec!["robot", "robots/lemur.urdf"], 0),
        (vec!["robot", "robots/lemur.urdf", "--json"], 0),
        (vec!["kinematics", "robots/lemur.urdf", "--json"], 0),
        (vec!["check", wall[0], wall[1], "--stance", "feasible"], 0),
        (
            vec![
                "check",
                wall[0],
                wall[1],
                "--stance",
                "overloaded",
                "--json",
            ],
            1,
        ),
        (vec!["collide", "robots/lemur.urdf", "--json"], 0),
    ] {
        let o = with_closed_stdout(&args);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {e}");
        assert!(
            !e.contains("panicked") && !e.contains("error"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn regression_a_full_disk_is_one_message_and_exit_2() {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
    let Ok(full) = full else {
        return; // no /dev/full on this system
    };
    let o = Command::new(env!("CARGO_BIN_EXE_climb"))
        .args(["robot", "robots/lemur.urdf", "--json"])
        .current_dir(repo(""))
        .stdout(full)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(
        e.contains("cannot write the output") && e.contains("No space left"),
        "{e}"
    );
}

#[test]
fn regression_huge_finite_inputs_are_an_error_not_null() {
    // `climb kinematics --json` printed `null` where numbers belong (exit 0) when finite but
    // huge inputs overflowed: now exit 2 naming the first quantity that did.
    for (args, what) in [
        (vec!["--gravity=0,0,-1e308"], "gravity torque of 'base_vz'"),
        (vec!["--base=1e308,0,0,0,0,0"], "centre of mass"),
    ] {
        let mut a = vec!["kinematics", "robots/lemur.urdf", "--json"];
        a.extend(args);
        let e = error_of(&a);
        assert!(e.contains(what) && e.contains("not finite"), "{e}");
    }
    // The stance check refuses them too (a hold set's gravity of 1e308).
    let dir = std::env::temp_dir().join(format!("climb-huge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wall = std::fs::read_to_string(repo("holds/lemur_wall.yaml")).unwrap();
    let huge = dir.join("huge_gravity.yaml");
    let wall = wall.replace("gravity: [0.0, 0.0, -9.81]", "gravity: [0, 0, -1e308]");
    std::fs::write(&huge, wall).unwrap();
    let e = error_of(&[
        "check",
        "robots/lemur.urdf",
        huge.to_str().unwrap(),
        "--stance",
        "feasible",
        "--no-collision",
    ]);
    assert!(e.contains("not finite"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn regression_endless_and_odd_files_are_refused_with_one_clear_message() {
    // /dev/zero as a URDF used to be read until memory ran out; a directory was reported
    // as "Is a directory (os error 21): Is a directory (os error 21)".
    if std::path::Path::new("/dev/zero").exists() {
        let e = error_of(&["robot", "/dev/zero"]);
        assert!(
            e.contains("URDF /dev/zero") && e.contains("larger than the maximum of 64 MiB"),
            "{e}"
        );
        let e = error_of(&["check", "robots/lemur.urdf", "/dev/zero", "--stance", "x"]);
        assert!(
            e.contains("hold set /dev/zero") && e.contains("16 MiB"),
            "{e}"
        );
        let e = error_of(&["sim", "/dev/zero"]);
        assert!(e.contains("scenario /dev/zero"), "{e}");
    }
    let e = error_of(&["robot", "robots"]);
    assert_eq!(e.matches("os error").count(), 1, "{e}");
    assert!(e.contains("robots: cannot read"), "{e}");
}

#[test]
fn regression_text_and_csv_outputs_print_no_inf_or_nan() {
    // A one-sided joint limit was printed as "[-inf, 2.000] rad"; a released contact's
    // friction usage as NaN in the sim's CSV; a margin of 1.8e308 m was accepted and printed
    // as "inf mm".
    let dir = std::env::temp_dir().join(format!("climb-text-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("one_sided.urdf");
    let inr = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    std::fs::write(
        &urdf,
        format!(
            r#"<robot name="r"><link name="a">{inr}</link><link name="b">{inr}</link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit upper="2" effort="1" velocity="1"/></joint></robot>"#
        ),
    )
    .unwrap();
    let o = climb(&["robot", urdf.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("[unbounded, 2.000] rad"), "{text}");
    assert!(!text.contains("inf"), "{text}");
    // Sensors so noisy that the contacts let go.
    let sc = std::fs::read_to_string(repo("tests/corpus/scenarios_ok/lemur_disturbed.yaml"))
        .unwrap()
        .replace("../../../", &format!("{}/", repo("").display()))
        .replace(
            "sensor_noise: {q: 0.0002, base: 0.0001, seed: 7}",
            "sensor_noise: {q: 1e6, base: 1e6, seed: 1}",
        );
    let scenario = dir.join("noisy.yaml");
    std::fs::write(&scenario, sc).unwrap();
    let csv = dir.join("noisy.csv");
    let o = climb(&[
        "sim",
        scenario.to_str().unwrap(),
        "--controller",
        "joint",
        "--duration",
        "0.05",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let table = std::fs::read_to_string(&csv).unwrap();
    assert!(
        table.contains(",,free"),
        "a released contact has an empty usage: {table}"
    );
    assert!(
        !table.contains("NaN") && !table.contains("inf"),
        "{}",
        &table[..2000.min(table.len())]
    );
    let e = error_of(&wall_feasible(&["--margin=1.7976931348623157e308"]));
    assert!(e.contains("--margin") && e.contains("within ±1e6 m"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_infeasible_check_still_reports_the_stance() {
    // Its JSON had "joints": {} and "contacts": [], so the IK solution the user needed to see
    // was gone: the joint angles and contact positions are there, the forces null.
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "overloaded",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["joints"].as_object().unwrap().len(), 12);
    assert_relative_eq!(
        doc["joints"]["fl_elbow"].as_f64().unwrap(),
        -0.76709685,
        epsilon = 1e-6
    );
    let contacts = doc["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 4);
    for c in contacts {
        assert!(c["force"].is_null() && c["friction_usage"].is_null(), "{c}");
        let p: Vec<f64> = c["position"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // On the wall plane x = 0, at the hold.
        assert!(p[0].abs() < 1e-6, "{c}");
    }
    assert_eq!(contacts[0]["hold"], "fl_far");
}

#[test]
fn a_negative_margin_allows_that_much_penetration() {
    // Lemur's fingers 0.5 mm into the ground: a collision at margin 0 (all four), and at
    // margin −0.2 mm (the boxes of overlapping shapes bound nothing: all four still); none
    // at −1 mm.
    for (margin, hits, code) in [("0", 4, 1), ("-0.0002", 4, 1), ("-0.001", 0, 0)] {
        let o = climb(&[
            "collide",
            "robots/lemur.urdf",
            "--holds",
            "holds/flat.yaml",
            "--base",
            "0,0,0.0795,0,0,0",
            &format!("--margin={margin}"),
            "--json",
        ]);
        assert_eq!(o.status.code(), Some(code), "{margin}");
        let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
        let c = doc["collisions"].as_array().unwrap();
        assert_eq!(c.len(), hits, "{margin}: {doc}");
        for hit in c {
            assert_relative_eq!(hit["depth"].as_f64().unwrap(), 5e-4, epsilon = 1e-9);
        }
    }
}

#[test]
fn a_base_pose_may_be_a_position_and_a_quaternion() {
    // [x, y, z, qx, qy, qz, qw] (scalar last, as ROS and Pinocchio's XYZQUAT) is the same pose
    // as its rpy form: the same forces and torques to round-off; and in a hold set too.
    let rpy = [
        0.07,
        0.0,
        0.5,
        std::f64::consts::FRAC_PI_2,
        0.0,
        std::f64::consts::FRAC_PI_2,
    ];
    let q = climb::iso_from_pose(&rpy).rotation;
    let quat = format!(
        "0.07,0,0.5,{},{},{},{}",
        q.coords.x, q.coords.y, q.coords.z, q.coords.w
    );
    let run = |base: &str| {
        json_of(&climb(&wall_feasible(&[
            &format!("--base={base}"),
            "--json",
        ])))
    };
    let (a, b) = (
        run("0.07,0,0.5,1.5707963267948966,0,1.5707963267948966"),
        run(&quat),
    );
    for (j, t) in a["torques"].as_object().unwrap() {
        assert_relative_eq!(
            t.as_f64().unwrap(),
            b["torques"][j].as_f64().unwrap(),
            epsilon = 1e-9
        );
    }
    let e = error_of(&wall_feasible(&["--base=0,0,0.5,0,0,0,0"]));
    assert!(
        e.contains("--base") && e.contains("quaternion is zero"),
        "{e}"
    );
    let e = error_of(&wall_feasible(&["--base=0,0,0.5,0,0"]));
    assert!(e.contains("--base") && e.contains("expected 6"), "{e}");
    // In a hold set.
    let text = std::fs::read_to_string(repo("holds/lemur_wall.yaml"))
        .unwrap()
        .replace(
            "base: [0.07, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]",
            &format!("base: [{}]", quat.replace(',', ", ")),
        );
    let dir = std::env::temp_dir().join(format!("climb-quat-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("wall_quat.yaml");
    std::fs::write(&file, text).unwrap();
    let c = json_of(&climb(&[
        "check",
        "robots/lemur.urdf",
        file.to_str().unwrap(),
        "--stance",
        "feasible",
        "--json",
    ]));
    for (j, t) in a["torques"].as_object().unwrap() {
        assert_relative_eq!(
            t.as_f64().unwrap(),
            c["torques"][j].as_f64().unwrap(),
            epsilon = 1e-8
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn end_effectors_can_be_given_on_the_command_line() {
    // `--end-effectors LINK,…` on every verb replaces the automatic choice; an unknown link,
    // one welded to the base or one given twice is exit 2 naming it.
    let doc = json_of(&climb(&[
        "robot",
        "robots/lemur.urdf",
        "--end-effectors",
        "fl_hand,rr_finger",
        "--json",
    ]));
    let ees = doc["end_effectors"].as_array().unwrap();
    assert_eq!(ees.len(), 2);
    assert_eq!(ees[0]["link"], "fl_hand");
    assert_eq!(
        ees[0]["limb"],
        serde_json::json!(["fl_shoulder", "fl_elbow", "fl_wrist"])
    );
    let k = json_of(&climb(&[
        "kinematics",
        "robots/lemur.urdf",
        "--end-effectors",
        "rr_finger",
        "--json",
    ]));
    assert_eq!(k["end_effectors"].as_array().unwrap().len(), 1);
    for (list, needle) in [
        ("nope", "unknown link 'nope'"),
        ("chassis", "fixed to the base"),
        ("fl_finger,fl_finger", "given twice"),
    ] {
        let e = error_of(&["robot", "robots/lemur.urdf", "--end-effectors", list]);
        assert!(e.contains("--end-effectors") && e.contains(needle), "{e}");
    }
}

#[test]
fn robot_explain_says_why_each_leaf_is_or_is_not_an_end_effector() {
    // A leaf on the base, a leaf whose joints a longer limb carries (a sensor), and two
    // leaves on one body (the farther one wins), beside four chosen fingers.
    let mut urdf = std::fs::read_to_string(repo("robots/lemur.urdf")).unwrap();
    let extra = r#"
  <link name="imu"/>
  <joint name="imu_joint" type="fixed"><parent link="chassis"/><child link="imu"/></joint>
  <link name="elbow_camera"/>
  <joint name="elbow_camera_joint" type="fixed"><parent link="fl_upper"/><child link="elbow_camera"/><origin xyz="0.1 0 0.02"/></joint>
  <link name="fl_nail"/>
  <joint name="fl_nail_joint" type="fixed"><parent link="fl_hand"/><child link="fl_nail"/><origin xyz="0 0 -0.02"/></joint>
</robot>"#;
    urdf = urdf.replace("</robot>", extra);
    let dir = std::env::temp_dir().join(format!("climb-explain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("lemur_extra.urdf");
    std::fs::write(&file, urdf).unwrap();
    let doc = json_of(&climb(&[
        "robot",
        file.to_str().unwrap(),
        "--explain",
        "--json",
    ]));
    std::fs::remove_dir_all(&dir).ok();
    let leaves = doc["leaves"].as_array().unwrap();
    let why = |link: &str| {
        let l = leaves
            .iter()
            .find(|l| l["link"] == link)
            .unwrap_or_else(|| panic!("{link}"));
        (
            l["chosen"].as_bool().unwrap(),
            l["why"].as_str().unwrap().to_string(),
        )
    };
    assert_eq!(leaves.len(), 7);
    assert!(why("fl_finger").0 && why("rr_finger").0);
    let (chosen, w) = why("imu");
    assert!(!chosen && w.contains("fixed to the base"), "{w}");
    let (chosen, w) = why("elbow_camera");
    assert!(
        !chosen && w.contains("a sensor frame ('camera' in its name)"),
        "{w}"
    );
    let (chosen, w) = why("fl_nail");
    assert!(
        !chosen && w.contains("'fl_finger' is this limb's contact link"),
        "{w}"
    );
    // The explanation matches the end effectors in use.
    let ees: Vec<&str> = doc["end_effectors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["link"].as_str().unwrap())
        .collect();
    let chosen: Vec<&str> = leaves
        .iter()
        .filter(|l| l["chosen"] == true)
        .map(|l| l["link"].as_str().unwrap())
        .collect();
    assert_eq!(ees, chosen);
}

#[test]
fn base_auto_searches_the_base_pose() {
    let o = climb(&[
        "check",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--contacts",
        "fl_finger=fl_jug,rl_finger=rl_jug,fr_finger=fr_ledge,rr_finger=rr_ledge",
        "--base",
        "auto",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let v = json_of(&o);
    assert_eq!(v["feasible"], true);
    assert!(
        v["friction_margin"].as_f64().unwrap() > 0.3,
        "{}",
        v["friction_margin"]
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--base auto: base ["));
    let e = error_of(&[
        "check",
        "robots/free_flyer.urdf",
        "holds/chimney.yaml",
        "--stance",
        "start",
        "--base",
        "auto",
    ]);
    assert!(e.contains("planar base"), "{e}");
}
