//! Jacobians, CoM Jacobian and gravity against finite differences of forward kinematics and
//! potential energy, on both bundled robots and a corpus of random trees of every base kind.

use approx::assert_relative_eq;
use climb::{Data, Iso3, Model, Vec3};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::common::gen::{random_urdf, Root};
use crate::common::{random_config, repo, step};

const G: Vec3 = Vec3::new(0.0, 0.0, -9.81);
const H: f64 = 1e-6;
/// Central differences with h = 1e-6 on O(1) quantities: truncation ~1e-12, round-off ~1e-10.
const TOL: f64 = 2e-8;

fn positions(model: &Model, data: &mut Data, base: &Iso3, q: &[f64]) -> (Vec<Vec3>, Vec3, f64) {
    climb::update_kinematics(model, data, base, q, &G).unwrap();
    let potential = -model.mass * G.dot(&data.com);
    (data.contact_positions.clone(), data.com, potential)
}

/// Checks every analytic Jacobian column and gravity entry against central differences.
fn check_against_fd(model: &Model, base: &Iso3, q: &[f64]) {
    let mut data = Data::new(model);
    climb::update_kinematics(model, &mut data, base, q, &G).unwrap();
    climb::com_jacobian(model, &mut data);
    let jac: Vec<DMatrix<f64>> = data.contact_jacobians.clone();
    let jcom = data.com_jacobian.clone();
    let grav = data.gravity.clone();
    for k in 0..model.nv() {
        let (bp, qp) = step(model, base, q, k, H);
        let (bm, qm) = step(model, base, q, k, -H);
        let (pp, cp, vp) = positions(model, &mut data, &bp, &qp);
        let (pm, cm, vm) = positions(model, &mut data, &bm, &qm);
        for (i, j) in jac.iter().enumerate() {
            let fd = (pp[i] - pm[i]) / (2.0 * H);
            for r in 0..3 {
                assert!(
                    (j[(r, k)] - fd[r]).abs() < TOL,
                    "{}: contact {} column {k} row {r}: analytic {} vs fd {}",
                    model.name,
                    model.end_effector_name(climb::model::EndEffectorId(i as u32)),
                    j[(r, k)],
                    fd[r]
                );
            }
        }
        let fdc = (cp - cm) / (2.0 * H);
        for r in 0..3 {
            assert!((jcom[(r, k)] - fdc[r]).abs() < TOL, "com column {k}");
        }
        let fdg = (vp - vm) / (2.0 * H);
        assert!(
            (grav[k] - fdg).abs() < TOL * (1.0 + model.mass * 10.0),
            "{}: gravity {k}: analytic {} vs fd {fdg}",
            model.name,
            grav[k]
        );
    }
}

#[test]
fn lemur_jacobians_and_gravity_match_finite_differences() {
    let model = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..10 {
        let (b, q) = random_config(&model, &mut rng);
        check_against_fd(&model, &b, &q);
    }
}

#[test]
fn free_flyer_jacobians_and_gravity_match_finite_differences() {
    let model = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..10 {
        let (b, q) = random_config(&model, &mut rng);
        check_against_fd(&model, &b, &q);
    }
}

#[test]
fn random_trees_match_finite_differences() {
    let mut count = 0;
    for (seed, root) in (0..60u64).map(|s| {
        (
            s,
            [Root::Free, Root::FloatingJoint, Root::Planar, Root::Fixed][s as usize % 4],
        )
    }) {
        let n = 3 + (seed as usize * 7) % 12;
        let text = random_urdf(seed, n, root);
        let model = Model::from_urdf_str(&text, &Default::default())
            .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{text}"));
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        for _ in 0..3 {
            let (b, q) = random_config(&model, &mut rng);
            check_against_fd(&model, &b, &q);
        }
        count += model.end_effectors().len();
    }
    assert!(
        count > 60,
        "the corpus should exercise many end effectors, got {count}"
    );
}

#[test]
fn frame_jacobian_matches_finite_differences_of_pose() {
    let model = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (b, q) = random_config(&model, &mut rng);
    let link = model.link_id("rl_hand").unwrap();
    climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
    let mut j6 = DMatrix::zeros(6, model.nv());
    climb::frame_jacobian(&model, &data, link, &mut j6);
    for k in 0..model.nv() {
        let (bp, qp) = step(&model, &b, &q, k, H);
        let (bm, qm) = step(&model, &b, &q, k, -H);
        climb::forward_kinematics(&model, &mut data, &bp, &qp).unwrap();
        let tp = climb::world_from_link(&model, &data, link);
        climb::forward_kinematics(&model, &mut data, &bm, &qm).unwrap();
        let tm = climb::world_from_link(&model, &data, link);
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * H);
        // Angular velocity: log of R+ R-ᵀ over 2h (world axes).
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * H);
        for r in 0..3 {
            assert!((j6[(r, k)] - v[r]).abs() < TOL, "linear row {r} col {k}");
            assert!(
                (j6[(3 + r, k)] - w[r]).abs() < TOL,
                "angular row {r} col {k}"
            );
        }
    }
}

#[test]
fn lemur_at_rest_holds_its_weight_in_the_base_rows() {
    let model = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut data = Data::new(&model);
    let q = vec![0.0; model.nq()];
    climb::update_kinematics(&model, &mut data, &Iso3::identity(), &q, &G).unwrap();
    assert_relative_eq!(data.gravity[2], 7.0 * 9.81, epsilon = 1e-12);
    assert_relative_eq!(data.gravity[0], 0.0, epsilon = 1e-12);
    // Moment about the base origin = (com - o) × (m g ẑ).
    let m = (data.com).cross(&Vec3::new(0.0, 0.0, 7.0 * 9.81));
    for k in 0..3 {
        assert_relative_eq!(data.gravity[3 + k], m[k], epsilon = 1e-12);
    }
}

#[test]
fn re_rooting_keeps_every_link_pose() {
    // The same robot with its base moved to a forearm: for the same joint values and the
    // forearm placed where the original model puts it, every link lands in the same place.
    let path = repo("robots/lemur.urdf");
    let a = Model::from_urdf_file(&path).unwrap();
    let side = climb::model::Sidecar {
        base_link: Some("fl_fore".into()),
        ..Default::default()
    };
    let opts = climb::LoadOptions {
        sidecar: Some(side),
        ..Default::default()
    };
    let b = Model::from_urdf_file_with(&path, &opts).unwrap();
    assert_eq!(b.links()[0].name, "fl_fore");
    assert_relative_eq!(a.mass, b.mass, epsilon = 1e-12);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (base, qa) = random_config(&a, &mut rng);
    let names: Vec<(String, f64)> = a
        .coordinates()
        .iter()
        .zip(&qa)
        .map(|(j, v)| (a.joints()[j.idx()].name.clone(), *v))
        .collect();
    let qb = b
        .q_from_named(names.iter().map(|(n, v)| (n.as_str(), *v)))
        .unwrap();
    let mut da = Data::new(&a);
    climb::update_kinematics(&a, &mut da, &base, &qa, &G).unwrap();
    let fore = climb::world_from_link(&a, &da, a.link_id("fl_fore").unwrap());
    let mut db = Data::new(&b);
    climb::update_kinematics(&b, &mut db, &fore, &qb, &G).unwrap();
    for l in a.links() {
        let ta = climb::world_from_link(&a, &da, a.link_id(&l.name).unwrap());
        let tb = climb::world_from_link(&b, &db, b.link_id(&l.name).unwrap());
        assert_relative_eq!(
            ta.translation.vector,
            tb.translation.vector,
            epsilon = 1e-12
        );
        assert!(ta.rotation.angle_to(&tb.rotation) < 1e-12, "{}", l.name);
    }
    assert_relative_eq!(da.com, db.com, epsilon = 1e-12);
    // Same joint gravity torques on the joints that are distal in both trees.
    for name in ["fr_wrist", "rl_elbow", "rr_shoulder"] {
        let ia = a.joint_offset() + a.coordinate_index(name).unwrap();
        let ib = b.joint_offset() + b.coordinate_index(name).unwrap();
        assert_relative_eq!(da.gravity[ia], db.gravity[ib], epsilon = 1e-10);
    }
}
