//! Contacts where the robot's collision geometry meets the hold (issue 11): the support point
//! of the end effector's shapes toward the hold, recomputed from the body's orientation, the
//! link origin only without geometry; IK, the check and collisions use it.

use std::path::Path;

use approx::assert_relative_eq;
use climb::check::{check, CheckSettings, Verdict};
use climb::collision::{CollisionModel, Environment};
use climb::model::{ContactGeometry, EndEffectorId};
use climb::{Data, HoldSet, Model, Stance, Vec3};

/// A two-joint arm on a fixed base (pitch joints about y, 0.4 m links) ending in a link `tip`
/// welded at the forearm's end (its origin is the wrist centre) that carries `geometry`
/// (collision elements).
fn arm_urdf(geometry: &str) -> String {
    let inertial = |x: f64, m: f64| {
        format!(
            r#"<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-2" iyz="0" izz="1e-2"/></inertial>"#
        )
    };
    let limit = r#"<axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="1"/>"#;
    format!(
        r#"<robot name="arm">
  <link name="world"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0 0 0.5"/></joint>
  <link name="base">{}</link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>{limit}</joint>
  <link name="upper">{}</link>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="0.4 0 0"/>{limit}</joint>
  <link name="fore">{}</link>
  <joint name="wrist" type="fixed"><parent link="fore"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>
  <link name="tip">{geometry}</link>
</robot>"#,
        inertial(0.0, 1.0),
        inertial(0.2, 1.0),
        inertial(0.2, 0.5)
    )
}

fn arm(geometry: &str) -> Model {
    Model::from_urdf_str(&arm_urdf(geometry), &Default::default()).unwrap()
}

/// The tip's link origin in world.
fn tip_origin(m: &Model, data: &Data) -> Vec3 {
    let l = &m.links()[m.link_id("tip").unwrap().idx()];
    (data.world_from_body[l.body.idx()] * l.body_from_link)
        .translation
        .vector
}

const SPHERE: &str = r#"<collision><geometry><sphere radius="0.03"/></geometry></collision>"#;

#[test]
fn a_sphere_touches_at_its_centre_minus_r_n_in_every_orientation() {
    let m = arm(SPHERE);
    assert!(matches!(
        m.end_effectors()[0].contact,
        ContactGeometry::Support(_)
    ));
    let mut data = Data::new(&m);
    let n = Vec3::new(0.3, 0.0, 1.0).normalize();
    data.set_contact_normals([(EndEffectorId(0), n)]);
    for (a, b) in [(0.0, 0.0), (-0.7, 0.4), (0.5, -2.0), (1.3, 1.1)] {
        let q = m.q_from_named([("shoulder", a), ("elbow", b)]).unwrap();
        climb::update_kinematics(&m, &mut data, &m.default_base_pose, &q, &Vec3::zeros()).unwrap();
        // The sphere's centre is the tip link's origin.
        let centre = tip_origin(&m, &data);
        assert!((data.contact_positions[0] - (centre - n * 0.03)).norm() < 1e-14);
        // The Jacobian is the body-fixed point's: central differences of that point.
        let point = data.contact_points[0];
        let body = m.end_effectors()[0].body.idx();
        for c in 0..m.nq() {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[c] += 1e-6;
            qm[c] -= 1e-6;
            let mut d2 = Data::new(&m);
            climb::forward_kinematics(&m, &mut d2, &m.default_base_pose, &qp).unwrap();
            let pp = (d2.world_from_body[body] * nalgebra::Point3::from(point)).coords;
            climb::forward_kinematics(&m, &mut d2, &m.default_base_pose, &qm).unwrap();
            let pm = (d2.world_from_body[body] * nalgebra::Point3::from(point)).coords;
            let fd = (pp - pm) / 2e-6;
            let col = data.contact_jacobians[0].column(m.base.nv() + c);
            let j = Vec3::new(col[0], col[1], col[2]);
            assert!((fd - j).norm() < 1e-8, "{fd} {j}");
        }
    }
    // Without a hold normal: the link origin.
    let mut data = Data::new(&m);
    let q = vec![0.3, -0.2];
    climb::update_kinematics(&m, &mut data, &m.default_base_pose, &q, &Vec3::zeros()).unwrap();
    assert!((data.contact_positions[0] - tip_origin(&m, &data)).norm() < 1e-15);
}

const FLOOR: &str = r#"
holds:
  - id: pad
    position: [0.55, 0.0, 0.1]
    normal: [0, 0, 1]
    friction: 0.8
environment:
  - name: floor
    half_space: {point: [0, 0, 0.1], normal: [0, 0, 1]}
stances:
  - name: touch
    contacts: {tip: pad}
"#;

fn touch(m: &Model) -> (HoldSet, Stance, climb::check::CheckReport) {
    let holds = HoldSet::from_yaml(FLOOR, Path::new("floor.yaml")).unwrap();
    let s = Stance::from_spec(
        m,
        &holds,
        holds.stance("touch").unwrap(),
        &Default::default(),
    )
    .unwrap();
    let cm = CollisionModel::new(m, &Default::default()).unwrap();
    let env = Environment::from_holds(&holds).unwrap();
    let r = climb::check::check_with(m, &holds, &s, &CheckSettings::default(), Some((&cm, &env)))
        .unwrap();
    (holds, s, r)
}

#[test]
fn a_gripper_whose_origin_is_the_wrist_rests_its_pad_on_the_hold_not_inside_it() {
    // A 20 mm box pad ahead of the wrist centre: the contact is its face (or edge) on the
    // hold, and the stance is free of collision; with the contact pinned at the link origin
    // (a sidecar offset) the pad sinks 10 mm or more into the floor.
    let pad = r#"<collision><origin xyz="0.01 0 0"/><geometry><box size="0.02 0.04 0.04"/></geometry></collision>"#;
    let m = arm(pad);
    let (holds, s, r) = touch(&m);
    assert_eq!(r.verdict, Verdict::Feasible, "{:?}", r.collisions);
    assert!(r.collisions.is_empty(), "{:?}", r.collisions);
    assert!((r.contact_positions[0] - holds.get(s.contacts[0].hold).position).norm() < 1e-6);
    // The pad's lowest corner is on the floor (z = 0.1), the wrist centre above it.
    let lowest = |m: &Model, s: &Stance| {
        let data = s.kinematics(m, &holds).unwrap();
        let l = &m.links()[m.link_id("tip").unwrap().idx()];
        let pose = data.world_from_body[l.body.idx()] * l.body_from_link;
        let mut z = f64::INFINITY;
        for i in 0..8 {
            let c = nalgebra::Point3::new(
                0.01 + if i & 1 == 0 { -0.01 } else { 0.01 },
                if i & 2 == 0 { -0.02 } else { 0.02 },
                if i & 4 == 0 { -0.02 } else { 0.02 },
            );
            z = z.min((pose * c).z);
        }
        (z, pose.translation.vector.z)
    };
    let (z, wrist) = lowest(&m, &s);
    assert_relative_eq!(z, 0.1, epsilon = 1e-6);
    assert!(wrist > 0.1 + 1e-3, "{wrist}");
    let pinned = climb::model::Sidecar::from_yaml(
        "end_effectors: [{link: tip, offset: [0, 0, 0]}]",
        Path::new("pin.yaml"),
    )
    .unwrap();
    let opts = climb::LoadOptions {
        sidecar: Some(pinned),
        ..Default::default()
    };
    let pinned = Model::from_urdf_str(&arm_urdf(pad), &opts).unwrap();
    let (_, sp, _) = touch(&pinned);
    let (z, _) = lowest(&pinned, &sp);
    assert!(z < 0.1 - 0.005, "{z}");
}

#[test]
fn a_spherical_foot_stands_with_its_centre_r_above_the_hold() {
    let m = arm(SPHERE);
    let (holds, s, r) = touch(&m);
    assert_eq!(r.verdict, Verdict::Feasible);
    let hold = holds.get(s.contacts[0].hold);
    assert!((r.contact_positions[0] - hold.position).norm() < 1e-6);
    let data = s.kinematics(&m, &holds).unwrap();
    let centre = tip_origin(&m, &data);
    assert_relative_eq!(centre, hold.position + hold.normal * 0.03, epsilon = 1e-6);
    // A link without collision geometry touches at its origin, and says so.
    let bare = arm("");
    assert_eq!(bare.end_effectors()[0].contact, ContactGeometry::Origin);
    let (holds, s, r) = touch(&bare);
    assert_eq!(r.verdict, Verdict::Feasible);
    let data = s.kinematics(&bare, &holds).unwrap();
    assert!((tip_origin(&bare, &data) - holds.get(s.contacts[0].hold).position).norm() < 1e-6);
    assert_eq!(
        check(&bare, &holds, &s, &CheckSettings::default())
            .unwrap()
            .verdict,
        Verdict::Feasible
    );
}
