//! Kinematics and dynamics speed on the bundled Lemur, and URDF loading at scale.
//!
//! `cargo bench --bench kinematics`; figures go in the README.

use std::hint::black_box;

use climb::{Data, Model, Vec3};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/common/gen.rs"]
#[allow(dead_code)]
mod gen;

fn kinematics(c: &mut Criterion) {
    let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let mut data = Data::new(&model);
    let q = model
        .q_from_named([
            ("fl_shoulder", 0.3),
            ("fr_elbow", -0.5),
            ("rl_wrist", 0.4),
            ("rr_shoulder", -0.2),
        ])
        .unwrap();
    let base = climb::iso_from_pose(&[
        0.07,
        0.0,
        0.5,
        std::f64::consts::FRAC_PI_2,
        0.0,
        std::f64::consts::FRAC_PI_2,
    ]);
    let g = Vec3::new(0.0, 0.0, -9.81);
    c.bench_function("lemur: FK + 4 contact Jacobians + CoM + gravity", |b| {
        b.iter(|| {
            climb::update_kinematics(&model, &mut data, black_box(&base), black_box(&q), &g)
                .unwrap();
            black_box(data.gravity[0])
        })
    });
    let v = vec![0.1; model.nv()];
    c.bench_function("lemur: mass matrix (CRBA) + bias forces (RNEA)", |b| {
        b.iter(|| {
            climb::forward_kinematics(&model, &mut data, &base, &q).unwrap();
            climb::mass_matrix(&model, &mut data);
            climb::bias_forces(&model, &mut data, black_box(&v), &g).unwrap();
            black_box(data.bias[0])
        })
    });
}

fn loading(c: &mut Criterion) {
    c.bench_function("load robots/lemur.urdf", |b| {
        b.iter(|| Model::from_urdf_file(black_box("robots/lemur.urdf")).unwrap())
    });
    let big = gen::random_urdf(5, 10_000, gen::Root::Free);
    let mut g = c.benchmark_group("large");
    g.sample_size(10);
    g.bench_function("load a 10,000-link URDF", |b| {
        b.iter(|| Model::from_urdf_str(black_box(&big), &Default::default()).unwrap())
    });
    // Hold sets load in time linear in their length (16,000 holds took 20 s before #10).
    let mut holds = String::from("holds:\n");
    for i in 0..16_000 {
        holds.push_str(&format!(
            "  - id: h{i}\n    position: [{}, 0, 0]\n    normal: [0, 0, 1]\n    friction: 0.5\n",
            i as f64 * 1e-3
        ));
    }
    g.bench_function("load a 16,000-hold set", |b| {
        b.iter(|| {
            climb::HoldSet::from_yaml(black_box(&holds), std::path::Path::new("big.yaml")).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, kinematics, loading);
criterion_main!(benches);
