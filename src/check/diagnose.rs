//! Why an infeasible stance fails, from elastic relaxations of the force program read
//! through its [handles](crate::statics::Handles): torque limits (which joint needs how much
//! over its limit, which hold is overloaded), then friction and hold-force limits (which hold
//! needs which μ, which would bear more than its limit), then balance (the wrench no contact forces can supply, whatever the friction).

use super::outcome::{Cause, CheckReport, Diagnosis};
use crate::data::Data;
use crate::error::Result;
use crate::holds::HoldSet;
use crate::model::Model;
use crate::solve::Status;
use crate::stance::Stance;
use crate::statics::{ForceProgram, ProgramSettings, Variant};

/// Appends the causes of an infeasible stance to `report`; `forces_exist` says whether
/// forces inside the cones balance the robot (the min-max ratio program was feasible).
pub(super) fn diagnose(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    data: &Data,
    ps: &ProgramSettings,
    forces_exist: bool,
    report: &mut CheckReport,
) -> Result<()> {
    let case = Case {
        model,
        holds,
        stance,
        data,
        ps,
    };
    // Forces that balance inside the cones exist (the ratio program, which holds passive
    // joints at zero torque, was feasible), or a passive joint may be what none of them can
    // balance: the torque relaxation, which lifts every limit at a cost, says which.
    let passive = (0..model.nq()).any(|i| model.torque_limit(i, ps.torque_limit) == Some(0.0));
    if (forces_exist || passive) && torque_causes(&case, report)? {
        return Ok(());
    }
    if friction_causes(&case, report)? {
        return Ok(());
    }
    balance_cause(&case, report)
}

/// The stance under diagnosis: what every relaxation is built from.
struct Case<'a> {
    model: &'a Model,
    holds: &'a HoldSet,
    stance: &'a Stance,
    data: &'a Data,
    ps: &'a ProgramSettings,
}

/// The program of `variant` for the stance, solved (robustly); `None` when it did not solve.
fn solved(c: &Case<'_>, variant: Variant) -> Result<Option<ForceProgram>> {
    let contacts = &c.stance.contacts;
    let mut p = ForceProgram::build(c.model, c.holds, contacts, variant, c.ps, c.data)?;
    Ok(matches!(p.solve_robust(), Status::Solved { .. }).then_some(p))
}

/// Torque (and hold-force) limits block: the elastic relaxation says by how much. Sparse
/// excess (L1) among the distributions that need no more than the min-max ratio anywhere, so
/// the per-joint needs agree with the ratio reported. `false` when the relaxation failed.
fn torque_causes(case: &Case<'_>, report: &mut CheckReport) -> Result<bool> {
    let Case { model, .. } = *case;
    let cap = report
        .min_max_torque_ratio
        .map(|r| r * (1.0 + 1e-7) + 1e-9)
        .unwrap_or(f64::INFINITY);
    let variant = Variant::TorqueElastic { cap };
    let Some(p) = solved(case, variant)? else {
        return Ok(false);
    };
    let limits = p.limited();
    for (&(j, excess_var), &(_, limit)) in p.handles().excess.iter().zip(limits) {
        let excess = p.value_of(excess_var);
        // (Below 1e-4 of the limit an excess is the relaxation's round-off, not a need.)
        if excess > 1e-4 * limit.max(1.0) {
            let needed = limit + excess;
            let joint = model.coordinate_name(j).to_string();
            report.diagnosis.push(Diagnosis {
                message: if limit == 0.0 {
                    format!(
                        "joint '{joint}' is passive (no actuator torque) but would need {needed:.4} N·m"
                    )
                } else {
                    format!(
                        "joint '{joint}' needs {needed:.3} N·m, {excess:.3} N·m ({:.0}%) over its {limit} N·m limit",
                        100.0 * excess / limit
                    )
                },
                cause: Cause::TorqueLimit {
                    joint,
                    needed,
                    limit,
                },
            });
        }
    }
    overload_causes(case, &p, report);
    if let Some(r) = report.min_max_torque_ratio {
        if r > 1.0 {
            report.diagnosis.push(Diagnosis {
                message: format!("the best redistribution of contact forces still needs {:.0}% of the torque limits (min max |τ|/τmax = {r:.4})", 100.0 * r),
                cause: Cause::TorqueRatio { needed: r },
            });
        }
    }
    Ok(true)
}

/// Holds whose normal-force limit the relaxed program `p` had to exceed, by how much.
fn overload_causes(case: &Case<'_>, p: &ForceProgram, report: &mut CheckReport) {
    for (c, slack) in case.stance.contacts.iter().zip(&p.handles().overload) {
        let h = case.holds.get(c.hold);
        if let (Some(limit), Some(s)) = (h.max_normal_force, slack) {
            let over = p.value_of(*s);
            if over > 1e-6 * limit {
                report.diagnosis.push(Diagnosis {
                    message: format!("hold '{}' would have to bear {:.2} N normal force, {over:.2} N over its {limit} N limit", h.id, limit + over),
                    cause: Cause::HoldOverload {
                        hold: h.id.clone(),
                        needed: limit + over,
                        limit,
                    },
                });
            }
        }
    }
}

/// Friction (or hold-force limits) block: tangential force beyond the cones, and normal
/// force beyond the holds' limits, allowed at a cost, say which holds need how much more.
/// `false` when this relaxation found no such cause (entries already in the report, such as
/// joint-range ones, do not count).
fn friction_causes(case: &Case<'_>, report: &mut CheckReport) -> Result<bool> {
    let Case {
        model,
        holds,
        stance,
        ..
    } = *case;
    let Some(p) = solved(case, Variant::FrictionElastic)? else {
        return Ok(false);
    };
    let before = report.diagnosis.len();
    overload_causes(case, &p, report);
    for (i, c) in stance.contacts.iter().enumerate() {
        let h = holds.get(c.hold);
        let slip = p.slip(i).norm();
        if slip > 1e-6 {
            // The μ it needs: its own times the least factor on every μ that holds the
            // stance (exact, found by bisection); the relaxation's force alone says only
            // where the friction runs short, not how much would do.
            let needed = report
                .friction_scale_needed
                .zip(h.friction)
                .map(|(k, mu)| k * mu);
            let link = model.end_effector_name(c.end_effector).to_string();
            let msg = match (needed, h.friction) {
                (Some(n), Some(mu)) => format!(
                    "hold '{}' ({link}) runs out of friction: {slip:.2} N of tangential force beyond its cone; with μ ≥ {n:.3} (it has {mu}, every hold's μ × {:.4}) the stance holds",
                    h.id,
                    n / mu
                ),
                (None, Some(mu)) => format!(
                    "hold '{}' ({link}) runs out of friction: {slip:.2} N of tangential force beyond its cone (it has μ = {mu}; no μ up to 1e4 on every hold would do)",
                    h.id
                ),
                _ => format!("hold '{}' ({link}) would need {slip:.2} N of tangential force beyond its cone", h.id),
            };
            report.diagnosis.push(Diagnosis {
                message: msg,
                cause: Cause::Friction {
                    hold: h.id.clone(),
                    link,
                    needed_mu: needed,
                    mu: h.friction,
                    missing: slip,
                },
            });
        }
    }
    Ok(report.diagnosis.len() > before)
}

/// Nothing balances the chassis, whatever the friction: the wrench that would be missing.
fn balance_cause(case: &Case<'_>, report: &mut CheckReport) -> Result<()> {
    let Case { model, data, .. } = *case;
    let Some(p) = solved(case, Variant::WrenchElastic)? else {
        report.verdict = super::Verdict::SolverFailure("the diagnosis program failed".into());
        return Ok(());
    };
    let e: Vec<f64> = p
        .handles()
        .wrench_slack
        .iter()
        .map(|&(pos, neg)| p.value_of(pos) - p.value_of(neg))
        .collect();
    let (force, moment) = model.base.rows_to_wrench(&e);
    let com = data.com;
    report.diagnosis.push(Diagnosis {
        message: format!(
            "no contact forces on these holds balance the chassis, even with unlimited friction: {:.2} N of force and {:.2} N·m of moment are missing; the centre of mass [{:.3}, {:.3}, {:.3}] is outside the support region of the holds",
            force.norm(),
            moment.norm(),
            com.x,
            com.y,
            com.z
        ),
        cause: Cause::NoBalance { force, moment, com },
    });
    Ok(())
}
