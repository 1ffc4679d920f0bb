//! Scenarios (`scenarios/*.yaml`): robot, holds, initial stance, chassis trajectory,
//! duration, rates, gains, and disturbances the controller is not told about.
//!
//! ```yaml
//! robot: ../robots/lemur.urdf          # paths relative to the scenario file
//! holds: ../holds/lemur_wall.yaml
//! stance: feasible
//! duration: 3.0                        # s
//! physics_rate: 2000                   # Hz
//! controller_rate: 200                 # Hz
//! torque_limit: 3.0                    # optional, every joint (N·m)
//! trajectory:
//!   waypoints:                         # [t, dx, dy, dz, droll, dpitch, dyaw] chassis offsets
//!     - [0.0, 0, 0, 0, 0, 0, 0]
//!     - [2.5, 0, -0.04, 0.05, 0, 0, 0]
//!   # or: sinusoid: {axis: [0, 1, 0], amplitude: 0.09, period: 6.0}
//! cfc: {kp: [2000, 2000, 2000, 200, 200, 200], kd: [100, 100, 100, 10, 10, 10], centering: 0.01, friction_margin: 0.8}
//!                                      # and optionally least_normal_force: N (default 0)
//! joint: {kp: 60, kd: 1.5}
//! disturbances:
//!   hold_offsets: {right_wall: [-0.025, 0, 0]}   # the true hold is elsewhere
//!   friction_scale: 0.8                          # true μ = 0.8 × believed
//!   sensor_noise: {q: 0.001, base: 0.0005, seed: 1}
//!   push: {time: 1.0, duration: 0.1, force: [0, 0, 10]}
//! ```
//!
//! A climb (`plan: FILE` instead of `stance` and `trajectory`) also takes `adapt_chassis:
//! false`, CFC then keeping each step's chassis on the plan's pose
//! ([`ClimbController`](crate::control::ClimbController)); the other optional keys are
//! `force_sensors`, `joint_limits` and `solid_obstacles` (see [`Scenario`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::control::{CfcGains, JointGains, Trajectory};
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::math::{Iso3, Vec3};
use crate::model::Model;
use crate::stance::{IkSettings, Stance};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default)]
    description: Option<String>,
    robot: Option<String>,
    holds: Option<String>,
    stance: Option<String>,
    #[serde(default)]
    plan: Option<String>,
    #[serde(default)]
    duration: Option<f64>,
    physics_rate: f64,
    controller_rate: f64,
    #[serde(default)]
    torque_limit: Option<f64>,
    #[serde(default)]
    trajectory: Option<RawTrajectory>,
    #[serde(default)]
    cfc: Option<RawCfc>,
    #[serde(default)]
    joint: Option<RawJoint>,
    #[serde(default)]
    disturbances: Option<RawDisturbances>,
    #[serde(default)]
    trials: Option<RawTrials>,
    #[serde(default)]
    force_sensors: Option<bool>,
    #[serde(default)]
    solid_obstacles: Option<bool>,
    #[serde(default)]
    joint_limits: Option<bool>,
    #[serde(default)]
    adapt_chassis: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrials {
    #[serde(default)]
    hold_offsets: Option<RawOffsetDist>,
    #[serde(default)]
    friction_scale: Option<[f64; 2]>,
    #[serde(default)]
    sensor_noise: Option<RawNoiseDist>,
    #[serde(default)]
    push: Option<RawPushDist>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOffsetDist {
    radius: f64,
    #[serde(default)]
    holds: Option<Vec<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNoiseDist {
    #[serde(default)]
    q: f64,
    #[serde(default)]
    base: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPushDist {
    time: [f64; 2],
    duration: f64,
    force: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrajectory {
    #[serde(default)]
    waypoints: Option<Vec<[f64; 7]>>,
    #[serde(default)]
    sinusoid: Option<RawSinusoid>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSinusoid {
    axis: [f64; 3],
    amplitude: f64,
    period: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCfc {
    kp: [f64; 6],
    kd: [f64; 6],
    #[serde(default)]
    centering: Option<f64>,
    #[serde(default)]
    friction_margin: Option<f64>,
    #[serde(default)]
    least_normal_force: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJoint {
    kp: f64,
    kd: f64,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawDisturbances {
    #[serde(default, deserialize_with = "crate::files::unique_keys")]
    hold_offsets: BTreeMap<String, [f64; 3]>,
    #[serde(default)]
    friction_scale: Option<f64>,
    #[serde(default)]
    sensor_noise: Option<RawNoise>,
    #[serde(default)]
    push: Option<RawPush>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    #[serde(default)]
    q: f64,
    #[serde(default)]
    base: f64,
    #[serde(default)]
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPush {
    time: f64,
    duration: f64,
    force: [f64; 3],
}

/// A push on the chassis.
#[derive(Clone, Debug, PartialEq)]
pub struct Push {
    /// Start (s).
    pub time: f64,
    /// Length (s).
    pub duration: f64,
    /// Force at the base origin (world, N).
    pub force: Vec3,
}

/// What the controller is not told.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Disturbances {
    /// True hold position minus believed, per hold id (m).
    pub hold_offsets: Vec<(String, Vec3)>,
    /// True μ = this × believed μ (default 1).
    pub friction_scale: f64,
    /// Standard deviation of joint-angle noise (rad) and base-position noise (m).
    pub sensor_noise: (f64, f64),
    /// Seed of the noise.
    pub noise_seed: u64,
    /// A push.
    pub push: Option<Push>,
}

/// The distributions Monte Carlo trials draw their disturbances from (the scenario's
/// `trials:` section); each trial adds its draw to the scenario's own disturbances.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrialSpec {
    /// Holds displaced by up to `radius` (m) in a uniformly random direction (in the robot's
    /// plane for a planar base), the distance uniform in `[0, radius]`: `(radius, hold ids)`
    /// (the ids default to the stance's holds; a climb's, to every hold its plan uses). A
    /// draw that would put a hold inside an obstacle of the hold set's environment (into the
    /// wall it is on) is mirrored out of it, in the obstacle's surface.
    pub hold_offsets: Option<(f64, Vec<String>)>,
    /// True μ scaled by a factor uniform in `[lo, hi]`.
    pub friction_scale: Option<(f64, f64)>,
    /// Joint-angle and base-position noise standard deviations (rad, m), each trial its own
    /// noise.
    pub sensor_noise: Option<(f64, f64)>,
    /// A push of `force` N in a uniformly random direction (planar bases: in their plane),
    /// starting uniformly in `[t0, t1]`, lasting `duration`.
    pub push: Option<PushDist>,
}

/// A random push ([`TrialSpec::push`]).
#[derive(Clone, Debug, PartialEq)]
pub struct PushDist {
    /// Start window (s).
    pub time: (f64, f64),
    /// Length (s).
    pub duration: f64,
    /// Magnitude (N).
    pub force: f64,
}

impl TrialSpec {
    /// Whether the scenario draws nothing.
    pub fn is_empty(&self) -> bool {
        *self == TrialSpec::default()
    }
}

/// The longest simulated time a scenario may ask for (s): an hour.
pub const MAX_DURATION: f64 = 3600.0;
/// The fastest physics or controller rate a scenario may ask for (Hz).
pub const MAX_RATE: f64 = 1e5;
/// The largest controller gain a scenario may give (SI units).
pub const MAX_GAIN: f64 = 1e9;
/// The most physics steps one run may take (`duration × physics_rate`): a few minutes of
/// wall time for the bundled robots, bounded memory for the time series.
pub const MAX_STEPS: f64 = 2e7;

/// A loaded, validated scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// File.
    pub file: PathBuf,
    /// Description.
    pub description: String,
    /// The robot (shared: a scenario's trials and controllers borrow it, never copy it).
    pub model: std::sync::Arc<Model>,
    /// The holds the controller believes in.
    pub holds: HoldSet,
    /// The holds as they are (offsets and friction scale applied).
    pub true_holds: HoldSet,
    /// The stance on the believed holds.
    pub stance: Stance,
    /// The stance on the true holds (where the robot starts).
    pub true_stance: Stance,
    /// Simulated time (s).
    pub duration: f64,
    /// Physics step rate (Hz).
    pub physics_rate: f64,
    /// Controller rate (Hz).
    pub controller_rate: f64,
    /// Torque limit override.
    pub torque_limit: Option<f64>,
    /// Planned chassis path.
    pub trajectory: Trajectory,
    /// CFC gains.
    pub cfc: CfcGains,
    /// Joint-control gains.
    pub joint: JointGains,
    /// Disturbances.
    pub disturbances: Disturbances,
    /// What Monte Carlo trials draw (empty without a `trials:` section).
    pub trials: TrialSpec,
    /// The climb it runs, when it runs a plan (`plan:`): then the stance is the plan's
    /// start and the trajectory its chassis path.
    pub climb: Option<std::sync::Arc<Climb>>,
    /// Whether the robot senses each end effector's contact force (`force_sensors:`, default
    /// true): the controllers are handed them in [`State::forces`](crate::control::State),
    /// which a climb's touch-down uses (it searches for a hold lower than believed only when
    /// it can feel it).
    pub force_sensors: bool,
    /// The hold set's obstacles (`environment:`), built once at load: what the runs record
    /// limbs inside of, and what the trials keep displaced holds out of.
    pub environment: std::sync::Arc<crate::collision::Environment>,
    /// Whether the obstacles stop the end effectors in the simulator (`solid_obstacles:`,
    /// default true; [`Physics::add_obstacles`](super::Physics::add_obstacles)); false: they
    /// pass through, and the runs only record it.
    pub solid_obstacles: bool,
    /// The soft contacts of the links that are not end effectors with the obstacles
    /// ([`LinkContacts`](super::LinkContacts)), built at load when the hold set has obstacles
    /// and the robot collision shapes; used with `solid_obstacles`.
    pub link_contacts: Option<std::sync::Arc<super::LinkContacts>>,
    /// Whether the simulator pushes joints past their URDF position limits back
    /// (`joint_limits:`, default true; false lets joints pass them, the runs still recording
    /// it; [`Physics::joint_limits`](super::Physics::joint_limits)).
    pub joint_limits: bool,
}

/// The soft contacts of `model`'s links with `environment`'s obstacles: `None` without
/// obstacles or collision shapes.
fn link_contacts(
    model: &Model,
    environment: &crate::collision::Environment,
) -> Result<Option<std::sync::Arc<super::LinkContacts>>> {
    if environment.obstacles.is_empty() || model.links().iter().all(|l| l.collisions.is_empty()) {
        return Ok(None);
    }
    let cm = crate::collision::CollisionModel::new(model, &Default::default())?;
    Ok(Some(std::sync::Arc::new(super::LinkContacts::new(
        model, &cm,
    ))))
}

/// A climb a scenario runs: its plan, when each step happens, the steps' timing.
#[derive(Clone, Debug)]
pub struct Climb {
    /// The plan file.
    pub file: PathBuf,
    /// The plan (on the believed holds).
    pub plan: crate::plan::ClimbPlan,
    /// Each step's window.
    pub windows: Vec<crate::control::StepWindow>,
    /// The step phases' durations (each step's swing is its own).
    pub timing: crate::control::StepTiming,
    /// Whether CFC adapts each step's chassis pose to the holds as its limbs found them
    /// (`adapt_chassis:`, default true; [`ClimbController`](crate::control::ClimbController)).
    pub adapt_chassis: bool,
}

impl Scenario {
    /// The contacts the simulation has, in its order: the start stance's, then (a climb)
    /// every (limb, hold) a step of the plan goes to that is not one of them.
    pub fn sim_contacts(&self) -> Vec<(crate::model::EndEffectorId, crate::holds::HoldId)> {
        let mut out: Vec<_> = self
            .true_stance
            .contacts
            .iter()
            .map(|c| (c.end_effector, c.hold))
            .collect();
        if let Some(climb) = &self.climb {
            for s in &climb.plan.steps {
                let key = (s.limb_move.end_effector, s.limb_move.to);
                if !out.contains(&key) {
                    out.push(key);
                }
            }
        }
        out
    }
}

/// Whether a scenario or plan file's text is a plan file (it has a top-level `steps:`).
pub fn is_plan_file(text: &str) -> bool {
    text.lines().any(|l| l.starts_with("steps:"))
}

impl Scenario {
    /// The scenario run for `duration` seconds instead of its own (past its last waypoint the
    /// path holds still), within the same bounds a file's duration has.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when `duration` is not a finite number > 0, exceeds
    /// [`MAX_DURATION`], or takes more than [`MAX_STEPS`] physics steps.
    pub fn with_duration(mut self, duration: f64) -> Result<Scenario> {
        let why = if !(duration.is_finite() && duration > 0.0) {
            Some("must be a finite number > 0".to_string())
        } else if duration > MAX_DURATION {
            Some(format!("exceeds the maximum of {MAX_DURATION} s"))
        } else if duration * self.physics_rate > MAX_STEPS {
            Some(format!(
                "at {} Hz is {:.3e} physics steps, more than the maximum of {MAX_STEPS:.0e}",
                self.physics_rate,
                duration * self.physics_rate
            ))
        } else {
            None
        };
        if let Some(why) = why {
            let d = crate::math::show(duration);
            return Err(Error::invalid("duration", format!("{d} s {why}")));
        }
        self.duration = duration;
        Ok(self)
    }

    /// Loads a scenario and everything it names, and checks it before any simulation:
    /// positive rates and duration, known robot, holds, stance and hold ids, and a planned
    /// chassis path whose holds stay within reach.
    ///
    /// # Errors
    /// [`Error::Yaml`] naming the file and field, or the errors of the files it names.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        let text = crate::files::read_text(path, crate::files::MAX_YAML_BYTES, "scenario")?;
        if is_plan_file(&text) {
            return Scenario::from_plan(path);
        }
        let raw: RawScenario = crate::files::parse_yaml(&text, path)?;
        let err = |field: &str, msg: String| Error::Yaml {
            file: path.to_path_buf(),
            location: text
                .lines()
                .position(|l| {
                    // Located by the path's last key (`trajectory.sinusoid` → `sinusoid:`).
                    let key = field.rsplit('.').next().unwrap_or(field);
                    !crate::files::key_values(l, key).is_empty()
                })
                .map(|i| (i + 1, 1)),
            message: format!("{field}: {msg}"),
        };
        if raw.duration.is_none() && raw.plan.is_none() {
            return Err(err(
                "duration",
                "missing (give the run's length in s)".into(),
            ));
        }
        // A climb's length is its plan's (checked below with the same bounds).
        let given_duration = raw.duration.unwrap_or(1.0);
        for (f, v) in [
            ("duration", given_duration),
            ("physics_rate", raw.physics_rate),
            ("controller_rate", raw.controller_rate),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(
                    f,
                    format!("{} must be a finite number > 0", crate::math::show(v)),
                ));
            }
        }
        for (f, v, max, unit) in [
            ("duration", given_duration, MAX_DURATION, "s"),
            ("physics_rate", raw.physics_rate, MAX_RATE, "Hz"),
            ("controller_rate", raw.controller_rate, MAX_RATE, "Hz"),
        ] {
            if v > max {
                // Large numbers as written in a file (1e17), not as 18 digits.
                let shown = crate::math::show(v);
                return Err(err(
                    f,
                    format!("{shown} {unit} exceeds the maximum of {max} {unit}"),
                ));
            }
        }
        let steps = given_duration * raw.physics_rate;
        if steps > MAX_STEPS {
            return Err(err(
                "duration",
                format!(
                    "{} s at {} Hz is {steps:.3e} physics steps, more than the maximum of {MAX_STEPS:.0e} (shorten the run or lower physics_rate)",
                    given_duration, raw.physics_rate
                ),
            ));
        }
        if raw.controller_rate > raw.physics_rate {
            return Err(err(
                "controller_rate",
                format!(
                    "{} Hz is faster than physics_rate {} Hz",
                    raw.controller_rate, raw.physics_rate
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
        let dir = path.parent().unwrap_or(Path::new("."));
        // `robot: null` is a missing robot, not a file named "null".
        let given = |f: &str, v: &Option<String>| match v {
            Some(s) if !s.trim().is_empty() => Ok(s.clone()),
            _ => Err(err(f, "missing (give a file name)".into())),
        };
        if let Some(plan) = &raw.plan {
            return Scenario::with_plan(path, &dir.join(plan), raw, &err);
        }
        if raw.adapt_chassis.is_some() {
            return Err(err(
                "adapt_chassis",
                "only a climb (a scenario with a plan) adapts its chassis to the holds".into(),
            ));
        }
        let (robot, hold_file) = (given("robot", &raw.robot)?, given("holds", &raw.holds)?);
        let stance_name = given("stance", &raw.stance)?;
        let model = Model::from_urdf_file(dir.join(&robot))?;
        let holds = HoldSet::from_file(dir.join(&hold_file))?;
        let spec = holds
            .stance(&stance_name)
            .map_err(|e| err("stance", e.to_string()))?
            .clone();
        let stance = Stance::from_spec(&model, &holds, &spec, &IkSettings::default())?;
        let d = disturbances(raw.disturbances.unwrap_or_default(), &holds, &err)?;
        let true_holds = true_holds(&holds, &d);
        let true_stance = true_stance(&model, &holds, &true_holds, &stance)?;
        let trials = match raw.trials {
            Some(t) => trial_spec(t, &holds, hold_ids(&stance, &model, &holds), &err)?,
            None => TrialSpec::default(),
        };
        let Some(raw_trajectory) = raw.trajectory else {
            return Err(err(
                "trajectory",
                "missing (give waypoints or a sinusoid, or a plan)".into(),
            ));
        };
        let trajectory = trajectory(raw_trajectory, stance.base, &err)?;
        let (cfc, joint) = gains(raw.cfc, raw.joint, &err)?;
        let environment = std::sync::Arc::new(crate::collision::Environment::from_holds(&holds)?);
        let link_contacts = link_contacts(&model, &environment)?;
        let sc = Scenario {
            file: path.to_path_buf(),
            description: raw.description.unwrap_or_default(),
            model: std::sync::Arc::new(model),
            holds,
            true_holds,
            stance,
            true_stance,
            duration: given_duration,
            physics_rate: raw.physics_rate,
            controller_rate: raw.controller_rate,
            torque_limit: raw.torque_limit,
            trajectory,
            cfc,
            joint,
            disturbances: d,
            trials,
            climb: None,
            force_sensors: raw.force_sensors.unwrap_or(true),
            environment,
            solid_obstacles: raw.solid_obstacles.unwrap_or(true),
            link_contacts,
            joint_limits: raw.joint_limits.unwrap_or(true),
        };
        // The planned path must stay within reach: check it at 20 Hz over the duration.
        let n = (sc.duration * 20.0).ceil() as usize;
        let times: Vec<f64> = (0..=n)
            .map(|k| (k as f64 / 20.0).min(sc.duration))
            .collect();
        crate::control::plan_joint_path(&sc.model, &sc.holds, &sc.stance, &sc.trajectory, &times)
            .map_err(|b| {
            let (t, e) = *b;
            err(
                "trajectory",
                format!(
                    "the planned chassis path leaves the reachable workspace at t = {t:.3} s: {e}"
                ),
            )
        })?;
        Ok(sc)
    }
}

impl Scenario {
    /// A plan file run as a scenario: its robot and holds, 2 kHz physics, CFC at 200 Hz,
    /// default gains, the torque limit it was planned at, no disturbances.
    ///
    /// # Errors
    /// As [`crate::plan::read_plan`] and the files it names.
    pub fn from_plan(path: &Path) -> Result<Scenario> {
        let raw = RawScenario {
            description: None,
            robot: None,
            holds: None,
            stance: None,
            plan: Some(path.display().to_string()),
            duration: None,
            physics_rate: 2000.0,
            controller_rate: 200.0,
            torque_limit: None,
            trajectory: None,
            cfc: None,
            joint: None,
            disturbances: None,
            trials: None,
            force_sensors: None,
            solid_obstacles: None,
            joint_limits: None,
            adapt_chassis: None,
        };
        let err = |field: &str, msg: String| Error::Yaml {
            file: path.to_path_buf(),
            location: None,
            message: format!("{field}: {msg}"),
        };
        Scenario::with_plan(path, path, raw, &err)
    }

    /// The scenario `raw` of `file` running the plan `plan` (robot and holds the scenario's
    /// when it gives them, else the plan's).
    fn with_plan(
        file: &Path,
        plan: &Path,
        raw: RawScenario,
        err: &dyn Fn(&str, String) -> Error,
    ) -> Result<Scenario> {
        if raw.stance.is_some() || raw.trajectory.is_some() {
            return Err(err(
                if raw.stance.is_some() {
                    "stance"
                } else {
                    "trajectory"
                },
                "a climb starts at its plan's start and follows its plan (leave it out)".into(),
            ));
        }
        let dir = file.parent().unwrap_or(Path::new("."));
        let (plan_robot, plan_holds, plan_limit) = crate::plan::plan_sources(plan)?;
        let robot = raw.robot.as_ref().map_or(plan_robot, |r| dir.join(r));
        let hold_file = raw.holds.as_ref().map_or(plan_holds, |h| dir.join(h));
        let model = Model::from_urdf_file(&robot)?;
        let holds = HoldSet::from_file(&hold_file)?;
        let pf = crate::plan::read_plan(plan, &model, &holds)?;
        let timing = crate::control::StepTiming::default();
        let windows = crate::control::schedule(&pf.durations, &timing);
        // (The climb may run behind its schedule by its steps' retries: the simulation ends
        // when it is done. The allowance within the longest run a scenario may have.)
        let scheduled = windows.last().map_or(0.0, |w| w.end) + crate::control::HANG;
        let end = (scheduled + crate::control::climb_slack(windows.len()))
            .min(MAX_DURATION.max(scheduled));
        let duration = raw.duration.unwrap_or(end);
        if !(duration.is_finite() && duration > 0.0 && duration <= MAX_DURATION)
            || duration * raw.physics_rate > MAX_STEPS
        {
            return Err(err(
                "duration",
                format!("{duration} s: the climb must be finite, at most {MAX_DURATION} s and {MAX_STEPS:.0e} physics steps"),
            ));
        }
        let stance = pf.plan.start.clone();
        // Trials displace, by default, every hold the climb uses.
        let mut used = hold_ids(&stance, &model, &holds);
        for s in &pf.plan.steps {
            let id = holds.get(s.limb_move.to).id.clone();
            if !used.contains(&id) {
                used.push(id);
            }
        }
        let trials = match raw.trials {
            Some(t) => trial_spec(t, &holds, used, err)?,
            None => TrialSpec::default(),
        };
        let d = disturbances(raw.disturbances.unwrap_or_default(), &holds, err)?;
        let true_holds = true_holds(&holds, &d);
        let true_stance = true_stance(&model, &holds, &true_holds, &stance)?;
        let trajectory = crate::control::climb_trajectory(&pf.plan, &windows);
        let (cfc, joint) = gains(raw.cfc, raw.joint, err)?;
        let environment = std::sync::Arc::new(crate::collision::Environment::from_holds(&holds)?);
        let link_contacts = link_contacts(&model, &environment)?;
        Ok(Scenario {
            file: file.to_path_buf(),
            description: raw.description.unwrap_or_default(),
            model: std::sync::Arc::new(model),
            holds,
            true_holds,
            stance,
            true_stance,
            duration,
            physics_rate: raw.physics_rate,
            controller_rate: raw.controller_rate,
            torque_limit: raw.torque_limit.or(plan_limit),
            trajectory,
            cfc,
            joint,
            disturbances: d,
            trials,
            climb: Some(std::sync::Arc::new(Climb {
                file: pf.file,
                plan: pf.plan,
                windows,
                timing,
                adapt_chassis: raw.adapt_chassis.unwrap_or(true),
            })),
            force_sensors: raw.force_sensors.unwrap_or(true),
            environment,
            solid_obstacles: raw.solid_obstacles.unwrap_or(true),
            link_contacts,
            joint_limits: raw.joint_limits.unwrap_or(true),
        })
    }
}

/// The holds as they really are: the believed ones with the offsets and friction scale of
/// `d` applied.
fn true_holds(holds: &HoldSet, d: &Disturbances) -> HoldSet {
    let mut t = holds.clone();
    for (id, off) in &d.hold_offsets {
        if let Ok(i) = t.hold(id) {
            t.hold_mut(i).position += off;
        }
    }
    t.with_friction_scaled(d.friction_scale)
}

/// The robot starts on the TRUE holds: the contact limbs re-solved from the stance's angles.
fn true_stance(model: &Model, holds: &HoldSet, truth: &HoldSet, stance: &Stance) -> Result<Stance> {
    Stance::builder(model, truth)
        .name(&stance.name)
        .base(stance.base)
        .contacts(stance.contact_names(model, holds))
        .warm_start(&stance.q)
        .build()
}

/// The ids of the holds `stance`'s contacts are on.
fn hold_ids(stance: &Stance, model: &Model, holds: &HoldSet) -> Vec<String> {
    stance
        .contact_names(model, holds)
        .into_iter()
        .map(|(_, h)| h)
        .collect()
}

/// The `trials:` section, checked: no negative spread, known holds. Hold offsets apply to
/// `default_holds` unless the section names its own.
fn trial_spec(
    t: RawTrials,
    holds: &HoldSet,
    default_holds: Vec<String>,
    err: &dyn Fn(&str, String) -> Error,
) -> Result<TrialSpec> {
    let mut spec = TrialSpec::default();
    if let Some(o) = t.hold_offsets {
        if !(o.radius.is_finite() && o.radius >= 0.0 && o.radius <= 1e3) {
            return Err(err(
                "trials.hold_offsets",
                format!(
                    "radius {} must be a finite number from 0 to 1e3 m",
                    o.radius
                ),
            ));
        }
        let ids = match o.holds {
            Some(ids) => {
                for id in &ids {
                    holds
                        .hold(id)
                        .map_err(|e| err("trials.hold_offsets", e.to_string()))?;
                }
                ids
            }
            None => default_holds,
        };
        spec.hold_offsets = Some((o.radius, ids));
    }
    if let Some([lo, hi]) = t.friction_scale {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo && hi <= 1e3) {
            return Err(err(
                "trials.friction_scale",
                format!("[{lo}, {hi}] must be a range 0 < lo ≤ hi ≤ 1e3"),
            ));
        }
        spec.friction_scale = Some((lo, hi));
    }
    if let Some(n) = t.sensor_noise {
        if !(n.q.is_finite() && n.base.is_finite() && n.q >= 0.0 && n.base >= 0.0) {
            return Err(err(
                "trials.sensor_noise",
                format!(
                    "q {} and base {}: standard deviations must be finite and ≥ 0",
                    n.q, n.base
                ),
            ));
        }
        spec.sensor_noise = Some((n.q, n.base));
    }
    if let Some(p) = t.push {
        let [t0, t1] = p.time;
        let window = t0.is_finite() && t1.is_finite() && t1 >= t0;
        let length = p.duration.is_finite() && p.duration >= 0.0;
        let force = p.force.is_finite() && p.force >= 0.0 && p.force <= 1e9;
        if !(window && length && force) {
            return Err(err(
                "trials.push",
                format!(
                    "time [{t0}, {t1}] must be a range, duration {} ≥ 0 and force {} from 0 to 1e9 N",
                    p.duration, p.force
                ),
            ));
        }
        spec.push = Some(PushDist {
            time: (t0, t1),
            duration: p.duration,
            force: p.force,
        });
    }
    Ok(spec)
}

impl Scenario {
    /// Trial `i` of a Monte Carlo run seeded `seed`: the scenario with this trial's draw from
    /// [`Scenario::trials`] added to its own disturbances (offsets added, friction scales
    /// multiplied, noise and push replaced), the true holds and the robot's start re-solved.
    /// The draw depends on `(seed, i)` alone.
    ///
    /// # Errors
    /// A start out of reach on the displaced holds ([`Error::Unreachable`]).
    pub fn trial(&self, seed: u64, i: u64) -> Result<Scenario> {
        let t = &self.trials;
        let mut d = self.disturbances.clone();
        let mut k = 0u64;
        let mut u = || {
            k += 1;
            crate::math::counter_uniform(seed, i, k)
        };
        let planar = match &self.model.base {
            crate::model::Base::Planar { tangents, .. } => Some(*tangents),
            _ => None,
        };
        let direction = |u: &mut dyn FnMut() -> f64| -> Vec3 {
            match planar {
                Some(tn) => {
                    let a = std::f64::consts::TAU * u();
                    tn[0] * a.cos() + tn[1] * a.sin()
                }
                None => {
                    let z = 2.0 * u() - 1.0;
                    let a = std::f64::consts::TAU * u();
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    Vec3::new(r * a.cos(), r * a.sin(), z)
                }
            }
        };
        if let Some((radius, ids)) = &t.hold_offsets {
            // (A hold cannot be inside the wall it is on: a draw that would put it there is
            // mirrored out, in the obstacle's surface.)
            let env = &self.environment;
            for id in ids {
                let mut off = direction(&mut u) * (radius * u());
                let before = d
                    .hold_offsets
                    .iter()
                    .find(|(h, _)| h == id)
                    .map_or(Vec3::zeros(), |(_, o)| *o);
                if let Ok(h) = self.holds.hold(id) {
                    let at = self.holds.get(h).position + before + off;
                    if env.inside(&at, 1e-9) {
                        if let Some(w) = env.away_from_nearest(&at) {
                            if off.dot(&w) < 0.0 {
                                off -= w * (2.0 * off.dot(&w));
                            }
                        }
                    }
                }
                match d.hold_offsets.iter_mut().find(|(h, _)| h == id) {
                    Some((_, o)) => *o += off,
                    None => d.hold_offsets.push((id.clone(), off)),
                }
            }
        }
        if let Some((lo, hi)) = t.friction_scale {
            d.friction_scale *= lo + (hi - lo) * u();
        }
        if let Some(n) = t.sensor_noise {
            d.sensor_noise = n;
            d.noise_seed = seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5EED;
        }
        if let Some(p) = &t.push {
            let f = direction(&mut u) * p.force;
            d.push = Some(Push {
                time: p.time.0 + (p.time.1 - p.time.0) * u(),
                duration: p.duration,
                force: f,
            });
        }
        let truth = true_holds(&self.holds, &d);
        let start = true_stance(&self.model, &self.holds, &truth, &self.stance)?;
        Ok(Scenario {
            true_holds: truth,
            true_stance: start,
            disturbances: d,
            ..self.clone()
        })
    }
}

/// The disturbances of a scenario (checked).
fn disturbances(
    rd: RawDisturbances,
    holds: &HoldSet,
    err: &dyn Fn(&str, String) -> Error,
) -> Result<Disturbances> {
    let mut d = Disturbances {
        friction_scale: rd.friction_scale.unwrap_or(1.0),
        ..Default::default()
    };
    if !(d.friction_scale.is_finite() && d.friction_scale > 0.0) {
        return Err(err(
            "disturbances.friction_scale",
            format!("{} must be > 0", d.friction_scale),
        ));
    }
    for (id, off) in &rd.hold_offsets {
        holds
            .hold(id)
            .map_err(|e| err("disturbances.hold_offsets", e.to_string()))?;
        if off.iter().any(|v| !v.is_finite()) {
            return Err(err(
                "disturbances.hold_offsets",
                format!("{id}: {off:?} is not finite"),
            ));
        }
        d.hold_offsets.push((id.clone(), Vec3::from(*off)));
    }
    if let Some(n) = rd.sensor_noise {
        if !(n.q >= 0.0 && n.base >= 0.0 && n.q.is_finite() && n.base.is_finite()) {
            return Err(err(
                "sensor_noise",
                "standard deviations must be finite and ≥ 0".into(),
            ));
        }
        d.sensor_noise = (n.q, n.base);
        d.noise_seed = n.seed;
    }
    if let Some(p) = rd.push {
        if !(p.time.is_finite()
            && p.duration.is_finite()
            && p.duration >= 0.0
            && p.force.iter().all(|v| v.is_finite()))
        {
            return Err(err(
                "push",
                "time, duration ≥ 0 and force must be finite".into(),
            ));
        }
        d.push = Some(Push {
            time: p.time,
            duration: p.duration,
            force: Vec3::from(p.force),
        });
    }
    Ok(d)
}

/// The planned chassis path (waypoints or a sinusoid) from `start`.
fn trajectory(
    raw: RawTrajectory,
    start: Iso3,
    err: &dyn Fn(&str, String) -> Error,
) -> Result<Trajectory> {
    Ok(match (raw.waypoints, raw.sinusoid) {
        (Some(w), None) => {
            if w.is_empty() {
                return Err(err("trajectory.waypoints", "no waypoints".into()));
            }
            for (i, p) in w.iter().enumerate() {
                if p.iter().any(|v| !v.is_finite()) || (i > 0 && p[0] <= w[i - 1][0]) {
                    return Err(err(
                        "trajectory.waypoints",
                        format!("waypoint {i} {p:?}: finite numbers, times increasing"),
                    ));
                }
            }
            Trajectory::Waypoints {
                start,
                points: w
                    .iter()
                    .map(|p| (p[0], [p[1], p[2], p[3], p[4], p[5], p[6]]))
                    .collect(),
            }
        }
        (None, Some(s)) => {
            let axis = Vec3::from(s.axis);
            if !(axis.norm() > 1e-9
                && s.amplitude.is_finite()
                && s.period.is_finite()
                && s.period > 0.0)
            {
                return Err(err(
                    "trajectory.sinusoid",
                    "axis nonzero, amplitude finite, period > 0".into(),
                ));
            }
            Trajectory::Sinusoid {
                start,
                axis: axis.normalize(),
                amplitude: s.amplitude,
                period: s.period,
            }
        }
        _ => {
            return Err(err(
                "trajectory",
                "give exactly one of waypoints, sinusoid".into(),
            ))
        }
    })
}

/// The controllers' gains, checked (finite, non-negative; a friction margin in (0, 1]).
fn gains(
    cfc: Option<RawCfc>,
    joint: Option<RawJoint>,
    err: &dyn Fn(&str, String) -> Error,
) -> Result<(CfcGains, JointGains)> {
    let cfc = match cfc {
        Some(c) => CfcGains {
            kp: c.kp,
            kd: c.kd,
            centering: c.centering.unwrap_or(0.01),
            friction_margin: c.friction_margin.unwrap_or(0.8),
            least_normal_force: c
                .least_normal_force
                .unwrap_or(CfcGains::default().least_normal_force),
        },
        None => CfcGains::default(),
    };
    let joint = match joint {
        Some(j) => JointGains {
            kp: j.kp,
            kd: j.kd,
            friction_margin: 0.8,
        },
        None => JointGains::default(),
    };
    // Gains beyond 1e9 (N/m, N·m/rad, …) make torques that overflow before any limit
    // clips them.
    let bad = |v: &f64| !(0.0..=MAX_GAIN).contains(v);
    if cfc
        .kp
        .iter()
        .chain(&cfc.kd)
        .chain([&cfc.centering, &cfc.least_normal_force])
        .any(bad)
    {
        return Err(err(
            "cfc",
            "gains must be finite, ≥ 0 and at most 1e9".into(),
        ));
    }
    if [&joint.kp, &joint.kd].into_iter().any(bad) {
        return Err(err(
            "joint",
            "gains must be finite, ≥ 0 and at most 1e9".into(),
        ));
    }
    if !(cfc.friction_margin > 0.0 && cfc.friction_margin <= 1.0) {
        return Err(err(
            "cfc",
            format!("friction_margin {} must be in (0, 1]", cfc.friction_margin),
        ));
    }
    Ok((cfc, joint))
}
