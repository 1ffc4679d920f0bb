//! The reports of `climb sweep`: one JSON line per point, the summary (text and JSON), and
//! the SVG heat map of a 2-D slice over the holds and the robot.

use serde_json::{json, Map, Value};

use super::json::num;
use super::stance_svg::usage_colour;
use crate::holds::HoldSet;
use crate::model::Model;
use crate::stance::Stance;
use crate::sweep::{Param, PointResult, PointStatus, Sampling, Summary, Sweep};

/// The JSON line of one point: `{"index", "params": {name: value}, "status", "feasible",
/// "objective", "min_max_torque_ratio", "friction_margin", "torque_margin", "limiting":
/// {"kind", "name", "value"} | null, "joints": {name: q}, "message"?}`.
pub fn sweep_point_json(model: &Model, holds: &HoldSet, sweep: &Sweep, r: &PointResult) -> Value {
    let mut params = Map::new();
    for (a, v) in sweep.axes.iter().zip(&r.values) {
        params.insert(a.param.name(model, holds), num(*v));
    }
    let mut joints = Map::new();
    for (i, q) in r.q.iter().enumerate() {
        joints.insert(model.coordinate_name(i).to_string(), num(*q));
    }
    let opt = |v: Option<f64>| v.map(num).unwrap_or(Value::Null);
    let mut doc = json!({
        "index": r.index,
        "params": params,
        "status": r.status.as_str(),
        "feasible": r.status == PointStatus::Feasible,
        "objective": opt(r.objective),
        "min_max_torque_ratio": opt(r.min_max_torque_ratio),
        "friction_margin": opt(r.friction_margin),
        "torque_margin": opt(r.torque_margin),
        "limiting": r.limiting.as_ref().map(|l| json!({"kind": l.kind, "name": l.name, "value": num(l.value)})).unwrap_or(Value::Null),
        "joints": joints,
    });
    if let Some(m) = &r.message {
        doc["message"] = json!(m);
    }
    doc
}

/// The summary as one JSON document: counts, the best point, the ratio range, time and rate.
pub fn sweep_summary_json(
    model: &Model,
    holds: &HoldSet,
    sweep: &Sweep,
    s: &Summary,
    range: &std::ops::Range<usize>,
) -> Value {
    let mut best = Value::Null;
    if let Some((i, m)) = s.best {
        let mut vals = vec![0.0; sweep.axes.len()];
        sweep.point(i, &mut vals);
        let mut params = Map::new();
        for (a, v) in sweep.axes.iter().zip(&vals) {
            params.insert(a.param.name(model, holds), num(*v));
        }
        best = json!({"index": i, "margin": num(m), "params": params});
    }
    json!({
        "points": s.points,
        "first": range.start,
        "end": range.end,
        "total_points": sweep.len(),
        "feasible": s.feasible,
        "infeasible": s.infeasible,
        "unreachable": s.unreachable,
        "solver_failures": s.solver_failures,
        "errors": s.errors,
        "feasible_fraction": if s.points > 0 { num(s.feasible as f64 / s.points as f64) } else { Value::Null },
        "best": best,
        "min_max_torque_ratio_range": s.ratio_range.map(|(a, b)| json!([num(a), num(b)])).unwrap_or(Value::Null),
        "seconds": num(s.seconds),
        "points_per_second": if s.seconds > 0.0 { num(s.points as f64 / s.seconds) } else { Value::Null },
    })
}

/// The human summary.
pub fn sweep_summary_text(
    model: &Model,
    holds: &HoldSet,
    sweep: &Sweep,
    s: &Summary,
    range: &std::ops::Range<usize>,
) -> String {
    use std::fmt::Write;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "sweep of {} points ({} of {}: {}..{}) over {}",
        s.points,
        if range.len() == sweep.len() {
            "all"
        } else {
            "a shard"
        },
        sweep.len(),
        range.start,
        range.end,
        sweep
            .axes
            .iter()
            .map(|a| a.param.name(model, holds))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let pct = |n: usize| {
        if s.points > 0 {
            100.0 * n as f64 / s.points as f64
        } else {
            0.0
        }
    };
    let _ = writeln!(
        t,
        "  feasible {} ({:.1} %), infeasible {}, unreachable {}, solver failures {}, invalid {}",
        s.feasible,
        pct(s.feasible),
        s.infeasible,
        s.unreachable,
        s.solver_failures,
        s.errors
    );
    if let Some((i, m)) = s.best {
        let mut vals = vec![0.0; sweep.axes.len()];
        sweep.point(i, &mut vals);
        let _ = writeln!(
            t,
            "  best: point {i} ({}), common margin {:.1} %",
            sweep
                .axes
                .iter()
                .zip(&vals)
                .map(|(a, v)| format!("{} = {v:.4}", a.param.name(model, holds)))
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * m
        );
    }
    if let Some((a, b)) = s.ratio_range {
        let _ = writeln!(t, "  min-max torque ratio from {a:.4} to {b:.4}");
    }
    let _ = writeln!(
        t,
        "  {:.2} s, {:.0} points per second",
        s.seconds,
        if s.seconds > 0.0 {
            s.points as f64 / s.seconds
        } else {
            0.0
        }
    );
    t
}

/// What the heat map colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeatMap {
    /// Feasible (green) or not (red; unreachable grey; solver failure black).
    Feasible,
    /// The min-max torque ratio (green 0 to red 1, purple above).
    Ratio,
    /// The common margin min(torque, friction margin) of feasible points.
    Margin,
}

/// The SVG heat map of a sweep over its first two axes (a grid: the cells of the slice where
/// every other axis is at its first value; random samples: every point as a dot), with the
/// holds and the nominal robot drawn over it when both axes are world coordinates (base or
/// one hold's position).
pub fn sweep_svg(
    model: &Model,
    holds: &HoldSet,
    sweep: &Sweep,
    results: &[PointResult],
    nominal: Option<&Stance>,
    colour: HeatMap,
) -> String {
    use std::fmt::Write;
    let (w, h, pad) = (640.0, 560.0, 70.0);
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n",
        h + 60.0
    );
    let (ax, ay) = match sweep.axes.len() {
        0 => return svg + "</svg>\n",
        1 => (0, None),
        _ => (0, Some(1)),
    };
    let range = |k: usize| {
        let a = &sweep.axes[k];
        if a.hi > a.lo {
            (a.lo, a.hi)
        } else {
            (a.lo - 0.5, a.lo + 0.5)
        }
    };
    let (x0, x1) = range(ax);
    let (y0, y1) = ay.map(range).unwrap_or((0.0, 1.0));
    let grid = sweep.sampling == Sampling::Grid;
    let na = sweep.axes[ax].n.max(1) as f64;
    let nb = ay.map(|k| sweep.axes[k].n.max(1) as f64).unwrap_or(1.0);
    // World to picture: a grid's values at its cells' centres.
    let (hx, hy) = if grid {
        ((w - 2.0 * pad) / na / 2.0, (h - 2.0 * pad) / nb / 2.0)
    } else {
        (0.0, 0.0)
    };
    let sx = |x: f64| pad + hx + (x - x0) / (x1 - x0) * (w - 2.0 * pad - 2.0 * hx);
    let sy = |y: f64| h - pad - hy - (y - y0) / (y1 - y0) * (h - 2.0 * pad - 2.0 * hy);
    let fill = |r: &PointResult| -> String {
        match (r.status, colour) {
            (PointStatus::Unreachable, _) => "#bdbdbd".into(),
            (PointStatus::SolverFailure | PointStatus::Error, _) => "#000000".into(),
            (PointStatus::Feasible, HeatMap::Feasible) => "#43a047".into(),
            (_, HeatMap::Feasible) => "#e53935".into(),
            (_, HeatMap::Ratio) => usage_colour(r.min_max_torque_ratio),
            (PointStatus::Feasible, HeatMap::Margin) => {
                let m = r
                    .torque_margin
                    .unwrap_or(1.0)
                    .min(r.friction_margin.unwrap_or(1.0));
                usage_colour(Some(1.0 - m))
            }
            (_, HeatMap::Margin) => "#8e24aa".into(),
        }
    };
    for r in results {
        // The slice: every axis after the first two at its first value.
        if grid {
            let mut idx = vec![0usize; sweep.axes.len()];
            let mut rest = r.index;
            for (k, a) in sweep.axes.iter().enumerate().rev() {
                idx[k] = rest % a.n.max(1);
                rest /= a.n.max(1);
            }
            if idx.iter().skip(2).any(|&k| k != 0) {
                continue;
            }
            let cw = (w - 2.0 * pad) / na;
            let ch = (h - 2.0 * pad) / nb;
            let row = ay.map(|k| idx[k]).unwrap_or(0) as f64;
            let _ = writeln!(
                svg,
                "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"{}\"><title>point {}: {}</title></rect>",
                pad + idx[ax] as f64 * cw,
                h - pad - (row + 1.0) * ch,
                cw + 0.3,
                ch + 0.3,
                fill(r),
                r.index,
                r.status.as_str()
            );
        } else {
            let _ = writeln!(
                svg,
                "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"3\" fill=\"{}\"><title>point {}: {}</title></circle>",
                sx(r.values[ax]),
                sy(ay.map(|k| r.values[k]).unwrap_or(0.5)),
                fill(r),
                r.index,
                r.status.as_str()
            );
        }
    }
    // Axes.
    let name = |k: usize| sweep.axes[k].param.name(model, holds);
    let _ = writeln!(
        svg,
        "<rect x=\"{pad}\" y=\"{pad}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>",
        w - 2.0 * pad,
        h - 2.0 * pad
    );
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        w / 2.0,
        h - pad + 35.0,
        name(ax)
    );
    for (v, anchor) in [(x0, "start"), (x1, "end")] {
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"{anchor}\">{v:.4}</text>",
            sx(v),
            h - pad + 16.0
        );
    }
    if let Some(k) = ay {
        let _ = writeln!(
            svg,
            "<text x=\"20\" y=\"{}\" transform=\"rotate(-90 20 {})\" text-anchor=\"middle\">{}</text>",
            h / 2.0,
            h / 2.0,
            name(k)
        );
        for v in [y0, y1] {
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.4}</text>",
                pad - 4.0,
                sy(v) + 4.0
            );
        }
    }
    // The holds and the nominal robot, when both axes are world coordinates.
    let world_axis = |k: usize| match sweep.axes[k].param {
        Param::Base(c) if c < 3 => Some(c),
        Param::Hold { axis, .. } => Some(axis),
        _ => None,
    };
    if let (Some(cx), Some(cy)) = (world_axis(ax), ay.and_then(world_axis)) {
        let inside = |x: f64, y: f64| x >= x0 && x <= x1 && y >= y0 && y <= y1;
        for hd in holds.holds() {
            let (x, y) = (hd.position[cx], hd.position[cy]);
            if inside(x, y) {
                let _ = writeln!(
                    svg,
                    "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"5\" fill=\"none\" stroke=\"#1e88e5\" stroke-width=\"2\"><title>hold {}</title></circle>",
                    sx(x),
                    sy(y),
                    hd.id
                );
            }
        }
        if let Some(s) = nominal {
            if let Ok(data) = s.kinematics(model, holds) {
                let b = s.base.translation.vector;
                for c in &s.contacts {
                    let p = data.contact_positions[c.end_effector.idx()];
                    let _ = writeln!(
                        svg,
                        "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"#212121\" stroke-width=\"1.5\" opacity=\"0.7\"/>",
                        sx(b[cx]),
                        sy(b[cy]),
                        sx(p[cx]),
                        sy(p[cy])
                    );
                }
                let _ = writeln!(
                    svg,
                    "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"4\" fill=\"#212121\"><title>nominal base</title></circle>",
                    sx(b[cx]),
                    sy(b[cy])
                );
            }
        }
    }
    let legend = match colour {
        HeatMap::Feasible => {
            "green feasible, red infeasible, grey unreachable, black solver failure"
        }
        HeatMap::Ratio => {
            "min-max torque ratio: green 0, yellow 0.5, red 1, purple above; grey unreachable"
        }
        HeatMap::Margin => {
            "common margin of feasible points: green large, red none; purple infeasible"
        }
    };
    let _ = writeln!(
        svg,
        "<text x=\"{pad}\" y=\"30\">sweep of {} over {}{}</text><text x=\"{pad}\" y=\"{}\">{legend}</text>",
        model.name,
        (0..sweep.axes.len().min(2)).map(name).collect::<Vec<_>>().join(" × "),
        if grid && sweep.axes.len() > 2 { " (other axes at their first value)" } else { "" },
        h + 20.0
    );
    svg + "</svg>\n"
}
