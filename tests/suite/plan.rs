//! Limb moves (#14): a limb lifts off its hold along the normal, transfers and approaches its
//! new hold while the base and the other limbs stay put; reach, continuity and collisions
//! checked at every sample, and the first sample that fails named.

use climb::collision::{CollisionModel, Environment};
use climb::plan::{limb_move, Blocked, LimbMoveSettings, Phase};
use climb::{Data, HoldSet, Model, Stance, Vec3};

use crate::common::{lemur_wall_with as wall_with, NEAR_LEDGES as NEAR};

fn setup() -> (Model, HoldSet, Stance) {
    wall_with(NEAR, "")
}

#[test]
fn a_limb_moves_to_a_new_hold_lifting_off_along_the_normal_the_others_holding_on() {
    let (m, h, s) = setup();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::from_holds(&h).unwrap();
    let rr = m.end_effector("rr_finger").unwrap();
    let (from, to) = (h.hold("rr_ledge").unwrap(), h.hold("rr_near").unwrap());
    let set = LimbMoveSettings::default();
    let mv = limb_move(&m, &h, &s, rr, to, &set, Some((&cm, &env)))
        .unwrap()
        .unwrap_or_else(|b| panic!("blocked: {b}"));
    assert_eq!((mv.from, mv.to), (from, to));
    assert_eq!(mv.points.len(), mv.q.len());
    assert_eq!(mv.q[0], s.q);
    let (h0, h1) = (h.get(from), h.get(to));
    // Every sample within a step of the last; the path at least the straight distance.
    assert!(mv
        .points
        .windows(2)
        .all(|w| (w[1] - w[0]).norm() <= set.step + 1e-12));
    assert!(mv.length >= (h1.position - h0.position).norm());
    let mut data = Data::new(&m);
    let others: Vec<_> = s.contacts.iter().filter(|c| c.end_effector != rr).collect();
    for (k, (p, q)) in mv.points.iter().zip(&mv.q).enumerate() {
        climb::forward_kinematics(&m, &mut data, &s.base, q).unwrap();
        climb::kinematics::contact_positions(&m, &mut data);
        // The limb is where the path says, the others on their holds, joints in range.
        let at = data.contact_positions[rr.idx()];
        assert!((at - p).norm() < 1e-5, "sample {k}: {at:?} for {p:?}");
        for c in &others {
            let off =
                (data.contact_positions[c.end_effector.idx()] - h.get(c.hold).position).norm();
            assert!(
                off < 1e-5,
                "sample {k}: a supporting limb is {off} m off its hold"
            );
        }
        for (i, v) in q.iter().enumerate() {
            let j = m.joint_id(m.coordinate_name(i)).unwrap();
            let (lo, hi) = (m.joints()[j.idx()].lower, m.joints()[j.idx()].upper);
            assert!(
                *v >= lo - 1e-12 && *v <= hi + 1e-12,
                "sample {k}: joint {i} at {v}"
            );
        }
        // Lift-off and approach along the normals (to the inverse kinematics' 1e-4 m).
        let n_lift = (set.lift / set.step).ceil() as usize;
        let along = |d: Vec3, n: Vec3| d.cross(&n).norm() < 2e-4 && d.dot(&n) >= -2e-4;
        if k <= n_lift {
            assert!(
                along(p - h0.position, h0.normal),
                "lift sample {k} at {p:?}"
            );
        }
        if k + n_lift >= mv.points.len() - 1 {
            assert!(
                along(p - h1.position, h1.normal),
                "approach sample {k} at {p:?}"
            );
        }
    }
    assert!((mv.points.last().unwrap() - h1.position).norm() < 1e-12);
    // Consecutive joint changes within the continuity bound.
    for w in mv.q.windows(2) {
        let jump = w[0]
            .iter()
            .zip(&w[1])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(jump <= set.max_joint_step, "jump {jump}");
    }
    // Its last configuration is the new stance: feasible to hold, as `climb check` says.
    let spec = climb::holds::StanceSpec {
        name: "after".into(),
        base: Some(s.base),
        contacts: s
            .contacts
            .iter()
            .map(|c| {
                let hold = if c.end_effector == rr { to } else { c.hold };
                (
                    m.end_effector_name(c.end_effector).to_string(),
                    h.get(hold).id.clone(),
                )
            })
            .collect(),
        joints: (0..m.nq())
            .map(|i| (m.coordinate_name(i).to_string(), mv.q.last().unwrap()[i]))
            .collect(),
    };
    let after = Stance::from_spec(&m, &h, &spec, &Default::default()).unwrap();
    assert!(after.residuals.iter().all(|r| *r < 1e-6));
}

#[test]
fn a_move_out_of_reach_or_into_the_wall_is_blocked_at_its_first_bad_sample() {
    let (m, h, s) = setup();
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let env = Environment::from_holds(&h).unwrap();
    let rr = m.end_effector("rr_finger").unwrap();
    // fl_far is across the robot from rr: out of its reach.
    let far = h.hold("fl_far").unwrap();
    match limb_move(&m, &h, &s, rr, far, &Default::default(), None).unwrap() {
        // The hold itself, where the approach starts from.
        Err(Blocked::Reach {
            phase: Phase::Approach,
            sample: 0,
            distance,
            ..
        }) => assert!(distance > 0.1, "{distance}"),
        other => panic!("{other:?}"),
    }
    // rr_far needs the wrist turned over, which sweeps the finger through the wall: blocked
    // with the collision model, and found without it.
    let to = h.hold("rr_far").unwrap();
    match limb_move(&m, &h, &s, rr, to, &Default::default(), Some((&cm, &env))).unwrap() {
        Err(b @ Blocked::Collision { .. }) => assert!(b.to_string().contains("collides"), "{b}"),
        other => panic!("{other:?}"),
    }
    assert!(limb_move(&m, &h, &s, rr, to, &Default::default(), None)
        .unwrap()
        .is_ok());
    // Bad requests are errors naming what is wrong.
    let three = Stance::from_spec(
        &m,
        &h,
        h.stance("three_limbs").unwrap(),
        &Default::default(),
    )
    .unwrap();
    let e = limb_move(&m, &h, &three, rr, to, &Default::default(), None).unwrap_err();
    assert!(e.to_string().contains("rr_finger is not in contact"), "{e}");
    let taken = h.hold("fl_jug").unwrap();
    let e = limb_move(&m, &h, &s, rr, taken, &Default::default(), None).unwrap_err();
    assert!(e.to_string().contains("already holds fl_finger"), "{e}");
    let bad = LimbMoveSettings {
        step: 0.0,
        ..Default::default()
    };
    assert!(limb_move(&m, &h, &s, rr, to, &bad, None).is_err());
}

#[test]
fn a_pebble_in_the_way_is_gone_around_by_the_search() {
    // A 1 cm box where the finger would pass between rr_ledge and rr_side: the straight
    // transfer collides, RRT-Connect finds a way around it, the same one for the same seed.
    let pebble =
        "  - name: pebble\n    box: {center: [0.028, -0.28, 0.212], size: [0.01, 0.01, 0.01]}\n";
    let (m, h, s) = wall_with(NEAR, pebble);
    let (_, h0, s0) = wall_with(NEAR, "");
    let cm = CollisionModel::new(&m, &Default::default()).unwrap();
    let (env, env0) = (
        Environment::from_holds(&h).unwrap(),
        Environment::from_holds(&h0).unwrap(),
    );
    let rr = m.end_effector("rr_finger").unwrap();
    let set = LimbMoveSettings::default();
    let mv = |h: &HoldSet, s: &Stance, env: &Environment, set: &LimbMoveSettings| {
        limb_move(
            &m,
            h,
            s,
            rr,
            h.hold("rr_side").unwrap(),
            set,
            Some((&cm, env)),
        )
        .unwrap()
        .unwrap_or_else(|b| panic!("blocked: {b}"))
    };
    let (clear, around) = (mv(&h0, &s0, &env0, &set), mv(&h, &s, &env, &set));
    assert!(
        around.length > clear.length + 0.005,
        "{} vs {}",
        around.length,
        clear.length
    );
    // The straight path would have hit it: some sample of the clear path is inside the box
    // (grown by the finger's 1 cm tip sphere).
    let inside = |p: &Vec3| {
        let c = Vec3::new(0.028, -0.28, 0.212);
        (p - c).iter().all(|d| d.abs() < 0.005 + 0.01)
    };
    assert!(clear.points.iter().any(inside));
    // Every sample of the way around is collision-free (the finger excused only on holds).
    for (k, q) in around.q.iter().enumerate() {
        let on_hold = k == 0 || k == around.q.len() - 1;
        let at = Stance {
            name: format!("sample {k}"),
            base: s.base,
            q: q.clone(),
            contacts: s
                .contacts
                .iter()
                .filter(|c| c.end_effector != rr || on_hold)
                .map(|c| climb::contact::Contact {
                    end_effector: c.end_effector,
                    hold: if c.end_effector == rr && k > 0 {
                        h.hold("rr_side").unwrap()
                    } else {
                        c.hold
                    },
                })
                .collect(),
            residuals: vec![],
            solved: vec![],
        };
        let near_hold = (around.points[k] - h.get(h.hold("rr_ledge").unwrap()).position).norm()
            < 0.035
            || (around.points[k] - h.get(h.hold("rr_side").unwrap()).position).norm() < 0.035;
        if !near_hold {
            assert!(
                !climb::check::stance_collides(&m, &h, &at, &cm, &env).unwrap(),
                "sample {k} at {:?} collides",
                around.points[k]
            );
        }
    }
    assert_eq!(around, mv(&h, &s, &env, &set));
    let other = mv(
        &h,
        &s,
        &env,
        &LimbMoveSettings {
            seed: 7,
            ..set.clone()
        },
    );
    assert_eq!(other.points.last(), around.points.last());
}

#[test]
fn a_step_that_would_jump_is_taken_in_smaller_steps_that_keep_the_branch() {
    // `scripts/generate-wall 5` (tests/fixtures/generated_wall_5.yaml), the stance its plan
    // reaches before its 10th move (rl_finger r09 → r10, the planner's defaults: 2 cm lift,
    // 1.5 cm descent). One inverse kinematics across a whole step of its approach moves
    // rl_elbow 0.316 rad, beyond the 0.3 rad bound (measured: without the halvings the move
    // is blocked there and the wall has no plan); in halves the limb keeps within it. The
    // move is found, its samples within the bound of each other and at most a step apart.
    let m = Model::from_urdf_file(crate::common::repo("robots/lemur.urdf")).unwrap();
    let h =
        HoldSet::from_file(crate::common::repo("tests/fixtures/generated_wall_5.yaml")).unwrap();
    let base = climb::iso_from_pose(&[
        0.06,
        -0.0007472477704286837,
        0.7126676907688376,
        std::f64::consts::FRAC_PI_2,
        0.0,
        std::f64::consts::FRAC_PI_2,
    ]);
    let q = [
        -0.5910546544619141,
        1.5166519810725652,
        0.7227342478125146,
        0.42312360255451775,
        -1.2788615517978488,
        0.7227342478718216,
        0.5622898476017771,
        -1.804337502672254,
        0.7227342477624579,
        0.6655662666667004,
        -1.9622154799338931,
        0.7227342478109439,
    ];
    let contacts = [
        ("fl_finger", "l09"),
        ("fr_finger", "l02"),
        ("rl_finger", "r09"),
        ("rr_finger", "r03"),
    ];
    let s = Stance::builder(&m, &h)
        .name("before move 10")
        .contacts(contacts.iter().map(|(a, b)| (a.to_string(), b.to_string())))
        .base(base)
        .warm_start(&q)
        .build()
        .unwrap();
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let set = LimbMoveSettings {
        lift: 0.02,
        descent: 0.015,
        ..Default::default()
    };
    let rl = m.end_effector("rl_finger").unwrap();
    let mv = limb_move(
        &m,
        &h,
        &s,
        rl,
        h.hold("r10").unwrap(),
        &set,
        Some((&geo.0, &geo.1)),
    )
    .unwrap()
    .unwrap_or_else(|b| panic!("blocked: {b}"));
    for w in mv.q.windows(2) {
        let change = climb::math::max_abs_difference(&w[0], &w[1]);
        assert!(change <= set.max_joint_step + 1e-12, "{change} rad");
    }
    for w in mv.points.windows(2) {
        assert!((w[1] - w[0]).norm() <= set.step + 1e-6, "{:?}", w);
    }
    let end = mv.points.last().unwrap();
    assert!((end - h.get(h.hold("r10").unwrap()).position).norm() < 1e-4);
}
