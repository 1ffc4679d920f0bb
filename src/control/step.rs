//! One climbing step under CFC (#14): a limb unloaded, moved to a new hold and loaded there
//! while CFC holds the chassis on the others. Phases on the step's clock:
//! - **unload**: the limb's normal-force bound ramped from its load down to [`BREAK_LOAD`] (or,
//!   sensing its force, until that force is [`BREAK_USAGE`] of the way from the program's
//!   friction margin to the cone's edge, or will be by the next tick at its rate of the
//!   last), then to 0 while the limb **breaks away**: pulled
//!   off along its hold's normal through `Jᵀ` by the load it still has and [`BREAK_FORCE`]
//!   more (a step in the
//!   force, so that its normal force crosses zero at once instead of dwindling to nothing under
//!   whatever tangential force the rest of the robot leaves on it: that is where a finger slips
//!   as it lets go), its joints only damped, until it is [`BREAK_DISTANCE`] off (or
//!   [`BREAK_TIME`] has passed);
//! - **swing**: the limb's joints led along its [`LimbMove`] to the hold by a PD about the
//!   force program's own torques (which carry the limb's weight; the limb carries no force):
//!   to the start of the move's final straight line (its approach down the hold's normal), a
//!   [`DESCENT_DWELL`] there and down the line [`DESCENT_SLOWDOWN`] times slower. The
//!   impulse that stops the limb where it meets its hold (`G⁻¹·v`, `G` the contact point's
//!   mobility: uneven through a light wrist) decides whether it sticks, not its speed: a hold
//!   in a corner with an obstacle is aimed at as far out of the obstacle (up to [`AIM_MAX`])
//!   as brings that impulse within [`TOUCH_CONE`] of the cone, and another is come down on
//!   along a line turned toward `G·n` ([`touch_direction`]). Sensing
//!   its force, a limb that feels the hold it left early in its swing (lagging, it fell back
//!   onto it) breaks away again, up to [`REBREAKS`] times, and its swing starts over from
//!   where it is: led along the move's contact points in space, lifted [`REBREAK_LIFT`] off
//!   the old hold first, where a check of that path finds its joints can follow it within
//!   their limits (along its joint samples otherwise: a limb in another branch of its inverse
//!   kinematics than the plan's, offset by a radian or more, is led by the joint samples along
//!   another path in space, which may run back into the hold it left);
//!   Without force sensing, the limb is on its hold when its contact point is measured there
//!   near the swing's end, or when it stops short behind its moving target (at a fifth of its
//!   speed or less, [`STOPPED_LAG`] behind a target moving at [`STOPPED_SPEED`] or more: a
//!   hold nearer than believed stops it). A robot that senses its contact forces
//!   ([`State::forces`]) is on its hold when it feels [`TOUCH_FORCE`] along the hold's
//!   normal, by a force inside the hold's cone (a wall it slides along is not its hold). At
//!   the swing's end it **lands**: held there and pressed on along the hold's
//!   inward normal by [`PRESS_FORCE`] through `Jᵀ`, ramped in over the `load` time (a force
//!   along the normal: the joint PD alone would meet the hold at whatever angle its gains make
//!   with the normal, and a force outside the cone slips however small it is). Feeling
//!   nothing still, it **searches**: its contact point led on along the inward normal from
//!   the swing's end (a straight line resolved into joint targets by damped least squares
//!   each tick, the rates fed forward, the joints stiffened to at least
//!   `stiffness_floor`, the press fading out over [`SEARCH_RAMP`]) up to
//!   [`search`](StepTiming::search) past where the hold was believed: a hold lower than
//!   believed is found. Finding nothing, it **retries** [`RETRIES`] times, each
//!   [`RETRY_OFFSET`] beside the believed place: a hold beside it is found;
//! - **load**: its bound on the new hold ramped from 0 to the load it had, the press handed
//!   over to the program, the joints held where they touched (without force sensing, led on
//!   to the swing's end), their stiffness fading out;
//! - **hold**: an ordinary contact of the new stance.
//!
//! Until it holds its new hold, the limb's own torques (the PD, the pull, the press) are
//! worked out before the force program's, and the wrench that holds the chassis still while
//! they move the limb ([`crate::dynamics::held_reaction`]) is fed forward to the program
//! ([`CfcController::set_feedforward`]): the holds the chassis is on are loaded for the
//! limb's motion instead of being jolted by it.
//!
//! A limb that has not reached its hold [`reach`](StepTiming::reach) after the swing's end
//! (its landing and search done) and, sensing force, after its retries
//! ([`retries_time`](StepController::retries_time) more), or that sinks through where it
//! touched when it is pressed on (it felt something that gave way), has **missed** it, and
//! the chassis stays on the others. The force programs of both stances are built at set-up; a tick allocates nothing.
//!
//! The move's contact points are taken where the step measures the limb: a foot with
//! collision shapes where they meet the new hold's plane (a plan's samples carry the point of
//! the limb's body), so that its search and retries start on the believed hold.
//!
//! In an environment ([`StepController::with_environment`]) a hold on an obstacle's surface
//! (a jug or ledge on the wall) is in a corner with it: the limb aims at it [`CLEARANCE`] out
//! of the surface, and presses and searches along the hold's inward normal less its part
//! into the obstacle, so that it does not slide down the wall onto the hold.

use super::{CfcController, CfcGains, Command, Controller, State, Trajectory};
use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::model::Model;
use crate::plan::LimbMove;
use crate::statics::ProgramSettings;

/// How far behind its target a stopped contact point must be to count as stopped by a hold
/// nearer than believed (m).
pub const STOPPED_LAG: f64 = 0.003;

/// How fast the target must move for a contact point at a fifth of its speed or less to
/// count as stopped (m/s).
pub const STOPPED_SPEED: f64 = 0.002;

/// The normal-force bound below which an unloading limb breaks away (N).
pub const BREAK_LOAD: f64 = 0.5;

/// The force a limb is pulled off its hold with along the hold's normal, beyond the normal
/// force it still carries when it breaks away (N), so that its normal force goes below zero
/// in one step.
pub const BREAK_FORCE: f64 = 1.0;

/// How far from the force program's friction margin toward the cone's edge an unloading
/// contact's sensed friction usage may go before the limb breaks away whatever its bound
/// (0.88 of μ with CFC's default margin 0.8). It is read once a tick: halfway (0.9 of μ), one
/// release of the bundled climb slid within the 5 ms before the next tick; and a usage still
/// rising breaks away when it will pass the mark by the next tick, at its rate of the last.
pub const BREAK_USAGE: f64 = 0.4;

/// How far off its hold, along the normal, a breaking-away limb must be before its swing
/// starts (m).
pub const BREAK_DISTANCE: f64 = 0.001;

/// The longest a break-away lasts before the swing starts anyway (s).
pub const BREAK_TIME: f64 = 0.1;

/// How many times a limb that senses its forces breaks away again from the hold it left,
/// when it feels that hold's force (above [`TOUCH_FORCE`], inside its cone, within
/// [`REBREAK_NEAR`] of it) in the first half of its swing: its swing then starts over from
/// where it is.
pub const REBREAKS: usize = 3;

/// How near the hold it left a limb must be for a force it feels early in its swing to be
/// that hold's (m).
pub const REBREAK_NEAR: f64 = 0.05;

/// How far a swing that starts over after a break-away again first lifts the limb off the
/// hold it left, along that hold's normal, beyond its move (m), and in how long (s): the
/// move's own lift-off, timed over the whole swing, rises a few millimetres in its first
/// tenths of a second, and a limb that fell back onto its hold once would sink onto it
/// again as its break-away's kick died out.
pub const REBREAK_LIFT: (f64, f64) = (0.01, 0.2);

/// At how many points a swing started over checks that the limb can follow its path in
/// space, and how near each it must come (m).
const PATH_CHECKS: usize = 22;
const PATH_TOLERANCE: f64 = 0.002;

/// The sensed normal force at which a limb is on its hold (N). (At 0.3 N and above, one of
/// three generated walls' climbs stopped at a missed hold; at 0.1 and 0.2 none did.)
pub const TOUCH_FORCE: f64 = 0.2;

/// The force a limb is pressed on its hold with, along the hold's inward normal, as it lands
/// (N), handed over to the force program while it loads.
pub const PRESS_FORCE: f64 = 1.0;

/// How much of its hold's friction cone (a share of `μ`) the impulse that stops a limb coming
/// down onto it may use: a limb whose mobility would turn that impulse further off the normal
/// aims further out of the obstacle the hold is in a corner with, or comes down along a line
/// turned toward `G·n` ([`touch_direction`]). (`G` is the limb's own mobility, with the
/// chassis held; the simulator's chassis gives a little: the rest of the cone.)
pub const TOUCH_CONE: f64 = 0.8;

/// The time over which a search reaches its speed (s).
pub const SEARCH_RAMP: f64 = 0.1;

/// How much slower than the rest of its swing a limb comes down the straight line at the end
/// of its move (the approach along the new hold's normal): a hold higher than believed is met
/// on that line, and the slower the limb meets it, the smaller the jolt.
pub const DESCENT_SLOWDOWN: f64 = 4.0;

/// How long a swing dwells where its final straight line starts (s; at most a tenth of the
/// swing): the joint PD lags its moving target, and without a stop there it would cut the
/// corner and come in at an angle, beside a hold that is higher than believed.
pub const DESCENT_DWELL: f64 = 0.2;

/// How far a sample may be off the line of a move's last samples and still count as on its
/// final straight line (m).
const STRAIGHT: f64 = 1e-3;

/// How many more times a limb that senses its forces feels for a hold its search did not
/// find, each time a [`RETRY_OFFSET`] beside where it was believed: back up along the normal
/// to where its final descent started, across, and down past the believed surface by
/// [`search`](StepTiming::search) again. In turn toward the chassis, to either side, and away
/// from it (those whose line is clear of the environment's obstacles, with
/// [`StepController::with_environment`]: not into the wall the hold is on): a hold up to twice
/// the offset beside the believed place is under one of them.
pub const RETRIES: usize = 4;

/// How far beside the believed hold, in the hold's surface, each retry comes down (m).
pub const RETRY_OFFSET: f64 = 0.01;

/// How fast a retrying limb moves back up and across (m/s); it comes down at the search's
/// speed.
pub const RETRY_SPEED: f64 = 0.03;

/// Durations of a step's phases (s) and the swing's joint gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTiming {
    /// Unloading the limb (default 0.3 s).
    pub unload: f64,
    /// Moving it (default 1.0 s).
    pub swing: f64,
    /// Loading it on the new hold (default 0.3 s).
    pub load: f64,
    /// Bandwidth of the swing's joint PD (rad/s; default 10): each of the limb's joints
    /// follows as a second-order system of this natural frequency, its wanted acceleration
    /// times the limb's own block of the mass matrix (the limb decoupled: a light wrist is held
    /// as firmly as the heavier joints that drag it).
    pub bandwidth: f64,
    /// Its damping ratio (default 1: critical).
    pub damping: f64,
    /// How long after the swing's end the limb may take to reach its hold before it has
    /// missed it (default 3 s): with force sensing, its landing (`load`) and search, and then
    /// its retries ([`StepController::retries_time`]) more.
    pub reach: f64,
    /// How near its hold the contact point must be measured to count as on it, without force
    /// sensing (m; default 0.002).
    pub touch: f64,
    /// How far past where its hold was believed, along the hold's inward normal, a limb that
    /// senses its forces searches for it (m; default 0.025): at `search / (reach − load −
    /// SEARCH_RAMP / 2)` m/s (under 1 cm/s by default).
    pub search: f64,
}

impl Default for StepTiming {
    fn default() -> Self {
        StepTiming {
            unload: 0.3,
            swing: 1.0,
            load: 0.3,
            bandwidth: 10.0,
            damping: 1.0,
            reach: 3.0,
            touch: 0.002,
            search: 0.025,
        }
    }
}

/// Where a step is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepPhase {
    /// The limb's load handed to the others.
    Unload,
    /// The limb moving.
    Swing,
    /// The limb taking load on its new hold.
    Load,
    /// Done: the new stance held.
    Hold,
    /// The limb did not find its new hold (it did not get there a while after the swing's
    /// end, or, pressed on it, sank through where it touched): the chassis held on the
    /// others, the limb kept where its swing or search ended.
    Missed,
}

/// A limb's step under CFC ([`step`](Controller::step) with the step's time from `start`).
pub struct StepController<'m> {
    model: &'m Model,
    before: CfcController<'m>,
    after: CfcController<'m>,
    /// The limb's index among the contacts (the same in both stances).
    index: usize,
    /// Torque limits per joint coordinate (the motors').
    tmax: Vec<Option<f64>>,
    limb_move: LimbMove,
    /// Where the move's final straight line starts (a sample index) and when, as fractions
    /// of the swing, the limb reaches it and leaves it (see [`DESCENT_DWELL`]).
    descent: (usize, f64, f64),
    /// How far above the believed hold each retry starts down (m): the move's final straight
    /// line, at least the search's length.
    top: f64,
    /// Where beside the believed hold the retries come down, in turn (the first
    /// `retry_count`): toward the chassis, to either side, away from it.
    retry_offsets: [crate::math::Vec3; RETRIES],
    retry_count: usize,
    /// The limb's own joint coordinates (the ones the swing drives; no other contact's limb
    /// moves them).
    joints: Vec<usize>,
    timing: StepTiming,
    start: f64,
    /// The limb's normal force when the unloading starts (N).
    load: Option<f64>,
    /// When the break-away started (step time, s), where the contact point was then, and
    /// the force it is pulled off with (N).
    break_start: Option<(f64, crate::math::Vec3, f64)>,
    /// When the swing proper started (the break-away done; step time, s).
    swing_start: Option<f64>,
    /// When the limb was first found on the new hold (step time, s), and where.
    touched: Option<(f64, crate::math::Vec3)>,
    /// Whether it sank through where it touched (then it has missed it).
    missed: bool,
    /// How many times the limb broke away again from the hold it left, found back on it
    /// early in its swing (at most [`REBREAKS`]).
    rebreaks: usize,
    /// The contact point at the last tick, and that tick's time (for its speed).
    last_point: Option<(crate::math::Vec3, f64)>,
    /// The limb's offset from the move's first sample when the swing started.
    q_from: Vec<f64>,
    /// A swing started over (after a break-away again) follows its move's contact points in
    /// space instead of its joint samples, from where it started: that start's offset from
    /// the move's first point (world), faded out over the swing as `q_from` is.
    path_from: Option<crate::math::Vec3>,
    /// The joints where the limb touched its hold (held there while it loads).
    q_touch: Vec<f64>,
    /// The joint angles where the limb was when the step missed its hold (held there).
    q_missed: Vec<f64>,
    /// When the landing started (step time, s), and the joints it holds.
    landing: Option<f64>,
    q_land: Vec<f64>,
    /// The search's joint targets (all coordinates; the limb's are the ones that move) and
    /// their rates.
    q_search: Vec<f64>,
    /// The break-away's pull (per newton along the old hold's normal, world), and scratch for
    /// working it out: the limb's joint-space inertia, then a factor's room and a solve's
    /// (the second also the swing PD's wanted accelerations, two per joint, each tick).
    break_dir: crate::math::Vec3,
    limb_inertia: Vec<f64>,
    limb_jac: Vec<f64>,
    v_search: Vec<f64>,
    /// When the search started (step time, s).
    search_from: Option<f64>,
    /// For measuring where the limb is, and for the search's targets.
    data: crate::data::Data,
    target: crate::data::Data,
    /// Its new hold (position, normal), and the normal and friction of the hold it leaves.
    hold: (crate::math::Vec3, crate::math::Vec3),
    /// The direction the limb is pressed on its new hold and searches along: the hold's
    /// inward normal, less its part into an obstacle the hold is on
    /// ([`with_environment`](Self::with_environment)).
    inward: crate::math::Vec3,
    /// The direction it comes down its final straight line, searches and retries along (its
    /// component along `inward` 1; [`touch_direction`], worked out as the swing starts:
    /// `inward` until then, and for a hold in a corner), the offset of that line's top from
    /// the move's (world: zero at the hold, growing with the height above it), and the joint
    /// offset that moves the limb there at the move's last sample.
    descend: crate::math::Vec3,
    tilt: crate::math::Vec3,
    q_tilt: Vec<f64>,
    /// How far off the obstacle a hold in a corner with it is aimed at (world; zero for
    /// other holds): [`CLEARANCE`] out of its surface, or further out from the swing's start
    /// ([`touch_offset`](Self::touch_offset)). And the joint offset that moves the
    /// limb there on the move's last sample (worked out as the swing starts), phased in over
    /// the swing.
    clear: crate::math::Vec3,
    q_clear: Vec<f64>,
    /// The normal of the obstacle a hold in a corner is on, and the hold's height over its
    /// surface (m): its clearance is [`CLEARANCE`] out of that surface, and further out where
    /// coming straight down there would slip ([`touch_offset`](Self::touch_offset)).
    corner_wall: Option<(crate::math::Vec3, f64)>,
    /// The chassis's offset from the plan's pose through the step (world;
    /// [`set_chassis_offset`](Self::set_chassis_offset)), and the joint offset on the move's
    /// last sample that brings the limb to its hold from there, phased in over the swing as
    /// the clearance is.
    chassis_offset: crate::math::Vec3,
    q_shift: Vec<f64>,
    from_normal: crate::math::Vec3,
    /// Where the hold it leaves is, and whether it is in a corner with an obstacle.
    from_position: crate::math::Vec3,
    from_corner: bool,
    from_friction: Option<f64>,
    /// The new hold's friction coefficient (as believed).
    to_friction: Option<f64>,
    /// The friction usage (sensed tangential over normal force, over the hold's μ) at which
    /// the unloading limb, if it senses its force, breaks away whatever its bound:
    /// [`BREAK_USAGE`] of the way from the force program's friction margin to the cone's edge.
    /// Its tangential force is then not falling with its normal force, and would soon leave
    /// the cone.
    break_usage: f64,
    /// The limb's own torques this tick (all coordinates; the limb's are the ones set), and
    /// room for working out their reaction on the chassis.
    dtau: Vec<f64>,
    ff_work: Vec<f64>,
    /// The unloading limb's friction usage at the last tick.
    last_usage: Option<f64>,
    phase: StepPhase,
}

impl std::fmt::Debug for StepController<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StepController")
            .field("phase", &self.phase)
            .finish()
    }
}

impl<'m> StepController<'m> {
    /// The step of `limb_move` from the stance on `contacts`, the chassis held on
    /// `trajectory` throughout, starting at time `start` (s). `settings` are the force
    /// programs' (their normal-force rows are added here).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the move's limb is not on its `from` hold in `contacts`,
    /// the move has fewer than two samples or samples of the wrong length, or a duration or
    /// gain is not finite and positive; as [`CfcController::new`].
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: &'m Model,
        holds: &HoldSet,
        contacts: &[Contact],
        limb_move: LimbMove,
        trajectory: Trajectory,
        gains: CfcGains,
        settings: &ProgramSettings,
        timing: StepTiming,
        start: f64,
    ) -> Result<StepController<'m>> {
        let tm = &timing;
        let values = [
            tm.unload,
            tm.swing,
            tm.load,
            tm.bandwidth,
            tm.damping,
            tm.reach,
            tm.touch,
            tm.search,
        ];
        if !values.iter().all(|v| v.is_finite() && *v > 0.0) || !start.is_finite() {
            return Err(Error::invalid(
                "step timing",
                format!("{timing:?} from {start} s (every one must be finite and > 0)"),
            ));
        }
        let i0 = contacts
            .iter()
            .position(|c| c.end_effector == limb_move.end_effector && c.hold == limb_move.from)
            .ok_or_else(|| {
                Error::invalid(
                    "step",
                    format!(
                        "{} is not on hold '{}' in the stance",
                        model.end_effector_name(limb_move.end_effector),
                        holds.get(limb_move.from).id
                    ),
                )
            })?;
        let mut next = contacts.to_vec();
        next[i0].hold = limb_move.to;
        let ps = ProgramSettings {
            normal_limits: true,
            ..settings.clone()
        };
        let before = CfcController::new(
            model,
            holds,
            contacts,
            trajectory.clone(),
            gains.clone(),
            &ps,
        )?;
        let gains_margin = gains.friction_margin;
        let step_base = *trajectory.start();
        let chassis = step_base.translation.vector;
        let mut after = CfcController::new(model, holds, &next, trajectory, gains, &ps)?;
        after.set_normal_limit(i0, Some(0.0))?;
        if limb_move.q.len() < 2 || limb_move.q.iter().any(|q| q.len() != model.nq()) {
            return Err(Error::invalid(
                "step limb move",
                format!(
                    "{} samples (at least 2 of {} joint coordinates each)",
                    limb_move.q.len(),
                    model.nq()
                ),
            ));
        }
        // The limb's own joints: those no other contact's limb moves.
        let mut others = vec![false; model.nq()];
        for c in contacts
            .iter()
            .filter(|c| c.end_effector != limb_move.end_effector)
        {
            let body = model.end_effectors()[c.end_effector.idx()].body;
            for (k, on) in model.chain_coordinates(body).into_iter().enumerate() {
                others[k] |= on;
            }
        }
        let body = model.end_effectors()[limb_move.end_effector.idx()].body;
        let joints: Vec<usize> = model
            .chain_coordinates(body)
            .into_iter()
            .enumerate()
            .filter_map(|(k, on)| (on && !others[k]).then_some(k))
            .collect();
        let hold = (
            holds.get(limb_move.to).position,
            holds.get(limb_move.to).normal,
        );
        let mut data = crate::data::Data::new(model);
        data.set_contact_normals([(limb_move.end_effector, holds.get(limb_move.to).normal)]);
        // The move's contact points as the step measures the limb: toward its new hold's
        // normal, where a foot's shapes meet that hold's plane (a plan's samples carry the
        // point of the limb's body, a sphere foot's a centimetre or two above the hold it
        // ends on, and the search and retries would then stop that much short).
        let mut limb_move = limb_move;
        let e = limb_move.end_effector.idx();
        for (k, q) in limb_move.q.iter().enumerate() {
            let placed = crate::kinematics::forward_kinematics(model, &mut data, &step_base, q);
            if let (Ok(()), Some(point)) = (placed, limb_move.points.get_mut(k)) {
                crate::kinematics::contact_positions(model, &mut data);
                *point = data.contact_positions[e];
            }
        }
        let from_normal = holds.get(limb_move.from).normal;
        let from_position = holds.get(limb_move.from).position;
        let from_friction = holds.get(limb_move.from).friction;
        let to_friction = holds.get(limb_move.to).friction;
        let descent = descent_timing(&limb_move.points, timing.swing);
        let end = limb_move.points[limb_move.points.len() - 1];
        let top = (end - limb_move.points[descent.0])
            .norm()
            .max(timing.search);
        let n1 = hold.1;
        let retry_offsets = retry_pattern(n1, chassis - hold.0)
            .or_else(|| retry_pattern(n1, n1.cross(&crate::math::Vec3::x())))
            .or_else(|| retry_pattern(n1, n1.cross(&crate::math::Vec3::y())))
            .unwrap_or([crate::math::Vec3::zeros(); RETRIES]);
        let nj = joints.len();
        Ok(StepController {
            model,
            before,
            after,
            index: i0,
            tmax: model.torque_limits(settings.torque_limit),
            limb_move,
            descent,
            top,
            retry_offsets,
            retry_count: RETRIES,
            joints,
            timing,
            start,
            load: None,
            break_start: None,
            swing_start: None,
            touched: None,
            missed: false,
            rebreaks: 0,
            last_point: None,
            q_from: vec![0.0; model.nq()],
            path_from: None,
            q_touch: vec![0.0; model.nq()],
            q_missed: vec![0.0; model.nq()],
            landing: None,
            q_land: vec![0.0; model.nq()],
            q_search: vec![0.0; model.nq()],
            break_dir: from_normal,
            limb_inertia: vec![0.0; nj * nj],
            limb_jac: vec![0.0; nj * (nj + 1)],
            v_search: vec![0.0; model.nq()],
            search_from: None,
            target: data.clone(),
            data,
            inward: -hold.1,
            descend: -hold.1,
            tilt: crate::math::Vec3::zeros(),
            q_tilt: vec![0.0; model.nq()],
            clear: crate::math::Vec3::zeros(),
            corner_wall: None,
            q_clear: vec![0.0; model.nq()],
            chassis_offset: crate::math::Vec3::zeros(),
            q_shift: vec![0.0; model.nq()],
            hold,
            from_normal,
            from_position,
            from_corner: false,
            from_friction,
            to_friction,
            break_usage: gains_margin + BREAK_USAGE * (1.0 - gains_margin),
            last_usage: None,
            dtau: vec![0.0; model.nq()],
            ff_work: vec![0.0; nj * nj + nj],
            phase: StepPhase::Unload,
        })
    }

    /// The chassis held `delta` (world) off the plan's pose through the step, and the limb's
    /// swing ending at `q_end` instead of the move's last sample (only the limb's own joints
    /// are read: where they reach its hold with the chassis there), the difference phased in
    /// over the swing. Set before the step starts ([`ClimbController`](super::ClimbController)
    /// adapting the chassis to the holds as found); a zero `delta` restores the plan's.
    /// Does not allocate.
    pub fn set_chassis_offset(&mut self, delta: crate::math::Vec3, q_end: &[f64]) {
        self.chassis_offset = delta;
        self.before.set_chassis_offset(delta, delta, 0.0, 0.0);
        self.after.set_chassis_offset(delta, delta, 0.0, 0.0);
        self.q_shift.fill(0.0);
        if delta != crate::math::Vec3::zeros() && q_end.len() == self.q_shift.len() {
            let last = &self.limb_move.q[self.limb_move.q.len() - 1];
            for &j in &self.joints {
                self.q_shift[j] = q_end[j] - last[j];
            }
        }
    }

    /// The chassis led from its offset ([`set_chassis_offset`](Self::set_chassis_offset)) to
    /// `to` off the plan's pose between times `t0` and `t1` (the time it is handed, s), on
    /// the new stance: a climb's last step, once loaded, back toward the plan's pose as far
    /// as the last stance holds. Does not allocate.
    pub fn return_to_plan(&mut self, to: crate::math::Vec3, t0: f64, t1: f64) {
        self.after
            .set_chassis_offset(self.chassis_offset, to, t0, t1);
    }

    /// Where the step is (after the last tick).
    pub fn phase(&self) -> StepPhase {
        self.phase
    }

    /// The step's limb move (its end effector, the holds it leaves and takes, its samples).
    pub fn limb_move(&self) -> &LimbMove {
        &self.limb_move
    }

    /// How far the limb's contact point was from where its new hold is believed at the last
    /// tick that measured it (m; `None` before the limb was first measured, at its
    /// break-away).
    pub fn distance_from_hold(&self) -> Option<f64> {
        self.last_point.map(|(p, _)| (p - self.hold.0).norm())
    }

    /// Where along the move's samples (a fractional index) the swing leads the limb at `t`
    /// (s from the swing's start): to the start of the move's final straight line by a
    /// smoothstep in time, a dwell there, and down the line by another ([`descent_timing`]).
    fn swing_index(&self, t: f64) -> f64 {
        let last = (self.limb_move.q.len() - 1) as f64;
        let (kv, f1, f2) = self.descent;
        let u = (t / self.timing.swing).clamp(0.0, 1.0);
        let smooth = |x: f64| x * x * (3.0 - 2.0 * x);
        if u < f1 {
            smooth(u / f1) * kv as f64
        } else if u < f2 {
            kv as f64
        } else {
            kv as f64 + smooth((u - f2) / (1.0 - f2)) * (last - kv as f64)
        }
    }

    /// The contact point the swing leads the limb through at `t` (s from the swing's start),
    /// as [`swing_target`](Self::swing_target) the joints.
    fn swing_point(&self, t: f64) -> crate::math::Vec3 {
        let p = &self.limb_move.points;
        let s = self.swing_index(t);
        let k = (s.floor() as usize).min(p.len() - 2);
        let share = self.clear_share(t);
        p[k] + (p[k + 1] - p[k]) * (s - k as f64)
            + self.clear * share
            + self.chassis_offset * (1.0 - share)
            + self.tilt * self.tilt_share(t)
    }

    /// How much of the [clearance](CLEARANCE) the swing has taken on at `t` (s from its
    /// start): a smoothstep from 0 to 1 over the swing.
    fn clear_share(&self, t: f64) -> f64 {
        let u = (t / self.timing.swing).clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    }

    /// Whether the limb, from joints `q`, can follow the path of a swing started over from
    /// `from` ([`path_point`](Self::path_point)) with the chassis at `base`: the path resolved
    /// by damped least squares at [`PATH_CHECKS`] points along it, each reached within
    /// [`PATH_TOLERANCE`] and with every joint inside its position limits. Leaves `q_search`
    /// at `q`, where the swing's targets start. Does not allocate.
    fn path_reachable(
        &mut self,
        base: &crate::math::Iso3,
        q: &[f64],
        from: crate::math::Vec3,
    ) -> bool {
        self.q_search.copy_from_slice(q);
        let reachable = (1..=PATH_CHECKS).all(|k| {
            let point = self.path_point(self.timing.swing * k as f64 / PATH_CHECKS as f64, from);
            self.reaches(base, point, 3, 0.0)
        });
        self.q_search.copy_from_slice(q);
        reachable
    }

    /// Where a swing started over leads the contact point at `t` (s from its start; world,
    /// m): the move's point ([`swing_point`](Self::swing_point)) plus the start's
    /// offset from it and a lift of [`REBREAK_LIFT`] along the old hold's normal, both faded
    /// out over the swing (the lift phased in first over its own time).
    fn path_point(&self, t: f64, from: crate::math::Vec3) -> crate::math::Vec3 {
        let fade = 1.0 - self.clear_share(t);
        let r = (t / REBREAK_LIFT.1).clamp(0.0, 1.0);
        let lift = r * r * (3.0 - 2.0 * r) * REBREAK_LIFT.0;
        self.swing_point(t) + (from + self.from_normal * lift) * fade
    }

    /// `(J·Jᵀ + λ²·I)⁻¹` of the limb's columns of the contact Jacobian in `data` (the
    /// damped least squares of its joint motion; λ = 1 cm keeps it regular at full stretch,
    /// where a line runs out of reach: the targets then come to rest, not run away).
    fn damped_inverse(&self, data: &crate::data::Data) -> Option<nalgebra::Matrix3<f64>> {
        let mut a = nalgebra::Matrix3::identity() * 1e-4;
        for &j in &self.joints {
            let c = self.column(data, j);
            a += c * c.transpose();
        }
        a.try_inverse()
    }

    /// Joint `j`'s column of the contact Jacobian in `data` (world).
    fn column(&self, data: &crate::data::Data, j: usize) -> crate::math::Vec3 {
        let jac = &data.contact_jacobians[self.limb_move.end_effector.idx()];
        let off = self.model.joint_offset();
        crate::math::Vec3::new(jac[(0, off + j)], jac[(1, off + j)], jac[(2, off + j)])
    }

    /// The joint offset that moves the contact point by `clear` at the move's last sample
    /// (damped least squares over the limb's joints, the chassis at `base`), into `q_clear`.
    /// Does not allocate.
    fn clearance_offset(&mut self, base: &crate::math::Iso3) {
        self.q_clear.fill(0.0);
        if self.clear == crate::math::Vec3::zeros() {
            return;
        }
        let m = self.model;
        let last = self.limb_move.q.len() - 1;
        let q = &self.limb_move.q[last];
        if crate::kinematics::forward_kinematics(m, &mut self.target, base, q).is_err() {
            return;
        }
        crate::kinematics::contact_jacobians(m, &mut self.target);
        let Some(inv) = self.damped_inverse(&self.target) else {
            return;
        };
        let y = inv * self.clear;
        for &j in &self.joints {
            self.q_clear[j] = self.column(&self.target, j).dot(&y);
        }
    }

    /// How the limb comes down onto its hold, worked out as its swing starts with the chassis
    /// at `base` (a velocity `v` of its contact point is stopped there by an impulse
    /// `−G⁻¹·v`, `G` its [mobility](limb_mobility) in its posture: that impulse, not the
    /// speed, decides whether it sticks as it touches):
    /// - a hold in a corner with an obstacle is aimed at the least distance out of the
    ///   obstacle, from [`CLEARANCE`] to [`AIM_MAX`] by millimetres, at which the impulse of
    ///   coming straight down `inward` is within [`TOUCH_CONE`] of the hold's cone (the posture
    ///   there by damped least squares from the move's last sample), or at the one where it is
    ///   least off the normal; into `clear`;
    /// - another is come down on along [`touch_direction`] at the move's last sample, into
    ///   `descend`, with its final straight line's top offset by `tilt` (in joints `q_tilt`).
    ///
    /// Of unknown friction, a hold is aimed at as [`with_environment`](Self::with_environment)
    /// set and come down on along `inward`. Does not allocate.
    fn touch_offset(&mut self, base: &crate::math::Iso3) {
        use crate::math::Vec3;
        self.clear = self.corner_wall.map_or(Vec3::zeros(), |(wall, height)| {
            wall * (CLEARANCE - height).max(0.0)
        });
        self.descend = self.inward;
        self.tilt = Vec3::zeros();
        self.q_tilt.fill(0.0);
        let Some(mu) = self.to_friction else {
            return;
        };
        let m = self.model;
        let last = self.limb_move.q.len() - 1;
        let end = self.limb_move.points[last];
        let n = self.hold.1;
        let inward = self.inward;
        // How far off the hold's normal the impulse of coming straight down `inward` is, in
        // the posture of `self.target` (rad).
        let off_normal = |s: &mut Self| -> Option<f64> {
            let f = -(s.target_mobility()?.try_inverse()? * inward);
            let fnrm = n.dot(&f);
            let angle = (f - n * fnrm).norm().atan2(fnrm);
            angle.is_finite().then_some(angle)
        };
        if let Some((wall, height)) = self.corner_wall {
            let within = (TOUCH_CONE * mu).atan();
            let mut best: Option<(f64, Vec3)> = None;
            let steps = ((AIM_MAX - CLEARANCE) / 1e-3).round() as usize;
            for k in 0..=steps {
                let clear = wall * (CLEARANCE + k as f64 * 1e-3 - height).max(0.0);
                // (The posture there: damped-least-squares steps from the move's last sample,
                // in `q_search`, which the swing sets before it uses. Aimed further out than
                // CLEARANCE only where the limb reaches, with its joints AIM_LIMIT_MARGIN inside
                // their limits, both that point and the top of its retries above it: a limb
                // near the end of its reach, aimed out, could not rise above a hold higher than
                // believed again.)
                self.q_search.copy_from_slice(&self.limb_move.q[last]);
                let top_reached = k == 0
                    || self.reaches(
                        base,
                        end + clear + n * self.top,
                        AIM_STEPS,
                        AIM_LIMIT_MARGIN,
                    );
                let reached = self.reaches(base, end + clear, AIM_STEPS, AIM_LIMIT_MARGIN);
                if k > 0 && !(top_reached && reached) {
                    continue;
                }
                let Some(angle) = off_normal(self) else {
                    continue;
                };
                if best.is_none_or(|(a, _)| angle < a) {
                    best = Some((angle, clear));
                }
                if angle <= within {
                    best = Some((angle, clear));
                    break;
                }
            }
            self.v_search.fill(0.0);
            if let Some((_, clear)) = best {
                self.clear = clear;
            }
            return;
        }
        let q = &self.limb_move.q[last];
        if crate::kinematics::forward_kinematics(m, &mut self.target, base, q).is_err() {
            return;
        }
        let Some(g) = self.target_mobility() else {
            return;
        };
        let d = touch_direction(&g, inward, n, mu);
        if !d.iter().all(|x| x.is_finite()) {
            return;
        }
        self.descend = d;
        let kv = self.descent.0;
        if kv == 0 {
            return;
        }
        let points = &self.limb_move.points;
        let length = (points[last] - points[kv]).norm();
        self.tilt = (inward - d) * length;
        let Some(inv) = self.damped_inverse(&self.target) else {
            return;
        };
        let y = inv * self.tilt;
        for &j in &self.joints {
            self.q_tilt[j] = self.column(&self.target, j).dot(&y);
        }
    }

    /// The [mobility](limb_mobility) of the limb's contact point in the posture `target` is
    /// placed in (its contact Jacobians and mass matrix worked out here). Does not allocate.
    fn target_mobility(&mut self) -> Option<crate::math::Mat3> {
        let m = self.model;
        crate::kinematics::contact_jacobians(m, &mut self.target);
        crate::dynamics::mass_matrix(m, &mut self.target);
        limb_mobility(
            m,
            &self.target,
            &self.joints,
            self.limb_move.end_effector.idx(),
            &mut self.limb_inertia,
            &mut self.limb_jac,
        )
    }

    /// Whether the limb reaches `point` from the joints in `q_search` (left where it gets):
    /// within [`PATH_TOLERANCE`] after `steps` damped-least-squares steps
    /// ([`search_targets`](Self::search_targets)), its joints `margin` inside their limits.
    /// Leaves `target` placed there. Does not allocate.
    fn reaches(
        &mut self,
        base: &crate::math::Iso3,
        point: crate::math::Vec3,
        steps: usize,
        margin: f64,
    ) -> bool {
        let m = self.model;
        let e = self.limb_move.end_effector.idx();
        for _ in 0..steps {
            self.search_targets(base, point, crate::math::Vec3::zeros());
        }
        let inside = self.joints.iter().all(|&j| {
            let (lo, hi) = m.coordinate_limits(j, margin);
            (lo..=hi).contains(&self.q_search[j])
        });
        let placed =
            crate::kinematics::forward_kinematics(m, &mut self.target, base, &self.q_search)
                .is_ok();
        crate::kinematics::contact_positions(m, &mut self.target);
        inside && placed && (self.target.contact_positions[e] - point).norm() <= PATH_TOLERANCE
    }

    /// How much of the [tilt](Self::touch_offset) of its final straight line the swing has
    /// taken on at `t` (s from its start): growing with the move's samples to the line's top,
    /// all of it through the dwell there, and down the line in proportion to the height left.
    fn tilt_share(&self, t: f64) -> f64 {
        let (kv, _, _) = self.descent;
        let last = (self.limb_move.q.len() - 1) as f64;
        if kv == 0 || last <= kv as f64 {
            return 0.0;
        }
        let s = self.swing_index(t);
        let kv = kv as f64;
        if s <= kv {
            s / kv
        } else {
            (last - s) / (last - kv)
        }
    }

    /// The joint coordinate `out_index` the swing leads the limb through at `t` (s from the
    /// swing's start): the move's samples at even spacing, timed by
    /// [`swing_index`](Self::swing_index).
    fn swing_target(&self, t: f64, out_index: usize) -> f64 {
        let q = &self.limb_move.q;
        let s = self.swing_index(t);
        let k = (s.floor() as usize).min(q.len() - 2);
        let f = s - k as f64;
        q[k][out_index]
            + (q[k + 1][out_index] - q[k][out_index]) * f
            + (self.q_clear[out_index] + self.q_shift[out_index]) * self.clear_share(t)
            + self.q_tilt[out_index] * self.tilt_share(t)
    }
}

impl StepController<'_> {
    /// The search's steady speed (m/s): its length within the `reach` left after the landing.
    fn search_speed(&self) -> f64 {
        let tm = &self.timing;
        tm.search / (tm.reach - tm.load - 0.5 * SEARCH_RAMP).max(SEARCH_RAMP)
    }

    /// How far past the believed hold the search has led the contact point `tau` s into it,
    /// and how fast (m, m/s): speeding up over [`SEARCH_RAMP`], then steady, up to
    /// [`search`](StepTiming::search).
    fn search_depth(&self, tau: f64) -> (f64, f64) {
        let length = self.timing.search;
        let speed = self.search_speed();
        let (d, v) = if tau < SEARCH_RAMP {
            (
                speed * tau * tau / (2.0 * SEARCH_RAMP),
                speed * tau / SEARCH_RAMP,
            )
        } else {
            (speed * (tau - 0.5 * SEARCH_RAMP), speed)
        };
        if d >= length {
            (length, 0.0)
        } else {
            (d.max(0.0), v.max(0.0))
        }
    }

    /// The step in the environment `env`: its retries out of the nearest obstacle's surface
    /// (off the wall the hold is on, rather than toward the chassis), to either side, and
    /// into it, and only those whose line is clear of every obstacle from
    /// the top of the move's final straight line (at least the search's length) above the
    /// believed hold down to its surface: not into the wall. A hold on an obstacle's surface
    /// is aimed at `CLEARANCE` (2 mm) out of it, and pressed on
    /// and searched for along its inward normal less the part into the obstacle.
    pub fn with_environment(mut self, env: &crate::collision::Environment) -> Self {
        let (at, n) = self.hold;
        let end = self.limb_move.points[self.limb_move.points.len() - 1];
        let top = self.top;
        // Looked for from just off the hold, on the robot's side (as a lift-off's direction).
        let side = self.retry_offsets[0] / RETRY_OFFSET;
        if let Some(offsets) = env
            .away_from_nearest(&(at + n * 0.005 + side * 0.005))
            .and_then(|w| retry_pattern(n, w))
        {
            self.retry_offsets = offsets;
        }
        let mut kept = 0;
        for k in 0..self.retry_count {
            let o = self.retry_offsets[k];
            // (Its part past the believed surface is into the hold's own support, and a
            // ledge's runs into the wall behind it: judged from the surface up.)
            let clear = [top, 0.0]
                .iter()
                .all(|s| !env.inside(&(end + o + n * *s), 1e-3));
            if clear {
                self.retry_offsets[kept] = o;
                kept += 1;
            }
        }
        self.retry_count = kept;
        (self.inward, self.clear, self.corner_wall) = corner(env, at, n);
        self.from_corner =
            corner(env, self.from_position, self.from_normal).1 != crate::math::Vec3::zeros();
        self
    }

    /// Where the search leads the contact point `tau` s into it, how fast (m, m/s), and
    /// whether it is over (then at its last point, still): first on past the move's end along
    /// the hold's inward normal ([`search_depth`](Self::search_depth)) until the step's
    /// `reach` is up, then [`RETRIES`] times back up, across and down again beside it, each
    /// leg by a smoothstep.
    fn search_point(&self, tau: f64) -> (crate::math::Vec3, crate::math::Vec3, bool) {
        use crate::math::Vec3;
        let tm = &self.timing;
        let d = self.descend;
        let end = self.limb_move.points[self.limb_move.points.len() - 1] + self.clear;
        let first = (tm.reach - tm.load).max(SEARCH_RAMP);
        if tau < first {
            let (depth, speed) = self.search_depth(tau);
            return (end + d * depth, d * speed, false);
        }
        let mut tau = tau - first;
        let mut last = end + d * tm.search;
        for k in 1..=self.retry_count {
            for (a, b, d) in self.retry_legs(k) {
                if tau < d {
                    let u = tau / d;
                    let (s, ds) = (u * u * (3.0 - 2.0 * u), 6.0 * u * (1.0 - u) / d);
                    return (a + (b - a) * s, (b - a) * ds, false);
                }
                tau -= d;
                last = b;
            }
        }
        (last, Vec3::zeros(), true)
    }

    /// Retry `k`'s (from 1 to `retry_count`) three legs: from where the last search ended
    /// back up the normal to [`top`](Self::top) above the believed hold, across to
    /// [`RETRY_OFFSET`] beside it, and down past it, each `(from, to, duration)`.
    fn retry_legs(&self, k: usize) -> [(crate::math::Vec3, crate::math::Vec3, f64); 3] {
        let tm = &self.timing;
        let (_, n) = self.hold;
        let end = self.limb_move.points[self.limb_move.points.len() - 1] + self.clear;
        let speed = self.search_speed();
        let offset = |k: usize| match k {
            0 => crate::math::Vec3::zeros(),
            k => self.retry_offsets[k - 1],
        };
        let (o0, o1) = (offset(k - 1), offset(k));
        // (Down along the direction it comes down onto the hold, and back up the same line:
        // along the normal when that is not turned.)
        let down = self.descend * tm.search;
        let up = (n - (self.descend - self.inward)) * self.top;
        [
            (end + o0 + down, end + o0 + up, RETRY_SPEED),
            (end + o0 + up, end + o1 + up, RETRY_SPEED),
            (end + o1 + up, end + o1 + down, speed),
        ]
        .map(|(a, b, v)| (a, b, ((b - a).norm() / v).max(SEARCH_RAMP)))
    }

    /// How long all the retries take, when a limb that senses its forces finds its hold in
    /// none (s): the most a step can run past its `reach`.
    pub fn retries_time(&self) -> f64 {
        (1..=self.retry_count)
            .flat_map(|k| self.retry_legs(k))
            .map(|(_, _, d)| d)
            .sum()
    }

    /// When the limb was loaded on its new hold (the time it is handed, s): where its step
    /// reaches its hold phase, once it has touched.
    pub fn loaded_at(&self) -> Option<f64> {
        self.touched
            .map(|(t1, _)| self.start + t1 + self.timing.load)
    }

    /// One damped-least-squares step of the search's joint targets toward the contact point
    /// `point`, and their rates for the point moving at `velocity` (the limb's joints only;
    /// no allocation): a line resolved into joint targets, which the joints' PD follows with
    /// the rates fed forward. The targets are the chassis's measured pose's.
    fn search_targets(
        &mut self,
        base: &crate::math::Iso3,
        point: crate::math::Vec3,
        velocity: crate::math::Vec3,
    ) {
        let m = self.model;
        if crate::kinematics::forward_kinematics(m, &mut self.target, base, &self.q_search).is_err()
        {
            return;
        }
        crate::kinematics::contact_jacobians(m, &mut self.target);
        let e = self.limb_move.end_effector.idx();
        let err = point - self.target.contact_positions[e];
        let Some(inv) = self.damped_inverse(&self.target) else {
            return;
        };
        let (y, w) = (inv * err, inv * velocity);
        for &j in &self.joints {
            let c = self.column(&self.target, j);
            self.q_search[j] += c.dot(&y);
            self.v_search[j] = c.dot(&w);
        }
    }

    /// The least inertia a searching joint's PD gains are scaled by: a tenth of the limb's
    /// largest joint inertia `M_jj` (needs the measurement). Led down a line with nothing to
    /// press on, Lemur's wrist, of a hundredth of its shoulder's inertia, yielded a radian to
    /// a hundredth of a newton-metre of unmodelled torque and ran away. (Not on the swing:
    /// there the stiffer wrist met its hold at an angle, and the fingers slipped as they
    /// touched.)
    fn stiffness_floor(&self) -> f64 {
        let off = self.model.joint_offset();
        0.1 * self
            .joints
            .iter()
            .map(|&j| self.data.mass_matrix[(off + j, off + j)])
            .fold(0.0, f64::max)
    }

    /// `τ += Jᵀ·f` on the limb's joints (`f` at its contact point, world; needs the
    /// measurement's contact Jacobians).
    /// The force (per newton along the old hold's normal `n`) that pulls the limb's contact
    /// point straight off along `n`: through the limb's own joints a force `f` accelerates the
    /// point by `G·f`, `G = J·M⁻¹·Jᵀ` over those joints, uneven for a light wrist, so pulled
    /// along `n` it would go off sideways (into the wall); `G⁻¹n / (nᵀG⁻¹n)` goes along `n`.
    /// `n` itself when `G` cannot be inverted. Needs the mass matrix and the contact
    /// Jacobians of this tick. Does not allocate.
    fn pull_direction(&mut self) -> crate::math::Vec3 {
        let n = self.from_normal;
        let e = self.limb_move.end_effector.idx();
        let g = limb_mobility(
            self.model,
            &self.data,
            &self.joints,
            e,
            &mut self.limb_inertia,
            &mut self.limb_jac,
        );
        match g.and_then(|g| g.try_inverse()) {
            Some(gi) => {
                let d = gi * n;
                let along = n.dot(&d);
                if along > 1e-12 && d.iter().all(|x| x.is_finite()) {
                    d / along
                } else {
                    n
                }
            }
            None => n,
        }
    }

    fn push(&self, f: &crate::math::Vec3, tau: &mut [f64]) {
        let e = self.limb_move.end_effector.idx();
        let jac = &self.data.contact_jacobians[e];
        let off = self.model.joint_offset();
        for &j in &self.joints {
            tau[j] += jac[(0, off + j)] * f.x + jac[(1, off + j)] * f.y + jac[(2, off + j)] * f.z;
        }
    }
}

impl Controller for StepController<'_> {
    fn name(&self) -> &'static str {
        "cfc-step"
    }

    fn step(&mut self, state: &State, cmd: &mut Command) {
        if !state.is_valid(self.model.nq(), self.model.nv()) {
            // CFC's own handling of a state it cannot act on (the last good torques).
            self.before.step(state, cmd);
            return;
        }
        let t = state.time - self.start;
        let tm = self.timing;
        let i = self.index;
        let e = self.limb_move.end_effector.idx();
        let (at, n) = self.hold;
        // The load it carries when the unloading starts, as the program plans it.
        let load = match self.load {
            Some(f) => f,
            None => {
                self.before.step(state, cmd);
                let f = self.before.planned_force(i).norm();
                self.load = Some(f);
                f
            }
        };
        let share = (1.0 - t / tm.unload).clamp(0.0, 1.0);
        // The robot senses its contact forces: it touches by force, and searches.
        let sensed = state.forces.len() == self.model.end_effectors().len();
        // Broken away, or breaking away now: its bound down to BREAK_LOAD, or its sensed force
        // near the edge of its cone.
        let usage = match (sensed, self.from_friction) {
            (true, Some(mu)) if mu > 0.0 => {
                let f = state.forces[e];
                let fnrm = f.dot(&self.from_normal);
                let ft = (f - self.from_normal * fnrm).norm();
                if fnrm > 0.0 {
                    ft / (mu * fnrm)
                } else {
                    0.0
                }
            }
            _ => 0.0,
        };
        let bound = load * share;
        // (Where the usage will be by the next tick, at its rate of the last: a usage that
        // climbs by a tenth a tick would slide before the tick after it is read over the
        // mark.)
        let rising = match self.last_usage {
            Some(u) => (usage - u).max(0.0),
            _ => 0.0,
        };
        self.last_usage = Some(usage);
        let moving = self.break_start.is_some()
            || bound <= BREAK_LOAD
            || t >= tm.unload
            || (t > 0.0 && usage + rising >= self.break_usage);
        // From the break-away on: where the limb is, its Jacobian and its joints' inertias.
        let measured = moving
            && crate::kinematics::forward_kinematics(
                self.model,
                &mut self.data,
                &state.base,
                &state.q,
            )
            .is_ok();
        if measured {
            crate::kinematics::contact_jacobians(self.model, &mut self.data);
            crate::dynamics::mass_matrix(self.model, &mut self.data);
            let p = self.data.contact_positions[e];
            if self.break_start.is_none() {
                // (Off a hold in a corner, straight along its normal: the obstacle stops the
                // sideways start the limb's inertia gives it, and the lateral force of the
                // shaped pull would be the hold's to resist, stuck as it still is.)
                self.break_dir = if self.from_corner {
                    self.from_normal
                } else {
                    self.pull_direction()
                };
            }
            let (tb, p0, _) = *self.break_start.get_or_insert((t, p, bound + BREAK_FORCE));
            if self.swing_start.is_none()
                && (self.from_normal.dot(&(p - p0)) >= BREAK_DISTANCE || t - tb >= BREAK_TIME)
            {
                self.swing_start = Some(t);
                self.touch_offset(&state.base);
                self.clearance_offset(&state.base);
            }
            // Back on the hold it left, early in the swing (a lagging limb fallen back onto it,
            // pressed there by its swing's targets while the force program counts it free):
            // felt, by a force that hold could give near it, it breaks away again.
            if let (true, Some(t0), None, None) =
                (sensed, self.swing_start, self.touched, self.landing)
            {
                let on_old = t - t0 < 0.5 * tm.swing
                    && held_by(&state.forces[e], &self.from_normal, self.from_friction)
                    && (p - self.from_position).norm() <= REBREAK_NEAR;
                if on_old && self.rebreaks < REBREAKS {
                    self.rebreaks += 1;
                    self.break_start = Some((t, p, BREAK_FORCE));
                    self.swing_start = None;
                }
            }
            if let (Some(t0), None) = (self.swing_start, self.touched) {
                let ts = t - t0;
                let found = if sensed {
                    // Pressed on something, near where the hold should be, by a force the hold
                    // could give (inside its cone: not a wall the limb slides along).
                    let pressed = ts >= 0.5 * tm.swing
                        && held_by(&state.forces[e], &n, self.to_friction)
                        && (p - at - self.clear).norm() <= 2.0 * tm.search;
                    if !pressed && self.landing.is_none() && ts >= tm.swing {
                        // The swing done and nothing felt: land where it ends, pressed on.
                        self.landing = Some(t);
                        self.q_land.copy_from_slice(&state.q);
                        for &j in &self.joints {
                            self.q_land[j] = match self.path_from {
                                Some(_) => self.q_search[j],
                                None => self.swing_target(tm.swing, j),
                            };
                        }
                    } else if let (false, Some(tl), None) =
                        (pressed, self.landing, self.search_from)
                    {
                        // Landed and still nothing: search on past it.
                        if t - tl >= tm.load {
                            self.search_from = Some(t);
                            self.q_search.copy_from_slice(&self.q_land);
                        }
                    }
                    pressed
                } else {
                    // Measured on it once the swing has brought it there, not in passing; or
                    // stopped short of it by a hold that is nearer than believed: near the
                    // swing's end, hardly moving while its target moves on, and behind it.
                    let target = self.swing_point(ts);
                    let target_speed = (target - self.swing_point(ts - 0.01)).norm() / 0.01;
                    let speed = match self.last_point {
                        Some((p1, t1)) if state.time > t1 => (p - p1).norm() / (state.time - t1),
                        _ => f64::INFINITY,
                    };
                    let stopped = ts >= 0.8 * tm.swing
                        && target_speed > STOPPED_SPEED
                        && speed < 0.2 * target_speed
                        && (target - p).norm() > STOPPED_LAG;
                    (ts >= 0.9 * tm.swing && (p - at - self.clear).norm() <= tm.touch) || stopped
                };
                if found {
                    self.touched = Some((t, p));
                    self.q_touch.copy_from_slice(&state.q);
                }
            }
            self.last_point = Some((p, state.time));
            // Pressed on, it sinks through where it touched: nothing holds it there.
            if let Some((_, p1)) = self.touched {
                if n.dot(&(p - p1)) < -2.0 * tm.touch {
                    self.missed = true;
                }
            }
        }
        let swing_end = self.swing_start.map(|t0| t0 + tm.swing);
        // Where the search (or a retry) leads the limb this tick, once it has started; feeling
        // for the hold still while it is not over (retries only when it can feel).
        let search = self.search_from.map(|t2| (t2, self.search_point(t - t2)));
        let searching = sensed && search.is_some_and(|(_, (_, _, over))| !over);
        let was = self.phase;
        self.phase = match (self.touched, swing_end) {
            _ if self.missed => StepPhase::Missed,
            (Some((t1, _)), _) if t < t1 + tm.load => StepPhase::Load,
            (Some(_), _) => StepPhase::Hold,
            (None, None) => StepPhase::Unload,
            (None, Some(te)) if t < te + tm.reach || searching => StepPhase::Swing,
            (None, Some(_)) => StepPhase::Missed,
        };
        if self.phase == StepPhase::Missed && was != StepPhase::Missed {
            self.q_missed.copy_from_slice(&state.q);
        }
        // The limb's own torques first (a PD and a force at its contact point, below), and
        // the wrench that moving the limb by them asks of the holds the chassis is on: fed
        // forward to the force program, so that the others are loaded for it.
        let limb = measured && self.phase != StepPhase::Hold;
        let mut reaction = [0.0; 6];
        if limb {
            // The limb's joints, about the program's torques (which carry the limb's weight): a
            // PD toward their targets (with rates), its stiffness times `weight`; and `force` at
            // the contact point.
            let off = self.model.joint_offset();
            let (w, z) = (tm.bandwidth, tm.damping);
            let ts = self.swing_start.map_or(0.0, |t0| t - t0);
            if self.phase == StepPhase::Swing && self.swing_start == Some(t) {
                // The swing's first tick: how far the limb is from the move's first sample (the
                // chassis is never exactly where the plan put it), an offset that fades out over
                // the swing, so that the limb leaves its hold from where it is instead of being
                // pushed along it to where the plan thought it was.
                for &j in &self.joints {
                    self.q_from[j] = state.q[j] - self.limb_move.q[0][j];
                }
                // Started over: followed in space from where it is now (its joints in
                // `q_search`, led each tick by damped least squares).
                // (Only where that path can be followed within the joints' limits: a limb
                // in another branch of its inverse kinematics than the plan's may not.)
                self.path_from = None;
                if self.rebreaks > 0 {
                    self.v_search.fill(0.0);
                    let from = self.data.contact_positions[e] - self.swing_point(0.0);
                    if self.path_reachable(&state.base, &state.q, from) {
                        self.path_from = Some(from);
                    }
                }
            }
            #[derive(Clone, Copy)]
            enum Target {
                Here,
                Missed,
                Touch,
                Land,
                Search,
                Swing,
                Path,
            }
            let (target, weight, force) = match self.phase {
                // Breaking away: pulled off along the normal, only damped.
                StepPhase::Unload => (
                    Target::Here,
                    0.0,
                    self.break_dir * self.break_start.map_or(0.0, |(_, _, f)| f),
                ),
                // Held where it touched (without force sensing, where it was led, which it may not
                // have reached), the press handed over to the program.
                StepPhase::Load => {
                    let t1 = self.touched.map_or(t, |(t1, _)| t1);
                    let share = ((t - t1) / tm.load).clamp(0.0, 1.0);
                    let to = if sensed { Target::Touch } else { Target::Swing };
                    (to, 1.0 - share, self.inward * PRESS_FORCE * (1.0 - share))
                }
                // Missed: held in its joints where it was when it missed (as the chassis moves,
                // the limb moves with it). Held at a point of the world instead, the limb's stiff
                // search gains pushed back on a chassis that had to move, and a three-limb stance
                // rocked for minutes, slipping at every swing.
                StepPhase::Missed => (Target::Missed, 1.0, crate::math::Vec3::zeros()),
                _ if search.is_some() => {
                    // Searching.
                    let zero = crate::math::Vec3::zeros();
                    let (t2, (point, velocity, _)) = search.unwrap_or((t, (zero, zero, true)));
                    self.search_targets(&state.base, point, velocity);
                    // (The landing's press fading out: pressed on and led down a line, the limb
                    // would be pushed centimetres ahead of it.)
                    let press = PRESS_FORCE * (1.0 - (t - t2) / SEARCH_RAMP).clamp(0.0, 1.0);
                    (Target::Search, 1.0, self.inward * press)
                }
                _ if self.landing.is_some() => {
                    // Landing: held at the swing's end, the press ramped in.
                    let tl = self.landing.unwrap_or(t);
                    let r = ((t - tl) / tm.load).clamp(0.0, 1.0);
                    (Target::Land, 1.0, self.inward * PRESS_FORCE * r)
                }
                _ => match self.path_from {
                    Some(from) => {
                        let point = self.path_point(ts, from);
                        let velocity = (self.path_point(ts + 0.01, from) - point) / 0.01;
                        self.search_targets(&state.base, point, velocity);
                        (Target::Path, 1.0, crate::math::Vec3::zeros())
                    }
                    None => (Target::Swing, 1.0, crate::math::Vec3::zeros()),
                },
            };
            let u = (ts / tm.swing).clamp(0.0, 1.0);
            let fade = 1.0 - u * u * (3.0 - 2.0 * u);
            // Each joint's wanted acceleration, `ω²·e + 2ζω·ė` (searching, the line's rates fed
            // forward), times the limb's own block of the mass matrix (the chassis and the other
            // limbs held: they are on their holds), so that the limb follows as decoupled
            // second-order systems whatever its posture. (Each joint's gain scaled by its own
            // inertia alone, a light wrist's error was left to a gain that could not hold it while
            // the heavier joints' motion dragged it: a limb kicked at its break-away fell back
            // onto the hold it had left.) Searching, each joint's stiffness is that of an inertia
            // at least the floor's, its damping critical for its own inertia (a stiffer hold against
            // the press).
            let floor = self.stiffness_floor();
            // (The scratch taken out for the loop, and put back: no allocation.)
            let mut acc = std::mem::take(&mut self.limb_jac);
            let mut dtau = std::mem::take(&mut self.dtau);
            dtau.fill(0.0);
            for (c, &j) in self.joints.iter().enumerate() {
                let (q, rate) = match target {
                    Target::Here => (state.q[j], 0.0),
                    Target::Missed => (self.q_missed[j], 0.0),
                    Target::Touch => (self.q_touch[j], 0.0),
                    Target::Land => (self.q_land[j], 0.0),
                    Target::Search => (self.q_search[j], self.v_search[j]),
                    Target::Swing => (self.swing_target(ts, j) + self.q_from[j] * fade, 0.0),
                    Target::Path => (self.q_search[j], self.v_search[j]),
                };
                acc[2 * c] = weight * w * w * (q - state.q[j]);
                acc[2 * c + 1] = 2.0 * z * w * (rate - state.v[off + j]);
            }
            for (r, &jr) in self.joints.iter().enumerate() {
                let mut tau = 0.0;
                for (c, &jc) in self.joints.iter().enumerate() {
                    let m = self.data.mass_matrix[(off + jr, off + jc)];
                    let (ms, md) = if r == c && matches!(target, Target::Search) {
                        (m.max(floor), (m.max(floor) * m).sqrt())
                    } else {
                        (m, m)
                    };
                    tau += ms * acc[2 * c] + md * acc[2 * c + 1];
                }
                dtau[jr] += tau;
            }
            self.limb_jac = acc;
            self.push(&force, &mut dtau);
            // (Loading too: its press, fading, then pushes on the new hold, and the chassis
            // feels the hold's push back through the light limb much as it felt the limb's
            // acceleration; the reaction fades with it instead of stopping at the touch.)
            crate::dynamics::held_reaction(
                self.model,
                &self.data,
                &self.joints,
                &dtau,
                &mut self.ff_work,
                &mut reaction,
            );
            self.dtau = dtau;
        }
        self.before.set_feedforward(&reaction);
        self.after.set_feedforward(&reaction);
        match self.phase {
            StepPhase::Unload | StepPhase::Swing | StepPhase::Missed => {
                // Broken away, it carries nothing. A bound set on a contact it has is never
                // an error.
                let bound = if moving { 0.0 } else { bound };
                let _ = self.before.set_normal_limit(i, Some(bound));
                self.before.step(state, cmd);
            }
            StepPhase::Load | StepPhase::Hold => {
                let t1 = self.touched.map_or(t, |(t1, _)| t1);
                let share = ((t - t1) / tm.load).clamp(0.0, 1.0);
                let limit = if self.phase == StepPhase::Hold {
                    None
                } else {
                    Some(load.max(1.0) * share)
                };
                let _ = self.after.set_normal_limit(i, limit);
                self.after.step(state, cmd);
            }
        }
        if !limb {
            return;
        }
        for &j in &self.joints {
            cmd.tau[j] += self.dtau[j];
        }
        for &j in &self.joints {
            let tau = cmd.tau[j];
            // Within the motors' limits, as every command.
            cmd.tau[j] = match self.tmax[j] {
                Some(l) => tau.clamp(-l, l),
                None => tau,
            };
            cmd.demand[j] = tau;
        }
    }
}

/// Whether the sensed force `f` is one a hold with normal `n` and friction `mu` (unknown:
/// any) could give: above [`TOUCH_FORCE`] along `n` and inside its cone (not a wall the limb
/// slides along).
fn held_by(f: &crate::math::Vec3, n: &crate::math::Vec3, mu: Option<f64>) -> bool {
    let fnrm = f.dot(n);
    fnrm > TOUCH_FORCE && mu.is_none_or(|mu| (f - n * fnrm).norm() <= mu * fnrm)
}

/// The direction a limb is pressed on a hold at `at` with normal `n`, and searches along, in
/// `env`: the inward normal `−n`, less its part into the obstacle whose surface the hold is
/// on (within [`CORNER`]): a ledge tilted out of a wall is pressed on down the wall, not into
/// it, where the wall would take the push and, through a light wrist's uneven inertia, turn
/// it sideways. `−n` for a hold facing out of the obstacle itself (within 18°), or away from
/// every obstacle.
///
/// And where such a hold is aimed at: [`CLEARANCE`] out of the obstacle's surface (zero
/// elsewhere). A limb led exactly along the surface to a hold on it meets the surface first,
/// slides down it, and reaches the hold moving along the hold with nothing to stop it but
/// the hold's friction. (The swing aims further out when coming straight down there would
/// slip: [`StepController`]'s touch-down.) And the obstacle's normal there and the hold's
/// height over its surface, for a hold in a corner.
#[allow(clippy::type_complexity)]
fn corner(
    env: &crate::collision::Environment,
    at: crate::math::Vec3,
    n: crate::math::Vec3,
) -> (
    crate::math::Vec3,
    crate::math::Vec3,
    Option<(crate::math::Vec3, f64)>,
) {
    let none = (-n, crate::math::Vec3::zeros(), None);
    let Some((_, d, _, nw)) = env.surface(&at) else {
        return none;
    };
    if d.abs() > CORNER || n.dot(&nw).abs() > crate::collision::CORNER_PARALLEL {
        return none;
    }
    let clear = nw * (CLEARANCE - d).max(0.0);
    let into = -n.dot(&nw);
    if into >= 0.0 {
        return (-n, clear, Some((nw, d)));
    }
    (
        (-n - nw * into).try_normalize(1e-9).unwrap_or(-n),
        clear,
        Some((nw, d)),
    )
}

/// How far out of an obstacle's surface a limb aims at a hold in a corner with it (m).
pub const CLEARANCE: f64 = 0.002;

/// How near an obstacle's surface a hold is on it, in a corner with it (m).
pub const CORNER: f64 = 0.005;

/// Where a move's final straight line starts (the first sample of the run of samples, ending
/// with the last, within [`STRAIGHT`] of the line of the last two) and when, as fractions of a
/// swing of `duration` s, the limb reaches it and leaves it: the time before the line and the
/// time on it in proportion to the paths' lengths, the line's [`DESCENT_SLOWDOWN`] times
/// slower, and a [`DESCENT_DWELL`] between. A move that is one straight line (or has no
/// length) has no dwell.
pub(crate) fn descent_timing(points: &[crate::math::Vec3], duration: f64) -> (usize, f64, f64) {
    let n = points.len() - 1;
    let end = points[n];
    let Some(dir) = (points[n - 1] - end).try_normalize(1e-12) else {
        return (0, 0.0, 0.0);
    };
    let mut kv = n - 1;
    while kv > 0 {
        let r = points[kv - 1] - end;
        let along = r.dot(&dir);
        if along <= (points[kv] - end).dot(&dir) || (r - dir * along).norm() > STRAIGHT {
            break;
        }
        kv -= 1;
    }
    let length = crate::math::path_length;
    let (before, on) = (length(&points[..=kv]), length(&points[kv..]));
    if kv == 0 || before + on <= 0.0 {
        return (0, 0.0, 0.0);
    }
    let dwell = DESCENT_DWELL.min(0.1 * duration) / duration;
    let f1 = (1.0 - dwell) * before / (before + DESCENT_SLOWDOWN * on);
    (kv, f1, f1 + dwell)
}

/// The mobility `G = J·M⁻¹·Jᵀ` of end effector `e`'s contact point through the joints
/// `joints` alone (the chassis and every other joint held), from `data`'s mass matrix and
/// contact Jacobians: through those joints a force `f` at the point accelerates it by `G·f`,
/// and a velocity `v` there is stopped by an impulse `−G⁻¹·v`. `inertia` needs `k²` entries
/// and `work` `k² + k` (`k` the joints' count). `None` when the joints' block does not
/// factor. Does not allocate.
fn limb_mobility(
    model: &Model,
    data: &crate::data::Data,
    joints: &[usize],
    e: usize,
    inertia: &mut [f64],
    work: &mut [f64],
) -> Option<crate::math::Mat3> {
    let k = joints.len();
    let off = model.joint_offset();
    crate::dynamics::joint_block(model, data, joints, inertia);
    let jac = &data.contact_jacobians[e];
    // G's column i is J·x for M·x = (row i of J)ᵀ.
    let mut g = crate::math::Mat3::zeros();
    let (factor, x) = work.split_at_mut(k * k);
    for i in 0..3 {
        for (c, &jc) in joints.iter().enumerate() {
            x[c] = jac[(i, off + jc)];
        }
        factor.copy_from_slice(&inertia[..k * k]);
        if !crate::math::cholesky_solve_in_place(factor, k, x) {
            return None;
        }
        for l in 0..3 {
            g[(l, i)] = joints
                .iter()
                .zip(x.iter())
                .map(|(&jc, xc)| jac[(l, off + jc)] * xc)
                .sum();
        }
    }
    Some(g)
}

/// The direction a limb comes down onto a hold along, per unit of the inward direction
/// `inward` (`inward + t`, `t ⟂ inward`): a velocity `v` of its contact point is stopped on
/// the hold by an impulse `−G⁻¹·v` (`G` the point's [mobility](limb_mobility)), and the
/// swing's joint PD, its gains times the limb's inertia, presses it on by `G⁻¹·ω²·e` for an
/// error `e` along its line: both along `−G⁻¹·d`. Straight down `inward` they can leave the
/// hold's cone (Lemur's light wrist turns them 40–60° off the normal), and a finger slips
/// the instant it touches; along `G·inward` they are along `inward` exactly. The direction
/// is the least turn `t` that brings `−G⁻¹·d` within [`TOUCH_CONE`] of the cone of friction
/// `mu` about the hold's normal `n` (the nearest to it when none does), `|t|` at most
/// [`TILT_MAX`]; `inward` itself when it is within already. Found on a grid refined four
/// times (a few thousand 3×3 products, once a swing). Does not allocate.
fn touch_direction(
    g: &crate::math::Mat3,
    inward: crate::math::Vec3,
    n: crate::math::Vec3,
    mu: f64,
) -> crate::math::Vec3 {
    use crate::math::Vec3;
    let Some(lambda) = g.try_inverse() else {
        return inward;
    };
    if !(mu > 0.0 && lambda.iter().all(|x| x.is_finite())) {
        return inward;
    }
    let k = TOUCH_CONE * mu;
    // How far outside the shrunk cone the impulse of a motion along `d` is (a share of its
    // size; ≤ 0 inside).
    let over = |d: Vec3| {
        let f = -(lambda * d);
        let fnrm = n.dot(&f);
        let ft = (f - n * fnrm).norm();
        let size = f.norm();
        if size > 0.0 {
            (ft - k * fnrm) / size
        } else {
            f64::INFINITY
        }
    };
    if over(inward) <= 0.0 {
        return inward;
    }
    let Some(e1) = inward
        .cross(&Vec3::x())
        .try_normalize(1e-6)
        .or_else(|| inward.cross(&Vec3::y()).try_normalize(1e-6))
    else {
        return inward;
    };
    let e2 = inward.cross(&e1);
    let cost = |t1: f64, t2: f64| {
        let t = e1 * t1 + e2 * t2;
        let o = over(inward + t);
        if !o.is_finite() || t.norm() > TILT_MAX {
            return f64::INFINITY;
        }
        1e3 * o.max(0.0) + t.norm_squared()
    };
    const STEPS: usize = 40;
    let (mut c1, mut c2, mut h) = (0.0, 0.0, TILT_MAX);
    let mut best = (cost(0.0, 0.0), 0.0, 0.0);
    for _ in 0..4 {
        for a in 0..=STEPS {
            let t1 = c1 - h + 2.0 * h * a as f64 / STEPS as f64;
            for b in 0..=STEPS {
                let t2 = c2 - h + 2.0 * h * b as f64 / STEPS as f64;
                let c = cost(t1, t2);
                if c < best.0 {
                    best = (c, t1, t2);
                }
            }
        }
        (c1, c2) = (best.1, best.2);
        h *= 4.0 / STEPS as f64;
    }
    inward + e1 * best.1 + e2 * best.2
}

/// The most a limb's line onto its hold is turned from the inward direction
/// ([`touch_direction`]; a tangent of the turn: 45°).
pub const TILT_MAX: f64 = 1.0;

/// The furthest out of an obstacle a limb aims at a hold in a corner with it (m;
/// [`StepController`]'s touch-down): [`CLEARANCE`] and a [`RETRY_OFFSET`], the distance
/// its retries come down beside the believed place.
pub const AIM_MAX: f64 = CLEARANCE + RETRY_OFFSET;

/// How far inside its joints' limits a limb must be where it aims at a hold further out of
/// an obstacle than [`CLEARANCE`] (rad or m): it holds on there while the chassis moves on,
/// and a joint aimed near its limit then meets it. (At 0.05 rad the 16 generated walls'
/// nominal climbs met a joint's stop 27 times, against 5 aimed at `CLEARANCE`, and one of
/// the bundled climb's 50 displaced draws of seed 2 stopped; at 0.3, 10 times, and every
/// draw completes.)
pub const AIM_LIMIT_MARGIN: f64 = 0.3;

/// How many damped-least-squares steps find a limb's posture at a point it may aim at.
const AIM_STEPS: usize = 4;

/// Where the retries come down beside a hold of normal `n`, in turn, [`RETRY_OFFSET`] from it
/// in its surface: along `first` (made tangent), to either side of it, and against it; `None`
/// when `first` is along the normal.
fn retry_pattern(
    n: crate::math::Vec3,
    first: crate::math::Vec3,
) -> Option<[crate::math::Vec3; RETRIES]> {
    let e1 = (first - n * n.dot(&first)).try_normalize(1e-6)?;
    let e2 = n.cross(&e1);
    Some([e1, e2, -e2, -e1].map(|d| d * RETRY_OFFSET))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_swing_started_over_follows_its_moves_points_in_space_only_where_its_joints_can() {
        // The bundled climb's first step, its limb where the plan has it as the swing starts.
        let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
        let holds = HoldSet::from_file("holds/lemur_climb_wall.yaml").unwrap();
        let pf = crate::plan::read_plan(
            std::path::Path::new("scenarios/lemur_climb.plan.yaml"),
            &model,
            &holds,
        )
        .unwrap();
        let s = &pf.plan.steps[0];
        let still = Trajectory::Waypoints {
            start: s.base,
            points: vec![(0.0, [0.0; 6])],
        };
        let mut step = StepController::new(
            &model,
            &holds,
            &s.contacts,
            s.limb_move.clone(),
            still,
            CfcGains::default(),
            &ProgramSettings::default(),
            StepTiming::default(),
            0.0,
        )
        .unwrap();
        let e = s.limb_move.end_effector.idx();
        let base = s.base;
        let n = step.from_normal;
        let q0 = s.limb_move.q[0].clone();
        let at = |step: &mut StepController, q: &[f64]| {
            crate::kinematics::forward_kinematics(&model, &mut step.target, &base, q).unwrap();
            crate::kinematics::contact_positions(&model, &mut step.target);
            step.target.contact_positions[e]
        };
        // Its path from 2 mm above the move's first point, 1 mm aside: it starts there, is
        // lifted REBREAK_LIFT along the old hold's normal by REBREAK_LIFT's time (less the
        // fading of both offsets), and ends at the move's end.
        let from = n * 0.002 + n.cross(&crate::math::Vec3::x()).normalize() * 0.001;
        let tm = step.timing;
        assert!((step.path_point(0.0, from) - (step.swing_point(0.0) + from)).norm() < 1e-12);
        let t1 = REBREAK_LIFT.1;
        let u = t1 / tm.swing;
        let fade = 1.0 - u * u * (3.0 - 2.0 * u);
        let lifted = step.path_point(t1, from) - step.swing_point(t1);
        assert!((lifted - (from + n * REBREAK_LIFT.0) * fade).norm() < 1e-12);
        assert!(n.dot(&lifted) > 0.011 * fade);
        assert!((step.path_point(tm.swing, from) - step.swing_point(tm.swing)).norm() < 1e-12);
        // From the plan's joints that path is followed within the limits, and the check leaves
        // the joints it started from as they were.
        assert!(step.path_reachable(&base, &q0, crate::math::Vec3::zeros()));
        assert!(step.path_reachable(&base, &q0, from));
        assert_eq!(step.q_search, q0);
        // Led along it by damped least squares a tick at a time (200 Hz, as the controller
        // is), the contact point stays within 0.5 mm of it.
        let mut worst: f64 = 0.0;
        let mut t = 0.0;
        while t <= tm.swing {
            let p = step.path_point(t, from);
            step.search_targets(&base, p, crate::math::Vec3::zeros());
            let q = step.q_search.clone();
            worst = worst.max((at(&mut step, &q) - p).norm());
            t += 0.005;
        }
        assert!(worst < 5e-4, "{worst} m");
        // A path that starts 20 cm out of the limb's reach is not followed (refused by its
        // points), nor one from a joint past its limit (refused by its joints).
        assert!(!step.path_reachable(&base, &q0, n * 0.2));
        let j = step.joints[1];
        let (lo, _) = model.coordinate_limits(j, 0.0);
        let mut q = q0.clone();
        q[j] = lo - 0.05;
        let p = at(&mut step, &q);
        let past = p - step.swing_point(0.0);
        assert!(!step.path_reachable(&base, &q, past));
    }

    #[test]
    fn a_limb_comes_down_where_the_impulse_that_stops_it_is_inside_the_cone() {
        use crate::math::{Mat3, Vec3};
        let n = Vec3::new(0.0, 0.0, 1.0);
        let inward = -n;
        let (mu, k) = (0.9, TOUCH_CONE * 0.9);
        // How far off the normal the impulse stopping a motion along `d` is (its tangent).
        let tangent = |g: &Mat3, d: Vec3| {
            let f = -(g.try_inverse().unwrap() * d);
            (f - n * n.dot(&f)).norm() / n.dot(&f)
        };
        // An even mobility: straight down already.
        let even = Mat3::identity() * 3.0;
        assert_eq!(touch_direction(&even, inward, n, mu), inward);
        // A light wrist: easy along (1, 0, 1), as Lemur's fingers near a wall (mobilities of
        // 21 and 26 /kg along x and z, 2 /kg across).
        let a = Vec3::new(1.0, 0.0, 1.0).normalize();
        let uneven = Mat3::identity() * 2.0 + a * a.transpose() * 40.0;
        assert!(
            tangent(&uneven, inward) > 0.9,
            "{}",
            tangent(&uneven, inward)
        );
        let d = touch_direction(&uneven, inward, n, mu);
        assert!((d.dot(&inward) - 1.0).abs() < 1e-12, "{d}");
        assert!(tangent(&uneven, d) <= k + 1e-3, "{}", tangent(&uneven, d));
        // The least turn that does it, against a search of its own over turns in polar
        // steps of 0.001 by 0.2°.
        let lambda = uneven.try_inverse().unwrap();
        let mut least = f64::INFINITY;
        'search: for r in 0..1000 {
            let r = r as f64 * 1e-3;
            for a in 0..1800 {
                let phi = (a as f64 / 5.0).to_radians();
                let f = -(lambda * (inward + Vec3::new(phi.cos(), phi.sin(), 0.0) * r));
                if (f - n * n.dot(&f)).norm() <= k * n.dot(&f) {
                    least = r;
                    break 'search;
                }
            }
        }
        let turn = (d - inward).norm();
        assert!((turn - least).abs() < 2e-3, "{turn} against {least}");
        // Along `G·inward` the impulse is along the normal: the most a turn need be.
        let gn = uneven * inward;
        assert!(tangent(&uneven, gn / gn.dot(&inward)) < 1e-12);
        assert!(turn < (gn / gn.dot(&inward) - inward).norm());
    }
}
