//! Many stances at once: sweep throughput (points per second over all cores, the default
//! check with collisions, inverse kinematics per point) and support regions.
//!
//! `cargo bench --bench many`; figures go in the README.

use std::hint::black_box;

use climb::check::{CheckSettings, Objective};
use climb::collision::{CollisionModel, Environment};
use climb::region::{support_regions, RegionSettings};
use climb::sweep::{run, Axis, Param, Sampling, Sweep};
use climb::{HoldSet, Model, Stance};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

fn bench(c: &mut Criterion) {
    let m = Model::from_urdf_file("robots/lemur.urdf").unwrap();
    let h = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::from_holds(&h).unwrap();
    let mut spec = h.stance("feasible").unwrap().clone();
    let start = std::mem::take(&mut spec.joints);
    let axis = |name: &str, lo: f64, hi: f64| Axis {
        param: Param::parse(&m, &h, name).unwrap(),
        lo,
        hi,
        n: 32,
    };
    let sw = Sweep {
        spec,
        start,
        axes: vec![axis("base.y", -0.05, 0.05), axis("base.z", 0.45, 0.55)],
        sampling: Sampling::Grid,
    };
    let mut g = c.benchmark_group("lemur wall sweep, 32 x 32 base.y x base.z, all cores");
    g.throughput(Throughput::Elements(sw.len() as u64));
    g.sample_size(10);
    for (label, objective) in [
        ("default check (margins)", Objective::Margins),
        ("check --objective torque", Objective::Torque),
    ] {
        let cs = CheckSettings {
            objective,
            ..Default::default()
        };
        g.bench_function(label, |b| {
            b.iter(|| {
                let mut feasible = 0;
                run(
                    &m,
                    &h,
                    &sw,
                    &cs,
                    Some((&cm, &env)),
                    0..sw.len(),
                    &|_| {},
                    |r| {
                        feasible += usize::from(r.status == climb::sweep::PointStatus::Feasible);
                        Ok(())
                    },
                )
                .unwrap();
                black_box(feasible)
            })
        });
    }
    g.finish();
    let s = Stance::from_spec(&m, &h, h.stance("feasible").unwrap(), &Default::default()).unwrap();
    let cs = CheckSettings {
        collision: None,
        ..Default::default()
    };
    c.bench_function(
        "lemur wall: torque-limited and friction-only support regions",
        |b| {
            b.iter(|| {
                support_regions(&m, &h, black_box(&s), &cs, &RegionSettings::default()).unwrap()
            })
        },
    );
    let flat = HoldSet::from_file("holds/flat.yaml").unwrap();
    let s = Stance::from_spec(
        &m,
        &flat,
        flat.stance("stand").unwrap(),
        &Default::default(),
    )
    .unwrap();
    c.bench_function("lemur on flat ground: both support regions", |b| {
        b.iter(|| {
            support_regions(&m, &flat, black_box(&s), &cs, &RegionSettings::default()).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
