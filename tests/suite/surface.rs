//! Surface contacts (issue 11): a polygon of corners, each with its own cone, lying flat on
//! its hold; the resultant, moment and centre of pressure of the corner forces.

use std::path::Path;

use approx::assert_relative_eq;
use climb::check::{check, Cause, CheckSettings, Verdict};
use climb::model::Sidecar;
use climb::{HoldSet, Iso3, LoadOptions, Model, Stance, Vec3};

/// A 10 kg body on an ankle (pitch, axis y) 0.5 m below it, and a 1 kg foot whose sole is a
/// 0.2 × 0.1 m rectangle 0.05 m below the ankle.
const BLOCK: &str = r#"<robot name="block">
  <link name="body"><inertial><mass value="10"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="ankle" type="revolute"><parent link="body"/><child link="foot"/><origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1000" velocity="1"/></joint>
  <link name="foot"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>"#;

const SOLE: &str = "end_effectors:\n  - link: foot\n    surface: [[0.1, 0.05, -0.05], [-0.1, 0.05, -0.05], [-0.1, -0.05, -0.05], [0.1, -0.05, -0.05]]\n";

const FLOOR: &str =
    "holds:\n  - {id: floor, position: [0, 0, 0], normal: [0, 0, 1], friction: 0.8}\n";

fn block() -> Model {
    let side = Sidecar::from_yaml(SOLE, Path::new("block.yaml")).unwrap();
    Model::from_urdf_str(
        BLOCK,
        &LoadOptions {
            sidecar: Some(side),
            ..Default::default()
        },
    )
    .unwrap()
}

/// The stance with the body pitched by `theta` about the ankle, which stays above the hold.
fn leaning(m: &Model, holds: &HoldSet, theta: f64) -> Stance {
    let base = Iso3::new(
        Vec3::new(0.5 * theta.sin(), 0.0, 0.05 + 0.5 * theta.cos()),
        Vec3::new(0.0, theta, 0.0),
    );
    Stance::builder(m, holds)
        .base(base)
        .contacts([("foot".to_string(), "floor".to_string())])
        .build()
        .unwrap()
}

#[test]
fn a_flat_foot_holds_while_its_centre_of_mass_is_over_the_sole_and_its_cop_is_under_it() {
    let m = block();
    assert_eq!(m.end_effector_points("foot").unwrap().len(), 4);
    let holds = HoldSet::from_yaml(FLOOR, Path::new("floor.yaml")).unwrap();
    let theta: f64 = 0.1;
    let s = leaning(&m, &holds, theta);
    // The sole lies flat: the ankle undoes the lean.
    assert_relative_eq!(s.q[0], -theta, epsilon = 1e-6);
    assert!(s.residuals.iter().all(|r| *r < 1e-6));
    let r = check(&m, &holds, &s, &CheckSettings::default()).unwrap();
    assert_eq!(r.verdict, Verdict::Feasible, "{:?}", r.diagnosis);
    let sf = r.surfaces(&m, &s);
    assert_eq!(sf.len(), 1);
    let sf = &sf[0];
    // The floor carries the whole weight, through the centre of pressure under the centre of
    // mass (x = 10 kg · 0.5 sin θ / 11 kg).
    assert_relative_eq!(sf.force, Vec3::new(0.0, 0.0, 11.0 * 9.81), epsilon = 1e-6);
    let cop = sf.center_of_pressure.unwrap();
    assert_relative_eq!(
        cop,
        Vec3::new(5.0 * theta.sin() / 11.0, 0.0, 0.0),
        epsilon = 1e-6
    );
    assert_relative_eq!(sf.centroid, Vec3::zeros(), epsilon = 1e-6);
    assert_relative_eq!(
        sf.moment,
        (cop - sf.centroid).cross(&sf.force),
        epsilon = 1e-6
    );
    // Leaning so far that the centre of mass leaves the sole (x = 0.1125 > 0.1): no balance.
    let s = leaning(&m, &holds, 0.25);
    let r = check(&m, &holds, &s, &CheckSettings::default()).unwrap();
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert!(
        r.diagnosis
            .iter()
            .any(|d| matches!(d.cause, Cause::NoBalance { .. })),
        "{:?}",
        r.diagnosis
    );
}

#[test]
fn degenerate_surfaces_are_refused_naming_the_corner() {
    for (surface, needle) in [
        ("[[0, 0, 0], [1, 0, 0]]", "surface has 2 corner(s)"),
        ("[[0, 0, 0], [1, 0, 0], [2, 0, 0]]", "on one line"),
        (
            "[[0, 0, 0], [1, 0, 0], [1, 1, 0.1], [0, 1, 0]]",
            "off the polygon's plane",
        ),
        ("[[0, 0, 0], [1, 1, 0], [1, 0, 0], [0, 1, 0]]", "cross over"),
        (
            "[[0, 0, 0], [2, 0, 0], [1, 0.5, 0], [2, 2, 0], [0, 2, 0]]",
            "not convex",
        ),
        ("[[0, 0, 0], [1, 0, 0], [0, .nan, 0]]", "not finite"),
    ] {
        let text = format!("end_effectors:\n  - link: foot\n    surface: {surface}\n");
        let side = Sidecar::from_yaml(&text, Path::new("block.yaml")).unwrap();
        let e = Model::from_urdf_str(
            BLOCK,
            &LoadOptions {
                sidecar: Some(side),
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains(needle) && e.contains("block.yaml:2") && e.contains("end_effectors[0]"),
            "{e}"
        );
    }
}

#[test]
fn surface_auto_takes_the_face_of_the_collision_box_or_hull_away_from_the_limb() {
    // The block's foot with a 0.2 × 0.1 × 0.05 box below the ankle: `auto` is its bottom
    // face, the sole given by hand above.
    let boxed = BLOCK.replace(
        r#"<link name="foot"><inertial>"#,
        r#"<link name="foot"><collision><origin xyz="0 0 -0.025"/><geometry><box size="0.2 0.1 0.05"/></geometry></collision><inertial>"#,
    );
    let side = Sidecar::from_yaml(
        "end_effectors:\n  - {link: foot, surface: auto}\n",
        Path::new("auto.yaml"),
    )
    .unwrap();
    let m = Model::from_urdf_str(
        &boxed,
        &LoadOptions {
            sidecar: Some(side),
            ..Default::default()
        },
    )
    .unwrap();
    let mut corners: Vec<[f64; 3]> = m
        .end_effectors()
        .iter()
        .map(|e| [e.offset.x, e.offset.y, e.offset.z])
        .collect();
    corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(
        corners,
        [
            [-0.1, -0.05, -0.05],
            [-0.1, 0.05, -0.05],
            [0.1, -0.05, -0.05],
            [0.1, 0.05, -0.05]
        ]
    );
    let holds = HoldSet::from_yaml(FLOOR, Path::new("floor.yaml")).unwrap();
    let r = check(
        &m,
        &holds,
        &leaning(&m, &holds, 0.1),
        &CheckSettings::default(),
    )
    .unwrap();
    assert_eq!(r.verdict, Verdict::Feasible);
    // A mesh cube (0.2 m) on a revolute joint about its own centre: the face toward −z.
    let side = Sidecar::from_yaml(
        "end_effectors:\n  - {link: tip, surface: auto}\n",
        Path::new("auto.yaml"),
    )
    .unwrap();
    let m = Model::from_urdf_file_with(
        crate::common::repo("tests/corpus/meshes/mesh_bot/urdf/mesh_bot.urdf"),
        &LoadOptions {
            sidecar: Some(side),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(m.end_effectors().len(), 4);
    for e in m.end_effectors() {
        // (the mesh's vertices are single precision)
        assert_relative_eq!(e.offset.z, -0.1, epsilon = 1e-6);
        assert_relative_eq!(e.offset.x.abs(), 0.1, epsilon = 1e-6);
        assert_relative_eq!(e.offset.y.abs(), 0.1, epsilon = 1e-6);
    }
    // A sphere has no face; a word other than auto is refused.
    for (urdf, text, needle) in [
        (
            BLOCK.replace(
                r#"<link name="foot"><inertial>"#,
                r#"<link name="foot"><collision><geometry><sphere radius="0.05"/></geometry></collision><inertial>"#,
            ),
            "end_effectors:\n  - {link: foot, surface: auto}\n",
            "needs a collision box or mesh",
        ),
        (
            BLOCK.to_string(),
            "end_effectors:\n  - {link: foot, surface: sole}\n",
            "surface: 'sole': give corners",
        ),
    ] {
        let side = Sidecar::from_yaml(text, Path::new("auto.yaml")).unwrap();
        let e = Model::from_urdf_str(
            &urdf,
            &LoadOptions {
                sidecar: Some(side),
                ..Default::default()
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(needle) && e.contains("auto.yaml:2"), "{e}");
    }
}
