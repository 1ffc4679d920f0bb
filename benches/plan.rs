//! Planning speed (#14): the bundled climb, `climb plan robots/lemur.urdf
//! holds/lemur_climb_wall.yaml --stance start --goal height=1.5 --torque-limit 3` (the CLI's
//! lift 2 cm and descent 1.5 cm; 38 limb moves, 1 m), planned from scratch each time,
//! collision model and environment built once.
//!
//! `cargo bench --bench plan`; figures go in the README.

use std::hint::black_box;

use climb::plan::{plan_climb, Goal, PlanSettings};
use climb::statics::ProgramSettings;
use climb::{HoldSet, Model, Stance};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let holds = HoldSet::from_file("holds/lemur_climb_wall.yaml").unwrap();
    let start = Stance::from_spec(
        &model,
        &holds,
        holds.stance("start").unwrap(),
        &Default::default(),
    )
    .unwrap();
    let geo = climb::collision::geometry(&model, &holds, &Default::default())
        .unwrap()
        .unwrap();
    let goal = Goal::parse(&model, &holds, "height=1.5").unwrap();
    let settings = PlanSettings {
        program: ProgramSettings {
            torque_limit: Some(3.0),
            ..Default::default()
        },
        limb_move: climb::plan::LimbMoveSettings {
            lift: 0.02,
            descent: 0.015,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    g.bench_function("lemur climbing wall: 1 m (38 moves), from scratch", |b| {
        b.iter(|| {
            let p = plan_climb(
                &model,
                &holds,
                &start,
                &goal,
                &settings,
                Some((&geo.0, &geo.1)),
            )
            .unwrap()
            .unwrap();
            black_box(p.steps.len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
