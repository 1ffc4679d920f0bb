//! A limb's move from its hold to another, the chassis and the other limbs still: lift off
//! along the old hold's normal and approach along the new one's (each turned halfway away
//! from the nearest obstacle's surface when it runs along it, beyond the lift-off's first
//! [`BREAK_AWAY`] and the approach's last [`descent`](LimbMoveSettings::descent), which run
//! straight along the normal; a move whose straight descent is blocked is tried with the
//! approach turned beyond its last [`BREAK_AWAY`]), in Cartesian steps (each an
//! inverse-kinematics solution warm from the last, the other contacts kept on their holds,
//! checked for reach and joint continuity), and between them a transfer: first the contact
//! point on the straight line between the lifted points, in the same Cartesian steps (the limb
//! keeps its branch); when that fails, in joint space (where a wrist may turn over, away from
//! the holds): straight when that is collision-free, else found by RRT-Connect. Every sample
//! is checked for collisions, the moving limb excused against the surfaces only near its
//! holds; the first sample that fails says why. Written here: a sampling planner for one limb
//! needs only the collision query climb has (no maintained Rust motion-planning crate takes a
//! URDF tree and parry shapes).

use crate::check::stance_collision_in;
use crate::collision::{CollisionData, CollisionModel, Environment};
use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::{HoldId, HoldSet};
use crate::math::Vec3;
use crate::model::{EndEffectorId, Model};
use crate::stance::{IkSettings, Stance};

/// How a limb move is laid out and sampled.
#[derive(Clone, Debug, PartialEq)]
pub struct LimbMoveSettings {
    /// Lift-off and approach distance from each hold (m; default 0.03).
    pub lift: f64,
    /// How much of the approach comes straight down the new hold's own normal (m; default
    /// 0.02, at most [`lift`](Self::lift)); above it the approach is turned away from the
    /// nearest obstacle as a lift-off is. It should cover most of the uncertainty of the
    /// hold's position along its normal: a hold that is up to this much higher than believed
    /// is still met from above, where a finger coming in at an angle passes beside it. Less
    /// than the lift by [`BREAK_AWAY`] or more on a wall: the line's top then stands off the
    /// wall. A move whose straight descent is blocked is tried with the approach turned
    /// beyond its last [`BREAK_AWAY`] instead.
    pub descent: f64,
    /// Most configurations the transfer's search may sample (default 4000).
    pub max_samples: usize,
    /// Seed of the search's random samples (the same seed, the same path).
    pub seed: u64,
    /// Largest distance between consecutive samples of the contact point (m; default 0.01),
    /// in the transfer too.
    pub step: f64,
    /// Largest change of any joint between consecutive samples (rad or m; default 0.3): a
    /// larger one is a jump to another inverse-kinematics branch, not a continuous motion.
    pub max_joint_step: f64,
    /// How far inside its position limits every joint of the move stays (rad or m; default
    /// 0; [`IkSettings::limit_margin`]); the planner's stances and shifts keep it too.
    pub limit_margin: f64,
}

impl Default for LimbMoveSettings {
    fn default() -> Self {
        LimbMoveSettings {
            lift: 0.03,
            descent: 0.02,
            max_samples: 4000,
            seed: 0,
            step: 0.01,
            max_joint_step: 0.3,
            limit_margin: 0.0,
        }
    }
}

/// A limb move found: the contact point's path and the joint coordinates at every sample
/// (the first the stance's, the last with the limb on its new hold).
#[derive(Clone, Debug, PartialEq)]
pub struct LimbMove {
    /// The moving end effector.
    pub end_effector: EndEffectorId,
    /// Its hold before and after.
    pub from: HoldId,
    /// The hold it moves to.
    pub to: HoldId,
    /// Where the contact point is at each sample (world, m).
    pub points: Vec<Vec3>,
    /// The joint coordinates at each sample.
    pub q: Vec<Vec<f64>>,
    /// Length of the contact point's path (m).
    pub length: f64,
}

/// A part of a limb move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Off the old hold along its normal.
    Lift,
    /// Between the lifted points, in joint space.
    Transfer,
    /// Onto the new hold along its normal (samples counted from the hold back).
    Approach,
}

impl Phase {
    /// `lift`, `transfer` or `approach`.
    pub fn as_str(self) -> &'static str {
        match self {
            Phase::Lift => "lift",
            Phase::Transfer => "transfer",
            Phase::Approach => "approach",
        }
    }
}

/// Why no move was found: the first sample of the path that fails.
#[derive(Clone, Debug, PartialEq)]
pub enum Blocked {
    /// The limb cannot reach the sample's point (continuously from the last one).
    Reach {
        /// Where in the move.
        phase: Phase,
        /// Sample index within the phase.
        sample: usize,
        /// The point (world, m).
        point: Vec3,
        /// Distance left (m).
        distance: f64,
    },
    /// Reaching it needs a jump of a joint (another inverse-kinematics branch).
    Jump {
        /// Where in the move.
        phase: Phase,
        /// Sample index within the phase.
        sample: usize,
        /// The joint.
        joint: String,
        /// Its change (rad or m).
        change: f64,
    },
    /// The robot collides there (with itself or the environment).
    Collision {
        /// Where in the move.
        phase: Phase,
        /// Sample index within the phase.
        sample: usize,
        /// The contact point there (world, m).
        point: Vec3,
        /// The deepest collision there, in words (`link with other, depth D m`); for a
        /// transfer that found no path, that of its start or end when one collides, else
        /// `no collision-free path found`.
        with: String,
    },
}

impl std::fmt::Display for Blocked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = |p: &Vec3| format!("[{:.4}, {:.4}, {:.4}]", p.x, p.y, p.z);
        match self {
            Blocked::Reach {
                phase,
                sample,
                point,
                distance,
            } => write!(
                f,
                "{} sample {sample} at {} is out of reach by {distance:.4} m",
                phase.as_str(),
                at(point)
            ),
            Blocked::Jump {
                phase,
                sample,
                joint,
                change,
            } => write!(
                f,
                "{} sample {sample} needs {joint} to jump by {change:.3}",
                phase.as_str()
            ),
            Blocked::Collision {
                phase,
                sample,
                point,
                with,
            } => write!(
                f,
                "{} sample {sample} at {} collides ({with})",
                phase.as_str(),
                at(point)
            ),
        }
    }
}

/// The move of `limb` (in contact in `stance`) from its hold to `to`, the base and the other
/// contacts fixed; collisions checked against `collision` when given. The transfer between
/// the lifted points is the contact point's straight line when every sample of it is
/// reached continuously and collision-free, else the straight joint-space segment when that
/// is collision-free, else a path found by RRT-Connect in the limb's own joints (seeded:
/// deterministic). `Ok(Err(blocked))` when no continuous, reachable, collision-free path of
/// this shape exists (the first candidate's block): a result, not an error.
///
/// # Errors
/// [`Error::InvalidInput`] for a limb not in contact in `stance`, `to` its own hold or a hold
/// another limb of the stance is on, or settings that are not positive and finite; errors of
/// the kinematics.
pub fn limb_move(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    limb: EndEffectorId,
    to: HoldId,
    settings: &LimbMoveSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<std::result::Result<LimbMove, Blocked>> {
    let first = limb_move_with(model, holds, stance, limb, to, settings, collision)?;
    match first {
        Err(blocked) if settings.descent > BREAK_AWAY => {
            // The straight descent blocked (the limb cannot reach so far up the normal, or
            // its top touches a wall): the approach turned away beyond its last 5 mm instead.
            let turned = LimbMoveSettings {
                descent: BREAK_AWAY,
                ..settings.clone()
            };
            Ok(
                limb_move_with(model, holds, stance, limb, to, &turned, collision)?
                    .map_err(|_| blocked),
            )
        }
        found => Ok(found),
    }
}

/// [`limb_move`] with the approach's straight descent exactly `settings.descent`.
fn limb_move_with(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    limb: EndEffectorId,
    to: HoldId,
    settings: &LimbMoveSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<std::result::Result<LimbMove, Blocked>> {
    let s = settings;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(positive(s.lift) && positive(s.step) && positive(s.max_joint_step)) {
        return Err(Error::invalid(
            "limb move settings",
            format!(
                "lift {}, step {}, max_joint_step {} (each must be finite and > 0)",
                s.lift, s.step, s.max_joint_step
            ),
        ));
    }
    if !(s.descent.is_finite() && s.descent >= 0.0) {
        return Err(Error::invalid(
            "limb move settings",
            format!("descent {} (must be finite and >= 0)", s.descent),
        ));
    }
    if !(s.limit_margin.is_finite() && (0.0..=1.0).contains(&s.limit_margin)) {
        return Err(Error::invalid(
            "limb move settings",
            format!("limit margin {} (must be in [0, 1])", s.limit_margin),
        ));
    }
    let name = model.end_effector_name(limb).to_string();
    let Some(from) = stance
        .contacts
        .iter()
        .find(|c| c.end_effector == limb)
        .map(|c| c.hold)
    else {
        return Err(Error::invalid(
            "limb move",
            format!("{name} is not in contact in stance '{}'", stance.name),
        ));
    };
    if let Some(c) = stance.contacts.iter().find(|c| c.hold == to) {
        return Err(Error::invalid(
            "limb move target",
            format!(
                "hold '{}' already holds {}",
                holds.get(to).id,
                model.end_effector_name(c.end_effector)
            ),
        ));
    }
    let mut mv = Mover {
        model,
        holds,
        stance,
        limb,
        to,
        settings,
        collision,
        scratch: holds.clone(),
        contacts: stance
            .contacts
            .iter()
            .map(|c| {
                let hold = if c.end_effector == limb { to } else { c.hold };
                (
                    model.end_effector_name(c.end_effector).to_string(),
                    holds.get(hold).id.clone(),
                )
            })
            .collect(),
        fk: Data::new(model),
        query: collision.map(|(cm, env)| CollisionData::new(cm, env)),
    };
    let (h0, h1) = (holds.get(from), holds.get(to));
    let (d0, d1) = (
        lift_direction(h0, &stance.base, collision.map(|c| c.1)),
        lift_direction(h1, &stance.base, collision.map(|c| c.1)),
    );
    let p0 = mv.point_at(&stance.q)?;
    // Lift-off: p0 → p0 + lift·n0 in Cartesian steps.
    let n_lift = mv.segments(s.lift);
    let mut q = vec![stance.q.clone()];
    for k in 1..=n_lift {
        let point = off_hold(
            p0,
            h0.normal,
            d0,
            BREAK_AWAY,
            s.lift * k as f64 / n_lift as f64,
        );
        let last = q[q.len() - 1].clone();
        match mv.reach(point, &last, Phase::Lift, k, true)? {
            Ok(next) => q.extend(next),
            Err(b) => return Ok(Err(b)),
        }
    }
    // (The lifted sample: the lift's last, after any steps its halvings added.)
    let n_lift = q.len() - 1;
    for (k, qk) in q.iter().enumerate().skip(1) {
        if let Some(b) = mv.collides(qk, Phase::Lift, k, false)? {
            return Ok(Err(b));
        }
    }
    // First choice: the contact point straight from the lifted point to the one above the
    // new hold and down onto it, every joint continuous (the limb keeps its branch: a wrist
    // that would turn over near a wall cannot).
    // The approach's distances from the new hold, increasing to the lift, its straight
    // descent's top among them (a sample at the corner: the swing stops there).
    let downs = mv.approach_distances();
    if let Some(rest) = mv.cartesian(&q[n_lift], (h1.position, h1.normal, d1), &downs)? {
        q.extend(rest);
    } else {
        // Else: approach solved backwards from the limb on its new hold (on whatever branch reaches
        // it): h1 + lift·n1 → h1. The limb on the new hold is solved warm from the stance, and
        // when that approach fails, from the lifted limb (another branch); the first failure
        // is the one reported.
        let mut approach = None;
        let mut blocked = None;
        for warm in [&stance.q, &q[n_lift]] {
            match mv.approach(warm, (h1.position, h1.normal, d1), &downs)? {
                Ok(a) => {
                    approach = Some(a);
                    break;
                }
                Err(b) => {
                    blocked.get_or_insert(b);
                }
            }
        }
        let Some(approach) = approach else {
            return Ok(Err(blocked.expect("an approach was tried")));
        };
        // The transfer, in the limb's own joints (those no other contact's limb moves).
        let (qa, qb) = (q[n_lift].clone(), approach[0].clone());
        let others: Vec<bool> = {
            let mut on = vec![false; model.nq()];
            for c in stance.contacts.iter().filter(|c| c.end_effector != limb) {
                let body = model.end_effectors()[c.end_effector.idx()].body;
                for (i, m) in model.chain_coordinates(body).into_iter().enumerate() {
                    on[i] |= m;
                }
            }
            on
        };
        let body = model.end_effectors()[limb.idx()].body;
        let coords: Vec<usize> = model
            .chain_coordinates(body)
            .into_iter()
            .enumerate()
            .filter(|&(i, m)| m && !others[i])
            .map(|(i, _)| i)
            .collect();
        let samples = match mv.transfer(&qa, &qb, &coords)? {
            Ok(samples) => samples,
            Err(b) => return Ok(Err(b)),
        };
        q.extend(samples);
        q.extend(approach);
    }
    let mut points = Vec::with_capacity(q.len());
    for qk in &q {
        points.push(mv.point_at(qk)?);
    }
    let length = crate::math::path_length(&points);
    Ok(Ok(LimbMove {
        end_effector: limb,
        from,
        to,
        points,
        q,
        length,
    }))
}

/// The direction a limb lifts off `hold` (and approaches it): its normal, turned halfway
/// toward the direction away from the nearest obstacle when the normal runs along that
/// obstacle's surface (a shelf on a wall: lifted straight up, the finger would graze the
/// wall). The obstacle is looked for from just off the hold, on the robot's side.
fn lift_direction(
    hold: &crate::holds::Hold,
    base: &crate::math::Iso3,
    env: Option<&Environment>,
) -> Vec3 {
    let n = hold.normal;
    let side = (base.translation.vector - hold.position)
        .try_normalize(1e-9)
        .unwrap_or(n);
    let probe = hold.position + n * 0.005 + side * 0.005;
    let Some(w) = env.and_then(|e| e.away_from_nearest(&probe)) else {
        return n;
    };
    if n.dot(&w) >= 0.7 {
        return n;
    }
    (n + w).try_normalize(1e-9).unwrap_or(n)
}

/// How far a limb comes off (or onto) its hold along the hold's own normal before it turns
/// to its lift direction (m): pulled straight off, the contact lets go without sliding;
/// set straight down, it lands without a tangential push.
pub const BREAK_AWAY: f64 = 0.005;

/// How many times a Cartesian step that would make a joint jump is halved before it is
/// reported as a jump ([`Blocked::Jump`]): 3, steps down to an eighth.
pub const HALVINGS: u32 = 3;

/// The point `s` along a lift-off from `p` (normal `n`, lift direction `d`): along `n` for
/// the first `along` ([`BREAK_AWAY`] off a hold, the descent onto one), then along `d`.
fn off_hold(p: Vec3, n: Vec3, d: Vec3, along: f64, s: f64) -> Vec3 {
    p + n * s.min(along) + d * (s - along).max(0.0)
}

/// What a limb move's samples are computed with.
struct Mover<'a> {
    model: &'a Model,
    holds: &'a HoldSet,
    stance: &'a Stance,
    limb: EndEffectorId,
    to: HoldId,
    settings: &'a LimbMoveSettings,
    collision: Option<(&'a CollisionModel, &'a Environment)>,
    /// The hold set with the target hold moved to where the limb is sent.
    scratch: HoldSet,
    /// The stance's contacts with the limb on the target, by name.
    contacts: Vec<(String, String)>,
    fk: Data,
    /// The collision query's buffers, reused for every sample (with `fk`'s kinematics).
    query: Option<CollisionData>,
}

impl Mover<'_> {
    fn segments(&self, len: f64) -> usize {
        ((len / self.settings.step).ceil() as usize).max(1)
    }

    /// The distances from the new hold of the approach's samples, increasing to the lift: at
    /// most a step apart, the straight descent's top one of them.
    fn approach_distances(&self) -> Vec<f64> {
        let (lift, descent) = (
            self.settings.lift,
            self.settings.descent.min(self.settings.lift),
        );
        let mut out = Vec::new();
        if descent > 0.0 {
            let n = self.segments(descent);
            out.extend((1..=n).map(|k| descent * k as f64 / n as f64));
        }
        if lift - descent > 1e-12 {
            let n = self.segments(lift - descent);
            out.extend((1..=n).map(|k| descent + (lift - descent) * k as f64 / n as f64));
        }
        out
    }

    fn point_at(&mut self, q: &[f64]) -> Result<Vec3> {
        // (Samples differ in the moving limb's joints: only it is placed again.)
        crate::kinematics::forward_kinematics_changed(
            self.model,
            &mut self.fk,
            &self.stance.base,
            q,
        )?;
        crate::kinematics::contact_positions(self.model, &mut self.fk);
        Ok(self.fk.contact_positions[self.limb.idx()])
    }

    /// The limb at `point` (the others on their holds), warm from `warm`: the samples to it,
    /// the last at `point`. With `stepped`, a joint change beyond the continuity bound is a
    /// jump. A step that would jump is tried again through evenly spaced points from where
    /// `warm` puts the contact point, each solved warm from the last (up to [`HALVINGS`]
    /// halvings: an inverse kinematics solved across the whole step can land on another
    /// branch, or a joint near a singularity move fast, where the limb led along it in
    /// smaller steps stays on its branch), and those points are the samples; it is a jump
    /// when one of the smallest steps still is.
    fn reach(
        &mut self,
        point: Vec3,
        warm: &[f64],
        phase: Phase,
        sample: usize,
        stepped: bool,
    ) -> Result<std::result::Result<Vec<Vec<f64>>, Blocked>> {
        let q = match self.solve_at(point, warm, phase, sample)? {
            Ok(q) => q,
            Err(b) => return Ok(Err(b)),
        };
        if !stepped {
            return Ok(Ok(vec![q]));
        }
        let Some((i, change)) = self.jump(&q, warm) else {
            return Ok(Ok(vec![q]));
        };
        let from = self.point_at(warm)?;
        for halving in 1..=HALVINGS {
            let n = 1usize << halving;
            let mut steps: Vec<Vec<f64>> = Vec::with_capacity(n);
            for k in 1..=n {
                let p = from + (point - from) * (k as f64 / n as f64);
                let at = steps.last().map_or(warm, |q| q.as_slice());
                match self.solve_at(p, at, phase, sample)? {
                    Ok(next) if self.jump(&next, at).is_none() => steps.push(next),
                    _ => break,
                }
            }
            if steps.len() == n {
                return Ok(Ok(steps));
            }
        }
        Ok(Err(Blocked::Jump {
            phase,
            sample,
            joint: self.model.coordinate_name(i).to_string(),
            change,
        }))
    }

    /// The largest joint change from `warm` to `q` (its coordinate and size) when it is
    /// beyond the continuity bound.
    fn jump(&self, q: &[f64], warm: &[f64]) -> Option<(usize, f64)> {
        q.iter()
            .zip(warm)
            .map(|(a, b)| a - b)
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .filter(|(_, change)| change.abs() > self.settings.max_joint_step)
    }

    /// The limb's inverse kinematics at `point` (the others on their holds), warm from `warm`.
    fn solve_at(
        &mut self,
        point: Vec3,
        warm: &[f64],
        phase: Phase,
        sample: usize,
    ) -> Result<std::result::Result<Vec<f64>, Blocked>> {
        self.scratch.hold_mut(self.to).position = point;
        let built = Stance::builder(self.model, &self.scratch)
            .name(format!(
                "{} {} sample {sample}",
                self.model.end_effector_name(self.limb),
                phase.as_str()
            ))
            .contacts(self.contacts.iter().cloned())
            .base(self.stance.base)
            .warm_start(warm)
            .ik(IkSettings {
                limit_margin: self.settings.limit_margin,
                ..IkSettings::default()
            })
            .build();
        match built {
            Ok(st) => Ok(Ok(st.q)),
            Err(Error::Unreachable { distance, .. }) => Ok(Err(Blocked::Reach {
                phase,
                sample,
                point,
                distance,
            })),
            Err(e) => Err(e),
        }
    }

    /// The approach onto the new hold (`hold`: position, normal, lift direction), from its
    /// top down, solved backwards from the limb on the hold (warm from `warm`) up its
    /// distances `downs`, each sample warm from the one below and collision-free.
    fn approach(
        &mut self,
        warm: &[f64],
        hold: (Vec3, Vec3, Vec3),
        downs: &[f64],
    ) -> Result<std::result::Result<Vec<Vec<f64>>, Blocked>> {
        let (h, n1, d1) = hold;
        let mut approach = match self.reach(h, warm, Phase::Approach, 0, false)? {
            Ok(q) => q,
            Err(b) => return Ok(Err(b)),
        };
        for (k, &along) in downs.iter().enumerate().map(|(i, d)| (i + 1, d)) {
            let point = off_hold(h, n1, d1, self.settings.descent, along);
            let below = approach[approach.len() - 1].clone();
            match self.reach(point, &below, Phase::Approach, k, true)? {
                Ok(next) => approach.extend(next),
                Err(b) => return Ok(Err(b)),
            }
        }
        approach.reverse();
        for (k, qk) in approach.iter().rev().enumerate() {
            if let Some(b) = self.collides(qk, Phase::Approach, k, false)? {
                return Ok(Err(b));
            }
        }
        Ok(Ok(approach))
    }

    /// Whether the robot at `q` collides; off the holds (`free`) the limb is not excused
    /// against any surface, near them it is, as a stance's end effectors are on theirs.
    fn collides(
        &mut self,
        q: &[f64],
        phase: Phase,
        sample: usize,
        free: bool,
    ) -> Result<Option<Blocked>> {
        let Some((cm, env)) = self.collision else {
            return Ok(None);
        };
        let point = self.point_at(q)?;
        let near_new = phase == Phase::Approach && sample == 0;
        self.scratch.hold_mut(self.to).position = if near_new {
            self.holds.get(self.to).position
        } else {
            point
        };
        let at = Stance {
            name: String::new(),
            base: self.stance.base,
            q: q.to_vec(),
            contacts: self
                .stance
                .contacts
                .iter()
                .filter(|c| !(free && c.end_effector == self.limb))
                .map(|c| crate::contact::Contact {
                    end_effector: c.end_effector,
                    hold: if c.end_effector == self.limb {
                        self.to
                    } else {
                        c.hold
                    },
                })
                .collect(),
            residuals: Vec::new(),
            solved: Vec::new(),
        };
        // (`point_at` left `q`'s forward kinematics in `fk`.)
        let Some(query) = self.query.as_mut() else {
            return Ok(None);
        };
        Ok(
            stance_collision_in(self.model, &self.scratch, &at, (cm, env), &self.fk, query)?.map(
                |with| Blocked::Collision {
                    phase,
                    sample,
                    point,
                    with,
                },
            ),
        )
    }

    /// The samples from `q0` (the lifted limb) with the contact point on the straight line to
    /// the lifted point above the target hold (`hold`: position, normal, lift direction) and
    /// then down onto it as a lift-off in reverse, every sample reached warm from the last
    /// without a jump and collision-free (the limb excused near the hold on the way down);
    /// `None` when one is not.
    fn cartesian(
        &mut self,
        q0: &[f64],
        hold: (Vec3, Vec3, Vec3),
        downs: &[f64],
    ) -> Result<Option<Vec<Vec<f64>>>> {
        let (h, n1, d1) = hold;
        let (lift, descent) = (self.settings.lift, self.settings.descent);
        let start = self.point_at(q0)?;
        let above = off_hold(h, n1, d1, descent, lift);
        let n = self.segments((above - start).norm());
        let n_down = downs.len();
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(n + n_down);
        let total = n + n_down;
        for k in 1..=total {
            let point = if k <= n {
                start + (above - start) * (k as f64 / n as f64)
            } else {
                // From the lift down: the distances in reverse, the last the hold itself.
                let i = k - n;
                let along = if i < n_down {
                    downs[n_down - 1 - i]
                } else {
                    0.0
                };
                off_hold(h, n1, d1, descent, along)
            };
            let warm = out.last().map_or(q0.to_vec(), |q| q.clone());
            let (phase, sample) = if k <= n {
                (Phase::Transfer, k)
            } else {
                (Phase::Approach, total - k)
            };
            let Ok(qs) = self.reach(point, &warm, phase, sample, true)? else {
                return Ok(None);
            };
            for q in qs {
                if self
                    .collides(&q, phase, sample, phase == Phase::Transfer)?
                    .is_some()
                {
                    return Ok(None);
                }
                out.push(q);
            }
        }
        Ok(Some(out))
    }

    /// Whether the straight joint-space segment `a → b` is collision-free, checked every
    /// 0.05 rad (or m) of its largest joint change.
    fn segment_free(&mut self, a: &[f64], b: &[f64]) -> Result<bool> {
        let span = crate::math::max_abs_difference(a, b);
        let n = ((span / 0.05).ceil() as usize).max(1);
        for k in 1..=n {
            let u = k as f64 / n as f64;
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + (y - x) * u).collect();
            if self.collides(&q, Phase::Transfer, k, true)?.is_some() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The transfer's samples from `qa` to `qb` (both excluded), moving only `coords`: the
    /// straight joint-space segment when it is collision-free, else a path found by
    /// RRT-Connect (Kuffner and LaValle 2000) within the joint limits, shortcut, then
    /// resampled finely enough for the joints' and the contact point's steps. Blocked when
    /// the search runs out of samples (reported at the lifted point it started from).
    fn transfer(
        &mut self,
        qa: &[f64],
        qb: &[f64],
        coords: &[usize],
    ) -> Result<std::result::Result<Vec<Vec<f64>>, Blocked>> {
        let mut path = vec![qa.to_vec(), qb.to_vec()];
        if self.collision.is_some() && !self.segment_free(qa, qb)? {
            match self.connect(qa, qb, coords)? {
                Some(p) => path = p,
                None => {
                    // Its start or end colliding says more than a search that ran out.
                    for q in [qa, qb] {
                        if let Some(b) = self.collides(q, Phase::Transfer, 0, true)? {
                            return Ok(Err(b));
                        }
                    }
                    return Ok(Err(Blocked::Collision {
                        phase: Phase::Transfer,
                        sample: 0,
                        point: self.point_at(qa)?,
                        with: format!(
                            "no collision-free path found in {} samples",
                            self.settings.max_samples
                        ),
                    }));
                }
            }
        }
        // Resampled: every step within both bounds.
        let mut out = Vec::new();
        for w in path.windows(2) {
            let (q0, q1) = (&w[0], &w[1]);
            let lerp =
                |u: f64| -> Vec<f64> { q0.iter().zip(q1).map(|(a, b)| a + (b - a) * u).collect() };
            let span = crate::math::max_abs_difference(q0, q1);
            let (pa, pb) = (self.point_at(q0)?, self.point_at(q1)?);
            let mut n = self
                .segments((pb - pa).norm())
                .max((span / self.settings.max_joint_step).ceil() as usize);
            // Refine until no contact-point step exceeds `step` (the point's path may bow).
            loop {
                let mut longest: f64 = 0.0;
                let mut last = pa;
                for k in 1..=n {
                    let p = self.point_at(&lerp(k as f64 / n as f64))?;
                    longest = longest.max((p - last).norm());
                    last = p;
                }
                if longest <= self.settings.step || n > 10_000 {
                    break;
                }
                n = (n as f64 * (longest / self.settings.step)).ceil() as usize + 1;
            }
            out.extend((1..=n).map(|k| lerp(k as f64 / n as f64)));
        }
        // The last is qb: where the approach starts.
        out.pop();
        Ok(Ok(out))
    }

    /// RRT-Connect between `qa` and `qb` in `coords` (the rest of the configuration as in
    /// `qa`), steps of at most 0.2 rad (or m) per joint, then shortcut; `None` when
    /// `max_samples` run out.
    fn connect(
        &mut self,
        qa: &[f64],
        qb: &[f64],
        coords: &[usize],
    ) -> Result<Option<Vec<Vec<f64>>>> {
        const STEP: f64 = 0.2;
        let limits: Vec<(f64, f64)> = coords
            .iter()
            .map(|&i| {
                let (lo, hi) = self.model.coordinate_limits(i, self.settings.limit_margin);
                (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI))
            })
            .collect();
        let dist = |a: &[f64], b: &[f64]| {
            coords
                .iter()
                .map(|&i| (a[i] - b[i]).abs())
                .fold(0.0, f64::max)
        };
        // Trees of (configuration, parent).
        let mut trees: [Vec<(Vec<f64>, usize)>; 2] = [
            vec![(qa.to_vec(), usize::MAX)],
            vec![(qb.to_vec(), usize::MAX)],
        ];
        let seed = self.settings.seed;
        for it in 0..self.settings.max_samples {
            let mut target = qa.to_vec();
            for (k, &i) in coords.iter().enumerate() {
                let u = crate::math::counter_uniform(seed, it as u64, k as u64);
                target[i] = limits[k].0 + (limits[k].1 - limits[k].0) * u;
            }
            let (a, b) = if it % 2 == 0 { (0, 1) } else { (1, 0) };
            // Extend tree a one step toward the sample.
            let Some(new) = self.extend(&mut trees[a], &target, &dist, STEP)? else {
                continue;
            };
            // Connect tree b toward it, step after step.
            let goal = trees[a][new].0.clone();
            loop {
                match self.extend(&mut trees[b], &goal, &dist, STEP)? {
                    Some(reached) if dist(&trees[b][reached].0, &goal) < 1e-12 => {
                        let walk = |t: &Vec<(Vec<f64>, usize)>, mut k: usize| {
                            let mut v = Vec::new();
                            while k != usize::MAX {
                                v.push(t[k].0.clone());
                                k = t[k].1;
                            }
                            v
                        };
                        let (mut from_a, from_b) = (walk(&trees[a], new), walk(&trees[b], reached));
                        from_a.reverse();
                        // from_a ends at the meeting point, from_b starts there.
                        let mut path: Vec<Vec<f64>> = from_a
                            .into_iter()
                            .chain(from_b.into_iter().skip(1))
                            .collect();
                        if a == 1 {
                            path.reverse();
                        }
                        return Ok(Some(self.shortcut(path, seed)?));
                    }
                    Some(_) => continue,
                    None => break,
                }
            }
        }
        Ok(None)
    }

    /// One RRT step from the tree's nearest node toward `target` (at most `step`): the new
    /// node's index, or `None` when the step collides.
    fn extend(
        &mut self,
        tree: &mut Vec<(Vec<f64>, usize)>,
        target: &[f64],
        dist: &dyn Fn(&[f64], &[f64]) -> f64,
        step: f64,
    ) -> Result<Option<usize>> {
        let (near, d) = tree
            .iter()
            .enumerate()
            .map(|(k, (q, _))| (k, dist(q, target)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("trees are never empty");
        let from = tree[near].0.clone();
        let u = if d > step { step / d } else { 1.0 };
        let q: Vec<f64> = from
            .iter()
            .zip(target)
            .map(|(a, b)| a + (b - a) * u)
            .collect();
        if !self.segment_free(&from, &q)? {
            return Ok(None);
        }
        tree.push((q, near));
        Ok(Some(tree.len() - 1))
    }

    /// Shortcuts: 64 random pairs of a path's configurations joined directly when the
    /// segment between them is collision-free.
    fn shortcut(&mut self, mut path: Vec<Vec<f64>>, seed: u64) -> Result<Vec<Vec<f64>>> {
        for t in 0..64u64 {
            if path.len() < 3 {
                break;
            }
            let n = path.len();
            let pick = |k: u64| {
                ((crate::math::counter_uniform(seed ^ 0x5eed, t, k) * n as f64) as usize).min(n - 1)
            };
            let (i, j) = (pick(0).min(pick(1)), pick(0).max(pick(1)));
            if j > i + 1 && self.segment_free(&path[i], &path[j])? {
                path.drain(i + 1..j);
            }
        }
        Ok(path)
    }
}
