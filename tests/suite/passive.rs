//! Passive joints (issue 11): `effort="0"` or the sidecar's `passive:` list; no motor in any
//! check or override; a passive joint of a limb in no contact hangs at its equilibrium.

use std::path::Path;

use approx::assert_relative_eq;
use climb::check::{check, CheckSettings, Verdict};
use climb::model::Sidecar;
use climb::{HoldSet, LoadOptions, Model, Stance};

use crate::common::repo;

/// A fixed-base arm reaching a hold, and beside it a pendulum on a passive joint (axis y,
/// its 1 kg mass 0.2 m along x), in no contact.
const ARM_AND_PENDULUM: &str = r#"<robot name="ap">
  <link name="world"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0 0 0.5"/></joint>
  <link name="base"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="1"/></joint>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-2"/></inertial></link>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="1"/></joint>
  <link name="fore"><inertial><origin xyz="0.2 0 0"/><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-2"/></inertial></link>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>
  <link name="tip"/>
  <joint name="swing" type="revolute"><parent link="base"/><child link="bob"/><origin xyz="0 0.3 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="0" velocity="1"/></joint>
  <link name="bob"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
</robot>"#;

const HOLDS: &str = r#"
holds:
  - {id: pad, position: [0.55, 0.0, 0.1], normal: [0, 0, 1], friction: 0.8}
stances:
  - {name: touch, contacts: {tip: pad}}
"#;

#[test]
fn a_passive_joint_in_no_contact_hangs_at_its_equilibrium_and_carries_no_torque() {
    let m = Model::from_urdf_str(ARM_AND_PENDULUM, &Default::default()).unwrap();
    let swing = m.coordinate_index("swing").unwrap();
    assert!(m.is_passive(swing));
    let holds = HoldSet::from_yaml(HOLDS, Path::new("h.yaml")).unwrap();
    let s = Stance::from_spec(
        &m,
        &holds,
        holds.stance("touch").unwrap(),
        &Default::default(),
    )
    .unwrap();
    // The bob hangs straight down: rotation about y by +π/2 takes x to −z.
    assert_relative_eq!(s.q[swing], std::f64::consts::FRAC_PI_2, epsilon = 1e-6);
    let r = check(&m, &holds, &s, &CheckSettings::default()).unwrap();
    assert_eq!(r.verdict, Verdict::Feasible, "{:?}", r.diagnosis);
    let j = r.joints.iter().find(|j| j.name == "swing").unwrap();
    assert!(j.torque.abs() < 1e-6, "{}", j.torque);
    // Given at 0 instead, it would need 1 kg · 9.81 · 0.2 m, and the check names it.
    let held = Stance::builder(&m, &holds)
        .contacts([("tip".to_string(), "pad".to_string())])
        .joints([("swing".to_string(), 0.0)])
        .build()
        .unwrap();
    let r = check(&m, &holds, &held, &CheckSettings::default()).unwrap();
    assert_eq!(r.verdict, Verdict::Infeasible);
    let d = format!("{:?}", r.diagnosis);
    assert!(d.contains("swing"), "{d}");
    // --torque-limit gives every motor a limit, and a passive joint none.
    let mut cs = CheckSettings::default();
    cs.program.torque_limit = Some(100.0);
    let r = check(&m, &holds, &held, &cs).unwrap();
    assert_eq!(r.verdict, Verdict::Infeasible);
}

#[test]
fn the_sidecar_marks_joints_passive_and_its_mistakes_are_located() {
    let side = |text: &str| Sidecar::from_yaml(text, Path::new("lemur.yaml")).unwrap();
    let load = |s: Sidecar| {
        Model::from_urdf_file_with(
            repo("robots/lemur.urdf"),
            &LoadOptions {
                sidecar: Some(s),
                ..Default::default()
            },
        )
    };
    let m = load(side("passive: [fl_wrist, rr_wrist]")).unwrap();
    for j in ["fl_wrist", "rr_wrist"] {
        assert!(m.is_passive(m.coordinate_index(j).unwrap()));
    }
    assert!(!m.is_passive(m.coordinate_index("fr_wrist").unwrap()));
    for (text, needle) in [
        (
            "passive: [fl_wrst]",
            "lemur.yaml:1:1: passive[0]: unknown joint 'fl_wrst'",
        ),
        (
            "passive:\n  - fl_wrist\n  - fl_wrist\n",
            "passive[1]: joint 'fl_wrist' is given twice",
        ),
        (
            "torque_limits: {fl_wrist: 2}\npassive: [fl_wrist]",
            "joint 'fl_wrist' is passive but torque_limits gives it 2",
        ),
    ] {
        let e = load(side(text)).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
}

/// A planar three-link arm on a fixed base (pitch joints about y), its wrist passive, its
/// tip on a wall whose friction is small: the wrist's weight is held by the contact force
/// alone, which the narrow cone allows only for some angles of the last link — angles the
/// inverse kinematics alone does not choose (the arm is redundant in the plane).
const PASSIVE_WRIST: &str = r#"<robot name="pw">
  <link name="world"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint>
  <link name="base"><inertial><mass value="1"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="1"/></joint>
  <link name="a"><inertial><origin xyz="0.15 0 0"/><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="elbow" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="1"/></joint>
  <link name="b"><inertial><origin xyz="0.15 0 0"/><mass value="0.5"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>
  <joint name="wrist" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="0" velocity="1"/></joint>
  <link name="c"><inertial><origin xyz="0.1 0 0"/><mass value="0.05"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="tipj" type="fixed"><parent link="c"/><child link="tip"/><origin xyz="0.2 0 0"/></joint>
  <link name="tip"/>
</robot>"#;

#[test]
fn a_passive_wrist_on_a_hold_is_placed_where_it_balances() {
    let m = Model::from_urdf_str(PASSIVE_WRIST, &Default::default()).unwrap();
    // A wall at x = 0.55 facing −x, barely any friction: the tip pushes along +x.
    let holds = HoldSet::from_yaml(
        "holds:\n  - {id: wall, position: [0.55, 0, -0.1], normal: [-1, 0, 0], friction: 0.05}\nstances:\n  - {name: push, contacts: {tip: wall}}\n",
        Path::new("wall.yaml"),
    )
    .unwrap();
    let spec = holds.stance("push").unwrap();
    assert_eq!(climb::check::free_passive_joints(&m, spec).len(), 1);
    let settings = CheckSettings::default();
    let first = Stance::from_spec(&m, &holds, spec, &Default::default()).unwrap();
    let r = check(&m, &holds, &first, &settings).unwrap();
    assert_eq!(
        r.verdict,
        Verdict::Infeasible,
        "the first IK solution is not balanced"
    );
    let s =
        climb::check::balanced_stance(&m, &holds, spec, &Default::default(), &settings, None, 32)
            .unwrap();
    let r = check(&m, &holds, &s, &settings).unwrap();
    assert_eq!(r.verdict, Verdict::Feasible, "{:?}", r.diagnosis);
    let wrist = r.joints.iter().find(|j| j.name == "wrist").unwrap();
    assert!(wrist.torque.abs() < 1e-6, "{}", wrist.torque);
}
