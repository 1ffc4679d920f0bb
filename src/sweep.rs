//! Many stances at once: a stance check at every point of a grid or of random samples over
//! any of the base pose, hold positions, a friction scale, the torque limit, the external
//! wrench and given joint angles, in parallel on every core.
//!
//! A sweep is a list of points numbered `0..len`: a grid (the last axis varies fastest) or
//! `samples` random points, point `i`'s values drawn from a counter-based generator keyed by
//! the seed and `i` alone. Points run in fixed blocks of [`BLOCK`] consecutive indices; each
//! block runs on one thread from a fresh [`Checker`] (its programs then re-solved warm from
//! point to point), and every point's inverse kinematics starts from the nominal stance's
//! solution. So a point's result depends on nothing but its index: any number of threads,
//! and any split into shards ([`Sweep::shard_range`]), give the same lines, and the shards'
//! files concatenate into the whole run's.

use std::ops::Range;

use rayon::prelude::*;

use crate::check::{balanced_stance, stance_collides, CheckReport, CheckSettings, Checker};
use crate::collision::{CollisionModel, Environment};
use crate::error::{Error, Result};
use crate::holds::{HoldId, HoldSet, StanceSpec, MAX_FRICTION, MIN_FRICTION};
use crate::math::{iso_from_pose, pose_from_iso, MAX_LENGTH};
use crate::model::Model;
use crate::stance::{IkSettings, Stance};

/// Consecutive points run on one thread with one [`Checker`] (warm from point to point).
pub const BLOCK: usize = 64;

/// A quantity a sweep varies.
#[derive(Clone, Debug, PartialEq)]
pub enum Param {
    /// Component `0..6` of the base pose `x, y, z, roll, pitch, yaw` (m, rad; world).
    Base(usize),
    /// Coordinate `axis` (0, 1, 2: x, y, z; m, world) of a hold's position.
    Hold {
        /// The hold.
        hold: HoldId,
        /// 0, 1 or 2.
        axis: usize,
    },
    /// A factor on every hold's friction coefficient μ (holds given as edge vectors keep
    /// their edges).
    Friction,
    /// The torque limit of every joint (N·m or N), as `--torque-limit`.
    TorqueLimit,
    /// Component `0..6` of the hold set's external wrench `fx, fy, fz, tx, ty, tz` (N, N·m;
    /// world, about the base origin).
    Wrench(usize),
    /// A joint's angle (rad or m), given to the stance; the other contact-limb joints are
    /// solved by inverse kinematics.
    Joint(usize),
}

const BASE: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const WRENCH: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];
const XYZ: [&str; 3] = ["x", "y", "z"];

impl Param {
    /// Parses a parameter name: `base.x|y|z|roll|pitch|yaw`, `hold.ID.x|y|z`, `friction`,
    /// `torque_limit`, `wrench.fx|fy|fz|tx|ty|tz`, `joint.NAME`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an unknown parameter, [`Error::UnknownName`] for an
    /// unknown hold or joint.
    pub fn parse(model: &Model, holds: &HoldSet, name: &str) -> Result<Param> {
        let known = "base.x|y|z|roll|pitch|yaw, hold.ID.x|y|z, friction, torque_limit, \
                     wrench.fx|fy|fz|tx|ty|tz, joint.NAME";
        let bad = || {
            Error::invalid(
                format!("sweep parameter '{name}'"),
                format!("not a parameter (known: {known})"),
            )
        };
        let pick = |list: &[&str], s: &str| list.iter().position(|x| *x == s);
        match name {
            "friction" => return Ok(Param::Friction),
            "torque_limit" | "torque-limit" => return Ok(Param::TorqueLimit),
            _ => {}
        }
        let (head, rest) = name.split_once('.').ok_or_else(bad)?;
        match head {
            "base" => {
                if matches!(model.base, crate::model::Base::Fixed) {
                    return Err(Error::invalid(
                        format!("sweep parameter '{name}'"),
                        format!("robot '{}' has a fixed base", model.name),
                    ));
                }
                pick(&BASE, rest).map(Param::Base).ok_or_else(bad)
            }
            "wrench" => pick(&WRENCH, rest).map(Param::Wrench).ok_or_else(bad),
            "joint" => Ok(Param::Joint(model.coordinate_index(rest)?)),
            "hold" => {
                let (id, axis) = rest.rsplit_once('.').ok_or_else(bad)?;
                let axis = pick(&XYZ, axis).ok_or_else(bad)?;
                Ok(Param::Hold {
                    hold: holds.hold(id)?,
                    axis,
                })
            }
            _ => Err(bad()),
        }
    }

    /// The parameter's name as [`parse`](Self::parse) reads it.
    pub fn name(&self, model: &Model, holds: &HoldSet) -> String {
        match self {
            Param::Base(k) => format!("base.{}", BASE[*k]),
            Param::Hold { hold, axis } => format!("hold.{}.{}", holds.get(*hold).id, XYZ[*axis]),
            Param::Friction => "friction".into(),
            Param::TorqueLimit => "torque_limit".into(),
            Param::Wrench(k) => format!("wrench.{}", WRENCH[*k]),
            Param::Joint(i) => format!("joint.{}", model.coordinate_name(*i)),
        }
    }

    /// Checks that `v` is a value this parameter can take.
    fn validate(&self, model: &Model, holds: &HoldSet, v: f64) -> Result<()> {
        let bad = |why: &str| {
            Err(Error::invalid(
                format!("sweep parameter '{}'", self.name(model, holds)),
                format!("{v}: {why}"),
            ))
        };
        if !v.is_finite() {
            return bad("not a finite number");
        }
        match self {
            Param::Base(k) if *k < 3 && v.abs() > MAX_LENGTH => bad("beyond 1e6 m"),
            Param::Base(_) if v.abs() > 1e3 => bad("an angle beyond 1e3 rad"),
            Param::Hold { .. } if v.abs() > MAX_LENGTH => bad("beyond 1e6 m"),
            Param::Friction => {
                if v <= 0.0 {
                    return bad("a friction factor must be positive");
                }
                for h in holds.holds() {
                    if let Some(mu) = h.friction {
                        if !(MIN_FRICTION..=MAX_FRICTION).contains(&(mu * v)) {
                            return bad(&format!(
                                "hold '{}' would have μ = {:e}, outside [{MIN_FRICTION:e}, {MAX_FRICTION:e}]",
                                h.id,
                                mu * v
                            ));
                        }
                    }
                }
                Ok(())
            }
            Param::TorqueLimit if v < 0.0 => bad("a torque limit must be non-negative"),
            Param::Wrench(_) if v.abs() > crate::holds::MAX_HOLD_FORCE => {
                bad("beyond 1e12 N or N·m")
            }
            Param::Joint(_) if v.abs() > 1e3 => bad("beyond 1e3"),
            _ => Ok(()),
        }
    }
}

/// One varied parameter: a grid of `n` values from `lo` to `hi` (both included; `n = 1` is
/// `lo` alone), or the range random samples are drawn from.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// What varies.
    pub param: Param,
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Grid points (ignored by random sampling).
    pub n: usize,
}

impl Axis {
    /// Value `k` of the grid.
    pub fn value(&self, k: usize) -> f64 {
        if self.n <= 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * k as f64 / (self.n - 1) as f64
        }
    }
}

/// How the points are laid out.
#[derive(Clone, Debug, PartialEq)]
pub enum Sampling {
    /// Every combination of the axes' grid values, the last axis fastest.
    Grid,
    /// `samples` points, each value uniform in its axis's `[lo, hi]`.
    Random {
        /// Number of points.
        samples: usize,
        /// Seed: the same seed draws the same points.
        seed: u64,
    },
}

/// A sweep: the nominal stance, what varies and how.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The nominal stance (contacts, base, held joints) each point changes.
    pub spec: StanceSpec,
    /// Joint values the inverse kinematics of every point starts from, not held (a named
    /// stance's joints, so that moving the base or a hold re-solves its limbs).
    pub start: Vec<(String, f64)>,
    /// The varied parameters.
    pub axes: Vec<Axis>,
    /// Grid or random samples.
    pub sampling: Sampling,
}

/// Largest number of points of one sweep.
pub const MAX_POINTS: usize = 1 << 32;

impl Sweep {
    /// Checks the sweep against the robot and hold set: at least one axis, no parameter
    /// twice, finite bounds the parameter can take, at least one point and at most
    /// [`MAX_POINTS`].
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the parameter and value.
    pub fn validate(&self, model: &Model, holds: &HoldSet) -> Result<()> {
        if self.axes.is_empty() {
            return Err(Error::invalid(
                "sweep",
                "no parameter varies (give at least one)",
            ));
        }
        for (i, a) in self.axes.iter().enumerate() {
            let name = a.param.name(model, holds);
            if self.axes[..i].iter().any(|b| b.param == a.param) {
                return Err(Error::invalid(
                    format!("sweep parameter '{name}'"),
                    "given twice",
                ));
            }
            a.param.validate(model, holds, a.lo)?;
            a.param.validate(model, holds, a.hi)?;
            if self.sampling == Sampling::Grid && a.n == 0 {
                return Err(Error::invalid(
                    format!("sweep parameter '{name}'"),
                    "a range of 0 points",
                ));
            }
            if matches!(self.sampling, Sampling::Random { .. }) && a.hi < a.lo {
                return Err(Error::invalid(
                    format!("sweep parameter '{name}'"),
                    format!("range {}..{} is empty", a.lo, a.hi),
                ));
            }
        }
        let len = match self.sampling {
            Sampling::Grid => self
                .axes
                .iter()
                .try_fold(1usize, |acc, a| acc.checked_mul(a.n)),
            Sampling::Random { samples, .. } => Some(samples),
        };
        match len {
            Some(0) => Err(Error::invalid("sweep", "no points (0 samples)")),
            Some(n) if n <= MAX_POINTS => Ok(()),
            _ => Err(Error::invalid(
                "sweep",
                format!("more than {MAX_POINTS} points"),
            )),
        }
    }

    /// The nominal stance: the spec with the start joints (those it does not hold) given.
    ///
    /// # Errors
    /// As [`Stance::from_spec`].
    pub fn nominal(&self, model: &Model, holds: &HoldSet) -> Result<Stance> {
        let mut spec = self.spec.clone();
        for (n, v) in &self.start {
            if !spec.joints.iter().any(|(m, _)| m == n) {
                spec.joints.push((n.clone(), *v));
            }
        }
        match Stance::from_spec(model, holds, &spec, &IkSettings::default()) {
            Ok(s) => Ok(s),
            Err(_) if !self.start.is_empty() => {
                Stance::from_spec(model, holds, &self.spec, &IkSettings::default())
            }
            Err(e) => Err(e),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        match self.sampling {
            Sampling::Grid => self.axes.iter().map(|a| a.n).product(),
            Sampling::Random { samples, .. } => samples,
        }
    }

    /// Whether the sweep has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of point `i`, one per axis.
    pub fn point(&self, i: usize, out: &mut [f64]) {
        match self.sampling {
            Sampling::Grid => {
                let mut rest = i;
                for (k, a) in self.axes.iter().enumerate().rev() {
                    out[k] = a.value(rest % a.n.max(1));
                    rest /= a.n.max(1);
                }
            }
            Sampling::Random { seed, .. } => {
                for (k, a) in self.axes.iter().enumerate() {
                    let u = crate::math::counter_uniform(seed, i as u64, k as u64);
                    out[k] = a.lo + (a.hi - a.lo) * u;
                }
            }
        }
    }

    /// The points of shard `index` of `count` (0-based): a contiguous run of whole blocks,
    /// so that the shards' outputs, in shard order, are the whole sweep's.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for `count` 0 or `index ≥ count`.
    pub fn shard_range(&self, index: usize, count: usize) -> Result<Range<usize>> {
        if count == 0 || index >= count {
            return Err(Error::invalid(
                "shard",
                format!("{index}/{count}: give I/N with 0 ≤ I < N"),
            ));
        }
        let blocks = self.len().div_ceil(BLOCK);
        let first = blocks * index / count;
        let last = blocks * (index + 1) / count;
        Ok((first * BLOCK).min(self.len())..(last * BLOCK).min(self.len()))
    }
}

/// What a point came to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointStatus {
    /// The robot holds the stance.
    Feasible,
    /// It does not (forces, torques, collisions or joint limits).
    Infeasible,
    /// A hold is out of reach (no stance to check).
    Unreachable,
    /// The solver failed numerically: the answer is unknown (never counted as feasible).
    SolverFailure,
    /// The point's input is invalid (the message says why).
    Error,
}

impl PointStatus {
    /// `feasible`, `infeasible`, `unreachable`, `solver_failure`, `error`.
    pub fn as_str(self) -> &'static str {
        match self {
            PointStatus::Feasible => "feasible",
            PointStatus::Infeasible => "infeasible",
            PointStatus::Unreachable => "unreachable",
            PointStatus::SolverFailure => "solver_failure",
            PointStatus::Error => "error",
        }
    }
}

/// What limits a point: for a feasible one its largest usage, for an infeasible one its
/// first diagnosed cause, for an unreachable one the hold out of reach.
#[derive(Clone, Debug, PartialEq)]
pub struct Limiting {
    /// `torque`, `friction` (feasible); a diagnosis kind (`torque_ratio`, `torque_limit`,
    /// `friction`, `hold_overload`, `no_balance`, `collision`, `joint_range`); `reach`.
    pub kind: &'static str,
    /// The joint, contact link, hold or link pair concerned (empty when none).
    pub name: String,
    /// The usage (feasible), the amount needed (infeasible), the distance short (reach).
    pub value: f64,
}

/// The result of one point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// Point index in the sweep.
    pub index: usize,
    /// The point's values, one per axis.
    pub values: Vec<f64>,
    /// What it came to.
    pub status: PointStatus,
    /// The check's objective (feasible points).
    pub objective: Option<f64>,
    /// The min-max torque ratio, when forces balancing within the cones exist.
    pub min_max_torque_ratio: Option<f64>,
    /// 1 − the largest friction usage (feasible points).
    pub friction_margin: Option<f64>,
    /// 1 − the largest torque usage |τ|/τmax (feasible points).
    pub torque_margin: Option<f64>,
    /// What limits the point.
    pub limiting: Option<Limiting>,
    /// The stance's joint coordinates (empty when unreachable or invalid).
    pub q: Vec<f64>,
    /// The error or solver message (unreachable, error, solver failure).
    pub message: Option<String>,
}

/// Counts and figures of a sweep (or of a shard's points).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Points run.
    pub points: usize,
    /// Of which feasible, infeasible, unreachable, solver failures, invalid.
    pub feasible: usize,
    /// Infeasible points.
    pub infeasible: usize,
    /// Points with a hold out of reach.
    pub unreachable: usize,
    /// Points the solver failed on.
    pub solver_failures: usize,
    /// Points with invalid input.
    pub errors: usize,
    /// The feasible point with the largest common margin min(torque, friction margin).
    pub best: Option<(usize, f64)>,
    /// Smallest and largest min-max torque ratio over the points that have one.
    pub ratio_range: Option<(f64, f64)>,
    /// Wall time (s).
    pub seconds: f64,
}

impl Summary {
    fn add(&mut self, r: &PointResult) {
        self.points += 1;
        match r.status {
            PointStatus::Feasible => self.feasible += 1,
            PointStatus::Infeasible => self.infeasible += 1,
            PointStatus::Unreachable => self.unreachable += 1,
            PointStatus::SolverFailure => self.solver_failures += 1,
            PointStatus::Error => self.errors += 1,
        }
        if let (Some(t), Some(f)) = (r.torque_margin, r.friction_margin) {
            let m = t.min(f);
            if self.best.is_none_or(|(_, b)| m > b) {
                self.best = Some((r.index, m));
            }
        }
        if let Some(x) = r.min_max_torque_ratio {
            self.ratio_range = Some(match self.ratio_range {
                None => (x, x),
                Some((a, b)) => (a.min(x), b.max(x)),
            });
        }
    }
}

/// What every point shares: the robot, the nominal hold set and settings, the collision
/// model, and the nominal stance's joints (the inverse kinematics' start).
struct Shared<'a> {
    model: &'a Model,
    holds: &'a HoldSet,
    sweep: &'a Sweep,
    settings: &'a CheckSettings,
    collision: Option<(&'a CollisionModel, &'a Environment)>,
    nominal_q: Option<Vec<f64>>,
    base: [f64; 6],
}

/// One thread's state: its checker and its copy of the hold set.
struct Worker {
    checker: Checker,
    holds: HoldSet,
    values: Vec<f64>,
}

/// Runs the points `range` of `sweep` (all of them: `0..sweep.len()`; a shard:
/// [`Sweep::shard_range`]) on every core, handing the results to `sink` in index order and
/// the number done so far to `progress` as blocks finish.
///
/// # Errors
/// An invalid sweep ([`Sweep::validate`]) or stance; a point's own failure is its status.
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &Model,
    holds: &HoldSet,
    sweep: &Sweep,
    settings: &CheckSettings,
    collision: Option<(&CollisionModel, &Environment)>,
    range: Range<usize>,
    progress: &(dyn Fn(usize) + Sync),
    mut sink: impl FnMut(&PointResult) -> Result<()>,
) -> Result<Summary> {
    sweep.validate(model, holds)?;
    settings.program.validate()?;
    if range.end > sweep.len() || range.start > range.end {
        return Err(Error::invalid(
            "sweep range",
            format!("{range:?} of {} points", sweep.len()),
        ));
    }
    let t0 = std::time::Instant::now();
    let base = pose_from_iso(&sweep.spec.base.unwrap_or(model.default_base_pose));
    // The nominal stance (checked names, its solution the start of every point's IK).
    let nominal_q = match sweep.nominal(model, holds) {
        Ok(s) => Some(s.q),
        Err(Error::Unreachable { .. }) => None,
        Err(e) => return Err(e),
    };
    let shared = Shared {
        model,
        holds,
        sweep,
        settings,
        collision,
        nominal_q,
        base,
    };
    let mut summary = Summary::default();
    let first_block = range.start / BLOCK;
    let end_block = range.end.div_ceil(BLOCK);
    // Batches of blocks, a few per thread, so results stream out in order.
    let batch = 4 * rayon::current_num_threads().max(1);
    let mut b = first_block;
    let mut done = 0;
    while b < end_block {
        let e = (b + batch).min(end_block);
        let results: Vec<Vec<PointResult>> = (b..e)
            .into_par_iter()
            .map_init(
                || Worker {
                    checker: Checker::default(),
                    holds: holds.clone(),
                    values: vec![0.0; sweep.axes.len()],
                },
                |w, blk| {
                    // A fresh checker per block: a point's result never depends on where
                    // the blocks of other threads ended.
                    // A range that starts inside a block replays the block's first points
                    // (not reported), so that every point has its full run's history.
                    w.checker = Checker::default();
                    let hi = ((blk + 1) * BLOCK).min(range.end);
                    (blk * BLOCK..hi)
                        .map(|i| run_point(&shared, w, i))
                        .filter(|r| r.index >= range.start)
                        .collect()
                },
            )
            .collect();
        for block in results {
            for r in &block {
                summary.add(r);
                sink(r)?;
            }
            done += block.len();
        }
        progress(done);
        b = e;
    }
    summary.seconds = t0.elapsed().as_secs_f64();
    Ok(summary)
}

/// The stance and check of point `i`.
fn run_point(sh: &Shared, w: &mut Worker, i: usize) -> PointResult {
    let (model, sweep) = (sh.model, sh.sweep);
    sweep.point(i, &mut w.values);
    let mut result = PointResult {
        index: i,
        values: w.values.clone(),
        status: PointStatus::Error,
        objective: None,
        min_max_torque_ratio: None,
        friction_margin: None,
        torque_margin: None,
        limiting: None,
        q: Vec::new(),
        message: None,
    };
    let mut spec = sweep.spec.clone();
    let mut settings = sh.settings.clone();
    let mut base = sh.base;
    let mut base_moved = false;
    // The worker's hold set back to nominal where a parameter changes it, then this point's.
    for a in &sweep.axes {
        match a.param {
            Param::Hold { hold, .. } => {
                w.holds.hold_mut(hold).position = sh.holds.get(hold).position;
            }
            Param::Friction => {
                for (k, h0) in sh.holds.holds().iter().enumerate() {
                    w.holds.hold_mut(HoldId(k as u32)).friction = h0.friction;
                }
            }
            Param::Wrench(_) => w.holds.external_wrench = sh.holds.external_wrench,
            _ => {}
        }
    }
    for (a, &v) in sweep.axes.iter().zip(&w.values) {
        match a.param {
            Param::Base(k) => {
                base[k] = v;
                base_moved = true;
            }
            Param::Hold { hold, axis } => w.holds.hold_mut(hold).position[axis] = v,
            Param::Friction => {
                for k in 0..w.holds.holds().len() {
                    let h = w.holds.hold_mut(HoldId(k as u32));
                    h.friction = h.friction.map(|mu| mu * v);
                }
            }
            Param::TorqueLimit => settings.program.torque_limit = Some(v),
            Param::Wrench(k) => w.holds.external_wrench[k] = v,
            Param::Joint(j) => {
                let name = model.coordinate_name(j).to_string();
                spec.joints.retain(|(n, _)| *n != name);
                spec.joints.push((name, v));
            }
        }
    }
    if base_moved || spec.base.is_some() {
        spec.base = Some(iso_from_pose(&base));
    }
    let holds = &w.holds;
    let stance = match point_stance(sh, holds, &spec, &settings) {
        Ok(s) => s,
        Err(e) => {
            if let Error::Unreachable {
                end_effector,
                distance,
                ..
            } = &e
            {
                result.status = PointStatus::Unreachable;
                result.limiting = Some(Limiting {
                    kind: "reach",
                    name: end_effector.clone(),
                    value: *distance,
                });
            }
            result.message = Some(e.to_string());
            return result;
        }
    };
    result.q = stance.q.clone();
    match w
        .checker
        .check(model, holds, &stance, &settings, sh.collision)
    {
        Ok(r) => fill(&mut result, &r),
        Err(e) => result.message = Some(e.to_string()),
    }
    result
}

/// The point's stance: inverse kinematics from the nominal solution; when the robot has
/// free passive joints, or that solution collides, the search `climb check` makes
/// ([`balanced_stance`]).
fn point_stance(
    sh: &Shared,
    holds: &HoldSet,
    spec: &StanceSpec,
    settings: &CheckSettings,
) -> Result<Stance> {
    let model = sh.model;
    let search = || {
        balanced_stance(
            model,
            holds,
            spec,
            &IkSettings::default(),
            settings,
            sh.collision,
            16,
        )
    };
    let Some(q0) = &sh.nominal_q else {
        return search();
    };
    if !crate::check::free_passive_joints(model, spec).is_empty() {
        return search();
    }
    let mut b = Stance::builder(model, holds)
        .name(&spec.name)
        .contacts(spec.contacts.iter().cloned())
        .joints(spec.joints.iter().cloned())
        .warm_start(q0);
    if let Some(base) = spec.base {
        b = b.base(base);
    }
    let s = b.build()?;
    if let Some((cm, env)) = sh.collision {
        if stance_collides(model, holds, &s, cm, env)? {
            return search();
        }
    }
    Ok(s)
}

/// The figures of a check into a point's result.
fn fill(out: &mut PointResult, r: &CheckReport) {
    use crate::check::{Cause, Verdict};
    out.min_max_torque_ratio = r.min_max_torque_ratio;
    match &r.verdict {
        Verdict::Feasible => {
            out.status = PointStatus::Feasible;
            out.objective = r.objective;
            out.friction_margin = r.friction_margin;
            let (tu, fu) = r.largest_usages();
            out.torque_margin = Some(1.0 - tu);
            let torque = r
                .joints
                .iter()
                .filter_map(|j| j.usage.map(|u| (u, j.name.clone())))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let friction = r
                .contacts
                .iter()
                .filter_map(|c| c.friction_usage.map(|u| (u, c.link.clone())))
                .max_by(|a, b| a.0.total_cmp(&b.0));
            out.limiting = match (torque, friction) {
                (Some((t, j)), Some((f, _))) if t >= f => Some(Limiting {
                    kind: "torque",
                    name: j,
                    value: tu,
                }),
                (_, Some((_, l))) => Some(Limiting {
                    kind: "friction",
                    name: l,
                    value: fu,
                }),
                (Some((_, j)), None) => Some(Limiting {
                    kind: "torque",
                    name: j,
                    value: tu,
                }),
                (None, None) => None,
            };
        }
        Verdict::Infeasible => {
            out.status = PointStatus::Infeasible;
            out.limiting = r.diagnosis.first().map(|d| {
                let (kind, name, value) = match &d.cause {
                    Cause::TorqueRatio { needed } => ("torque_ratio", String::new(), *needed),
                    Cause::TorqueLimit { joint, needed, .. } => {
                        ("torque_limit", joint.clone(), *needed)
                    }
                    Cause::HoldOverload { hold, needed, .. } => {
                        ("hold_overload", hold.clone(), *needed)
                    }
                    Cause::Friction {
                        link,
                        needed_mu,
                        missing,
                        ..
                    } => ("friction", link.clone(), needed_mu.unwrap_or(*missing)),
                    Cause::NoBalance { force, moment, .. } => (
                        "no_balance",
                        String::new(),
                        (force.norm_squared() + moment.norm_squared()).sqrt(),
                    ),
                    Cause::Collision { a, b, depth } => ("collision", format!("{a}/{b}"), *depth),
                    Cause::JointRange { joint, q, .. } => ("joint_range", joint.clone(), *q),
                };
                Limiting { kind, name, value }
            });
        }
        Verdict::SolverFailure(m) => {
            out.status = PointStatus::SolverFailure;
            out.message = Some(m.clone());
        }
    }
}
