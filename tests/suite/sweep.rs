//! `climb::sweep` and `climb sweep`: every point is the check of its stance, shards and
//! threads do not change a line, random samples are reproducible, bad input is exit 2.

use crate::common::climb;

use approx::assert_relative_eq;
use climb::check::{check_with, CheckSettings, Objective, Verdict};
use climb::sweep::{run, Axis, Param, PointResult, PointStatus, Sampling, Sweep};
use climb::{HoldSet, Model, Stance};

fn lemur() -> Model {
    Model::from_urdf_file("robots/lemur.urdf").unwrap()
}

fn wall() -> HoldSet {
    HoldSet::from_file("holds/lemur_wall.yaml").unwrap()
}

/// The wall stance with its joints as the start (not held), and `axes`.
fn wall_sweep(holds: &HoldSet, axes: Vec<Axis>, sampling: Sampling) -> Sweep {
    let mut spec = holds.stance("feasible").unwrap().clone();
    let start = std::mem::take(&mut spec.joints);
    Sweep {
        spec,
        start,
        axes,
        sampling,
    }
}

fn axis(m: &Model, h: &HoldSet, name: &str, lo: f64, hi: f64, n: usize) -> Axis {
    Axis {
        param: Param::parse(m, h, name).unwrap(),
        lo,
        hi,
        n,
    }
}

fn collect(
    m: &Model,
    h: &HoldSet,
    sw: &Sweep,
    cs: &CheckSettings,
    range: std::ops::Range<usize>,
) -> Vec<PointResult> {
    let mut out = Vec::new();
    run(m, h, sw, cs, None, range, &|_| {}, |r| {
        out.push(r.clone());
        Ok(())
    })
    .unwrap();
    out
}

#[test]
fn every_point_is_the_check_of_its_stance() {
    let (m, h) = (lemur(), wall());
    let sw = wall_sweep(
        &h,
        vec![
            axis(&m, &h, "base.y", -0.04, 0.04, 3),
            axis(&m, &h, "base.z", 0.46, 0.54, 3),
            axis(&m, &h, "torque_limit", 2.0, 3.0, 2),
        ],
        Sampling::Grid,
    );
    let cs = CheckSettings {
        collision: None,
        ..Default::default()
    };
    let res = collect(&m, &h, &sw, &cs, 0..sw.len());
    assert_eq!(res.len(), 18);
    let mut feasible = 0;
    for r in &res {
        // The grid: the last axis fastest.
        let (i0, i1, i2) = (r.index / 6, (r.index / 2) % 3, r.index % 2);
        assert_relative_eq!(r.values[0], -0.04 + 0.04 * i0 as f64, epsilon = 1e-15);
        assert_relative_eq!(r.values[1], 0.46 + 0.04 * i1 as f64, epsilon = 1e-15);
        assert_relative_eq!(r.values[2], 2.0 + i2 as f64, epsilon = 1e-15);
        // The same stance checked alone, from the point's joints and base.
        let mut base = climb::pose_from_iso(&sw.spec.base.unwrap());
        base[1] = r.values[0];
        base[2] = r.values[1];
        let s = Stance::builder(&m, &h)
            .base(climb::iso_from_pose(&base))
            .contacts(sw.spec.contacts.iter().cloned())
            .joints(
                r.q.iter()
                    .enumerate()
                    .map(|(i, q)| (m.coordinate_name(i).to_string(), *q)),
            )
            .build()
            .unwrap();
        let mut one = cs.clone();
        one.program.torque_limit = Some(r.values[2]);
        let c = check_with(&m, &h, &s, &one, None).unwrap();
        let tol = 1e-9;
        assert_relative_eq!(
            r.min_max_torque_ratio.unwrap(),
            c.min_max_torque_ratio.unwrap(),
            max_relative = tol
        );
        match c.verdict {
            Verdict::Feasible => {
                feasible += 1;
                assert_eq!(r.status, PointStatus::Feasible);
                assert_relative_eq!(
                    r.objective.unwrap(),
                    c.objective.unwrap(),
                    max_relative = tol
                );
                assert_relative_eq!(
                    r.friction_margin.unwrap(),
                    c.friction_margin.unwrap(),
                    max_relative = 1e-7
                );
                let lim = r.limiting.as_ref().unwrap();
                assert!(lim.kind == "torque" || lim.kind == "friction");
                assert!(lim.value <= 1.0 + 1e-9 && lim.value > 0.0);
            }
            _ => assert_eq!(r.status, PointStatus::Infeasible),
        }
    }
    // At 2 N·m some points fail: the sweep crosses the torque boundary.
    assert!(feasible > 0 && feasible < 18, "{feasible} of 18 feasible");
}

#[test]
fn shards_and_threads_give_the_same_lines_and_samples_are_reproducible() {
    let (m, h) = (lemur(), wall());
    let sw = wall_sweep(
        &h,
        vec![
            axis(&m, &h, "base.y", -0.05, 0.05, 0),
            axis(&m, &h, "friction", 0.01, 1.5, 0),
        ],
        Sampling::Random {
            samples: 150,
            seed: 7,
        },
    );
    let cs = CheckSettings {
        collision: None,
        objective: Objective::Torque,
        ..Default::default()
    };
    let whole = collect(&m, &h, &sw, &cs, 0..sw.len());
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut sharded = Vec::new();
    for i in 0..3 {
        let r = sw.shard_range(i, 3).unwrap();
        sharded.extend(one_thread.install(|| collect(&m, &h, &sw, &cs, r)));
    }
    assert_eq!(whole, sharded);
    // A range starting inside a block replays its first points: the same lines.
    assert_eq!(collect(&m, &h, &sw, &cs, 70..90), whole[70..90].to_vec());
    for r in &whole {
        assert!((-0.05..=0.05).contains(&r.values[0]));
        assert!((0.01..=1.5).contains(&r.values[1]));
    }
    // Low friction fails somewhere, ample friction holds somewhere.
    assert!(whole.iter().any(|r| r.status == PointStatus::Feasible));
    assert!(whole.iter().any(|r| r.status == PointStatus::Infeasible
        && r.limiting.as_ref().is_some_and(|l| l.kind == "friction")));
    let other = Sweep {
        sampling: Sampling::Random {
            samples: 150,
            seed: 8,
        },
        ..sw.clone()
    };
    let mut v = [0.0; 2];
    other.point(0, &mut v);
    assert_ne!(v[0], whole[0].values[0]);
    assert!(sw.shard_range(3, 3).is_err() && sw.shard_range(0, 0).is_err());
}

#[test]
fn an_unreachable_point_is_a_result_naming_the_limb() {
    let (m, h) = (lemur(), wall());
    let sw = wall_sweep(
        &h,
        vec![axis(&m, &h, "base.x", 0.07, 0.9, 2)],
        Sampling::Grid,
    );
    let cs = CheckSettings {
        collision: None,
        ..Default::default()
    };
    let res = collect(&m, &h, &sw, &cs, 0..2);
    assert_eq!(res[0].status, PointStatus::Feasible);
    assert_eq!(res[1].status, PointStatus::Unreachable);
    let l = res[1].limiting.as_ref().unwrap();
    assert_eq!(l.kind, "reach");
    assert!(l.value > 0.5, "{l:?}");
    assert!(res[1].message.as_ref().unwrap().contains("cannot reach"));
}

#[test]
fn cli_writes_one_finite_line_per_point_a_summary_and_an_svg() {
    let dir = std::env::temp_dir().join(format!("climb-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let jsonl = dir.join("points.jsonl");
    let svg = dir.join("map.svg");
    let o = climb(&[
        "sweep",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "feasible",
        "--vary",
        "base.y=-0.05:0.05:4",
        "--vary",
        "base.z=0.45:0.55:3",
        "--jsonl",
        jsonl.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["points"], 12);
    let text = std::fs::read_to_string(&jsonl).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 12);
    let feasible = lines.iter().filter(|l| l["feasible"] == true).count();
    assert_eq!(summary["feasible"], feasible);
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["index"], i);
        assert!(l["params"]["base.y"].is_f64() && l["params"]["base.z"].is_f64());
        if l["status"] == "feasible" {
            for k in [
                "objective",
                "min_max_torque_ratio",
                "friction_margin",
                "torque_margin",
            ] {
                assert!(l[k].as_f64().unwrap().is_finite(), "{k}: {l}");
            }
        }
    }
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.matches("<rect").count() >= 12);
    // Shards concatenate into the whole run's file.
    let mut cat = String::new();
    for i in 0..2 {
        let part = dir.join(format!("part{i}.jsonl"));
        let o = climb(&[
            "sweep",
            "robots/lemur.urdf",
            "holds/lemur_wall.yaml",
            "--stance",
            "feasible",
            "--vary",
            "base.y=-0.05:0.05:4",
            "--vary",
            "base.z=0.45:0.55:3",
            "--shard",
            &format!("{i}/2"),
            "--threads",
            "1",
            "--jsonl",
            part.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0));
        cat += &std::fs::read_to_string(&part).unwrap();
    }
    assert_eq!(cat, text);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_bad_sweeps_are_exit_2_naming_the_input() {
    let base = [
        "sweep",
        "robots/lemur.urdf",
        "holds/lemur_wall.yaml",
        "--stance",
        "feasible",
    ];
    for (extra, needle) in [
        (vec!["--vary", "base.w=0:1:3"], "base.w"),
        (vec!["--vary", "base.y=nan:1:3"], "nan"),
        (vec!["--vary", "base.y=0:1:0"], "0 points"),
        (vec!["--vary", "hold.nope.x=0:1:2"], "nope"),
        (vec!["--vary", "joint.nope=0:1:2"], "nope"),
        (vec!["--vary", "friction=-1:1:2"], "positive"),
        (vec!["--vary", "torque_limit=-1:1:2"], "non-negative"),
        (vec!["--vary", "base.y=0:1:2", "--shard", "2/2"], "--shard"),
        (vec!["--vary", "base.y=0:1:2", "--shard", "x"], "--shard"),
        (vec!["--vary", "base.y=1:0", "--samples", "5"], "empty"),
        (
            vec!["--vary", "base.y=0:1:2", "--samples", "0"],
            "--samples",
        ),
        (
            vec!["--vary", "base.y=0:1:2", "--vary", "base.y=0:1:2"],
            "twice",
        ),
    ] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(extra.iter());
        let o = climb(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn a_point_whose_solver_fails_is_reported_as_such_never_dropped_nor_feasible() {
    // The interior point given two iterations cannot finish: every point is a genuine
    // solver failure, each in its line and counted as one.
    let (m, h) = (lemur(), wall());
    let sw = wall_sweep(
        &h,
        vec![axis(&m, &h, "base.z", 0.49, 0.51, 3)],
        Sampling::Grid,
    );
    let mut cs = CheckSettings {
        collision: None,
        objective: Objective::Torque,
        ..Default::default()
    };
    cs.program.method = climb::statics::Method::InteriorPoint;
    cs.program.solve.max_iterations = 2;
    let mut lines = Vec::new();
    let summary = run(&m, &h, &sw, &cs, None, 0..3, &|_| {}, |r| {
        lines.push(r.clone());
        Ok(())
    })
    .unwrap();
    assert_eq!(lines.len(), 3);
    for r in &lines {
        assert_eq!(r.status, PointStatus::SolverFailure, "{r:?}");
        assert!(
            r.message.as_deref().unwrap_or("").contains("clarabel"),
            "{r:?}"
        );
        assert!(r.objective.is_none() && r.friction_margin.is_none());
    }
    assert_eq!(
        (summary.solver_failures, summary.feasible, summary.points),
        (3, 0, 3)
    );
}
