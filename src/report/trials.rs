//! The reports of `climb sim --trials`: one JSON line per trial, the summary (text and
//! JSON), and the SVG histogram of max tracking errors per controller.

use serde_json::{json, Map, Value};

use super::json::{num, v3};
use crate::sim::{succeeded, ControllerStats, Scenario, TrialResult, TrialSummary};

/// The JSON line of one trial: `{"trial", "disturbances": {"hold_offsets": {id: [x,y,z]},
/// "friction_scale", "sensor_noise": {"q", "base"}, "push": {"time", "duration", "force"} |
/// null}, "started", "start_error"?, "runs": {controller: {"success", "completed", "fell",
/// "max_tracking_error", "rms_tracking_error", "peak_torque_ratio", "slips", "slid": [m, one
/// per slip], "degraded_ticks", "missed": {"step", "limb", "hold", "given_up"} | null}}}`.
pub fn trial_json(r: &TrialResult) -> Value {
    let d = &r.disturbances;
    let mut offsets = Map::new();
    for (id, o) in &d.hold_offsets {
        offsets.insert(id.clone(), v3(o));
    }
    let mut runs = Map::new();
    for run in &r.runs {
        runs.insert(
            run.controller.clone(),
            json!({
                "success": succeeded(run),
                "completed": run.completed,
                "fell": run.fell,
                "progress": num(run.progress),
                "max_tracking_error": num(run.max_tracking_error),
                "rms_tracking_error": num(run.rms_tracking_error),
                "peak_torque_ratio": num(run.peak_torque_ratio),
                "slips": run.slips.len(),
                "slid": run.slips.iter().map(|s| num(s.slid)).collect::<Vec<_>>(),
                "degraded_ticks": run.degraded_ticks,
                "missed": run.missed.as_ref().map(|m| json!({"step": m.step, "limb": m.limb, "hold": m.hold, "given_up": m.given_up})),
            }),
        );
    }
    let mut doc = json!({
        "trial": r.trial,
        "disturbances": {
            "hold_offsets": offsets,
            "friction_scale": num(d.friction_scale),
            "sensor_noise": {"q": num(d.sensor_noise.0), "base": num(d.sensor_noise.1)},
            "push": d.push.as_ref().map(|p| json!({"time": num(p.time), "duration": num(p.duration), "force": v3(&p.force)})).unwrap_or(Value::Null),
        },
        "started": r.start_error.is_none(),
        "runs": runs,
    });
    if let Some(e) = &r.start_error {
        doc["start_error"] = json!(e);
    }
    doc
}

fn stats_json(s: &ControllerStats) -> Value {
    let (lo, hi) = s.interval();
    json!({
        "trials": s.trials,
        "successes": s.successes,
        "success_rate": num(s.rate()),
        "success_rate_95": [num(lo), num(hi)],
        "fell": s.fell,
        "trials_with_slips": s.with_slips,
        "slips": s.slips,
        "slips_over_1mm": s.slips_over[0],
        "slips_over_5mm": s.slips_over[1],
        "max_tracking_error": {
            "median": num(s.error_quantile(0.5)),
            "p90": num(s.error_quantile(0.9)),
            "max": num(s.error_quantile(1.0)),
        },
    })
}

/// The summary as one JSON document: `{"trials", "not_started", "seed", "first", "end",
/// "controllers": {name: {"trials", "successes", "success_rate", "success_rate_95": [lo,
/// hi] (Wilson), "fell", "trials_with_slips", "slips", "slips_over_1mm", "slips_over_5mm",
/// "max_tracking_error": {"median",
/// "p90", "max"}}}, "seconds"}`; the quantiles are `null` when no trial ran.
pub fn trials_summary_json(s: &TrialSummary, seed: u64, range: &std::ops::Range<usize>) -> Value {
    let mut c = Map::new();
    for st in &s.controllers {
        c.insert(st.controller.clone(), stats_json(st));
    }
    json!({
        "trials": s.trials,
        "not_started": s.not_started,
        "seed": seed,
        "first": range.start,
        "end": range.end,
        "controllers": c,
        "seconds": num(s.seconds),
    })
}

/// The human summary.
pub fn trials_summary_text(sc: &Scenario, s: &TrialSummary, seed: u64) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{} trials of {} (seed {seed}){}, {:.1} s",
        s.trials,
        sc.file.display(),
        if s.not_started > 0 {
            format!(
                ", {} could not start (a displaced hold out of reach)",
                s.not_started
            )
        } else {
            String::new()
        },
        s.seconds
    );
    let _ = writeln!(
        t,
        "  {:<10} {:>9} {:>17} {:>6} {:>12} {:>18} {:>15} {:>12}",
        "controller",
        "success",
        "95 % interval",
        "fell",
        "with slips",
        "slips (> 1, 5 mm)",
        "median err mm",
        "p90 err mm"
    );
    for st in &s.controllers {
        let (lo, hi) = st.interval();
        let _ = writeln!(
            t,
            "  {:<10} {:>8.1}% {:>7.1}% – {:>5.1}% {:>6} {:>12} {:>18} {:>15.2} {:>12.2}",
            st.controller,
            100.0 * st.rate(),
            100.0 * lo,
            100.0 * hi,
            st.fell,
            st.with_slips,
            format!("{} ({}, {})", st.slips, st.slips_over[0], st.slips_over[1]),
            1e3 * st.error_quantile(0.5),
            1e3 * st.error_quantile(0.9)
        );
    }
    t
}

/// Histograms of the trials' max tracking errors, one row per controller (log-spaced bins
/// from 0.01 mm to 1 m), the success rate beside each.
pub fn trials_svg(sc: &Scenario, s: &TrialSummary) -> String {
    use std::fmt::Write;
    let (w, row, pad) = (720.0, 170.0, 60.0);
    let h = pad + row * s.controllers.len() as f64 + 40.0;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n<text x=\"{pad}\" y=\"24\">max tracking error per trial: {} ({} trials)</text>\n",
        sc.file.display(),
        s.trials
    );
    let bins = 40;
    let (lo, hi) = (1e-5f64.log10(), 1.0f64.log10());
    let colours = ["#2e7d32", "#c62828", "#1565c0", "#6a1b9a"];
    for (k, st) in s.controllers.iter().enumerate() {
        let mut count = vec![0usize; bins];
        for &e in &st.max_errors {
            let x = ((e.max(1e-5).log10() - lo) / (hi - lo) * bins as f64) as isize;
            count[x.clamp(0, bins as isize - 1) as usize] += 1;
        }
        let top = count.iter().copied().max().unwrap_or(1).max(1) as f64;
        let y0 = pad + row * (k as f64 + 1.0) - 30.0;
        let bw = (w - 2.0 * pad) / bins as f64;
        for (b, &c) in count.iter().enumerate() {
            let bh = (row - 60.0) * c as f64 / top;
            let _ = writeln!(
                svg,
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{bh:.2}\" fill=\"{}\"><title>{c} trials</title></rect>",
                pad + b as f64 * bw,
                y0 - bh,
                bw - 1.0,
                colours[k % colours.len()]
            );
        }
        let _ = writeln!(
            svg,
            "<line x1=\"{pad}\" y1=\"{y0}\" x2=\"{}\" y2=\"{y0}\" stroke=\"#333\"/>",
            w - pad
        );
        let (a, b) = st.interval();
        let _ = writeln!(
            svg,
            "<text x=\"{pad}\" y=\"{}\">{}: success {:.1} % (95 %: {:.1}–{:.1} %), {} with slips</text>",
            y0 - row + 70.0,
            st.controller,
            100.0 * st.rate(),
            100.0 * a,
            100.0 * b,
            st.with_slips
        );
        for (v, label) in [
            (1e-5f64, "0.01 mm"),
            (1e-3, "1 mm"),
            (1e-1, "10 cm"),
            (1.0, "1 m"),
        ] {
            let x = pad + (v.log10() - lo) / (hi - lo) * (w - 2.0 * pad);
            let _ = writeln!(
                svg,
                "<text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{label}</text>",
                y0 + 16.0
            );
        }
    }
    svg + "</svg>\n"
}
