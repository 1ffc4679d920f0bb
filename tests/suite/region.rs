//! Support regions: the textbook support polygon on flat ground, a dense grid of single
//! checks (the centre of mass moved as an external moment) inside and outside the polygons,
//! bad input.

use climb::check::{check_with, CheckSettings, Objective, Verdict};
use climb::region::{signed_distance, support_regions, RegionSettings, RegionStatus, Regions};
use climb::{HoldSet, Model, Stance, Vec3};

fn lemur() -> Model {
    Model::from_urdf_file("robots/lemur.urdf").unwrap()
}

fn stance(m: &Model, h: &HoldSet, name: &str) -> Stance {
    Stance::from_spec(m, h, h.stance(name).unwrap(), &Default::default()).unwrap()
}

fn statics() -> CheckSettings {
    CheckSettings {
        collision: None,
        objective: Objective::Torque,
        ..Default::default()
    }
}

/// Convex hull area of 2-D points (gift wrapping; independent of the library's).
fn hull_area(mut p: Vec<[f64; 2]>) -> f64 {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 1e-15 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    let n = h.len();
    (0..n)
        .map(|i| h[i][0] * h[(i + 1) % n][1] - h[i][1] * h[(i + 1) % n][0])
        .sum::<f64>()
        .abs()
        / 2.0
}

#[test]
fn on_flat_ground_with_ample_friction_and_torque_the_region_is_the_support_polygon() {
    let m = lemur();
    let mut h = HoldSet::from_file("holds/flat.yaml").unwrap();
    for k in 0..h.holds().len() {
        h.hold_mut(climb::holds::HoldId(k as u32)).friction = Some(5.0);
    }
    let s = stance(&m, &h, "stand");
    let mut cs = statics();
    cs.program.torque_limit = Some(1e4);
    let r = support_regions(&m, &h, &s, &cs, &RegionSettings::default()).unwrap();
    let data = s.kinematics(&m, &h).unwrap();
    let feet: Vec<[f64; 2]> = s
        .contacts
        .iter()
        .map(|c| {
            let p = data.contact_positions[c.end_effector.idx()] - r.origin;
            [p.dot(&r.axes[0]), p.dot(&r.axes[1])]
        })
        .collect();
    let polygon = hull_area(feet.clone());
    for g in [&r.torque_limited, &r.friction_only] {
        assert_eq!(g.status, RegionStatus::Found);
        assert!(
            (g.area - polygon).abs() < 1e-6 * polygon,
            "{} vs {polygon}",
            g.area
        );
        assert!(g.outer_area - g.area <= 1e-3 * g.area + 1e-12);
        // Every vertex is a foot.
        for v in &g.vertices {
            let d = feet
                .iter()
                .map(|f| (f[0] - v[0]).hypot(f[1] - v[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-6, "vertex {v:?} is {d} m from every foot");
        }
        assert!(g.bounded);
        // The CoM's margin: its distance to the nearest polygon edge.
        assert_relative_eq_margin(&feet, g.margin);
    }
    // Gravity is -z: the plane is x, y.
    assert!((r.axes[0].cross(&r.axes[1]) - Vec3::z()).norm() < 1e-12);
}

fn assert_relative_eq_margin(feet: &[[f64; 2]], margin: f64) {
    // The feet of `stand` form a convex quadrilateral around the origin: sort by angle.
    let mut f = feet.to_vec();
    f.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
    let d = signed_distance(&f, [0.0, 0.0]);
    assert!((d - margin).abs() < 1e-6, "{d} vs {margin}");
    assert!(margin > 0.0);
}

/// The stance checked with its centre of mass moved by `(a, b)` in the region's plane: the
/// gravity moment `δ × m·g` as an external moment on the base.
fn moved_check(
    m: &Model,
    h: &HoldSet,
    s: &Stance,
    r: &Regions,
    ab: [f64; 2],
    cs: &CheckSettings,
) -> bool {
    let d = r.axes[0] * ab[0] + r.axes[1] * ab[1];
    let moment = d.cross(&(h.gravity * m.mass));
    let mut moved = h.clone();
    moved.external_wrench = [0.0, 0.0, 0.0, moment.x, moment.y, moment.z];
    let rep = check_with(m, &moved, s, cs, None).unwrap();
    assert_ne!(rep.verdict, Verdict::SolverFailure(String::new()));
    rep.verdict == Verdict::Feasible
}

#[test]
fn a_dense_grid_of_checks_agrees_with_both_regions_on_the_wall() {
    let m = lemur();
    let h = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let s = stance(&m, &h, "feasible");
    let cs = statics();
    let t = std::time::Instant::now();
    let r = support_regions(&m, &h, &s, &cs, &RegionSettings::default()).unwrap();
    eprintln!("regions in {:?}", t.elapsed());
    assert!(r.torque_limited.margin > 0.0);
    assert!(r.torque_limited.area < r.friction_only.area);
    let mut free = cs.clone();
    free.program.torque_limit = Some(1e6);
    let mut counted = [0usize; 2];
    for (g, settings) in [(&r.torque_limited, &cs), (&r.friction_only, &free)] {
        assert_eq!(g.status, RegionStatus::Found);
        assert!(g.bounded);
        assert!(g.outer_area >= g.area && g.outer_area - g.area <= 1.5e-3 * g.area);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for v in &g.outer {
            for k in 0..2 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        let n = 14;
        for i in 0..=n {
            for j in 0..=n {
                let ab = [
                    lo[0] - 0.05 * (hi[0] - lo[0]) + 1.1 * (hi[0] - lo[0]) * i as f64 / n as f64,
                    lo[1] - 0.05 * (hi[1] - lo[1]) + 1.1 * (hi[1] - lo[1]) * j as f64 / n as f64,
                ];
                let inner = signed_distance(&g.vertices, ab);
                let outer = signed_distance(&g.outer, ab);
                if inner > 1e-6 {
                    assert!(
                        moved_check(&m, &h, &s, &r, ab, settings),
                        "{ab:?} inside by {inner} is infeasible"
                    );
                    counted[0] += 1;
                } else if outer < -1e-6 {
                    assert!(
                        !moved_check(&m, &h, &s, &r, ab, settings),
                        "{ab:?} outside by {outer} is feasible"
                    );
                    counted[1] += 1;
                }
            }
        }
    }
    assert!(counted[0] > 100 && counted[1] > 100, "{counted:?}");
}

#[test]
fn bad_regions_are_errors_and_an_impossible_stance_is_empty() {
    let m = lemur();
    let mut h = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
    let s = stance(&m, &h, "feasible");
    let bad = RegionSettings {
        tolerance: f64::NAN,
        ..Default::default()
    };
    let e = support_regions(&m, &h, &s, &statics(), &bad).unwrap_err();
    assert!(e.to_string().contains("tolerance"), "{e}");
    // Holds that bear a tenth of the robot's weight between them: no centre of mass works.
    let weight = m.mass * h.gravity.norm();
    let n = h.holds().len();
    for k in 0..n {
        h.hold_mut(climb::holds::HoldId(k as u32)).max_normal_force = Some(0.1 * weight / n as f64);
    }
    let r = support_regions(&m, &h, &s, &statics(), &Default::default()).unwrap();
    assert_eq!(r.friction_only.status, RegionStatus::Empty);
    assert_eq!(r.torque_limited.status, RegionStatus::Empty);
    h.gravity = Vec3::zeros();
    let e = support_regions(&m, &h, &s, &statics(), &Default::default()).unwrap_err();
    assert!(e.to_string().contains("gravity"), "{e}");
}

#[test]
fn cli_region_json_and_exit_codes() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_climb"))
        .args([
            "region",
            "robots/lemur.urdf",
            "holds/flat.yaml",
            "--stance",
            "stand",
            "--json",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let d: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in ["torque_limited", "friction_only"] {
        assert_eq!(d[k]["status"], "found");
        assert!(d[k]["area"].as_f64().unwrap() > 0.3);
        assert_eq!(d[k]["vertices"].as_array().unwrap().len(), 4);
        assert!(d[k]["margin"].as_f64().unwrap() > 0.2);
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_climb"))
        .args([
            "region",
            "robots/lemur.urdf",
            "holds/flat.yaml",
            "--stance",
            "stand",
            "--tolerance",
            "-1",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("tolerance"));
}
