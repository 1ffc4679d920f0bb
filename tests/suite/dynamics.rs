//! Mass matrix and bias forces: symmetry, positive definiteness, consistency with RNEA and
//! with a body-by-body kinetic energy, and conservation of energy and momentum in free
//! motion integrated from them.

use approx::assert_relative_eq;
use climb::model::Base;
use climb::{Data, Iso3, Model, Vec3};
use nalgebra::{DMatrix, DVector, Translation3, Unit, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::gen::{random_urdf, Root};
use crate::common::{random_config, repo};

const G: Vec3 = Vec3::new(0.0, 0.0, -9.81);

fn models() -> Vec<Model> {
    let mut v = vec![
        Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap(),
        Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap(),
    ];
    for seed in 0..24u64 {
        let root = [Root::Free, Root::FloatingJoint, Root::Planar, Root::Fixed][seed as usize % 4];
        let text = random_urdf(1000 + seed, 4 + seed as usize % 9, root);
        v.push(Model::from_urdf_str(&text, &Default::default()).unwrap());
    }
    v
}

fn random_v(model: &Model, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..model.nv())
        .map(|_| rng.random_range(-1.5..1.5))
        .collect()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_matches_kinetic_energy() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for model in models() {
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let (b, q) = random_config(&model, &mut rng);
            climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
            climb::mass_matrix(&model, &mut data);
            let m = data.mass_matrix.clone();
            let asym = (&m - m.transpose()).abs().max();
            assert!(
                asym < 1e-12 * (1.0 + m.abs().max()),
                "{}: asymmetry {asym}",
                model.name
            );
            if model.nv() > 0 {
                let eig = m.clone().symmetric_eigen().eigenvalues;
                assert!(eig.min() > 0.0, "{}: not PD, eigenvalues {eig}", model.name);
            }
            let v = random_v(&model, &mut rng);
            let vv = DVector::from_column_slice(&v);
            let t_m = 0.5 * vv.dot(&(&m * &vv));
            let t_b = climb::kinetic_energy(&model, &mut data, &v).unwrap();
            assert_relative_eq!(t_m, t_b, epsilon = 1e-10, max_relative = 1e-10);
        }
    }
}

#[test]
fn rnea_minus_bias_is_mass_matrix_times_acceleration() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for model in models() {
        let mut data = Data::new(&model);
        let (b, q) = random_config(&model, &mut rng);
        let v = random_v(&model, &mut rng);
        let a = random_v(&model, &mut rng);
        climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
        climb::mass_matrix(&model, &mut data);
        climb::bias_forces(&model, &mut data, &v, &G).unwrap();
        let h = data.bias.clone();
        climb::rnea(&model, &mut data, &v, &a, &G).unwrap();
        let ma = &data.mass_matrix * DVector::from_column_slice(&a);
        let got = &data.tau - &h;
        for i in 0..model.nv() {
            assert_relative_eq!(got[i], ma[i], epsilon = 1e-9, max_relative = 1e-9);
        }
        // With v = 0 the bias is the generalized gravity.
        let zero = vec![0.0; model.nv()];
        climb::update_kinematics(&model, &mut data, &b, &q, &G).unwrap();
        climb::bias_forces(&model, &mut data, &zero, &G).unwrap();
        for i in 0..model.nv() {
            assert_relative_eq!(
                data.bias[i],
                data.gravity[i],
                epsilon = 1e-9,
                max_relative = 1e-9
            );
        }
    }
}

/// State of a free (unactuated, contact-free) robot.
#[derive(Clone)]
struct State {
    base: Iso3,
    q: Vec<f64>,
    v: Vec<f64>,
}

fn accel(model: &Model, data: &mut Data, s: &State, g: &Vec3) -> Vec<f64> {
    climb::forward_kinematics(model, data, &s.base, &s.q).unwrap();
    climb::mass_matrix(model, data);
    climb::bias_forces(model, data, &s.v, g).unwrap();
    let m: DMatrix<f64> = data.mass_matrix.clone();
    let rhs = -data.bias.clone();
    m.cholesky().unwrap().solve(&rhs).iter().copied().collect()
}

/// Moves a state by `dt` along velocity `v` (base velocity in world axes).
fn integrate(model: &Model, s: &State, v: &[f64], dt: f64) -> State {
    let mut n = s.clone();
    let nb = model.base.nv();
    let (lin, ang) = match &model.base {
        Base::Floating => (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5])),
        Base::Planar { normal, tangents } => {
            (tangents[0] * v[0] + tangents[1] * v[1], normal * v[2])
        }
        Base::Fixed => (Vec3::zeros(), Vec3::zeros()),
    };
    n.base.translation = Translation3::from(s.base.translation.vector + lin * dt);
    if ang.norm() > 0.0 {
        let r = UnitQuaternion::from_axis_angle(&Unit::new_normalize(ang), ang.norm() * dt);
        n.base.rotation = r * s.base.rotation;
    }
    for i in 0..model.nq() {
        n.q[i] = s.q[i] + v[nb + i] * dt;
    }
    n
}

fn energy(model: &Model, data: &mut Data, s: &State, g: &Vec3) -> f64 {
    climb::forward_kinematics(model, data, &s.base, &s.q).unwrap();
    climb::center_of_mass(model, data);
    let t = climb::kinetic_energy(model, data, &s.v).unwrap();
    t - model.mass * g.dot(&data.com)
}

/// RK4 on (configuration, velocity); the base-velocity coordinates are world-frame, so the
/// configuration update composes rotations on the left.
fn rk4(model: &Model, data: &mut Data, s: &State, dt: f64, g: &Vec3) -> State {
    let add = |a: &[f64], b: &[f64], k: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x + k * y).collect()
    };
    let k1v = s.v.clone();
    let k1a = accel(model, data, s, g);
    let s2 = State {
        v: add(&s.v, &k1a, dt / 2.0),
        ..integrate(model, s, &k1v, dt / 2.0)
    };
    let k2v = s2.v.clone();
    let k2a = accel(model, data, &s2, g);
    let s3 = State {
        v: add(&s.v, &k2a, dt / 2.0),
        ..integrate(model, s, &k2v, dt / 2.0)
    };
    let k3v = s3.v.clone();
    let k3a = accel(model, data, &s3, g);
    let s4 = State {
        v: add(&s.v, &k3a, dt),
        ..integrate(model, s, &k3v, dt)
    };
    let k4v = s4.v.clone();
    let k4a = accel(model, data, &s4, g);
    let vbar: Vec<f64> = (0..model.nv())
        .map(|i| (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i]) / 6.0)
        .collect();
    let abar: Vec<f64> = (0..model.nv())
        .map(|i| (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]) / 6.0)
        .collect();
    State {
        v: add(&s.v, &abar, dt),
        ..integrate(model, s, &vbar, dt)
    }
}

#[test]
fn free_motion_conserves_energy_and_momentum() {
    // Unactuated, contact-free motion from the model's M and h: total energy is conserved
    // (with gravity), and for a floating base without gravity so is linear momentum. A wrong
    // Coriolis term breaks both within a few steps.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut list = models();
    list.truncate(10);
    for model in list {
        if model.nv() == 0 {
            continue;
        }
        let mut data = Data::new(&model);
        let (base, q) = random_config(&model, &mut rng);
        let v = random_v(&model, &mut rng);
        let mut s = State { base, q, v };
        let g = if matches!(model.base, Base::Floating) {
            Vec3::zeros()
        } else {
            G
        };
        let e0 = energy(&model, &mut data, &s, &g);
        let p0 = momentum(&model, &mut data, &s);
        let dt = 1e-3;
        for _ in 0..300 {
            s = rk4(&model, &mut data, &s, dt, &g);
        }
        let e1 = energy(&model, &mut data, &s, &g);
        assert!(
            (e1 - e0).abs() < 1e-6 * (1.0 + e0.abs()),
            "{}: energy drifted {e0} -> {e1}",
            model.name
        );
        if matches!(model.base, Base::Floating) {
            let p1 = momentum(&model, &mut data, &s);
            assert!(
                (p1 - p0).norm() < 1e-6 * (1.0 + p0.norm()),
                "{}: momentum {p0} -> {p1}",
                model.name
            );
        }
    }
}

fn momentum(model: &Model, data: &mut Data, s: &State) -> Vec3 {
    climb::forward_kinematics(model, data, &s.base, &s.q).unwrap();
    climb::center_of_mass(model, data);
    climb::com_jacobian(model, data);
    let p = &data.com_jacobian * DVector::from_column_slice(&s.v) * model.mass;
    Vec3::new(p[0], p[1], p[2])
}

/// The mass matrix at the state of the last forward kinematics, factored along the tree and
/// solved for `rhs`, against nalgebra's dense LU (to 1e-9 relative); returns `M⁻¹·rhs`.
fn assert_tree_solve_is_lus(model: &Model, data: &mut Data, rhs: &[f64]) -> DVector<f64> {
    climb::mass_matrix(model, data);
    assert!(
        climb::dynamics::mass_matrix_factor(model, data),
        "{}: factor failed on a positive definite M",
        model.name
    );
    let want = data
        .mass_matrix
        .clone()
        .lu()
        .solve(&DVector::from_column_slice(rhs))
        .unwrap();
    let mut x = rhs.to_vec();
    climb::dynamics::mass_matrix_solve(model, data, &mut x);
    let err = (DVector::from_column_slice(&x) - &want).amax();
    assert!(
        err <= 1e-9 * (1.0 + want.amax()),
        "{}: |x − M⁻¹b| = {err}",
        model.name
    );
    want
}

#[test]
fn the_tree_factor_of_the_mass_matrix_solves_it() {
    // M = LᵀDL along the coordinate tree against nalgebra's dense LU, on Lemur, the free
    // flyer and random trees with mimic joints (a mimic driving two branches makes the tree
    // fall back to the dense chain, which must be exact too).
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut sparse, mut dense) = (0, 0);
    let mut roots = std::collections::BTreeSet::new();
    for model in models() {
        let n = model.nv();
        if n == 0 {
            continue;
        }
        let tree = model.coordinate_tree();
        assert_eq!(tree.len(), n);
        roots.insert(tree.root());
        if tree.is_dense() {
            assert_eq!(tree.entries(), n * (n - 1) / 2);
            dense += 1;
        } else {
            assert!(tree.entries() < n * (n - 1) / 2);
            sparse += 1;
        }
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let (b, q) = random_config(&model, &mut rng);
            climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
            let rhs: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let want = assert_tree_solve_is_lus(&model, &mut data, &rhs);
            // The halves: bᵀM⁻¹b = Σ yᵢ²/Dᵢ with y = L⁻ᵀb.
            let mut y = rhs.clone();
            climb::dynamics::mass_matrix_solve_lt(&model, &data, &mut y, None);
            let quad: f64 = (0..n).map(|i| y[i] * y[i] / data.mass_pivots[i]).sum();
            let bmb = DVector::from_column_slice(&rhs).dot(&want);
            assert_relative_eq!(quad, bmb, max_relative = 1e-9, epsilon = 1e-12);
        }
    }
    assert!(sparse >= 10 && dense >= 1, "sparse {sparse}, dense {dense}");
    // The factor's dense root block was exercised at a floating base's six coordinates, a
    // planar base's three and below (a fixed base).
    assert!(
        roots.contains(&6) && roots.contains(&3) && roots.iter().any(|&r| r < 3),
        "root chains {roots:?}"
    );
    // Lemur: 6 base coordinates in a chain (15 entries), four limbs of three joints each on
    // the base (6 + 7 + 8 entries): 99 of the 153 below the diagonal.
    let lemur = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    assert_eq!(lemur.coordinate_tree().entries(), 99);
    // Its root chain, factored as one dense block: the six base coordinates.
    assert_eq!(lemur.coordinate_tree().root(), 6);
    assert_eq!(lemur.coordinate_tree().ancestors(9), &[5, 4, 3, 2, 1, 0]);
    assert_eq!(
        lemur.coordinate_tree().ancestors(8),
        &[7, 6, 5, 4, 3, 2, 1, 0]
    );
}

#[test]
fn ldlt_solves_symmetric_positive_definite_systems_and_refuses_others() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for n in [1usize, 2, 5, 12, 17] {
        let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
        let rhs = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        let want = spd.clone().lu().solve(&rhs).unwrap();
        let mut m = spd.as_slice().to_vec();
        let mut x = rhs.as_slice().to_vec();
        assert!(climb::math::cholesky_solve_in_place(&mut m, n, &mut x));
        let err = (DVector::from_column_slice(&x) - &want).amax();
        assert!(err < 1e-10 * (1.0 + want.amax()), "n = {n}: {err}");
        if n > 1 {
            // Indefinite: refused (the caller takes an LU).
            let mut ind = spd.clone();
            ind[(n - 1, n - 1)] = -ind[(n - 1, n - 1)] - 10.0;
            let mut m = ind.as_slice().to_vec();
            let mut x = rhs.as_slice().to_vec();
            assert!(!climb::math::cholesky_solve_in_place(&mut m, n, &mut x));
        }
    }
    // The block form of the physics step's contact system: k blocks of 3 × 3, only the
    // lower ones given.
    for k in [1usize, 2, 4, 5] {
        let n = 3 * k;
        let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
        let rhs = DVector::from_fn(n, |_, _| rng.random_range(-1.0..1.0));
        let want = spd.clone().lu().solve(&rhs).unwrap();
        let blocks = |m: &DMatrix<f64>| -> Vec<climb::math::Mat3> {
            (0..k * k)
                .map(|p| {
                    let (i, j) = (p / k, p % k);
                    if i >= j {
                        m.fixed_view::<3, 3>(3 * i, 3 * j).into_owned()
                    } else {
                        // Never read: poison.
                        climb::math::Mat3::repeat(f64::NAN)
                    }
                })
                .collect()
        };
        let mut g = blocks(&spd);
        let mut x: Vec<Vec3> = (0..k)
            .map(|i| Vec3::new(rhs[3 * i], rhs[3 * i + 1], rhs[3 * i + 2]))
            .collect();
        assert!(climb::math::block_cholesky_solve(&mut g, &mut x));
        for i in 0..n {
            let err = (x[i / 3][i % 3] - want[i]).abs();
            assert!(
                err < 1e-10 * (1.0 + want.amax()),
                "k = {k}, entry {i}: {err}"
            );
        }
        // Indefinite in the last block, and singular (a repeated row and column): refused.
        let mut ind = spd.clone();
        ind[(n - 1, n - 1)] = -ind[(n - 1, n - 1)] - 10.0;
        let mut sing = spd.clone();
        if k > 1 {
            let r = sing.row(0).into_owned();
            sing.set_row(n - 1, &r);
            let c = sing.column(0).into_owned();
            sing.set_column(n - 1, &c);
        }
        for bad in [ind, sing].iter().take(if k > 1 { 2 } else { 1 }) {
            let mut g = blocks(bad);
            let mut x = vec![Vec3::x(); k];
            assert!(
                !climb::math::block_cholesky_solve(&mut g, &mut x),
                "k = {k}"
            );
        }
    }
}

#[test]
fn a_mimic_joint_across_branches_makes_the_mass_matrix_dense_and_along_one_keeps_the_tree() {
    // A palm with two two-link fingers. b's tip mimics a's tip (across branches: M couples
    // a's tip coordinate to b's root, which is not on its chain), or a's tip mimics a's root
    // (along one branch: the tree stands).
    let urdf = |mimic_parent: &str| {
        let link = |n: &str| {
            format!(
                r#"<link name="{n}"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia ixx="1e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
            )
        };
        let joint = |n: &str, p: &str, c: &str, extra: &str| {
            format!(
                r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="0.1 0.02 0"/><axis xyz="0 0 1"/><limit effort="1" lower="-2" upper="2" velocity="1"/>{extra}</joint>"#
            )
        };
        let mimic = |of: &str, k: &str| {
            if mimic_parent == k {
                format!(r#"<mimic joint="{of}" multiplier="-0.5"/>"#)
            } else {
                String::new()
            }
        };
        [
            link("palm"),
            link("a1"),
            link("a2"),
            link("b1"),
            link("b2"),
            joint("ja1", "palm", "a1", ""),
            joint("ja2", "a1", "a2", &mimic("ja1", "a")),
            joint("jb1", "palm", "b1", ""),
            joint("jb2", "b1", "b2", &mimic("ja2", "b")),
        ]
        .iter()
        .fold("<robot name=\"hand\">".to_string(), |s, e| s + e)
            + "</robot>"
    };
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (mimic, dense) in [("b", true), ("a", false), ("none", false)] {
        let model = Model::from_urdf_str(&urdf(mimic), &Default::default()).unwrap();
        assert_eq!(model.coordinate_tree().is_dense(), dense, "mimic {mimic}");
        let mut data = Data::new(&model);
        let (b, q) = random_config(&model, &mut rng);
        climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
        let rhs: Vec<f64> = (0..model.nv()).map(|i| 1.0 + i as f64).collect();
        assert_tree_solve_is_lus(&model, &mut data, &rhs);
    }
}

#[test]
fn the_held_reaction_of_a_limbs_torques_is_what_newton_euler_puts_on_the_base() {
    // Torques τ on some joints, from rest, every other coordinate (the base with them) held:
    // the joints accelerate by a = M_jj⁻¹·τ and the base must be held with M_bj·a. Newton–Euler
    // with that acceleration (zero velocity and gravity) gives both: τ on the joints, the held
    // reaction on the base rows.
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut tried = 0;
    for model in models() {
        let (nb, nq) = (model.base.nv(), model.nq());
        if nb == 0 || nq == 0 {
            continue;
        }
        let mut data = Data::new(&model);
        for _ in 0..3 {
            let (b, q) = random_config(&model, &mut rng);
            climb::forward_kinematics(&model, &mut data, &b, &q).unwrap();
            climb::mass_matrix(&model, &mut data);
            // A run of joints (a limb or part of one), at least one.
            let k = rng.random_range(1..=nq.min(4));
            let first = rng.random_range(0..=nq - k);
            let joints: Vec<usize> = (first..first + k).collect();
            let mut a = vec![0.0; model.nv()];
            for &j in &joints {
                a[nb + j] = rng.random_range(-3.0..3.0);
            }
            climb::rnea(
                &model,
                &mut data,
                &vec![0.0; model.nv()],
                &a,
                &Vec3::zeros(),
            )
            .unwrap();
            let gen = data.tau.clone();
            let mut tau = vec![0.0; nq];
            for &j in &joints {
                tau[j] = gen[nb + j];
            }
            let mut work = vec![0.0; k * k + k];
            let mut out = [f64::NAN; 6];
            assert!(climb::held_reaction(
                &model, &data, &joints, &tau, &mut work, &mut out
            ));
            let scale = 1.0 + gen.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for r in 0..nb {
                assert!(
                    (out[r] - gen[r]).abs() < 1e-9 * scale,
                    "{}: base row {r}: {} against Newton–Euler's {}",
                    model.name,
                    out[r],
                    gen[r]
                );
            }
            assert!(
                out[nb..].iter().all(|x| x.is_nan()),
                "rows past the base untouched"
            );
            // Too little room, or a joint out of range: refused, nothing written.
            let mut short = vec![0.0; k * k];
            let mut none = [7.0; 6];
            assert!(!climb::held_reaction(
                &model, &data, &joints, &tau, &mut short, &mut none
            ));
            assert!(!climb::held_reaction(
                &model,
                &data,
                &[nq],
                &tau,
                &mut work,
                &mut none
            ));
            assert_eq!(none, [7.0; 6]);
            tried += 1;
        }
    }
    assert!(tried >= 30, "{tried} configurations");
}
