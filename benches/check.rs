//! Stance check speed on the bundled Lemur wall stance: one full check (model loaded, joints
//! given) and one re-solve of the built force program (update + solve): by clarabel, and by
//! the simplex the controller uses (same numbers, changed numbers, and from scratch).
//!
//! And a surface-contact humanoid: PAL's Talos (example-robot-data's `talos_reduced.urdf`,
//! fetched by `scripts/fetch-example-robot-data`; skipped without it) standing flat-footed,
//! each sole a 4-corner polygon.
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
    // The robot's collision model built once (as the CLI, a sweep or any program checking
    // more than one stance does), the check itself from scratch every time.
    let cm = climb::collision::CollisionModel::new(&model, &Default::default()).unwrap();
    let env = climb::collision::Environment::from_holds(&holds).unwrap();
    c.bench_function(
        "lemur wall: full check (J1 program + min-max ratio), the collision model built once",
        |b| {
            b.iter(|| {
                climb::check::check_with(
                    &model,
                    &holds,
                    black_box(&stance),
                    &j1_settings,
                    Some((&cm, &env)),
                )
                .unwrap()
            })
        },
    );
    c.bench_function(
        "lemur wall: full check (default), the collision model built once",
        |b| {
            b.iter(|| {
                climb::check::check_with(
                    &model,
                    &holds,
                    black_box(&stance),
                    &settings,
                    Some((&cm, &env)),
                )
                .unwrap()
            })
        },
    );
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
    let interior = ProgramSettings {
        method: Method::InteriorPoint,
        ..Default::default()
    };
    let mut p = j1(&interior);
    let w = [0.0; 6];
    c.bench_function(
        "lemur wall: re-solve the built J1 program (update + solve), clarabel",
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
    // Only the desired wrench changes (the kinematics kept): the like-for-like of an LP
    // solver's warm re-solve after a change of bounds (benches/glpk_resolve.py).
    let w2 = [3.0, -2.0, 8.0, 0.2, -0.3, 0.1];
    let mut flip = false;
    c.bench_function(
        "lemur wall: set_desired_wrench + solve, simplex, the wrench changed every solve (warm)",
        |b| {
            b.iter(|| {
                flip = !flip;
                p.set_desired_wrench(black_box(if flip { &w2 } else { &w }))
                    .unwrap();
                let st = p.solve();
                assert!(matches!(st, climb::solve::Status::Solved { .. }));
                black_box(st)
            })
        },
    );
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
    let mut fast = interior.clone();
    fast.solve.iterative_refinement = true;
    let mut p = j1(&fast);
    c.bench_function(
        "lemur wall: re-solve, clarabel, iterative refinement on",
        |b| b.iter(|| black_box(p.resolve(&data, black_box(&w)).unwrap())),
    );
}

/// Talos standing on two soles (4 corners each, 8 cones), base lowered 8 cm and turned 0.3
/// rad so that friction works too: the full default check, statics only (the fetched URDFs
/// come without meshes).
fn humanoid(c: &mut Criterion) {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/example-robot-data/6.0.0/robots/talos_data/robots/talos_reduced.urdf");
    if !urdf.is_file() {
        eprintln!(
            "talos: {} not found (scripts/fetch-example-robot-data): skipped",
            urdf.display()
        );
        return;
    }
    let sole = "[[0.1, 0.065, 0], [-0.1, 0.065, 0], [-0.1, -0.065, 0], [0.1, -0.065, 0]]";
    let side = climb::model::Sidecar::from_yaml(
        &format!(
            "end_effectors:\n  - {{link: left_sole_link, surface: {sole}}}\n  - {{link: right_sole_link, surface: {sole}}}\n  - {{link: gripper_left_base_link}}\n  - {{link: gripper_right_base_link}}\n"
        ),
        std::path::Path::new("talos.yaml"),
    )
    .unwrap();
    let opts = climb::LoadOptions {
        sidecar: Some(side),
        ..Default::default()
    };
    let model = Model::from_urdf_file_with(&urdf, &opts).unwrap();
    let holds = HoldSet::from_yaml(
        "holds:\n  - {id: left, position: [-0.02, 0.085, -1.0831], normal: [0, 0, 1], friction: 0.7}\n  - {id: right, position: [-0.02, -0.085, -1.0831], normal: [0, 0, 1], friction: 0.7}\n",
        std::path::Path::new("floor.yaml"),
    )
    .unwrap();
    let stance = Stance::builder(&model, &holds)
        .base(climb::Iso3::new(
            climb::Vec3::new(0.0, 0.0, -0.08),
            climb::Vec3::new(0.0, 0.0, 0.3),
        ))
        .contacts([
            ("left_sole_link".to_string(), "left".to_string()),
            ("right_sole_link".to_string(), "right".to_string()),
        ])
        .build()
        .unwrap();
    let settings = CheckSettings {
        collision: None,
        ..Default::default()
    };
    let r = check(&model, &holds, &stance, &settings).unwrap();
    assert_eq!(r.verdict, climb::check::Verdict::Feasible);
    c.bench_function(
        "talos standing on two 4-corner soles: full check (default, statics)",
        |b| b.iter(|| check(&model, &holds, black_box(&stance), &settings).unwrap()),
    );
    let lemur_settings = CheckSettings {
        collision: None,
        ..Default::default()
    };
    let lemur = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let wall = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let ls = Stance::from_spec(
        &lemur,
        &wall,
        wall.stance("feasible").unwrap(),
        &Default::default(),
    )
    .unwrap();
    c.bench_function("lemur wall: full check (default, statics)", |b| {
        b.iter(|| check(&lemur, &wall, black_box(&ls), &lemur_settings).unwrap())
    });
}

criterion_group!(benches, bench, humanoid);
criterion_main!(benches);
