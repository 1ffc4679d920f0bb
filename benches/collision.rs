//! Collision speed: a full self + environment check of a Lemur wall stance with its
//! primitive shapes, and the same robot with every shape replaced by a 642-vertex mesh hull.
//!
//! `cargo bench --bench collision`; figures go in the README.

use std::hint::black_box;

use climb::collision::CollisionModel;
use climb::collision::{check_collisions, CollisionData, CollisionSettings, Environment};
use climb::model::Shape;
use climb::{Data, HoldSet, Model, Stance, Vec3};
use criterion::{criterion_group, criterion_main, Criterion};

/// A unit icosphere (subdivided 3 times: 642 vertices) as an ASCII STL.
fn icosphere_stl() -> String {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::new(p[0], p[1], p[2]).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..3 {
        let mut cache = std::collections::HashMap::new();
        let mut mid = |a: usize, b: usize, v: &mut Vec<Vec3>| {
            *cache.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) / 2.0).normalize());
                v.len() - 1
            })
        };
        let mut nf = Vec::new();
        for [a, b, c] in f {
            let (ab, bc, ca) = (mid(a, b, &mut v), mid(b, c, &mut v), mid(c, a, &mut v));
            nf.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = nf;
    }
    let mut s = String::from("solid ico\n");
    for [a, b, c] in f {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for i in [a, b, c] {
            s.push_str(&format!("   vertex {} {} {}\n", v[i].x, v[i].y, v[i].z));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid ico\n");
    s
}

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
    let env = Environment::from_holds(&holds).unwrap();
    let mut data = Data::new(&model);
    climb::forward_kinematics(&model, &mut data, &stance.base, &stance.q).unwrap();
    let settings = CollisionSettings::default();

    let cm = CollisionModel::new(&model, &Default::default()).unwrap();
    let mut cd = CollisionData::new(&cm, &env);
    cd.exclude_hold_surfaces(
        &model,
        &cm,
        &env,
        &stance.contact_points(&holds),
        settings.hold_surface_tolerance,
    );
    c.bench_function("lemur wall stance: self + environment, primitives", |b| {
        b.iter(|| {
            check_collisions(&model, &cm, &env, black_box(&data), &settings, &mut cd).unwrap();
            black_box(cd.min_distance)
        })
    });

    // The same robot with meshes: every shape an icosphere hull scaled to its extents.
    let dir = std::env::temp_dir().join(format!("climb-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ico = dir.join("ico.stl");
    std::fs::write(&ico, icosphere_stl()).unwrap();
    let mut meshy = model.clone();
    for li in 0..meshy.links().len() {
        for g in meshy.collisions_mut(climb::model::LinkId(li as u32)) {
            let scale = match g.shape {
                Shape::Box { size } => size / 2.0,
                Shape::Sphere { radius } => Vec3::repeat(radius),
                Shape::Cylinder { radius, length } | Shape::Capsule { radius, length } => {
                    Vec3::new(radius, radius, length / 2.0)
                }
                Shape::Mesh { scale, .. } => scale,
            };
            g.shape = Shape::Mesh {
                uri: ico.display().to_string(),
                path: Some(ico.clone()),
                scale,
            };
        }
    }
    let cm2 = CollisionModel::new(&meshy, &Default::default()).unwrap();
    let mut cd2 = CollisionData::new(&cm2, &env);
    cd2.exclude_hold_surfaces(
        &meshy,
        &cm2,
        &env,
        &stance.contact_points(&holds),
        settings.hold_surface_tolerance,
    );
    c.bench_function(
        "lemur wall stance: self + environment, 642-vertex mesh hulls",
        |b| {
            b.iter(|| {
                check_collisions(&meshy, &cm2, &env, black_box(&data), &settings, &mut cd2)
                    .unwrap();
                black_box(cd2.min_distance)
            })
        },
    );
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
