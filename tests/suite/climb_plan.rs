//! Climbing plans over the stance graph (#14): every step of a plan found re-verified
//! independently of the planner (forward kinematics for the holds, the full stance check for
//! the forces, joint continuity), an unreachable goal reported with its furthest node, and
//! bad goals refused. The wall is made here, not a bundled file.

use climb::check::{CheckSettings, Checker, Objective};
use climb::math::Vec3;
use climb::plan::{plan_climb, Goal, PlanSettings};
use climb::{Data, HoldSet, Model, Stance};

use crate::common::repo;

/// A wall of shelves (normal up) and sloping ledges in two columns 0.26 m either side of
/// Lemur's middle, 9 cm apart, jittered; Lemur at its start stance on the lowest four.
fn wall() -> (Model, HoldSet, Stance) {
    wall_at(0.06)
}

/// [`wall`] with the start's chassis `x` m off the wall.
fn wall_at(x: f64) -> (Model, HoldSet, Stance) {
    let mut text = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
    let hold = |t: &mut String, id: &str, y: f64, z: f64, n: &str| {
        t.push_str(&format!(
            "  - {{id: {id}, position: [0, {y}, {z}], normal: {n}, friction: 0.9}}\n"
        ))
    };
    let (shelf, ledge) = ("[0, 0, 1]", "[0.196, 0, 0.981]");
    hold(&mut text, "fl_start", 0.26, 0.80, shelf);
    hold(&mut text, "rl_start", -0.26, 0.80, shelf);
    hold(&mut text, "fr_start", 0.26, 0.20, ledge);
    hold(&mut text, "rr_start", -0.26, 0.20, ledge);
    let jitter = [0.012, -0.02, 0.007, 0.018, -0.011, 0.0, -0.016, 0.009];
    for (side, s) in [("l", 1.0), ("r", -1.0)] {
        for k in 0..8 {
            let z = 0.29 + 0.09 * k as f64 + 0.5 * jitter[(k + 3) % 8];
            if (z - 0.8).abs() < 0.04 {
                continue;
            }
            let n = if z > 0.8 && k % 2 == 0 { shelf } else { ledge };
            hold(
                &mut text,
                &format!("{side}{k}"),
                s * (0.26 + jitter[k]),
                z,
                n,
            );
        }
    }
    text.push_str(
        &format!(
            "stances:\n  - name: start\n    base: [{x}, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]\n    \
             contacts: {{fl_finger: fl_start, rl_finger: rl_start, fr_finger: fr_start, rr_finger: rr_start}}\n\
             environment:\n  - name: wall\n    half_space: {{point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}}\n"
        ),
    );
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let h = HoldSet::from_yaml(&text, &repo("holds/test_wall.yaml")).unwrap();
    let s = Stance::from_spec(&m, &h, h.stance("start").unwrap(), &Default::default()).unwrap();
    (m, h, s)
}

fn settings() -> PlanSettings {
    PlanSettings {
        program: climb::statics::ProgramSettings {
            torque_limit: Some(3.0),
            ..Default::default()
        },
        limb_move: climb::plan::LimbMoveSettings {
            lift: 0.02,
            ..Default::default()
        },
        ..Default::default()
    }
}

/// The largest distance of `contacts`' points from their holds at (`base`, `q`), by forward
/// kinematics.
fn off_holds(
    m: &Model,
    h: &HoldSet,
    base: &climb::Iso3,
    q: &[f64],
    contacts: &[climb::contact::Contact],
) -> f64 {
    let mut d = Data::new(m);
    // (A foot with a shape touches where it meets its hold's plane.)
    d.set_contact_normals(
        contacts
            .iter()
            .map(|c| (c.end_effector, h.get(c.hold).normal)),
    );
    climb::forward_kinematics(m, &mut d, base, q).unwrap();
    climb::kinematics::contact_positions(m, &mut d);
    contacts
        .iter()
        .map(|c| (d.contact_positions[c.end_effector.idx()] - h.get(c.hold).position).norm())
        .fold(0.0, f64::max)
}

#[test]
fn goals_for_one_limb_or_holds_beyond_its_reach_are_planned_with_the_others_following() {
    // On the bundled wall, goals a limb cannot reach in one move: the other limbs must move
    // up after it although their steps do not bring the goal itself nearer. A candidate step
    // had to (each search below ended after one or two moves, "every step from the nodes
    // reached was tried"); now a step also counts that moves a limb along the goal's
    // direction which still has some of it to go.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let h = HoldSet::from_file(repo("holds/lemur_climb_wall.yaml")).unwrap();
    let s = Stance::from_spec(&m, &h, h.stance("start").unwrap(), &Default::default()).unwrap();
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let set = settings();
    let hold_of = |plan: &climb::plan::ClimbPlan, limb: &str| {
        let e = m.end_effector(limb).unwrap();
        let last = plan.steps.last().unwrap().contacts_after();
        let c = last.iter().find(|c| c.end_effector == e).unwrap();
        h.get(c.hold).clone()
    };
    for text in [
        "holds=fl_finger:l10",
        "height=1.0@rr_finger",
        "holds=l11,r11",
    ] {
        let goal = Goal::parse(&m, &h, text).unwrap();
        let plan = plan_climb(&m, &h, &s, &goal, &set, Some((&geo.0, &geo.1)))
            .unwrap()
            .unwrap_or_else(|n| panic!("{text}: no plan: {} {:?}", n.stopped, n.blocked));
        // Every limb moved: the others followed the one the goal names.
        for limb in ["fl_finger", "fr_finger", "rl_finger", "rr_finger"] {
            let e = m.end_effector(limb).unwrap();
            assert!(
                plan.steps.iter().any(|st| st.limb_move.end_effector == e),
                "{text}: {limb} never moved"
            );
        }
        let last = plan.steps.last().unwrap().contacts_after();
        let held = |id: &str| last.iter().any(|c| h.get(c.hold).id == id);
        match text {
            "holds=fl_finger:l10" => assert_eq!(hold_of(&plan, "fl_finger").id, "l10"),
            "height=1.0@rr_finger" => {
                let z = hold_of(&plan, "rr_finger").position.z;
                assert!(z >= 1.0, "rr_finger ends at {z} m");
            }
            _ => assert!(held("l11") && held("r11"), "{text}: {last:?}"),
        }
    }
}

#[test]
fn a_planned_climb_is_re_verified_step_by_step() {
    let (m, h, s) = wall();
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    let set = settings();
    let plan = plan_climb(&m, &h, &s, &goal, &set, Some((&geo.0, &geo.1)))
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?}", n.stopped, n.blocked));
    assert!(plan.steps.len() >= 2, "{} steps", plan.steps.len());
    assert!(plan.stats.nodes_expanded >= plan.steps.len());
    // The chassis ends at least 0.6 m up; it started at 0.5.
    let end = plan.steps.last().unwrap().base.translation.z;
    assert!(end >= 0.6 - 1e-9, "the chassis ends at {end} m");
    // In the start's plane, the chassis 6 cm off the wall.
    assert!(!plan.stats.off_plane);
    for step in &plan.steps {
        assert!((step.base.translation.x - 0.06).abs() < 1e-9);
    }
    reverify(&m, &h, &s, &plan, &set, &geo);
}

/// Every step of `plan` from `s` re-verified independently of the planner: the full stance
/// check (friction scaled, the min-max torque ratio at most 1 − margin, nothing colliding)
/// at every shift sample, every sample of the limb's path and after each step; the limbs on
/// their holds by forward kinematics; the joints continuous.
fn reverify(
    m: &Model,
    h: &HoldSet,
    s: &Stance,
    plan: &climb::plan::ClimbPlan,
    set: &PlanSettings,
    geo: &(
        climb::collision::CollisionModel,
        climb::collision::Environment,
    ),
) {
    // Independent re-check: the full stance check on holds with the planner's friction scale,
    // the min-max torque ratio at most 1 − margin, nothing colliding.
    let scaled = h.with_friction_scaled(set.friction_scale);
    let cs = CheckSettings {
        objective: Objective::MinMaxTorqueRatio,
        program: set.program.clone(),
        ..Default::default()
    };
    let mut checker = Checker::default();
    // (The limb's path is checked for collisions by the limb move: near its holds the limb is
    // excused against their surfaces, as a stance's end effectors are on theirs.)
    let mut ok = |contacts: &[climb::contact::Contact],
                  base: climb::Iso3,
                  q: &[f64],
                  what: &str,
                  collide: bool| {
        let st = Stance {
            name: what.to_string(),
            base,
            q: q.to_vec(),
            contacts: contacts.to_vec(),
            residuals: Vec::new(),
            solved: Vec::new(),
        };
        let r = checker
            .check(m, &scaled, &st, &cs, Some((&geo.0, &geo.1)))
            .unwrap();
        let ratio = r.min_max_torque_ratio.unwrap();
        assert!(
            ratio <= 1.0 - set.torque_margin + 1e-6,
            "{what}: ratio {ratio}"
        );
        assert!(
            !collide || r.collisions.is_empty(),
            "{what}: {:?}",
            r.collisions
        );
        ratio
    };
    let mut last = (s.base, s.q.clone(), s.contacts.clone());
    for (k, step) in plan.steps.iter().enumerate() {
        // The step starts where the last one ended; the shift keeps every limb on its hold,
        // holds with margin and moves no joint by more than the continuity bound.
        assert_eq!(step.contacts, last.2, "step {k}");
        let first = &step.shift[0];
        assert!((first.base.translation.vector - last.0.translation.vector).norm() < 1e-12);
        assert_eq!(first.q, last.1);
        for w in step.shift.windows(2) {
            let jump = w[0]
                .q
                .iter()
                .zip(&w[1].q)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(jump <= 0.3 + 1e-12, "step {k}: shift jump {jump}");
            let moved = (w[1].base.translation.vector - w[0].base.translation.vector).norm();
            assert!(
                moved <= set.shift_step + 1e-9,
                "step {k}: shift step {moved}"
            );
        }
        for x in &step.shift {
            assert!(
                off_holds(m, h, &x.base, &x.q, &step.contacts) < 2e-4,
                "step {k}"
            );
            ok(
                &step.contacts,
                x.base,
                &x.q,
                &format!("step {k} shift"),
                true,
            );
        }
        assert!(
            (step.shift.last().unwrap().base.translation.vector - step.base.translation.vector)
                .norm()
                < 1e-9
        );
        // The limb's path: the supporting limbs on their holds and holding the robot at every
        // sample, the limb's point where the path says.
        let mv = &step.limb_move;
        let support = step.supporting();
        assert_eq!(support.len(), step.contacts.len() - 1);
        let mut d = Data::new(m);
        for (j, (q, p)) in mv.q.iter().zip(&mv.points).enumerate() {
            assert!(
                off_holds(m, h, &step.base, q, &support) < 2e-4,
                "step {k} sample {j}"
            );
            climb::forward_kinematics(m, &mut d, &step.base, q).unwrap();
            climb::kinematics::contact_positions(m, &mut d);
            assert!((d.contact_positions[mv.end_effector.idx()] - p).norm() < 1e-9);
            if j > 0 && j + 1 < mv.q.len() {
                let r = ok(
                    &support,
                    step.base,
                    q,
                    &format!("step {k} sample {j}"),
                    false,
                );
                assert!(
                    r <= step.ratios[1] + 1e-6,
                    "step {k}: {r} > the plan's {}",
                    step.ratios[1]
                );
            }
        }
        for w in mv.q.windows(2) {
            let jump = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(jump <= 0.3 + 1e-12, "step {k}: limb jump {jump}");
        }
        // It ends on its new hold.
        let after = step.contacts_after();
        let q_end = mv.q.last().unwrap();
        assert!(
            off_holds(m, h, &step.base, q_end, &after) < 2e-4,
            "step {k} end"
        );
        ok(&after, step.base, q_end, &format!("step {k} after"), true);
        last = (step.base, q_end.clone(), after);
    }
}

/// The start 8 cm off the wall, 2 cm farther than [`wall`]'s: with the chassis kept in the
/// start's plane no plan reaches 0.6 m (every three-limb stance there needs too much torque),
/// and the second search, off the plane, plans it nearer the wall.
#[test]
fn a_climb_with_no_plan_in_the_starts_plane_is_planned_off_it() {
    let (m, h, s) = wall_at(0.08);
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    let within = PlanSettings {
        off_plane: 0.0,
        ..settings()
    };
    let no = plan_climb(&m, &h, &s, &goal, &within, Some((&geo.0, &geo.1)))
        .unwrap()
        .expect_err("no plan in the start's plane");
    assert!(!no.stats.off_plane);
    let set = settings();
    assert_eq!(set.off_plane, 0.05);
    let plan = plan_climb(&m, &h, &s, &goal, &set, Some((&geo.0, &geo.1)))
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?}", n.stopped, n.blocked));
    assert!(plan.stats.off_plane);
    assert!(plan.stats.passes > no.stats.passes, "{:?}", plan.stats);
    let x: Vec<f64> = plan.steps.iter().map(|st| st.base.translation.x).collect();
    assert!(x.iter().any(|x| *x < 0.08 - 0.005), "{x:?}");
    assert!(x.iter().all(|x| (x - 0.08).abs() <= 0.05 + 1e-9), "{x:?}");
    let end = plan.steps.last().unwrap().base.translation.z;
    assert!(end >= 0.6 - 1e-9, "the chassis ends at {end} m");
    reverify(&m, &h, &s, &plan, &set, &geo);
}

#[test]
fn an_unreachable_goal_is_a_result_with_the_furthest_node_and_why() {
    let (m, h, s) = wall();
    let goal = Goal::parse(&m, &h, "height=3").unwrap();
    let set = PlanSettings {
        max_nodes: 3,
        ..settings()
    };
    let n = plan_climb(&m, &h, &s, &goal, &set, None)
        .unwrap()
        .unwrap_err();
    assert!(n.stopped.contains("3 nodes"), "{}", n.stopped);
    assert!(n.furthest_steps >= 1, "{n:?}");
    // It started 2.5 m short (the chassis may sink a little to let a limb go).
    assert!(n.remaining < 2.6 && n.remaining > 2.0, "{}", n.remaining);
    assert!(!n.blocked.is_empty());
    // Three in the start's plane, three in the search off it.
    assert!(n.stats.off_plane);
    assert_eq!(n.stats.nodes_expanded, 6);
    // A hold that no limb can ever reach from where it is: every step tried, then stopped.
    let far = "  - {id: moon, position: [0, 0, 9], normal: [0, 0, 1], friction: 0.9}\n";
    let text = std::fs::read_to_string(repo("holds/lemur_wall.yaml")).unwrap();
    let text = text.replacen("holds:\n", &format!("holds:\n{far}"), 1);
    let h2 = HoldSet::from_yaml(&text, &repo("holds/x.yaml")).unwrap();
    let s2 =
        Stance::from_spec(&m, &h2, h2.stance("feasible").unwrap(), &Default::default()).unwrap();
    let goal = Goal::parse(&m, &h2, "holds=moon").unwrap();
    let lax = PlanSettings {
        friction_scale: 1.0,
        torque_margin: 0.0,
        program: climb::statics::ProgramSettings {
            torque_limit: Some(10.0),
            ..Default::default()
        },
        ..settings()
    };
    let n = plan_climb(&m, &h2, &s2, &goal, &lax, None)
        .unwrap()
        .unwrap_err();
    // (A limb may move up toward it first: the others follow a goal's limbs.)
    assert!(n.furthest_steps <= 1, "{n:?}");
    assert!(n.stopped.contains("every step"), "{}", n.stopped);
    assert!(n.blocked[0].contains("no free hold"), "{:?}", n.blocked);
}

#[test]
fn a_search_that_tries_every_step_it_reached_starts_over_with_twice_the_branching() {
    let (m, h, s) = wall();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    // One candidate a node: the shortest move. On this wall it leads where no step is left;
    // the second search, two a node, reaches the goal (iterative broadening).
    let narrow = PlanSettings {
        branching: 1,
        ..settings()
    };
    let plan = plan_climb(&m, &h, &s, &goal, &narrow, None)
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?}", n.stopped, n.blocked));
    assert!(plan.stats.passes >= 2, "{:?}", plan.stats);
    let gain = plan.steps.last().unwrap().base.translation.z - s.base.translation.z;
    assert!(gain >= 0.1 - 1e-9, "{gain}");
    // The default branching reaches it in one search, and the counts add up over passes.
    let wide = plan_climb(&m, &h, &s, &goal, &settings(), None)
        .unwrap()
        .unwrap();
    assert_eq!(wide.stats.passes, 1);
    assert!(
        plan.stats.nodes_expanded > wide.stats.nodes_expanded,
        "{:?}",
        plan.stats
    );
    // A budget spent in the first search stops the second too (the search off the start's
    // plane, after, has budgets of its own: here it expands as many nodes again).
    let tight = PlanSettings {
        max_nodes: plan.stats.nodes_expanded - 1,
        off_plane: 0.0,
        ..narrow
    };
    let n = plan_climb(&m, &h, &s, &goal, &tight, None)
        .unwrap()
        .unwrap_err();
    assert!(n.stopped.contains("nodes ran out"), "{}", n.stopped);
    assert_eq!(n.stats.nodes_expanded, plan.stats.nodes_expanded - 1);
    let off = PlanSettings {
        off_plane: 0.05,
        ..tight
    };
    // (Its posture rules, wider than the first search's, may plan within that budget.)
    let r = plan_climb(&m, &h, &s, &goal, &off, None).unwrap();
    let stats = match &r {
        Ok(plan) => &plan.stats,
        Err(n) => {
            assert!(n.stopped.contains("nodes ran out"), "{}", n.stopped);
            &n.stats
        }
    };
    assert!(stats.off_plane);
    let budget = plan.stats.nodes_expanded - 1;
    assert!(
        stats.nodes_expanded > budget && stats.nodes_expanded <= 2 * budget,
        "{} nodes, a budget of {budget} each",
        stats.nodes_expanded
    );
    if r.is_err() {
        assert_eq!(stats.nodes_expanded, 2 * budget);
    }
}

#[test]
fn a_limit_margin_keeps_every_joint_of_the_plan_that_far_inside_its_limits() {
    let (m, h, s) = wall();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    let margin = 0.1;
    let set = PlanSettings {
        limb_move: climb::plan::LimbMoveSettings {
            limit_margin: margin,
            ..settings().limb_move
        },
        ..settings()
    };
    let plan = plan_climb(&m, &h, &s, &goal, &set, None)
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?}", n.stopped, n.blocked));
    let limits: Vec<(f64, f64)> = (0..m.nq()).map(|i| m.coordinate_limits(i, 0.0)).collect();
    // Every sample after the start (which is the hold set's, on a limit or not): the shifts
    // and the limb paths.
    let mut samples: Vec<&[f64]> = Vec::new();
    for st in &plan.steps {
        samples.extend(st.shift.iter().map(|x| x.q.as_slice()));
        samples.extend(st.limb_move.q.iter().map(|q| q.as_slice()));
    }
    let mut closest = f64::INFINITY;
    for q in samples.iter().skip(1) {
        for (i, &(lo, hi)) in limits.iter().enumerate() {
            closest = closest.min((q[i] - lo).min(hi - q[i]));
        }
    }
    assert!(
        closest >= margin - 1e-9,
        "a joint {closest} inside its limit"
    );
    // Without the margin the same climb puts joints on their limits.
    let plain = plan_climb(&m, &h, &s, &goal, &settings(), None)
        .unwrap()
        .unwrap();
    let mut plain_closest = f64::INFINITY;
    for st in &plain.steps {
        for q in st
            .shift
            .iter()
            .map(|x| &x.q)
            .chain(st.limb_move.q.iter())
            .skip(1)
        {
            for (i, &(lo, hi)) in limits.iter().enumerate() {
                plain_closest = plain_closest.min((q[i] - lo).min(hi - q[i]));
            }
        }
    }
    assert!(plain_closest < margin, "{plain_closest}");
    // A margin out of range is refused.
    let bad = PlanSettings {
        limb_move: climb::plan::LimbMoveSettings {
            limit_margin: f64::NAN,
            ..settings().limb_move
        },
        ..settings()
    };
    assert!(plan_climb(&m, &h, &s, &goal, &bad, None).is_err());
}

#[test]
fn bad_goals_and_a_start_that_does_not_hold_are_refused() {
    let (m, h, s) = wall();
    for (g, says) in [
        ("height=abc", "not a number"),
        ("height=inf", "finite"),
        ("holds=nope", "nope"),
        ("holds=", "names no hold"),
        ("holds=no_finger:l1", "no_finger"),
        ("holds=l5,fl_finger:l5", "names hold 'l5' twice"),
        (
            "holds=fl_finger:l5,fl_finger:l7",
            "puts fl_finger on two holds",
        ),
        ("stance=none", "none"),
        ("altitude=1", "unknown goal"),
        ("1.2", "expected"),
    ] {
        let e = Goal::parse(&m, &h, g).unwrap_err().to_string();
        assert!(e.contains(says), "{g}: {e}");
    }
    let g = Goal::parse(&m, &h, "holds=fl_finger:l5,r4").unwrap();
    assert_eq!(g.describe(&m, &h), "holds=fl_finger:l5,r4");
    assert_eq!(
        Goal::parse(&m, &h, "height=1@rr_finger")
            .unwrap()
            .describe(&m, &h),
        "height=1@rr_finger"
    );
    // At 1 N·m nothing holds: the start is refused, named.
    let weak = PlanSettings {
        program: climb::statics::ProgramSettings {
            torque_limit: Some(1.0),
            ..Default::default()
        },
        ..settings()
    };
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    let e = plan_climb(&m, &h, &s, &goal, &weak, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("does not hold with margin") && e.contains("start"),
        "{e}"
    );
    let bad = PlanSettings {
        torque_margin: 1.5,
        ..settings()
    };
    assert!(plan_climb(&m, &h, &s, &goal, &bad, None).is_err());
    for off_plane in [-0.01, f64::NAN, 1.5] {
        let bad = PlanSettings {
            off_plane,
            ..settings()
        };
        let e = plan_climb(&m, &h, &s, &goal, &bad, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("off-plane {off_plane} m")), "{e}");
    }
    // A goal limb that is not in contact.
    let lifted = Stance {
        contacts: s.contacts[..3].to_vec(),
        ..s.clone()
    };
    let who = m.end_effector_name(s.contacts[3].end_effector).to_string();
    let goal = Goal::parse(&m, &h, &format!("height=1@{who}")).unwrap();
    let e = plan_climb(&m, &h, &lifted, &goal, &settings(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a contact limb"), "{e}");
    // More holds than contact limbs.
    let goal = Goal::parse(&m, &h, "holds=l1,l2,l3,l4,l5").unwrap();
    let e = plan_climb(&m, &h, &s, &goal, &settings(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("5 holds to hold with the 4 contact limbs"),
        "{e}"
    );
}

#[test]
fn climb_plan_exits_0_with_a_plan_1_without_one_and_2_on_bad_input() {
    // The test wall, written out for the CLI.
    let (_, h, _) = wall();
    let dir = std::env::temp_dir().join(format!("climb_plan_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("wall.yaml");
    let mut text = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
    for x in h.holds() {
        text.push_str(&format!(
            "  - {{id: {}, position: [{}, {}, {}], normal: [{}, {}, {}], friction: 0.9}}\n",
            x.id, x.position.x, x.position.y, x.position.z, x.normal.x, x.normal.y, x.normal.z
        ));
    }
    text.push_str(
        "stances:\n  - name: start\n    base: [0.06, 0.0, 0.5, 1.5707963268, 0.0, 1.5707963268]\n    \
         contacts: {fl_finger: fl_start, rl_finger: rl_start, fr_finger: fr_start, rr_finger: rr_start}\n\
         environment:\n  - name: wall\n    half_space: {point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}\n",
    );
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let run = |goal: &str, extra: &[&str]| {
        let mut args = vec![
            "plan",
            "robots/lemur.urdf",
            f,
            "--stance",
            "start",
            "--goal",
            goal,
            "--json",
        ];
        args.extend_from_slice(extra);
        crate::common::climb(&args)
    };
    let svg = dir.join("plan.svg");
    let o = run("height=0.6", &["--svg", svg.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["found"], true);
    let steps = doc["steps"].as_array().unwrap();
    assert!(steps.len() >= 2);
    // Every step's margins in the document, at least the default 1 cm.
    for st in steps {
        for k in ["before", "during", "after"] {
            assert!(st["margins"][k].as_f64().unwrap() >= 0.01, "{st}");
        }
    }
    // The picture: well-formed, a dot per hold, a stance per step (its chassis dot titled
    // with the step), a limb path per step, and a ratio and a margin bar per step.
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.trim_end().ends_with("</svg>"));
    assert_eq!(pic.matches("<svg").count(), 1);
    assert_eq!(
        pic.matches("r=\"3\" fill=\"#888\"").count(),
        h.holds().len()
    );
    assert_eq!(pic.matches("r=\"2\" fill=\"#1f77b4\"").count(), steps.len());
    assert_eq!(pic.matches("stroke=\"#ff7f0e\"").count(), steps.len());
    assert_eq!(pic.matches("ratios ").count(), steps.len());
    assert_eq!(pic.matches(": margins ").count(), steps.len());
    let opens = pic.matches("<title>").count();
    assert_eq!(opens, pic.matches("</title>").count());
    assert!(doc["height_gain"].as_f64().unwrap() >= 0.1 - 1e-9);
    let nq = doc["joints"].as_array().unwrap().len();
    assert_eq!(steps[0]["limb_path"]["q"][0].as_array().unwrap().len(), nq);
    assert!(doc["stats"]["nodes_expanded"].as_u64().unwrap() >= 2);
    // Out of reach within the budget: a result, exit 1, with the furthest node.
    let o = run("height=3", &["--max-nodes", "2"]);
    assert_eq!(o.status.code(), Some(1));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["found"], false);
    assert!(doc["stopped"].as_str().unwrap().contains("2 nodes"));
    assert!(doc["furthest"]["base"].is_array());
    // Bad goals: exit 2, named.
    for (goal, says) in [
        ("holds=nope", "nope"),
        ("height=x", "not a number"),
        ("up=1", "unknown goal"),
    ] {
        let o = run(goal, &[]);
        assert_eq!(o.status.code(), Some(2), "{goal}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{goal}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The test wall's plan to 0.6 m written as a plan file in a fresh folder with the wall
/// (the plan names `wall.yaml` and the repository's Lemur), and the folder.
fn written_plan() -> (Model, HoldSet, std::path::PathBuf, climb::plan::ClimbPlan) {
    let (m, h, s) = wall();
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    let plan = plan_climb(&m, &h, &s, &goal, &settings(), Some((&geo.0, &geo.1)))
        .unwrap()
        .unwrap();
    let dir = std::env::temp_dir().join(format!(
        "climb_planfile_{}_{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
    for x in h.holds() {
        text.push_str(&format!(
            "  - {{id: {}, position: [{}, {}, {}], normal: [{}, {}, {}], friction: 0.9}}\n",
            x.id, x.position.x, x.position.y, x.position.z, x.normal.x, x.normal.y, x.normal.z
        ));
    }
    text.push_str("environment:\n  - name: wall\n    half_space: {point: [0.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0]}\n");
    std::fs::write(dir.join("wall.yaml"), text).unwrap();
    let robot = repo("robots/lemur.urdf").display().to_string();
    let yaml = climb::plan::plan_yaml(
        &m,
        &h,
        &plan,
        &robot,
        "wall.yaml",
        Some(3.0),
        &Default::default(),
    )
    .unwrap();
    std::fs::write(dir.join("plan.yaml"), yaml).unwrap();
    (m, h, dir, plan)
}

#[test]
fn a_plan_file_reads_back_as_written_and_bad_ones_are_refused_naming_the_step() {
    let (m, h, dir, plan) = written_plan();
    let pf = climb::plan::read_plan(&dir.join("plan.yaml"), &m, &h).unwrap();
    assert_eq!(pf.torque_limit, Some(3.0));
    assert_eq!(pf.plan.steps.len(), plan.steps.len());
    assert_eq!(pf.plan.start.contacts, plan.start.contacts);
    for (a, b) in pf.plan.steps.iter().zip(&plan.steps) {
        assert_eq!(a.limb_move.q, b.limb_move.q, "the joints read back exactly");
        assert_eq!(a.contacts, b.contacts);
        assert!((a.limb_move.length - b.limb_move.length).abs() < 1e-9);
        assert_eq!(a.shift.len(), b.shift.len());
    }
    // A climb scenario with a `trials:` section: by default every hold the plan uses is
    // displaced, each trial within the radius, the believed holds untouched.
    std::fs::write(
        dir.join("trials.yaml"),
        "plan: plan.yaml\nphysics_rate: 2000\ncontroller_rate: 200\n\
         trials:\n  hold_offsets: {radius: 0.01}\n",
    )
    .unwrap();
    let sc = climb::sim::Scenario::from_file(dir.join("trials.yaml")).unwrap();
    let (radius, ids) = sc.trials.hold_offsets.clone().unwrap();
    assert_eq!(radius, 0.01);
    let mut used: Vec<_> = plan
        .start
        .contacts
        .iter()
        .map(|c| h.get(c.hold).id.clone())
        .chain(plan.steps.iter().map(|s| h.get(s.limb_move.to).id.clone()))
        .collect();
    used.sort();
    used.dedup();
    let mut got = ids.clone();
    got.sort();
    assert_eq!(got, used);
    let trial = sc.trial(3, 0).unwrap();
    for id in &used {
        let k = sc.holds.hold(id).unwrap();
        let off = trial.true_holds.get(k).position - sc.holds.get(k).position;
        assert!(
            off.norm() <= 0.01 + 1e-12 && off.norm() > 0.0,
            "{id}: {off:?}"
        );
    }
    // Its durations: the swing at 5 cm/s, at least 0.5 s.
    for (d, s) in pf.durations.iter().zip(&plan.steps) {
        assert!((d.1 - (s.limb_move.length / 0.05).max(0.5)).abs() < 1e-9);
    }
    // Broken copies: each refused, the message naming what is wrong.
    let text = std::fs::read_to_string(dir.join("plan.yaml")).unwrap();
    let first_to = format!("to: \"{}\"", h.get(plan.steps[0].limb_move.to).id);
    let cases: Vec<(String, &str)> = vec![
        (text.replacen("limb: \"", "limb: \"no_", 1), "steps[0].limb"),
        (
            text.replacen(&first_to, "to: \"nowhere\"", 1),
            "steps[0].to",
        ),
        (text.replacen("joints: [\"", "joints: [\"x", 1), "joints"),
        (
            text.replacen("duration: ", "duration: -", 1),
            "steps[0].shift.duration",
        ),
        (text.replacen("  q: [", "  q: [1e9, ", 1), "start.q"),
        (
            text.replacen("ratios: [", "ratios: [.nan, ", 1),
            "steps[0].ratios",
        ),
    ];
    for (broken, says) in cases {
        std::fs::write(dir.join("bad.yaml"), &broken).unwrap();
        let e = climb::plan::read_plan(&dir.join("bad.yaml"), &m, &h)
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{says}: {e}");
    }
    // The plan on other holds (the wall moved 5 cm): its stances are off them.
    let moved = std::fs::read_to_string(dir.join("wall.yaml"))
        .unwrap()
        .replace("position: [0, ", "position: [0.05, ");
    let h2 = HoldSet::from_yaml(&moved, &dir.join("wall.yaml")).unwrap();
    let e = climb::plan::read_plan(&dir.join("plan.yaml"), &m, &h2)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not for these holds"), "{e}");
    // The CLI: `climb sim` of the plan draws the climb: every hold, every step's chassis.
    let svg = dir.join("climb.svg");
    let o = crate::common::climb(&[
        "sim",
        dir.join("plan.yaml").to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let drawn = std::fs::read_to_string(&svg).unwrap();
    assert!(drawn.starts_with("<svg") && drawn.trim_end().ends_with("</svg>"));
    assert_eq!(
        drawn.matches("r=\"3\" fill=\"#888\"").count(),
        h.holds().len()
    );
    assert_eq!(drawn.matches("<title>step ").count(), 3 * plan.steps.len());
    assert!(drawn.contains(&format!("{} steps", plan.steps.len())));
    // `climb sim` of a broken plan is exit 2.
    std::fs::write(
        dir.join("bad.yaml"),
        text.replacen("limb: \"", "limb: \"no_", 1),
    )
    .unwrap();
    let o = crate::common::climb(&["sim", dir.join("bad.yaml").to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A climb scenario's CFC, kept to ask it how far behind it ran and where it stopped.
fn climb_controller(sc: &climb::sim::Scenario) -> climb::control::ClimbController<'_> {
    let c = sc.climb.as_ref().unwrap();
    let settings = climb::statics::ProgramSettings {
        torque_limit: sc.torque_limit,
        ..Default::default()
    };
    climb::control::ClimbController::new(
        &sc.model,
        &sc.holds,
        &c.plan,
        &c.windows,
        sc.cfc.clone(),
        &settings,
        &c.timing,
    )
    .unwrap()
}

#[test]
fn a_climb_waits_for_a_step_that_feels_beside_a_displaced_hold_and_completes_behind_schedule() {
    // The first step's hold 2.5 cm from where the plan has it, across its surface (beyond its
    // 2 cm size): the limb comes down on nothing, searches, and retries beside it until it
    // finds it; the climb waits for it (its later steps that much behind their schedule) and
    // completes. Without force sensing the step cannot tell the hold from none, misses it, and
    // the climb stops there, the robot held on its other limbs.
    let (_, h, dir, plan) = written_plan();
    let to = h.get(plan.steps[0].limb_move.to);
    let aside = to
        .normal
        .cross(&Vec3::x())
        .try_normalize(1e-9)
        .unwrap_or(Vec3::y())
        * 0.025;
    std::fs::write(
        dir.join("aside.yaml"),
        format!(
            "plan: plan.yaml\nphysics_rate: 2000\ncontroller_rate: 200\ntorque_limit: 3.0\n\
             disturbances:\n  hold_offsets:\n    {}: [{}, {}, {}]\n",
            to.id, aside.x, aside.y, aside.z
        ),
    )
    .unwrap();
    let sc = climb::sim::Scenario::from_file(dir.join("aside.yaml")).unwrap();
    let run = |sc: &climb::sim::Scenario| {
        let mut ctl = climb_controller(sc);
        let r = climb::sim::simulate(sc, &mut ctl, &mut climb::sim::NoObserver).unwrap();
        (r, ctl.stopped(), ctl.behind())
    };
    let last_end = sc.climb.as_ref().unwrap().windows.last().unwrap().end;
    let (r, stopped, behind) = run(&sc);
    assert!(
        r.completed && !r.fell && stopped.is_none(),
        "{stopped:?} {}",
        r.progress
    );
    // Behind by at least one retry (up, across and down again: seconds), within the slack;
    // the run ends when the climb is done.
    assert!(
        behind > 2.0 && behind < climb::control::STEP_SLACK * plan.steps.len() as f64,
        "{behind} s behind"
    );
    assert!((r.duration - (last_end + climb::control::HANG + behind)).abs() < 0.01);
    // Its ticks carry the schedule's clock (what a step's window, and the picture's per-step
    // bars, are measured in): behind the time by that much at the end.
    let last = r.ticks.last().unwrap();
    assert!((last.time - last.schedule - behind).abs() < 0.01);
    // The ticks allocate nothing through the retries and the wait (after a first tick).
    {
        let mut ctl = climb_controller(&sc);
        let mut sim = climb::sim::Simulation::new(&sc).unwrap();
        sim.run(&mut ctl, &mut climb::sim::NoObserver, 0.01);
        let (n, end) = crate::common::alloc::allocations(|| {
            sim.run(&mut ctl, &mut climb::sim::NoObserver, f64::INFINITY)
        });
        assert_eq!(n, 0, "the waiting climb's ticks allocated {n} times");
        assert!((ctl.behind() - behind).abs() < 1e-9 && !end.fell);
    }
    let blind = climb::sim::Scenario {
        force_sensors: false,
        ..sc.clone()
    };
    let (b, stopped, _) = run(&blind);
    assert!(!b.completed && !b.fell, "{}", b.progress);
    assert_eq!(stopped, Some(0), "blind, it stops at the first step");
    // And the run says where and why: the first step's limb gave its hold up, its contact
    // point within the search's depth of where the hold is believed (it came down there and
    // felt nothing); in the JSON and the text report too. Sensing, it found it: none.
    assert!(r.missed.is_none(), "{:?}", r.missed);
    let m = b.missed.as_ref().expect("the stop reported");
    let limb = plan.steps[0].limb_move.end_effector;
    assert_eq!(
        (m.step, m.limb.as_str(), m.hold.as_str(), m.given_up),
        (0, sc.model.end_effector_name(limb), to.id.as_str(), true)
    );
    let d = m.distance.expect("measured");
    let timing = &sc.climb.as_ref().unwrap().timing;
    assert!(d < timing.search + 2e-3, "{d} m from the believed hold");
    assert!(m.time > 0.0 && m.time <= b.duration, "{m:?}");
    let json = climb::report::sim_json(std::slice::from_ref(&b));
    assert_eq!(json["missed"]["hold"], to.id.as_str());
    assert_eq!(json["missed"]["step"], 0);
    assert!(climb::report::sim_json(std::slice::from_ref(&r))["missed"].is_null());
    let text = climb::report::sim_text(&blind, std::slice::from_ref(&b));
    assert!(
        text.contains(&format!(
            "the climb stopped at step 0 (from 0; {} to {}",
            m.limb, m.hold
        )),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cfc_runs_a_planned_climb_in_the_simulator_touching_each_new_hold_without_a_fall() {
    // The plan file run directly as a scenario: every step's limb lets go of its old hold
    // and touches its new one in the simulator, the chassis follows the plan, nothing falls,
    // and the ticks allocate nothing.
    let (_, _, dir, plan) = written_plan();
    let sc = climb::sim::Scenario::from_file(dir.join("plan.yaml")).unwrap();
    let climb_ = sc.climb.clone().unwrap();
    assert_eq!(climb_.windows.len(), plan.steps.len());
    // Simulated to its schedule's end, a second on, and the slack its retries may take.
    let last_end = climb_.windows.last().unwrap().end;
    let (hang, slack) = (
        climb::control::HANG,
        climb::control::STEP_SLACK * plan.steps.len() as f64,
    );
    assert!((sc.duration - (last_end + hang + slack)).abs() < 1e-9);
    assert_eq!(sc.torque_limit, Some(3.0));
    let contacts = sc.sim_contacts();
    let mut ctl = climb::sim::controller(&sc, climb::sim::ControllerKind::Cfc).unwrap();
    let mut sim = climb::sim::Simulation::new(&sc).unwrap();
    struct Events(Vec<(f64, climb::sim::Event)>);
    impl climb::sim::Observer for Events {
        fn event(&mut self, t: f64, e: &climb::sim::Event) {
            self.0.push((t, e.clone()));
        }
    }
    let mut ev = Events(Vec::new());
    // Warm up one tick, then count the allocations of the rest.
    sim.run(ctl.as_mut(), &mut ev, 0.01);
    // Counting slips and contact changes as they happen (no allocation).
    #[derive(Default)]
    struct Count {
        slips: usize,
        touches: usize,
        releases: usize,
        adapted: usize,
    }
    impl climb::sim::Observer for Count {
        fn tick(&mut self, t: &climb::sim::TickView<'_, '_>) {
            self.adapted += usize::from(t.command.adapted.is_some());
        }
        fn event(&mut self, _: f64, e: &climb::sim::Event) {
            match e {
                climb::sim::Event::Slip { .. } => self.slips += 1,
                climb::sim::Event::Touch { .. } => self.touches += 1,
                climb::sim::Event::Release { .. } => self.releases += 1,
            }
        }
    }
    let mut count = Count::default();
    let (n, end) =
        crate::common::alloc::allocations(|| sim.run(ctl.as_mut(), &mut count, sc.duration));
    assert!(!end.fell && end.stopped.is_none(), "{end:?}");
    assert_eq!(n, 0, "the climb's ticks allocated {n} times");
    // The holds where the plan has them: every step on the plan's pose.
    assert_eq!(count.adapted, 0);
    // Done on schedule (no hold missed, no retry): the run ends when the climb has hung on its
    // last stance for a second, not at the slack's end.
    assert!(
        end.time >= last_end + hang - 1e-9 && end.time <= last_end + hang + 0.5,
        "ended at {} s, the schedule at {} s",
        end.time,
        last_end + hang
    );
    // No slip: every limb let go of its hold and set down on the next one without sliding
    // (broken away at once; landed pressed on along the normal). Each step one release and
    // one touch: no chatter.
    assert_eq!(count.slips, 0, "{} slip records", count.slips);
    assert_eq!(count.touches, plan.steps.len(), "{} touches", count.touches);
    assert_eq!(
        count.releases,
        plan.steps.len(),
        "{} releases",
        count.releases
    );
    let _ = ev;
    // Every step's limb is on its new hold at the end, each sticking and loaded.
    let phys = &sim.physics;
    for s in &plan.steps {
        let last = plan
            .steps
            .iter()
            .rev()
            .find(|x| x.limb_move.end_effector == s.limb_move.end_effector)
            .unwrap();
        let i = contacts
            .iter()
            .position(|c| *c == (last.limb_move.end_effector, last.limb_move.to))
            .unwrap();
        assert_eq!(
            phys.contacts[i].mode,
            climb::sim::ContactMode::Stick,
            "{:?}",
            contacts[i]
        );
        assert!(phys.contacts[i].force.dot(&phys.contacts[i].hold.normal) > 0.5);
    }
    let end_base = plan.steps.last().unwrap().base.translation.vector;
    let off = (phys.base.translation.vector - end_base).norm();
    assert!(
        off < 0.01,
        "the chassis ends {off} m from the plan's last pose"
    );
    // Without force sensors (touch by position, no search) the same climb completes too,
    // without a slip.
    let blind = climb::sim::Scenario {
        force_sensors: false,
        ..sc.clone()
    };
    let mut ctl = climb::sim::controller(&blind, climb::sim::ControllerKind::Cfc).unwrap();
    let mut count = Count::default();
    let r = climb::sim::simulate(&blind, ctl.as_mut(), &mut count).unwrap();
    assert!(r.completed && !r.fell, "{:?} {}", r.stopped, r.progress);
    assert_eq!(
        count.slips, 0,
        "{} slip records without force sensing",
        count.slips
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_approach_comes_straight_down_its_holds_normal_for_its_descent_and_off_the_wall_above() {
    // The bundled plan's first step, its limb moved again from the stance before it: a jug on
    // a wall (its normal up, along the wall). The approach's last `descent` runs straight down
    // the normal (a hold up to that much higher than believed is met from above); above it
    // the path turns off the wall (its top on the wall, the finger would graze it).
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let h = HoldSet::from_file(repo("holds/lemur_climb_wall.yaml")).unwrap();
    let pf = climb::plan::read_plan(&repo("scenarios/lemur_climb.plan.yaml"), &m, &h).unwrap();
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let step = &pf.plan.steps[0];
    let before = Stance::at("before", &step.contacts, &step.base, &step.limb_move.q[0]);
    let set = climb::plan::LimbMoveSettings {
        lift: 0.02,
        descent: 0.015,
        ..Default::default()
    };
    let moved = |set: &climb::plan::LimbMoveSettings| {
        let limb = step.limb_move.end_effector;
        let to = step.limb_move.to;
        climb::plan::limb_move(&m, &h, &before, limb, to, set, Some((&geo.0, &geo.1)))
            .unwrap()
            .unwrap_or_else(|b| panic!("blocked: {b}"))
    };
    let mv = moved(&set);
    let hold = h.get(step.limb_move.to);
    assert!(
        hold.normal.dot(&Vec3::z()) > 0.99,
        "a jug: {:?}",
        hold.normal
    );
    let end = *mv.points.last().unwrap();
    assert!((end - hold.position).norm() < 1e-9);
    let mut straight = 0.0f64;
    let mut above = None;
    for p in mv.points.iter().rev() {
        let d = p - hold.position;
        let up = d.dot(&hold.normal);
        let off = (d - hold.normal * up).norm();
        if up <= set.descent + 1e-6 {
            // On the line (to the inverse kinematics' 1e-4 m).
            assert!(off < 2e-4, "{off} m off the normal at {up} m up");
            straight = straight.max(up);
        } else {
            above = Some((up, d.x));
            break;
        }
    }
    assert!(
        (straight - set.descent).abs() < 2e-3,
        "straight for {straight} m"
    );
    // The first sample above the line has left the wall (x = 0), out toward the robot.
    let (up, out) = above.expect("a path above the line");
    assert!(
        out > 1e-3 && up > set.descent,
        "{out} m off the wall at {up} m up"
    );
    // With the descent as long as the lift, the line's top is on the wall: the transfer
    // there would graze it, and the move falls back to the turned approach (5 mm straight).
    let full = climb::plan::LimbMoveSettings {
        descent: set.lift,
        ..set.clone()
    };
    let fell_back = moved(&full);
    let straight_run = |points: &[Vec3]| {
        let mut run = 0.0f64;
        for p in points.iter().rev() {
            let d = p - hold.position;
            let up = d.dot(&hold.normal);
            if (d - hold.normal * up).norm() > 2e-4 {
                break;
            }
            run = run.max(up);
        }
        run
    };
    assert!((straight_run(&mv.points) - set.descent).abs() < 1e-9);
    let fallback = straight_run(&fell_back.points);
    assert!(
        (fallback - climb::plan::BREAK_AWAY).abs() < 1e-9,
        "straight for {fallback} m"
    );
}

#[test]
fn a_steps_retries_beside_a_hold_on_a_wall_never_go_into_the_wall() {
    // The bundled plan's first step, onto a jug on the wall (x = 0, solid behind): in its
    // environment its four retries are off the wall, to either side and into it, and the one
    // into the wall (its line inside it) is dropped.
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let h = HoldSet::from_file(repo("holds/lemur_climb_wall.yaml")).unwrap();
    let pf = climb::plan::read_plan(&repo("scenarios/lemur_climb.plan.yaml"), &m, &h).unwrap();
    let step = &pf.plan.steps[0];
    let still = climb::control::Trajectory::Waypoints {
        start: step.base,
        points: vec![(0.0, [0.0; 6])],
    };
    let make = || {
        climb::control::StepController::new(
            &m,
            &h,
            &step.contacts,
            step.limb_move.clone(),
            still.clone(),
            Default::default(),
            &climb::statics::ProgramSettings {
                torque_limit: Some(3.0),
                ..Default::default()
            },
            Default::default(),
            0.0,
        )
        .unwrap()
    };
    let env = climb::collision::Environment::from_holds(&h).unwrap();
    let (all, walled) = (make(), make().with_environment(&env));
    // Each retry: up, across (1 or 2 cm) and down; the last one, from the far side back
    // across 2 cm and down, is gone.
    let (t4, t3) = (all.retries_time(), walled.retries_time());
    assert!(
        t3 < t4 && t3 > 0.6 * t4,
        "{t3} s of retries, {t4} s without the wall"
    );
    let timing = climb::control::StepTiming::default();
    let leg = |len: f64, v: f64| (len / v).max(climb::control::SEARCH_RAMP);
    let search_speed =
        timing.search / (timing.reach - timing.load - 0.5 * climb::control::SEARCH_RAMP);
    // The dropped retry: from -e2 to -e1 is √2 cm across, then up and down the line.
    let top = timing.search.max(0.015);
    let dropped = leg(top + timing.search, climb::control::RETRY_SPEED)
        + leg(
            std::f64::consts::SQRT_2 * climb::control::RETRY_OFFSET,
            climb::control::RETRY_SPEED,
        )
        + leg(top + timing.search, search_speed);
    assert!(
        (t4 - t3 - dropped).abs() < 1e-9,
        "{} s dropped, {dropped} s expected",
        t4 - t3
    );
}

#[test]
fn monte_carlo_never_displaces_a_hold_into_its_wall() {
    // The bundled climb's trials displace every hold its plan uses up to 2 cm in a random
    // direction; the holds are on the wall (x = 0, solid behind), and a draw into it is
    // mirrored out: every true hold is off the wall, and the draws still reach 2 cm.
    let sc = climb::sim::Scenario::from_file(repo("scenarios/lemur_climb.yaml")).unwrap();
    let mut largest = 0.0f64;
    let mut drawn = 0;
    for i in 0..20 {
        let tr = sc.trial(7, i).unwrap();
        for (id, off) in &tr.disturbances.hold_offsets {
            let at = sc.holds.get(sc.holds.hold(id).unwrap()).position + off;
            assert!(at.x >= -1e-12, "trial {i}: {id} at {at:?}, in the wall");
            assert!(off.norm() <= 0.02 + 1e-12);
            largest = largest.max(off.x);
            drawn += 1;
        }
    }
    assert!(
        drawn >= 20 * 30 && largest > 0.015,
        "{drawn} draws, out to {largest} m"
    );
}

/// Go1 (example-robot-data, fetched by the test command) and a 30° ladder made here: rungs
/// every 0.19 m along it, a foot hold either side of the middle (±0.13 m) on each, μ 0.8,
/// the hind feet on the lowest rung and the front ones two rungs up. `None` (saying so)
/// without the fetched robots.
fn go1_ladder() -> Option<(Model, HoldSet, Stance, std::path::PathBuf)> {
    let (m, h, urdf) = ladder("go1_description/urdf/go1.urdf", QUADRUPED_FEET)?;
    let s = ladder_start(&m, &h);
    Some((m, h, s, urdf))
}

/// The ladder's stance `start`, its base as written.
fn ladder_start(m: &Model, h: &HoldSet) -> Stance {
    Stance::from_spec(m, h, h.stance("start").unwrap(), &Default::default()).unwrap()
}

/// The feet of Unitree's quadrupeds in example-robot-data: front left, front right, rear
/// left, rear right.
const QUADRUPED_FEET: [&str; 4] = ["FL_foot", "FR_foot", "RL_foot", "RR_foot"];

/// [`go1_ladder`]'s ladder, with its stance `start` for another robot of example-robot-data
/// (`robot`: its URDF's path under `robots/`; `feet`: front left, front right, rear left,
/// rear right), and the URDF's path.
fn ladder(robot: &str, feet: [&str; 4]) -> Option<(Model, HoldSet, std::path::PathBuf)> {
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/example-robot-data/6.0.0/robots")
        .join(robot);
    if !urdf.is_file() {
        eprintln!(
            "{} not found: run scripts/fetch-example-robot-data (the README's test command, \
             scripts/test, does)",
            urdf.display()
        );
        return None;
    }
    let th = 30f64.to_radians();
    let (along, up) = (
        Vec3::new(th.cos(), 0.0, th.sin()),
        Vec3::new(-th.sin(), 0.0, th.cos()),
    );
    let mut text = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
    for k in 0..8 {
        for (side, y) in [("l", 0.13), ("r", -0.13)] {
            let p = along * (0.19 * k as f64) + Vec3::new(0.0, y, 0.0);
            text.push_str(&format!(
                "  - {{id: {side}{k}, position: [{}, {}, {}], normal: [0, 0, 1], friction: 0.8}}\n",
                p.x, p.y, p.z
            ));
        }
    }
    let b = along * 0.19 + up * 0.27;
    text.push_str(&format!(
        "stances:\n  - name: start\n    base: [{}, 0.0, {}, 0.0, {}, 0.0]\n    contacts: \
         {{{}: l2, {}: r2, {}: l0, {}: r0}}\n",
        b.x, b.z, -th, feet[0], feet[1], feet[2], feet[3]
    ));
    let m = Model::from_urdf_file(&urdf).unwrap();
    let h = HoldSet::from_yaml(&text, &repo("holds/test_ladder.yaml")).unwrap();
    Some((m, h, urdf))
}

#[test]
fn another_quadruped_climbs_the_ladder_where_no_forces_hold_its_first_chassis_poses() {
    // A1 (example-robot-data) on Go1's ladder, its own limits. To lift a hind foot the
    // chassis must go sideways and up over the other three; at the poses the placement tries first no forces
    // hold that stance at all, its centre of mass outside their support. Graded by how far
    // outside, the chassis search finds where they do; graded flat (as it was), it had no
    // direction there, and the search tried every step it reached and ended 0.20 m up.
    let Some((m, h, _)) = ladder("a1_description/urdf/a1.urdf", QUADRUPED_FEET) else {
        return;
    };
    let s = ladder_start(&m, &h);
    let geo = climb::collision::geometry(&m, &h, &Default::default())
        .unwrap()
        .unwrap();
    let goal = Goal::parse(&m, &h, &format!("height={}", s.base.translation.z + 0.3)).unwrap();
    let set = PlanSettings::default();
    let plan = plan_climb(&m, &h, &s, &goal, &set, Some((&geo.0, &geo.1)))
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?} {:?}", n.stopped, n.furthest, n.blocked));
    assert!(plan.steps.len() >= 8, "{} steps", plan.steps.len());
    for foot in ["FL_foot", "FR_foot", "RL_foot", "RR_foot"] {
        let e = m.end_effector(foot).unwrap();
        let lifts = plan
            .steps
            .iter()
            .filter(|st| st.limb_move.end_effector == e)
            .count();
        assert!(lifts >= 2, "{foot} moved {lifts} times");
    }
    // Each foot on its own side of the ladder: a limb keeps its side of its holds' centroid
    // (without that rule a hind foot went over to the other side's rungs, and back).
    for (k, st) in plan.steps.iter().enumerate() {
        let to = &h.get(st.limb_move.to).id;
        let left = m.end_effector_name(st.limb_move.end_effector).contains('L');
        assert_eq!(to.starts_with('l'), left, "step {k} to {to}");
    }
    reverify(&m, &h, &s, &plan, &set, &geo);
}

#[test]
fn base_auto_places_quadrupeds_on_the_ladder_and_climb_plan_starts_there() {
    // `--base auto` for A1 and ANYmal C on the ladder's four lowest holds, from the holds
    // alone. A1's knees cannot straighten (limits -2.697 to -0.916), so its legs fitted at
    // 0 reached no hold at any stand-off (it ended 1.5 cm short); ANYmal's best pose had its
    // centre of mass behind the hind feet, every candidate graded the same when no forces
    // held it. Now the legs are fitted at the limit nearest 0 and such a candidate is graded
    // by the pull its holds would need: both found poses hold, collision-free, the chassis
    // on the free side of the ladder.
    let up = Vec3::new(-30f64.to_radians().sin(), 0.0, 30f64.to_radians().cos());
    for (robot, feet) in [
        ("a1_description/urdf/a1.urdf", QUADRUPED_FEET),
        (
            "anymal_c_simple_description/urdf/anymal.urdf",
            ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"],
        ),
    ] {
        let Some((m, h, _)) = ladder(robot, feet) else {
            return;
        };
        let spec = climb::holds::StanceSpec {
            base: None,
            ..h.stance("start").unwrap().clone()
        };
        let geo = climb::collision::geometry(&m, &h, &Default::default())
            .unwrap()
            .unwrap();
        let found = climb::check::find_base(
            &m,
            &h,
            &spec,
            &CheckSettings::default(),
            Some((&geo.0, &geo.1)),
        )
        .unwrap();
        assert!(
            found.report.feasible(),
            "{robot}: {:?}",
            found.report.verdict
        );
        assert!(found.report.collisions.is_empty(), "{robot}");
        assert!(found.score < 1.0, "{robot}: {}", found.score);
        assert!(found.stance.residuals.iter().all(|r| *r < 1e-4), "{robot}");
        let above = up.dot(&found.stance.base.translation.vector);
        assert!(above > 0.1, "{robot}: the chassis {above} m off the ladder");
    }
    // The CLI's plan starts from the searched pose (it refused `--base auto` before).
    if ladder("a1_description/urdf/a1.urdf", QUADRUPED_FEET).is_none() {
        return;
    }
    let urdf = repo("target/example-robot-data/6.0.0/robots/a1_description/urdf/a1.urdf");
    let o = crate::common::climb(&[
        "plan",
        urdf.to_str().unwrap(),
        "holds/go1_ladder.yaml",
        "--contacts",
        "FL_foot=l02,FR_foot=r02,RL_foot=l00,RR_foot=r00",
        "--base",
        "auto",
        "--goal",
        "holds=FL_foot:l04",
        "--json",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("--base auto: base ["), "{err}");
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["found"], true);
    assert!(!doc["steps"].as_array().unwrap().is_empty());
}

#[test]
fn a_quadruped_climbs_a_ladder_its_centre_of_mass_kept_inside_every_support_region() {
    // A second robot, not Lemur, planned with its own limits and feet (spheres, touching
    // where they meet the rungs): every stance of the plan keeps its centre of mass at least
    // the support margin inside its friction-only support region (checked again here by
    // `support_regions`, friction scaled as the planner scales it), and CFC climbs it in the
    // simulator without a slip while joint-angle control of the same plan falls.
    let Some((m, h, s, urdf)) = go1_ladder() else {
        return;
    };
    let geo = climb::collision::geometry(&m, &h, &Default::default()).unwrap();
    let goal = Goal::parse(&m, &h, &format!("height={}", s.base.translation.z + 0.2)).unwrap();
    let settings = PlanSettings::default();
    assert_eq!(settings.support_margin, 0.01);
    let geometry = geo.as_ref().map(|(c, e)| (c, e));
    let plan = plan_climb(&m, &h, &s, &goal, &settings, geometry)
        .unwrap()
        .unwrap();
    assert!(plan.steps.len() >= 5, "{} steps", plan.steps.len());
    // The margins again, independently of the planner's cached programs: the stance during
    // each step (its supporting feet, the lifted one where it left its hold) and after it.
    let scaled = {
        let mut t = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
        for x in h.holds() {
            t.push_str(&format!(
                "  - {{id: {}, position: [{}, {}, {}], normal: [0, 0, 1], friction: {}}}\n",
                x.id,
                x.position.x,
                x.position.y,
                x.position.z,
                0.8 * settings.friction_scale
            ));
        }
        HoldSet::from_yaml(&t, &repo("holds/test_ladder.yaml")).unwrap()
    };
    let margin = |contacts: &[climb::contact::Contact], q: &[f64], base: &climb::Iso3| {
        let st = Stance::at("step", contacts, base, q);
        climb::region::support_regions(
            &m,
            &scaled,
            &st,
            &CheckSettings::default(),
            &Default::default(),
        )
        .unwrap()
        .friction_only
        .margin
    };
    for (k, step) in plan.steps.iter().enumerate() {
        let pm = step.margins.expect("margins checked");
        let during = margin(&step.supporting(), &step.limb_move.q[1], &step.base);
        let after = margin(
            &step.contacts_after(),
            step.limb_move.q.last().unwrap(),
            &step.base,
        );
        for (what, m_ind, m_plan) in [("during", during, pm[1]), ("after", after, pm[2])] {
            assert!(
                m_ind >= 0.0099,
                "step {k} {what}: the centre of mass {m_ind} m inside its support region"
            );
            // The planner's polygon is refined less (1 % of the area): a lower bound.
            assert!(
                m_plan <= m_ind + 1e-6 && m_plan >= 0.8 * m_ind,
                "step {k} {what}: {m_plan} against {m_ind}"
            );
        }
    }
    // Unchecked, the same search lifts a foot with the centre of mass nearer the edge of
    // the other three's support than the margin (before each limb kept its side, 5 mm or
    // less; in the simulator that foot then let go: a slip).
    let unchecked = PlanSettings {
        support_margin: 0.0,
        ..PlanSettings::default()
    };
    let loose = plan_climb(&m, &h, &s, &goal, &unchecked, geometry)
        .unwrap()
        .unwrap();
    assert!(loose.steps.iter().all(|st| st.margins.is_none()));
    let least = loose
        .steps
        .iter()
        .map(|st| margin(&st.supporting(), &st.limb_move.q[1], &st.base))
        .fold(f64::INFINITY, f64::min);
    assert!(
        least < settings.support_margin - 1e-3,
        "the unchecked plan's least margin {least}"
    );
    // Run by CFC (the robot's own torque limits) and by joint-angle control of the plan.
    let dir = std::env::temp_dir().join(format!("climb_go1_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("gravity: [0.0, 0.0, -9.81]\nholds:\n");
    for x in h.holds() {
        text.push_str(&format!(
            "  - {{id: {}, position: [{}, {}, {}], normal: [0, 0, 1], friction: 0.8}}\n",
            x.id, x.position.x, x.position.y, x.position.z
        ));
    }
    std::fs::write(dir.join("ladder.yaml"), text).unwrap();
    let yaml = climb::plan::plan_yaml(
        &m,
        &h,
        &plan,
        &urdf.display().to_string(),
        "ladder.yaml",
        None,
        &Default::default(),
    )
    .unwrap();
    std::fs::write(dir.join("plan.yaml"), yaml).unwrap();
    std::fs::write(
        dir.join("go1_ladder.yaml"),
        "description: Go1 up a ladder\nplan: plan.yaml\nphysics_rate: 2000\ncontroller_rate: 200\n\
         cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}\n\
         joint: {kp: 150, kd: 3}\n",
    )
    .unwrap();
    let sc = climb::sim::Scenario::from_file(dir.join("go1_ladder.yaml")).unwrap();
    // Slips, touches, and touches within 20 ms of the same contact letting go (a foot that
    // chatters on its rung: CFC's linear program can jump between optimal vertices, one of
    // which leaves a supporting foot with no load for a tick).
    #[derive(Default)]
    struct Count {
        slips: usize,
        touches: usize,
        chatter: usize,
        released: Vec<(usize, f64)>,
    }
    impl climb::sim::Observer for Count {
        fn event(&mut self, t: f64, e: &climb::sim::Event) {
            match e {
                climb::sim::Event::Slip { .. } => self.slips += 1,
                climb::sim::Event::Touch { contact } => {
                    self.touches += 1;
                    if self
                        .released
                        .iter()
                        .any(|&(c, r)| c == *contact && t - r < 0.02)
                    {
                        self.chatter += 1;
                    }
                }
                climb::sim::Event::Release { contact } => self.released.push((*contact, t)),
            }
        }
    }
    let mut count = Count::default();
    let mut ctl = climb::sim::controller(&sc, climb::sim::ControllerKind::Cfc).unwrap();
    let r = climb::sim::simulate(&sc, ctl.as_mut(), &mut count).unwrap();
    assert!(r.completed && !r.fell, "{:?} {}", r.stopped, r.progress);
    assert_eq!(count.slips, 0, "{} slip records", count.slips);
    assert_eq!(count.touches - count.chatter, plan.steps.len());
    assert!(count.chatter <= 1, "{} chattering touches", count.chatter);
    assert!(r.max_tracking_error < 0.01, "{}", r.max_tracking_error);
    let mut ctl = climb::sim::controller(&sc, climb::sim::ControllerKind::Joint).unwrap();
    let j = climb::sim::simulate(&sc, ctl.as_mut(), &mut Count::default()).unwrap();
    assert!(
        !j.completed && j.fell,
        "joint control: {:?} {}",
        j.stopped,
        j.progress
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_wall_stops_the_fingers_and_a_run_records_any_that_went_inside_it() {
    // With the wall solid (the default) joint-angle control of the bundled climb still falls
    // at once, but its fingers are stopped at the wall (a landing's Baumgarte stop lets them
    // in a few millimetres at most) and CFC's first steps do not go in at all. With
    // `solid_obstacles: false` the wall lets them through, and the run says how far: a
    // centimetre and more.
    let sc = climb::sim::Scenario::from_file(repo("scenarios/lemur_climb.yaml")).unwrap();
    assert!(sc.solid_obstacles);
    // (And the joints' stops on, as by default.)
    assert!(sc.joint_limits);
    let run = |sc: &climb::sim::Scenario, kind| {
        let short = climb::sim::Scenario {
            duration: 20.0,
            ..sc.clone()
        };
        let mut ctl = climb::sim::controller(&short, kind).unwrap();
        climb::sim::simulate(&short, ctl.as_mut(), &mut climb::sim::NoObserver).unwrap()
    };
    let deepest =
        |r: &climb::sim::SimResult| r.penetrations.iter().map(|p| p.depth).fold(0.0, f64::max);
    let joint = run(&sc, climb::sim::ControllerKind::Joint);
    assert!(joint.fell);
    assert!(
        deepest(&joint) < climb::sim::OBSTACLE_CATCH,
        "{:?}",
        joint.penetrations
    );
    let cfc = run(&sc, climb::sim::ControllerKind::Cfc);
    assert!(!cfc.fell && cfc.slips.is_empty(), "{:?}", cfc.stopped);
    assert!(cfc.penetrations.is_empty(), "{:?}", cfc.penetrations);
    let through = climb::sim::Scenario {
        solid_obstacles: false,
        ..sc.clone()
    };
    let joint = run(&through, climb::sim::ControllerKind::Joint);
    assert!(joint.fell);
    assert!(deepest(&joint) > 0.005, "{:?}", joint.penetrations);
    for p in &joint.penetrations {
        assert_eq!(p.obstacle, "wall");
        assert!(p.link.ends_with("_finger") && p.depth > climb::sim::PENETRATION);
    }
}

#[test]
fn cfc_climbs_a_generated_wall_where_a_lagging_finger_once_fell_back_onto_the_hold_it_left() {
    // `scripts/generate-wall 1` (tests/fixtures/generated_wall_1.yaml), planned by `climb plan`
    // with its defaults and run as scenarios/lemur_climb.yaml runs its plan. At its 22nd step
    // the finger let go of a jug in the wall's corner with a kick, its light wrist turned
    // over, and the swing's joint PD (each joint's gain scaled by its own inertia alone) let
    // it fall back onto the jug it had left: pressed there by its swing's targets while the
    // force program counted it free, the other fingers slipped and the robot fell at 49 %
    // (measured). With the limb's PD through its own block of the mass matrix, and a limb
    // that feels its old hold early in its swing breaking away again, CFC completes it
    // (measured: 5 slip records, 4.6 mm at most off the plan, nothing in the wall).
    let dir = std::env::temp_dir().join(format!("climb_gw1_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wall = dir.join("wall.yaml");
    std::fs::copy(repo("tests/fixtures/generated_wall_1.yaml"), &wall).unwrap();
    let plan = dir.join("plan.yaml");
    let lemur = repo("robots/lemur.urdf");
    let out = crate::common::climb(&[
        "plan",
        lemur.to_str().unwrap(),
        wall.to_str().unwrap(),
        "--stance",
        "start",
        "--goal",
        "height=1.5",
        "--torque-limit",
        "3",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bundled = std::fs::read_to_string(repo("scenarios/lemur_climb.yaml")).unwrap();
    let text: String = bundled
        .lines()
        .map(|l| {
            if l.starts_with("plan:") {
                "plan: plan.yaml".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("scenario.yaml"), text).unwrap();
    let sc = climb::sim::Scenario::from_file(dir.join("scenario.yaml")).unwrap();
    assert!(sc.climb.as_ref().unwrap().windows.len() >= 30);
    let mut ctl = climb::sim::controller(&sc, climb::sim::ControllerKind::Cfc).unwrap();
    let r = climb::sim::simulate(&sc, ctl.as_mut(), &mut climb::sim::NoObserver).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        r.completed && !r.fell,
        "{:?} {:?}",
        r.stopped,
        r.slips.first()
    );
    assert!(r.slips.len() <= 10, "{} slip records", r.slips.len());
    assert!(r.max_tracking_error < 0.01, "{} m", r.max_tracking_error);
    assert!(r.penetrations.is_empty(), "{:?}", r.penetrations);
}

/// The smallest singular value of end effector `e`'s contact point's Jacobian over its own
/// joints, by central differences of forward kinematics, over the limb's length.
fn conditioning_by_differences(m: &Model, base: &climb::Iso3, q: &[f64], e: usize) -> f64 {
    let ee = climb::model::EndEffectorId(e as u32);
    let chain = m.chain_coordinates(m.end_effectors()[e].body);
    let cols: Vec<usize> = (0..m.nq()).filter(|&j| chain[j]).collect();
    let point = |q: &[f64]| {
        let mut d = Data::new(m);
        climb::forward_kinematics(m, &mut d, base, q).unwrap();
        climb::kinematics::contact_positions(m, &mut d);
        d.contact_positions[e]
    };
    let h = 1e-6;
    let a = nalgebra::DMatrix::from_fn(3, cols.len(), |r, k| {
        let (mut up, mut down) = (q.to_vec(), q.to_vec());
        up[cols[k]] += h;
        down[cols[k]] -= h;
        (point(&up)[r] - point(&down)[r]) / (2.0 * h)
    });
    let s = a.singular_values();
    s.iter().copied().fold(f64::INFINITY, f64::min) / climb::plan::limb_length(m, ee)
}

#[test]
fn a_limbs_conditioning_is_its_jacobians_smallest_singular_value_over_its_length() {
    let (m, h, s) = wall();
    let mut q = s.q.clone();
    let mut d = Data::new(&m);
    for stretch in [false, true] {
        if stretch {
            // fl's elbow straight: the limb at full stretch, singular.
            let elbow = (0..m.nq())
                .find(|&i| m.coordinate_name(i) == "fl_elbow")
                .unwrap();
            q[elbow] = 0.0;
        }
        climb::kinematics::update_kinematics(&m, &mut d, &s.base, &q, &h.gravity).unwrap();
        for e in 0..m.end_effectors().len() {
            let ee = climb::model::EndEffectorId(e as u32);
            let got = climb::plan::limb_conditioning(&m, &d, ee);
            let want = conditioning_by_differences(&m, &s.base, &q, e);
            assert!((got - want).abs() < 1e-6, "{e}: {got} against {want}");
            if stretch && e == 0 {
                assert!(got < 1e-6, "a straight limb: {got}");
            } else {
                assert!(got > 0.03, "{e} at the start: {got}");
            }
        }
    }
}

#[test]
fn a_singularity_margin_keeps_every_limb_that_holds_off_full_stretch() {
    let (m, h, s) = wall();
    let goal = Goal::parse(&m, &h, "height=0.6").unwrap();
    // The worst conditioning of any stance of a plan: every shift sample (all its contacts)
    // and every sample of every limb move (the supporting contacts).
    let worst = |plan: &climb::plan::ClimbPlan| {
        let mut d = Data::new(&m);
        let mut worst = f64::INFINITY;
        for st in &plan.steps {
            let supporting = st.supporting();
            let stances = st
                .shift
                .iter()
                .map(|x| (&x.base, &x.q, &st.contacts))
                .chain(st.limb_move.q.iter().map(|q| (&st.base, q, &supporting)));
            for (base, q, contacts) in stances {
                climb::kinematics::update_kinematics(&m, &mut d, base, q, &h.gravity).unwrap();
                for c in contacts.iter() {
                    worst = worst.min(climb::plan::limb_conditioning(&m, &d, c.end_effector));
                }
            }
        }
        worst
    };
    let plain = plan_climb(&m, &h, &s, &goal, &settings(), None)
        .unwrap()
        .unwrap();
    let margin = 0.05;
    let plain_worst = worst(&plain);
    assert!(plain_worst < margin, "{plain_worst}");
    let set = PlanSettings {
        singularity_margin: margin,
        ..settings()
    };
    let plan = plan_climb(&m, &h, &s, &goal, &set, None)
        .unwrap()
        .unwrap_or_else(|n| panic!("no plan: {} {:?}", n.stopped, n.blocked));
    let kept = worst(&plan);
    assert!(kept >= margin - 1e-9, "{kept}");
    let bad = PlanSettings {
        singularity_margin: -0.1,
        ..settings()
    };
    assert!(plan_climb(&m, &h, &s, &goal, &bad, None).is_err());
    // A start short of the margin is refused, naming the limb, not a torque ratio.
    let strict = PlanSettings {
        singularity_margin: 0.9,
        ..settings()
    };
    let e = plan_climb(&m, &h, &s, &goal, &strict, None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("from a singularity, at least 0.9") && !e.contains("torque ratio"),
        "{e}"
    );
}

#[test]
fn cfc_adapts_a_steps_chassis_to_a_hold_found_lower_where_the_stance_check_holds_it() {
    // The written climb's third step lifts fr_finger off fr_start, which is 2 cm lower than
    // the plan believes: at the plan's pose the limb does not reach it (the plan's own
    // supporting stance is not the robot's). Before the step's shift CFC measures where its
    // limbs are, finds the plan's pose past ADAPT_ABOVE, and moves the chassis to one whose
    // three stances hold (worst min-max ratio ≤ ADAPT_TARGET), without allocating; the stance
    // check's own inverse kinematics and program agree there. The climb completes without a
    // slip; on the plan's poses (`adapt_chassis: false`) it slips.
    use climb::control::{Adaptation, ADAPT_ABOVE, ADAPT_REACH, ADAPT_TARGET};
    let (m, _, dir, plan) = written_plan();
    let fr = plan
        .steps
        .iter()
        .position(|s| m.end_effector_name(s.limb_move.end_effector) == "fr_finger")
        .expect("a step of fr_finger");
    let scenario = |name: &str, adapt: bool| {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!(
                "plan: plan.yaml\nphysics_rate: 2000\ncontroller_rate: 200\ntorque_limit: 3.0\n\
                 adapt_chassis: {adapt}\ndisturbances:\n  hold_offsets:\n    fr_start: [0, 0, -0.02]\n"
            ),
        )
        .unwrap();
        climb::sim::Scenario::from_file(&path).unwrap()
    };
    let sc = scenario("lower.yaml", true);
    let mut ctl = climb::sim::controller(&sc, climb::sim::ControllerKind::Cfc).unwrap();
    let mut sim = climb::sim::Simulation::new(&sc).unwrap();
    sim.run(ctl.as_mut(), &mut climb::sim::NoObserver, 0.01);
    // The adaptations and slips as they happen, and what the controller measured at the
    // first adaptation (no allocation).
    struct Seen {
        adapted: [Option<Adaptation>; 4],
        count: usize,
        slips: usize,
        base: climb::Iso3,
        q: Vec<f64>,
    }
    impl climb::sim::Observer for Seen {
        fn tick(&mut self, t: &climb::sim::TickView<'_, '_>) {
            if let Some(a) = t.command.adapted {
                if let Some(slot) = self.adapted.get_mut(self.count) {
                    *slot = Some(a);
                }
                if self.count == 0 {
                    self.base = t.state.base;
                    self.q.copy_from_slice(&t.state.q);
                }
                self.count += 1;
            }
        }
        fn event(&mut self, _: f64, e: &climb::sim::Event) {
            if matches!(e, climb::sim::Event::Slip { .. }) {
                self.slips += 1;
            }
        }
    }
    let mut seen = Seen {
        adapted: [None; 4],
        count: 0,
        slips: 0,
        base: climb::Iso3::identity(),
        q: vec![0.0; m.nq()],
    };
    let (n, end) =
        crate::common::alloc::allocations(|| sim.run(ctl.as_mut(), &mut seen, sc.duration));
    assert_eq!(n, 0, "the adapting climb's ticks allocated {n} times");
    assert!(!end.fell && end.stopped.is_none(), "{end:?}");
    assert_eq!(seen.count, 1, "{:?}", seen.adapted);
    let a = seen.adapted[0].unwrap();
    assert_eq!(a.step, fr);
    assert!(
        a.worst.0 > ADAPT_ABOVE && a.worst.1 <= ADAPT_TARGET,
        "{a:?}"
    );
    // In the wall's plane (x = 0 holds), at most ADAPT_REACH off.
    assert!(a.offset.x.abs() < 1e-12 && a.offset.norm() > 0.0, "{a:?}");
    assert!(a.offset.norm() <= ADAPT_REACH + 1e-12, "{a:?}");
    assert_eq!(seen.slips, 0);
    // The stance check (friction × CFC's margin) on the holds where the limbs were measured
    // (forward kinematics of what the controller measured), the new hold where believed,
    // by its own inverse kinematics from the step's planned joints: the three stances hold
    // at the adapted pose within the adaptation's figure, and at the plan's pose a limb does
    // not reach.
    let step = &plan.steps[fr];
    let mut found = sc.holds.with_friction_scaled(sc.cfc.friction_margin);
    let mut data = Data::new(&m);
    data.set_contact_normals(
        step.contacts
            .iter()
            .map(|c| (c.end_effector, found.get(c.hold).normal)),
    );
    climb::kinematics::forward_kinematics(&m, &mut data, &seen.base, &seen.q).unwrap();
    climb::kinematics::contact_jacobians(&m, &mut data);
    for c in &step.contacts {
        found.hold_mut(c.hold).position = data.contact_positions[c.end_effector.idx()];
    }
    let true_holds = found;
    let cs = CheckSettings {
        objective: Objective::MinMaxTorqueRatio,
        program: climb::statics::ProgramSettings {
            torque_limit: Some(3.0),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut checker = Checker::default();
    let mut worst_at = |d: Vec3| -> Option<f64> {
        let base = climb::Iso3::from_parts(
            (step.base.translation.vector + d).into(),
            step.base.rotation,
        );
        let mut worst: f64 = 0.0;
        for cs_ in [
            step.contacts.clone(),
            step.supporting(),
            step.contacts_after(),
        ] {
            // (From the planned joints alone, no random restart: the robot's limbs cannot
            // flip to another branch of their inverse kinematics while they hold on.)
            let mut b = Stance::builder(&m, &true_holds)
                .base(base)
                .ik(climb::stance::IkSettings {
                    restarts: 0,
                    ..Default::default()
                })
                .warm_start(&step.limb_move.q[0]);
            for c in &cs_ {
                b = b.contact(
                    m.end_effector_name(c.end_effector),
                    true_holds.get(c.hold).id.as_str(),
                );
            }
            let st = match b.build() {
                Ok(st) if st.residuals.iter().all(|r| *r <= 2e-3) => st,
                Ok(_) | Err(climb::Error::Unreachable { .. }) => return None,
                Err(e) => panic!("{e}"),
            };
            let r = checker.check(&m, &true_holds, &st, &cs, None).unwrap();
            worst = worst.max(r.min_max_torque_ratio.unwrap());
        }
        Some(worst)
    };
    let there = worst_at(a.offset).expect("the adapted pose reaches every hold");
    assert!(
        (there - a.worst.1).abs() < 0.01,
        "check {there} against {a:?}"
    );
    assert!(
        worst_at(Vec3::zeros()).is_none_or(|w| w > ADAPT_ABOVE),
        "the plan's pose holds"
    );
    // On the plan's poses the same climb slips.
    let sc = scenario("lower_planned.yaml", false);
    let r = climb::sim::simulate_named(&sc, climb::sim::ControllerKind::Cfc, &mut |_| {}).unwrap();
    assert!(r.adaptations.is_empty());
    assert!(!r.slips.is_empty(), "{r:?}");
}

#[test]
fn a_feet_search_for_a_rung_lower_than_believed_starts_on_the_rung_not_above_it() {
    // Go1's feet are 1 cm spheres, and a plan's samples carry the point of the foot's body,
    // 2 cm above the rung its move ends on (measured: 0.400 against the rung's 0.380). The
    // step measures the foot where its sphere meets the rung's plane, and once searched and
    // retried from that point too: its search past the believed rung and the bottoms of its
    // retries stopped 2 cm short, and at step 14 of Go1's 6th draw of `--trials 20 --seed 1`
    // the foot came down 9 mm beside `r04` (6 mm lower than believed, 18 mm aside) to 5 mm
    // below believed and no further, 0.9 mm above the rung, and the climb stopped there
    // (measured). Now every point of the step's move is on the hold's plane at its end, and
    // that draw completes.
    if go1_ladder().is_none() {
        return;
    }
    let sc = climb::sim::Scenario::from_file(repo("scenarios/go1_ladder.yaml")).unwrap();
    let c = sc.climb.as_ref().unwrap();
    let s = &c.plan.steps[14];
    let r04 = sc.holds.get(s.limb_move.to);
    assert_eq!(r04.id, "r04");
    let still = climb::control::Trajectory::Waypoints {
        start: s.base,
        points: vec![(0.0, [0.0; 6])],
    };
    let step = climb::control::StepController::new(
        &sc.model,
        &sc.holds,
        &s.contacts,
        s.limb_move.clone(),
        still,
        sc.cfc.clone(),
        &climb::statics::ProgramSettings::default(),
        c.timing,
        0.0,
    )
    .unwrap();
    let planned = s.limb_move.points.last().unwrap();
    let measured = step.limb_move().points.last().unwrap();
    assert!(
        (planned - r04.position).norm() > 0.015,
        "{planned:?} (the plan's point of the foot's body)"
    );
    assert!(
        (measured - r04.position).norm() < 1e-4,
        "{measured:?} against {:?}",
        r04.position
    );
    // Draw 6: the foot finds r04 and the climb completes.
    let tr = sc.trial(1, 6).unwrap();
    let mut ctl = climb::sim::controller(&tr, climb::sim::ControllerKind::Cfc).unwrap();
    let r = climb::sim::simulate(&tr, ctl.as_mut(), &mut climb::sim::NoObserver).unwrap();
    assert!(r.completed && !r.fell, "{:?} {:?}", r.missed, r.stopped);
}

#[test]
fn displaced_holds_are_touched_down_on_inside_their_cones_with_the_wall_and_without() {
    // The bundled displaced climb (holds up to 2 cm from where the plan has them). A finger
    // that comes down straight onto a hold is stopped there by an impulse `G⁻¹·v` (`G` its
    // mobility, uneven through Lemur's light wrist) 0.75–1.0 rad off the normal, outside the
    // cone (μ 0.9: 0.73 rad), and it slips the instant it touches. With the wall, its jugs
    // and ledges in a corner with it, the finger is aimed as far out of the wall (2–12 mm)
    // as brings that impulse inside the cone; without it, it comes down along a line turned
    // toward `G·n`. Straight down, aimed 2 mm out of the wall: 24 records with the wall,
    // 27 without (measured); now 11 and 11.
    let dir = std::env::temp_dir().join(format!(
        "climb_touchdown_{}_{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let holds = std::fs::read_to_string(repo("holds/lemur_climb_wall.yaml")).unwrap();
    let bare = holds.split("\nenvironment:").next().unwrap();
    assert!(
        bare.len() < holds.len(),
        "the wall's holds have an environment"
    );
    std::fs::write(dir.join("bare.yaml"), bare).unwrap();
    let plan = std::fs::read_to_string(repo("scenarios/lemur_climb.plan.yaml")).unwrap();
    let robot = repo("robots/lemur.urdf").display().to_string();
    let plan: String = plan
        .lines()
        .map(|l| match l {
            l if l.starts_with("robot:") => format!("robot: {robot:?}"),
            l if l.starts_with("holds:") => "holds: \"bare.yaml\"".to_string(),
            l => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("bare.plan.yaml"), plan).unwrap();
    let displaced = std::fs::read_to_string(repo("scenarios/lemur_climb_displaced.yaml")).unwrap();
    std::fs::write(
        dir.join("bare_displaced.yaml"),
        displaced.replace("plan: lemur_climb.plan.yaml", "plan: bare.plan.yaml"),
    )
    .unwrap();
    for (path, wall) in [
        (repo("scenarios/lemur_climb_displaced.yaml"), true),
        (dir.join("bare_displaced.yaml"), false),
    ] {
        let sc = climb::sim::Scenario::from_file(&path).unwrap();
        assert_eq!(sc.environment.obstacles.is_empty(), !wall);
        let mut c = climb::sim::controller(&sc, climb::sim::ControllerKind::Cfc).unwrap();
        let mut held = HeldAt::default();
        let r = climb::sim::simulate(&sc, c.as_mut(), &mut held).unwrap();
        assert!(
            r.completed && !r.fell && r.missed.is_none(),
            "wall {wall}: {:?}",
            r.missed
        );
        assert!(
            r.slips.len() <= 14,
            "wall {wall}: {} slip records",
            r.slips.len()
        );
        assert_slips_located(&sc, &r, &held);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Per controller tick, the time and the (end effector, hold) pairs in contact, from the
/// simulator's own contacts: what a slip record's phase is checked against.
/// And the end effectors' contact points.
#[derive(Default)]
struct HeldAt(Vec<Held>);

/// One tick of [`HeldAt`]: time, (end effector, hold) pairs in contact, contact points.
type Held = (f64, Vec<(u32, u32)>, Vec<Vec3>);

impl climb::sim::Observer for HeldAt {
    fn tick(&mut self, t: &climb::sim::TickView<'_, '_>) {
        let made = t
            .physics
            .hold_contacts()
            .iter()
            .filter(|c| c.mode != climb::sim::ContactMode::Free)
            .map(|c| (c.end_effector.0, c.hold_id.0))
            .collect();
        let points = t.physics.end_effector_points().to_vec();
        self.0.push((t.physics.time, made, points));
    }
}

/// Every slip record of climb `r` of `sc` says where the climb was, consistently with the
/// plan file and the simulator's contacts (not with the controller's own state, `held`): its
/// step started by then (by the schedule, which a climb may run behind but never ahead of),
/// the moving limb is that step's, a supporting link slipped on the hold the plan has it on
/// during the step, and the moving limb's own link on its old hold while it unloads, on its
/// new one while it loads or holds (swinging, on any); at the tick before, the moving limb
/// was on its old hold in the shift and the unloading, on its new one in the loading and
/// after; a normal force, finite and not pulling; and how far it slid no further than its
/// point went from where it was at the tick before while it touched that hold (1 mm for
/// its motion within that tick).
fn assert_slips_located(sc: &climb::sim::Scenario, r: &climb::sim::SimResult, held: &HeldAt) {
    let climb = sc.climb.as_ref().expect("a climb");
    let (m, h) = (&sc.model, &sc.holds);
    let id = |k: climb::holds::HoldId| h.get(k).id.clone();
    for s in &r.slips {
        let d = s
            .during
            .as_ref()
            .unwrap_or_else(|| panic!("{s:?}: no step"));
        let step = &climb.plan.steps[d.step];
        let w = climb.windows[d.step];
        assert!(
            s.time >= w.shift - 1e-9,
            "{s:?}: before its step's window {w:?}"
        );
        let e = step.limb_move.end_effector;
        assert_eq!(d.limb, m.end_effector_name(e), "{s:?}");
        let hold = if s.link != d.limb {
            let c = step
                .contacts
                .iter()
                .find(|c| m.end_effector_name(c.end_effector) == s.link)
                .unwrap_or_else(|| panic!("{s:?}: not in the step's stance"));
            id(c.hold)
        } else {
            match d.phase.name() {
                "shift" | "unload" => id(step.limb_move.from),
                "load" | "hold" => id(step.limb_move.to),
                // (In the air it may brush any hold.)
                "swing" => s.hold.clone(),
                other => panic!("{s:?}: the moving limb slipped in phase {other}"),
            }
        };
        assert_eq!(s.hold, hold, "{s:?}");
        let before = held
            .0
            .iter()
            .rev()
            .find(|(t, _, _)| *t <= s.time)
            .unwrap_or_else(|| panic!("{s:?}: no tick before"));
        let on = |k: climb::holds::HoldId| before.1.contains(&(e.0, k.0));
        let link = (0..m.end_effectors().len() as u32)
            .find(|&k| m.end_effector_name(climb::model::EndEffectorId(k)) == s.link)
            .unwrap();
        let hold_k = h.hold(&s.hold).unwrap().0;
        let p0 = before.2[link as usize];
        let went = held
            .0
            .iter()
            .filter(|(t, _, _)| *t > s.time)
            .take_while(|(_, made, _)| made.contains(&(link, hold_k)))
            .map(|(_, _, p)| (p[link as usize] - p0).norm())
            .fold(0.0f64, f64::max);
        assert!(
            s.slid >= 0.0 && s.slid <= went + 1e-3,
            "{s:?}: slid {} m, went {went} m",
            s.slid
        );
        match d.phase.name() {
            "shift" | "unload" => assert!(on(step.limb_move.from), "{s:?}: {before:?}"),
            "load" | "hold" => assert!(on(step.limb_move.to), "{s:?}: {before:?}"),
            _ => {}
        }
        assert!(
            s.normal_force.is_finite() && s.normal_force >= -1e-9,
            "{s:?}"
        );
    }
    // (Measured, not left at zero: a slip moves its point.)
    assert!(r.slips.is_empty() || r.slips.iter().any(|s| s.slid > 1e-5));
}
