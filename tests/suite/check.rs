//! The stance check: verdicts and figures on the bundled stances against an independent
//! Pinocchio + HiGHS computation; every solution balanced and inside every cone and limit;
//! optimality against an independently written LP (τ as variables, solved by microlp's
//! simplex) and against the exported LP file re-read and re-solved; cone orderings;
//! diagnoses; the hold-set error corpus.

use approx::assert_relative_eq;
use climb::check::{check, Cause, CheckReport, CheckSettings, Objective, Verdict};
use climb::solve::Status;
use climb::statics::{ConeMode, ForceProgram, Method, Variant};
use climb::{Data, HoldSet, Model, Stance, Vec3};
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::common::repo;

fn lemur() -> Model {
    Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap()
}

/// An edited copy of a bundled robot, with that robot's sidecar (its contact points).
fn bundled_from_str(text: &str, robot: &str) -> Model {
    let sidecar = climb::model::Sidecar::from_file(&repo(&format!("robots/{robot}.yaml"))).unwrap();
    let opts = climb::model::LoadOptions {
        sidecar: Some(sidecar),
        ..Default::default()
    };
    Model::from_urdf_str(text, &opts).unwrap()
}

fn holds(name: &str) -> HoldSet {
    HoldSet::from_file(repo(&format!("holds/{name}.yaml"))).unwrap()
}

fn run(
    model: &Model,
    set: &HoldSet,
    stance: &str,
    settings: &CheckSettings,
) -> (Stance, CheckReport) {
    let s =
        Stance::from_spec(model, set, set.stance(stance).unwrap(), &Default::default()).unwrap();
    let r = check(model, set, &s, settings).unwrap();
    (s, r)
}

/// Balance, cones, limits of a feasible report, checked from its forces alone.
fn assert_valid(model: &Model, set: &HoldSet, stance: &Stance, r: &CheckReport) {
    assert!(
        r.equilibrium_residual < 1e-9,
        "residual {}",
        r.equilibrium_residual
    );
    for (c, res) in stance.contacts.iter().zip(&r.contacts) {
        let h = set.get(c.hold);
        let f = res.force;
        // The cone holds the force plus the adhesion offset.
        let fnrm = f.dot(&h.normal) + h.max_pull_force;
        let t = climb::model::tangent_basis(&h.normal);
        let mu = h.friction.unwrap();
        // 4-edge pyramid: |f·t1| + |f·t2| ≤ μ (f·n + adhesion).
        assert!(
            f.dot(&t[0]).abs() + f.dot(&t[1]).abs() <= mu * fnrm + 1e-9,
            "{}: force {f} outside its pyramid",
            h.id
        );
    }
    for j in &r.joints {
        if let Some(l) = j.limit {
            assert!(
                j.torque.abs() <= l + 1e-7,
                "{}: |τ| = {} > {l}",
                j.name,
                j.torque.abs()
            );
        }
    }
    // The reported torques are the statics of the reported forces, τ = g − Σ Jᵢᵀ fᵢ,
    // recomputed here from the kinematics.
    let mut data = climb::Data::new(model);
    climb::update_kinematics(model, &mut data, &stance.base, &stance.q, &set.gravity).unwrap();
    let off = model.joint_offset();
    for (i, j) in r.joints.iter().enumerate() {
        let col = off + i;
        let mut tau = data.gravity[col];
        for (c, res) in stance.contacts.iter().zip(&r.contacts) {
            let jm = &data.contact_jacobians[c.end_effector.idx()];
            tau -= (0..3).map(|k| jm[(k, col)] * res.force[k]).sum::<f64>();
        }
        assert!(
            (tau - j.torque).abs() <= 1e-9 * (1.0 + tau.abs()),
            "{}: reported {} but the forces give {tau}",
            j.name,
            j.torque
        );
    }
}

#[test]
fn bundled_stances_match_pinocchio_and_highs() {
    // References: scripts/design/check_designs.py (Pinocchio kinematics, SciPy/HiGHS LP).
    let m = lemur();
    let wall = holds("lemur_wall");
    // The paper's J1 optimum (the default reports the largest margins instead).
    let cs = CheckSettings {
        objective: Objective::Torque,
        ..Default::default()
    };
    let (s, r) = run(&m, &wall, "feasible", &cs);
    assert_eq!(r.verdict, Verdict::Feasible);
    assert_relative_eq!(r.objective.unwrap(), 4.7673, epsilon = 1e-4);
    assert_relative_eq!(r.min_max_torque_ratio.unwrap(), 0.7456, epsilon = 1e-4);
    assert_valid(&m, &wall, &s, &r);
    let (_, r) = run(&m, &wall, "overloaded", &cs);
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert_relative_eq!(r.min_max_torque_ratio.unwrap(), 1.6704, epsilon = 1e-4);
    let (_, r) = run(&m, &wall, "three_limbs", &cs);
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert_relative_eq!(r.min_max_torque_ratio.unwrap(), 1.2538, epsilon = 1e-4);
    let flat = holds("flat");
    let (s, r) = run(&m, &flat, "stand", &cs);
    assert_eq!(r.verdict, Verdict::Feasible);
    assert_relative_eq!(r.objective.unwrap(), 0.8739, epsilon = 1e-4);
    assert_relative_eq!(r.min_max_torque_ratio.unwrap(), 0.1331, epsilon = 1e-4);
    assert_valid(&m, &flat, &s, &r);
    let ff = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    let chimney = holds("chimney");
    let (_, r) = run(&ff, &chimney, "start", &cs);
    assert_eq!(r.verdict, Verdict::Feasible);
    assert_relative_eq!(r.objective.unwrap(), 1.4248, epsilon = 1e-4);
    assert_relative_eq!(r.min_max_torque_ratio.unwrap(), 0.3732, epsilon = 1e-4);
    assert!(r.equilibrium_residual < 1e-9);
}

#[test]
fn overloaded_stance_is_diagnosed_as_torque() {
    let m = lemur();
    let wall = holds("lemur_wall");
    let (_, r) = run(&m, &wall, "overloaded", &CheckSettings::default());
    let joints: Vec<(&str, f64)> = r
        .diagnosis
        .iter()
        .filter_map(|d| match &d.cause {
            Cause::TorqueLimit {
                joint,
                needed,
                limit,
            } if !joint.is_empty() => {
                assert_eq!(*limit, 3.0);
                Some((joint.as_str(), *needed))
            }
            _ => None,
        })
        .collect();
    assert!(
        joints.iter().any(|(j, _)| j.ends_with("_shoulder")),
        "{:?}",
        r.diagnosis
    );
    // No joint is said to need more than the min-max ratio allows.
    let cap = 3.0 * r.min_max_torque_ratio.unwrap();
    assert!(
        joints.iter().all(|(_, n)| *n <= cap + 1e-6),
        "{joints:?} vs {cap}"
    );
    assert!(
        joints.iter().any(|(_, n)| (*n - cap).abs() < 1e-4),
        "the worst joint needs the ratio: {joints:?}"
    );
}

fn ground_holds(positions: &[Vec3], mus: &[f64], extra: &str) -> HoldSet {
    let mut y = String::from("holds:\n");
    for (i, (p, mu)) in positions.iter().zip(mus).enumerate() {
        y.push_str(&format!(
            "  - id: h{i}\n    position: [{}, {}, {}]\n    normal: [0, 0, 1]\n    friction: {mu}\n{extra}",
            p.x, p.y, p.z
        ));
    }
    HoldSet::from_yaml(&y, std::path::Path::new("random.yaml")).unwrap()
}

/// A random Lemur stance on rough ground: random joints and base, holds placed where the
/// fingers are, with random friction; contacts on a random subset of 2–4 limbs.
fn random_stance(m: &Model, rng: &mut ChaCha8Rng) -> (HoldSet, Stance) {
    let base = climb::iso_from_pose(&[
        rng.random_range(-0.1..0.1),
        rng.random_range(-0.1..0.1),
        rng.random_range(0.04..0.12),
        rng.random_range(-0.2..0.2),
        rng.random_range(-0.2..0.2),
        rng.random_range(-3.0..3.0),
    ]);
    let q: Vec<f64> = m
        .coordinates()
        .iter()
        .map(|j| {
            let j = &m.joints()[j.idx()];
            rng.random_range(j.lower * 0.6..j.upper * 0.6)
        })
        .collect();
    let mut data = Data::new(m);
    climb::forward_kinematics(m, &mut data, &base, &q).unwrap();
    climb::contact_positions(m, &mut data);
    let n = rng.random_range(2..=4);
    let mut chosen: Vec<usize> = (0..4).collect();
    for i in 0..4 {
        let k = rng.random_range(i..4);
        chosen.swap(i, k);
    }
    chosen.truncate(n);
    chosen.sort();
    let pos: Vec<Vec3> = chosen.iter().map(|&e| data.contact_positions[e]).collect();
    let mus: Vec<f64> = chosen.iter().map(|_| rng.random_range(0.3..1.2)).collect();
    let set = ground_holds(&pos, &mus, "");
    let contacts: Vec<(String, String)> = chosen
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            let id = climb::model::EndEffectorId(e as u32);
            (m.end_effector_name(id).to_string(), format!("h{i}"))
        })
        .collect();
    let cref: Vec<(&str, &str)> = contacts
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    let names: Vec<(String, f64)> = m
        .coordinates()
        .iter()
        .zip(&q)
        .map(|(j, v)| (m.joints()[j.idx()].name.clone(), *v))
        .collect();
    let jref: Vec<(&str, f64)> = names.iter().map(|(a, b)| (a.as_str(), *b)).collect();
    let s = Stance::new(m, &set, "random", base, &cref, &jref, &Default::default()).unwrap();
    (set, s)
}

/// The paper's LP written independently: τ as free variables, edge weights λ ≥ 0,
/// t_j ≥ |τ_j|, t_j ≤ τmax, centering u ≥ |λ − λ̄|; solved by microlp's simplex.
fn independent_objective(m: &Model, set: &HoldSet, s: &Stance, w: f64, tmax: f64) -> Option<f64> {
    let mut data = Data::new(m);
    climb::update_kinematics(m, &mut data, &s.base, &s.q, &set.gravity).unwrap();
    let mut p = Problem::new(OptimizationDirection::Minimize);
    let nb = m.base.nv();
    let nq = m.nq();
    let mut lam = Vec::new();
    for c in &s.contacts {
        let h = set.get(c.hold);
        let t = climb::model::tangent_basis(&h.normal);
        let mu = h.friction.unwrap();
        let edges: Vec<Vec3> = (0..4)
            .map(|j| {
                let th = std::f64::consts::FRAC_PI_2 * j as f64;
                h.normal + (t[0] * th.cos() + t[1] * th.sin()) * mu
            })
            .collect();
        let vars: Vec<_> = edges
            .iter()
            .map(|_| p.add_var(0.0, (0.0, f64::INFINITY)))
            .collect();
        lam.push((c.end_effector.idx(), edges, vars));
    }
    let tau: Vec<_> = (0..nq)
        .map(|_| p.add_var(0.0, (f64::NEG_INFINITY, f64::INFINITY)))
        .collect();
    let tv: Vec<_> = (0..nq)
        .map(|_| p.add_var(1.0 / tmax, (0.0, tmax)))
        .collect();
    // J_colᵀ e for contact, column, edge.
    let coef = |ee: usize, col: usize, e: &Vec3| {
        let j = &data.contact_jacobians[ee];
        let v = j[(0, col)] * e.x + j[(1, col)] * e.y + j[(2, col)] * e.z;
        // Round-off zeros (1e-17) would wreck the simplex's scaling.
        if v.abs() < 1e-12 {
            0.0
        } else {
            v
        }
    };
    for r in 0..nb {
        let mut expr = Vec::new();
        for (ee, edges, vars) in &lam {
            for (e, v) in edges.iter().zip(vars) {
                expr.push((*v, coef(*ee, r, e)));
            }
        }
        p.add_constraint(expr, ComparisonOp::Eq, data.gravity[r]);
    }
    for j in 0..nq {
        // τ_j + Σ Jᵀ E λ = g_j
        let mut expr = vec![(tau[j], 1.0)];
        for (ee, edges, vars) in &lam {
            for (e, v) in edges.iter().zip(vars) {
                expr.push((*v, coef(*ee, nb + j, e)));
            }
        }
        p.add_constraint(expr, ComparisonOp::Eq, data.gravity[nb + j]);
        p.add_constraint(vec![(tv[j], 1.0), (tau[j], -1.0)], ComparisonOp::Ge, 0.0);
        p.add_constraint(vec![(tv[j], 1.0), (tau[j], 1.0)], ComparisonOp::Ge, 0.0);
    }
    if w > 0.0 {
        for (_, _, vars) in &lam {
            for k in 0..vars.len() {
                let u = p.add_var(w, (0.0, f64::INFINITY));
                let mut plus: Vec<_> = vars.iter().map(|&v| (v, -0.25)).collect();
                plus[k].1 += 1.0;
                let minus: Vec<_> = plus.iter().map(|&(v, c)| (v, -c)).collect();
                p.add_constraint(
                    plus.into_iter().chain([(u, -1.0)]).collect::<Vec<_>>(),
                    ComparisonOp::Le,
                    0.0,
                );
                p.add_constraint(
                    minus.into_iter().chain([(u, -1.0)]).collect::<Vec<_>>(),
                    ComparisonOp::Le,
                    0.0,
                );
            }
        }
    }
    match p.solve() {
        Ok(microlp::SolveOutcome::Solution(sol)) => Some(sol.objective()),
        Err(microlp::Error::Infeasible) => None,
        other => panic!("microlp: {other:?}"),
    }
}

#[test]
fn random_stances_are_optimal_balanced_and_inside_every_limit() {
    for method in [Method::InteriorPoint, Method::Simplex, Method::Auto] {
        random_stances_with(method);
    }
}

fn random_stances_with(method: Method) {
    let m = lemur();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let (mut feasible, mut infeasible) = (0, 0);
    for i in 0..40 {
        let (set, s) = random_stance(&m, &mut rng);
        let tmax = rng.random_range(0.5..3.0);
        let w = if i % 2 == 0 { 0.0 } else { 0.02 };
        let mut cs = CheckSettings {
            objective: Objective::Torque,
            centering: w,
            ..Default::default()
        };
        cs.program.torque_limit = Some(tmax);
        cs.program.cone = ConeMode::Pyramid;
        cs.program.method = method;
        let r = check(&m, &set, &s, &cs).unwrap();
        let reference = independent_objective(&m, &set, &s, w, tmax);
        match (&r.verdict, reference) {
            (Verdict::Feasible, Some(obj)) => {
                assert_valid(&m, &set, &s, &r);
                assert_relative_eq!(
                    r.objective.unwrap(),
                    obj,
                    max_relative = 1e-6,
                    epsilon = 1e-7
                );
                assert!(r.min_max_torque_ratio.unwrap() <= 1.0 + 1e-7);
                feasible += 1;
            }
            (Verdict::Infeasible, None) => {
                assert!(!r.diagnosis.is_empty(), "an infeasible stance says why");
                infeasible += 1;
            }
            (v, reference) => {
                panic!("{method:?}, stance {i}: climb says {v:?}, the independent LP {reference:?}")
            }
        }
    }
    assert!(
        feasible >= 8 && infeasible >= 8,
        "both verdicts exercised: {feasible} feasible, {infeasible} infeasible"
    );
}

/// Reads the subset of CPLEX LP that `write_lp` writes and solves it with microlp.
fn solve_lp_file(text: &str) -> Option<f64> {
    use std::collections::HashMap;
    let mut p = Problem::new(OptimizationDirection::Minimize);
    let mut vars: HashMap<String, microlp::Variable> = HashMap::new();
    let mut section = "";
    let mut objective: Vec<(String, f64)> = Vec::new();
    type LpRow = (Vec<(String, f64)>, String, f64);
    let mut rows: Vec<LpRow> = Vec::new();
    let parse_terms = |toks: &[&str]| -> Vec<(String, f64)> {
        toks.chunks(3)
            .map(|c| {
                (
                    c[2].to_string(),
                    if c[0] == "-" { -1.0 } else { 1.0 } * c[1].parse::<f64>().unwrap(),
                )
            })
            .collect()
    };
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with('\\') || l.is_empty() {
            continue;
        }
        match l {
            "Minimize" | "Subject To" | "Bounds" | "End" => {
                section = match l {
                    "Minimize" => "obj",
                    "Subject To" => "st",
                    "Bounds" => "bounds",
                    _ => "end",
                };
                continue;
            }
            _ => {}
        }
        let toks: Vec<&str> = l.split_whitespace().collect();
        match section {
            "obj" => objective = parse_terms(&toks[1..]),
            "st" => {
                let n = toks.len();
                let terms = parse_terms(&toks[1..n - 2]);
                rows.push((terms, toks[n - 2].to_string(), toks[n - 1].parse().unwrap()));
            }
            "bounds" => assert_eq!(toks[1], "free"),
            _ => {}
        }
    }
    let cost: HashMap<String, f64> = objective.into_iter().collect();
    let mut names: Vec<String> = rows
        .iter()
        .flat_map(|r| r.0.iter().map(|t| t.0.clone()))
        .collect();
    names.extend(cost.keys().cloned());
    names.sort();
    names.dedup();
    for n in names {
        let c = cost.get(&n).copied().unwrap_or(0.0);
        vars.insert(n, p.add_var(c, (f64::NEG_INFINITY, f64::INFINITY)));
    }
    for (terms, op, rhs) in rows {
        let e: Vec<_> = terms.iter().map(|(n, c)| (vars[n], *c)).collect();
        let op = if op == "=" {
            ComparisonOp::Eq
        } else {
            ComparisonOp::Le
        };
        p.add_constraint(e, op, rhs);
    }
    match p.solve() {
        Ok(microlp::SolveOutcome::Solution(sol)) => Some(sol.objective()),
        Err(microlp::Error::Infeasible) => None,
        other => panic!("microlp: {other:?}"),
    }
}

#[test]
fn exported_lp_resolves_to_the_same_objective() {
    let m = lemur();
    for (file, stance, w) in [
        ("lemur_wall", "feasible", 0.0),
        ("lemur_wall", "feasible", 0.05),
        ("flat", "stand", 0.01),
        ("lemur_wall", "overloaded", 0.0),
    ] {
        let set = holds(file);
        let cs = CheckSettings {
            objective: Objective::Torque,
            centering: w,
            ..Default::default()
        };
        let (s, r) = run(&m, &set, stance, &cs);
        let mut data = Data::new(&m);
        climb::update_kinematics(&m, &mut data, &s.base, &s.q, &set.gravity).unwrap();
        let mut p = ForceProgram::new(
            &m,
            &set,
            &s.contacts,
            Variant::Torque { centering: w },
            &cs.program,
        )
        .unwrap();
        p.update(&data, &[0.0; 6]).unwrap();
        let mut buf = Vec::new();
        p.write_lp(&mut buf, "test").unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lp = solve_lp_file(&text);
        match (r.objective, lp) {
            (Some(a), Some(b)) => assert_relative_eq!(a, b, max_relative = 1e-6),
            (None, None) => {}
            (a, b) => panic!("{file}/{stance}: climb {a:?}, LP file {b:?}"),
        }
    }
}

#[test]
fn exact_cones_are_never_worse_than_pyramids() {
    let m = lemur();
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut compared = 0;
    for _ in 0..20 {
        let (set, s) = random_stance(&m, &mut rng);
        let mut results = Vec::new();
        for (cone, k) in [
            (ConeMode::Pyramid, 4),
            (ConeMode::Pyramid, 8),
            (ConeMode::Exact, 0),
        ] {
            let mut set = set.clone();
            for h in set.holds_mut() {
                h.cone = climb::holds::ConeSpec::Pyramid { edges: k.max(4) };
            }
            let mut cs = CheckSettings {
                objective: Objective::Torque,
                ..Default::default()
            };
            cs.program.cone = cone;
            cs.program.torque_limit = Some(3.0);
            let r = check(&m, &set, &s, &cs).unwrap();
            results.push((r.objective, r.min_max_torque_ratio));
        }
        // 4-edge ⊂ 8-edge ⊂ exact: objectives and ratios never increase along the chain.
        for w in results.windows(2) {
            if let (Some(a), Some(b)) = (w[0].0, w[1].0) {
                assert!(b <= a + 1e-6, "objective {b} after {a}");
                compared += 1;
            } else {
                assert!(
                    w[0].0.is_none() || w[1].0.is_some(),
                    "a larger cone cannot lose feasibility"
                );
            }
            if let (Some(a), Some(b)) = (w[0].1, w[1].1) {
                assert!(b <= a + 1e-6, "ratio {b} after {a}");
            }
        }
    }
    assert!(compared >= 10);
}

#[test]
fn a_slope_steeper_than_the_friction_is_diagnosed_as_friction() {
    // Lemur standing on flat holds (μ = 0.8) with gravity tilted 45°: the contacts would
    // need μ ≥ 1 on average, whatever the torques.
    let m = lemur();
    let mut set = holds("flat");
    set.gravity = Vec3::new(0.0, 6.9367, -6.9367);
    let (_, r) = run(&m, &set, "stand", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert!(
        r.min_max_torque_ratio.is_none(),
        "no balancing forces inside the cones"
    );
    let needs: Vec<f64> = r
        .diagnosis
        .iter()
        .filter_map(|d| match &d.cause {
            Cause::Friction { needed_mu, mu, .. } => {
                assert_eq!(*mu, Some(0.8));
                *needed_mu
            }
            _ => None,
        })
        .collect();
    assert!(!needs.is_empty(), "{:?}", r.diagnosis);
    // Exactly tan 45° = 1 on every hold (the least uniform friction that holds it, to the
    // bisection's 1e-4; the relaxation's own forces said anything from 1.0 to 2.7e9).
    for n in &needs {
        assert_relative_eq!(*n, 1.0, max_relative = 2e-4);
    }
    assert_relative_eq!(r.friction_scale_needed.unwrap(), 1.25, max_relative = 2e-4);
}

#[test]
fn low_friction_chimney_needs_more_torque_not_more_friction() {
    // Between vertical walls any μ > 0 can hold the weight by squeezing harder: with
    // μ = 0.3 the forces exist and the elbows are what gives out.
    let ff = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    let mut set = holds("chimney");
    for h in set.holds_mut() {
        h.friction = Some(0.3);
    }
    let (_, r) = run(&ff, &set, "start", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert!(r.min_max_torque_ratio.unwrap() > 1.0);
    assert!(
        r.diagnosis.iter().any(
            |d| matches!(&d.cause, Cause::TorqueLimit { joint, .. } if joint.ends_with("_elbow"))
        ),
        "{:?}",
        r.diagnosis
    );
}

#[test]
fn centre_of_mass_outside_the_support_is_diagnosed_as_no_balance() {
    // All four holds on the ground far in +x of the chassis: no normal forces can hold the
    // moment of gravity, whatever the friction.
    let m = lemur();
    let set = ground_holds(
        &[
            Vec3::new(0.45, 0.05, 0.0),
            Vec3::new(0.45, -0.05, 0.0),
            Vec3::new(0.5, 0.1, 0.0),
            Vec3::new(0.5, -0.1, 0.0),
        ],
        &[0.8; 4],
        "",
    );
    let base = climb::iso_from_pose(&[0.0, 0.0, 0.07, 0.0, 0.0, 0.0]);
    let s = Stance::new(
        &m,
        &set,
        "lean",
        base,
        &[("fl_finger", "h0"), ("fr_finger", "h1")],
        &[],
        &Default::default(),
    );
    // The fingers may not all reach; two that do suffice for the diagnosis.
    let s = s.unwrap();
    let r = check(&m, &set, &s, &CheckSettings::default()).unwrap();
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert!(
        r.diagnosis
            .iter()
            .any(|d| matches!(d.cause, Cause::NoBalance { .. })),
        "{:?}",
        r.diagnosis
    );
    assert!(r.min_max_torque_ratio.is_none());
}

#[test]
fn a_flat_vertical_wall_cannot_be_held() {
    // Every normal is +x: the normal forces must sum to zero, so every force vanishes.
    let m = lemur();
    let wall = holds("lemur_wall");
    let mut set = wall.clone();
    for h in set.holds_mut() {
        h.normal = Vec3::x();
    }
    let (_, r) = run(&m, &set, "feasible", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    assert!(
        r.diagnosis
            .iter()
            .any(|d| matches!(d.cause, Cause::NoBalance { .. })),
        "{:?}",
        r.diagnosis
    );
}

#[test]
fn max_friction_margin_does_at_least_as_well_as_the_torque_objective() {
    let m = lemur();
    let wall = holds("lemur_wall");
    let (_, a) = run(&m, &wall, "feasible", &CheckSettings::default());
    let (s, b) = run(
        &m,
        &wall,
        "feasible",
        &CheckSettings {
            objective: Objective::MaxFrictionMargin,
            ..Default::default()
        },
    );
    assert_eq!(b.verdict, Verdict::Feasible);
    assert!(b.friction_margin.unwrap() >= a.friction_margin.unwrap() - 1e-9);
    // The objective is the largest friction usage over the pyramids' own scale.
    assert!(b.objective.unwrap() < 1.0 && b.objective.unwrap() > 0.0);
    assert_valid(&m, &wall, &s, &b);
    let (_, c) = run(
        &m,
        &wall,
        "feasible",
        &CheckSettings {
            objective: Objective::MinMaxTorqueRatio,
            ..Default::default()
        },
    );
    assert_relative_eq!(c.objective.unwrap(), 0.7456, epsilon = 1e-4);
}

#[test]
fn adhesion_and_hold_force_limits_enter_the_program() {
    let m = lemur();
    let wall = holds("lemur_wall");
    // A weak hold (10 N) under a limb that carries ~24 N: the diagnosis names it.
    let mut weak = wall.clone();
    let i = weak.hold("fl_jug").unwrap();
    weak.hold_mut(i).max_normal_force = Some(10.0);
    let (_, r) = run(&m, &weak, "feasible", &CheckSettings::default());
    if r.verdict == Verdict::Infeasible {
        assert!(
            r.diagnosis
                .iter()
                .any(|d| matches!(&d.cause, Cause::HoldOverload { hold, .. } if hold == "fl_jug")),
            "{:?}",
            r.diagnosis
        );
    } else {
        assert!(r.contacts[0].normal_force <= 10.0 + 1e-7);
    }
    // Adhesion on a flat wall: pulling holds make the impossible possible.
    let mut sticky = wall.clone();
    for h in sticky.holds_mut() {
        h.normal = Vec3::x();
        h.max_pull_force = 40.0;
    }
    let (s, r) = run(&m, &sticky, "feasible", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Feasible, "{:?}", r.diagnosis);
    for (c, res) in s.contacts.iter().zip(&r.contacts) {
        assert!(
            res.normal_force >= -40.0 - 1e-7,
            "{} pulls {}",
            sticky.get(c.hold).id,
            res.normal_force
        );
    }
    // Every formulation of J1 takes the adhesion offsets into its torques alike: explicit
    // torque rows, eliminated torques, the simplex's split torques; and within the limits.
    let mut objectives = Vec::new();
    for (method, explicit) in [
        (Method::InteriorPoint, true),
        (Method::InteriorPoint, false),
        (Method::Simplex, true),
    ] {
        let mut cs = CheckSettings::default();
        cs.program.method = method;
        cs.program.explicit_torques = explicit;
        let (s, r) = run(&m, &sticky, "feasible", &cs);
        assert_eq!(r.verdict, Verdict::Feasible, "{method:?}");
        assert_valid(&m, &sticky, &s, &r);
        objectives.push(r.objective.unwrap());
    }
    for o in &objectives[1..] {
        assert_relative_eq!(*o, objectives[0], max_relative = 1e-6);
    }
}

#[test]
fn hold_set_errors_name_file_line_and_field() {
    let cases: &[(&str, &[&str])] = &[
        ("zero_normal", &[":2:", "normal", "zero"]),
        ("nan_normal", &[":2:", "normal"]),
        ("negative_friction", &["friction", "-0.5"]),
        ("zero_friction", &["friction", "> 0"]),
        ("nan_friction", &["friction", "NaN"]),
        ("missing_friction", &["friction", "missing"]),
        ("duplicate_id", &[":6:", "duplicate hold id 'a'"]),
        ("unknown_hold_in_stance", &["unknown hold 'nowhere'"]),
        ("unknown_field", &[":6:", "frction"]),
        ("bad_cone_kind", &["cone", "round"]),
        ("edge_into_wall", &["cone[1]", "free space"]),
        ("too_few_edges", &["cone_edges", "2 edges"]),
        ("short_position", &[":3:", "position"]),
        ("not_yaml", &["not_yaml.yaml:"]),
        ("nan_gravity", &["gravity"]),
        ("negative_max_normal", &["max_normal_force", "-3"]),
        ("duplicate_stance", &["duplicate stance 's'"]),
        ("nan_stance_joint", &["fl_elbow", "NaN"]),
        // Regressions (#10): edges that leave the normal outside their cone; a hexadecimal
        // integer where a real number is expected.
        (
            "edges_miss_normal",
            &[":2:", "cone", "do not surround the normal", "306.9° gap"],
        ),
        (
            "hex_friction",
            &[":5:15", "holds[0].friction", "`0x1`", "decimal (`1`)"],
        ),
        // A key given twice in a map was taken silently, the last one winning.
        (
            "duplicate_contact_key",
            &[":5:", "stances[0].contacts", "duplicate key `fl_finger`"],
        ),
        (
            "duplicate_joint_key",
            &[":8:", "stances[0].joints", "duplicate key `fl_elbow`"],
        ),
        // A quoted key or a tagged value hid the hold's line.
        ("quoted_key", &[":2:", "friction", "μ = 0"]),
        ("tagged_id", &[":2:", "friction", "μ = 0"]),
        // μ = 1e308 made a feasible answer out of round-off (residual 0.19 N); a stance whose
        // name the locator cannot read has its section's line.
        ("huge_friction", &[":2:", "friction", "from 1e-6 to 1e4"]),
        ("stance_name_with_comma", &[":3:", "unknown hold 'nowhere'"]),
    ];
    let files = std::fs::read_dir(repo("tests/corpus/holds"))
        .unwrap()
        .count();
    assert_eq!(files, cases.len());
    for (name, needles) in cases {
        let path = repo(&format!("tests/corpus/holds/{name}.yaml"));
        let e = HoldSet::from_file(&path).expect_err(name).to_string();
        assert!(e.contains(&format!("{name}.yaml")), "{name}: {e}");
        for n in *needles {
            assert!(e.contains(n), "{name}: '{n}' missing in: {e}");
        }
    }
}

#[test]
fn stance_errors_name_what_is_wrong() {
    let m = lemur();
    let wall = holds("lemur_wall");
    let b = m.default_base_pose;
    let e = Stance::new(
        &m,
        &wall,
        "s",
        b,
        &[("fl_upper", "fl_jug")],
        &[],
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("end effector 'fl_upper'"), "{e}");
    let e = Stance::new(
        &m,
        &wall,
        "s",
        b,
        &[("fl_finger", "nope")],
        &[],
        &Default::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("hold 'nope'"), "{e}");
    // A hold 3 m away: unreachable, with the residual.
    let far = ground_holds(&[Vec3::new(3.0, 0.0, 0.0)], &[0.5], "");
    let e = Stance::new(
        &m,
        &far,
        "s",
        b,
        &[("fl_finger", "h0")],
        &[],
        &Default::default(),
    )
    .unwrap_err();
    match &e {
        climb::Error::Unreachable {
            distance,
            end_effector,
            ..
        } => {
            assert_eq!(end_effector, "fl_finger");
            assert!(*distance > 2.0 && *distance < 3.0, "{distance}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn inverse_kinematics_puts_every_finger_on_its_hold_within_limits() {
    // The wall stances with their joints dropped: IK must find them again (or another
    // solution) with the fingers on the holds.
    let m = lemur();
    let wall = holds("lemur_wall");
    let mut spec = wall.stance("feasible").unwrap().clone();
    spec.joints.clear();
    let s = Stance::from_spec(&m, &wall, &spec, &Default::default()).unwrap();
    assert_eq!(s.solved.len(), 12);
    assert!(s.residuals.iter().all(|r| *r < 1e-9), "{:?}", s.residuals);
    for (i, j) in m.coordinates().iter().enumerate() {
        let j = &m.joints()[j.idx()];
        assert!(s.q[i] >= j.lower - 1e-12 && s.q[i] <= j.upper + 1e-12);
    }
}

#[test]
fn simplex_and_interior_point_agree_on_every_linear_variant() {
    let m = lemur();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let variants = [
        Variant::Torque { centering: 0.0 },
        Variant::Torque { centering: 0.02 },
        Variant::MinMaxTorqueRatio,
        Variant::TorqueElastic { cap: 2.0 },
        Variant::FrictionElastic,
        Variant::WrenchElastic,
        Variant::NearestWrench,
    ];
    let (mut solved, mut infeasible) = (0, 0);
    for i in 0..30 {
        let (set, s) = random_stance(&m, &mut rng);
        let mut data = Data::new(&m);
        climb::update_kinematics(&m, &mut data, &s.base, &s.q, &set.gravity).unwrap();
        // A desired wrench, as a controller asks (the nearest-wrench variant needs one).
        let w: Vec<f64> = (0..6).map(|_| rng.random_range(-2.0..2.0)).collect();
        for variant in variants {
            let mut results = Vec::new();
            for method in [Method::InteriorPoint, Method::Simplex, Method::Auto] {
                let ps = climb::statics::ProgramSettings {
                    torque_limit: Some(1.5),
                    method,
                    ..Default::default()
                };
                let mut p = ForceProgram::new(&m, &set, &s.contacts, variant, &ps).unwrap();
                p.update(&data, &w).unwrap();
                // The simplex alone (solve_robust would fall back to clarabel).
                let st = match method {
                    Method::Simplex => p.solve(),
                    _ => p.solve_robust(),
                };
                results.push((st, p.objective()));
            }
            match (results[0], results[1]) {
                ((Status::Solved { .. }, a), (Status::Solved { .. }, b)) => {
                    assert!(
                        (a - b).abs() <= 1e-6 * (1.0 + a.abs()),
                        "stance {i} {variant:?}: interior point {a}, simplex {b}"
                    );
                    solved += 1;
                }
                ((Status::Infeasible, _), (Status::Infeasible, _)) => infeasible += 1,
                (a, b) => panic!("stance {i} {variant:?}: interior point {a:?}, simplex {b:?}"),
            }
        }
    }
    assert!(
        solved > 100 && infeasible > 10,
        "{solved} solved, {infeasible} infeasible"
    );
}

#[test]
fn regression_min_max_objective_gives_a_verdict_not_a_solver_failure() {
    // The min-max objective lifts the limits to s·τmax by design: its solution used to be
    // verified against τmax itself and reported as a solver failure ("violates the torque
    // limit of 'fl_shoulder' (5.011 > 3)"). Above s = 1 the stance is infeasible, with the
    // torque diagnosis; at or below it, feasible with s as the objective.
    let m = lemur();
    let wall = holds("lemur_wall");
    let settings = CheckSettings {
        objective: Objective::MinMaxTorqueRatio,
        ..Default::default()
    };
    for (stance, ratio) in [("overloaded", 1.6704), ("three_limbs", 1.2538)] {
        let (_, r) = run(&m, &wall, stance, &settings);
        assert_eq!(r.verdict, Verdict::Infeasible, "{stance}: {:?}", r.verdict);
        assert!((r.min_max_torque_ratio.unwrap() - ratio).abs() < 1e-4);
        assert!(r.diagnosis.iter().any(
            |d| matches!(d.cause, Cause::TorqueRatio { needed } if (needed - ratio).abs() < 1e-4)
        ));
        assert!(r.diagnosis.iter().any(
            |d| matches!(&d.cause, Cause::TorqueLimit { needed, limit, .. } if needed > limit)
        ));
        assert_eq!(r.objective, None);
    }
    let (s, r) = run(&m, &wall, "feasible", &settings);
    assert_eq!(r.verdict, Verdict::Feasible);
    let ratio = r.min_max_torque_ratio.unwrap();
    assert!((r.objective.unwrap() - ratio).abs() < 1e-6 && ratio < 1.0);
    assert_valid(&m, &wall, &s, &r);
}

#[test]
fn regression_hold_overload_is_diagnosed_when_no_forces_exist() {
    // Every hold limited to 5 N under a 7 kg robot: no forces exist at all, and the diagnosis
    // used to name nothing but a 0 N "balance" gap. It must name the overloaded holds, with
    // the least total overload m·g − 4·5 N, and still do so when a joint is out of range too
    // (a joint-range entry used to stop the diagnosis before it looked at the holds).
    let narrow = std::fs::read_to_string(repo("robots/lemur.urdf"))
        .unwrap()
        .replace(r#"lower="-2.2" upper="2.2""#, r#"lower="-1.0" upper="1.0""#);
    let narrow = bundled_from_str(&narrow, "lemur");
    let mut flat = holds("flat");
    for h in flat.holds_mut() {
        h.max_normal_force = Some(5.0);
    }
    for (model, out_of_range) in [(lemur(), false), (narrow, true)] {
        let (_, r) = run(&model, &flat, "stand", &CheckSettings::default());
        assert_eq!(r.verdict, Verdict::Infeasible);
        let over: f64 = r
            .diagnosis
            .iter()
            .filter_map(|d| match d.cause {
                Cause::HoldOverload { needed, limit, .. } => Some(needed - limit),
                _ => None,
            })
            .sum();
        let weight = model.mass * 9.81;
        assert_relative_eq!(over, weight - 20.0, max_relative = 1e-5);
        assert!(
            !r.diagnosis
                .iter()
                .any(|d| matches!(d.cause, Cause::NoBalance { .. })),
            "{:?}",
            r.diagnosis
        );
        let ranges = r
            .diagnosis
            .iter()
            .filter(|d| matches!(d.cause, Cause::JointRange { .. }))
            .count();
        assert_eq!(ranges > 0, out_of_range, "{:?}", r.diagnosis);
    }
}

#[test]
fn regression_simplex_tolerance_ignores_a_huge_hold_limit() {
    // A hold limit of 1e9 N loosened the simplex's feasibility tolerance to about 1 N (it was
    // relative to every right-hand side): the min-max ratio came out 0.440 for 0.133.
    let m = lemur();
    let mut flat = holds("flat");
    let i = flat.hold("g_fl").unwrap();
    flat.hold_mut(i).max_normal_force = Some(1e9);
    let mut ratios = Vec::new();
    for method in [Method::InteriorPoint, Method::Simplex, Method::Auto] {
        let mut cs = CheckSettings::default();
        cs.program.method = method;
        let (_, r) = run(&m, &flat, "stand", &cs);
        assert_eq!(r.verdict, Verdict::Feasible);
        ratios.push((r.min_max_torque_ratio.unwrap(), r.objective.unwrap()));
    }
    assert_relative_eq!(ratios[1].0, 0.13306, epsilon = 1e-4);
    assert_relative_eq!(ratios[1].0, ratios[0].0, max_relative = 1e-6);
    // The default is the simplex here (pyramids); the interior point's friction search stops
    // within its own tolerance (3e-5 relative on J1 at the margins found).
    assert_eq!(ratios[2], ratios[1]);
    assert_relative_eq!(ratios[1].1, ratios[0].1, max_relative = 1e-4);
}

#[test]
fn regression_an_unloaded_contact_uses_no_friction() {
    // rr_ledge carried 1.2e-9 N and was reported at 260 % friction usage in a feasible
    // answer (a ratio of two round-offs).
    let m = lemur();
    let mut wall = holds("lemur_wall");
    let i = wall.hold("fl_jug").unwrap();
    wall.hold_mut(i).friction = None;
    wall.hold_mut(i).cone = climb::holds::ConeSpec::Edges(vec![
        Vec3::new(0.152, 0.0, 1.086),
        Vec3::new(-0.784037207, 0.729873354, 0.812989148),
        Vec3::new(-0.712, -0.779422863, 0.834),
    ]);
    // J1 (the case found), and the default margins, whose last stage is the interior point's
    // friction search on exact cones (balanced to 2e-7 N of 69 N).
    for (objective, residual) in [(Objective::Torque, 1e-7), (Objective::Margins, 1e-6)] {
        let mut cs = CheckSettings {
            objective,
            centering: 1.0,
            ..Default::default()
        };
        cs.program.cone = ConeMode::Exact;
        cs.program.torque_limit = Some(10.0);
        let (_, r) = run(&m, &wall, "feasible", &cs);
        assert_eq!(r.verdict, Verdict::Feasible);
        assert!(
            r.equilibrium_residual < residual,
            "{}",
            r.equilibrium_residual
        );
        for c in &r.contacts {
            if let Some(u) = c.friction_usage {
                assert!(
                    u <= 1.0 + 1e-6,
                    "{}: usage {u} at {} N",
                    c.hold,
                    c.normal_force
                );
                if c.force.norm() < 1e-6 {
                    assert_eq!(u, 0.0, "{}", c.hold);
                }
            }
        }
    }
}

/// `robots/lemur.urdf` with every mass, inertia and effort limit multiplied by `k`: the same
/// stance problem in other units, whose verdicts, ratios and J1 must not change.
fn heavier_lemur(k: f64) -> Model {
    let text = std::fs::read_to_string(repo("robots/lemur.urdf")).unwrap();
    let mut out = String::new();
    let mut rest = text.as_str();
    let keys = [
        "<mass value=\"",
        "ixx=\"",
        "ixy=\"",
        "ixz=\"",
        "iyy=\"",
        "iyz=\"",
        "izz=\"",
        "effort=\"",
    ];
    while let Some((at, key)) = keys
        .iter()
        .filter_map(|k| rest.find(k).map(|i| (i, *k)))
        .min()
    {
        let start = at + key.len();
        let end = start + rest[start..].find('"').unwrap();
        let v: f64 = rest[start..end].parse().unwrap();
        out.push_str(&rest[..start]);
        out.push_str(&format!("{:e}", v * k));
        rest = &rest[end..];
    }
    out.push_str(rest);
    bundled_from_str(&out, "lemur")
}

#[test]
fn regression_the_check_does_not_depend_on_the_units_of_mass() {
    // At 1e3–1e4 times the mass (and limits), the interior point said "solved" at a min-max
    // ratio of 1.108 for 0.746 (so the min-max objective called a feasible stance infeasible)
    // and J1 5.99 for 4.767.
    let wall = holds("lemur_wall");
    let settings = |objective| CheckSettings {
        objective,
        ..Default::default()
    };
    for stance in ["feasible", "overloaded"] {
        let (_, base) = run(&lemur(), &wall, stance, &settings(Objective::Torque));
        for k in [1e2, 1e4] {
            let m = heavier_lemur(k);
            for objective in [Objective::Torque, Objective::MinMaxTorqueRatio] {
                let (_, r) = run(&m, &wall, stance, &settings(objective));
                let what = format!("{stance} ×{k:e} {objective:?}");
                assert_eq!(r.feasible(), base.feasible(), "{what}");
                assert_relative_eq!(
                    r.min_max_torque_ratio.unwrap(),
                    base.min_max_torque_ratio.unwrap(),
                    max_relative = 1e-6
                );
                if objective == Objective::Torque && r.feasible() {
                    assert_relative_eq!(
                        r.objective.unwrap(),
                        base.objective.unwrap(),
                        max_relative = 1e-6
                    );
                }
            }
        }
    }
}

#[test]
fn the_friction_an_infeasible_stance_needs_is_bracketed_exactly() {
    // The wall stance with half its friction does not hold; the factor on every μ it needs
    // is found to 1e-4: just above it the stance holds, just below it does not, and it
    // matches the max-friction-margin optimum ρ* of the full-friction stance (ρ*·μ is the
    // least friction that holds, either way).
    let m = lemur();
    let wall = holds("lemur_wall");
    let half = wall.with_friction_scaled(0.5);
    let (_, r) = run(&m, &half, "feasible", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    let k = r.friction_scale_needed.expect("some friction holds it");
    assert!(k > 1.0 && k < 2.0, "{k}");
    for (factor, holds) in [(1.0 + 1e-3, true), (1.0 - 1e-3, false)] {
        let set = half.with_friction_scaled(k * factor);
        let (_, r) = run(&m, &set, "feasible", &CheckSettings::default());
        assert_eq!(r.feasible(), holds, "×{factor}");
    }
    let (_, best) = run(
        &m,
        &wall,
        "feasible",
        &CheckSettings {
            objective: Objective::MaxFrictionMargin,
            ..Default::default()
        },
    );
    let rho = best.objective.unwrap();
    assert_relative_eq!(k * 0.5, rho, max_relative = 2e-4);
    // No friction lets the overloaded stance meet its torque limits: none is given.
    let (_, r) = run(&m, &wall, "overloaded", &CheckSettings::default());
    assert_eq!(r.friction_scale_needed, None);
}

#[test]
fn a_passive_joint_that_cannot_be_balanced_is_named_with_the_torque_it_needs() {
    // The Free-Flyer with passive elbows (effort="0") in the chimney: no forces hold both
    // elbows at zero torque, and the diagnosis said "0.00 N of force and 0.00 N·m of moment
    // are missing" (a balance it did not lack). It names the passive joints now.
    let text = std::fs::read_to_string(repo("robots/free_flyer.urdf")).unwrap();
    let mut passive = String::new();
    let mut rest = text.as_str();
    for joint in ["left_elbow", "right_elbow"] {
        let at = rest.find(&format!("<joint name=\"{joint}\"")).unwrap();
        let lim = at + rest[at..].find("effort=\"5\"").unwrap();
        passive.push_str(&rest[..lim]);
        passive.push_str("effort=\"0\"");
        rest = &rest[lim + "effort=\"5\"".len()..];
    }
    passive.push_str(rest);
    let ff = bundled_from_str(&passive, "free_flyer");
    let (_, r) = run(&ff, &holds("chimney"), "start", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    let passive: Vec<(&str, f64)> = r
        .diagnosis
        .iter()
        .filter_map(|d| match &d.cause {
            Cause::TorqueLimit {
                joint,
                needed,
                limit,
            } if *limit == 0.0 => Some((joint.as_str(), *needed)),
            _ => None,
        })
        .collect();
    assert!(!passive.is_empty(), "{:?}", r.diagnosis);
    assert!(
        passive
            .iter()
            .all(|(j, n)| j.ends_with("_elbow") && *n > 0.1),
        "{passive:?}"
    );
    assert!(
        !r.diagnosis
            .iter()
            .any(|d| matches!(d.cause, Cause::NoBalance { .. })),
        "{:?}",
        r.diagnosis
    );
}

/// The largest torque usage and the largest friction usage of a feasible report.
fn usages(r: &CheckReport) -> (f64, f64) {
    let t = r
        .joints
        .iter()
        .filter_map(|j| j.limit.filter(|l| *l > 0.0).map(|l| j.torque.abs() / l))
        .fold(0.0, f64::max);
    let f = r
        .contacts
        .iter()
        .filter_map(|c| c.friction_usage)
        .fold(0.0, f64::max);
    (t, f)
}

#[test]
fn the_default_reports_the_forces_with_the_largest_common_margin() {
    let m = lemur();
    let wall = holds("lemur_wall");
    let (s, r) = run(&m, &wall, "feasible", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Feasible);
    assert_valid(&m, &wall, &s, &r);
    // Torques and friction both at 86.3 % at most: a common margin of 13.7 %.
    let (t, f) = usages(&r);
    assert!(t <= 0.8634 && f <= 0.8634, "{t} {f}");
    assert_relative_eq!(t.max(f), 0.8633, epsilon = 2e-4);
    assert_relative_eq!(r.friction_margin.unwrap(), 1.0 - f, epsilon = 1e-12);
    // The paper's J1 optimum of the same stance is a vertex at the limits: two elbows at
    // 100 % and a finger at 96 % friction usage.
    let j1 = CheckSettings {
        objective: Objective::Torque,
        ..Default::default()
    };
    let (_, rj) = run(&m, &wall, "feasible", &j1);
    let (tj, fj) = usages(&rj);
    assert!(tj > 0.9999 && fj > 0.955, "{tj} {fj}");
    assert!(r.torque_term.unwrap() >= rj.torque_term.unwrap() - 1e-9);
    // The margin is the largest: 2e-3 more and no force distribution holds.
    let mut data = Data::new(&m);
    climb::update_kinematics(&m, &mut data, &s.base, &s.q, &wall.gravity).unwrap();
    let common = 1.0 - t.max(f);
    for (extra, holds_it) in [(-2e-3, true), (2e-3, false)] {
        let scale = 1.0 - common - extra;
        let ps = climb::statics::ProgramSettings {
            torque_scale: scale,
            ..Default::default()
        };
        let mut p = ForceProgram::new(
            &m,
            &wall,
            &s.contacts,
            Variant::Torque { centering: 0.0 },
            &ps,
        )
        .unwrap();
        p.set_friction_scale(scale);
        p.update(&data, &[0.0; 6]).unwrap();
        let st = p.solve_robust();
        assert_eq!(
            matches!(st, Status::Solved { .. }),
            holds_it,
            "{extra}: {st:?}"
        );
    }
}

#[test]
fn base_auto_finds_a_pose_that_holds_a_stance_the_designed_base_cannot() {
    // Lemur on three holds: at the hold set's base the lifted limb leaves the other three
    // over their 3 N·m (min-max ratio 1.254); the searched base holds it, collision-free.
    let m = lemur();
    let wall = holds("lemur_wall");
    let mut spec = wall.stance("three_limbs").unwrap().clone();
    let (_, designed) = run(&m, &wall, "three_limbs", &CheckSettings::default());
    assert_eq!(designed.verdict, Verdict::Infeasible);
    assert!(designed.min_max_torque_ratio.unwrap() > 1.2);
    spec.joints.clear();
    spec.base = None;
    let cm = climb::collision::CollisionModel::new(&m, &Default::default()).unwrap();
    let env = climb::collision::Environment::from_holds(&wall).unwrap();
    let found = climb::check::find_base(
        &m,
        &wall,
        &spec,
        &CheckSettings::default(),
        Some((&cm, &env)),
    )
    .unwrap();
    assert_eq!(found.report.verdict, Verdict::Feasible);
    assert!(found.report.collisions.is_empty());
    assert!(found.report.min_max_torque_ratio.unwrap() < 0.9);
    assert!(found.score < 1.0);
    assert!(found.stance.residuals.iter().all(|r| *r < 1e-4));
    assert_valid(&m, &wall, &found.stance, &found.report);
    // The chassis stays on the free side of the wall (x > 0 is free space).
    assert!(found.stance.base.translation.vector.x > 0.0);
    // Only a floating base is searched; a stance needs contacts.
    let ff = Model::from_urdf_file(repo("robots/free_flyer.urdf")).unwrap();
    let chimney = holds("chimney");
    let e = climb::check::find_base(
        &ff,
        &chimney,
        chimney.stance("start").unwrap(),
        &CheckSettings::default(),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("planar base"), "{e}");
    spec.contacts.clear();
    let e = climb::check::find_base(&m, &wall, &spec, &CheckSettings::default(), None).unwrap_err();
    assert!(e.to_string().contains("no contacts"), "{e}");
}

#[test]
fn the_pull_an_upside_down_stance_needs_is_bracketed_exactly() {
    // Lemur's ground stance with gravity reversed: it hangs from the "ground" and its feet
    // must pull. The adhesion needed is at least m·g/4 (one of four holds pulls that much)
    // and at most m·g; given to every hold 0.1 % more it holds, 0.1 % less it does not.
    let m = lemur();
    let mut flat = holds("flat");
    flat.gravity = -flat.gravity;
    let (s, r) = run(&m, &flat, "stand", &CheckSettings::default());
    assert_eq!(r.verdict, Verdict::Infeasible);
    let a = r.adhesion_needed.unwrap();
    let weight = m.mass * 9.81;
    assert!(a >= weight / 4.0 - 1e-6 && a <= weight, "{a}");
    for (k, holds_it) in [(1.001, true), (0.999, false)] {
        let mut pulled = flat.clone();
        for h in pulled.holds_mut() {
            h.max_pull_force = a * k;
        }
        let r = check(&m, &pulled, &s, &CheckSettings::default()).unwrap();
        assert_eq!(
            r.verdict == Verdict::Feasible,
            holds_it,
            "{k}: {:?}",
            r.diagnosis
        );
    }
    // A stance that holds needs none.
    let (_, r) = run(&m, &holds("flat"), "stand", &CheckSettings::default());
    assert_eq!(r.adhesion_needed, None);
}

/// Lemur's wall stance (`feasible`), its kinematics, and program settings with a limit row
/// on every contact and torque limits raised to 10 N·m (on three limbs it needs 3.8).
fn lemur_wall_at_10_nm() -> (
    Model,
    HoldSet,
    Stance,
    Data,
    climb::statics::ProgramSettings,
) {
    let m = Model::from_urdf_file(repo("robots/lemur.urdf")).unwrap();
    let h = HoldSet::from_file(repo("holds/lemur_wall.yaml")).unwrap();
    let s = Stance::from_spec(&m, &h, h.stance("feasible").unwrap(), &Default::default()).unwrap();
    let mut data = Data::new(&m);
    climb::update_kinematics(&m, &mut data, &s.base, &s.q, &h.gravity).unwrap();
    let ps = climb::statics::ProgramSettings {
        torque_limit: Some(10.0),
        normal_limits: true,
        ..Default::default()
    };
    (m, h, s, data, ps)
}

#[test]
fn a_contact_unloaded_by_its_normal_limit_hands_its_load_to_the_others() {
    // The Lemur wall stance's J1 program with a limit row on every contact: contact 3's
    // normal force bounded to half of what it carried, then to nothing; the others take
    // the load (the forces still carry the weight), and lifting the bound restores the
    // first solution. Torque limits raised to 10 N·m: on three limbs Lemur needs 3.8.
    let (m, h, s, data, ps) = lemur_wall_at_10_nm();
    let variant = Variant::Torque { centering: 0.0 };
    let mut p = ForceProgram::build(&m, &h, &s.contacts, variant, &ps, &data).unwrap();
    let normal = |p: &ForceProgram, i: usize| p.force(i).dot(&h.get(s.contacts[i].hold).normal);
    let weight = |p: &ForceProgram| (0..4).map(|i| p.force(i)).sum::<Vec3>();
    let w = Vec3::new(0.0, 0.0, m.mass * 9.81);
    assert!(matches!(p.solve(), Status::Solved { .. }));
    let (j0, f3) = (p.objective(), normal(&p, 3));
    assert!(f3 > 1.0, "contact 3 carries {f3} N");
    for limit in [0.5 * f3, 0.0] {
        p.set_normal_limit(3, Some(limit)).unwrap();
        assert!(matches!(p.solve(), Status::Solved { .. }), "limit {limit}");
        assert!(normal(&p, 3) <= limit + 1e-7, "{} > {limit}", normal(&p, 3));
        assert!(
            (weight(&p) - w).norm() < 1e-6 * w.norm(),
            "{:?}",
            weight(&p)
        );
        assert!(p.objective() >= j0 - 1e-9);
    }
    assert!(
        p.force(3).norm() < 1e-7,
        "unloaded contact still pushes {:?}",
        p.force(3)
    );
    p.set_normal_limit(3, None).unwrap();
    assert!(matches!(p.solve(), Status::Solved { .. }));
    assert_relative_eq!(p.objective(), j0, max_relative = 1e-9);
    // Bad limits, and a program without the rows, are refused.
    for bad in [Some(-1.0), Some(f64::NAN), Some(f64::INFINITY)] {
        assert!(p.set_normal_limit(3, bad).is_err(), "{bad:?}");
    }
    assert!(p.set_normal_limit(4, Some(1.0)).is_err());
    let ps0 = climb::statics::ProgramSettings::default();
    let mut q = ForceProgram::build(&m, &h, &s.contacts, variant, &ps0, &data).unwrap();
    assert!(q.set_normal_limit(0, Some(1.0)).is_err());
}

#[test]
fn a_least_normal_force_keeps_the_lightest_contact_loaded_inside_its_cone() {
    // The Lemur wall stance's J1 program: the contact the optimum loads least is asked for
    // 5 N more than it carried. It gets at least that, the forces still carry the weight
    // and the joint torques hold them (τ = g − Σ Jᵀf within the limits), every force stays
    // in its friction cone, the optimum is no better than before;
    // capped by a smaller normal-force limit it carries exactly the limit; asked for nothing
    // again, the first solution returns.
    let (m, h, s, data, ps) = lemur_wall_at_10_nm();
    let variant = Variant::Torque { centering: 0.0 };
    let rows = climb::statics::ProgramSettings {
        least_normal_rows: true,
        ..ps.clone()
    };
    let mut p = ForceProgram::build(&m, &h, &s.contacts, variant, &rows, &data).unwrap();
    let hold = |i: usize| h.get(s.contacts[i].hold);
    let normal = |p: &ForceProgram, i: usize| p.force(i).dot(&hold(i).normal);
    let w = Vec3::new(0.0, 0.0, m.mass * 9.81);
    assert!(matches!(p.solve(), Status::Solved { .. }));
    let j0 = p.objective();
    let (k, fk) = (0..4)
        .map(|i| (i, normal(&p, i)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let least = fk + 5.0;
    p.set_least_normal_force(k, least).unwrap();
    assert_eq!(p.least_normal_force(k), least);
    assert!(matches!(p.solve(), Status::Solved { .. }));
    assert!(normal(&p, k) >= least - 1e-7, "{} < {least}", normal(&p, k));
    let total = (0..4).map(|i| p.force(i)).sum::<Vec3>();
    assert!((total - w).norm() < 1e-6 * w.norm(), "{total:?}");
    let mut tau = vec![0.0; m.nq()];
    p.joint_torques(&data, &mut tau);
    // (By hand: g − Σ Jᵢᵀ fᵢ with the Jacobians' transposes.)
    let mut reference = data.gravity.clone();
    for i in 0..4 {
        let jt = data.contact_jacobians[s.contacts[i].end_effector.idx()].transpose();
        reference -= jt * p.force(i);
    }
    for (a, b) in tau.iter().zip(reference.iter().skip(m.joint_offset())) {
        assert!((a - b).abs() < 1e-9 && a.abs() <= 10.0 + 1e-7, "{a} vs {b}");
    }
    for i in 0..4 {
        let (f, n) = (p.force(i), hold(i).normal);
        let tangential = (f - n * f.dot(&n)).norm();
        let mu = hold(i).friction.unwrap();
        assert!(tangential <= mu * f.dot(&n) + 1e-7, "contact {i}: {f:?}");
    }
    assert!(p.objective() >= j0 - 1e-9);
    // Capped by a smaller limit (a contact being unloaded): exactly the limit.
    p.set_normal_limit(k, Some(1.0)).unwrap();
    assert_eq!(p.least_normal_force(k), 1.0);
    assert!(matches!(p.solve(), Status::Solved { .. }));
    assert!((normal(&p, k) - 1.0).abs() < 1e-7, "{}", normal(&p, k));
    p.set_normal_limit(k, None).unwrap();
    p.set_least_normal_force(k, 0.0).unwrap();
    assert!(matches!(p.solve(), Status::Solved { .. }));
    assert_relative_eq!(p.objective(), j0, max_relative = 1e-9);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(p.set_least_normal_force(k, bad).is_err(), "{bad}");
    }
    assert!(p.set_least_normal_force(4, 1.0).is_err());
    // Without the rows the program says so.
    let mut q = ForceProgram::build(&m, &h, &s.contacts, variant, &ps, &data).unwrap();
    assert!(q.set_least_normal_force(0, 1.0).is_err());
}
