//! Plan files (`climb plan --out FILE`, read by `climb sim` and `climb check --plan`): a
//! climb's plan with the robot and hold set it was made for, and each step's timing.
//!
//! ```yaml
//! robot: ../robots/lemur.urdf          # paths relative to the plan file
//! holds: ../holds/lemur_climb_wall.yaml
//! goal: height=1.5
//! torque_limit: 3.0                    # optional: the limit it was planned at (N·m)
//! joints: [fl_shoulder, …]             # the order of every q
//! start: {base: [x, y, z, roll, pitch, yaw], q: […], contacts: {fl_finger: fl_start, …}}
//! steps:
//!   - {limb: rr_finger, from: rr_start, to: r1,
//!      base: [x, y, z, roll, pitch, yaw],             # the chassis during the step
//!      shift: {duration: 1.0, base: [[…], …], q: [[…], …]},   # to it, every limb on its hold
//!      swing: {duration: 1.0, q: [[…], …]},           # the limb's path, old hold to new
//!      ratios: [0.36, 0.77, 0.38],                    # before, during, after
//!      margins: [0.061, 0.024, 0.058]}                # optional: support margins (m)
//! ```
//!
//! Read back against the robot and hold set: names known, every number finite, each step
//! starting where the last one ended, its limb on its `from` hold, its `to` hold free, and
//! the contact points of every stance on their holds by forward kinematics (within
//! [`ON_HOLD`]); a plan made for other holds is refused, naming the step.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{ClimbPlan, Goal, LimbMove, PlanStep, SearchStats, ShiftSample};
use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::math::{iso_from_pose, pose_from_iso, Iso3};
use crate::model::Model;
use crate::stance::Stance;

/// How far a plan's contact point may be from its hold (m).
pub const ON_HOLD: f64 = 2e-3;

/// The longest shift or swing a plan file may give (s).
pub const MAX_PHASE: f64 = 3600.0;

/// How a plan is timed when it is written.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanTiming {
    /// Chassis speed of a shift (m/s; default 0.05).
    pub shift_speed: f64,
    /// Contact-point speed of a swing (m/s; default 0.05).
    pub swing_speed: f64,
    /// Shortest shift and swing (s; default 0.5).
    pub min_duration: f64,
}

impl Default for PlanTiming {
    fn default() -> Self {
        PlanTiming {
            shift_speed: 0.05,
            swing_speed: 0.05,
            min_duration: 0.5,
        }
    }
}

/// A plan read from a file, with what it names and its timing.
#[derive(Clone, Debug)]
pub struct PlanFile {
    /// The file.
    pub file: PathBuf,
    /// The robot file it names (resolved against the plan's folder).
    pub robot: PathBuf,
    /// The hold-set file it names (resolved).
    pub holds: PathBuf,
    /// The torque limit it was planned at, if given.
    pub torque_limit: Option<f64>,
    /// The plan.
    pub plan: ClimbPlan,
    /// Each step's (shift, swing) durations (s).
    pub durations: Vec<(f64, f64)>,
}

fn shift_length(s: &PlanStep) -> f64 {
    s.shift
        .windows(2)
        .map(|w| (w[1].base.translation.vector - w[0].base.translation.vector).norm())
        .sum()
}

/// The durations `timing` gives step `s`: its shift's and its swing's (s).
pub fn step_durations(s: &PlanStep, timing: &PlanTiming) -> (f64, f64) {
    (
        (shift_length(s) / timing.shift_speed).max(timing.min_duration),
        (s.limb_move.length / timing.swing_speed).max(timing.min_duration),
    )
}

/// The plan file's text (see the module doc): `robot` and `holds` as they should be
/// written in it (relative to where it will be). Rows of numbers are written one per line in
/// flow style (`[a, b, …]`), each number in the fewest digits that read back exactly.
pub fn plan_yaml(
    model: &Model,
    holds: &HoldSet,
    plan: &ClimbPlan,
    robot: &str,
    hold_file: &str,
    torque_limit: Option<f64>,
    timing: &PlanTiming,
) -> Result<String> {
    use std::fmt::Write;
    // Strings as JSON strings (valid YAML, whatever they hold); numbers as Rust prints them.
    let q = |s: &str| serde_json::to_string(s).unwrap_or_default();
    let row = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let contacts = |c: &[Contact]| {
        format!(
            "{{{}}}",
            c.iter()
                .map(|c| format!(
                    "{}: {}",
                    q(model.end_effector_name(c.end_effector)),
                    q(&holds.get(c.hold).id)
                ))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let mut o = String::new();
    let names: Vec<String> = (0..model.nq())
        .map(|i| q(model.coordinate_name(i)))
        .collect();
    // (Writing to a String cannot fail.)
    let _ = writeln!(o, "robot: {}\nholds: {}", q(robot), q(hold_file));
    let _ = writeln!(o, "goal: {}", q(&plan.goal.describe(model, holds)));
    if let Some(t) = torque_limit {
        let _ = writeln!(o, "torque_limit: {t:?}");
    }
    let _ = writeln!(o, "joints: [{}]", names.join(", "));
    let _ = writeln!(
        o,
        "start:\n  base: {}\n  q: {}\n  contacts: {}",
        row(&pose_from_iso(&plan.start.base)),
        row(&plan.start.q),
        contacts(&plan.start.contacts)
    );
    let _ = writeln!(o, "steps:");
    for s in &plan.steps {
        let (shift, swing) = step_durations(s, timing);
        let mv = &s.limb_move;
        let _ = writeln!(
            o,
            "  - limb: {}\n    from: {}\n    to: {}\n    base: {}\n    ratios: {}",
            q(model.end_effector_name(mv.end_effector)),
            q(&holds.get(mv.from).id),
            q(&holds.get(mv.to).id),
            row(&pose_from_iso(&s.base)),
            row(&s.ratios)
        );
        if let Some(m) = &s.margins {
            let _ = writeln!(o, "    margins: {}", row(m));
        }
        let _ = writeln!(o, "    shift:\n      duration: {shift:?}\n      base:");
        for x in &s.shift {
            let _ = writeln!(o, "        - {}", row(&pose_from_iso(&x.base)));
        }
        let _ = writeln!(o, "      q:");
        for x in &s.shift {
            let _ = writeln!(o, "        - {}", row(&x.q));
        }
        let _ = writeln!(o, "    swing:\n      duration: {swing:?}\n      q:");
        for x in &mv.q {
            let _ = writeln!(o, "        - {}", row(x));
        }
    }
    Ok(o)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    robot: String,
    holds: String,
    goal: String,
    #[serde(default)]
    torque_limit: Option<f64>,
    joints: Vec<String>,
    start: RawStart,
    steps: Vec<RawStep>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStart {
    base: [f64; 6],
    q: Vec<f64>,
    contacts: std::collections::BTreeMap<String, String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStep {
    limb: String,
    from: String,
    to: String,
    base: [f64; 6],
    shift: RawShift,
    swing: RawSwing,
    ratios: [f64; 3],
    #[serde(default)]
    margins: Option<[f64; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawShift {
    duration: f64,
    base: Vec<[f64; 6]>,
    q: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSwing {
    duration: f64,
    q: Vec<Vec<f64>>,
}

/// The robot and hold-set files a plan file names (resolved against its folder), and its
/// torque limit: what [`read_plan`] needs loaded.
///
/// # Errors
/// [`Error::Io`] or [`Error::Yaml`] for a file that cannot be read or parsed.
pub fn plan_sources(path: &Path) -> Result<(PathBuf, PathBuf, Option<f64>)> {
    let text = crate::files::read_text(path, crate::files::MAX_YAML_BYTES, "plan")?;
    let raw: RawPlan = crate::files::parse_yaml(&text, path)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    Ok((dir.join(raw.robot), dir.join(raw.holds), raw.torque_limit))
}

/// Reads the plan file `path` for `model` on `holds` (those it names, or others to run it
/// on), checked as the module doc says.
///
/// # Errors
/// [`Error::Yaml`] naming the file, the step and the field: unknown names, numbers that are
/// not finite, rows of the wrong length, a step that does not start where the last ended, a
/// contact point off its hold.
pub fn read_plan(path: &Path, model: &Model, holds: &HoldSet) -> Result<PlanFile> {
    let text = crate::files::read_text(path, crate::files::MAX_YAML_BYTES, "plan")?;
    let raw: RawPlan = crate::files::parse_yaml(&text, path)?;
    let err = |field: &str, message: String| Error::Yaml {
        file: path.to_path_buf(),
        location: None,
        message: format!("{field}: {message}"),
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let names: Vec<&str> = (0..model.nq()).map(|i| model.coordinate_name(i)).collect();
    if raw
        .joints
        .iter()
        .map(String::as_str)
        .ne(names.iter().copied())
    {
        return Err(err(
            "joints",
            format!(
                "{:?} are not robot '{}''s joint coordinates {names:?}",
                raw.joints, model.name
            ),
        ));
    }
    if let Some(t) = raw.torque_limit {
        if !(t > 0.0 && Model::valid_torque_limit(t)) {
            return Err(err(
                "torque_limit",
                format!("{t} must be a number from 1e-9 to 1e12"),
            ));
        }
    }
    let finite = |field: &str, v: &[f64], n: usize| -> Result<()> {
        if v.len() != n {
            return Err(err(field, format!("{} values, expected {n}", v.len())));
        }
        if let Some(x) = v
            .iter()
            .find(|x| !x.is_finite() || x.abs() > crate::math::MAX_LENGTH)
        {
            return Err(err(field, format!("{x} is not a finite number within 1e6")));
        }
        Ok(())
    };
    let nq = model.nq();
    let mut fk = crate::data::Data::new(model);
    // Checks `contacts` on their holds at (`base`, `q`); returns where every contact point is.
    let mut off_holds = |field: &str,
                         base: &Iso3,
                         q: &[f64],
                         contacts: &[Contact]|
     -> Result<Vec<crate::math::Vec3>> {
        crate::kinematics::forward_kinematics(model, &mut fk, base, q)?;
        // (A foot with collision geometry touches where its shapes meet each hold's plane.)
        fk.set_contact_normals(
            contacts
                .iter()
                .map(|c| (c.end_effector, holds.get(c.hold).normal)),
        );
        crate::kinematics::contact_positions(model, &mut fk);
        for c in contacts {
            let d =
                (fk.contact_positions[c.end_effector.idx()] - holds.get(c.hold).position).norm();
            if d > ON_HOLD {
                return Err(err(
                    field,
                    format!(
                        "{} is {d:.4} m from hold '{}' (at most {ON_HOLD} m): the plan is not for these holds",
                        model.end_effector_name(c.end_effector),
                        holds.get(c.hold).id
                    ),
                ));
            }
        }
        Ok(fk.contact_positions.clone())
    };
    finite("start.base", &raw.start.base, 6)?;
    finite("start.q", &raw.start.q, nq)?;
    let mut contacts = Vec::new();
    for (l, h) in &raw.start.contacts {
        let e = model
            .end_effector(l)
            .map_err(|e| err("start.contacts", e.to_string()))?;
        let hold = holds
            .hold(h)
            .map_err(|e| err("start.contacts", e.to_string()))?;
        contacts.push(Contact {
            end_effector: e,
            hold,
        });
    }
    if contacts.is_empty() {
        return Err(err("start.contacts", "no contacts".into()));
    }
    let start = Stance::at(
        "start",
        &contacts,
        &iso_from_pose(&raw.start.base),
        &raw.start.q,
    );
    off_holds("start", &start.base, &start.q, &contacts)?;
    let goal = Goal::parse(model, holds, &raw.goal).map_err(|e| err("goal", e.to_string()))?;
    let mut steps = Vec::with_capacity(raw.steps.len());
    let mut durations = Vec::with_capacity(raw.steps.len());
    let (mut base, mut q) = (start.base, start.q.clone());
    for (k, s) in raw.steps.iter().enumerate() {
        let at = |f: &str| format!("steps[{k}].{f}");
        let limb = model
            .end_effector(&s.limb)
            .map_err(|e| err(&at("limb"), e.to_string()))?;
        let from = holds
            .hold(&s.from)
            .map_err(|e| err(&at("from"), e.to_string()))?;
        let to = holds
            .hold(&s.to)
            .map_err(|e| err(&at("to"), e.to_string()))?;
        let Some(i) = contacts.iter().position(|c| c.end_effector == limb) else {
            return Err(err(
                &at("limb"),
                format!("{} is not in contact here", s.limb),
            ));
        };
        if contacts[i].hold != from {
            return Err(err(
                &at("from"),
                format!(
                    "{} is on '{}' here, not '{}'",
                    s.limb,
                    holds.get(contacts[i].hold).id,
                    s.from
                ),
            ));
        }
        if contacts.iter().any(|c| c.hold == to) {
            return Err(err(&at("to"), format!("hold '{}' is taken here", s.to)));
        }
        for (f, d) in [
            ("shift.duration", s.shift.duration),
            ("swing.duration", s.swing.duration),
        ] {
            if !(d.is_finite() && d > 0.0 && d <= MAX_PHASE) {
                return Err(err(
                    &at(f),
                    format!("{d} s must be finite, > 0 and at most {MAX_PHASE} s"),
                ));
            }
        }
        finite(&at("base"), &s.base, 6)?;
        finite(&at("ratios"), &s.ratios, 3)?;
        if let Some(m) = &s.margins {
            finite(&at("margins"), m, 3)?;
        }
        if s.shift.base.len() != s.shift.q.len() || s.shift.q.is_empty() {
            return Err(err(
                &at("shift"),
                format!(
                    "{} poses and {} joint rows (the same number, at least one)",
                    s.shift.base.len(),
                    s.shift.q.len()
                ),
            ));
        }
        if s.swing.q.len() < 2 {
            return Err(err(
                &at("swing.q"),
                format!("{} rows (at least 2)", s.swing.q.len()),
            ));
        }
        let mut shift = Vec::with_capacity(s.shift.q.len());
        for (j, (b, row)) in s.shift.base.iter().zip(&s.shift.q).enumerate() {
            finite(&at(&format!("shift.base[{j}]")), b, 6)?;
            finite(&at(&format!("shift.q[{j}]")), row, nq)?;
            let b = iso_from_pose(b);
            off_holds(&at(&format!("shift[{j}]")), &b, row, &contacts)?;
            shift.push(ShiftSample {
                base: b,
                q: row.clone(),
            });
        }
        let first = &shift[0];
        let gap = (first.base.translation.vector - base.translation.vector).norm()
            + crate::math::max_abs_difference(&first.q, &q);
        if gap > 1e-6 {
            return Err(err(
                &at("shift"),
                format!("starts {gap:.3e} away from where the last step ended"),
            ));
        }
        let step_base = iso_from_pose(&s.base);
        let last = shift.last().expect("one at least");
        if (last.base.translation.vector - step_base.translation.vector).norm() > 1e-6 {
            return Err(err(&at("base"), "is not where the shift ends".into()));
        }
        let support = super::climb::without(&contacts, limb);
        let mut points = Vec::with_capacity(s.swing.q.len());
        for (j, row) in s.swing.q.iter().enumerate() {
            finite(&at(&format!("swing.q[{j}]")), row, nq)?;
            let at_row = off_holds(&at(&format!("swing.q[{j}]")), &step_base, row, &support)?;
            points.push(at_row[limb.idx()]);
        }
        if s.swing.q[0]
            .iter()
            .zip(&last.q)
            .any(|(a, b)| (a - b).abs() > 1e-6)
        {
            return Err(err(&at("swing.q[0]"), "is not where the shift ends".into()));
        }
        let mut after = contacts.clone();
        after[i].hold = to;
        let end = s.swing.q.last().expect("two at least");
        off_holds(&at("swing.q (its end)"), &step_base, end, &after)?;
        let length = crate::math::path_length(&points);
        steps.push(PlanStep {
            contacts: contacts.clone(),
            shift,
            base: step_base,
            limb_move: LimbMove {
                end_effector: limb,
                from,
                to,
                points,
                q: s.swing.q.clone(),
                length,
            },
            ratios: s.ratios,
            margins: s.margins,
        });
        durations.push((s.shift.duration, s.swing.duration));
        contacts = after;
        base = step_base;
        q = end.clone();
    }
    Ok(PlanFile {
        file: path.to_path_buf(),
        robot: dir.join(&raw.robot),
        holds: dir.join(&raw.holds),
        torque_limit: raw.torque_limit,
        plan: ClimbPlan {
            start,
            steps,
            goal,
            stats: SearchStats::default(),
        },
        durations,
    })
}

/// A step of a plan re-checked: its stances before and after by the full stance check, and
/// the supporting limbs at every sample of the limb's path by their min-max torque ratio.
#[derive(Clone, Debug)]
pub struct StepCheck {
    /// The check of the stance before the step (every limb, at the step's chassis pose).
    pub before: crate::check::CheckReport,
    /// The largest min-max torque ratio of the supporting limbs over the limb's path (∞
    /// when no forces hold one sample), and that sample.
    pub during: (f64, usize),
    /// The check of the stance after it.
    pub after: crate::check::CheckReport,
}

impl StepCheck {
    /// Whether the step holds: both stances feasible and collision-free, the supporting
    /// limbs within their torque limits all along the path.
    pub fn holds(&self) -> bool {
        self.before.feasible()
            && self.after.feasible()
            && self.before.collisions.is_empty()
            && self.after.collisions.is_empty()
            && self.during.0 <= 1.0
    }
}

/// Re-checks every step of `plan` on `holds` with `settings` (the user's cones, limits,
/// objective and collision settings), independently of how it was planned: the shift's last
/// sample and the step's end by [`Checker::check`](crate::check::Checker::check), every path
/// sample of the supporting limbs by the min-max torque ratio.
///
/// # Errors
/// As [`Checker::check`](crate::check::Checker::check).
pub fn verify(
    model: &Model,
    holds: &HoldSet,
    plan: &ClimbPlan,
    settings: &crate::check::CheckSettings,
    collision: Option<(
        &crate::collision::CollisionModel,
        &crate::collision::Environment,
    )>,
) -> Result<Vec<StepCheck>> {
    let stance =
        |contacts: &[Contact], base: &Iso3, q: &[f64]| Stance::at("plan", contacts, base, q);
    let mut checker = crate::check::Checker::default();
    let mut ratio_checker = crate::check::Checker::default();
    let ratio_settings = crate::check::CheckSettings {
        objective: crate::check::Objective::MinMaxTorqueRatio,
        collision: None,
        ..settings.clone()
    };
    let mut out = Vec::with_capacity(plan.steps.len());
    for s in &plan.steps {
        let q0 = &s.shift.last().expect("a shift has samples").q;
        let before = checker.check(
            model,
            holds,
            &stance(&s.contacts, &s.base, q0),
            settings,
            collision,
        )?;
        let support = s.supporting();
        let mut during = (0.0f64, 0usize);
        for (k, q) in s.limb_move.q.iter().enumerate().skip(1) {
            let r = ratio_checker.check(
                model,
                holds,
                &stance(&support, &s.base, q),
                &ratio_settings,
                None,
            )?;
            let v = r.min_max_torque_ratio.unwrap_or(f64::INFINITY);
            if v > during.0 {
                during = (v, k);
            }
        }
        let end = s.limb_move.q.last().expect("two samples");
        let after = checker.check(
            model,
            holds,
            &stance(&s.contacts_after(), &s.base, end),
            settings,
            collision,
        )?;
        out.push(StepCheck {
            before,
            during,
            after,
        });
    }
    Ok(out)
}
