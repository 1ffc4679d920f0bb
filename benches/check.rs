//! Stance check speed on the bundled Lemur wall stance: one full check (model loaded, joints
//! given) and one re-solve of the built force program (update + solve): by clarabel, and by
//! the simplex the controller uses (same numbers, changed numbers, and from scratch).
//!
//! `cargo bench --bench check`; figures go in the README.

use std::hint::black_box;

use climb::check::{check, CheckSettings};
use climb::statics::{ForceProgram, Method, ProgramSettings, Variant};
use climb::{Data, HoldSet, Model, Stance};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let holds = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let stance = Stance::from_spec(
        &model,
        &holds,
        holds.stance("feasible").unwrap(),
        &Default::default(),
    )
    .unwrap();
    let settings = CheckSettings::default();
    c.bench_function(
        "lemur wall: full check (default: largest margins, then J1; min-max ratio)",
        |b| b.iter(|| check(&model, &holds, black_box(&stance), &settings).unwrap()),
    );
    let j1_settings = CheckSettings {
        objective: climb::check::Objective::Torque,
        ..Default::default()
    };
    c.bench_function("lemur wall: full check (J1 program + min-max ratio)", |b| {
        b.iter(|| check(&model, &holds, black_box(&stance), &j1_settings).unwrap())
    });
    let mut data = Data::new(&model);
    climb::update_kinematics(&model, &mut data, &stance.base, &stance.q, &holds.gravity).unwrap();
    // The stance's J1 program (W = 0) with the given settings.
    let j1 = |ps: &ProgramSettings| {
        ForceProgram::build(
            &model,
            &holds,
            &stance.contacts,
            Variant::Torque { centering: 0.0 },
            ps,
            &data,
        )
        .unwrap()
    };
    let mut p = j1(&ProgramSettings::default());
    let w = [0.0; 6];
    c.bench_function(
        "lemur wall: re-solve the built J1 program (update + solve, defaults)",
        |b| b.iter(|| black_box(p.resolve(&data, black_box(&w)).unwrap())),
    );
    let simplex = ProgramSettings {
        method: Method::Simplex,
        ..Default::default()
    };
    let mut p = j1(&simplex);
    p.solve();
    c.bench_function(
        "lemur wall: re-solve the built J1 program, simplex, same numbers (warm)",
        |b| b.iter(|| black_box(p.resolve(&data, black_box(&w)).unwrap())),
    );
    // A control tick's change: the desired wrench alternates between zero and a correction,
    // each solve warm from the other's optimal basis. The small one (a chassis ~5 mm and
    // 0.05 rad off under the CFC gains) keeps the optimal basis (0 pivots: only its values
    // move); the large one, twice that, changes it (1 and 11 pivots).
    for (label, k) in [("small", 1.0), ("large", 2.0)] {
        let w2 = [3.0 * k, -2.0 * k, 8.0 * k, 0.2 * k, -0.3 * k, 0.1 * k];
        let mut flip = false;
        c.bench_function(
            &format!("lemur wall: re-solve, simplex, {label} wrench change every solve (warm)"),
            |b| {
                b.iter(|| {
                    flip = !flip;
                    let st = p
                        .resolve(&data, black_box(if flip { &w2 } else { &w }))
                        .unwrap();
                    assert!(matches!(st, climb::solve::Status::Solved { .. }));
                    black_box(st)
                })
            },
        );
    }
    let mut cold = j1(&simplex);
    c.bench_function(
        "lemur wall: re-solve, simplex from the logical basis (cold)",
        |b| {
            b.iter(|| {
                cold.reset_warm_start();
                black_box(cold.resolve(&data, black_box(&w)).unwrap())
            })
        },
    );
    let mut fast = ProgramSettings::default();
    fast.solve.iterative_refinement = true;
    let mut p = j1(&fast);
    c.bench_function("lemur wall: re-solve, iterative refinement on", |b| {
        b.iter(|| black_box(p.resolve(&data, black_box(&w)).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
