//! Collision: each primitive pair against hand-computed distances, URDF's cylinder axis,
//! environment obstacles on both sides, the Lemur stances (folded limb, finger through the
//! wall, the bundled stances clean), mesh robots (STL, OBJ, binary STL with a "solid"
//! header, scale), the pair filter and degenerate shapes.

use approx::assert_relative_eq;
use climb::check::{check, Cause, CheckSettings, Verdict};
use climb::collision::{check_collisions, CollisionData, CollisionSettings, Environment, Other};
use climb::collision::{CollisionModel, PairReason};
use climb::{Data, HoldSet, Model, Stance};

use crate::common::repo;

const INR: &str = r#"<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// Two shapes on links that are not neighbours: `a` on the base, `b` on a tip that a
/// prismatic joint `dx` moves along x and a second prismatic `dz` along z, from x = 2 m.
fn two_shapes(a: &str, b: &str) -> Model {
    two_shapes_along(a, b, "0 0 1")
}

/// As [`two_shapes`], with the second prismatic joint `dz` along `axis`.
fn two_shapes_along(a: &str, b: &str, axis: &str) -> Model {
    let urdf = format!(
        r#"<robot name="pair">
  <link name="base">{INR}<collision><geometry>{a}</geometry></collision></link>
  <link name="mid">{INR}</link>
  <link name="tip">{INR}<collision><geometry>{b}</geometry></collision></link>
  <joint name="dx" type="prismatic"><origin xyz="2 0 0"/><parent link="base"/><child link="mid"/><axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="dz" type="prismatic"><parent link="mid"/><child link="tip"/><axis xyz="{axis}"/><limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
</robot>"#
    );
    Model::from_urdf_str(&urdf, &Default::default()).unwrap()
}

/// Signed distance between the two shapes with the tip at (x, 0, z).
fn distance(m: &Model, x: f64, z: f64) -> f64 {
    let cm = CollisionModel::new(m, &Default::default()).unwrap();
    assert_eq!(cm.pairs.len(), 1, "one pair to check");
    let env = Environment::default();
    let mut cd = CollisionData::new(&cm, &env);
    let mut data = Data::new(m);
    let q = m.q_from_named([("dx", x - 2.0), ("dz", z)]).unwrap();
    climb::forward_kinematics(m, &mut data, &m.default_base_pose, &q).unwrap();
    check_collisions(m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
    cd.min_distance
}

#[test]
fn primitive_pairs_match_hand_computed_distances() {
    let sph = |r: f64| format!(r#"<sphere radius="{r}"/>"#);
    // sphere–sphere: centres 1 m apart, radii 0.1 and 0.2.
    let m = two_shapes(&sph(0.1), &sph(0.2));
    assert_relative_eq!(distance(&m, 1.0, 0.0), 0.7, epsilon = 1e-9);
    assert_relative_eq!(distance(&m, 0.2, 0.0), -0.1, epsilon = 1e-9);
    // box–sphere: 0.2 m cube, sphere r 0.1 at x = 1 (face) and at the corner diagonal.
    let m = two_shapes(r#"<box size="0.2 0.2 0.2"/>"#, &sph(0.1));
    assert_relative_eq!(distance(&m, 1.0, 0.0), 0.8, epsilon = 1e-9);
    let d = distance(&m, 1.1, 1.1);
    assert_relative_eq!(d, (2.0f64 * 1.0 * 1.0).sqrt() - 0.1, epsilon = 1e-6);
    // capsule–capsule (both along z, r 0.05, length 0.4): side by side 1 m apart.
    let cap = r#"<capsule radius="0.05" length="0.4"/>"#;
    let m = two_shapes(cap, cap);
    assert_relative_eq!(distance(&m, 1.0, 0.0), 0.9, epsilon = 1e-6);
    // Stacked along z: cap ends 0.2 + 0.05 from each centre.
    assert_relative_eq!(distance(&m, 0.0, 1.0), 1.0 - 0.5, epsilon = 1e-6);
}

#[test]
fn urdf_cylinders_stand_along_z_not_parrys_y() {
    // Cylinder r 0.1, length 1.0 along URDF's z; a sphere r 0.1 above it and beside it.
    let m = two_shapes(
        r#"<cylinder radius="0.1" length="1.0"/>"#,
        r#"<sphere radius="0.1"/>"#,
    );
    assert_relative_eq!(distance(&m, 0.0, 1.0), 1.0 - 0.5 - 0.1, epsilon = 1e-6);
    assert_relative_eq!(distance(&m, 1.0, 0.0), 1.0 - 0.1 - 0.1, epsilon = 1e-6);
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    assert!(cm.shapes[0].description().starts_with("cylinder"));
    // Along y (where parry's own axis points) the cylinder is only 0.1 thick: a sphere 1 m
    // off along y is 0.8 m away, not the 0.4 m of a cylinder left standing along y.
    let m = two_shapes_along(
        r#"<cylinder radius="0.1" length="1.0"/>"#,
        r#"<sphere radius="0.1"/>"#,
        "0 1 0",
    );
    assert_relative_eq!(distance(&m, 0.0, 1.0), 1.0 - 0.1 - 0.1, epsilon = 1e-6);
    assert_relative_eq!(distance(&m, 0.0, 0.45), 0.45 - 0.1 - 0.1, epsilon = 1e-6);
}

/// Signed distance of a ball r 0.1 at height `z` from the half-space through the origin
/// whose free side is along `normal_z` (+1: the ground, solid below; −1: a ceiling, solid
/// above).
fn ball_over_plane(z: f64, normal_z: f64) -> f64 {
    let m = two_shapes(r#"<sphere radius="0.01"/>"#, r#"<sphere radius="0.1"/>"#);
    let holds = HoldSet::from_yaml(
        &format!("environment:\n  - name: ground\n    half_space: {{point: [0, 0, 0], normal: [0, 0, {normal_z}]}}\n"),
        std::path::Path::new("ground.yaml"),
    )
    .unwrap();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::from_holds(&holds).unwrap();
    let mut cd = CollisionData::new(&cm, &env);
    let mut data = Data::new(&m);
    // base sphere far out on the free side; tip sphere at height z.
    let base_z = 10.0 * normal_z;
    let base = climb::iso_from_pose(&[0.0, 0.0, base_z, 0.0, 0.0, 0.0]);
    let q = m.q_from_named([("dz", z - base_z)]).unwrap();
    climb::forward_kinematics(&m, &mut data, &base, &q).unwrap();
    check_collisions(&m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
    let h = cd.closest.unwrap();
    assert!(
        matches!(h.b, Other::Obstacle(0)),
        "the closest pair is the tip and the ground"
    );
    h.distance
}

#[test]
fn regression_parry_half_space_side_is_not_flipped() {
    // parry 0.31's contact(shape, half-space) puts the solid on the wrong side; climb asks
    // contact(half-space, shape). A ball r 0.1 at height 0.5 is 0.4 above the ground; at
    // −0.3 it is 0.4 deep. Under a ceiling (normal down) the sides swap.
    assert_relative_eq!(ball_over_plane(0.5, 1.0), 0.4, epsilon = 1e-9);
    assert_relative_eq!(ball_over_plane(-0.3, 1.0), -0.4, epsilon = 1e-9);
    assert_relative_eq!(ball_over_plane(-0.5, -1.0), 0.4, epsilon = 1e-9);
    assert_relative_eq!(ball_over_plane(0.3, -1.0), -0.4, epsilon = 1e-9);
}

#[test]
fn lemur_limb_folded_through_the_chassis_collides() {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let wall = HoldSet::from_file(repo("holds/lemur_wall.yaml")).unwrap();
    let mut spec = wall.stance("three_limbs").unwrap().clone();
    spec.joints.retain(|(j, _)| !j.starts_with("rr_"));
    spec.joints.extend([
        ("rr_shoulder".to_string(), 1.2),
        ("rr_elbow".to_string(), 2.2),
    ]);
    let s = Stance::from_spec(&m, &wall, &spec, &Default::default()).unwrap();
    let mut cs = CheckSettings::default();
    cs.program.torque_limit = Some(5.0);
    let r = check(&m, &wall, &s, &cs).unwrap();
    assert!(r.statics_feasible, "the forces would hold it");
    assert_eq!(
        r.verdict,
        Verdict::Infeasible,
        "but the limb is inside the chassis"
    );
    assert!(
        r.collisions.iter().any(|c| c.a == "chassis"
            && c.b.starts_with("rr_")
            && c.depth > 0.01
            && c.kind == "self"),
        "{:?}",
        r.collisions
    );
    assert!(r
        .diagnosis
        .iter()
        .any(|d| matches!(d.cause, Cause::Collision { .. })));
}

#[test]
fn lemur_finger_through_the_wall_collides() {
    // The lifted rr limb of `three_limbs` with its wrist straight: its finger (0.08 m,
    // pointing at the wall) reaches 1 cm behind the wall plane.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let wall = HoldSet::from_file(repo("holds/lemur_wall.yaml")).unwrap();
    let mut spec = wall.stance("three_limbs").unwrap().clone();
    for (j, v) in spec.joints.iter_mut() {
        if j == "rr_wrist" {
            *v = 0.0;
        }
    }
    let s = Stance::from_spec(&m, &wall, &spec, &Default::default()).unwrap();
    let r = check(&m, &wall, &s, &CheckSettings::default()).unwrap();
    let hit = r
        .collisions
        .iter()
        .find(|c| c.a == "rr_finger" && c.b == "wall")
        .expect("finger in the wall");
    assert_relative_eq!(hit.depth, 0.01, epsilon = 1e-9);
    assert_eq!(hit.kind, "environment");
}

#[test]
fn bundled_stances_are_collision_free() {
    let lemur = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let ff = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    for (m, file, stance) in [
        (&lemur, "lemur_wall", "feasible"),
        (&lemur, "lemur_wall", "overloaded"),
        (&lemur, "flat", "stand"),
        (&ff, "chimney", "start"),
    ] {
        let set = HoldSet::from_file(repo(&format!("holds/{file}.yaml"))).unwrap();
        let s =
            Stance::from_spec(m, &set, set.stance(stance).unwrap(), &Default::default()).unwrap();
        let r = check(m, &set, &s, &CheckSettings::default()).unwrap();
        assert!(
            r.collisions.is_empty(),
            "{file}/{stance}: {:?}",
            r.collisions
        );
        assert!(
            r.min_distance.unwrap() > 0.01,
            "{file}/{stance}: {:?}",
            r.min_distance
        );
    }
}

#[test]
fn lemur_pair_filter_lists_neighbours_and_nothing_touches_at_zero() {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    assert_eq!(cm.shapes.len(), 21);
    let adjacent = cm
        .disabled
        .iter()
        .filter(|d| d.2 == PairReason::Adjacent)
        .count();
    assert_eq!(
        adjacent, 16,
        "chassis–upper, upper–fore, fore–hand, hand+finger–fore per limb"
    );
    assert!(cm.disabled.iter().all(|d| d.2 != PairReason::TouchAtZero));
    // Shapes of one body (the finger rod and tip) are never paired.
    for &(i, j) in &cm.pairs {
        assert_ne!(cm.shapes[i].body, cm.shapes[j].body);
    }
}

#[test]
fn sidecar_allowed_pairs_are_not_checked() {
    let side = climb::model::Sidecar::from_yaml(
        "allowed_collisions: [[fl_fore, fr_fore]]\n",
        std::path::Path::new("lemur.yaml"),
    )
    .unwrap();
    let opts = climb::LoadOptions {
        sidecar: Some(side),
        ..Default::default()
    };
    let m = Model::from_urdf_file_with(repo("robots/lemur.urdf"), &opts).unwrap();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let (a, b) = (m.link_id("fl_fore").unwrap(), m.link_id("fr_fore").unwrap());
    assert!(cm
        .disabled
        .iter()
        .any(|d| d.2 == PairReason::Allowed && ((d.0, d.1) == (a, b) || (d.0, d.1) == (b, a))));
    // The configuration that crosses the two forearms is then collision-free.
    let mut data = Data::new(&m);
    let q = m
        .q_from_named([("fl_shoulder", -1.2), ("fr_shoulder", 1.2)])
        .unwrap();
    climb::forward_kinematics(&m, &mut data, &m.default_base_pose, &q).unwrap();
    let env = Environment::default();
    let mut cd = CollisionData::new(&cm, &env);
    check_collisions(&m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
    assert!(cd.hits.is_empty(), "{:?}", cd.hits);
}

#[test]
fn mesh_robots_load_stl_obj_and_binary_stl_as_hulls() {
    for (file, extent_b) in [("mesh_bot", 0.1), ("mesh_bot_binary", 0.2)] {
        let m = Model::from_urdf_file(repo(&format!(
            "tests/corpus/meshes/mesh_bot/urdf/{file}.urdf"
        )))
        .unwrap();
        let cm = CollisionModel::new(&m, &Default::default()).unwrap();
        assert!(
            cm.shapes
                .iter()
                .all(|s| s.description().contains("hull of")),
            "{:?}",
            cm.shapes
        );
        // Cubes of half-size 0.1 (the second scaled ×2 along x in the binary fixture), 1 m apart.
        let env = Environment::default();
        let mut cd = CollisionData::new(&cm, &env);
        let mut data = Data::new(&m);
        let q = vec![0.0; m.nq()];
        climb::forward_kinematics(&m, &mut data, &m.default_base_pose, &q).unwrap();
        check_collisions(&m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
        assert_relative_eq!(cd.min_distance, 1.0 - 0.1 - extent_b, epsilon = 1e-6);
        // Pushed together by 0.9 m: overlap.
        let q = m.q_from_named([("j1", -0.9)]).unwrap();
        climb::forward_kinematics(&m, &mut data, &m.default_base_pose, &q).unwrap();
        check_collisions(&m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
        assert_eq!(cd.hits.len(), 1);
        assert_relative_eq!(cd.hits[0].distance, 0.1 - 0.1 - extent_b, epsilon = 1e-6);
    }
}

#[test]
fn degenerate_and_missing_shapes_are_errors_naming_the_link() {
    let m = two_shapes(r#"<box size="0.2 0 0.2"/>"#, r#"<sphere radius="0.1"/>"#);
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("link 'base'") && e.contains("box size"), "{e}");
    let m = two_shapes(r#"<sphere radius="0.1"/>"#, r#"<sphere radius="-1"/>"#);
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("link 'tip'") && e.contains("-1"), "{e}");
    let m = Model::from_urdf_file(repo("tests/corpus/meshes/mesh_bot/urdf/mesh_bot_flat.urdf"))
        .unwrap();
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("link 'base'") && e.contains("flat"), "{e}");
    let m = Model::from_urdf_file(repo(
        "tests/corpus/meshes/mesh_bot/urdf/mesh_bot_missing.urdf",
    ))
    .unwrap();
    assert!(
        m.warnings.iter().any(|w| w.contains("nope.stl")),
        "loading warns: {:?}",
        m.warnings
    );
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("package://mesh_bot/meshes/nope.stl")
            && e.contains("tried")
            && e.contains("mesh_bot/meshes/nope.stl"),
        "{e}"
    );
}

#[test]
fn margin_counts_near_misses() {
    let m = two_shapes(r#"<sphere radius="0.1"/>"#, r#"<sphere radius="0.1"/>"#);
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::default();
    let mut cd = CollisionData::new(&cm, &env);
    let mut data = Data::new(&m);
    let q = m.q_from_named([("dx", 0.25 - 2.0)]).unwrap();
    climb::forward_kinematics(&m, &mut data, &m.default_base_pose, &q).unwrap();
    let s = CollisionSettings {
        margin: 0.1,
        ..Default::default()
    };
    check_collisions(&m, &cm, &env, &data, &s, &mut cd).unwrap();
    assert_eq!(cd.hits.len(), 1);
    assert_relative_eq!(cd.hits[0].distance, 0.05, epsilon = 1e-9);
    check_collisions(&m, &cm, &env, &data, &CollisionSettings::default(), &mut cd).unwrap();
    assert!(cd.hits.is_empty());
}

#[test]
fn regression_shape_errors_name_the_urdf_and_what_is_wrong() {
    // Collision-shape errors named the link but not the file; a zero mesh scale was shown
    // as "scale: [[0.0, 0.0, 0.0]]" without saying what was wrong with it.
    let dir = std::env::temp_dir().join(format!("climb-shape-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = |geom: &str| {
        format!(
            r#"<robot name="r"><link name="a">{INR}<collision><geometry>{geom}</geometry></collision></link><link name="b">{INR}</link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let file = dir.join("bad_box.urdf");
    std::fs::write(&file, urdf(r#"<box size="0 1 1"/>"#)).unwrap();
    let m = Model::from_urdf_file(&file).unwrap();
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad_box.urdf:1: link 'a'") && e.contains("box size"),
        "{e}"
    );
    let file = dir.join("bad_scale.urdf");
    std::fs::write(&file, urdf(r#"<mesh filename="x.stl" scale="0 0 0"/>"#)).unwrap();
    let m = Model::from_urdf_file(&file).unwrap();
    let e = CollisionModel::new(&m, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad_scale.urdf")
            && e.contains("[0, 0, 0]: every factor must be finite and nonzero"),
        "{e}"
    );
    // A mesh that exists but is a device or a directory is not "not found" (and a device is
    // never read: /dev/zero would not end).
    for dev in ["/dev/null", "/dev/zero"] {
        let file = dir.join("dev_mesh.urdf");
        std::fs::write(&file, urdf(&format!(r#"<mesh filename="{dev}"/>"#))).unwrap();
        let m = Model::from_urdf_file(&file).unwrap();
        let e = CollisionModel::new(&m, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("dev_mesh.urdf")
                && e.contains(&format!("{dev} is not a regular file"))
                && !e.contains("not found"),
            "{e}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn regression_package_uris_resolve_from_a_relative_urdf_path() {
    // `cd DIR && climb collide ./robot.urdf` walked up from "." only and missed
    // `package://mesh_bot/…` two folders up.
    let dir = repo("tests/corpus/meshes/mesh_bot/urdf");
    for path in ["./mesh_bot.urdf", "mesh_bot.urdf"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_climb"))
            .args(["collide", path, "--json"])
            .current_dir(&dir)
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{path}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(doc["shapes"].as_u64(), Some(2), "{doc}");
    }
}

#[test]
fn a_limb_in_no_contact_is_retracted_clear_of_the_wall_instead_of_left_at_zero() {
    // Lemur's three-limb stance without the lifted limb's angles: at q = 0 its finger is
    // 10 mm into the wall. The collision-free stance retracts it, keeps every given angle,
    // and leaves the contact limbs on their holds.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let set = HoldSet::from_file(repo("holds/lemur_wall.yaml")).unwrap();
    let mut spec = set.stance("three_limbs").unwrap().clone();
    spec.joints.retain(|(j, _)| !j.starts_with("rr_"));
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::from_holds(&set).unwrap();
    let at_zero = Stance::from_spec(&m, &set, &spec, &Default::default()).unwrap();
    assert!(climb::check::stance_collides(&m, &set, &at_zero, &cm, &env).unwrap());
    let s = climb::check::collision_free_stance(&m, &set, &spec, &Default::default(), &cm, &env, 4)
        .unwrap();
    assert!(!climb::check::stance_collides(&m, &set, &s, &cm, &env).unwrap());
    for (j, v) in &spec.joints {
        assert_eq!(s.q[m.coordinate_index(j).unwrap()], *v, "{j}");
    }
    let rr: Vec<f64> = ["rr_shoulder", "rr_elbow", "rr_wrist"]
        .iter()
        .map(|j| s.q[m.coordinate_index(j).unwrap()])
        .collect();
    assert!(rr.iter().any(|v| v.abs() > 0.1), "{rr:?}");
    assert!(s.residuals.iter().all(|r| *r < 1e-6));
    // Retracted: its fingertip nearer the chassis than at q = 0.
    let tip = |s: &Stance| {
        let mut d = Data::new(&m);
        climb::forward_kinematics(&m, &mut d, &s.base, &s.q).unwrap();
        climb::contact_positions(&m, &mut d);
        (d.contact_positions[3] - s.base.translation.vector).norm()
    };
    assert!(
        tip(&s) < tip(&at_zero) - 0.01,
        "{} {}",
        tip(&s),
        tip(&at_zero)
    );
}

#[test]
fn a_shapes_probes_reach_as_deep_into_a_half_space_as_the_shape_itself() {
    // Every kind of shape, turned by its origin, against parry's support map (the shape's
    // deepest point along the half-space's normal): exact for all but the cylinder, whose
    // rims are 8 points (at most r·(1 − cos 22.5°) short).
    let prims = [
        ("<box size=\"0.2 0.04 0.03\"/>", 0.0),
        ("<sphere radius=\"0.05\"/>", 0.0),
        ("<capsule radius=\"0.03\" length=\"0.2\"/>", 0.0),
        (
            "<cylinder radius=\"0.15\" length=\"0.05\"/>",
            0.15 * (1.0 - 22.5f64.to_radians().cos()),
        ),
    ];
    let mut models: Vec<(Model, f64)> = prims
        .iter()
        .map(|(g, tol)| {
            let urdf = format!(
                r#"<robot name="one"><link name="base">{INR}<collision><origin xyz="0.01 -0.02 0.03" rpy="0.3 -0.5 0.9"/><geometry>{g}</geometry></collision></link></robot>"#
            );
            (Model::from_urdf_str(&urdf, &Default::default()).unwrap(), *tol)
        })
        .collect();
    let mesh = Model::from_urdf_file(repo(
        "tests/corpus/meshes/mesh_bot/urdf/mesh_bot_binary.urdf",
    ))
    .unwrap();
    models.push((mesh, 0.0));
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
    for (m, tol) in &models {
        let cm = CollisionModel::new(m, &Default::default()).unwrap();
        let mut data = Data::new(m);
        for _ in 0..20 {
            let (base, q) = crate::common::random_config(m, &mut rng);
            climb::forward_kinematics(m, &mut data, &base, &q).unwrap();
            let n = nalgebra::Vector3::new(
                rand::Rng::random_range(&mut rng, -1.0..1.0),
                rand::Rng::random_range(&mut rng, -1.0..1.0),
                rand::Rng::random_range(&mut rng, -1.0..1.0),
            )
            .normalize();
            for s in &cm.shapes {
                let world = data.world_from_body[s.body.0 as usize];
                let probes = s.probes();
                assert!(!probes.is_empty());
                // The deepest along −n: max over probes of −(c·n) + r.
                let deepest = probes
                    .iter()
                    .map(|(c, r)| -(world * nalgebra::Point3::from(*c)).coords.dot(&n) + r)
                    .fold(f64::MIN, f64::max);
                let pose = climb::collision::to_pose(&(world * s.body_from_shape));
                let dir = parry3d_f64::math::Vector::new(-n.x, -n.y, -n.z);
                let sp = s.shape.as_support_map().unwrap().support_point(&pose, dir);
                let exact = -(sp.x * n.x + sp.y * n.y + sp.z * n.z);
                assert!(
                    deepest <= exact + 1e-9 && deepest >= exact - tol - 1e-9,
                    "{}: probes {deepest}, shape {exact}",
                    s.description()
                );
            }
        }
    }
}
