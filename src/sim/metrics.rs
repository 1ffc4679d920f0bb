//! The figures of a run, over what it recorded: tracking error (max, RMS), progress along
//! the plan, slips (one record per episode), torque saturation (applied and asked), degraded
//! ticks, and the time series behind them. [`Recorder`] is the [`Observer`] that collects
//! them; [`simulate`](super::simulate) uses it.

use super::physics::{ContactMode, Event, Physics};
use super::run::{Observer, RunEnd, TickView};
use super::scenario::Scenario;
use crate::math::Vec3;

/// A slip.
#[derive(Clone, Debug, PartialEq)]
pub struct SlipRecord {
    /// Time (s).
    pub time: f64,
    /// End-effector link.
    pub link: String,
    /// Hold id.
    pub hold: String,
    /// Angle of the force from the hold normal when it left the cone (rad).
    pub angle: f64,
    /// Its normal force then (N): a finger that skids as it lands carries almost none, a
    /// supporting one that gives way its share of the robot's weight.
    pub normal_force: f64,
    /// How far the contact point moved from where it was stuck over the episode, while it
    /// touched (m; measured at the controller's ticks): a finger that skids as it lands moves
    /// a fraction of a millimetre, a foot that gives way centimetres.
    pub slid: f64,
    /// Where the climb was (a climb's run; `None` for other runs).
    pub during: Option<SlipDuring>,
}

/// Where a climb was when a contact slipped: the step, the limb it moves and the step's phase.
/// The slipping link is that limb's (its release, swing or touch-down) or a supporting one.
#[derive(Clone, Debug, PartialEq)]
pub struct SlipDuring {
    /// The step (0-based).
    pub step: usize,
    /// Its moving limb (end-effector link).
    pub limb: String,
    /// The step's phase (in JSON by [`ClimbPhase::name`](crate::control::ClimbPhase::name)).
    pub phase: crate::control::ClimbPhase,
}

/// How far (m) an end effector may be inside an obstacle before a run records it: beyond
/// the round-off of a contact point resting on a hold in an obstacle's surface.
pub const PENETRATION: f64 = 1e-3;

/// An end effector, or another link, inside an obstacle of the hold set's environment, one
/// record per episode
/// (from when it went in deeper than [`PENETRATION`] until it came out). With solid
/// obstacles (the default) the end effectors' contact points are stopped at the surface, and
/// a record is one that got past it (put inside, or in deeper than
/// [`OBSTACLE_CATCH`](super::physics::OBSTACLE_CATCH) by one step); with
/// `solid_obstacles: false` they pass through, and this is where they went.
#[derive(Clone, Debug, PartialEq)]
pub struct Penetration {
    /// When it went in (s).
    pub time: f64,
    /// The link (an end effector's, or another held out by its soft contacts, when a load
    /// pushes it deeper than [`PENETRATION`]).
    pub link: String,
    /// The obstacle's name.
    pub obstacle: String,
    /// The deepest it went (m).
    pub depth: f64,
}

/// Where a climb stopped: its step whose limb did not get onto its new hold
/// ([`MissedHold`](crate::control::MissedHold)), by name.
#[derive(Clone, Debug, PartialEq)]
pub struct MissedRecord {
    /// When the climb stopped (s).
    pub time: f64,
    /// The step (0-based).
    pub step: usize,
    /// The limb's end effector.
    pub limb: String,
    /// The hold (its id) it did not get onto.
    pub hold: String,
    /// Whether the step gave the hold up (nothing felt where it was believed, by its search
    /// and retries, or a touch it sank through), rather than still under way (unloading, or
    /// feeling for it) when the climb's slack ran out.
    pub given_up: bool,
    /// How far the limb's contact point was from where the hold is believed (m; `None` when
    /// it had not left its old hold).
    pub distance: Option<f64>,
}

/// How far (rad, or m for a prismatic joint) a joint may be past its URDF position limit
/// before a run records it: beyond a plan's joints resting on their limits.
pub const LIMIT_TOLERANCE: f64 = 1e-3;

/// A joint past its URDF position limit, one record per episode (from when it went past by
/// more than [`LIMIT_TOLERANCE`] until it came back). By default soft limits push them back
/// (a record is then a joint driven into its stop); with a scenario's `joint_limits: false`
/// joints pass their limits freely.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitViolation {
    /// When it went past (s).
    pub time: f64,
    /// The joint coordinate's name.
    pub joint: String,
    /// The farthest past it went (rad or m).
    pub depth: f64,
}

/// One controller tick of the time series.
#[derive(Clone, Debug, PartialEq)]
pub struct Tick {
    /// Time (s).
    pub time: f64,
    /// Chassis position (world, m).
    pub position: Vec3,
    /// Chassis orientation: the unit quaternion `[x, y, z, w]` of `world_from_base`.
    pub orientation: [f64; 4],
    /// Joint coordinates (rad or m).
    pub q: Vec<f64>,
    /// Contact forces of the holds on the robot (world, N; zero where a contact is free).
    pub forces: Vec<Vec3>,
    /// Desired chassis position (world, m).
    pub desired: Vec3,
    /// Position tracking error (m).
    pub error: f64,
    /// Applied torques (after the motors' clipping).
    pub tau: Vec<f64>,
    /// Torques the controller asked for.
    pub demand: Vec<f64>,
    /// Friction usage per contact `|f_t|/(μ(f_n + a))` against the true cone (NaN when free).
    pub friction_usage: Vec<f64>,
    /// Contact modes (`stick`, `slide`, `free`).
    pub modes: Vec<&'static str>,
    /// Where on its own schedule the controller was (s; the time unless it ran behind it, as
    /// a climb that waited for a late step does): what a step's window is measured in.
    pub schedule: f64,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    /// The controller's name ([`Controller::name`](crate::control::Controller::name)).
    pub controller: String,
    /// Ran to the end without falling or diverging, and reached 95% of the plan.
    pub completed: bool,
    /// The robot fell (lost its holds or left the plan by more than 0.2 m).
    pub fell: bool,
    /// Simulated time (s).
    pub duration: f64,
    /// Fraction of the planned path reached.
    pub progress: f64,
    /// Largest chassis position error (m).
    pub max_tracking_error: f64,
    /// RMS chassis position error (m).
    pub rms_tracking_error: f64,
    /// max |τ applied| / τmax.
    pub peak_torque_ratio: f64,
    /// max |τ asked| / τmax (before the motors clip it).
    pub peak_demand_ratio: f64,
    /// Slips.
    pub slips: Vec<SlipRecord>,
    /// End effectors inside obstacles.
    pub penetrations: Vec<Penetration>,
    /// Joints past their position limits.
    pub limit_violations: Vec<LimitViolation>,
    /// Why the run stopped early, if it did (divergence).
    pub stopped: Option<String>,
    /// A climb's steps whose chassis pose CFC adapted to the holds as found, and when (s).
    pub adaptations: Vec<(f64, crate::control::Adaptation)>,
    /// Where a climb stopped, its limb not on its new hold (`None`: it did not).
    pub missed: Option<MissedRecord>,
    /// Controller ticks that degraded (CFC: desired wrench out of reach).
    pub degraded_ticks: usize,
    /// Controller ticks.
    pub ticks: Vec<Tick>,
    /// Joint names (columns of `tau`).
    pub joints: Vec<String>,
    /// Contacts `(link, hold)` (columns of `friction_usage`).
    pub contacts: Vec<(String, String)>,
    /// Torque limits per joint.
    pub limits: Vec<Option<f64>>,
}

/// Records a run: the time series, slips and running figures of a [`SimResult`].
#[derive(Debug)]
pub struct Recorder {
    res: SimResult,
    sq: f64,
    last_slip: Vec<Option<f64>>,
    /// Per contact, its open slip episode: the record's index and where it was stuck.
    sliding: Vec<Option<(usize, Vec3)>>,
    /// The hold set's obstacles, and per end effector its open penetration record.
    environment: Option<std::sync::Arc<crate::collision::Environment>>,
    inside: Vec<Option<usize>>,
    /// Per link with soft contacts, its open penetration record.
    links_inside: Vec<Option<usize>>,
    /// Per joint coordinate, its position limits and open violation record.
    limits: Vec<(f64, f64)>,
    past: Vec<Option<usize>>,
    /// What the controller said it was doing at the last tick, and the end effectors' names.
    activity: Option<crate::control::Activity>,
    names: Vec<String>,
}

impl Recorder {
    /// An empty record of a run of `sc` by the controller named `controller`.
    pub fn new(sc: &Scenario, controller: &str) -> Recorder {
        let m = &sc.model;
        let contacts: Vec<(String, String)> = sc
            .sim_contacts()
            .into_iter()
            .map(|(e, h)| {
                (
                    m.end_effector_name(e).to_string(),
                    sc.holds.get(h).id.clone(),
                )
            })
            .collect();
        Recorder {
            sq: 0.0,
            last_slip: vec![None; contacts.len()],
            sliding: vec![None; contacts.len()],
            environment: Some(sc.environment.clone()).filter(|e| !e.obstacles.is_empty()),
            inside: vec![None; m.end_effectors().len()],
            links_inside: vec![
                None;
                sc.link_contacts
                    .as_ref()
                    .filter(|_| sc.solid_obstacles)
                    .map_or(0, |l| l.state().len())
            ],
            limits: (0..m.nq()).map(|i| m.coordinate_limits(i, 0.0)).collect(),
            past: vec![None; m.nq()],
            activity: None,
            names: (0..m.end_effectors().len())
                .map(|e| {
                    m.end_effector_name(crate::model::EndEffectorId(e as u32))
                        .to_string()
                })
                .collect(),
            res: SimResult {
                controller: controller.to_string(),
                completed: false,
                fell: false,
                duration: 0.0,
                progress: 0.0,
                max_tracking_error: 0.0,
                rms_tracking_error: 0.0,
                peak_torque_ratio: 0.0,
                peak_demand_ratio: 0.0,
                slips: Vec::new(),
                penetrations: Vec::new(),
                limit_violations: Vec::new(),
                stopped: None,
                adaptations: Vec::new(),
                missed: None,
                degraded_ticks: 0,
                ticks: Vec::new(),
                joints: (0..m.nq())
                    .map(|i| m.coordinate_name(i).to_string())
                    .collect(),
                contacts,
                limits: m.torque_limits(sc.torque_limit),
            },
        }
    }

    /// The figures of the run that ended as `end`, with `physics` in its final state.
    pub fn finish(mut self, sc: &Scenario, physics: &Physics<'_>, end: RunEnd) -> SimResult {
        let r = &mut self.res;
        r.duration = end.time;
        let n = r.ticks.len();
        r.rms_tracking_error = if n > 0 {
            (self.sq / n as f64).sqrt()
        } else {
            0.0
        };
        r.progress = progress(sc, &physics.base.translation.vector);
        r.fell = end.fell;
        r.stopped = end.stopped;
        r.completed = !r.fell && r.stopped.is_none() && r.progress >= 0.95;
        self.res
    }
}

impl Observer for Recorder {
    fn tick(&mut self, t: &TickView<'_, '_>) {
        let (phys, cmd) = (t.physics, t.command);
        let r = &mut self.res;
        if cmd.degraded {
            r.degraded_ticks += 1;
        }
        self.activity = cmd.activity;
        // Open slip episodes: how far each contact point has moved from where it was stuck,
        // until it sticks again past the episode's 50 ms or lets go.
        for (i, c) in phys.hold_contacts().iter().enumerate() {
            let Some((k, at)) = self.sliding.get(i).copied().flatten() else {
                continue;
            };
            if c.mode == ContactMode::Free {
                self.sliding[i] = None;
                continue;
            }
            if let Some(p) = phys.end_effector_points().get(c.end_effector.idx()) {
                let d = (p - at).norm();
                if d.is_finite() {
                    r.slips[k].slid = r.slips[k].slid.max(d);
                }
            }
            let over = self.last_slip[i].is_none_or(|t| phys.time - t >= 0.05);
            if over && c.mode == ContactMode::Stick {
                self.sliding[i] = None;
            }
        }
        if let Some(a) = cmd.adapted {
            r.adaptations.push((phys.time, a));
        }
        if let Some(m) = cmd.missed {
            let hold = phys
                .contacts
                .iter()
                .find(|c| c.end_effector == m.end_effector && c.hold_id == m.hold)
                .map_or_else(String::new, |c| c.hold.id.clone());
            r.missed = Some(MissedRecord {
                time: phys.time,
                step: m.step,
                limb: phys.model.end_effector_name(m.end_effector).to_string(),
                hold,
                given_up: m.given_up,
                distance: m.distance.filter(|d| d.is_finite()),
            });
        }
        if let Some(env) = &self.environment {
            for (e, p) in phys.end_effector_points().iter().enumerate() {
                let inside = env.penetration(p);
                episode(
                    &mut r.penetrations,
                    &mut self.inside[e],
                    inside.map_or(0.0, |(_, d)| d),
                    PENETRATION,
                    || Penetration {
                        time: phys.time,
                        link: end_effector_name(phys, e),
                        obstacle: inside
                            .map_or_else(String::new, |(o, _)| env.obstacles[o].name.clone()),
                        depth: inside.map_or(0.0, |(_, d)| d),
                    },
                );
            }
        }
        // The other links, held out of the obstacles by soft contacts: a record when one
        // is pushed in deeper than PENETRATION.
        for (l, open) in phys
            .link_contacts()
            .iter()
            .zip(self.links_inside.iter_mut())
        {
            episode(&mut r.penetrations, open, l.depth, PENETRATION, || {
                Penetration {
                    time: phys.time,
                    link: phys.model.links()[l.link.idx()].name.clone(),
                    obstacle: match (&self.environment, l.obstacle) {
                        (Some(env), Some(o)) => env.obstacles[o].name.clone(),
                        _ => String::new(),
                    },
                    depth: l.depth,
                }
            });
        }
        for (i, (&(lo, hi), open)) in self.limits.iter().zip(self.past.iter_mut()).enumerate() {
            let depth = (lo - phys.q[i]).max(phys.q[i] - hi);
            episode(
                &mut r.limit_violations,
                open,
                depth,
                LIMIT_TOLERANCE,
                || LimitViolation {
                    time: phys.time,
                    joint: phys.model.coordinate_name(i).to_string(),
                    depth,
                },
            );
        }
        let err = (cmd.desired.translation.vector - phys.base.translation.vector).norm();
        r.max_tracking_error = r.max_tracking_error.max(err);
        self.sq += err * err;
        for (j, l) in r.limits.iter().enumerate() {
            if let Some(l) = l.filter(|l| *l > 0.0) {
                r.peak_torque_ratio = r.peak_torque_ratio.max(cmd.tau[j].abs() / l);
                r.peak_demand_ratio = r.peak_demand_ratio.max(cmd.demand[j].abs() / l);
            }
        }
        r.ticks.push(Tick {
            time: phys.time,
            schedule: cmd.schedule.unwrap_or(phys.time),
            position: phys.base.translation.vector,
            orientation: {
                let c = phys.base.rotation.coords;
                [c.x, c.y, c.z, c.w]
            },
            q: phys.q.clone(),
            forces: phys.hold_contacts().iter().map(|c| c.force).collect(),
            desired: cmd.desired.translation.vector,
            error: err,
            tau: cmd.tau.clone(),
            demand: cmd.demand.clone(),
            friction_usage: phys
                .hold_contacts()
                .iter()
                .map(|c| match c.mode {
                    ContactMode::Free => f64::NAN,
                    _ => c.hold.friction_usage(&c.force).unwrap_or(f64::INFINITY),
                })
                .collect(),
            modes: phys
                .hold_contacts()
                .iter()
                .map(|c| match c.mode {
                    ContactMode::Stick => "stick",
                    ContactMode::Slide { .. } => "slide",
                    ContactMode::Free => "free",
                })
                .collect(),
        });
    }

    fn event(&mut self, time: f64, e: &Event) {
        if let Event::Slip {
            contact,
            angle,
            normal_force,
            at,
        } = *e
        {
            // One record per slip episode: re-slips of the same contact within 50 ms of its
            // last are the same episode.
            let same = self.last_slip[contact].is_some_and(|t| time - t < 0.05);
            self.last_slip[contact] = Some(time);
            if !same {
                let (link, hold) = self.res.contacts[contact].clone();
                let during = self.activity.map(|a| SlipDuring {
                    step: a.step,
                    limb: self
                        .names
                        .get(a.end_effector.idx())
                        .cloned()
                        .unwrap_or_default(),
                    phase: a.phase,
                });
                self.sliding[contact] = Some((self.res.slips.len(), at));
                self.res.slips.push(SlipRecord {
                    time,
                    link,
                    hold,
                    angle,
                    normal_force,
                    slid: 0.0,
                    during,
                });
            }
        }
    }
}

/// The name of end effector `e` of `phys`'s model.
/// A record of something past a threshold, deepened while it lasts.
trait Deepens {
    fn deepen(&mut self, depth: f64);
}

impl Deepens for Penetration {
    fn deepen(&mut self, depth: f64) {
        self.depth = self.depth.max(depth);
    }
}

impl Deepens for LimitViolation {
    fn deepen(&mut self, depth: f64) {
        self.depth = self.depth.max(depth);
    }
}

/// One record per episode past `threshold`: `open` indexes the record of the episode going
/// on; `depth` beyond the threshold starts one (made by `record`) or deepens it, and at or
/// within it ends it.
fn episode<T: Deepens>(
    records: &mut Vec<T>,
    open: &mut Option<usize>,
    depth: f64,
    threshold: f64,
    record: impl FnOnce() -> T,
) {
    if depth.is_nan() || depth <= threshold {
        *open = None;
        return;
    }
    match *open {
        Some(k) => records[k].deepen(depth),
        None => {
            *open = Some(records.len());
            records.push(record());
        }
    }
}

fn end_effector_name(phys: &Physics<'_>, e: usize) -> String {
    let m = phys.model;
    m.end_effector_ids()
        .nth(e)
        .map_or_else(String::new, |id| m.end_effector_name(id).to_string())
}

/// Progress along the planned path: arc length to the plan point nearest `fin` (the final
/// chassis position), over the whole plan's arc length (sampled at 400 intervals).
pub fn progress(sc: &Scenario, fin: &Vec3) -> f64 {
    let n = 400;
    let pts: Vec<Vec3> = (0..=n)
        .map(|k| {
            sc.trajectory
                .sample(sc.duration * k as f64 / n as f64)
                .0
                .translation
                .vector
        })
        .collect();
    let mut arc = vec![0.0; n + 1];
    for k in 1..=n {
        arc[k] = arc[k - 1] + (pts[k] - pts[k - 1]).norm();
    }
    let (kbest, _) = pts
        .iter()
        .enumerate()
        .fold((0, f64::INFINITY), |b, (k, p)| {
            let d = (p - fin).norm();
            if d < b.1 {
                (k, d)
            } else {
                b
            }
        });
    if arc[n] > 1e-9 {
        arc[kbest] / arc[n]
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_episode_is_one_record_from_going_past_the_threshold_to_coming_back() {
        let mut recs: Vec<LimitViolation> = Vec::new();
        let mut open = None;
        let rec = |t: f64, d: f64| LimitViolation {
            time: t,
            joint: "j".into(),
            depth: d,
        };
        for (t, d) in [
            (0.0, 0.0),
            (1.0, 0.002),
            (2.0, 0.005),
            (3.0, 0.003),
            (4.0, 0.001),
        ] {
            episode(&mut recs, &mut open, d, 1e-3, || rec(t, d));
        }
        assert_eq!(recs, vec![rec(1.0, 0.005)]);
        episode(&mut recs, &mut open, f64::NAN, 1e-3, || rec(5.0, 1.0));
        episode(&mut recs, &mut open, 0.01, 1e-3, || rec(6.0, 0.01));
        assert_eq!(recs.len(), 2);
        assert_eq!(recs[1], rec(6.0, 0.01));
    }
}
