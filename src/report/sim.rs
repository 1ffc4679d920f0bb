//! The reports of `climb sim`: the JSON summary, the comparison table, the time series as
//! CSV and the plots as SVG.

use serde_json::{json, Value};

use super::wall::{escape, WallView};
use crate::sim::{Scenario, SimResult};

/// The JSON summary of one run (`climb sim --json`).
fn run_json(r: &SimResult) -> Value {
    json!({
        "controller": r.controller.as_str(),
        "completed": r.completed,
        "fell": r.fell,
        "duration": r.duration,
        "progress": r.progress,
        "max_tracking_error": r.max_tracking_error,
        "rms_tracking_error": r.rms_tracking_error,
        "peak_torque_ratio": r.peak_torque_ratio,
        "peak_demand_ratio": r.peak_demand_ratio,
        "slips": r.slips.iter().map(slip_json).collect::<Vec<_>>(),
        "penetrations": r.penetrations.iter().map(|p| json!({"time": p.time, "link": p.link, "obstacle": p.obstacle, "depth": p.depth})).collect::<Vec<_>>(),
        "limit_violations": r.limit_violations.iter().map(|l| json!({"time": l.time, "joint": l.joint, "depth": l.depth})).collect::<Vec<_>>(),
        "stopped": r.stopped,
        "degraded_ticks": r.degraded_ticks,
        "missed": r.missed.as_ref().map(|m| json!({"time": m.time, "step": m.step, "limb": m.limb, "hold": m.hold, "given_up": m.given_up, "distance": m.distance})),
        "adaptations": r.adaptations.iter().map(|(t, a)| json!({"time": t, "step": a.step, "offset": [a.offset.x, a.offset.y, a.offset.z], "worst_planned": a.worst.0, "worst_adapted": a.worst.1})).collect::<Vec<_>>(),
    })
}

/// One slip record: when, which contact, its force's angle and normal force, and for a
/// climb where it was (`during`: the step, its moving limb and the step's phase; null for
/// other runs).
fn slip_json(s: &crate::sim::SlipRecord) -> Value {
    json!({
        "time": s.time,
        "link": s.link,
        "hold": s.hold,
        "angle": s.angle,
        "normal_force": s.normal_force,
        "slid": s.slid,
        "during": s.during.as_ref().map(|d| json!({"step": d.step, "limb": d.limb, "phase": d.phase.name()})),
    })
}

/// The JSON document of `climb sim --json`: one run's summary, or for several runs an
/// object of summaries keyed by controller name.
pub fn sim_json(results: &[SimResult]) -> Value {
    if let [r] = results {
        return run_json(r);
    }
    Value::Object(
        results
            .iter()
            .map(|r| (r.controller.clone(), run_json(r)))
            .collect(),
    )
}

/// The comparison table of `climb sim` (one row per run).
pub fn sim_text(sc: &Scenario, results: &[SimResult]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "scenario {} ({})", sc.file.display(), sc.description);
    let _ = writeln!(
        s,
        "  {:<10} {:>9} {:>5} {:>8} {:>11} {:>11} {:>8} {:>8} {:>6} {:>9}",
        "controller",
        "completed",
        "fell",
        "progress",
        "max err mm",
        "rms err mm",
        "peak τ",
        "peak ask",
        "slips",
        "degraded"
    );
    for r in results {
        let _ = writeln!(
            s,
            "  {:<10} {:>9} {:>5} {:>7.1}% {:>11.2} {:>11.2} {:>7.0}% {:>7.0}% {:>6} {:>9}",
            r.controller.as_str(),
            r.completed,
            r.fell,
            100.0 * r.progress,
            1e3 * r.max_tracking_error,
            1e3 * r.rms_tracking_error,
            100.0 * r.peak_torque_ratio,
            100.0 * r.peak_demand_ratio,
            r.slips.len(),
            r.degraded_ticks
        );
        if let Some(st) = &r.stopped {
            let _ = writeln!(s, "    stopped: {st}");
        }
        if let Some(m) = &r.missed {
            let why = if m.given_up {
                "it did not find the hold"
            } else {
                "the step still under way (unloading, or feeling for the hold) when the climb's slack ran out"
            };
            let far = m.distance.map_or_else(String::new, |d| {
                format!(
                    ", its contact point {:.1} mm from where the hold is believed",
                    1e3 * d
                )
            });
            let _ = writeln!(
                s,
                "    the climb stopped at step {} (from 0; {} to {}) at {:.2} s: {why}{far}",
                m.step, m.limb, m.hold, m.time
            );
        }
        if let Some(far) = r
            .adaptations
            .iter()
            .map(|(_, a)| a.offset.norm())
            .reduce(f64::max)
        {
            let _ = writeln!(
                s,
                "    chassis adapted to the holds as found at {} steps (up to {:.1} cm off the plan)",
                r.adaptations.len(),
                1e2 * far
            );
        }
        const LISTED: usize = 10;
        for l in r.slips.iter().take(LISTED) {
            let _ = writeln!(
                s,
                "    {} slipped on '{}' at {:.2} s ({:.2} rad off the normal, {:.2} N normal, slid {:.2} mm){}",
                l.link,
                l.hold,
                l.time,
                l.angle,
                l.normal_force,
                1e3 * l.slid,
                l.during.as_ref().map_or_else(String::new, |d| {
                    let whose = if d.limb == l.link {
                        "its own".to_string()
                    } else {
                        format!("{}'s", d.limb)
                    };
                    format!(": step {}, {whose} {}", d.step, d.phase.name())
                })
            );
        }
        if r.slips.len() > LISTED {
            let _ = writeln!(
                s,
                "    … and {} more slips (--json lists them)",
                r.slips.len() - LISTED
            );
        }
        for l in &r.limit_violations {
            let _ = writeln!(
                s,
                "    {} past its limit by {:.3} at {:.2} s",
                l.joint, l.depth, l.time
            );
        }
        for p in &r.penetrations {
            let _ = writeln!(
                s,
                "    {} inside '{}' by {:.1} mm at {:.2} s",
                p.link,
                p.obstacle,
                1e3 * p.depth,
                p.time
            );
        }
    }
    s
}

/// The time series of a simulation as CSV: time, chassis and desired position, error,
/// applied and asked torque per joint, friction usage and mode per contact.
pub fn sim_csv(r: &SimResult) -> String {
    use std::fmt::Write;
    let mut s = String::from("time,x,y,z,x_des,y_des,z_des,error");
    for j in &r.joints {
        let _ = write!(s, ",tau_{j},demand_{j}");
    }
    for (l, h) in &r.contacts {
        let _ = write!(s, ",usage_{l}@{h},mode_{l}@{h}");
    }
    s.push('\n');
    for t in &r.ticks {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{}",
            t.time,
            t.position.x,
            t.position.y,
            t.position.z,
            t.desired.x,
            t.desired.y,
            t.desired.z,
            t.error
        );
        for (a, d) in t.tau.iter().zip(&t.demand) {
            let _ = write!(s, ",{a},{d}");
        }
        // An empty cell where the usage is not defined (a released contact: no force).
        for (u, m) in t.friction_usage.iter().zip(&t.modes) {
            if u.is_finite() {
                let _ = write!(s, ",{u},{m}");
            } else {
                let _ = write!(s, ",,{m}");
            }
        }
        s.push('\n');
    }
    s
}

/// SVG plots of simulations, one column per controller: chassis tracking error, joint
/// torques (asked, dashed, and applied) with the limits, friction usage per contact with the
/// slip line at 1 — the paper's Figs. 8 and 10.
pub fn sim_svg(sc: &Scenario, results: &[SimResult]) -> String {
    use std::fmt::Write;
    let (w, h, pad) = (520.0, 200.0, 45.0);
    let cols = results.len().max(1) as f64;
    let mut s = String::new();
    let _ = writeln!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"11\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>", cols * w, 3.0 * h + 40.0);
    let _ = writeln!(
        s,
        "<text x=\"10\" y=\"18\" font-size=\"14\">{}</text>",
        escape(&sc.description)
    );
    let palette = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf", "#393b79", "#637939",
    ];
    for (ci, r) in results.iter().enumerate() {
        let ox = ci as f64 * w;
        let t1 = r.ticks.last().map(|t| t.time).unwrap_or(1.0).max(1e-6);
        // (title, series, dashed, y range, reference lines)
        type Panel<'a> = (&'a str, Vec<Vec<(f64, f64)>>, Vec<bool>, f64, f64, Vec<f64>);
        let panels: [Panel; 3] = {
            let err: Vec<(f64, f64)> = r.ticks.iter().map(|t| (t.time, 1e3 * t.error)).collect();
            let emax = err.iter().map(|p| p.1).fold(1.0, f64::max);
            let mut tq = Vec::new();
            let mut dashed = Vec::new();
            for j in 0..r.joints.len() {
                tq.push(r.ticks.iter().map(|t| (t.time, t.tau[j])).collect());
                dashed.push(false);
                tq.push(r.ticks.iter().map(|t| (t.time, t.demand[j])).collect());
                dashed.push(true);
            }
            let lim = r.limits.iter().flatten().fold(0.0f64, |a, b| a.max(*b));
            let tmax = r
                .ticks
                .iter()
                .flat_map(|t| t.demand.iter().chain(&t.tau))
                .fold(lim, |a, b| a.max(b.abs()))
                .max(1e-6);
            let us: Vec<Vec<(f64, f64)>> = (0..r.contacts.len())
                .map(|c| {
                    r.ticks
                        .iter()
                        .filter(|t| t.friction_usage[c].is_finite())
                        .map(|t| (t.time, t.friction_usage[c]))
                        .collect()
                })
                .collect();
            let umax = us
                .iter()
                .flatten()
                .map(|p| p.1)
                .fold(1.2, f64::max)
                .min(3.0);
            [
                (
                    "chassis tracking error (mm)",
                    vec![err],
                    vec![false],
                    0.0,
                    emax,
                    vec![],
                ),
                (
                    "joint torques (N·m): applied, asked (dashed), limits",
                    tq,
                    dashed,
                    -tmax,
                    tmax,
                    if lim > 0.0 { vec![lim, -lim] } else { vec![] },
                ),
                (
                    "friction usage |f_t|/(μ f_n); slip above 1",
                    us.clone(),
                    vec![false; us.len()],
                    0.0,
                    umax,
                    vec![1.0],
                ),
            ]
        };
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"34\" font-size=\"13\">{} — {}{}</text>",
            ox + pad,
            r.controller.as_str(),
            if r.completed {
                "completed"
            } else if r.fell {
                "FELL"
            } else {
                "did not complete"
            },
            if r.slips.is_empty() {
                String::new()
            } else {
                format!(", {} slips", r.slips.len())
            }
        );
        for (pi, (title, series, dashed, y0, y1, refs)) in panels.iter().enumerate() {
            let top = 40.0 + pi as f64 * h;
            let (px0, px1, py0, py1) = (ox + pad, ox + w - 10.0, top + 20.0, top + h - 25.0);
            let mx = |t: f64| px0 + (px1 - px0) * t / t1;
            let my = |v: f64| py1 - (py1 - py0) * (v - y0) / (y1 - y0).max(1e-12);
            let _ = writeln!(s, "<rect x=\"{px0}\" y=\"{py0}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#bbb\"/><text x=\"{px0}\" y=\"{}\">{title}</text>", px1 - px0, py1 - py0, top + 14.0);
            let _ = writeln!(s, "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.2}</text><text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.2}</text><text x=\"{px1}\" y=\"{}\" text-anchor=\"end\">{t1:.1} s</text>", px0 - 3.0, py0 + 8.0, y1, px0 - 3.0, py1, y0, py1 + 14.0);
            for rv in refs {
                let _ = writeln!(s, "<line x1=\"{px0}\" x2=\"{px1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#d00\" stroke-dasharray=\"4 3\"/>", my(*rv), my(*rv));
            }
            for (k, ser) in series.iter().enumerate() {
                if ser.is_empty() {
                    continue;
                }
                let col = palette[(if series.len() == r.joints.len() * 2 {
                    k / 2
                } else {
                    k
                }) % palette.len()];
                let mut d = String::new();
                for (i, (t, v)) in ser.iter().enumerate() {
                    let _ = write!(
                        d,
                        "{}{:.1},{:.1} ",
                        if i == 0 { "M" } else { "L" },
                        mx(*t),
                        my(v.clamp(*y0, *y1))
                    );
                }
                let dash = if dashed[k] {
                    " stroke-dasharray=\"3 2\" opacity=\"0.6\""
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    "<path d=\"{d}\" fill=\"none\" stroke=\"{col}\" stroke-width=\"1.2\"{dash}/>"
                );
            }
        }
        for sl in &r.slips {
            let x = ox + pad + (w - 10.0 - pad) * sl.time / t1;
            let _ = writeln!(s, "<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{}\" y2=\"{}\" stroke=\"#d00\" opacity=\"0.3\"><title>slip {} on {} at {:.3} s</title></line>", 40.0 + 2.0 * h + 20.0, 40.0 + 3.0 * h - 25.0, sl.link, sl.hold, sl.time);
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The picture of a climb (`climb sim --svg` of a plan): the wall seen from the robot's side
/// (the plane of the start's holds, gravity down), every hold, each step's stance (the
/// chassis where the plan puts it, lines to its contacts), the planned and simulated chassis
/// paths per controller; and per step, bars of the largest torque usage and friction usage
/// of each controller during that step's window.
pub fn climb_svg(sc: &Scenario, results: &[SimResult]) -> Option<String> {
    use std::fmt::Write;
    let climb = sc.climb.as_ref()?;
    let plan = &climb.plan;
    let holds = &sc.holds;
    let view = WallView::new(holds, plan, 420.0);
    let (w, h, pad) = (view.w, view.h, view.pad);
    let n = plan.steps.len().max(1);
    let bar_w = 560.0;
    let total_w = w + bar_w + 20.0;
    let mut s = String::new();
    let _ = writeln!(s, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{total_w}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"11\"><rect width=\"100%\" height=\"100%\" fill=\"white\"/>", h.max(300.0) + 30.0);
    let _ = writeln!(s, "<text x=\"10\" y=\"16\" font-size=\"13\">{} — {} steps, the wall seen from the robot</text>", escape(&sc.description), plan.steps.len());
    view.holds_and_stances(&mut s, &sc.model, holds, plan);
    let colors = ["#d62728", "#2ca02c", "#9467bd"];
    for (ci, r) in results.iter().enumerate() {
        let path = view.polyline(r.ticks.iter().step_by(10).map(|t| &t.position));
        let _ = writeln!(
            s,
            "<polyline points=\"{path}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\"/>",
            colors[ci % 3]
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{}\">{} ({})</text>",
            pad,
            h - 8.0 - 14.0 * ci as f64,
            colors[ci % 3],
            r.controller,
            if r.completed {
                "completed"
            } else if r.fell {
                "fell"
            } else {
                "stopped"
            }
        );
    }
    // Per step: the largest torque usage and friction usage in its window.
    let ox = w + 20.0;
    let _ = writeln!(s, "<text x=\"{ox}\" y=\"34\">per step: largest torque usage (solid) and friction usage (light), 0 to 1</text>");
    let row = 22.0;
    let bw = (bar_w - 60.0) / n as f64;
    for (ci, r) in results.iter().enumerate() {
        let top = 50.0 + ci as f64 * (row * 5.0);
        let _ = writeln!(
            s,
            "<text x=\"{ox}\" y=\"{:.1}\" fill=\"{}\">{}</text>",
            top - 2.0,
            colors[ci % 3],
            r.controller
        );
        for (k, win) in climb.windows.iter().enumerate() {
            let mut tq: f64 = 0.0;
            let mut fr: f64 = 0.0;
            for t in r
                .ticks
                .iter()
                .filter(|t| t.schedule >= win.shift && t.schedule < win.end)
            {
                for (j, l) in r.limits.iter().enumerate() {
                    if let Some(l) = l.filter(|l| *l > 0.0) {
                        tq = tq.max(t.tau[j].abs() / l);
                    }
                }
                for u in t.friction_usage.iter().filter(|u| u.is_finite()) {
                    fr = fr.max(*u);
                }
            }
            let x = ox + 40.0 + k as f64 * bw;
            let hh = row * 4.0;
            let _ = writeln!(s, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\" fill-opacity=\"0.3\"><title>step {}: friction {:.2}</title></rect>", x, top + hh * (1.0 - fr.min(1.0)), (bw * 0.45).max(0.5), hh * fr.min(1.0), colors[ci % 3], k + 1, fr);
            let _ = writeln!(s, "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"><title>step {}: torque {:.2}</title></rect>", x + bw * 0.45, top + hh * (1.0 - tq.min(1.0)), (bw * 0.45).max(0.5), hh * tq.min(1.0), colors[ci % 3], k + 1, tq);
        }
        let _ = writeln!(s, "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#000\" stroke-width=\"0.5\"/>", ox + 40.0, top + row * 4.0, ox + bar_w - 20.0, top + row * 4.0);
    }
    s.push_str("</svg>\n");
    Some(s)
}
