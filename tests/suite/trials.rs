//! Monte Carlo trials: reproducible draws within their distributions, shards that agree
//! with the whole run, statistics re-derived from the lines, CFC ahead of joint control on
//! displaced holds, and bad distributions as exit 2.

use crate::common::climb;

use climb::sim::{run_trials, shard, wilson, ControllerKind, Scenario, TrialResult};

fn collect(sc: &Scenario, seed: u64, range: std::ops::Range<usize>) -> Vec<TrialResult> {
    let mut out = Vec::new();
    let kinds = [ControllerKind::Cfc, ControllerKind::Joint];
    run_trials(sc, &kinds, seed, range, &|_| {}, |t| {
        out.push(t.clone());
        Ok(())
    })
    .unwrap();
    out
}

/// The trial's figures that must not depend on how the trials were split.
fn key(t: &TrialResult) -> String {
    format!("{t:?}")
}

#[test]
fn trials_are_reproducible_within_their_distributions_and_shards_agree() {
    let sc = Scenario::from_file("scenarios/free_flyer_chimney_trials.yaml").unwrap();
    let whole = collect(&sc, 3, 0..12);
    let mut parts = Vec::new();
    for i in 0..3 {
        parts.extend(collect(&sc, 3, shard(12, i, 3).unwrap()));
    }
    assert_eq!(
        whole.iter().map(key).collect::<Vec<_>>(),
        parts.iter().map(key).collect::<Vec<_>>()
    );
    let (_, normal) = match &sc.model.base {
        climb::Base::Planar { normal, tangents } => (tangents, *normal),
        _ => panic!("the Free-Flyer is planar"),
    };
    let mut largest: f64 = 0.0;
    for t in &whole {
        assert!(t.start_error.is_none());
        assert_eq!(t.disturbances.hold_offsets.len(), 2);
        for (_, o) in &t.disturbances.hold_offsets {
            assert!(o.norm() <= 0.025 + 1e-12, "{o:?}");
            assert!(
                o.dot(&normal).abs() < 1e-12,
                "out of the robot's plane: {o:?}"
            );
            largest = largest.max(o.norm());
        }
    }
    assert!(
        largest > 0.015,
        "offsets reach toward the radius: {largest}"
    );
    // Another seed draws other offsets.
    let other = collect(&sc, 4, 0..1);
    assert_ne!(
        other[0].disturbances.hold_offsets,
        whole[0].disturbances.hold_offsets
    );
    // CFC holds on displaced holds; joint-angle control does not.
    let ok = |k: usize| {
        whole
            .iter()
            .filter(|t| climb::sim::succeeded(&t.runs[k]))
            .count()
    };
    assert_eq!(ok(0), 12);
    assert!(ok(1) <= 2, "joint control succeeded {} of 12", ok(1));
    assert!(shard(12, 3, 3).is_err());
}

#[test]
fn wilson_intervals_match_the_formula() {
    // Hand-computed at z = 1.96 (Wilson 1927; Brown, Cai & DasGupta 2001, Table 1 style).
    let (lo, hi) = wilson(5, 10, 1.96);
    assert!(
        (lo - 0.236_593).abs() < 1e-5 && (hi - 0.763_407).abs() < 1e-5,
        "{lo} {hi}"
    );
    let (lo, hi) = wilson(0, 10, 1.96);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.277_531).abs() < 1e-5, "{hi}");
    assert_eq!(wilson(10, 10, 1.96).1, 1.0);
}

#[test]
fn cli_summary_is_rederived_from_the_lines() {
    let dir = std::env::temp_dir().join(format!("climb-trials-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let jsonl = dir.join("t.jsonl");
    let o = climb(&[
        "sim",
        "scenarios/free_flyer_chimney_trials.yaml",
        "--trials",
        "10",
        "--seed",
        "5",
        "--jsonl",
        jsonl.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(&jsonl)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 10);
    for c in ["cfc", "joint"] {
        let ok = lines
            .iter()
            .filter(|l| l["runs"][c]["success"] == true)
            .count();
        let cs = &s["controllers"][c];
        assert_eq!(cs["successes"], ok);
        let (lo, hi) = wilson(ok, 10, 1.959_963_984_540_054);
        assert!((cs["success_rate_95"][0].as_f64().unwrap() - lo).abs() < 1e-12);
        assert!((cs["success_rate_95"][1].as_f64().unwrap() - hi).abs() < 1e-12);
        let mut errs: Vec<f64> = lines
            .iter()
            .map(|l| l["runs"][c]["max_tracking_error"].as_f64().unwrap())
            .collect();
        errs.sort_by(f64::total_cmp);
        assert_eq!(cs["max_tracking_error"]["max"].as_f64().unwrap(), errs[9]);
        assert_eq!(
            cs["max_tracking_error"]["median"].as_f64().unwrap(),
            errs[4]
        );
        // Each line's slips with how far each slid; the summary's counts past 1 and 5 mm
        // from them.
        let mut slid = Vec::new();
        for l in &lines {
            let r = &l["runs"][c];
            let d = r["slid"].as_array().unwrap();
            assert_eq!(d.len() as u64, r["slips"].as_u64().unwrap());
            slid.extend(d.iter().map(|x| x.as_f64().unwrap()));
        }
        assert!(slid.iter().all(|d| d.is_finite() && *d >= 0.0));
        assert_eq!(cs["slips"], slid.len());
        for (key, mm) in [("slips_over_1mm", 1e-3), ("slips_over_5mm", 5e-3)] {
            assert_eq!(
                cs[key],
                slid.iter().filter(|d| **d > mm).count(),
                "{c} {key}"
            );
        }
        if c == "joint" {
            // (Joint control slides off the chimney's walls: some of it by centimetres.)
            assert!(slid.iter().any(|d| *d > 5e-3), "{slid:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_trial_distributions_and_flags_are_exit_2() {
    let dir = std::env::temp_dir().join(format!("climb-trials-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string("scenarios/free_flyer_chimney_trials.yaml")
        .unwrap()
        .replace(
            "../",
            &format!("{}/", std::env::current_dir().unwrap().display()),
        );
    for (section, needle) in [
        ("trials:\n  hold_offsets: {radius: -0.01}\n", "radius"),
        ("trials:\n  friction_scale: [1.0, 0.5]\n", "friction_scale"),
        (
            "trials:\n  push: {time: [1, 2], duration: 0.1, force: -3}\n",
            "push",
        ),
        ("trials:\n  sensor_noise: {q: -1}\n", "sensor_noise"),
        (
            "trials:\n  hold_offsets: {radius: 0.01, holds: [nope]}\n",
            "nope",
        ),
    ] {
        let text = base.replace("trials:\n  hold_offsets: {radius: 0.025}\n", section);
        let f = dir.join("bad.yaml");
        std::fs::write(&f, text).unwrap();
        let o = climb(&["sim", f.to_str().unwrap(), "--trials", "2"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{section}: {err}");
        assert!(
            err.contains(needle) && err.contains("bad.yaml"),
            "{section}: {err}"
        );
    }
    for (args, needle) in [
        (vec!["--trials", "0"], "--trials"),
        (vec!["--trials", "4", "--shard", "4/4"], "shard"),
    ] {
        let mut a = vec!["sim", "scenarios/free_flyer_chimney_trials.yaml"];
        a.extend(args.iter());
        let o = climb(&a);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(needle));
    }
    let o = climb(&["sim", "scenarios/free_flyer_chimney.yaml", "--trials", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("trials:"));
    let _ = std::fs::remove_dir_all(&dir);
}
