//! The bundled robots load as documented: limbs, joints, masses, limits, bases; and end
//! effectors are found on robots with sensor frames, rotor links and shared joints.

use approx::assert_relative_eq;
use climb::model::EndEffectorId;
use climb::model::{Base, LoadOptions, Sidecar};
use climb::Model;

use crate::common::repo;

#[test]
fn lemur_has_four_three_joint_limbs_and_weighs_seven_kilograms() {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    assert_eq!(m.base, Base::Floating);
    assert_eq!(m.links()[0].name, "chassis");
    assert_relative_eq!(m.mass, 7.0, epsilon = 1e-12);
    assert_eq!(m.nq(), 12);
    assert_eq!(m.nv(), 18);
    let ees: Vec<&str> = m
        .end_effector_ids()
        .map(|i| m.end_effector_name(i))
        .collect();
    assert_eq!(ees, ["fl_finger", "fr_finger", "rl_finger", "rr_finger"]);
    for (i, e) in m.end_effectors().iter().enumerate() {
        let l = &ees[i][..2];
        let names: Vec<&str> = e
            .limb
            .iter()
            .map(|j| m.joints()[j.idx()].name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                format!("{l}_shoulder"),
                format!("{l}_elbow"),
                format!("{l}_wrist")
            ]
        );
        for j in &e.limb {
            assert_eq!(m.joints()[j.idx()].effort, Some(3.0));
        }
    }
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn free_flyer_is_planar_with_two_two_link_arms() {
    let m = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    assert!(matches!(m.base, Base::Planar { normal, .. } if (normal.z - 1.0).abs() < 1e-12));
    assert_eq!(m.nv(), 3 + 4);
    assert_eq!(m.base.coordinate_names(), ["base_vx", "base_vy", "base_wz"]);
    let ees: Vec<&str> = m
        .end_effector_ids()
        .map(|i| m.end_effector_name(i))
        .collect();
    assert_eq!(ees, ["left_wheel", "right_wheel"]);
    for e in m.end_effectors() {
        assert_eq!(e.limb.len(), 2);
    }
    assert_relative_eq!(m.mass, 12.0, epsilon = 1e-12);
}

const QUADRUPED_WITH_CLUTTER: &str = r#"<robot name="q">
  <link name="base"/>
  <joint name="base_fixed" type="fixed"><parent link="base"/><child link="trunk"/></joint>
  <link name="trunk"><inertial><mass value="5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="imu"/>
  <joint name="imu_joint" type="fixed"><parent link="trunk"/><child link="imu"/></joint>
  <link name="hip"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="hip_j" type="revolute"><parent link="trunk"/><child link="hip"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="20" velocity="10"/></joint>
  <link name="rotor"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="rotor_j" type="fixed"><parent link="hip"/><child link="rotor"/></joint>
  <link name="thigh"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="thigh_j" type="revolute"><parent link="hip"/><child link="thigh"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="20" velocity="10"/></joint>
  <link name="calf"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="calf_j" type="revolute"><origin xyz="0 0 -0.2"/><parent link="thigh"/><child link="calf"/><axis xyz="0 1 0"/><limit lower="-2" upper="0" effort="30" velocity="10"/></joint>
  <link name="foot"/>
  <joint name="foot_j" type="fixed"><origin xyz="0 0 -0.2"/><parent link="calf"/><child link="foot"/></joint>
  <link name="calf_sensor"/>
  <joint name="calf_sensor_j" type="fixed"><origin xyz="0 0 -0.05"/><parent link="calf"/><child link="calf_sensor"/></joint>
  <link name="thigh_cam"/>
  <joint name="thigh_cam_j" type="fixed"><parent link="thigh"/><child link="thigh_cam"/></joint>
</robot>"#;

#[test]
fn sensor_frames_and_rotors_are_not_limbs() {
    let m = Model::from_urdf_str(QUADRUPED_WITH_CLUTTER, &LoadOptions::default()).unwrap();
    assert_eq!(
        m.links()[0].name,
        "base",
        "the massless dummy root stays the root"
    );
    assert_eq!(m.end_effectors().len(), 1);
    assert_eq!(m.end_effector_name(EndEffectorId(0)), "foot");
    assert_eq!(m.end_effectors()[0].limb.len(), 3);
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("massless") && w.contains("imu")));
}

#[test]
fn sidecar_overrides_end_effectors_offsets_and_torque_limits() {
    let side = Sidecar::from_yaml(
        "end_effectors:\n  - link: calf\n    offset: [0, 0, -0.21]\ntorque_limits: {calf_j: 12.5}\n",
        std::path::Path::new("q.yaml"),
    )
    .unwrap();
    let opts = LoadOptions {
        sidecar: Some(side),
        ..Default::default()
    };
    let m = Model::from_urdf_str(QUADRUPED_WITH_CLUTTER, &opts).unwrap();
    assert_eq!(m.end_effector_name(EndEffectorId(0)), "calf");
    assert_relative_eq!(m.end_effectors()[0].body_point.z, -0.21, epsilon = 1e-15);
    assert_eq!(
        m.joints()[m.joint_id("calf_j").unwrap().idx()].effort,
        Some(12.5)
    );
}

#[test]
fn sidecar_errors_name_the_file_and_field() {
    let e = Sidecar::from_yaml(
        "torque_limts: {a: 1}\n",
        std::path::Path::new("robots/x.yaml"),
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("robots/x.yaml:1:1") && msg.contains("torque_limts"),
        "{msg}"
    );
    let side =
        Sidecar::from_yaml("torque_limits: {nope: 1}\n", std::path::Path::new("x.yaml")).unwrap();
    let opts = LoadOptions {
        sidecar: Some(side),
        ..Default::default()
    };
    let e = Model::from_urdf_str(QUADRUPED_WITH_CLUTTER, &opts).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
}

#[test]
fn missing_effort_is_unlimited_and_zero_effort_is_kept_both_with_warnings() {
    let text = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
      <link name="b"/><link name="c"/>
      <joint name="free" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
      <joint name="zero" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="0" velocity="1"/></joint>
    </robot>"#;
    let m = Model::from_urdf_str(text, &LoadOptions::default()).unwrap();
    assert_eq!(m.joints()[m.joint_id("free").unwrap().idx()].effort, None);
    assert_eq!(
        m.joints()[m.joint_id("zero").unwrap().idx()].effort,
        Some(0.0)
    );
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("'free'") && w.contains("unlimited")));
    assert!(m
        .warnings
        .iter()
        .any(|w| w.contains("'zero'") && w.contains("zero torque")));
}

#[test]
fn inertial_rpy_rotates_the_tensor_only() {
    // A slender rod along x (Ixx small) rotated by yaw 90° has its small moment along y.
    let text = r#"<robot name="r"><link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/><mass value="2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link></robot>"#;
    let m = Model::from_urdf_str(text, &LoadOptions::default()).unwrap();
    let b = &m.bodies()[0];
    assert_relative_eq!(b.com, climb::Vec3::new(0.1, 0.2, 0.3), epsilon = 1e-15);
    assert_relative_eq!(b.inertia[(1, 1)], 0.001, epsilon = 1e-12);
    assert_relative_eq!(b.inertia[(0, 0)], 0.5, epsilon = 1e-12);
}

#[test]
fn regression_an_effort_beyond_1e12_is_no_limit() {
    // effort="1e308" (or 1e30, a common way of writing "unlimited") entered the force
    // program as a 1e308 N·m limit, whose 1/τmax rows are round-off; effort="1e-300" made
    // usage ratios overflow.
    let urdf = |effort: &str| {
        let inr = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
        format!(
            r#"<robot name="r"><link name="a">{inr}</link><link name="b">{inr}</link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="{effort}" velocity="1"/></joint></robot>"#
        )
    };
    let m = climb::Model::from_urdf_str(&urdf("1e30"), &Default::default()).unwrap();
    assert_eq!(m.torque_limit(0, None), None);
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("1e30") && w.contains("taken as unlimited")),
        "{:?}",
        m.warnings
    );
    let e = climb::Model::from_urdf_str(&urdf("1e-300"), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("<string>:2:") && e.contains("1e-300 is below the smallest accepted"),
        "{e}"
    );
}

#[test]
fn negligible_negative_inertia_moments_are_clamped_with_a_warning() {
    // TIAGo's 1 µg antenna links write principal moments 9.1e-8, -3.5e-8, 3.5e-8 kg·m²:
    // rounding, negligible for a robot of kilograms (below 1e-6 kg·m² per kg), so clamped and
    // warned, as Pinocchio would load them. A negative moment that matters stays an error.
    let urdf = |ixy: &str| {
        format!(
            r#"<robot name="r">
<link name="a"><inertial><mass value="10"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
<link name="b"><inertial><mass value="0.000001"/><inertia ixx="2.371e-8" ixy="{ixy}" ixz="1.179e-8" iyy="2.833e-8" iyz="7.74e-9" izz="3.849e-8"/></inertial></link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let m = climb::Model::from_urdf_str(&urdf("6.119e-8"), &Default::default()).unwrap();
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("link 'b'") && w.contains("-3.5") && w.contains("clamped to 0")),
        "{:?}",
        m.warnings
    );
    let b = &m.bodies()[1];
    assert!(
        b.inertia.symmetric_eigenvalues().min() >= -1e-20,
        "{}",
        b.inertia
    );
    // The same tensor on a link that matters: 1e-3 kg·m² off, refused with its line.
    let e = climb::Model::from_urdf_str(&urdf("6.119e-3"), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("<string>:3:") && e.contains("not positive semidefinite"),
        "{e}"
    );
}

/// `(parent, child, joint type, origin xyz, child mass, child collides)`.
type Part<'a> = (&'a str, &'a str, &'a str, [f64; 3], f64, bool);

/// A URDF from its parts; each child's centre of mass is at its origin, axes along x.
fn tree_urdf(root: &str, parts: &[Part]) -> String {
    let link = |name: &str, mass: f64, collides: bool| {
        let inertial = if mass > 0.0 {
            format!(
                r#"<inertial><mass value="{mass}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>"#
            )
        } else {
            String::new()
        };
        let collision = if collides {
            r#"<collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision>"#
        } else {
            ""
        };
        format!(r#"<link name="{name}">{inertial}{collision}</link>"#)
    };
    let mut s = format!(r#"<robot name="t">{}"#, link(root, 10.0, true));
    for (parent, child, kind, [x, y, z], mass, collides) in parts {
        s += &link(child, *mass, *collides);
        let limit = match *kind {
            "revolute" => r#"<limit lower="-1" upper="1" effort="10" velocity="1"/>"#,
            "continuous" => r#"<limit effort="10" velocity="1"/>"#,
            _ => "",
        };
        s += &format!(
            r#"<joint name="{child}_joint" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{x} {y} {z}"/><axis xyz="1 0 0"/>{limit}</joint>"#
        );
    }
    s + "</robot>"
}

#[test]
fn the_limb_rule_skips_heads_rotors_sensors_and_fingers_and_prefers_contact_frames() {
    let r = "revolute";
    let f = "fixed";
    let urdf = tree_urdf(
        "body",
        &[
            // A wheeled leg whose contact frame sits beside the wheel.
            ("body", "hip", r, [0.2, 0.0, 0.0], 1.0, true),
            ("hip", "knee", r, [0.0, 0.0, -0.3], 1.0, true),
            ("knee", "wheel", "continuous", [0.0, 0.0, -0.3], 0.5, true),
            ("knee", "leg_contact", f, [0.0, 0.0, -0.35], 0.0, false),
            // An arm with a two-finger hand and a grasp frame on the palm.
            ("body", "shoulder", r, [0.0, 0.2, 0.0], 1.0, true),
            ("shoulder", "elbow", r, [0.3, 0.0, 0.0], 1.0, true),
            ("elbow", "wrist", r, [0.3, 0.0, 0.0], 0.5, true),
            ("wrist", "palm", f, [0.05, 0.0, 0.0], 0.3, true),
            ("palm", "hand_grasp", f, [0.08, 0.0, 0.0], 0.0, false),
            ("palm", "f1", r, [0.03, 0.01, 0.0], 0.02, true),
            ("f1", "f1_tip", r, [0.03, 0.0, 0.0], 0.02, true),
            ("palm", "f2", r, [0.03, -0.01, 0.0], 0.02, true),
            ("f2", "f2_tip", r, [0.03, 0.0, 0.0], 0.02, true),
            // An arm with a one-jaw gripper.
            ("body", "shoulder2", r, [0.0, -0.2, 0.0], 1.0, true),
            ("shoulder2", "elbow2", r, [0.3, 0.0, 0.0], 1.0, true),
            ("elbow2", "wrist2", r, [0.3, 0.0, 0.0], 0.5, true),
            ("wrist2", "jaw", r, [0.04, 0.0, 0.0], 0.02, true),
            // A head on a neck with a camera; a propeller; a laser on a tilt joint.
            ("body", "neck", r, [0.0, 0.0, 0.2], 0.5, true),
            ("neck", "head", r, [0.0, 0.0, 0.05], 0.8, true),
            ("head", "eye_camera", f, [0.05, 0.0, 0.0], 0.0, false),
            ("body", "prop", "continuous", [0.0, 0.0, 0.1], 0.05, true),
            ("body", "tilt", r, [0.1, 0.0, 0.1], 0.001, false),
        ],
    );
    let m = Model::from_urdf_str(&urdf, &LoadOptions::default()).unwrap();
    let names: Vec<&str> = m
        .end_effectors()
        .iter()
        .map(|e| m.links()[e.link.idx()].name.as_str())
        .collect();
    assert_eq!(names, ["leg_contact", "hand_grasp", "wrist2"]);
    // The limbs: the wheel's joint is not part of the leg's; the fingers are not the arm's.
    let limb = |i: usize| -> Vec<&str> {
        m.end_effectors()[i]
            .limb
            .iter()
            .map(|j| m.joints()[j.idx()].name.as_str())
            .collect()
    };
    assert_eq!(limb(0), ["hip_joint", "knee_joint"]);
    assert_eq!(limb(1), ["shoulder_joint", "elbow_joint", "wrist_joint"]);
    assert_eq!(limb(2), ["shoulder2_joint", "elbow2_joint", "wrist2_joint"]);
    let why = |link: &str| {
        climb::model::explain_end_effectors(&m)
            .into_iter()
            .find(|c| m.links()[c.link.idx()].name == link)
            .unwrap_or_else(|| panic!("{link}"))
            .why
    };
    for (link, phrase) in [
        ("wheel", "'leg_contact' is this limb's contact link"),
        ("leg_contact", "a contact frame by its name ('contact')"),
        ("hand_grasp", "a contact link by its name ('grasp')"),
        ("f1_tip", "a finger of the hand whose palm is 'hand_grasp'"),
        ("jaw", "a finger of the hand whose palm is 'wrist2'"),
        ("eye_camera", "a sensor frame ('camera' in its name)"),
        ("prop", "a rotor or wheel"),
        ("tilt", "no collision geometry and 0.001 kg"),
    ] {
        assert!(why(link).contains(phrase), "{link}: {}", why(link));
    }
    // The head: pruned by its name once its camera frame is set aside.
    let head = m.link_id("head").unwrap();
    assert!(!climb::model::explain_end_effectors(&m)
        .iter()
        .any(|c| c.link == head && c.chosen));
    // A double pendulum on continuous joints is a limb (its tip's mass is off the axis), and
    // a chain that is long compared with its carrier is an arm, not a finger.
    let pendulum = tree_urdf(
        "base",
        &[
            ("base", "l1", "continuous", [0.0, 0.0, 0.0], 1.0, true),
            ("l1", "l2", "continuous", [0.0, 0.0, -0.5], 1.0, true),
        ],
    )
    .replace(
        r#"<link name="l2"><inertial>"#,
        r#"<link name="l2"><inertial><origin xyz="0 0 -0.5"/>"#,
    );
    let m = Model::from_urdf_str(&pendulum, &LoadOptions::default()).unwrap();
    assert_eq!(m.end_effector_name(EndEffectorId(0)), "l2");
}
