//! The simulator and the controllers: the paper's four expectations on the shipped
//! scenarios (earned by the physics and the controller), controller invariants under random
//! states, no allocation in a tick, energy consistency without control, `J̇v` against finite
//! differences, and the scenario error corpus.

use approx::assert_relative_eq;
use climb::control::{CfcController, Command, Controller, JointController, State};
use climb::sim::{simulate_named, ControllerKind, Physics, Scenario};
use climb::statics::{Method, ProgramSettings};
use climb::{Data, Model, Stance, Vec3};
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::alloc::allocations;
use crate::common::{repo, step};

fn scenario(name: &str) -> Scenario {
    Scenario::from_file(repo(&format!("scenarios/{name}.yaml"))).unwrap()
}

#[test]
fn lemur_maneuver_cfc_tracks_within_2mm_at_the_limit_joint_control_saturates_and_stalls() {
    let sc = scenario("lemur_maneuver");
    let cfc = simulate_named(&sc, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(cfc.completed && !cfc.fell, "{:?}", cfc.stopped);
    assert!(
        cfc.max_tracking_error <= 0.002,
        "CFC max error {} m",
        cfc.max_tracking_error
    );
    assert!(
        cfc.peak_torque_ratio <= 1.0 + 1e-9,
        "CFC never above the limit: {}",
        cfc.peak_torque_ratio
    );
    assert!(
        cfc.peak_demand_ratio <= 1.0 + 1e-6,
        "CFC never asks beyond it: {}",
        cfc.peak_demand_ratio
    );
    assert!(
        cfc.peak_torque_ratio >= 0.99,
        "the move needs the limit: {}",
        cfc.peak_torque_ratio
    );
    assert!(cfc.slips.is_empty(), "{:?}", cfc.slips);
    let joint = simulate_named(&sc, ControllerKind::Joint, &mut |_| {}).unwrap();
    assert!(
        joint.peak_demand_ratio > 1.0,
        "joint control asks for more than 3 N·m: {}",
        joint.peak_demand_ratio
    );
    assert!(joint.peak_torque_ratio <= 1.0 + 1e-9, "the motors clip it");
    assert!(
        !joint.completed && joint.progress < 0.95,
        "it stalls behind the plan: progress {}",
        joint.progress
    );
    assert!(joint.max_tracking_error > 3.0 * cfc.max_tracking_error.max(0.001));
}

#[test]
fn chimney_joint_control_slips_cfc_does_not() {
    let sc = scenario("free_flyer_chimney");
    let cfc = simulate_named(&sc, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(cfc.completed, "{:?}", cfc.stopped);
    assert!(cfc.slips.is_empty(), "CFC slipped: {:?}", cfc.slips);
    let joint = simulate_named(&sc, ControllerKind::Joint, &mut |_| {}).unwrap();
    assert!(
        !joint.slips.is_empty(),
        "joint-angle control slips in the chimney"
    );
    assert!(!joint.completed);
    // Not a climb: no step to name; each with its normal force when it left the cone, the
    // tangential force then `tan(angle)` times it, past μ.
    for s in &joint.slips {
        assert!(s.during.is_none(), "{s:?}");
        let mu = sc
            .holds
            .get(sc.holds.hold(&s.hold).unwrap())
            .friction
            .unwrap();
        assert!(
            s.normal_force > 0.0 && s.angle.tan() > mu * (1.0 - 1e-9),
            "{s:?} (μ {mu})"
        );
    }
}

#[test]
fn displaced_hold_cfc_still_does_not_slip() {
    let sc = scenario("free_flyer_chimney_displaced");
    assert!(
        (sc.true_holds.holds()[1].position
            - sc.holds.holds()[1].position
            - Vec3::new(-0.025, 0.0, 0.0))
        .norm()
            < 1e-12
    );
    let cfc = simulate_named(&sc, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(cfc.completed, "{:?}", cfc.stopped);
    assert!(cfc.slips.is_empty(), "CFC slipped: {:?}", cfc.slips);
}

fn random_state(sc: &Scenario, rng: &mut ChaCha8Rng) -> State {
    let m = &sc.model;
    let (lo, hi) = (-1.0, 1.0);
    let mut q = sc.stance.q.clone();
    for v in &mut q {
        *v += 0.05 * rng.random_range(lo..hi);
    }
    let mut base = sc.stance.base;
    base.translation.vector += Vec3::new(
        rng.random_range(lo..hi),
        rng.random_range(lo..hi),
        rng.random_range(lo..hi),
    ) * 0.02;
    let v = (0..m.nv())
        .map(|_| 0.2 * rng.random_range(lo..hi))
        .collect();
    State {
        time: rng.random_range(0.0..sc.duration),
        base,
        q,
        v,
        forces: Vec::new(),
    }
}

/// The scenario's CFC and joint-angle controllers (the former believing `holds`), as
/// `simulate` sets them up.
fn controllers<'s>(
    sc: &'s Scenario,
    holds: &climb::HoldSet,
) -> (CfcController<'s>, JointController) {
    let ps = ProgramSettings {
        torque_limit: sc.torque_limit,
        ..Default::default()
    };
    let cfc = CfcController::new(
        &sc.model,
        holds,
        &sc.stance.contacts,
        sc.trajectory.clone(),
        sc.cfc.clone(),
        &ps,
    )
    .unwrap();
    (cfc, climb::sim::joint_controller(sc).unwrap())
}

/// Collects `n` states after a first, warming tick, and counts the allocations of `n` CFC
/// ticks over them.
fn cfc_tick_allocations(cfc: &mut CfcController, sc: &Scenario, rng: &mut ChaCha8Rng) -> usize {
    let states: Vec<State> = (0..20).map(|_| random_state(sc, rng)).collect();
    let mut cmd = Command::new(sc.model.nq());
    cfc.step(&states[0], &mut cmd);
    let (n, _) = allocations(|| {
        for s in &states {
            cfc.step(s, &mut cmd);
        }
    });
    n
}

/// Largest excess of the CFC's planned forces over their planning cones `|f_t| ≤ μ'·f_n`
/// (μ' = μ × the friction margin, circular: the pyramids are inscribed in it), in newtons.
fn planned_cone_excess(
    cfc: &CfcController,
    holds: &climb::HoldSet,
    stance: &Stance,
    margin: f64,
) -> f64 {
    let mut worst: f64 = 0.0;
    for (i, c) in stance.contacts.iter().enumerate() {
        let h = holds.get(c.hold);
        let f = cfc.planned_force(i);
        assert!(f.iter().all(|v| v.is_finite()), "planned force {f}");
        let fne = f.dot(&h.normal) + h.max_pull_force;
        let ft = (f - h.normal * f.dot(&h.normal)).norm();
        let mu = h.friction.unwrap() * margin;
        worst = worst.max(ft - mu * fne - 1e-9 * (1.0 + f.norm()));
    }
    worst
}

#[test]
fn controllers_output_finite_torques_within_limits_under_random_states() {
    for name in ["lemur_maneuver", "free_flyer_chimney"] {
        let sc = scenario(name);
        let m = &sc.model;
        let tmax: Vec<f64> = m
            .coordinates()
            .iter()
            .map(|j| sc.torque_limit.or(m.joints()[j.idx()].effort).unwrap())
            .collect();
        let (mut cfc, mut joint) = controllers(&sc, &sc.holds);
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        let mut cmd = Command::new(m.nq());
        for k in 0..60 {
            let mut s = random_state(&sc, &mut rng);
            if k % 10 == 9 {
                s.q[0] = f64::NAN; // a broken sensor
            }
            if k % 10 == 8 {
                s.base.translation.vector.x += 0.5; // a wrench no forces can give
            }
            for c in [&mut cfc as &mut dyn Controller, &mut joint] {
                c.step(&s, &mut cmd);
                for (t, l) in cmd.tau.iter().zip(&tmax) {
                    assert!(
                        t.is_finite() && t.abs() <= l + 1e-9,
                        "{name} {}: τ {t} (limit {l})",
                        c.name()
                    );
                }
            }
            // The forces CFC planned stay inside its (margin-scaled) cones.
            let excess = planned_cone_excess(&cfc, &sc.holds, &sc.stance, sc.cfc.friction_margin);
            assert!(
                excess <= 0.0,
                "{name} state {k}: a planned force leaves its cone by {excess} N"
            );
        }
        assert!(
            cfc.degraded_ticks > 0,
            "the unreachable wrenches degraded gracefully"
        );
    }
}

#[test]
fn controller_ticks_do_not_allocate() {
    let sc = scenario("lemur_maneuver");
    let m = &sc.model;
    let (mut cfc, mut joint) = controllers(&sc, &sc.holds);
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let states: Vec<State> = (0..20).map(|_| random_state(&sc, &mut rng)).collect();
    let mut cmd = Command::new(m.nq());
    joint.step(&states[0], &mut cmd); // warm
    let (n, _) = allocations(|| {
        for s in &states {
            joint.step(s, &mut cmd);
        }
    });
    assert_eq!(n, 0, "joint-control ticks allocated {n} times");
    // CFC ticks, degraded ones (the nearest-wrench fallback) included: both programs are
    // solved by the warm-started simplex.
    let degraded0 = cfc.degraded_ticks;
    let n = cfc_tick_allocations(&mut cfc, &sc, &mut rng);
    assert_eq!(n, 0, "CFC ticks allocated {n} times");
    assert!(
        cfc.degraded_ticks - degraded0 >= 5,
        "the fallback ran too: {} degraded ticks",
        cfc.degraded_ticks - degraded0
    );
    let mut data = Data::new(m);
    climb::update_kinematics(
        m,
        &mut data,
        &sc.stance.base,
        &sc.stance.q,
        &sc.holds.gravity,
    )
    .unwrap();
    for method in [Method::Simplex, Method::InteriorPoint] {
        let ps = ProgramSettings {
            method,
            torque_limit: sc.torque_limit,
            ..Default::default()
        };
        let mut p = climb::statics::ForceProgram::new(
            m,
            &sc.holds,
            &sc.stance.contacts,
            climb::statics::Variant::Torque { centering: 0.01 },
            &ps,
        )
        .unwrap();
        p.update(&data, &[0.0; 6]).unwrap();
        p.solve();
        let (n, _) = allocations(|| p.update(&data, &[0.0; 6]).unwrap());
        assert_eq!(n, 0, "{method:?}: program updates allocate nothing");
        let (n, _) = allocations(|| p.solve());
        // clarabel 0.11 allocates once per solve (its timers re-create a HashMap for the
        // iteration's sub-timers every solve and cannot be turned off): the reason the
        // controller does not use it.
        let expected = if method == Method::Simplex { 0 } else { 1 };
        assert_eq!(n, expected, "{method:?}: allocations in one solve");
    }
    // The planar Free-Flyer in its chimney (2-edge cones, centering rows) too.
    let ff = scenario("free_flyer_chimney");
    let (mut cfc, _) = controllers(&ff, &ff.holds);
    let n = cfc_tick_allocations(&mut cfc, &ff, &mut rng);
    assert_eq!(n, 0, "Free-Flyer CFC ticks allocated {n} times");
    // Lemur on exact (circular) cones: planned on their inscribed 8-edge pyramids, still a
    // linear program, still no allocation, and the forces inside the exact cones.
    let mut exact = sc.holds.clone();
    for h in exact.holds_mut() {
        h.cone = climb::holds::ConeSpec::Exact;
    }
    let (mut cfc, _) = controllers(&sc, &exact);
    let n = cfc_tick_allocations(&mut cfc, &sc, &mut rng);
    assert_eq!(n, 0, "exact-cone CFC ticks allocated {n} times");
    assert!(
        cfc.degraded_ticks < 21,
        "some ticks solved the main program"
    );
    for _ in 0..20 {
        cfc.step(&random_state(&sc, &mut rng), &mut cmd);
        let e = planned_cone_excess(&cfc, &exact, &sc.stance, sc.cfc.friction_margin);
        assert!(e <= 0.0, "exact cone left by {e} N");
    }
}

#[test]
fn free_motion_without_control_conserves_energy_and_held_motion_does_not_gain_any() {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    // Free flight under gravity: energy conserved (semi-implicit Euler, 0.2 ms steps).
    let base = climb::iso_from_pose(&[0.0, 0.0, 1.0, 0.1, -0.2, 0.3]);
    let q: Vec<f64> = (0..m.nq()).map(|_| rng.random_range(-0.5..0.5)).collect();
    let tmax = vec![None; m.nq()];
    let mut p = Physics::new(
        &m,
        base,
        q,
        Vec3::new(0.0, 0.0, -9.81),
        vec![],
        tmax.clone(),
    )
    .unwrap();
    for v in &mut p.v {
        *v = rng.random_range(-0.5..0.5);
    }
    let e0 = p.energy().unwrap();
    let tau = vec![0.0; m.nq()];
    for _ in 0..2500 {
        p.step(&tau, 2e-4).unwrap();
    }
    let e1 = p.energy().unwrap();
    assert!(
        (e1 - e0).abs() < 2e-3 * e0.abs().max(1.0),
        "energy {e0} -> {e1}"
    );
    // Hanging on the wall holds with the motors off: the contacts do no work, energy can
    // only be lost (the robot sags on its joints), never gained.
    let sc = scenario("lemur_maneuver");
    let contacts = Physics::contacts_of(&sc.true_stance, &sc.true_holds);
    let mut p = Physics::new(
        &m,
        sc.true_stance.base,
        sc.true_stance.q.clone(),
        Vec3::new(0.0, 0.0, -9.81),
        contacts,
        tmax,
    )
    .unwrap();
    let e0 = p.energy().unwrap();
    let mut emax = e0;
    for k in 0..400 {
        if let Err(e) = p.step(&tau, 5e-4) {
            panic!("step {k} of the held motion failed: {e}");
        }
        emax = emax.max(p.energy().unwrap());
    }
    assert!(emax <= e0 + 1e-3, "energy grew from {e0} to {emax}");
    assert!(
        p.energy().unwrap() < e0 - 1e-3,
        "the robot sagged: energy {e0} -> {}",
        p.energy().unwrap()
    );
}

#[test]
fn contact_bias_acceleration_matches_finite_differences() {
    // J̇v = d/dt (J v) at constant v: central differences of J(q ± v·h)·v.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let (b, q) = crate::common::random_config(&m, &mut rng);
    let v: Vec<f64> = (0..m.nv()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut data = Data::new(&m);
    climb::forward_kinematics(&m, &mut data, &b, &q).unwrap();
    let mut dj = vec![Vec3::zeros(); m.end_effectors().len()];
    climb::contact_bias_accelerations(&m, &mut data, &v, &mut dj).unwrap();
    let h = 1e-6;
    let jv = |bb: &climb::Iso3, qq: &[f64], data: &mut Data| -> Vec<Vec3> {
        climb::forward_kinematics(&m, data, bb, qq).unwrap();
        climb::contact_jacobians(&m, data);
        data.contact_jacobians
            .iter()
            .map(|j| {
                let p = j * DVector::from_column_slice(&v);
                Vec3::new(p[0], p[1], p[2])
            })
            .collect()
    };
    // Move along v: every coordinate at once (the step helper moves one coordinate).
    let mv = |sgn: f64| {
        let (mut bb, mut qq) = (b, q.clone());
        for k in 0..m.nv() {
            let (b2, q2) = step(&m, &bb, &qq, k, sgn * h * v[k]);
            bb = b2;
            qq = q2;
        }
        (bb, qq)
    };
    let (bp, qp) = mv(1.0);
    let (bm, qm) = mv(-1.0);
    let a = jv(&bp, &qp, &mut data);
    let c = jv(&bm, &qm, &mut data);
    for i in 0..dj.len() {
        let fd = (a[i] - c[i]) / (2.0 * h);
        for k in 0..3 {
            assert_relative_eq!(dj[i][k], fd[k], epsilon = 1e-5);
        }
    }
}

#[test]
fn bad_scenarios_are_errors_before_simulating() {
    let cases: &[(&str, &str)] = &[
        ("unknown_stance", "nowhere"),
        ("unknown_robot", "nobody.urdf"),
        ("zero_rate", "controller_rate"),
        ("negative_duration", "duration"),
        ("controller_faster_than_physics", "faster"),
        ("out_of_reach", "reachable workspace"),
        ("unknown_hold_offset", "nowhere"),
        ("no_trajectory", "trajectory"),
        ("times_not_increasing", "increasing"),
        // #10: sizes bounded before anything is allocated or run.
        ("huge_duration", "exceeds the maximum of 3600 s"),
        ("huge_rate", "exceeds the maximum of 100000 Hz"),
        ("too_many_steps", "physics steps, more than the maximum"),
        ("null_robot", "robot: missing"),
        // #14: only a climb adapts its chassis.
        (
            "adapt_without_plan",
            "adapt_chassis: only a climb (a scenario with a plan)",
        ),
        // A key in a flow mapping or in quotes was not located; the path lacked its parent.
        (
            "flow_sinusoid_zero_period",
            "flow_sinusoid_zero_period.yaml:7:1: trajectory.sinusoid: axis nonzero",
        ),
        ("quoted_duration", "quoted_duration.yaml:4:1: duration: -1"),
        // kd = 1e308 overflowed the asked torques to inf.
        (
            "huge_gain",
            "huge_gain.yaml:10:1: joint: gains must be finite, ≥ 0 and at most 1e9",
        ),
    ];
    assert_eq!(
        std::fs::read_dir(repo("tests/corpus/scenarios"))
            .unwrap()
            .count(),
        cases.len()
    );
    for (name, needle) in cases {
        let e = Scenario::from_file(repo(&format!("tests/corpus/scenarios/{name}.yaml")))
            .expect_err(name)
            .to_string();
        assert!(e.contains(needle), "{name}: {e}");
    }
}

#[test]
fn disturbances_are_applied_and_cfc_holds_on() {
    let sc = Scenario::from_file(repo("tests/corpus/scenarios_ok/lemur_disturbed.yaml")).unwrap();
    assert_eq!(sc.disturbances.friction_scale, 0.9);
    assert_relative_eq!(
        sc.true_holds.holds()[0].friction.unwrap(),
        0.81,
        epsilon = 1e-12
    );
    assert!(sc.disturbances.push.is_some());
    let r = simulate_named(&sc, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(
        r.completed && r.slips.is_empty(),
        "{:?} {:?}",
        r.stopped,
        r.slips
    );
    // The push shows in the tracking error, the noise keeps it from being exactly zero.
    let before = r
        .ticks
        .iter()
        .filter(|t| t.time < 0.3)
        .map(|t| t.error)
        .fold(0.0, f64::max);
    let during = r
        .ticks
        .iter()
        .filter(|t| t.time >= 0.3 && t.time < 0.5)
        .map(|t| t.error)
        .fold(0.0, f64::max);
    assert!(
        during > before,
        "the push moved the chassis: {before} then {during}"
    );
    assert!(r.max_tracking_error < 0.005);
    // Deterministic: the same run twice gives the same numbers.
    let r2 = simulate_named(&sc, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert_eq!(r.max_tracking_error, r2.max_tracking_error);
}

#[test]
fn a_diverging_simulation_stops_and_says_when() {
    // Unlimited motors and a huge wrist torque on a free-flying Lemur: the velocity runs away
    // and the step reports it with the time instead of producing NaN.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let q = vec![0.0; m.nq()];
    let mut p = Physics::new(
        &m,
        m.default_base_pose,
        q,
        Vec3::zeros(),
        vec![],
        vec![None; m.nq()],
    )
    .unwrap();
    let mut tau = vec![0.0; m.nq()];
    tau[2] = 1e9;
    let mut err = None;
    for _ in 0..10_000 {
        if let Err(e) = p.step(&tau, 1e-3) {
            err = Some(e.to_string());
            break;
        }
    }
    let e = err.expect("the run diverged");
    assert!(e.contains("diverged at t ="), "{e}");
    // Caught as a runaway velocity, before anything became NaN or infinite.
    assert!(p.v.iter().all(|v| v.is_finite()), "{:?}", p.v);
    assert!(p.v.iter().any(|v| v.abs() > 1e3), "{:?}", p.v);
    assert!(p.time < 10.0);
}

#[test]
fn a_simulated_second_of_every_bundled_scenario_allocates_nothing() {
    use climb::sim::{cfc_controller, joint_controller, NoObserver, Simulation};
    for name in [
        "lemur_maneuver",
        "free_flyer_chimney",
        "free_flyer_chimney_displaced",
    ] {
        let sc = scenario(name);
        let mut cfc = cfc_controller(&sc).unwrap();
        let mut joint = joint_controller(&sc).unwrap();
        let controllers: [&mut dyn Controller; 2] = [&mut cfc, &mut joint];
        for c in controllers {
            let mut sim = Simulation::new(&sc).unwrap();
            // The first tick warms the controller up (and is set-up, not the loop).
            let end = sim.run(c, &mut NoObserver, 0.01);
            assert!(end.stopped.is_none() && !end.fell, "{name}: {end:?}");
            let (n, end) = allocations(|| sim.run(c, &mut NoObserver, 1.01));
            assert!(
                end.stopped.is_none() && !end.fell && (end.time - 1.01).abs() < 1e-3,
                "{name} / {}: {end:?}",
                c.name()
            );
            assert_eq!(
                n,
                0,
                "{name} / {}: {n} allocations in one simulated second",
                c.name()
            );
        }
    }
}

/// A researcher's own controller: a joint-space PD around the stance's angles on top of the
/// torques that hold the stance at the start (no force program at all).
struct HoldStill {
    q0: Vec<f64>,
    hold: Vec<f64>,
    off: usize,
    ticks: usize,
}

impl Controller for HoldStill {
    fn step(&mut self, state: &State, cmd: &mut Command) {
        self.ticks += 1;
        for i in 0..cmd.tau.len() {
            cmd.demand[i] =
                self.hold[i] + 40.0 * (self.q0[i] - state.q[i]) - 1.0 * state.v[self.off + i];
            cmd.tau[i] = cmd.demand[i];
        }
        cmd.desired = climb::iso_from_pose(&[0.0; 6]);
        cmd.desired.translation = state.base.translation;
        cmd.desired.rotation = state.base.rotation;
    }
    fn name(&self) -> &'static str {
        "hold_still"
    }
}

#[test]
fn a_user_written_controller_is_simulated_like_the_bundled_ones() {
    use climb::sim::{simulate, Observer, TickView};
    let sc = scenario("free_flyer_chimney");
    let m = &sc.model;
    // The holding torques of the start stance, from the force program's statics.
    let mut data = climb::Data::new(m);
    climb::update_kinematics(
        m,
        &mut data,
        &sc.true_stance.base,
        &sc.true_stance.q,
        &sc.true_holds.gravity,
    )
    .unwrap();
    let mut p = climb::statics::ForceProgram::build(
        m,
        &sc.true_holds,
        &sc.true_stance.contacts,
        climb::statics::Variant::Torque { centering: 0.01 },
        &ProgramSettings::default(),
        &data,
    )
    .unwrap();
    assert!(matches!(p.solve(), climb::solve::Status::Solved { .. }));
    let mut hold = vec![0.0; m.nq()];
    p.joint_torques(&data, &mut hold);
    let mut c = HoldStill {
        q0: sc.true_stance.q.clone(),
        hold,
        off: m.joint_offset(),
        ticks: 0,
    };
    /// Counts ticks and keeps the largest base drift from the start.
    struct Drift(usize, f64, Vec3);
    impl Observer for Drift {
        fn tick(&mut self, t: &TickView<'_, '_>) {
            self.0 += 1;
            self.1 = self
                .1
                .max((t.physics.base.translation.vector - self.2).norm());
        }
    }
    let mut obs = Drift(0, 0.0, sc.true_stance.base.translation.vector);
    let r = simulate(&sc, &mut c, &mut obs).unwrap();
    assert_eq!(r.controller, "hold_still");
    // Every controller tick reached the controller, the observer and the record.
    let expect = (sc.duration * sc.controller_rate).round() as usize;
    assert!(
        !r.fell && r.stopped.is_none(),
        "{:?} {:?}",
        r.fell,
        r.stopped
    );
    assert_eq!(c.ticks, expect);
    assert_eq!(obs.0, expect);
    assert_eq!(r.ticks.len(), expect);
    // It holds on (no slip, no fall) but does not follow the plan's 9 cm sinusoid.
    assert!(r.slips.is_empty(), "{:?}", r.slips);
    assert!(obs.1 < 0.01, "drift {} m", obs.1);
    let planned = (0..=100)
        .map(|k| {
            let t = sc.duration * k as f64 / 100.0;
            (sc.trajectory.sample(t).0.translation.vector - obs.2).norm()
        })
        .fold(0.0, f64::max);
    assert!(planned > 0.08, "the plan moves {planned} m");
}

#[test]
fn regression_a_scenario_edited_in_code_is_bounded_too() {
    // Scenario fields are public: a duration set after loading must not hang the run or
    // overflow an allocation (1e17 s used to panic with "capacity overflow").
    let mut sc = scenario("free_flyer_chimney");
    sc.duration = 1e17;
    let e = climb::sim::Simulation::new(&sc).unwrap_err().to_string();
    assert!(
        e.contains("simulation length") && e.contains("steps"),
        "{e}"
    );
    let e = climb::sim::joint_controller(&sc).unwrap_err().to_string();
    assert!(e.contains("joint plan"), "{e}");
    sc.duration = f64::NAN;
    assert!(climb::sim::Simulation::new(&sc).is_err());
}

/// One physics step's acceleration `v̇ = (v⁺ − v)/dt` and contact forces against the
/// equations of motion built here from the dynamics functions (not from the step's own
/// solve): `M·v̇ + h = Sᵀτ + Σ Jᵀf`, and per held contact `r·(J·v̇ + J̇·v + kd·J·v) = 0` along
/// each row it holds (the anchor is where the contact starts, so no position term). For a
/// sliding contact the force must lie along `n − μ·d` and only the normal row holds.
fn assert_step_obeys_equations_of_motion(
    m: &Model,
    p: &mut Physics,
    tau: &[f64],
    dt: f64,
    sliding: &[(usize, Vec3)],
) -> bool {
    let (base, q, v) = (p.base, p.q.clone(), p.v.clone());
    for &(i, d) in sliding {
        p.contacts[i].mode = climb::sim::ContactMode::Slide { direction: d };
    }
    let modes: Vec<_> = p.contacts.iter().map(|c| c.mode).collect();
    let g = p.gravity;
    p.step(tau, dt).unwrap();
    if !p.events().is_empty() {
        // A mode changed within the step: not the system set up here.
        return false;
    }
    let vdot: Vec<f64> = p.v.iter().zip(&v).map(|(a, b)| (a - b) / dt).collect();
    let mut data = Data::new(m);
    data.set_contact_normals(p.contacts.iter().map(|c| (c.end_effector, c.hold.normal)));
    climb::forward_kinematics(m, &mut data, &base, &q).unwrap();
    climb::kinematics::contact_jacobians(m, &mut data);
    climb::mass_matrix(m, &mut data);
    let mut dj = vec![Vec3::zeros(); m.end_effectors().len()];
    climb::dynamics::contact_bias_accelerations(m, &mut data, &v, &mut dj).unwrap();
    climb::bias_forces(m, &mut data, &v, &g).unwrap();
    let nv = m.nv();
    let mvdot = &data.mass_matrix * DVector::from_column_slice(&vdot);
    let mut res = mvdot.clone() + &data.bias;
    for (j, t) in tau.iter().enumerate() {
        res[m.joint_offset() + j] -= t;
    }
    for c in &p.contacts {
        let jac = &data.contact_jacobians[c.end_effector.idx()];
        res -= jac.transpose() * nalgebra::Vector3::from(c.force);
    }
    let scale = 1.0 + mvdot.amax() + data.bias.amax();
    assert!(
        res.amax() <= 1e-9 * scale,
        "{}: equations of motion off by {} (scale {scale})",
        m.name,
        res.amax()
    );
    let kd = p.stabilisation.1;
    let vv = DVector::from_column_slice(&v);
    let vd = DVector::from_column_slice(&vdot);
    for (c, mode) in p.contacts.iter().zip(&modes) {
        let jac = &data.contact_jacobians[c.end_effector.idx()];
        let acc: Vec3 =
            (jac * &vd + jac * &vv * kd).fixed_rows::<3>(0).into_owned() + dj[c.end_effector.idx()];
        let n = c.hold.normal;
        let scale = 1.0 + (jac * &vd).amax();
        match mode {
            climb::sim::ContactMode::Stick => {
                assert!(
                    acc.norm() <= 1e-8 * scale,
                    "stuck contact accelerates {acc:?}"
                );
            }
            climb::sim::ContactMode::Slide { direction } => {
                assert!(
                    acc.dot(&n).abs() <= 1e-8 * scale,
                    "normal {:e}",
                    acc.dot(&n)
                );
                let along = n - direction * c.hold.friction.unwrap();
                let off = c.force.cross(&along.normalize()).norm();
                assert!(
                    off <= 1e-9 * (1.0 + c.force.norm()),
                    "sliding force {:?}",
                    c.force
                );
                assert!(c.force.norm() > 1e-3);
            }
            climb::sim::ContactMode::Free => {}
        }
    }
    assert_eq!(vdot.len(), nv);
    true
}

#[test]
fn a_physics_step_obeys_the_equations_of_motion_sticking_and_sliding() {
    let sc = scenario("lemur_maneuver");
    let m = &*sc.model;
    let contacts = Physics::contacts_of(&sc.true_stance, &sc.true_holds);
    let physics = |rng: &mut ChaCha8Rng| {
        let mut p = Physics::new(
            m,
            sc.true_stance.base,
            sc.true_stance.q.clone(),
            Vec3::new(0.0, 0.0, -9.81),
            contacts.clone(),
            vec![None; m.nq()],
        )
        .unwrap();
        for v in &mut p.v {
            *v = rng.random_range(-1e-4..1e-4);
        }
        // The torques CFC holds the stance with.
        let mut cfc = climb::sim::cfc_controller(&sc).unwrap();
        let mut cmd = Command::new(m.nq());
        let state = State {
            time: 0.0,
            base: p.base,
            q: p.q.clone(),
            v: p.v.clone(),
            forces: Vec::new(),
        };
        cfc.step(&state, &mut cmd);
        (p, cmd.tau.clone())
    };
    let (mut p, tau) = physics(&mut ChaCha8Rng::seed_from_u64(3));
    assert!(assert_step_obeys_equations_of_motion(
        m,
        &mut p,
        &tau,
        5e-4,
        &[]
    ));
    let stuck: Vec<Vec3> = p.contacts.iter().map(|c| c.force).collect();
    // Each contact in turn sliding against its stuck tangential force (where the others
    // then hold without slipping themselves).
    let mut slid = 0;
    for (i, f) in stuck.iter().enumerate() {
        let (mut p, tau) = physics(&mut ChaCha8Rng::seed_from_u64(3));
        let n = p.contacts[i].hold.normal;
        let ft = f - n * f.dot(&n);
        if assert_step_obeys_equations_of_motion(m, &mut p, &tau, 5e-4, &[(i, -ft.normalize())]) {
            slid += 1;
        }
    }
    assert!(slid >= 2, "only {slid} contacts could slide alone");
}

#[test]
fn a_massless_link_in_contact_steps_by_the_whole_kkt_system() {
    // The tip link has no inertial: M is singular (no LᵀDL), the KKT system is not (the tip's
    // joint moves the contact), and the step must fall back to it, obeying the same equations.
    // (Let go, the tip would have no dynamics at all: that is an error, not this test.)
    let urdf = r#"<robot name="massless_tip">
      <link name="base"><inertial><mass value="2"/><inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="arm"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.001" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="tip"/>
      <link name="tip_end"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/><limit effort="5" lower="-3" upper="3" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="arm"/><child link="tip"/><origin xyz="0.2 0 0"/><axis xyz="0 1 0"/><limit effort="5" lower="-3" upper="3" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="tip"/><child link="tip_end"/><origin xyz="0.05 0 0"/></joint>
    </robot>"#;
    let m = with_end_effector(urdf, "tip_end");
    assert_eq!(m.end_effectors().len(), 1, "{:?}", m.warnings);
    let holds = climb::HoldSet::from_yaml(
        "gravity: [0, 0, -9.81]\nholds:\n  - id: h\n    position: [0.35, 0, 0]\n    normal: [0, 0, 1]\n    friction: 0.8\n",
        std::path::Path::new("inline.yaml"),
    )
    .unwrap();
    let hid = holds.hold("h").unwrap();
    let mut data = Data::new(&m);
    let base = climb::iso_from_pose(&[0.0, 0.0, 0.3, 0.0, 0.0, 0.0]);
    // The tip points straight down onto the hold: a massless link carries its force along
    // itself (no torque at j2), here the hold's normal.
    let q = vec![0.4, std::f64::consts::FRAC_PI_2 - 0.4];
    climb::forward_kinematics(&m, &mut data, &base, &q).unwrap();
    climb::mass_matrix(&m, &mut data);
    assert!(!climb::dynamics::mass_matrix_factor(&m, &mut data));
    let e = m.end_effector_ids().next().unwrap();
    let mut p = Physics::new(
        &m,
        base,
        q,
        Vec3::new(0.0, 0.0, -9.81),
        vec![(e, holds.get(hid).clone(), hid)],
        vec![None; m.nq()],
    )
    .unwrap();
    for (k, v) in p.v.iter_mut().enumerate() {
        *v = 0.01 * (k as f64 - 3.0);
    }
    assert!(assert_step_obeys_equations_of_motion(
        &m,
        &mut p,
        &[0.3, 0.0],
        5e-4,
        &[]
    ));
}

/// A three-joint arm on a fixed base (yaw, then two pitches), its tip the end effector.
fn arm() -> Model {
    let link = |n: &str, l: f64| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="{} 0 0"/><mass value="0.5"/><inertia ixx="1e-3" iyy="2e-3" izz="2e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
            l / 2.0
        )
    };
    let joint = |n: &str, p: &str, c: &str, x: f64, axis: &str| {
        format!(
            r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/><origin xyz="{x} 0 0"/><axis xyz="{axis}"/><limit effort="20" lower="-3" upper="3" velocity="5"/></joint>"#
        )
    };
    let urdf = [
        "<robot name=\"arm\"><link name=\"world\"/>".to_string(),
        link("l1", 0.05),
        link("l2", 0.25),
        link("l3", 0.2),
        "<link name=\"tip\"/>".into(),
        joint("j1", "world", "l1", 0.0, "0 0 1"),
        joint("j2", "l1", "l2", 0.05, "0 1 0"),
        joint("j3", "l2", "l3", 0.25, "0 1 0"),
        r#"<joint name="jt" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0.2 0 0"/></joint></robot>"#.into(),
    ]
    .concat();
    with_end_effector(&urdf, "tip")
}

/// The model of `urdf` with `link` its one end effector (a sidecar's `end_effectors`).
fn with_end_effector(urdf: &str, link: &str) -> Model {
    let sidecar = climb::model::Sidecar::from_yaml(
        &format!("end_effectors:\n  - link: {link}\n"),
        std::path::Path::new("inline.yaml"),
    )
    .unwrap();
    let opts = climb::model::LoadOptions {
        sidecar: Some(sidecar),
        ..Default::default()
    };
    Model::from_urdf_str(urdf, &opts).unwrap()
}

/// At `p`'s state, at rest, the force `f` on the arm's tip carries it: `Jᵀf = g(q)` to 1e-3,
/// checked with the statics functions.
fn assert_carried(m: &Model, p: &Physics, f: &Vec3, g: &Vec3) {
    let mut data = Data::new(m);
    climb::forward_kinematics(m, &mut data, &p.base, &p.q).unwrap();
    climb::kinematics::contact_jacobians(m, &mut data);
    climb::bias_forces(m, &mut data, &[0.0; 3], g).unwrap();
    let jtf = data.contact_jacobians[0].transpose() * nalgebra::Vector3::from(*f);
    let err = (jtf - &data.bias).amax();
    assert!(err < 1e-3 * data.bias.amax(), "Jᵀf − g = {err}, f = {f:?}");
}

/// Whether contact `i` touches its hold within `steps` limp steps of 0.5 ms.
fn touches_within(p: &mut Physics, i: usize, steps: usize) -> bool {
    let mut touched = false;
    for _ in 0..steps {
        p.step(&[0.0; 3], 5e-4).unwrap();
        touched |= p
            .events()
            .contains(&climb::sim::Event::Touch { contact: i });
    }
    touched
}

/// [`arm`] limp in the simulator from its bent start, holds caught within 0.5 m sideways.
fn limp_arm(m: &Model) -> Physics<'_> {
    let mut p = Physics::new(
        m,
        m.default_base_pose,
        vec![0.1, 0.0, 0.3],
        Vec3::new(0.0, 0.0, -9.81),
        vec![],
        vec![None; 3],
    )
    .unwrap();
    p.capture_radius = 0.5;
    p
}

/// A hold set of one ledge facing up (μ 2) at `at`.
fn ledge_at(at: Vec3) -> climb::HoldSet {
    climb::HoldSet::from_yaml(
        &format!(
            "gravity: [0, 0, -9.81]\nholds:\n  - id: ledge\n    position: [{}, {}, {}]\n    normal: [0, 0, 1]\n    friction: 2.0\n",
            at.x, at.y, at.z
        ),
        std::path::Path::new("ledge.yaml"),
    )
    .unwrap()
}

#[test]
fn a_falling_limb_touches_its_hold_rests_on_it_lets_go_when_lifted_and_touches_again() {
    let m = arm();
    assert_eq!(m.base.kind(), "fixed");
    let holds = ledge_at(Vec3::new(0.4, 0.04, -0.15));
    let hid = holds.hold("ledge").unwrap();
    let g = Vec3::new(0.0, 0.0, -9.81);
    let mut p = limp_arm(&m);
    let e = m.end_effector_ids().next().unwrap();
    let i = p.add_touchable(e, holds.get(hid).clone(), hid).unwrap();
    let dt = 5e-4;
    let mut events = Vec::new();
    let run =
        |p: &mut Physics, tau: &[f64], steps: usize, events: &mut Vec<(f64, climb::sim::Event)>| {
            for _ in 0..steps {
                p.step(tau, dt).unwrap();
                events.extend(p.events().iter().map(|e| (p.time, e.clone())));
            }
        };
    // Limp, it falls onto the ledge and comes to rest on it.
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Free);
    run(&mut p, &[0.0; 3], 1200, &mut events);
    let touched = events
        .iter()
        .position(|(_, e)| *e == climb::sim::Event::Touch { contact: i })
        .expect("the tip never touched the ledge");
    // The impact may slide the tip (it arrives swinging), never lifts it.
    assert!(
        events[touched + 1..]
            .iter()
            .all(|(_, e)| matches!(e, climb::sim::Event::Slip { .. })),
        "{events:?}"
    );
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Stick);
    let tip = p.contact_point(i).unwrap();
    assert!((tip.z + 0.15).abs() < 1e-4, "tip at {tip:?}");
    assert!(
        p.v.iter().all(|v| v.abs() < 1e-3),
        "still moving: {:?}",
        p.v
    );
    // At rest the hold carries the arm: Jᵀf = g(q), checked with the statics functions.
    let f = p.contacts[i].force;
    assert_carried(&m, &p, &f, &g);
    assert!(f.z > 0.5, "the ledge must push up: {f:?}");
    // Lifted (shoulder and elbow pitch up), it lets go and leaves the ledge.
    events.clear();
    run(&mut p, &[0.0, -4.0, -1.5], 60, &mut events);
    assert!(
        events
            .iter()
            .any(|(_, e)| *e == climb::sim::Event::Release { contact: i }),
        "{events:?}"
    );
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Free);
    assert!(p.contact_point(i).unwrap().z > -0.14);
    // Let go again, it falls back and touches once more: steps that make contact allocate
    // nothing either.
    let (n, touches) = allocations(|| {
        let mut touches = 0;
        for _ in 0..1200 {
            p.step(&[0.0; 3], dt).unwrap();
            touches += p
                .events()
                .iter()
                .filter(|e| **e == climb::sim::Event::Touch { contact: i })
                .count();
        }
        touches
    });
    assert_eq!(n, 0, "{n} allocations");
    assert!(touches >= 1);
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Stick);
}

#[test]
fn a_limb_under_a_holds_surface_is_beside_it_not_on_it() {
    // The same limp arm falling, its ledge's surface 5 cm above where the tip starts (within
    // the capture radius sideways): the tip was never above it, so it falls past it without
    // touching — caught, it would be pulled up 5 cm in one step. The same ledge at the tip's
    // own height minus a millimetre is met from above and touched.
    let m = arm();
    let start = |p: &Physics| {
        let mut d = Data::new(&m);
        climb::forward_kinematics(&m, &mut d, &p.base, &p.q).unwrap();
        climb::kinematics::contact_positions(&m, &mut d);
        d.contact_positions[0]
    };
    for (above, touches) in [(0.05, false), (-0.001, true)] {
        let mut p = limp_arm(&m);
        let tip = start(&p);
        let holds = ledge_at(tip + Vec3::new(0.0, 0.0, above));
        let hid = holds.hold("ledge").unwrap();
        let e = m.end_effector_ids().next().unwrap();
        let i = p.add_touchable(e, holds.get(hid).clone(), hid).unwrap();
        let touched = touches_within(&mut p, i, 400);
        assert_eq!(touched, touches, "ledge {above} m above the tip's start");
        if !touches {
            assert!(p.contact_point(i).unwrap().z < tip.z - 0.01, "it fell past");
        }
    }
}

/// The state of `sc`'s robot at rest in its stance, at time 0, sensing no forces.
fn at_rest_in_stance(sc: &Scenario) -> State {
    State {
        time: 0.0,
        base: sc.stance.base,
        q: sc.stance.q.clone(),
        v: vec![0.0; sc.model.nv()],
        forces: Vec::new(),
    }
}

/// CFC on a scenario's stance with a normal-force limit row on every contact, at 10 N·m
/// (on three limbs Lemur's wall stance needs 3.8).
fn unloading_cfc(sc: &Scenario, trajectory: climb::control::Trajectory) -> CfcController<'_> {
    let ps = ProgramSettings {
        torque_limit: Some(10.0),
        normal_limits: true,
        ..Default::default()
    };
    CfcController::new(
        &sc.model,
        &sc.holds,
        &sc.stance.contacts,
        trajectory,
        sc.cfc.clone(),
        &ps,
    )
    .unwrap()
}

#[test]
fn cfc_unloads_a_limb_by_ramping_its_normal_limit_without_allocating() {
    let sc = scenario("lemur_maneuver");
    let m = &*sc.model;
    let mut cfc = unloading_cfc(&sc, sc.trajectory.clone());
    let state = at_rest_in_stance(&sc);
    let mut cmd = Command::new(m.nq());
    cfc.step(&state, &mut cmd);
    let n3 = sc.holds.get(sc.stance.contacts[3].hold).normal;
    let f0 = cfc.planned_force(3).dot(&n3);
    assert!(f0 > 1.0 && !cmd.degraded, "{f0}");
    // Ten ticks from the load it carries down to nothing: each tick within its bound.
    let (n, worst) = allocations(|| {
        let mut worst = f64::NEG_INFINITY;
        for k in (0..=10).rev() {
            let limit = f0 * k as f64 / 10.0;
            cfc.set_normal_limit(3, Some(limit)).unwrap();
            cfc.step(&state, &mut cmd);
            worst = worst.max(cfc.planned_force(3).dot(&n3) - limit);
            assert!(!cmd.degraded, "degraded at {limit} N");
        }
        worst
    });
    assert_eq!(n, 0, "{n} allocations");
    assert!(worst <= 1e-7, "over its bound by {worst} N");
    assert!(cfc.planned_force(3).norm() < 1e-7);
    assert!(cmd.tau.iter().all(|t| t.abs() <= 10.0 + 1e-9));
    // Without the limit rows the controller says so.
    let mut plain = CfcController::new(
        m,
        &sc.holds,
        &sc.stance.contacts,
        sc.trajectory.clone(),
        sc.cfc.clone(),
        &ProgramSettings::default(),
    )
    .unwrap();
    assert!(plain.set_normal_limit(3, Some(0.0)).is_err());
}

#[test]
fn in_the_simulator_cfc_unloads_a_limb_then_it_lifts_off_while_the_robot_holds_still() {
    // Lemur on the wall (torque limits 10 N·m: on three limbs it needs 3.8), the chassis
    // held where it is. Over 0.3 s CFC ramps the rr finger's normal-force bound to 0: the
    // physical contact force follows it down while the three others take the load; then a
    // joint PD lifts the finger off along its ledge's normal (the first samples of a limb
    // move) and the contact lets go, the chassis still and nothing slipping.
    let sc = scenario("lemur_maneuver");
    let m = &*sc.model;
    let g = Vec3::new(0.0, 0.0, -9.81);
    let contacts = Physics::contacts_of(&sc.true_stance, &sc.true_holds);
    let tmax = vec![Some(10.0); m.nq()];
    let mut p = Physics::new(
        m,
        sc.true_stance.base,
        sc.true_stance.q.clone(),
        g,
        contacts,
        tmax,
    )
    .unwrap();
    let still = climb::control::Trajectory::Waypoints {
        start: sc.stance.base,
        points: vec![(0.0, [0.0; 6])],
    };
    let mut cfc = unloading_cfc(&sc, still);
    let rr = sc.stance.contacts[3].end_effector;
    assert_eq!(m.end_effector_name(rr), "rr_finger");
    // Where the lift-off takes the finger: 3 cm along its ledge's normal.
    let ledge = sc.stance.contacts[3].hold;
    let near = sc.holds.hold("rr_far").unwrap();
    let lift = climb::plan::LimbMoveSettings::default();
    let mv = climb::plan::limb_move(m, &sc.holds, &sc.stance, rr, near, &lift, None)
        .unwrap()
        .unwrap();
    let n_lift = (lift.lift / lift.step).ceil() as usize;
    let lifted = mv.q[n_lift].clone();
    let rr_joints: Vec<usize> = m
        .chain_coordinates(m.end_effectors()[rr.idx()].body)
        .iter()
        .enumerate()
        .filter_map(|(i, &on)| on.then_some(i))
        .collect();
    let base0 = p.base.translation.vector;
    let mut q_unloaded = p.q.clone();
    let mut cmd = Command::new(m.nq());
    let (mut slips, mut released, mut f0) = (0, None, 0.0);
    let (dt, per_tick, unload) = (5e-4, 10, 0.3);
    for tick in 0..200 {
        let t = tick as f64 * dt * per_tick as f64;
        let state = State {
            time: t,
            base: p.base,
            q: p.q.clone(),
            v: p.v.clone(),
            forces: Vec::new(),
        };
        if tick == 0 {
            cfc.step(&state, &mut cmd);
            f0 = cfc.planned_force(3).dot(&sc.holds.get(ledge).normal);
        }
        let limit = f0 * (1.0 - t / unload).max(0.0);
        cfc.set_normal_limit(3, Some(limit)).unwrap();
        cfc.step(&state, &mut cmd);
        assert!(!cmd.degraded, "degraded at {t} s");
        let mut tau = cmd.tau.clone();
        if t >= unload + 0.05 {
            // Lift: the finger's joints led to the lifted configuration along a smoothstep
            // over 0.3 s (a gentle PD: the limb's reaction on the chassis stays small).
            let u = ((t - unload - 0.05) / 0.3).min(1.0);
            let w = u * u * (3.0 - 2.0 * u);
            for &i in &rr_joints {
                let target = q_unloaded[i] + (lifted[i] - q_unloaded[i]) * w;
                tau[i] += 2.0 * (target - p.q[i]) - 0.05 * p.v[m.joint_offset() + i];
            }
        } else {
            q_unloaded.clone_from(&p.q);
        }
        for _ in 0..per_tick {
            p.step(&tau, dt).unwrap();
            for e in p.events() {
                match e {
                    climb::sim::Event::Slip { .. } => slips += 1,
                    climb::sim::Event::Release { contact: 3 } => {
                        released = released.or(Some(p.time))
                    }
                    // (Unloaded, it may let go and touch again before it is lifted.)
                    climb::sim::Event::Touch { contact: 3 } => {}
                    other => panic!("{other:?} at {} s", p.time),
                }
            }
        }
        if (unload..unload + 0.05).contains(&t) {
            // Unloaded: the hold hardly pushes any more.
            let f = p.contacts[3].force.norm();
            assert!(
                f < 0.05 * f0 + 0.05,
                "rr still carries {f} N at {t} s (of {f0} N)"
            );
        }
    }
    assert_eq!(slips, 0);
    let t_release = released.expect("the finger never let go");
    assert!(
        t_release > unload,
        "let go at {t_release} s, before it was unloaded"
    );
    assert_eq!(p.contacts[3].mode, climb::sim::ContactMode::Free);
    let lifted_by = (p.contact_point(3).unwrap() - sc.true_holds.get(ledge).position).norm();
    assert!(
        lifted_by > 0.01,
        "the finger is {lifted_by} m off its ledge"
    );
    let drift = (p.base.translation.vector - base0).norm();
    assert!(drift < 0.002, "the chassis drifted {drift} m");
}

/// The swing's duration of [`lemur_step`] (s): a planned limb move's, at 5 cm/s.
const STEP_SWING: f64 = 2.5;

/// What a simulated step did.
struct StepRun {
    events: Vec<(f64, climb::sim::Event)>,
    phase: climb::control::StepPhase,
    /// The new ledge's contact (index, mode, force along the hold normal).
    new: (usize, climb::sim::ContactMode, f64),
    /// The old ledge's contact mode.
    old: climb::sim::ContactMode,
    drift: f64,
    allocated: usize,
    /// The farthest the finger went from its planned path (the move's polyline) while its
    /// step was in the swing (m).
    off_path: f64,
    /// Whether the step went back from its swing to breaking away.
    rebroke: bool,
    /// At the end, how much the moved limb's torques change when the chassis is measured
    /// 1 cm away from where it is (N·m, the largest over its joints).
    limb_torque_shift: f64,
}

/// The distance from `p` to the polyline through `points` (m).
fn distance_to_path(p: Vec3, points: &[Vec3]) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let u = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (w[0] + d * u)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Lemur steps its rr finger from rr_ledge to rr_near under [`StepController`], the
/// chassis held still, at 10 N·m (three limbs need 3.8); the real rr_near is `shift` away
/// from where the plan and the controller believe it is. With `sensed`, the controller is
/// handed each end effector's contact force (the sum of its contacts' in the simulator).
fn lemur_step(shift: Vec3, sensed: bool) -> StepRun {
    lemur_step_felt(shift, sensed, None)
}

/// [`lemur_step`] sensing force, with `felt` added to the rr finger's sensed force on the
/// swing's tick 0.1 s after it started (a force that is not there: what the step does when it
/// feels one).
fn lemur_step_felt(shift: Vec3, sensed: bool, felt: Option<Vec3>) -> StepRun {
    let (m, h, s) = crate::common::lemur_wall_with(crate::common::NEAR_LEDGES, "");
    let gains = scenario("lemur_maneuver").cfc;
    let cm = climb::collision::CollisionModel::new(&m, &Default::default()).unwrap();
    let env = climb::collision::Environment::from_holds(&h).unwrap();
    let rr = m.end_effector("rr_finger").unwrap();
    let near = h.hold("rr_near").unwrap();
    let mv = climb::plan::limb_move(&m, &h, &s, rr, near, &Default::default(), Some((&cm, &env)))
        .unwrap()
        .unwrap();
    let path = mv.points.clone();
    let contacts = Physics::contacts_of(&s, &h);
    let g = Vec3::new(0.0, 0.0, -9.81);
    let mut p = Physics::new(
        &m,
        s.base,
        s.q.clone(),
        g,
        contacts,
        vec![Some(10.0); m.nq()],
    )
    .unwrap();
    let mut real = h.get(near).clone();
    real.position += shift;
    let new = p.add_touchable(rr, real, near).unwrap();
    let still = climb::control::Trajectory::Waypoints {
        start: s.base,
        points: vec![(0.0, [0.0; 6])],
    };
    let ps = ProgramSettings {
        torque_limit: Some(10.0),
        ..Default::default()
    };
    let timing = climb::control::StepTiming {
        swing: STEP_SWING,
        ..Default::default()
    };
    let mut step = climb::control::StepController::new(
        &m,
        &h,
        &s.contacts,
        mv,
        still,
        gains,
        &ps,
        timing,
        0.0,
    )
    .unwrap();
    let base0 = p.base.translation.vector;
    let mut state = State {
        time: 0.0,
        base: p.base,
        q: p.q.clone(),
        v: p.v.clone(),
        forces: Vec::new(),
    };
    let mut cmd = Command::new(m.nq());
    let (dt, per_tick) = (5e-4, 10);
    let (mut events, mut drift, mut allocated) = (Vec::new(), 0.0f64, 0);
    let mut off_path = 0.0f64;
    let (mut swing_from, mut felt_at, mut rebroke) = (None, None, false);
    if sensed {
        state.forces = vec![Vec3::zeros(); m.end_effectors().len()];
    }
    let total = timing.unload
        + climb::control::BREAK_TIME
        + timing.swing
        + timing.reach
        + timing.load
        + 0.3
        + if sensed { step.retries_time() } else { 0.0 };
    for tick in 0..(total / (dt * per_tick as f64)).round() as usize {
        state.time = p.time;
        state.base = p.base;
        state.q.copy_from_slice(&p.q);
        state.v.copy_from_slice(&p.v);
        p.end_effector_forces(&mut state.forces);
        if let (Some(f), Some(t0), None) = (felt, swing_from, felt_at) {
            if p.time >= t0 + 0.1 {
                state.forces[rr.idx()] += f;
                felt_at = Some(p.time);
            }
        }
        let before = step.phase();
        let (n, _) = allocations(|| step.step(&state, &mut cmd));
        if before == climb::control::StepPhase::Swing {
            swing_from.get_or_insert(p.time);
            rebroke |= step.phase() == climb::control::StepPhase::Unload;
        }
        if tick > 0 {
            allocated += n;
        }
        assert!(cmd
            .tau
            .iter()
            .all(|t| t.is_finite() && t.abs() <= 10.0 + 1e-9));
        for _ in 0..per_tick {
            p.step(&cmd.tau, dt).unwrap();
            events.extend(p.events().iter().map(|e| (p.time, e.clone())));
        }
        drift = drift.max((p.base.translation.vector - base0).norm());
        if step.phase() == climb::control::StepPhase::Swing {
            let at = p.end_effector_points()[rr.idx()];
            off_path = off_path.max(distance_to_path(at, &path));
        }
    }
    // The same instant measured with the chassis 1 cm higher.
    state.base = p.base;
    state.q.copy_from_slice(&p.q);
    state.v.copy_from_slice(&p.v);
    p.end_effector_forces(&mut state.forces);
    step.step(&state, &mut cmd);
    let here = cmd.tau.clone();
    state.base.translation.vector.z += 0.01;
    step.step(&state, &mut cmd);
    let limb = ["rr_shoulder", "rr_elbow", "rr_wrist"].map(|j| m.coordinate_index(j).unwrap());
    let limb_torque_shift = limb
        .iter()
        .map(|&j| (cmd.tau[j] - here[j]).abs())
        .fold(0.0, f64::max);
    let c = &p.contacts[new];
    StepRun {
        limb_torque_shift,
        events,
        phase: step.phase(),
        new: (new, c.mode, c.force.dot(&c.hold.normal)),
        old: p.contacts[3].mode,
        drift,
        allocated,
        off_path,
        rebroke,
    }
}

#[test]
fn lemur_steps_its_rr_finger_to_a_new_ledge_under_cfc_in_the_simulator() {
    // Unload, break away, swing along the planned limb move, touch the new ledge (a contact
    // the simulator makes), load it, hold: nothing slips, every tick allocation-free; with
    // force sensing (touch by force after a slow straight approach) and without (touch by
    // position).
    for sensed in [true, false] {
        let r = lemur_step(Vec3::zeros(), sensed);
        assert_eq!(r.allocated, 0, "ticks allocated {} times", r.allocated);
        assert_eq!(r.phase, climb::control::StepPhase::Hold, "sensed {sensed}");
        let slips: Vec<_> = r
            .events
            .iter()
            .filter(|(_, e)| matches!(e, climb::sim::Event::Slip { .. }))
            .collect();
        // Nothing slips, sensing force or not. The ledge is in no corner (the step has no
        // environment), and the finger comes down its final line turned toward its mobility
        // `G·n` (`control::step::touch_direction`), so that the impulse that stops it as it
        // touches is inside the ledge's cone: straight down the normal it slid for 4.5 ms as
        // it met the ledge (its normal 37° above the horizontal), 9 slip records (and 2 of the
        // other fingers at the jolt).
        assert!(slips.is_empty(), "sensed {sensed}: {slips:?}");
        let at = |e: climb::sim::Event| r.events.iter().find(|(_, x)| *x == e).map(|(t, _)| *t);
        let released = at(climb::sim::Event::Release { contact: 3 }).expect("never let go");
        let touched = at(climb::sim::Event::Touch { contact: r.new.0 }).expect("never touched");
        assert!(released < 0.35 && touched > 1.0, "{released} {touched}");
        // Let go once (broken away, it does not touch its old ledge again).
        let e = climb::sim::Event::Release { contact: 3 };
        let n = r.events.iter().filter(|(_, x)| *x == e).count();
        assert_eq!(n, 1, "sensed {sensed}: {e:?} {n} times");
        assert_eq!(r.new.1, climb::sim::ContactMode::Stick);
        assert!(r.new.2 > 1.0, "the new ledge carries {} N", r.new.2);
        assert_eq!(r.old, climb::sim::ContactMode::Free);
        assert!(r.drift < 0.003, "the chassis drifted {} m", r.drift);
        // The swing follows its planned path (measured: 4.7 mm at most off it, the PD's lag
        // cutting the corners of the lift and the descent).
        assert!(r.off_path < 0.008, "{} m off the path", r.off_path);
    }
}

#[test]
fn a_limb_that_feels_the_hold_it_left_early_in_its_swing_breaks_away_again() {
    // 2 N felt along the old ledge's normal 0.1 s into the swing, next to it: the step goes
    // back to breaking away, starts its swing over and still reaches and loads the new ledge,
    // allocation-free. The same 2 N along the ledge's surface (outside its cone: a wall the
    // finger brushes, not the ledge) changes nothing, and no step without a felt force
    // breaks away twice.
    let (_, h, _) = crate::common::lemur_wall_with(crate::common::NEAR_LEDGES, "");
    let n = h.get(h.hold("rr_ledge").unwrap()).normal;
    let along = n.cross(&Vec3::x()).normalize();
    for (felt, again) in [
        (n * 2.0, true),
        (along * 2.0, false),
        (Vec3::zeros(), false),
    ] {
        let r = lemur_step_felt(Vec3::zeros(), true, Some(felt));
        assert_eq!(r.rebroke, again, "felt {felt:?}");
        assert_eq!(r.phase, climb::control::StepPhase::Hold, "felt {felt:?}");
        assert_eq!(r.new.1, climb::sim::ContactMode::Stick);
        assert_eq!(r.old, climb::sim::ContactMode::Free);
        assert!(r.drift < 0.003, "the chassis drifted {} m", r.drift);
        assert_eq!(r.allocated, 0);
    }
}

#[test]
fn a_hold_nearer_than_believed_stops_the_limb_short_and_is_loaded() {
    // The real ledge 1.5 cm out along its normal: the finger meets it before the planned
    // point. Sensing force, it feels it; without, it is stopped short, hardly moving while
    // its target goes on. Either way the step counts it as on its hold and loads it there,
    // the chassis held still.
    for sensed in [true, false] {
        let r = lemur_step(Vec3::new(0.8, 0.0, 0.6) * 0.015, sensed);
        assert_eq!(r.phase, climb::control::StepPhase::Hold, "sensed {sensed}");
        assert_eq!(r.new.1, climb::sim::ContactMode::Stick);
        assert!(r.new.2 > 1.0, "the nearer ledge carries {} N", r.new.2);
        assert_eq!(r.old, climb::sim::ContactMode::Free);
        assert!(r.drift < 0.003, "the chassis drifted {} m", r.drift);
        assert_eq!(r.allocated, 0);
    }
}

#[test]
fn a_hold_lower_than_believed_is_found_by_searching_past_it_when_forces_are_sensed() {
    // The real ledge 1.5 cm further in along its normal (behind where the plan has it): the
    // finger reaches the planned point and feels nothing. Sensing force, it lands there on
    // nothing, searches on along the normal, meets the ledge 1.5 cm on and loads it there;
    // without force sensing it cannot tell a lower hold from none and misses it, the chassis
    // held either way.
    let shift = -Vec3::new(0.8, 0.0, 0.6) * 0.015;
    let (r, touched) = found_sensing_missed_blind(shift);
    // Found where it is: the finger's contact is on the real ledge, 1.5 cm past the believed.
    let timing = climb::control::StepTiming::default();
    assert!(
        touched > timing.unload + STEP_SWING + timing.load,
        "touched at {touched} s, before the search"
    );
    assert_eq!(r.allocated, 0);
}

/// [`lemur_step`] onto a ledge `shift` from where it is believed, with force sensing (found
/// and loaded, the chassis held, no allocation: the run and when it touched) and without
/// (missed, the chassis held).
fn found_sensing_missed_blind(shift: Vec3) -> (StepRun, f64) {
    let r = lemur_step(shift, true);
    assert_eq!(r.phase, climb::control::StepPhase::Hold);
    assert_eq!(r.new.1, climb::sim::ContactMode::Stick);
    assert!(r.new.2 > 1.0, "the ledge carries {} N", r.new.2);
    assert_eq!(r.old, climb::sim::ContactMode::Free);
    assert!(r.drift < 0.003, "the chassis drifted {} m", r.drift);
    assert_eq!(r.allocated, 0);
    let touched = r
        .events
        .iter()
        .find(|(_, e)| *e == climb::sim::Event::Touch { contact: r.new.0 })
        .map(|(t, _)| *t)
        .expect("never touched");
    let blind = lemur_step(shift, false);
    assert_eq!(blind.phase, climb::control::StepPhase::Missed);
    assert_eq!(blind.new.1, climb::sim::ContactMode::Free);
    assert!(blind.drift < 0.003, "the chassis drifted {} m", blind.drift);
    (r, touched)
}

#[test]
fn a_hold_beside_where_it_was_believed_is_found_by_feeling_beside_it() {
    // The real ledge 2.5 cm aside, beyond its 2 cm size from the believed place: the finger
    // comes down its final line, lands and searches on past the surface and finds nothing.
    // Sensing force, it retries a centimetre beside the believed place (toward the chassis,
    // to either side, away: the step is not given the wall), finds the ledge on one of them
    // and loads it, the chassis held;
    // blind, it cannot retry (it cannot tell a hold from none) and misses it.
    let (r, touched) = found_sensing_missed_blind(Vec3::new(0.0, -0.025, 0.0));
    // Found on a retry: after the first search's end.
    let timing = climb::control::StepTiming::default();
    assert!(
        touched > timing.unload + STEP_SWING + timing.reach,
        "touched at {touched} s, before the retries"
    );
    // Nothing slips on the way (measured: no slip record).
    assert!(r
        .events
        .iter()
        .all(|(_, e)| !matches!(e, climb::sim::Event::Slip { .. })));
}

#[test]
fn a_step_onto_a_hold_that_is_not_there_is_missed_and_the_robot_holds_on() {
    // The real ledge 4 cm aside (beyond its 2 cm size): the finger reaches the planned point
    // and, searching on (or, without force sensing, pressed), finds nothing; the step says it
    // missed, CFC keeps the chassis on the three others, nothing slips and nothing falls. The
    // limb is held in its joints where it missed, so that it moves with the chassis: its
    // torques do not change when the chassis is measured 1 cm higher (held at a point of the
    // world, they changed by the search's stiffness times that centimetre, and a three-limb
    // stance rocked against them for minutes).
    for sensed in [true, false] {
        let r = lemur_step(Vec3::new(0.0, -0.04, 0.0), sensed);
        assert_eq!(
            r.phase,
            climb::control::StepPhase::Missed,
            "sensed {sensed}"
        );
        assert_eq!(r.new.1, climb::sim::ContactMode::Free);
        assert!(
            r.events
                .iter()
                .all(|(_, e)| !matches!(e, climb::sim::Event::Slip { .. })),
            "{:?}",
            r.events
        );
        assert!(r.drift < 0.003, "the chassis drifted {} m", r.drift);
        assert_eq!(r.allocated, 0);
        assert!(
            r.limb_torque_shift < 1e-9,
            "sensed {sensed}: {} N·m",
            r.limb_torque_shift
        );
    }
}

#[test]
fn a_step_refuses_bad_timing_a_limb_not_on_its_hold_and_a_move_without_samples() {
    let (m, h, s) = crate::common::lemur_wall_with(crate::common::NEAR_LEDGES, "");
    let rr = m.end_effector("rr_finger").unwrap();
    let mv = climb::plan::limb_move(
        &m,
        &h,
        &s,
        rr,
        h.hold("rr_near").unwrap(),
        &Default::default(),
        None,
    )
    .unwrap()
    .unwrap();
    let still = climb::control::Trajectory::Waypoints {
        start: s.base,
        points: vec![(0.0, [0.0; 6])],
    };
    let make = |mv: climb::plan::LimbMove, timing: climb::control::StepTiming| {
        climb::control::StepController::new(
            &m,
            &h,
            &s.contacts,
            mv,
            still.clone(),
            Default::default(),
            &ProgramSettings::default(),
            timing,
            0.0,
        )
        .map(|_| ())
    };
    assert!(make(mv.clone(), Default::default()).is_ok());
    for bad in [f64::NAN, 0.0, -1.0, f64::INFINITY] {
        let timing = climb::control::StepTiming {
            swing: bad,
            ..Default::default()
        };
        let e = make(mv.clone(), timing).unwrap_err();
        assert!(e.to_string().contains("step timing"), "{e}");
    }
    let mut short = mv.clone();
    short.q.truncate(1);
    assert!(make(short, Default::default())
        .unwrap_err()
        .to_string()
        .contains("samples"));
    let mut elsewhere = mv;
    elsewhere.from = h.hold("fl_far").unwrap();
    assert!(make(elsewhere, Default::default())
        .unwrap_err()
        .to_string()
        .contains("is not on hold"));
}

/// The obstacles of a hold set given by its `environment:` lines (YAML), for
/// [`Physics::add_obstacles`].
fn obstacles(env: &str) -> std::sync::Arc<climb::collision::Environment> {
    let holds = climb::HoldSet::from_yaml(
        &format!("holds:\n  - {{id: h, position: [9, 9, 9], normal: [0, 0, 1], friction: 1}}\nenvironment:\n{env}"),
        std::path::Path::new("obstacles.yaml"),
    )
    .unwrap();
    std::sync::Arc::new(climb::collision::Environment::from_holds(&holds).unwrap())
}

/// Where the limp arm's tip is now.
fn tip_of(m: &Model, p: &Physics) -> Vec3 {
    let mut d = Data::new(m);
    climb::forward_kinematics(m, &mut d, &p.base, &p.q).unwrap();
    climb::kinematics::contact_positions(m, &mut d);
    d.contact_positions[0]
}

#[test]
fn a_falling_limb_is_stopped_at_an_obstacles_surface_and_rests_on_it_within_its_friction() {
    // The limp arm falls onto a floor 5 cm below its tip (μ 0.8): its tip goes at most 2 mm
    // below the floor as it lands (the Baumgarte-stabilised stop of a 0.4 m/s fall) and rests
    // on it within round-off, the floor carrying it (Jᵀf = g, the force inside the floor's
    // cone); nothing is reported as a hold's event, and the steps that make and keep the
    // contact allocate nothing. On a frictionless floor it slides, never below it by more than
    // the landing's 2 mm. A floor over the tip by 1 cm when it starts does not catch it (it
    // would be yanked up a centimetre): it falls on through.
    let m = arm();
    let g = Vec3::new(0.0, 0.0, -9.81);
    let start = tip_of(&m, &limp_arm(&m));
    let floor = |z: f64, mu: f64| {
        obstacles(&format!(
            "  - name: floor\n    half_space: {{point: [0, 0, {z}], normal: [0, 0, 1]}}\n    friction: {mu}\n"
        ))
    };
    let mut p = limp_arm(&m);
    p.add_obstacles(floor(start.z - 0.05, 0.8));
    assert_eq!(p.obstacle_contacts().len(), 1);
    assert!(p.hold_contacts().is_empty());
    let mut lowest = f64::INFINITY;
    let (n, (events, landing)) = allocations(|| {
        let mut events = 0;
        let mut landing = f64::INFINITY;
        for _ in 0..3000 {
            p.step(&[0.0; 3], 5e-4).unwrap();
            events += p.events().len();
            landing = landing.min(p.obstacle_contacts()[0].height);
        }
        (events, landing)
    });
    assert!(landing > -0.002, "in the floor by {landing} m landing");
    // (Allocation counted from the first step on: add_obstacles is the set-up.)
    assert_eq!(n, 0, "{n} allocations");
    assert_eq!(events, 0);
    for _ in 0..400 {
        p.step(&[0.0; 3], 5e-4).unwrap();
        lowest = lowest.min(tip_of(&m, &p).z);
    }
    let c = &p.obstacle_contacts()[0];
    assert_ne!(
        c.mode,
        climb::sim::ContactMode::Free,
        "the tip is on the floor"
    );
    assert_eq!(c.obstacle, Some(0));
    assert!(
        lowest > start.z - 0.05 - 1e-4,
        "tip {lowest} below the floor"
    );
    assert!(
        p.v.iter().all(|v| v.abs() < 1e-3),
        "still moving: {:?}",
        p.v
    );
    let f = c.force;
    assert_carried(&m, &p, &f, &g);
    assert!(f.z > 0.5 && f.xy().norm() <= 0.8 * f.z + 1e-9, "f = {f:?}");
    // A frictionless floor: the tip slides on it (horizontal force zero), still above it.
    let mut p = limp_arm(&m);
    p.add_obstacles(floor(start.z - 0.05, 0.0));
    let mut lowest = f64::INFINITY;
    for _ in 0..2000 {
        p.step(&[0.0; 3], 5e-4).unwrap();
        lowest = lowest.min(tip_of(&m, &p).z);
        let f = p.obstacle_contacts()[0].force;
        assert!(
            f.xy().norm() <= 1e-9 * (1.0 + f.z.abs()),
            "friction on ice: {f:?}"
        );
    }
    assert!(
        lowest > start.z - 0.05 - 0.002,
        "tip {lowest} below the floor"
    );
    assert_ne!(p.obstacle_contacts()[0].mode, climb::sim::ContactMode::Free);
    // Started 1 cm inside: never caught.
    let mut p = limp_arm(&m);
    p.add_obstacles(floor(start.z + 0.01, 0.8));
    for _ in 0..400 {
        p.step(&[0.0; 3], 5e-4).unwrap();
        assert_eq!(p.obstacle_contacts()[0].mode, climb::sim::ContactMode::Free);
    }
    assert!(tip_of(&m, &p).z < start.z - 0.01, "it fell on through");
}

#[test]
fn a_hold_on_an_obstacle_is_a_corner_the_obstacle_takes_the_push_along_its_normal() {
    // The limp arm comes to rest on a ledge (μ 2). Its horizontal force there is friction.
    // A wall at the same rest point, facing the way that friction pushes the arm, takes that
    // push instead: the arm rests the same, the wall's contact is the corner's (one
    // row, along its normal, pushing), the ledge's force has nothing along the wall's normal,
    // and the two together still carry the arm (Jᵀ(f_ledge + f_wall) = g).
    let m = arm();
    let g = Vec3::new(0.0, 0.0, -9.81);
    let e = m.end_effector_ids().next().unwrap();
    let settle = |wall: Option<Vec3>, at: Vec3| {
        let mut p = limp_arm(&m);
        let holds = ledge_at(at);
        let hid = holds.hold("ledge").unwrap();
        p.add_touchable(e, holds.get(hid).clone(), hid).unwrap();
        if let Some(n) = wall {
            p.add_obstacles(obstacles(&format!(
                "  - name: wall\n    half_space: {{point: [{}, {}, {}], normal: [{}, {}, {}]}}\n",
                at.x, at.y, at.z, n.x, n.y, n.z
            )));
        }
        for _ in 0..3000 {
            p.step(&[0.0; 3], 5e-4).unwrap();
        }
        p
    };
    let at = Vec3::new(0.4, 0.04, -0.15);
    let p = settle(None, at);
    let rest = tip_of(&m, &p);
    let f0 = p.hold_contacts()[0].force;
    let push = Vec3::new(f0.x, f0.y, 0.0);
    assert!(push.norm() > 0.05, "no friction to take: {f0:?}");
    let nw = push.normalize();
    // The wall a tenth of a millimetre in front of where the tip rested: the tip meets it.
    let p = settle(Some(nw), rest + nw * 1e-4);
    let hold = &p.hold_contacts()[0];
    let wall = &p.obstacle_contacts()[0];
    assert_eq!(hold.mode, climb::sim::ContactMode::Stick);
    assert!(
        wall.corner && wall.mode == climb::sim::ContactMode::Stick,
        "{wall:?}"
    );
    assert!(hold.force.dot(&nw).abs() < 1e-6, "ledge {:?}", hold.force);
    assert!(wall.force.dot(&nw) > 0.05 && (wall.force - nw * wall.force.dot(&nw)).norm() < 1e-9);
    // (Within a tenth of a millimetre of the wall's surface: a corner keeps the point where
    // its hold holds it.)
    let tip = tip_of(&m, &p);
    assert!(tip.dot(&nw) > rest.dot(&nw), "tip {tip:?} in the wall");
    let f = hold.force + wall.force;
    assert_carried(&m, &p, &f, &g);
    // What a force sensor reads is the sum.
    let mut sensed = [Vec3::zeros()];
    p.end_effector_forces(&mut sensed);
    assert!((sensed[0] - f).norm() < 1e-12);
}

/// The limp arm come to rest on the ledge at (0.4, 0.04, −0.15) (μ 2), and that contact's
/// index.
fn resting_on_ledge(m: &Model) -> (Physics<'_>, usize) {
    let holds = ledge_at(Vec3::new(0.4, 0.04, -0.15));
    let hid = holds.hold("ledge").unwrap();
    let e = m.end_effector_ids().next().unwrap();
    let mut p = limp_arm(m);
    let i = p.add_touchable(e, holds.get(hid).clone(), hid).unwrap();
    for _ in 0..3000 {
        p.step(&[0.0; 3], 5e-4).unwrap();
    }
    (p, i)
}

#[test]
fn a_limb_that_let_go_just_under_its_holds_surface_touches_it_again() {
    // The limp arm at rest on its ledge lets go (as a bounce does) with its tip half a
    // millimetre under the ledge's surface and still: falling from there it touches the ledge
    // again (`sim::RETOUCH`). Caught only from above, it stayed under the surface for good.
    let m = arm();
    let (mut p, i) = resting_on_ledge(&m);
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Stick);
    // Half a millimetre down (the shoulder's pitch, by its finite-difference slope), at rest,
    // let go.
    let z0 = tip_of(&m, &p).z;
    p.q[1] += 1e-4;
    let slope = (tip_of(&m, &p).z - z0) / 1e-4;
    p.q[1] += -0.0005 / slope - 1e-4;
    assert!((tip_of(&m, &p).z - (z0 - 0.0005)).abs() < 2e-5);
    p.v.fill(0.0);
    p.contacts[i].mode = climb::sim::ContactMode::Free;
    p.contacts[i].height = 0.0;
    assert!(touches_within(&mut p, i, 200), "never touched again");
    assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Stick);
    assert!(tip_of(&m, &p).z > -0.15 - climb::sim::RETOUCH);
}

#[test]
fn a_contact_that_lets_go_in_a_step_has_not_slipped_in_it() {
    // The limp arm at rest on its ledge, then one step under each of 343 torques (each joint
    // from −6 to 6 N·m): where the stuck contact's force would leave the cone and the sliding
    // one would pull, the contact lets go (a release, no slip); and some torques do each.
    let m = arm();
    let holds = ledge_at(Vec3::new(0.4, 0.04, -0.15));
    let hid = holds.hold("ledge").unwrap();
    let e = m.end_effector_ids().next().unwrap();
    let (rest, i) = resting_on_ledge(&m);
    let (q, v) = (rest.q.clone(), rest.v.clone());
    let (mut released, mut slipped) = (0, 0);
    let levels = [-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0];
    for a in levels {
        for b in levels {
            for c in levels {
                let mut p = limp_arm(&m);
                p.add_touchable(e, holds.get(hid).clone(), hid).unwrap();
                p.contacts[i].mode = climb::sim::ContactMode::Stick;
                p.contacts[i].anchor = rest.contacts[i].anchor;
                p.q.copy_from_slice(&q);
                p.v.copy_from_slice(&v);
                let ev = p.step(&[a, b, c], 5e-4).unwrap().to_vec();
                let slip = ev
                    .iter()
                    .any(|x| matches!(x, climb::sim::Event::Slip { .. }));
                let release = ev.contains(&climb::sim::Event::Release { contact: i });
                assert!(!(slip && release), "τ = [{a}, {b}, {c}]: {ev:?}");
                assert_eq!(release, p.contacts[i].mode == climb::sim::ContactMode::Free);
                released += release as usize;
                slipped += slip as usize;
            }
        }
    }
    assert!(
        released > 0 && slipped > 0,
        "{released} releases, {slipped} slips"
    );
}

/// Lemur, limp (zero torques), dropped from 25 cm onto a floor: `links` gives the links that
/// are not end effectors their soft contacts. After `seconds`: the physics.
fn dropped_on_a_floor(m: &Model, links: Option<bool>, seconds: f64) -> Physics<'_> {
    let text = "gravity: [0.0, 0.0, -9.81]\nholds:\n  - {id: far, position: [5, 5, 5], normal: [0, 0, 1], friction: 0.9}\n\
                environment:\n  - name: floor\n    half_space: {point: [0.0, 0.0, 0.0], normal: [0.0, 0.0, 1.0]}\n    friction: 0.8\n";
    let h = climb::HoldSet::from_yaml(text, &repo("holds/floor.yaml")).unwrap();
    let (cm, env) = climb::collision::geometry(m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let base = climb::Iso3::translation(0.0, 0.0, 0.25);
    let tmax = m.torque_limits(Some(3.0));
    let mut p = Physics::new(m, base, vec![0.0; m.nq()], h.gravity, vec![], tmax).unwrap();
    // (Joints free past their limits: the limbs fold flat and the chassis lands on the floor;
    // with the stops the limbs would carry it.)
    p.joint_limits = false;
    p.add_obstacles(std::sync::Arc::new(env));
    if let Some(exhaustive) = links {
        let l = climb::sim::LinkContacts::new(m, &cm);
        p.add_link_contacts(if exhaustive { l.exhaustive() } else { l });
    }
    let tau = vec![0.0; m.nq()];
    for _ in 0..(seconds / 5e-4).round() as usize {
        p.step(&tau, 5e-4).unwrap();
    }
    p
}

#[test]
fn a_limp_robot_dropped_on_the_floor_comes_to_rest_on_its_chassis_not_through_it() {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    // The fingers land first; their joints fold (no torque) and the chassis, a cylinder 5 cm
    // thick, comes down flat on the floor.
    let mut p = dropped_on_a_floor(&m, Some(false), 5.0);
    let z = p.base.translation.z;
    let depth = p
        .link_contacts()
        .iter()
        .map(|c| c.depth)
        .fold(0.0, f64::max);
    assert!(depth > 0.0 && depth < 5e-4, "{depth} m");
    assert!(
        (z - (0.025 - depth)).abs() < 2e-4,
        "chassis at {z} m, deepest probe {depth} m"
    );
    assert!(p.v.iter().all(|v| v.abs() < 1e-2), "{:?}", p.v);
    // At rest the floor carries the weight: the links' and the fingers' forces sum to m·g
    // (statics, whatever the contact model).
    let mut ee = vec![Vec3::zeros(); m.end_effectors().len()];
    p.end_effector_forces(&mut ee);
    let links: Vec3 = p.link_contacts().iter().map(|c| c.force).sum();
    let total = links + ee.iter().sum::<Vec3>();
    assert_relative_eq!(total.z, m.mass * 9.81, max_relative = 1e-3);
    assert!(total.xy().norm() < 1e-3 * m.mass * 9.81, "{total:?}");
    assert!(links.z > 0.9 * m.mass * 9.81, "{links:?}");
    // Resting there, a step allocates nothing.
    let tau = vec![0.0; m.nq()];
    let (n, r) = allocations(|| -> climb::Result<()> {
        for _ in 0..200 {
            p.step(&tau, 5e-4)?;
        }
        Ok(())
    });
    r.unwrap();
    assert_eq!(n, 0, "{n} allocations in 200 steps");
    // Without them the chassis falls through the floor.
    let through = dropped_on_a_floor(&m, None, 5.0);
    assert!(
        through.base.translation.z < -0.05,
        "{}",
        through.base.translation.z
    );
    // Probes skipped while the robot cannot have moved them to the floor change nothing: the
    // same fall with every probe looked at every step, to the last bit.
    let a = dropped_on_a_floor(&m, Some(false), 2.5);
    let b = dropped_on_a_floor(&m, Some(true), 2.5);
    assert_eq!((a.base, &a.q, &a.v), (b.base, &b.q, &b.v));
}

#[test]
fn a_joint_swinging_into_its_limit_is_held_there_by_the_soft_limit() {
    // A 1 kg point 0.5 m out on a hinge about y, limits ±0.5 rad, released level: gravity
    // turns it toward +q (4.905·cos q N·m) and the limit stops it. At rest the limit's
    // spring carries gravity's torque: δ = 4.905·cos(0.5)/(I·ω²), I = 0.25 + 0.001 kg·m².
    let urdf = r#"<robot name="pendulum"><link name="world"/>
  <link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="world"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
</robot>"#;
    let m = Model::from_urdf_str(urdf, &Default::default()).unwrap();
    let run = |limits: bool| {
        let g = Vec3::new(0.0, 0.0, -9.81);
        let mut p =
            Physics::new(&m, m.default_base_pose, vec![0.0], g, vec![], vec![None]).unwrap();
        assert!(p.joint_limits, "the stops are on by default");
        p.joint_limits = limits;
        let mut deepest = 0.0f64;
        for _ in 0..4000 {
            p.step(&[0.0], 5e-4).unwrap();
            deepest = deepest.max(p.q[0]);
        }
        (p.q[0], p.v[0], deepest)
    };
    let (q, v, deepest) = run(true);
    let omega = climb::sim::SOFT_STIFFNESS;
    let delta = 4.905 * 0.5f64.cos() / (0.251 * omega * omega);
    assert_relative_eq!(q - 0.5, delta, max_relative = 0.02);
    assert!(v.abs() < 1e-6, "{v}");
    // Critically damped: it arrives at about 4.3 rad/s and goes in by v/(e·ω) ≈ 0.005 rad.
    assert!(deepest - 0.5 < 0.01, "{deepest}");
    // Without the limit it swings on, down past vertical.
    let (_, _, free) = run(false);
    assert!(free > 1.5, "{free}");
}

#[test]
fn a_chassis_slammed_into_the_wall_is_held_out_of_it_and_recorded() {
    // The Lemur maneuver, its chassis pushed into the wall with 1.5 kN for 0.3 s: the fingers
    // are torn off (a fall), and the chassis, 3.5 cm from the wall, meets it. Its soft
    // contacts hold it a few millimetres in (the push over the effective mass times ω²,
    // with the impact's overshoot), and the run records it; with the wall not solid the
    // fingers go 25 cm and more in.
    let sc = scenario("lemur_maneuver");
    let pushed = Scenario {
        duration: 1.5,
        disturbances: climb::sim::Disturbances {
            push: Some(climb::sim::Push {
                time: 0.5,
                duration: 0.3,
                force: Vec3::new(-1500.0, 0.0, 0.0),
            }),
            ..sc.disturbances.clone()
        },
        ..sc.clone()
    };
    let r = simulate_named(&pushed, ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(r.fell);
    let chassis = r
        .penetrations
        .iter()
        .find(|p| p.link == "chassis")
        .unwrap_or_else(|| panic!("{:?}", r.penetrations));
    assert_eq!(chassis.obstacle, "wall");
    assert!(
        chassis.depth > climb::sim::PENETRATION && chassis.depth < 0.02,
        "{chassis:?}"
    );
    assert!((0.5..0.8).contains(&chassis.time), "{chassis:?}");
    let through = Scenario {
        solid_obstacles: false,
        ..pushed
    };
    let r = simulate_named(&through, ControllerKind::Cfc, &mut |_| {}).unwrap();
    let deepest = r.penetrations.iter().map(|p| p.depth).fold(0.0, f64::max);
    assert!(deepest > 0.2, "{:?}", r.penetrations);
}

#[test]
fn cfc_keeps_every_contact_it_holds_loaded_and_drops_the_least_force_it_cannot_have() {
    // Lemur's wall stance under CFC at 3 N·m. With no least normal force some contact
    // carries little; asked for 8 N on every contact (less than a quarter of the weight,
    // and feasible), each carries at least 8 N, the tick is not degraded and allocates
    // nothing. Asked for 60 N each (more than the weight between them), the least forces
    // cannot be had: the tick takes the paper's program instead, not the degraded fallback,
    // and its forces are the plain controller's.
    let sc = scenario("lemur_maneuver");
    let m = &*sc.model;
    let state = at_rest_in_stance(&sc);
    let ps = ProgramSettings {
        torque_limit: Some(3.0),
        ..Default::default()
    };
    let controller = |least: f64| {
        let gains = climb::control::CfcGains {
            least_normal_force: least,
            ..sc.cfc.clone()
        };
        let c = CfcController::new(
            m,
            &sc.holds,
            &sc.stance.contacts,
            sc.trajectory.clone(),
            gains,
            &ps,
        );
        c.unwrap()
    };
    let normals: Vec<Vec3> = (0..4)
        .map(|i| sc.holds.get(sc.stance.contacts[i].hold).normal)
        .collect();
    let mut cmd = Command::new(m.nq());
    let mut plain = controller(0.0);
    plain.step(&state, &mut cmd);
    let lightest = (0..4)
        .map(|i| plain.planned_force(i).dot(&normals[i]))
        .fold(f64::INFINITY, f64::min);
    assert!(lightest < 8.0 && !cmd.degraded, "{lightest}");
    let mut loaded = controller(8.0);
    let (n, ()) = allocations(|| {
        for _ in 0..5 {
            loaded.step(&state, &mut cmd);
        }
    });
    assert_eq!(n, 0, "{n} allocations");
    assert!(!cmd.degraded);
    for i in 0..4 {
        let f = loaded.planned_force(i).dot(&normals[i]);
        assert!(f >= 8.0 - 1e-7, "contact {i}: {f} N");
    }
    assert!(cmd.tau.iter().all(|t| t.abs() <= 3.0 + 1e-9));
    let mut greedy = controller(60.0);
    greedy.step(&state, &mut cmd);
    assert!(!cmd.degraded && greedy.degraded_ticks == 0);
    for i in 0..4 {
        let (a, b) = (greedy.planned_force(i), plain.planned_force(i));
        assert!((a - b).norm() < 1e-6, "contact {i}: {a:?} vs {b:?}");
    }
}

#[test]
fn a_contact_that_slides_past_its_holds_edge_falls_off_it() {
    // The limp arm at rest on its ledge, the ledge made slippery (μ 0.05) and its size
    // 1 cm more than where the tip rests from its centre; the shoulder's yaw pushes the tip
    // along it. It slides, and lets go once it is past the edge, not before; on a ledge
    // 2 m wide (beyond the arm's reach) the same push keeps it sliding on the ledge.
    let m = arm();
    for (extra, falls) in [(0.01, true), (2.0, false)] {
        let (mut p, i) = resting_on_ledge(&m);
        assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Stick);
        // (The yaw free past its ±3 rad limit: on the wide ledge its stop would end the slide.)
        p.joint_limits = false;
        let hold = p.contacts[i].hold.position;
        let lateral = |p: &Physics| {
            let off = tip_of(&m, p) - hold;
            (off - Vec3::z() * off.z).norm()
        };
        let start = lateral(&p);
        let radius = start + extra;
        p.capture_radius = radius;
        p.contacts[i].hold.friction = Some(0.05);
        let (mut slid, mut released) = (false, None);
        for k in 0..2000 {
            let before = lateral(&p);
            p.step(&[0.3, 0.0, 0.0], 5e-4).unwrap();
            slid |= matches!(p.contacts[i].mode, climb::sim::ContactMode::Slide { .. });
            if p.events()
                .contains(&climb::sim::Event::Release { contact: i })
            {
                released = Some((k, before, lateral(&p)));
                break;
            }
        }
        assert!(slid, "it never slid");
        match released {
            Some((k, before, after)) => {
                assert!(
                    falls,
                    "it let go of a ledge 2 m wide at step {k}: {before} {after}"
                );
                // (Released at the step that took it past the edge.)
                assert!(
                    before <= radius && after > radius,
                    "{before} {after} {radius}"
                );
                assert_eq!(p.contacts[i].mode, climb::sim::ContactMode::Free);
            }
            None => {
                assert!(!falls, "it never fell off");
                assert!(lateral(&p) > start + 0.01, "it hardly moved");
            }
        }
    }
}
