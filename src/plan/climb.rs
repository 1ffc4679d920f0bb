//! The stance-graph planner of a climb: from a start stance to a goal (holds to hold, or a
//! height for the chassis or a limb), one limb moved at a time.
//!
//! A **node** assigns every contact limb to a hold (the start's limbs; a limb off its hold is
//! the intermediate node of a step). A **step** is the pair of edges lift and place, with the
//! chassis shift before them: the chassis moves (on every limb) to a pose where the
//! supporting limbs hold the robot alone, the limb lifts, moves to its new hold, and is
//! placed. A node is valid when its stance holds **with margin**: inverse kinematics reaches
//! every hold, the force program's min-max torque ratio with every friction coefficient
//! scaled by `friction_scale` is at most `1 − torque_margin`, and nothing collides. A step
//! is valid when (1) the stances before (all limbs, at the step's chassis pose), during
//! (the supporting limbs) and after it (the limb on its new hold) are, (2) the shift from the
//! last pose is, sampled every `shift_step` (inverse kinematics continuous from sample to
//! sample), and (3) [`limb_move`] finds the limb's path, on which the supporting stance stays
//! valid at every sample.
//!
//! The chassis pose of a step keeps the start's orientation; its position is searched:
//! shifts toward the centroid of the holds after the step and of the supporting holds, the
//! best refined by Nelder–Mead on the worst of the three ratios (a stance no forces hold
//! graded by how far its centre of mass is outside its support region); when the limb's path
//! fails there, poses 3 cm away are tried. The search is weighted A* (cost: steps; heuristic,
//! for the chassis's height: what every limb must still rise, relative to the chassis as at
//! the start, over a limb's length; for a limb's height or holds, what every limb must still
//! go along the goal's direction to be where it was relative to the chassis, plus the goal's
//! own distance, over a limb's length; times `weight`; ties to the larger margin) with lazy
//! edges: a step's cheap part (the three stances) is checked when it is generated, its
//! costly part (shift and limb path) when it is taken from the queue. A candidate step brings
//! the goal nearer or, for a goal other than the chassis's height, moves a limb along the
//! goal's direction that still has some of it to go. Candidate steps keep the posture near
//! the start's (each hold, relative to the chassis, within `posture_tolerance` of where it
//! was along −gravity; in the second search, off the start's plane, across the wall too, and
//! along −gravity relative to the holds' centroid as an alternative): a robot stretched
//! between a limb left behind and the others runs out of moves. A limb that started well to
//! one side of its holds' centroid, across the wall, keeps its new holds on that side. Written here: no planning crate searches stance
//! graphs over a force program.

use std::collections::{BinaryHeap, HashMap, HashSet};
use std::time::Instant;

use super::{limb_move, LimbMove, LimbMoveSettings};
use crate::check::stance_collides;
use crate::collision::{CollisionModel, Environment};
use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::holds::{HoldId, HoldSet};
use crate::math::{Iso3, Vec3};
use crate::model::{EndEffectorId, Model};
use crate::stance::{IkSettings, Stance};
use crate::statics::{ForceProgram, ProgramSettings, Variant};

/// What a climb is to reach.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// Every listed hold held, by the given end effector or by any.
    Holds(Vec<(Option<EndEffectorId>, HoldId)>),
    /// The chassis (`end_effector: None`) or an end effector's hold at least `height` high
    /// (m, along −gravity; world z when there is no gravity).
    Height {
        /// Whose height: the chassis origin's, or this end effector's hold's.
        end_effector: Option<EndEffectorId>,
        /// The height to reach (m).
        height: f64,
    },
}

impl Goal {
    /// Parses `height=H` (the chassis), `height=H@LINK` (an end effector's hold),
    /// `holds=HOLD,LINK:HOLD,…` (held by any limb, or by the given one) or `stance=NAME` (the
    /// contacts of a stance of the hold set).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for another form, a height that is not finite, unknown end
    /// effectors, holds or stances (named).
    pub fn parse(model: &Model, holds: &HoldSet, text: &str) -> Result<Goal> {
        let bad = |why: String| Error::invalid("--goal", why);
        let (key, value) = text.split_once('=').ok_or_else(|| {
            bad(format!(
                "'{text}': expected height=H, height=H@LINK, holds=HOLD,LINK:HOLD,… or stance=NAME"
            ))
        })?;
        match key.trim() {
            "height" => {
                let (h, who) = match value.split_once('@') {
                    Some((h, l)) => (h, Some(model.end_effector(l.trim())?)),
                    None => (value, None),
                };
                let height: f64 = h
                    .trim()
                    .parse()
                    .map_err(|_| bad(format!("height '{h}' is not a number")))?;
                if !height.is_finite() || height.abs() > crate::math::MAX_LENGTH {
                    return Err(bad(format!("height {height} is not a finite length")));
                }
                Ok(Goal::Height {
                    end_effector: who,
                    height,
                })
            }
            "holds" => {
                let mut out = Vec::new();
                for item in value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    out.push(match item.split_once(':') {
                        Some((l, h)) => {
                            (Some(model.end_effector(l.trim())?), holds.hold(h.trim())?)
                        }
                        None => (None, holds.hold(item)?),
                    });
                }
                if out.is_empty() {
                    return Err(bad(format!("'{text}' names no hold")));
                }
                // A hold or a limb named twice asks the impossible.
                for (k, (e, h)) in out.iter().enumerate() {
                    if out[..k].iter().any(|(_, o)| o == h) {
                        return Err(bad(format!(
                            "'{text}' names hold '{}' twice",
                            holds.get(*h).id
                        )));
                    }
                    if let Some(e) = e.filter(|e| out[..k].iter().any(|(o, _)| *o == Some(*e))) {
                        return Err(bad(format!(
                            "'{text}' puts {} on two holds",
                            model.end_effector_name(e)
                        )));
                    }
                }
                Ok(Goal::Holds(out))
            }
            "stance" => {
                let spec = holds.stance(value.trim())?;
                let mut out = Vec::new();
                for (l, h) in &spec.contacts {
                    out.push((Some(model.end_effector(l)?), holds.hold(h)?));
                }
                Ok(Goal::Holds(out))
            }
            other => Err(bad(format!(
                "unknown goal '{other}' (height, holds or stance)"
            ))),
        }
    }

    /// The goal in words (as `--goal` takes it).
    pub fn describe(&self, model: &Model, holds: &HoldSet) -> String {
        match self {
            Goal::Height {
                end_effector: None,
                height,
            } => format!("height={height}"),
            Goal::Height {
                end_effector: Some(e),
                height,
            } => format!("height={height}@{}", model.end_effector_name(*e)),
            Goal::Holds(list) => format!(
                "holds={}",
                list.iter()
                    .map(|(e, h)| match e {
                        Some(e) => format!("{}:{}", model.end_effector_name(*e), holds.get(*h).id),
                        None => holds.get(*h).id.clone(),
                    })
                    .collect::<Vec<_>>()
                    .join(",")
            ),
        }
    }

    /// How far the node of `contacts` at `base` is from the goal (m; 0 when reached).
    fn remaining(&self, holds: &HoldSet, up: &Vec3, contacts: &[Contact], base: &Iso3) -> f64 {
        match self {
            Goal::Height {
                end_effector: None,
                height,
            } => (height - up.dot(&base.translation.vector)).max(0.0),
            Goal::Height {
                end_effector: Some(e),
                height,
            } => contacts
                .iter()
                .find(|c| c.end_effector == *e)
                .map_or(f64::INFINITY, |c| {
                    (height - up.dot(&holds.get(c.hold).position)).max(0.0)
                }),
            Goal::Holds(list) => list
                .iter()
                .map(|(e, h)| {
                    let target = holds.get(*h).position;
                    contacts
                        .iter()
                        .filter(|c| e.is_none_or(|e| c.end_effector == e))
                        .map(|c| {
                            if c.hold == *h {
                                0.0
                            } else {
                                (holds.get(c.hold).position - target).norm()
                            }
                        })
                        .fold(f64::INFINITY, f64::min)
                })
                .sum(),
        }
    }
}

/// How a climb is planned.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSettings {
    /// The force programs' settings (torque limit, cones).
    pub program: ProgramSettings,
    /// A valid stance's min-max torque ratio is at most `1 − torque_margin` (default 0.2: CFC
    /// needs the headroom for its chassis PD and tracking errors when a limb lets go).
    pub torque_margin: f64,
    /// … with every friction coefficient times this (default 0.8, CFC's friction margin).
    pub friction_scale: f64,
    /// … and its centre of mass at least this far (m) inside the stance's friction-only
    /// support region (every force in its cone, friction scaled; [`crate::region`]), before,
    /// during (at every sample of the limb's path) and after a step (default 0.01; 0: not
    /// checked). A stance near the region's edge has a contact with almost no load, which the
    /// jolt of a limb letting go unloads.
    pub support_margin: f64,
    /// … and every contact limb at least this far from a kinematic singularity: the smallest
    /// singular value of its contact point's Jacobian over its own joints (in the plane of a
    /// planar base) at least this times the limb's length ([`limb_length`]; default 0: not
    /// checked). A limb near full stretch carries a force along its length for almost no
    /// torque, so the force program loads it there, while the simulator (or the robot) gives
    /// that force only as exactly as its joints' small torques and the chain's dynamics allow:
    /// the chassis then oscillates or drifts millimetres off its pose.
    pub singularity_margin: f64,
    /// When the search with the chassis in the start's plane (parallel to the plane of its
    /// holds, through its base origin) finds no plan, a second search, with budgets of its
    /// own, places each step's chassis up to this far (m) off that plane where no position
    /// in it holds the step with margin, and raises a step just short of a `height=H` goal
    /// to it (default 0.05; 0: no second search). Each step tries the plane first, and the
    /// posture is kept across the wall too, along −gravity relative to the chassis or to the
    /// holds' centroid ([`PlanSettings::posture_tolerance`]). Nearer
    /// the wall the moment of gravity about the holds is smaller and a three-limb stance
    /// needs less torque (a Lemur stance 6 cm off a wall at a min-max ratio above 1 holds at
    /// 0.8 4 cm off it); farther off it, a limb short of a hold has room.
    pub off_plane: f64,
    /// Check collisions (default: true, when the robot has shapes).
    pub collision: bool,
    /// The limb moves' settings.
    pub limb_move: LimbMoveSettings,
    /// Largest distance between samples of a chassis shift (m; default 0.01).
    pub shift_step: f64,
    /// Largest distance a limb moves in a step (m; default: the limb's length).
    pub max_move: Option<f64>,
    /// How far a limb's hold may be from where it was at the start relative to the chassis,
    /// along −gravity, after a step (m; default: 0.3 of the limb's length); in the second
    /// search ([`PlanSettings::off_plane`]) also across the wall (in its plane, normal to
    /// −gravity), and along −gravity either relative to the chassis or relative to the holds'
    /// centroid (the start's hold from the start's holds' centroid).
    pub posture_tolerance: Option<f64>,
    /// Candidate steps generated per node (those toward the goal, the shortest moves first;
    /// default 4); doubled for a new search when one tries every step from the nodes it
    /// reached without a plan (iterative broadening, [`SearchStats::passes`]).
    pub branching: usize,
    /// Weight of the A* heuristic (default 8: nearly greedy; 1 is plain A*, which on a wall of
    /// 40 holds expands hundreds of nodes where 8 expands about 50).
    pub weight: f64,
    /// Nodes expanded at most (default 500).
    pub max_nodes: usize,
    /// Seconds of search at most (default 180).
    pub max_time: f64,
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            program: ProgramSettings::default(),
            torque_margin: 0.2,
            friction_scale: 0.8,
            support_margin: 0.01,
            singularity_margin: 0.0,
            off_plane: 0.05,
            collision: true,
            limb_move: LimbMoveSettings::default(),
            shift_step: 0.01,
            max_move: None,
            posture_tolerance: None,
            branching: 4,
            weight: 8.0,
            max_nodes: 500,
            max_time: 180.0,
        }
    }
}

/// A sample of a chassis shift: the chassis pose and every joint coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct ShiftSample {
    /// `world_from_base`.
    pub base: Iso3,
    /// Joint coordinates (the contacts on their holds).
    pub q: Vec<f64>,
}

/// One step of a climb.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanStep {
    /// The contacts before the step (the moving limb on its old hold).
    pub contacts: Vec<Contact>,
    /// The chassis shift to the step's pose, every limb on its hold (the first sample the
    /// last step's end, the last at [`base`](Self::base)).
    pub shift: Vec<ShiftSample>,
    /// The chassis pose during the step.
    pub base: Iso3,
    /// The limb's move (its samples at [`base`](Self::base)).
    pub limb_move: LimbMove,
    /// Min-max torque ratios (friction scaled) before, during (the supporting limbs, the
    /// worst sample of the move) and after the step.
    pub ratios: [f64; 3],
    /// Support margins (m) before, during (the smallest along the limb's path) and after
    /// the step ([`PlanSettings::support_margin`]; `None` when not checked).
    pub margins: Option<[f64; 3]>,
}

impl PlanStep {
    /// The contacts after the step.
    pub fn contacts_after(&self) -> Vec<Contact> {
        moved(
            &self.contacts,
            self.limb_move.end_effector,
            self.limb_move.to,
        )
    }

    /// The supporting contacts (all but the moving limb's).
    pub fn supporting(&self) -> Vec<Contact> {
        without(&self.contacts, self.limb_move.end_effector)
    }
}

/// What a search did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// Nodes expanded.
    pub nodes_expanded: usize,
    /// Candidate steps generated (each: a chassis pose searched).
    pub candidates: usize,
    /// Stances checked (inverse kinematics and a force program).
    pub checks: usize,
    /// Limb moves planned.
    pub limb_moves: usize,
    /// Support margins computed (a support region each).
    pub margins: usize,
    /// Searches run: 1, or more when a search tried every step from the nodes it reached
    /// and the next, with twice the branching, started over (iterative broadening).
    pub passes: usize,
    /// Whether the chassis was searched off the start's plane: the search in it found no
    /// plan and a second one, with budgets of its own, ran ([`PlanSettings::off_plane`]).
    pub off_plane: bool,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// A climb's plan.
#[derive(Clone, Debug, PartialEq)]
pub struct ClimbPlan {
    /// The start stance.
    pub start: Stance,
    /// The steps, in order.
    pub steps: Vec<PlanStep>,
    /// The goal.
    pub goal: Goal,
    /// What the search did.
    pub stats: SearchStats,
}

/// Why no plan was found.
#[derive(Clone, Debug, PartialEq)]
pub struct NoPlan {
    /// The node reached with the fewest steps estimated to go (its stance).
    pub furthest: Stance,
    /// Steps to it.
    pub furthest_steps: usize,
    /// Its distance from the goal (m).
    pub remaining: f64,
    /// Why the search stopped (budget, or every step tried).
    pub stopped: String,
    /// What blocked the steps tried from the furthest node, a line per candidate.
    pub blocked: Vec<String>,
    /// What the search did.
    pub stats: SearchStats,
}

/// A step generated and checked in its cheap part.
#[derive(Clone, Debug)]
struct Pending {
    limb: EndEffectorId,
    to: HoldId,
    base: Iso3,
    q_before: Vec<f64>,
    ratios: [f64; 3],
    margins: [f64; 3],
}

#[derive(Clone, Debug)]
struct Node {
    contacts: Vec<Contact>,
    base: Iso3,
    q: Vec<f64>,
    steps: usize,
    parent: Option<usize>,
    pending: Option<Pending>,
    step: Option<PlanStep>,
    remaining: f64,
    /// What blocked the steps tried from here.
    blocked: Vec<String>,
    /// Whether its steps were tried.
    expanded: bool,
}

/// Queue entry: smaller priority first, then the larger margin.
#[derive(PartialEq)]
struct Entry(f64, f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0)
            .then(o.1.total_cmp(&self.1))
            .then(o.2.cmp(&self.2))
    }
}

/// Plans a climb of `model` on `holds` from `start` to `goal`: `Ok(Ok(plan))`, or
/// `Ok(Err(why))` when the search found none within its budget (a result, not an error).
///
/// # Errors
/// [`Error::InvalidInput`] for settings out of range, a start stance without contacts or
/// one that does not hold with margin (named), a goal naming end effectors the start does
/// not have in contact; errors of the kinematics and the force program.
pub fn plan_climb(
    model: &Model,
    holds: &HoldSet,
    start: &Stance,
    goal: &Goal,
    settings: &PlanSettings,
    collision: Option<(&CollisionModel, &Environment)>,
) -> Result<std::result::Result<ClimbPlan, NoPlan>> {
    let s = settings;
    let unit = |v: f64| v.is_finite() && (0.0..1.0).contains(&v);
    if !(unit(s.torque_margin)
        && s.friction_scale.is_finite()
        && s.friction_scale > 0.0
        && s.friction_scale <= 1.0
        && s.shift_step.is_finite()
        && s.shift_step > 0.0
        && s.weight.is_finite()
        && s.weight >= 1.0
        && s.max_time.is_finite()
        && s.max_time > 0.0
        && s.branching > 0
        && s.max_move.is_none_or(|m| m.is_finite() && m > 0.0)
        && s.support_margin.is_finite()
        && (0.0..=1.0).contains(&s.support_margin)
        && (0.0..=1.0).contains(&s.singularity_margin)
        && (0.0..=1.0).contains(&s.off_plane)
        && (0.0..=1.0).contains(&s.limb_move.limit_margin))
    {
        return Err(Error::invalid(
            "plan settings",
            format!(
                "torque margin {} (in [0, 1)), friction scale {} (in (0, 1]), support margin {} \
                 m (in [0, 1]), singularity margin {} (in [0, 1]), off-plane {} m (in [0, 1]), \
                 limit margin {} (in [0, 1]), shift step {}, weight {} (≥ 1), time {} s, \
                 branching {}, max move {:?}",
                s.torque_margin,
                s.friction_scale,
                s.support_margin,
                s.singularity_margin,
                s.off_plane,
                s.limb_move.limit_margin,
                s.shift_step,
                s.weight,
                s.max_time,
                s.branching,
                s.max_move
            ),
        ));
    }
    s.program.validate()?;
    if start.contacts.is_empty() {
        return Err(Error::invalid(
            "plan start",
            format!("stance '{}' has no contacts", start.name),
        ));
    }
    let goal_limbs: Vec<EndEffectorId> = match goal {
        Goal::Holds(list) => list.iter().filter_map(|(e, _)| *e).collect(),
        Goal::Height { end_effector, .. } => end_effector.iter().copied().collect(),
    };
    if let Some(e) = goal_limbs
        .iter()
        .find(|e| !start.contacts.iter().any(|c| c.end_effector == **e))
    {
        return Err(Error::invalid(
            "--goal",
            format!(
                "{} is not a contact limb of stance '{}'",
                model.end_effector_name(*e),
                start.name
            ),
        ));
    }
    if let Goal::Holds(list) = goal {
        if list.len() > start.contacts.len() {
            return Err(Error::invalid(
                "--goal",
                format!(
                    "{} holds to hold with the {} contact limbs of stance '{}'",
                    list.len(),
                    start.contacts.len(),
                    start.name
                ),
            ));
        }
    }
    let clock = Instant::now();
    let up = {
        let g = -holds.gravity;
        if g.norm() > 0.0 {
            g.normalize()
        } else {
            Vec3::z()
        }
    };
    let basis = search_basis(holds, &start.contacts);
    let mut p = Planner {
        model,
        holds,
        settings,
        collision: if settings.collision { collision } else { None },
        programs: HashMap::new(),
        regions: HashMap::new(),
        stats: SearchStats::default(),
        // Warm starts converge in tens of iterations when the holds are in reach; a pose
        // out of reach is common in the search and should fail fast.
        ik: IkSettings {
            restarts: 2,
            max_iterations: 60,
            limit_margin: settings.limb_move.limit_margin,
            ..IkSettings::default()
        },
        normal: plane_normal(&basis, holds, &start.contacts, &start.base),
        basis,
        plane: start.base.translation.vector,
        goal_height: match goal {
            Goal::Height {
                end_effector: None,
                height,
            } => Some((*height, up)),
            _ => None,
        },
        off_plane: 0.0,
        nodes_before: 0,
    };
    let threshold = 1.0 - s.torque_margin;
    let r0 = p.ratio(&start.contacts, &start.base, &start.q)?;
    if r0 > threshold {
        let why = p.why(&start.contacts, &start.base, &start.q, r0)?;
        return Err(Error::invalid(
            "plan start",
            format!("stance '{}' does not hold with margin: {why}", start.name),
        ));
    }
    if p.collides(&start.contacts, &start.base, &start.q)? {
        return Err(Error::invalid(
            "plan start",
            format!("stance '{}' collides", start.name),
        ));
    }
    // The best progress a step can make: the longest limb move.
    let reach = |e: EndEffectorId| s.max_move.unwrap_or_else(|| limb_length(model, e));
    let best_step = start
        .contacts
        .iter()
        .map(|c| reach(c.end_effector))
        .fold(0.0, f64::max)
        .max(1e-3);
    // Steps still needed, estimated. For the chassis's height: every limb must still rise to
    // where it is, relative to the chassis, at the start, by at most `best_step` a step (a
    // limb left behind costs its own steps: the search does not stretch the robot). Else
    // (below): every limb's distance still to go along the goal's direction, and the goal's
    // own distance, at most `best_step` a step.
    let start_offset: Vec<(EndEffectorId, f64)> = start
        .contacts
        .iter()
        .map(|c| {
            let z = up.dot(&holds.get(c.hold).position);
            (c.end_effector, z - up.dot(&start.base.translation.vector))
        })
        .collect();
    let posture = |e: EndEffectorId| {
        s.posture_tolerance
            .unwrap_or_else(|| POSTURE * limb_length(model, e))
    };
    // For a goal other than the chassis's height (a limb's height, holds to hold): the
    // direction the robot must go, and how far along it each limb's hold must get to be where
    // it was at the start relative to the chassis, the chassis placed so that the goal's
    // limbs are on the goal (their mean). The limbs' distance still to go along it, summed,
    // is the goal's progress: a step that makes some counts even when the goal's own
    // distance does not shrink (the other limbs follow the one the goal names).
    let toward: Option<(Vec3, Vec<(EndEffectorId, f64)>)> = {
        let base0 = start.base.translation.vector;
        let offset = |e: EndEffectorId| {
            start
                .contacts
                .iter()
                .find(|c| c.end_effector == e)
                .map(|c| holds.get(c.hold).position - base0)
        };
        let mean_offset = centroid(holds, &start.contacts) - base0;
        let aim = match goal {
            Goal::Height {
                end_effector: None, ..
            } => None,
            Goal::Height {
                end_effector: Some(e),
                height,
            } => Some((up, height - up.dot(&offset(*e).unwrap_or(mean_offset)))),
            Goal::Holds(list) => {
                let t = list
                    .iter()
                    .map(|(e, h)| {
                        holds.get(*h).position - e.and_then(offset).unwrap_or(mean_offset)
                    })
                    .sum::<Vec3>()
                    / list.len().max(1) as f64;
                let d = t - base0;
                let u = if d.norm() > 1e-6 { d.normalize() } else { up };
                Some((u, u.dot(&t)))
            }
        };
        aim.map(|(u, g)| {
            let targets = start
                .contacts
                .iter()
                .map(|c| {
                    (
                        c.end_effector,
                        g + u.dot(&(holds.get(c.hold).position - base0)),
                    )
                })
                .collect();
            (u, targets)
        })
    };
    let progress = |contacts: &[Contact]| -> f64 {
        toward.as_ref().map_or(0.0, |(u, targets)| {
            contacts
                .iter()
                .map(|c| {
                    (offset_of(targets, c.end_effector) - u.dot(&holds.get(c.hold).position))
                        .max(0.0)
                })
                .sum()
        })
    };
    let heuristic = |contacts: &[Contact], remaining: f64| -> f64 {
        let steps = match goal {
            Goal::Height {
                end_effector: None,
                height,
            } => {
                contacts
                    .iter()
                    .map(|c| {
                        let off = offset_of(&start_offset, c.end_effector);
                        (height + off - up.dot(&holds.get(c.hold).position)).max(0.0)
                    })
                    .sum::<f64>()
                    / best_step
            }
            // Every limb's distance still to go along the goal's direction, and the goal's
            // own.
            _ => (progress(contacts) + remaining) / best_step,
        };
        s.weight * steps
    };
    // Iterative broadening (Ginsberg and Harvey, 1992): a search that tried every step from
    // the nodes it reached, some node having had more candidates than the branching, starts
    // over with twice the branching, within the same budgets (a node is closed once reached:
    // the first pose that reaches a set of holds is the only one tried, and a wider search
    // reaches them in other ways). Caches of programs and regions are kept.
    let search =
        |p: &mut Planner<'_>, clock: &Instant| -> Result<std::result::Result<ClimbPlan, NoPlan>> {
            let mut branching = s.branching;
            let mut best: Option<NoPlan> = None;
            loop {
                p.stats.passes += 1;
                let (pass, truncated) = search_pass(
                    p,
                    start,
                    goal,
                    branching,
                    &heuristic,
                    &start_offset,
                    &posture,
                    &reach,
                    &progress,
                    &up,
                    clock,
                )?;
                let no = match pass {
                    Ok(plan) => return Ok(Ok(plan)),
                    Err(no) => no,
                };
                let exhausted = no.stopped == EXHAUSTED;
                // The furthest node of every pass: the fewest steps estimated to go.
                let togo = |n: &NoPlan| heuristic(&n.furthest.contacts, n.remaining);
                if best.as_ref().is_none_or(|b| togo(&no) < togo(b) - 1e-9) {
                    best = Some(no);
                } else if let Some(b) = &mut best {
                    b.stopped = no.stopped;
                }
                if !(exhausted && truncated) {
                    break;
                }
                branching *= 2;
            }
            Ok(Err(best.expect("a pass ran")))
        };
    // In the start's plane; then, without a plan, off it, with budgets of its own (the
    // furthest node of the two reported when neither plans).
    let r = match search(&mut p, &clock)? {
        Err(first) if s.off_plane > 0.0 && p.normal.is_some() => {
            p.off_plane = s.off_plane;
            p.nodes_before = p.stats.nodes_expanded;
            p.stats.off_plane = true;
            let togo = |n: &NoPlan| heuristic(&n.furthest.contacts, n.remaining);
            match search(&mut p, &Instant::now())? {
                Err(second) if togo(&second) >= togo(&first) - 1e-9 => Err(first),
                r => r,
            }
        }
        r => r,
    };
    let seconds = clock.elapsed().as_secs_f64();
    Ok(match r {
        Ok(mut plan) => {
            plan.stats = p.stats.clone();
            plan.stats.seconds = seconds;
            Ok(plan)
        }
        Err(mut no) => {
            no.stats = p.stats.clone();
            no.stats.seconds = seconds;
            Err(no)
        }
    })
}

/// Why a search stopped when every step from the nodes it reached was tried.
const EXHAUSTED: &str = "every step from the nodes reached was tried";

/// One best-first search of [`plan_climb`] with `branching` candidate steps per node: the plan
/// or the furthest node, and whether some node had more candidates than the branching.
#[allow(clippy::too_many_arguments)]
fn search_pass(
    p: &mut Planner<'_>,
    start: &Stance,
    goal: &Goal,
    branching: usize,
    heuristic: &dyn Fn(&[Contact], f64) -> f64,
    start_offset: &[(EndEffectorId, f64)],
    posture: &dyn Fn(EndEffectorId) -> f64,
    reach: &dyn Fn(EndEffectorId) -> f64,
    progress: &dyn Fn(&[Contact]) -> f64,
    up: &Vec3,
    clock: &Instant,
) -> Result<(std::result::Result<ClimbPlan, NoPlan>, bool)> {
    let (model, holds, s) = (p.model, p.holds, p.settings);
    let up = *up;
    let mut truncated = false;
    // Across the wall (the plane's direction normal to −gravity), each limb's hold relative
    // to the chassis at the start (the second search keeps it within the posture tolerance)
    // and relative to the holds' centroid (each search keeps its side of it).
    let axis: Option<Vec3> = p
        .normal
        .map(|n| n.cross(&up))
        .filter(|a| a.norm() > 1e-6)
        .map(|a| a.normalize());
    let offsets_from = |a: Vec3, origin: Vec3| -> Vec<(EndEffectorId, f64)> {
        start
            .contacts
            .iter()
            .map(|c| {
                (
                    c.end_effector,
                    a.dot(&(holds.get(c.hold).position - origin)),
                )
            })
            .collect()
    };
    let across: Option<(Vec3, Vec<(EndEffectorId, f64)>)> = axis
        .filter(|_| p.off_plane > 0.0)
        .map(|a| (a, offsets_from(a, start.base.translation.vector)));
    // (With the offset past which a limb keeps its side: `SIDE` of the farthest.)
    let sides = axis.map(|a| {
        let offsets = offsets_from(a, centroid(holds, &start.contacts));
        let widest = offsets.iter().fold(0.0f64, |m, o| m.max(o.1.abs()));
        (a, offsets, SIDE * widest)
    });
    // In the second search each limb's hold along −gravity relative to the holds' centroid
    // at the start: a step keeps the posture relative to its holds' centroid too.
    let centred: Option<Vec<(EndEffectorId, f64)>> = (p.off_plane > 0.0).then(|| {
        let c0 = centroid(holds, &start.contacts);
        start
            .contacts
            .iter()
            .map(|c| (c.end_effector, up.dot(&(holds.get(c.hold).position - c0))))
            .collect()
    });
    let mut nodes = vec![Node {
        contacts: start.contacts.clone(),
        base: start.base,
        q: start.q.clone(),
        steps: 0,
        parent: None,
        pending: None,
        step: None,
        remaining: goal.remaining(holds, &up, &start.contacts, &start.base),
        blocked: Vec::new(),
        expanded: false,
    }];
    let mut open = BinaryHeap::new();
    open.push(Entry(
        heuristic(&start.contacts, nodes[0].remaining),
        0.0,
        0,
    ));
    let mut closed: HashSet<Vec<(u32, u32)>> = HashSet::new();
    let mut furthest = 0usize;
    let stopped;
    loop {
        let Some(Entry(_, _, i)) = open.pop() else {
            stopped = EXHAUSTED.to_string();
            break;
        };
        if clock.elapsed().as_secs_f64() > s.max_time {
            stopped = format!("the time budget of {} s ran out", s.max_time);
            break;
        }
        if p.stats.nodes_expanded - p.nodes_before >= s.max_nodes {
            stopped = format!("the budget of {} nodes ran out", s.max_nodes);
            break;
        }
        let key = key_of(&nodes[i].contacts);
        if closed.contains(&key) {
            continue;
        }
        // The step's costly part: the shift and the limb's path.
        if let Some(pending) = nodes[i].pending.take() {
            let parent = nodes[i].parent.expect("a step has a parent");
            match p.complete(&nodes[parent], &pending)? {
                Ok(step) => {
                    // (A repaired step is at another pose than the one it was queued with.)
                    nodes[i].base = step.base;
                    nodes[i].remaining = goal.remaining(holds, &up, &nodes[i].contacts, &step.base);
                    nodes[i].q = step
                        .limb_move
                        .q
                        .last()
                        .cloned()
                        .expect("moves have samples");
                    nodes[i].step = Some(step);
                }
                Err(why) => {
                    let line = format!(
                        "{} to {}: {why}",
                        model.end_effector_name(pending.limb),
                        holds.get(pending.to).id
                    );
                    nodes[parent].blocked.push(line);
                    continue;
                }
            }
        }
        closed.insert(key);
        // The furthest: the fewest steps estimated to go (a limb moved up counts before the
        // chassis follows), then the most taken.
        let togo = |n: &Node| heuristic(&n.contacts, n.remaining);
        let (r, rf) = (togo(&nodes[i]), togo(&nodes[furthest]));
        if r < rf - 1e-9 || (r <= rf + 1e-9 && nodes[i].steps > nodes[furthest].steps) {
            furthest = i;
        }
        if nodes[i].remaining <= 1e-9 {
            let mut steps = Vec::new();
            let mut k = i;
            while let Some(parent) = nodes[k].parent {
                steps.push(nodes[k].step.take().expect("taken nodes have their step"));
                k = parent;
            }
            steps.reverse();
            p.stats.seconds = clock.elapsed().as_secs_f64();
            return Ok((
                Ok(ClimbPlan {
                    start: start.clone(),
                    steps,
                    goal: goal.clone(),
                    stats: p.stats.clone(),
                }),
                truncated,
            ));
        }
        p.stats.nodes_expanded += 1;
        nodes[i].expanded = true;
        // Candidate steps: a contact limb to a free hold within its reach that brings the goal
        // nearer, the shortest moves first.
        let node = nodes[i].clone();
        let node_progress = progress(&node.contacts);
        let mut candidates = Vec::new();
        for c in &node.contacts {
            let from = holds.get(c.hold).position;
            for (k, h) in holds.holds().iter().enumerate() {
                let to = HoldId(k as u32);
                if node.contacts.iter().any(|o| o.hold == to)
                    || (h.position - from).norm() > reach(c.end_effector)
                {
                    continue;
                }
                let after = moved(&node.contacts, c.end_effector, to);
                if closed.contains(&key_of(&after)) {
                    continue;
                }
                // The chassis goes with the holds' centroid: its remaining distance is
                // judged there.
                let c_after = centroid(holds, &after);
                let shift = c_after - centroid(holds, &node.contacts);
                let moved = Iso3::from_parts(
                    (node.base.translation.vector + shift).into(),
                    node.base.rotation,
                );
                // Reached there by inverse kinematics (within a few centimetres: the chassis
                // position is searched later).
                if p.solve(&after, &moved, &node.q)?.is_err_and(|d| d > 0.05) {
                    continue;
                }
                // Toward the goal: nearer it, or (a goal other than the chassis's height) a
                // limb following the one it names.
                let remaining = goal.remaining(holds, &up, &after, &moved);
                if remaining >= node.remaining - 1e-9 && progress(&after) >= node_progress - 1e-9 {
                    continue;
                }
                // The posture stays near the start's: the limb's hold, relative to the
                // chassis moved with the holds, within the tolerance of where it was at the
                // start (a robot stretched between a limb left behind and the others has no
                // move left).
                let off = offset_of(start_offset, c.end_effector);
                // (In the second search, across the wall too: a limb that crosses under the
                // chassis leaves the others stretched.)
                let across = across
                    .as_ref()
                    .map(|(axis, offsets)| (axis, offset_of(offsets, c.end_effector)));
                // (And in the second search, along −gravity relative to the holds' centroid as
                // an alternative: a chassis placed below its holds' centroid leaves the lower
                // limbs no rise within the tolerance relative to it.)
                let centred = centred
                    .as_ref()
                    .map(|offsets| (h.position - c_after, offset_of(offsets, c.end_effector)));
                let d = h.position - moved.translation.vector;
                if !keeps_posture(&d, off, &up, across, centred, posture(c.end_effector)) {
                    continue;
                }
                // A limb that started well to one side of its holds' centroid stays on that
                // side (across the wall): legs crossed under the chassis leave no room for
                // their next moves.
                if let Some((axis, offsets, keeps)) = &sides {
                    let was = offset_of(offsets, c.end_effector);
                    if was.abs() > *keeps && was.signum() * axis.dot(&(h.position - c_after)) <= 0.0
                    {
                        continue;
                    }
                }
                // Short moves first: a limb at full stretch has no room for its path.
                candidates.push(((h.position - from).norm(), c.end_effector, to));
            }
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        truncated |= candidates.len() > branching;
        candidates.truncate(branching);
        for (_, limb, to) in candidates {
            p.stats.candidates += 1;
            match p.place(&node, limb, to)? {
                Ok(pending) => {
                    let after = moved(&node.contacts, limb, to);
                    let remaining = goal.remaining(holds, &up, &after, &pending.base);
                    let margin = 1.0 - pending.ratios.iter().fold(0.0f64, |a, b| a.max(*b));
                    let steps = node.steps + 1;
                    let priority = steps as f64 + heuristic(&after, remaining);
                    nodes.push(Node {
                        contacts: after,
                        base: pending.base,
                        q: pending.q_before.clone(),
                        steps,
                        parent: Some(i),
                        pending: Some(pending),
                        step: None,
                        remaining,
                        blocked: Vec::new(),
                        expanded: false,
                    });
                    open.push(Entry(priority, margin, nodes.len() - 1));
                }
                Err(why) => nodes[i].blocked.push(format!(
                    "{} to {}: {why}",
                    model.end_effector_name(limb),
                    holds.get(to).id
                )),
            }
        }
    }
    p.stats.seconds = clock.elapsed().as_secs_f64();
    let f = &nodes[furthest];
    let no = NoPlan {
        furthest: Stance::at(
            format!("furthest node ({} steps)", f.steps),
            &f.contacts,
            &f.base,
            &f.q,
        ),
        furthest_steps: f.steps,
        remaining: f.remaining,
        stopped,
        blocked: if !f.expanded {
            vec!["its steps were not tried before the search stopped".to_string()]
        } else if f.blocked.is_empty() {
            vec!["no free hold toward the goal within the limbs' reach".to_string()]
        } else {
            f.blocked.clone()
        },
        stats: p.stats.clone(),
    };
    Ok((Err(no), truncated))
}

/// The chassis's search directions: the plane of `contacts`' holds (three or more that span
/// one), else the three axes.
pub(crate) fn search_basis(holds: &HoldSet, contacts: &[Contact]) -> Vec<Vec3> {
    let axes = vec![Vec3::x(), Vec3::y(), Vec3::z()];
    if contacts.len() < 3 {
        return axes;
    }
    let c = centroid(holds, contacts);
    let mut cov = nalgebra::Matrix3::zeros();
    for k in contacts {
        let d = holds.get(k.hold).position - c;
        cov += d * d.transpose();
    }
    let eig = cov.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|a, b| eig.eigenvalues[*b].total_cmp(&eig.eigenvalues[*a]));
    if eig.eigenvalues[order[1]] < 1e-6 * eig.eigenvalues[order[0]].max(1e-12) {
        return axes;
    }
    vec![
        eig.eigenvectors.column(order[0]).into_owned(),
        eig.eigenvectors.column(order[1]).into_owned(),
    ]
}

/// The unit normal of `basis` when it is a plane (of [`search_basis`] for `contacts`),
/// toward `base`'s origin.
fn plane_normal(
    basis: &[Vec3],
    holds: &HoldSet,
    contacts: &[Contact],
    base: &Iso3,
) -> Option<Vec3> {
    let [a, b] = basis else {
        return None;
    };
    let n = a.cross(b).normalize();
    let side = n.dot(&(base.translation.vector - centroid(holds, contacts)));
    Some(if side < 0.0 { -n } else { n })
}

/// Nelder–Mead from `simplex` (`D + 1` points and their values; reflection 1, expansion 2,
/// contraction and shrink ½) on `f`: at most `iterations`, stopping once the best value is at
/// most `good` or every value is within 1e-4 of the best. The best point and its value.
fn nelder_mead<T, P>(
    p: &mut P,
    mut simplex: Vec<(T, f64)>,
    iterations: usize,
    good: f64,
    f: impl Fn(&mut P, T) -> Result<f64>,
) -> Result<(T, f64)>
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>
        + std::ops::Div<f64, Output = T>
        + std::iter::Sum,
{
    let dims = simplex.len() - 1;
    for _ in 0..iterations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        if simplex[0].1 <= good || simplex[dims].1 - simplex[0].1 < 1e-4 {
            break;
        }
        let c = simplex[..dims].iter().map(|v| v.0).sum::<T>() / dims as f64;
        let worst = simplex[dims].0;
        let xr = c + (c - worst);
        let fr = f(p, xr)?;
        if fr < simplex[0].1 {
            let xe = c + (c - worst) * 2.0;
            let fe = f(p, xe)?;
            simplex[dims] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[dims - 1].1 {
            simplex[dims] = (xr, fr);
        } else {
            let xc = c + (worst - c) * 0.5;
            let fc = f(p, xc)?;
            if fc < simplex[dims].1 {
                simplex[dims] = (xc, fc);
            } else {
                let x0 = simplex[0].0;
                for k in 1..=dims {
                    let v = x0 + (simplex[k].0 - x0) * 0.5;
                    simplex[k] = (v, f(p, v)?);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    Ok(simplex[0])
}

/// How far below a `height=H` goal a step's chassis position is raised to it (m).
const GOAL_REACH: f64 = 0.05;

/// How far the chassis is moved to repair a step whose limb path fails (m).
const REPAIR: f64 = 0.03;

/// The default posture tolerance, a fraction of the limb's length.
const POSTURE: f64 = 0.3;

/// A ratio for messages (∞ when the program has no solution).
fn fmt_ratio(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.3}")
    } else {
        "∞ (no forces hold it)".to_string()
    }
}

/// Whether a limb's hold at `d` from the chassis keeps the posture of the start, where it was
/// `off` along `up`, each within `tolerance` (m): along `up` (or, given `centred` = (the hold
/// from its holds' centroid, where it was from the start's), along `up` from the centroid),
/// and given `across` = (axis, offset), along the axis from the chassis too.
fn keeps_posture(
    d: &Vec3,
    off: f64,
    up: &Vec3,
    across: Option<(&Vec3, f64)>,
    centred: Option<(Vec3, f64)>,
    tolerance: f64,
) -> bool {
    let along = (up.dot(d) - off).abs() <= tolerance
        || centred.is_some_and(|(dc, was)| (up.dot(&dc) - was).abs() <= tolerance);
    along && across.is_none_or(|(axis, was)| (axis.dot(d) - was).abs() <= tolerance)
}

/// A limb whose hold started farther across the wall from the holds' centroid than this share
/// of the farthest start hold keeps its hold on that side of the centroid ([`plan_climb`]'s
/// candidates).
const SIDE: f64 = 0.5;

/// A limb's entry in a table of per-limb offsets (0 when it has none).
fn offset_of(table: &[(EndEffectorId, f64)], e: EndEffectorId) -> f64 {
    table.iter().find(|(l, _)| *l == e).map_or(0.0, |o| o.1)
}

fn key_of(contacts: &[Contact]) -> Vec<(u32, u32)> {
    let mut k: Vec<(u32, u32)> = contacts
        .iter()
        .map(|c| (c.end_effector.0, c.hold.0))
        .collect();
    k.sort_unstable();
    k
}

fn centroid(holds: &HoldSet, contacts: &[Contact]) -> Vec3 {
    contacts
        .iter()
        .map(|c| holds.get(c.hold).position)
        .sum::<Vec3>()
        / contacts.len().max(1) as f64
}

/// How far end effector `e`'s limb is from a kinematic singularity, by `data`'s contact
/// Jacobians: the smallest singular value of its contact point's Jacobian over its own joint
/// coordinates (the rows in the plane of a planar base), over the limb's length
/// ([`PlanSettings::singularity_margin`]); ∞ for a limb with fewer joints than the point has
/// directions to move in (it has no full rank to lose).
pub fn limb_conditioning(model: &Model, data: &crate::data::Data, e: EndEffectorId) -> f64 {
    let body = model.end_effectors()[e.idx()].body;
    let chain = model.chain_coordinates(body);
    let cols: Vec<usize> = (0..model.nq()).filter(|&j| chain[j]).collect();
    let rows: Vec<Vec3> = match &model.base {
        crate::model::Base::Planar { tangents, .. } => tangents.to_vec(),
        _ => vec![Vec3::x(), Vec3::y(), Vec3::z()],
    };
    if cols.len() < rows.len() {
        return f64::INFINITY;
    }
    let jac = &data.contact_jacobians[e.idx()];
    let off = model.joint_offset();
    let a = nalgebra::DMatrix::from_fn(rows.len(), cols.len(), |r, k| {
        let col = jac.column(off + cols[k]);
        rows[r].dot(&Vec3::new(col[0], col[1], col[2]))
    });
    let smallest = a
        .singular_values()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    smallest / limb_length(model, e).max(1e-9)
}

/// The limb of `contacts` nearest a singularity by `data` ([`limb_conditioning`]) and its
/// conditioning; `None` without contacts.
fn least_conditioned(
    model: &Model,
    data: &crate::data::Data,
    contacts: &[Contact],
) -> Option<(f64, EndEffectorId)> {
    contacts
        .iter()
        .map(|c| {
            (
                limb_conditioning(model, data, c.end_effector),
                c.end_effector,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The length of an end effector's limb from its first joint: the later joints' offsets and its
/// contact point's (m).
pub fn limb_length(model: &Model, e: EndEffectorId) -> f64 {
    model.limb_reach(e) - model.limb_root_offset(e)
}

/// The stance of `contacts` at (`base`, `q`), as the planner checks it.
fn stance_at(contacts: &[Contact], base: &Iso3, q: &[f64]) -> Stance {
    Stance::at("", contacts, base, q)
}

/// `contacts` without `limb`'s (the supporting ones of its step).
pub(super) fn without(contacts: &[Contact], limb: EndEffectorId) -> Vec<Contact> {
    contacts
        .iter()
        .filter(|c| c.end_effector != limb)
        .copied()
        .collect()
}

/// `contacts` with `limb` moved to hold `to`.
fn moved(contacts: &[Contact], limb: EndEffectorId, to: HoldId) -> Vec<Contact> {
    contacts
        .iter()
        .map(|c| Contact {
            end_effector: c.end_effector,
            hold: if c.end_effector == limb { to } else { c.hold },
        })
        .collect()
}

/// The program of `contacts` in `cache`, built by `build` and its friction scaled by
/// `friction_scale` the first time (a program's structure depends only on its contacts).
fn cached<'c>(
    cache: &'c mut HashMap<Vec<(u32, u32)>, ForceProgram>,
    contacts: &[Contact],
    friction_scale: f64,
    build: impl FnOnce() -> Result<ForceProgram>,
) -> Result<&'c mut ForceProgram> {
    let key = contacts
        .iter()
        .map(|c| (c.end_effector.0, c.hold.0))
        .collect();
    Ok(match cache.entry(key) {
        std::collections::hash_map::Entry::Occupied(o) => o.into_mut(),
        std::collections::hash_map::Entry::Vacant(v) => {
            let mut p = build()?;
            p.set_friction_scale(friction_scale);
            v.insert(p)
        }
    })
}

/// How far the planner's support regions let the centre of mass shift (m): beyond any
/// climbing robot's reach, so a region cut there is as good as unbounded.
const REGION_REACH: f64 = 20.0;

/// How a stance that no forces hold scores in the chassis search, from its support margin
/// `m` (m, negative outside): between 9 (its centre of mass inside its friction-only support
/// region: held by friction, not by the torques) and 9.99 (no region, or 99 cm or more
/// outside), above every finite ratio the search tells apart (capped at 9) and below a hold
/// out of reach (10 and more). Graded, not a flat 9: a chassis search started where no
/// forces hold a stance, a leg lifted whose three others' support the centre of mass is
/// outside of, then has a direction toward where they do.
fn infeasible_grade(m: f64) -> f64 {
    if m.is_nan() {
        return 9.99;
    }
    9.0 + (-m).clamp(0.0, 0.99)
}

/// The planner's support regions: refined to 1 % of their area (the margin is the inner
/// polygon's, a lower bound).
const REGION_SETTINGS: crate::region::RegionSettings = crate::region::RegionSettings {
    tolerance: 1e-2,
    max_directions: 64,
};

/// A chassis pose's score: the worst ratio (or the support margin's penalty), the three
/// ratios, the three stances' joints (`None` when one is out of reach) and their support
/// margins (∞ when not computed).
type Scored = (f64, [f64; 3], Option<[Vec<f64>; 3]>, [f64; 3]);

/// The planner's state: its cached force programs and counters.
struct Planner<'a> {
    model: &'a Model,
    holds: &'a HoldSet,
    settings: &'a PlanSettings,
    collision: Option<(&'a CollisionModel, &'a Environment)>,
    programs: HashMap<Vec<(u32, u32)>, ForceProgram>,
    /// The support regions' programs, per contact set.
    regions: HashMap<Vec<(u32, u32)>, ForceProgram>,
    stats: SearchStats,
    ik: IkSettings,
    /// The directions the chassis is moved in (unit, orthogonal): the plane of the start's
    /// holds when they span one (the chassis keeps its distance from the wall), else all.
    basis: Vec<Vec3>,
    /// The unit normal of that plane toward the start's chassis, when the basis is a plane:
    /// the direction a placement that fails in the plane tries too.
    normal: Option<Vec3>,
    /// A point of the chassis's plane: the start's base origin (with `normal`, the distance
    /// from the wall each placement tries first).
    plane: Vec3,
    /// The chassis's goal height and the up direction, for a `height=H` goal: a placement
    /// just short of it is raised to it when it holds there ([`Planner::raise_to_goal`]).
    goal_height: Option<(f64, Vec3)>,
    /// How far off the plane this search places the chassis (0 in the first search). The
    /// second search also keeps a moved limb's hold across the wall within the posture
    /// tolerance, and takes it relative to the holds' centroid along −gravity as an
    /// alternative.
    off_plane: f64,
    /// Nodes expanded before this search (each search has the node budget).
    nodes_before: usize,
}

impl Planner<'_> {
    /// The min-max torque ratio of `contacts` at (`base`, `q`), friction scaled (∞ when no
    /// forces hold it).
    fn ratio(&mut self, contacts: &[Contact], base: &Iso3, q: &[f64]) -> Result<f64> {
        self.stats.checks += 1;
        let stance = stance_at(contacts, base, q);
        let data = stance.kinematics(self.model, self.holds)?;
        let (model, holds, settings) = (self.model, self.holds, self.settings);
        let p = cached(
            &mut self.programs,
            contacts,
            settings.friction_scale,
            || {
                ForceProgram::new(
                    model,
                    holds,
                    contacts,
                    Variant::MinMaxTorqueRatio,
                    &settings.program,
                )
            },
        )?;
        let nb = self.model.base.nv();
        let status = p.resolve(&data, &[0.0; 6][..nb])?;
        if !matches!(status, crate::solve::Status::Solved { .. }) {
            return Ok(f64::INFINITY);
        }
        let mut tau = vec![0.0; self.model.nq()];
        let ratio = p.max_torque_ratio(&data, &mut tau);
        // A limb nearer a singularity than the margin: past the threshold, the more the nearer.
        let need = settings.singularity_margin;
        if need > 0.0 {
            let threshold = 1.0 - settings.torque_margin;
            if let Some((worst, _)) = least_conditioned(model, &data, contacts) {
                if worst < need {
                    return Ok(ratio.max(threshold + 0.01 + (need - worst) / need));
                }
            }
        }
        Ok(ratio)
    }

    /// Why a stance whose [`ratio`](Self::ratio) `r` is past the threshold fails, in words:
    /// its min-max torque ratio, or the limb nearer a singularity than the margin (whose
    /// penalty `r` then is).
    fn why(&self, contacts: &[Contact], base: &Iso3, q: &[f64], r: f64) -> Result<String> {
        let (need, threshold) = (
            self.settings.singularity_margin,
            1.0 - self.settings.torque_margin,
        );
        if need > 0.0 {
            let data = stance_at(contacts, base, q).kinematics(self.model, self.holds)?;
            let worst = least_conditioned(self.model, &data, contacts);
            if let Some((k, e)) = worst.filter(|(k, _)| *k < need) {
                return Ok(format!(
                    "the {} limb {k:.3} from a singularity, at least {need}",
                    self.model.end_effector_name(e)
                ));
            }
        }
        Ok(format!(
            "min-max torque ratio {} with friction × {}, at most {threshold}",
            fmt_ratio(r),
            self.settings.friction_scale
        ))
    }

    /// The support margin of `contacts` at (`base`, `q`) (m, signed; friction scaled): how
    /// far the centre of mass is inside the friction-only support region.
    fn margin(&mut self, contacts: &[Contact], base: &Iso3, q: &[f64]) -> Result<f64> {
        self.stats.margins += 1;
        let stance = stance_at(contacts, base, q);
        let data = stance.kinematics(self.model, self.holds)?;
        let (model, holds, settings) = (self.model, self.holds, self.settings);
        let p = cached(&mut self.regions, contacts, settings.friction_scale, || {
            crate::region::com_shift_program(
                model,
                holds,
                contacts,
                &settings.program,
                false,
                REGION_REACH,
            )
        })?;
        crate::region::com_margin(p, &data, REGION_REACH, &REGION_SETTINGS)
    }

    /// How a support margin `m` scores beside the torque ratios against `threshold`: below
    /// it at 1.25 × the required margin and more (the search's target), at it at the
    /// required margin, above it below (0 when margins are not checked).
    fn margin_score(&self, m: f64, threshold: f64) -> f64 {
        let need = self.settings.support_margin;
        if need <= 0.0 {
            return 0.0;
        }
        let m = if m.is_finite() { m } else { -1.0 };
        threshold - 0.05 + 0.05 * (1.25 * need - m) / (0.25 * need)
    }

    fn collides(&mut self, contacts: &[Contact], base: &Iso3, q: &[f64]) -> Result<bool> {
        let Some((cm, env)) = self.collision else {
            return Ok(false);
        };
        let stance = stance_at(contacts, base, q);
        stance_collides(self.model, self.holds, &stance, cm, env)
    }

    /// The joints that put `contacts` on their holds at `base`, warm from `warm`; `Err` with
    /// the distance left when a hold is out of reach.
    fn solve(
        &self,
        contacts: &[Contact],
        base: &Iso3,
        warm: &[f64],
    ) -> Result<std::result::Result<Vec<f64>, f64>> {
        let names: Vec<(String, String)> = contacts
            .iter()
            .map(|c| {
                (
                    self.model.end_effector_name(c.end_effector).to_string(),
                    self.holds.get(c.hold).id.clone(),
                )
            })
            .collect();
        match Stance::builder(self.model, self.holds)
            .name("plan")
            .contacts(names)
            .base(*base)
            .warm_start(warm)
            .ik(self.ik.clone())
            .build()
        {
            Ok(s) => Ok(Ok(s.q)),
            Err(Error::Unreachable { distance, .. }) => Ok(Err(distance)),
            Err(e) => Err(e),
        }
    }

    /// The worst ratio of the three stances of a step at `base` (10 + the distance left when
    /// one is out of reach; [`infeasible_grade`] of its support margin when no forces hold
    /// one), or the worse support margin's score when the ratios pass, and their joints.
    fn score(&mut self, sets: &[Vec<Contact>; 3], base: &Iso3, warm: &[f64]) -> Result<Scored> {
        let mut qs: Vec<Vec<f64>> = Vec::with_capacity(3);
        let mut ratios = [f64::INFINITY; 3];
        let mut margins = [f64::INFINITY; 3];
        let mut worst: f64 = 0.0;
        for (k, contacts) in sets.iter().enumerate() {
            // The supporting stance keeps the lifted limb where it was (just off its hold).
            let from = if k == 1 { &qs[0] } else { warm };
            let q = match self.solve(contacts, base, from)? {
                Ok(q) => q,
                // Out of reach: graded by the distance left, for the search.
                Err(distance) => return Ok((10.0 + distance, ratios, None, margins)),
            };
            ratios[k] = self.ratio(contacts, base, &q)?;
            let grade = if ratios[k].is_finite() {
                ratios[k].min(9.0)
            } else {
                // No forces hold it: graded by how far its centre of mass is outside its
                // friction-only support region, so that the search has a direction.
                margins[k] = self.margin(contacts, base, &q)?;
                infeasible_grade(margins[k])
            };
            worst = worst.max(grade);
            qs.push(q);
        }
        let threshold = 1.0 - self.settings.torque_margin;
        if self.settings.support_margin > 0.0 && worst <= threshold {
            for (k, contacts) in sets.iter().enumerate() {
                margins[k] = self.margin(contacts, base, &qs[k])?;
                worst = worst.max(self.margin_score(margins[k], threshold));
            }
        }
        let qs: [Vec<f64>; 3] = qs.try_into().expect("three stances");
        Ok((worst, ratios, Some(qs), margins))
    }

    /// The cheap part of a step of `limb` to `to` from `node`: a chassis pose where the
    /// stances before, during and after it hold with margin and do not collide.
    fn place(
        &mut self,
        node: &Node,
        limb: EndEffectorId,
        to: HoldId,
    ) -> Result<std::result::Result<Pending, String>> {
        let before = node.contacts.clone();
        let support = without(&before, limb);
        let after = moved(&before, limb, to);
        let c0 = centroid(self.holds, &before);
        let basis = self.basis.clone();
        let project = |d: Vec3| basis.iter().map(|e| e * e.dot(&d)).sum::<Vec3>();
        let d_after = project(centroid(self.holds, &after) - c0);
        let d_support = project(centroid(self.holds, &support) - c0);
        let sets = [before.clone(), support.clone(), after.clone()];
        let threshold = 1.0 - self.settings.torque_margin;
        let at = |t: Vec3| Iso3::from_parts(t.into(), node.base.rotation);
        // In the start's plane first, wherever the node's chassis is.
        let t0 = match self.normal {
            Some(n) => self.in_plane(node.base.translation.vector, n),
            None => node.base.translation.vector,
        };
        let mut best: Option<(f64, Vec3)> = None;
        // Halfway toward both centroids first; the grid only when that does not do.
        let grid = [
            (0.5, 0.5),
            (0.0, 0.0),
            (1.0, 0.0),
            (0.0, 1.0),
            (1.0, 1.0),
            (0.5, 0.0),
            (0.0, 0.5),
            (1.0, 0.5),
            (0.5, 1.0),
        ];
        for (a, b) in grid {
            let t = t0 + d_after * a + d_support * b;
            let (f, _, _, _) = self.score(&sets, &at(t), &node.q)?;
            if best.is_none_or(|(g, _)| f < g) {
                best = Some((f, t));
            }
            if f <= threshold - 0.05 {
                break;
            }
        }
        let (mut fbest, mut tbest) = best.expect("candidates");
        if fbest > threshold - 0.05 {
            // Nelder–Mead over the position in the search's directions, 2 cm steps, at most
            // 40 iterations.
            let mut simplex: Vec<(Vec3, f64)> = vec![(tbest, fbest)];
            for e in basis.clone() {
                let t = tbest + e * 0.02;
                let (f, _, _, _) = self.score(&sets, &at(t), &node.q)?;
                simplex.push((t, f));
            }
            let score = |p: &mut Self, t: Vec3| Ok(p.score(&sets, &at(t), &node.q)?.0);
            (tbest, fbest) = nelder_mead(self, simplex, 40, threshold - 0.05, score)?;
        }
        if fbest > threshold && self.off_plane > 0.0 {
            if let Some(n) = self.normal {
                if let Some((t, f)) = self.place_off_plane(&sets, node, tbest, n)? {
                    (tbest, fbest) = (t, f);
                }
            }
        }
        if fbest <= threshold && self.off_plane > 0.0 {
            if let Some((t, f)) = self.raise_to_goal(&sets, node, tbest)? {
                (tbest, fbest) = (t, f);
            }
        }
        let base = at(tbest);
        let (_, ratios, qs, margins) = self.score(&sets, &base, &node.q)?;
        let names = ["before it", "on the supporting limbs", "after it"];
        let Some(qs) = qs else {
            return Ok(Err(format!(
                "no chassis position tried reaches every hold (best at [{:.3}, {:.3}, {:.3}])",
                tbest.x, tbest.y, tbest.z
            )));
        };
        if fbest > threshold && ratios.iter().all(|r| *r <= threshold) {
            let k = (0..3)
                .min_by(|a, b| margins[*a].total_cmp(&margins[*b]))
                .expect("three");
            return Ok(Err(format!(
                "no chassis position tried keeps the centre of mass {:.3} m inside the support \
                 region {} (best {:.3} m at [{:.3}, {:.3}, {:.3}])",
                self.settings.support_margin, names[k], margins[k], tbest.x, tbest.y, tbest.z
            )));
        }
        if fbest > threshold {
            let k = (0..3)
                .max_by(|a, b| ratios[*a].total_cmp(&ratios[*b]))
                .expect("three");
            let why = self.why(&sets[k], &base, &qs[k], ratios[k])?;
            return Ok(Err(format!(
                "no chassis position tried holds the stance {} with margin (best at [{:.3}, \
                 {:.3}, {:.3}]: {why})",
                names[k], tbest.x, tbest.y, tbest.z
            )));
        }
        // (The supporting stance's lifted limb is still at its hold: the limb's path is
        // checked instead.)
        for k in [0, 2] {
            if self.collides(&sets[k], &base, &qs[k])? {
                return Ok(Err(format!(
                    "the stance {} collides at [{:.3}, {:.3}, {:.3}]",
                    names[k], tbest.x, tbest.y, tbest.z
                )));
            }
        }
        let [q_before, _, _] = qs;
        Ok(Ok(Pending {
            limb,
            to,
            base,
            q_before,
            ratios,
            margins,
        }))
    }

    /// A valid placement `t` at most `GOAL_REACH` below a `height=H` goal raised to it, in
    /// the search's directions, when the step holds with margin there too and does not
    /// collide: the search's last steps would otherwise stop a few centimetres short of the
    /// goal with every hold near it taken.
    fn raise_to_goal(
        &mut self,
        sets: &[Vec<Contact>; 3],
        node: &Node,
        t: Vec3,
    ) -> Result<Option<(Vec3, f64)>> {
        let Some((height, up)) = self.goal_height else {
            return Ok(None);
        };
        let gap = height - up.dot(&t);
        let lift = self.basis.iter().map(|e| e * e.dot(&up)).sum::<Vec3>();
        let rise = lift.norm_squared();
        if gap <= 0.0 || gap > GOAL_REACH || rise < 0.25 {
            return Ok(None);
        }
        // Along the in-plane up direction, 0.1 mm past the goal.
        let t = t + lift * ((gap + 1e-4) / rise);
        let base = Iso3::from_parts(t.into(), node.base.rotation);
        let (f, _, qs, _) = self.score(sets, &base, &node.q)?;
        let threshold = 1.0 - self.settings.torque_margin;
        let Some([q_before, _, q_after]) = qs.filter(|_| f <= threshold) else {
            return Ok(None);
        };
        if self.collides(&sets[0], &base, &q_before)? || self.collides(&sets[2], &base, &q_after)? {
            return Ok(None);
        }
        Ok(Some((t, f)))
    }

    /// `t` moved along `n` into the start's chassis plane.
    fn in_plane(&self, t: Vec3, n: Vec3) -> Vec3 {
        t - n * n.dot(&(t - self.plane))
    }

    /// A placement that failed in the holds' plane tried off it too: Nelder–Mead over the
    /// chassis position in the plane's two directions and along its normal `n` (nearer the
    /// wall the gravity's moment on the limbs is smaller; farther, a stretched limb has
    /// room), from `t`, at most [`PlanSettings::off_plane`] off the start's plane and free of
    /// collision before and after the step. The position and its score when one holds with
    /// margin.
    fn place_off_plane(
        &mut self,
        sets: &[Vec<Contact>; 3],
        node: &Node,
        t: Vec3,
        n: Vec3,
    ) -> Result<Option<(Vec3, f64)>> {
        let (threshold, reach) = (1.0 - self.settings.torque_margin, self.off_plane);
        let t0 = self.plane;
        let rotation = node.base.rotation;
        // The score, a colliding or too distant position past the threshold by how far it
        // went off the plane (the search comes back toward the start's plane).
        let eval = |p: &mut Self, t: Vec3| -> Result<f64> {
            let off = n.dot(&(t - t0));
            if off.abs() > reach {
                return Ok(threshold + 0.05 + off.abs());
            }
            let base = Iso3::from_parts(t.into(), rotation);
            let (f, _, qs, _) = p.score(sets, &base, &node.q)?;
            if f > threshold {
                return Ok(f);
            }
            let Some([q_before, _, q_after]) = qs else {
                return Ok(f);
            };
            if p.collides(&sets[0], &base, &q_before)? || p.collides(&sets[2], &base, &q_after)? {
                return Ok(threshold + 0.02 + off.abs());
            }
            Ok(f)
        };
        let mut simplex = vec![(t, eval(self, t)?)];
        let dirs = [self.basis[0], self.basis[1], -n];
        for (e, step) in dirs.iter().zip([0.02, 0.02, 0.01]) {
            let v = t + e * step;
            simplex.push((v, eval(self, v)?));
        }
        let (t, f) = nelder_mead(self, simplex, 60, threshold - 0.05, eval)?;
        Ok((f <= threshold).then_some((t, f)))
    }

    /// The costly part of a step: the shift from `parent`'s pose and the limb's path, at the
    /// pose found for it or, when that fails, at one of the four poses `REPAIR` m from it in
    /// the search's directions where the step's stances are valid too (a limb near the edge of
    /// its workspace at one pose has room a few centimetres away). The first failure's reason
    /// when none does.
    fn complete(
        &mut self,
        parent: &Node,
        pending: &Pending,
    ) -> Result<std::result::Result<PlanStep, String>> {
        let first = match self.complete_at(parent, pending)? {
            Ok(step) => return Ok(Ok(step)),
            Err(why) => why,
        };
        let sets = [
            parent.contacts.clone(),
            without(&parent.contacts, pending.limb),
            moved(&parent.contacts, pending.limb, pending.to),
        ];
        let threshold = 1.0 - self.settings.torque_margin;
        for e in self.basis.clone() {
            for sign in [1.0, -1.0] {
                let t = pending.base.translation.vector + e * (sign * REPAIR);
                let base = Iso3::from_parts(t.into(), pending.base.rotation);
                let (f, ratios, qs, margins) = self.score(&sets, &base, &parent.q)?;
                let Some([q_before, _, q_after]) = qs else {
                    continue;
                };
                if f > threshold
                    || self.collides(&sets[0], &base, &q_before)?
                    || self.collides(&sets[2], &base, &q_after)?
                {
                    continue;
                }
                let alt = Pending {
                    base,
                    q_before,
                    ratios,
                    margins,
                    ..pending.clone()
                };
                if let Ok(step) = self.complete_at(parent, &alt)? {
                    return Ok(Ok(step));
                }
            }
        }
        Ok(Err(first))
    }

    /// [`complete`](Self::complete) at the pose of `pending`.
    fn complete_at(
        &mut self,
        parent: &Node,
        pending: &Pending,
    ) -> Result<std::result::Result<PlanStep, String>> {
        let threshold = 1.0 - self.settings.torque_margin;
        let contacts = parent.contacts.clone();
        let (a, b) = (
            parent.base.translation.vector,
            pending.base.translation.vector,
        );
        let n = (((b - a).norm() / self.settings.shift_step).ceil() as usize).max(1);
        let mut shift = vec![ShiftSample {
            base: parent.base,
            q: parent.q.clone(),
        }];
        // Sample k of n, with up to three halvings of a step where a joint would jump (a
        // near-singular stretch moves the joints fast).
        let mut u = 0.0f64;
        let du = 1.0 / n as f64;
        while u < 1.0 - 1e-12 {
            let mut h = du.min(1.0 - u);
            let warm = shift.last().expect("samples").q.clone();
            let mut found = None;
            let mut why = String::new();
            for _ in 0..4 {
                let t = a + (b - a) * (u + h);
                let base = Iso3::from_parts(t.into(), parent.base.rotation);
                let Ok(q) = self.solve(&contacts, &base, &warm)? else {
                    why = format!(
                        "the shift loses a hold at [{:.3}, {:.3}, {:.3}]",
                        t.x, t.y, t.z
                    );
                    break;
                };
                let jump = crate::math::max_abs_difference(&q, &warm);
                if jump > self.settings.limb_move.max_joint_step {
                    let joint = (0..q.len())
                        .max_by(|&i, &j| (q[i] - warm[i]).abs().total_cmp(&(q[j] - warm[j]).abs()))
                        .map_or("a joint", |i| self.model.coordinate_name(i));
                    why = format!(
                        "the shift needs {joint} to jump by {jump:.3} at [{:.3}, {:.3}, {:.3}]",
                        t.x, t.y, t.z
                    );
                    h *= 0.5;
                    continue;
                }
                found = Some((t, base, q));
                break;
            }
            let Some((t, base, q)) = found else {
                return Ok(Err(why));
            };
            let r = self.ratio(&contacts, &base, &q)?;
            if r > threshold {
                let why = self.why(&contacts, &base, &q, r)?;
                return Ok(Err(format!(
                    "the shift does not hold with margin at [{:.3}, {:.3}, {:.3}] ({why})",
                    t.x, t.y, t.z
                )));
            }
            if self.collides(&contacts, &base, &q)? {
                return Ok(Err(format!(
                    "the shift collides at [{:.3}, {:.3}, {:.3}]",
                    t.x, t.y, t.z
                )));
            }
            shift.push(ShiftSample { base, q });
            u += h;
        }
        let at_base = Stance::at(
            "step",
            &contacts,
            &pending.base,
            &shift.last().expect("samples").q,
        );
        self.stats.limb_moves += 1;
        let mv = match limb_move(
            self.model,
            self.holds,
            &at_base,
            pending.limb,
            pending.to,
            &self.settings.limb_move,
            self.collision,
        )? {
            Ok(mv) => mv,
            Err(b) => return Ok(Err(format!("the limb's path is blocked: {b}"))),
        };
        // The supporting limbs hold the robot all along the limb's path.
        let support = without(&contacts, pending.limb);
        let mut worst: f64 = 0.0;
        let mut least = pending.margins[1];
        let need = self.settings.support_margin;
        let last = mv.q.len() - 1;
        for (k, q) in mv.q.iter().enumerate().skip(1).take(last.saturating_sub(1)) {
            let r = self.ratio(&support, &pending.base, q)?;
            if r <= threshold && need > 0.0 {
                let m = self.margin(&support, &pending.base, q)?;
                if m < need {
                    let p = mv.points[k];
                    return Ok(Err(format!(
                        "the centre of mass comes within {m:.3} m of the supporting limbs' \
                         support region's edge at sample {k} of the limb's path, its point at \
                         [{:.3}, {:.3}, {:.3}] (at least {need:.3} m)",
                        p.x, p.y, p.z
                    )));
                }
                least = least.min(m);
            }
            if r > threshold {
                let p = mv.points[k];
                let why = self.why(&support, &pending.base, q, r)?;
                return Ok(Err(format!(
                    "the supporting limbs do not hold with margin at sample {k} of the limb's \
                     path, its point at [{:.3}, {:.3}, {:.3}] ({why})",
                    p.x, p.y, p.z
                )));
            }
            worst = worst.max(r);
        }
        let after = PlanStep {
            contacts: contacts.clone(),
            shift,
            base: pending.base,
            limb_move: mv,
            ratios: [pending.ratios[0], worst.max(pending.ratios[1]), 0.0],
            margins: None,
        };
        let r_after = self.ratio(
            &after.contacts_after(),
            &pending.base,
            &after.limb_move.q[last],
        )?;
        if r_after > threshold {
            let why = self.why(
                &after.contacts_after(),
                &pending.base,
                &after.limb_move.q[last],
                r_after,
            )?;
            return Ok(Err(format!(
                "the stance after it does not hold with margin on the limb's branch ({why})"
            )));
        }
        let margins = if need > 0.0 {
            let m_after = self.margin(
                &after.contacts_after(),
                &pending.base,
                &after.limb_move.q[last],
            )?;
            if m_after < need {
                return Ok(Err(format!(
                    "the stance after it keeps its centre of mass only {m_after:.3} m inside its \
                     support region on the limb's branch (at least {need:.3} m)"
                )));
            }
            Some([pending.margins[0], least, m_after])
        } else {
            None
        };
        Ok(Ok(PlanStep {
            ratios: [after.ratios[0], after.ratios[1], r_after],
            margins,
            ..after
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_posture_is_kept_along_gravity_and_in_the_second_search_across_the_wall_too() {
        // A wall x = 0 (normal +x), up +z: across it is x × z = −y. An upper limb's hold at
        // y 0.26, z 0.8 with the chassis at (0.06, 0, 0.5) at the start: 0.3 up, −0.26
        // across. The chassis is now at (0.06, 0, 0.55).
        let (up, axis) = (Vec3::z(), Vec3::x().cross(&Vec3::z()));
        assert!((axis - Vec3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
        let chassis = Vec3::new(0.06, 0.0, 0.55);
        let at = |y: f64, z: f64| Vec3::new(0.0, y, z) - chassis;
        let keeps = |d: Vec3, across: bool| {
            keeps_posture(&d, 0.3, &up, across.then_some((&axis, -0.26)), None, 0.12)
        };
        // Up the limb's column, 0.1 higher relative to the chassis: kept either way.
        assert!(keeps(at(0.27, 0.95), false) && keeps(at(0.27, 0.95), true));
        // Toward the middle of the wall, 0.21 across: kept along gravity, refused across.
        assert!(keeps(at(0.05, 0.85), false));
        assert!(!keeps(at(0.05, 0.85), true));
        // Just inside and just past the tolerance across (0.11 and 0.13 toward the middle).
        assert!(keeps(at(0.15, 0.85), true));
        assert!(!keeps(at(0.13, 0.85), true));
        // Out toward the wall's edge as much: refused too.
        assert!(!keeps(at(0.39, 0.85), true));
        // 0.25 higher than at the start relative to the chassis: refused either way.
        assert!(!keeps(at(0.26, 1.1), false) && !keeps(at(0.26, 1.1), true));
        // A lower limb's hold (0.3 below the chassis and the holds' centroid at the start)
        // 0.15 below a chassis that lags 0.1 below the centroid: refused relative to the
        // chassis, kept relative to the centroid (0.25 below it) when that is allowed, and
        // still refused across the wall when it crosses.
        let d = Vec3::new(-0.06, 0.26, -0.15);
        let centred = Some((Vec3::new(0.0, 0.26, -0.25), -0.3));
        assert!(!keeps_posture(&d, -0.3, &up, None, None, 0.12));
        assert!(keeps_posture(
            &d,
            -0.3,
            &up,
            Some((&axis, -0.26)),
            centred,
            0.12
        ));
        let crossed = Vec3::new(-0.06, 0.05, -0.15);
        assert!(!keeps_posture(
            &crossed,
            -0.3,
            &up,
            Some((&axis, -0.26)),
            centred,
            0.12
        ));
        assert!(!keeps_posture(
            &d,
            -0.3,
            &up,
            None,
            Some((Vec3::new(0.0, 0.26, -0.1), -0.3)),
            0.12
        ));
    }
}
