//! Control and simulation speed: one CFC tick for Lemur (state → torques: kinematics,
//! program update, simplex re-solve) and simulated seconds per wall second for each scenario.
//!
//! `cargo bench --bench control`; figures go in the README.

use std::hint::black_box;
use std::time::Instant;

use climb::control::{CfcController, Command, Controller, State};
use climb::sim::{simulate_named, ControllerKind, Scenario};
use climb::statics::ProgramSettings;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let sc = Scenario::from_file("scenarios/lemur_maneuver.yaml").unwrap();
    let m = &sc.model;
    let ps = ProgramSettings {
        torque_limit: sc.torque_limit,
        ..Default::default()
    };
    let mut cfc = CfcController::new(
        m,
        &sc.holds,
        &sc.stance.contacts,
        sc.trajectory.clone(),
        sc.cfc.clone(),
        &ps,
    )
    .unwrap();
    // A nominal tick: the chassis 1 mm off its plan (a small corrective wrench).
    let mut base = sc.stance.base;
    base.translation.vector.z -= 0.001;
    let state = State {
        time: 0.2,
        base,
        q: sc.stance.q.clone(),
        v: vec![0.0; m.nv()],
        forces: Vec::new(),
    };
    let mut cmd = Command::new(m.nq());
    // Ticks along the planned path: contact-consistent states 5 ms apart (the controller's
    // rate), the chassis 1 mm below its plan; every tick's kinematics, program numbers and
    // desired wrench differ from the last.
    let times: Vec<f64> = (0..400).map(|k| k as f64 * 0.005).collect();
    let path =
        climb::control::plan_joint_path(m, &sc.holds, &sc.stance, &sc.trajectory, &times).unwrap();
    let states: Vec<State> = times
        .iter()
        .zip(path)
        .map(|(&t, q)| {
            let (mut base, _) = sc.trajectory.sample(t);
            base.translation.vector.z -= 0.001;
            State {
                time: t,
                base,
                q,
                v: vec![0.0; m.nv()],
                forces: Vec::new(),
            }
        })
        .collect();
    let mut k = 0;
    c.bench_function(
        "lemur: one CFC tick along the planned path (each tick a new state)",
        |b| {
            b.iter(|| {
                k = (k + 1) % states.len();
                cfc.step(black_box(&states[k]), &mut cmd);
                black_box(cmd.tau[0])
            })
        },
    );
    // Ticks as the scenario runs them: the 700 states the controller measured in a CFC run
    // of lemur_maneuver (the physics' contact-consistent states, velocities included), each
    // tick a new state.
    struct Measured(Vec<State>);
    impl climb::sim::Observer for Measured {
        fn tick(&mut self, t: &climb::sim::TickView<'_, '_>) {
            self.0.push(t.state.clone());
        }
    }
    let mut measured = Measured(Vec::new());
    let mut run_cfc = climb::sim::cfc_controller(&sc).unwrap();
    climb::sim::Simulation::new(&sc)
        .unwrap()
        .run(&mut run_cfc, &mut measured, f64::INFINITY);
    let measured = measured.0;
    let mut j = 0;
    c.bench_function(
        "lemur: one CFC tick as the scenario runs it (its 700 measured states in turn)",
        |b| {
            b.iter(|| {
                j = (j + 1) % measured.len();
                cfc.step(black_box(&measured[j]), &mut cmd);
                black_box(cmd.tau[0])
            })
        },
    );
    c.bench_function(
        "lemur: one CFC tick, the same state every tick (W = 0)",
        |b| {
            b.iter(|| {
                cfc.step(black_box(&state), &mut cmd);
                black_box(cmd.tau[0])
            })
        },
    );
    for w in [0.01, 0.05] {
        let mut gains = sc.cfc.clone();
        gains.centering = w;
        let mut c2 = CfcController::new(
            m,
            &sc.holds,
            &sc.stance.contacts,
            sc.trajectory.clone(),
            gains,
            &ps,
        )
        .unwrap();
        c.bench_function(
            &format!("lemur: one CFC tick along the planned path, W = {w}"),
            |b| {
                b.iter(|| {
                    k = (k + 1) % states.len();
                    c2.step(black_box(&states[k]), &mut cmd);
                    black_box(cmd.tau[0])
                })
            },
        );
    }
    // Simulated seconds per wall second (best of 5 runs each, printed).
    for name in [
        "lemur_maneuver",
        "free_flyer_chimney",
        "free_flyer_chimney_displaced",
    ] {
        let sc = Scenario::from_file(format!("scenarios/{name}.yaml")).unwrap();
        for kind in [ControllerKind::Cfc, ControllerKind::Joint] {
            // The best of 5 runs: one run is at the mercy of whatever else the machine does.
            let (mut wall, mut r) = (f64::INFINITY, None);
            for _ in 0..5 {
                let t = Instant::now();
                let run = simulate_named(&sc, kind, &mut |_| {}).unwrap();
                wall = wall.min(t.elapsed().as_secs_f64());
                r = Some(run);
            }
            let r = r.unwrap();
            println!(
                "{name} / {}: {:.2} simulated s in {:.3} wall s = {:.1} simulated s per wall s",
                kind.as_str(),
                r.duration,
                wall,
                r.duration / wall
            );
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
